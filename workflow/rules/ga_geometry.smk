# Readings of the GA geometry against the paper's statements: figs/ga_geometry.pdf.
# Its own study file, config/ga_geometry.yaml (the working directory's, else the
# workflow's copy), checked against workflow/schemas/ga_geometry.schema.yaml; a refused
# file stops only the runs that ask for this study (side_study_refusal). Arms from
# fricjam.stages.ga_geometry.plan_study, each a reading's protocol overrides over the
# main config's protocol:
#   results/ga_geometry/packings/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc  pack
#   results/ga_geometry/stability/...  and  .../contacts/...          validate, contacts
#   results/ga_geometry/table.csv                          fricjam ga-geometry table
#   results/ga_geometry/statements.csv, statements.md      fricjam ga-geometry statements
#   figs/ga_geometry.pdf                                   fricjam ga-geometry figure
import json
import re

from fricjam.stages import ga_geometry

GG_CONFIG_FILE, GG, GG_REFUSED = side_study_refusal("ga_geometry")
GG_ARMS = ()
if GG is not None:
    try:
        GG_ARMS = ga_geometry.plan_study(GG)
    except ValueError as error:
        GG_REFUSED = f"{GG_CONFIG_FILE}: {error}"
GG_READINGS = [ga_geometry.REFERENCE] + list(GG["readings"] if GG else [])
GG_ARM_OF = {
    (arm.reading, arm.model, str(arm.N), str(arm.Na), format_mu(arm.mu), str(arm.seed)): arm
    for arm in GG_ARMS
}
GG_PROTOCOL = {
    reading: {**config["protocol"], **ga_geometry.reading_protocol(GG or {}, reading)}
    for reading in GG_READINGS
}
GG_OPTIONS = {reading: protocol_options(GG_PROTOCOL[reading]) for reading in GG_READINGS}
GG_WILDCARDS = dict(
    reading="|".join(re.escape(name) for name in GG_READINGS),
    seed=r"\d+",
)


# the study's pack, validate and contacts rules: the standard ones, under
# results/ga_geometry/{stage}/{reading}/, with each arm's count and protocol
use rule pack as ga_geometry_pack with:
    output:
        "results/ga_geometry/packings/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/ga_geometry/pack/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **GG_WILDCARDS,
    params:
        packings=lambda w: GG_ARM_OF[(w.reading, w.model, w.N, w.Na, w.mu, w.seed)].packings,
        protocol=lambda wildcards: GG_OPTIONS[wildcards.reading],
        quench=lambda w: quench_identity(GG_PROTOCOL[w.reading], w.model),


use rule validate as ga_geometry_validate with:
    input:
        "results/ga_geometry/packings/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/ga_geometry/stability/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/ga_geometry/validate/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **GG_WILDCARDS,


use rule contacts as ga_geometry_contacts with:
    input:
        packings="results/ga_geometry/packings/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
        stability="results/ga_geometry/stability/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/ga_geometry/contacts/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/ga_geometry/contacts/{reading}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        **GG_WILDCARDS,


rule ga_geometry_table:
    input:
        packings=ga_geometry_files("packings"),
        contacts=ga_geometry_files("contacts"),
    output:
        "results/ga_geometry/table.csv",
    log:
        "logs/ga_geometry/table.log",
    params:
        study=shlex.quote(json.dumps(GG, sort_keys=True)),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam ga-geometry table --study {params.study} -o {output} 2> {log}"


rule ga_geometry_statements:
    input:
        "results/ga_geometry/table.csv",
    output:
        table="results/ga_geometry/statements.csv",
        markdown="results/ga_geometry/statements.md",
    log:
        "logs/ga_geometry/statements.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam ga-geometry statements {input} --markdown {output.markdown}"
        " -o {output.table} 2> {log}"


rule ga_geometry_figure:
    input:
        "results/ga_geometry/table.csv",
    output:
        report(
            "figs/ga_geometry.pdf",
            caption="../report/ga_geometry.rst",
            category="Method",
            labels={"figure": "ga_geometry", "shows": "readings of the GA geometry against mu_eff"},
        ),
    log:
        "logs/ga_geometry/figure.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam ga-geometry figure {input} -o {output} > {log} 2>&1"
