# The paper's headline claims measured on the study's aggregate files (fricjam.stages.claims):
# results/claims.csv and its coloured table figs/claims.html for the report.


# what `fricjam claims` reads: every aggregate file, the vibrations aggregates of GA at
# figures.main_N and the Fig. 1 twins' contacts files (fig1.smk)
CLAIMS_INPUTS = (
    [aggregate_file(*g) for g in GROUPS]
    + [
        modes_aggregate_file(*g)
        for g in GROUPS
        if g[0] == "ga" and g[1] == config["figures"]["main_N"]
    ]
    + [fig1_file("contacts", model) for model in FIG1_MODELS]
)
# the study as the claims table names it: config file names, points and statistics
_CONFIG_NAMES = ", ".join(os.path.basename(f) for f in workflow.configfiles) or "config"
_PACKING_COUNTS = " or ".join(str(c) for c in sorted(set(PACKINGS.values())))
STUDY_LABEL = (
    f"{_CONFIG_NAMES}: {len(POINTS)} points, {config['seeds']} seed(s) x "
    f"{_PACKING_COUNTS} packings per point"
)


rule claims:
    input:
        CLAIMS_INPUTS,
    output:
        csv="results/claims.csv",
        html=report(
            "figs/claims.html",
            caption="../report/claims.rst",
            category="Claims",
            labels={"table": "claims", "shows": "the paper's claims against this run"},
        ),
    log:
        "logs/claims.log",
    params:
        main_N=config["figures"]["main_N"],
        study=STUDY_LABEL,
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam claims {input} --main-N {params.main_N} --study {params.study:q}"
        " -o {output.csv} --html-output {output.html} > {log} 2>&1"


# the results document (docs/results.md is this file of a recorded run)
rule results_document:
    input:
        claims="results/claims.csv",
        aggregates=[aggregate_file(*g) for g in GROUPS],
    output:
        "results/results.md",
    log:
        "logs/results_document.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        'fricjam results {input.claims} {input.aggregates} -o {output} --source "Run of'
        ' $(date -u +%Y-%m-%d), $(fricjam --version), commit'
        ' $(git rev-parse --short HEAD 2>/dev/null || echo unknown), on $(uname -n)."'
        " > {log} 2>&1"
