# Stability study, figs/stability.pdf: status fractions, minimizer iterations and condition
# numbers against friction (GA and CS), the measured effective friction of GA pairs, and
# the lost share of every arm of the speed-accuracy study (its ensemble.csv, so the figure
# waits for that study: speed_accuracy.smk).
#
# The study has its own config, config/stability.yaml, which lists only points, seeds and
# the sliding test (the working directory's file, else the workflow's copy:
# side_study_config; checked by workflow/schemas/stability.schema.yaml). Its packings and
# stability files are the standard per-point files of the pack and validate rules, so
# they are made with the workflow config's protocol, packings_per_seed and analysis
# options, exactly like the default study's, and a point the two studies share is
# computed once. (Separate results/stability_study/... packings would compute shared
# points twice, and two copies of one point made with different settings would be easy to
# mistake for each other.) Only the study's own products live under
# results/stability_study/.
_, STABILITY_STUDY = side_study_config("stability")

STABILITY_POINTS = expand_studies(STABILITY_STUDY["points"])
STABILITY_SEEDS = list(range(STABILITY_STUDY["seeds"]))
STABILITY_FRICTION = STABILITY_STUDY["friction"]
# per-point files of the study, in one order for both stages
STABILITY_FILES = {
    stage: [
        stage_file(stage, *point, seed)
        for point in STABILITY_POINTS
        for seed in STABILITY_SEEDS
    ]
    for stage in ("packings", "stability")
}


rule stability_friction:
    output:
        "results/stability_study/friction_Na{Na}.csv",
    log:
        "logs/stability_friction/Na{Na}.log",
    params:
        mu=" ".join(format_mu(m) for m in STABILITY_FRICTION["mu"]),
        overlap=STABILITY_FRICTION["overlap"],
        geometry=geometry_options(),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam stability-study friction --Na {wildcards.Na} --mu {params.mu}"
        " --overlap {params.overlap}{params.geometry} -o {output} > {log} 2>&1"


rule figure_stability:
    input:
        packings=STABILITY_FILES["packings"],
        stability=STABILITY_FILES["stability"],
        friction=expand(
            "results/stability_study/friction_Na{Na}.csv", Na=STABILITY_FRICTION["Na"]
        ),
        ensemble="results/speed_accuracy/ensemble.csv",
    output:
        figure=report(
            "figs/stability.pdf",
            caption="../report/stability.rst",
            category="Method limits",
            labels={"figure": "stability", "shows": "statuses, iterations, condition numbers"},
        ),
        table="results/stability_study/packings.csv",
    log:
        "logs/figure/stability.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam stability-study figure --packings {input.packings}"
        " --stability {input.stability} --friction {input.friction}"
        " --ensemble {input.ensemble} --table {output.table} -o {output.figure}"
        " > {log} 2>&1"
