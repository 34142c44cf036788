# Fig. 1, figs/fig1.pdf: twin N = 6 packings of CS and GA (one initial condition, one
# contact network), the tangential force laws of both models and the GA geometry.
#
# One `fricjam twins` job tries root seeds fig1.seed, fig1.seed + 1, ... (at most
# fig1.max_seeds): for each it makes the CS and the GA packing `fricjam pack --seed S
# --count 1` would make (the same random initial configuration for both models), validates
# them and compares their contacts, and it stops at the first twin (fricjam.stages.twins). A rule
# per seed could not stop early, and would pay the start-up of three jobs per model for
# every seed tried. The usual validate and contacts verbs then analyse the two packing
# files, and `fricjam figure fig1` checks the twin again on their output before drawing.
# The files live under results/fig1/, apart from the per-point files of the studies,
# because they hold one chosen seed rather than seeds 0 .. seeds-1.

FIG1 = config["fig1"]
FIG1_MODELS = ("cs", "ga")
FIG1_NA = {"cs": 0, "ga": FIG1["Na"]}
FIG1_MU = format_mu(FIG1["mu"])
FIG1_MAX_RATTLERS = (
    "" if FIG1["max_rattlers"] is None else f" --max-rattlers {FIG1['max_rattlers']}"
)


rule fig1_twins:
    output:
        cs=fig1_file("packings", "cs"),
        ga=fig1_file("packings", "ga"),
    log:
        "logs/fig1/twins.log",
    params:
        N=FIG1["N"],
        Na=FIG1["Na"],
        mu=FIG1_MU,
        seed=FIG1["seed"],
        max_seeds=FIG1["max_seeds"],
        max_rattlers=FIG1_MAX_RATTLERS,
        rattler_rule=config["analysis"]["rattler_rule"],
        eigen_tolerance=config["analysis"]["eigen_tolerance"],
        protocol=protocol_options(config["protocol"]),
        quench=quench_identity(config["protocol"], "ga"),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam twins --N {params.N} --Na {params.Na} --mu {params.mu}"
        " --seed {params.seed} --max-seeds {params.max_seeds}{params.max_rattlers}"
        " --rattler-rule {params.rattler_rule} --eigen-tolerance {params.eigen_tolerance}"
        "{params.protocol} --cs-output {output.cs} --ga-output {output.ga} > {log} 2>&1"


# the study's validate and contacts rules (analysis.smk), on the twin files
use rule validate as fig1_validate with:
    input:
        fig1_file("packings", "{model}"),
    output:
        fig1_file("stability", "{model}"),
    log:
        "logs/fig1/validate_{model}.log",
    wildcard_constraints:
        model="cs|ga",


use rule contacts as fig1_contacts with:
    input:
        packings=fig1_file("packings", "{model}"),
        stability=fig1_file("stability", "{model}"),
    output:
        fig1_file("contacts", "{model}"),
    log:
        "logs/fig1/contacts_{model}.log",
    wildcard_constraints:
        model="cs|ga",


rule fig1_slide:
    output:
        "results/fig1/slide_{model}.csv",
    log:
        "logs/fig1/slide_{model}.log",
    wildcard_constraints:
        model="cs|ga",
    params:
        Na=lambda wildcards: FIG1_NA[wildcards.model],
        mu=FIG1_MU,
        pair=FIG1["pair"],
        overlap=FIG1["overlap"],
        n_points=FIG1["n_points"],
        geometry=geometry_options(),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam slide --model {wildcards.model} --mu {params.mu} --Na {params.Na}"
        " --pair {params.pair} --overlap {params.overlap} --n-points {params.n_points}"
        "{params.geometry} -o {output} > {log} 2>&1"


rule figure_fig1:
    input:
        packings=[fig1_file("packings", m) for m in FIG1_MODELS],
        contacts=[fig1_file("contacts", m) for m in FIG1_MODELS],
        slide_cs=fig1_file("slide", "cs"),
        slide_ga=fig1_file("slide", "ga"),
    output:
        report(
            "figs/fig1.pdf",
            caption="../report/fig1.rst",
            category="Fig. 1",
            labels={"figure": "1", "shows": "twin N = 6 packings, force laws, GA geometry"},
        ),
    log:
        "logs/figure/fig1.log",
    params:
        max_rattlers=FIG1_MAX_RATTLERS,
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig1 {input.packings} {input.contacts}"
        " --slide cs={input.slide_cs} --slide ga={input.slide_ga}{params.max_rattlers}"
        " -o {output} > {log} 2>&1"
