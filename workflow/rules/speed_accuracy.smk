# Speed against accuracy of protocol settings: figs/speed_accuracy.pdf.
# Its own study file, config/speed_accuracy.yaml (in the working directory, else the
# workflow's copy), checked against workflow/schemas/speed_accuracy.schema.yaml:
#   results/speed_accuracy/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc   fricjam pack
#   results/speed_accuracy/comparison.nc (+ summary.txt)          fricjam speed-accuracy compare
#   figs/speed_accuracy.pdf                                       fricjam speed-accuracy figure
import re

import yaml

SA_CONFIG_FILE = next(
    path
    for path in (
        "config/speed_accuracy.yaml",
        os.path.join(workflow.basedir, "config", "speed_accuracy.yaml"),
    )
    if os.path.exists(path)
)
with open(SA_CONFIG_FILE) as _handle:
    SA = checked_config(yaml.safe_load(_handle), "speed_accuracy.schema.yaml", SA_CONFIG_FILE)
for _name in (SA["reference"], SA["default"]):
    if _name not in SA["settings"]:
        raise WorkflowError(
            f"{SA_CONFIG_FILE}: setting {_name!r} (reference or default) is not among the "
            f"settings ({', '.join(SA['settings'])})"
        )

# (setting, model, N, Na, mu) of every pack job; the reference covers every point
SA_JOBS = [
    (setting, point["model"], point["N"], point.get("Na", 0), format_mu(mu))
    for setting, options in SA["settings"].items()
    for point in SA["points"]
    for mu in (point.get("mu") or [0])
    if point["model"] in options.get("models", MODELS)
]
SA_REFERENCE_COUNT = SA["settings"][SA["reference"]].get("packings", SA["packings"])
SA_PACKINGS = {
    name: min(options.get("packings", SA["packings"]), SA_REFERENCE_COUNT)
    for name, options in SA["settings"].items()
}
# `fricjam pack` options of each setting, in a fixed order (as protocol_options())
SA_OPTIONS = {
    name: "".join(
        f" --{field.replace('_', '-')} {shlex.quote(str(value))}"
        for field, value in sorted(options.get("protocol", {}).items())
    )
    for name, options in SA["settings"].items()
}
SA_FILES = [
    f"results/speed_accuracy/{s}/{m}/N{n}_Na{na}_mu{mu}/seed{SA['seed']}.nc"
    for s, m, n, na, mu in SA_JOBS
]
SA_PAIRS = " ".join(
    shlex.quote(f"{job[0]}={path}") for job, path in zip(SA_JOBS, SA_FILES)
)


rule speed_accuracy_pack:
    output:
        "results/speed_accuracy/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/speed_accuracy/pack/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        setting="|".join(re.escape(name) for name in SA["settings"]),
    params:
        packings=lambda wildcards: SA_PACKINGS[wildcards.setting],
        protocol=lambda wildcards: SA_OPTIONS[wildcards.setting],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam pack --model {wildcards.model} --N {wildcards.N}"
        " --Na {wildcards.Na} --mu {wildcards.mu} --seed {wildcards.seed}"
        " --count {params.packings} --threads {threads}{params.protocol}"
        " -o {output} > {log} 2>&1"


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
