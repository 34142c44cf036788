# Speed against accuracy of protocol settings: figs/speed_accuracy.pdf.
# Its own study file, config/speed_accuracy.yaml (the working directory's, else the
# workflow's copy: side_study_config), checked against
# workflow/schemas/speed_accuracy.schema.yaml:
#   results/speed_accuracy/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc   fricjam pack
#   results/speed_accuracy/comparison.nc (+ summary.txt)          fricjam speed-accuracy compare
#   figs/speed_accuracy.pdf                                       fricjam speed-accuracy figure
import re

SA_CONFIG_FILE, SA = side_study_config("speed_accuracy")
for _name in (SA["reference"], SA["default"]):
    if _name not in SA["settings"]:
        raise WorkflowError(
            f"{SA_CONFIG_FILE}: setting {_name!r} (reference or default) is not among the "
            f"settings ({', '.join(SA['settings'])})"
        )


# (setting, model, N, Na, mu) of every pack job; the reference covers every point. Na and
# mu are 0 for the models without them (as in expand_studies).
SA_JOBS = [
    (
        setting,
        point["model"],
        point["N"],
        point["Na"] if point["model"] == "ga" else 0,
        format_mu(mu),
    )
    for setting, options in SA["settings"].items()
    for point in SA["points"]
    for mu in (point["mu"] if point["model"] != "frictionless" else [0])
    if point["model"] in options["models"]
]
# a setting's own packings, else the study's: a fallback to another key's value, which a
# schema `default` cannot state; at most the reference's
SA_REQUESTED = {
    name: options.get("packings", SA["packings"]) for name, options in SA["settings"].items()
}
SA_PACKINGS = {
    name: min(count, SA_REQUESTED[SA["reference"]]) for name, count in SA_REQUESTED.items()
}
SA_OPTIONS = {
    name: protocol_options(options["protocol"]) for name, options in SA["settings"].items()
}
SA_FILES = [
    f"results/speed_accuracy/{s}/{m}/N{n}_Na{na}_mu{mu}/seed{SA['seed']}.nc"
    for s, m, n, na, mu in SA_JOBS
]
SA_PAIRS = " ".join(
    shlex.quote(f"{job[0]}={path}") for job, path in zip(SA_JOBS, SA_FILES)
)


# the study's pack rule (packings.smk), with each setting's count and protocol
use rule pack as speed_accuracy_pack with:
    output:
        "results/speed_accuracy/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/speed_accuracy/pack/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        setting="|".join(re.escape(name) for name in SA["settings"]),
    params:
        packings=lambda wildcards: SA_PACKINGS[wildcards.setting],
        protocol=lambda wildcards: SA_OPTIONS[wildcards.setting],


rule speed_accuracy_compare:
    input:
        SA_FILES,
    output:
        table="results/speed_accuracy/comparison.nc",
        summary="results/speed_accuracy/summary.txt",
    log:
        "logs/speed_accuracy/compare.log",
    params:
        pairs=SA_PAIRS,
        reference=SA["reference"],
        rattler_rule=config["analysis"]["rattler_rule"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam speed-accuracy compare {params.pairs} --reference {params.reference}"
        " --rattler-rule {params.rattler_rule} -o {output.table}"
        " > {output.summary} 2> {log}"


rule speed_accuracy_figure:
    input:
        "results/speed_accuracy/comparison.nc",
    output:
        report(
            "figs/speed_accuracy.pdf",
            caption="../report/speed_accuracy.rst",
            category="Method",
            labels={"figure": "speed_accuracy", "shows": "CPU time against error"},
        ),
    log:
        "logs/speed_accuracy/figure.log",
    params:
        default=SA["default"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam speed-accuracy figure {input} --default {params.default}"
        " -o {output} > {log} 2>&1"
