# Speed against accuracy on ensembles: figs/speed_accuracy.pdf.
# Its own study file, config/speed_accuracy.yaml (the working directory's, else the
# workflow's copy: side_study_config), checked against
# workflow/schemas/speed_accuracy.schema.yaml; arms and comparisons from
# fricjam.stages.speed_accuracy.plan_study:
#   results/speed_accuracy/packings/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc  pack
#   results/speed_accuracy/stability/...  and  .../contacts/...        validate, contacts
#   results/speed_accuracy/ensemble.csv (+ ensemble.md)      fricjam speed-accuracy ensemble
#   figs/speed_accuracy.pdf                                  fricjam speed-accuracy figure
import json
import re

from fricjam.stages.speed_accuracy import plan_study

SA_CONFIG_FILE, SA = side_study_config("speed_accuracy")
try:
    SA_PLAN = plan_study(SA)
except ValueError as error:
    sys.exit(f"{SA_CONFIG_FILE}: {error}")
SA_ARMS = {
    (arm.setting, arm.model, str(arm.N), str(arm.Na), format_mu(arm.mu), str(arm.seed)): arm
    for arm in SA_PLAN.arms
}
SA_OPTIONS = {
    name: protocol_options(options["protocol"]) for name, options in SA["settings"].items()
}
SA_WILDCARDS = dict(
    setting="|".join(re.escape(name) for name in SA["settings"]),
    seed=r"\d+",
)


# the study's pack, validate and contacts rules: the standard ones, under
# results/speed_accuracy/{stage}/{setting}/, with each arm's count and protocol
use rule pack as speed_accuracy_pack with:
    output:
        "results/speed_accuracy/packings/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/speed_accuracy/pack/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **SA_WILDCARDS,
    params:
        packings=lambda w: SA_ARMS[(w.setting, w.model, w.N, w.Na, w.mu, w.seed)].packings,
        protocol=lambda wildcards: SA_OPTIONS[wildcards.setting],
        quench=lambda w: quench_identity(SA["settings"][w.setting]["protocol"], w.model),


use rule validate as speed_accuracy_validate with:
    input:
        "results/speed_accuracy/packings/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/speed_accuracy/stability/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/speed_accuracy/validate/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **SA_WILDCARDS,


use rule contacts as speed_accuracy_contacts with:
    input:
        packings="results/speed_accuracy/packings/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
        stability="results/speed_accuracy/stability/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/speed_accuracy/contacts/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/speed_accuracy/contacts/{setting}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **SA_WILDCARDS,


rule speed_accuracy_ensemble:
    input:
        packings=[arm.path("packings") for arm in SA_PLAN.arms],
        contacts=[arm.path("contacts") for arm in SA_PLAN.arms],
    output:
        table="results/speed_accuracy/ensemble.csv",
        summary="results/speed_accuracy/ensemble.md",
    log:
        "logs/speed_accuracy/ensemble.log",
    params:
        study=shlex.quote(json.dumps(SA, sort_keys=True)),
        xi_bins=config["analysis"]["xi_bins"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam speed-accuracy ensemble --study {params.study} --xi-bins {params.xi_bins}"
        " -o {output.table} --summary {output.summary} 2> {log}"


rule speed_accuracy_figure:
    input:
        "results/speed_accuracy/ensemble.csv",
    output:
        report(
            "figs/speed_accuracy.pdf",
            caption="../report/speed_accuracy.rst",
            category="Method",
            labels={"figure": "speed_accuracy", "shows": "ensemble differences against CPU time"},
        ),
    log:
        "logs/speed_accuracy/figure.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam speed-accuracy figure {input} -o {output} > {log} 2>&1"
