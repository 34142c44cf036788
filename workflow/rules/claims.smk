# The paper's headline claims measured on the study's aggregate files (fricjam.claims):
# results/claims.csv and its coloured table figs/claims.html for the report.


rule claims:
    input:
        claims_inputs,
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
        study=study_label(),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam claims {input} --main-N {params.main_N} --study {params.study:q}"
        " -o {output.csv} --html-output {output.html} > {log} 2>&1"
