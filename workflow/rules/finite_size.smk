# Finite-size study, figs/finite_size.pdf: <phi_J>, <z_pp> and Nr/N against N, their fits
# q_inf - A N^-w and the paper's value claims at N -> infinity (fricjam.stages.finite_size).
#
# The study has its own config, config/finite_size.yaml (the working directory's file, else
# the workflow's copy: side_study_config; checked by workflow/schemas/finite_size.schema.yaml),
# which lists only points, the packings each needs and the bootstrap. Its packings, stability
# and contacts files are the standard per-point files of the pack, validate and contacts
# rules, made with the workflow config's protocol, packings_per_seed and analysis options,
# so a point it shares with the default study is computed once. Its own products:
#   results/finite_size/fits.csv         one row per curve, observable and fit
#   results/finite_size/points.csv       one row per point: means, lost packings, CPU time
#   results/finite_size/packings.csv     one row per packing: status, phi when it stopped
#   results/finite_size/differences.csv  GA minus CS <phi_J> per N and at N -> infinity
#   results/finite_size/claims.csv       the value claims at N -> infinity
_, FINITE_SIZE = side_study_config("finite_size")
FINITE_SIZE_FILES = {
    stage: [
        stage_file(stage, *point, seed)
        for point, seeds in seed_files(FINITE_SIZE["points"])
        for seed in range(seeds)
    ]
    for stage in ("packings", "contacts")
}
FINITE_SIZE_TABLES = {
    name: f"results/finite_size/{name}.csv"
    for name in ("fits", "points", "packings", "differences")
}


rule finite_size_fits:
    input:
        packings=FINITE_SIZE_FILES["packings"],
        contacts=FINITE_SIZE_FILES["contacts"],
    output:
        **FINITE_SIZE_TABLES,
    log:
        "logs/finite_size/fits.log",
    params:
        bootstrap=FINITE_SIZE["bootstrap"],
        seed=FINITE_SIZE["seed"],
        xi_bins=config["analysis"]["xi_bins"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam finite-size fit --packings {input.packings} --contacts {input.contacts}"
        " --xi-bins {params.xi_bins} --bootstrap {params.bootstrap} --seed {params.seed}"
        " --points {output.points} --table {output.packings}"
        " --differences {output.differences} -o {output.fits} 2> {log}"


rule finite_size_claims:
    input:
        FINITE_SIZE_TABLES["fits"],
    output:
        "results/finite_size/claims.csv",
    log:
        "logs/finite_size/claims.log",
    params:
        study=f"finite_size.yaml: N -> infinity, {len(FINITE_SIZE_FILES['packings'])} files",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam finite-size claims {input} --study {params.study:q} -o {output} 2> {log}"


rule finite_size_figure:
    input:
        **FINITE_SIZE_TABLES,
    output:
        report(
            "figs/finite_size.pdf",
            caption="../report/finite_size.rst",
            category="Finite size",
            labels={"figure": "finite_size", "shows": "observables against N, N -> infinity"},
        ),
    log:
        "logs/finite_size/figure.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam finite-size figure --points {input.points} --table {input.packings}"
        " --fits {input.fits} --differences {input.differences} -o {output} > {log} 2>&1"
