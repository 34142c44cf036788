# aggregate-vs-mu: one file per (model, N, Na) over all its mu values and seeds.


rule aggregate:
    input:
        contacts_of_group,
    output:
        "results/aggregate/{model}/N{N}_Na{Na}.nc",
    log:
        "logs/aggregate/{model}/N{N}_Na{Na}.log",
    params:
        xi_bins=config["analysis"]["xi_bins"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam aggregate {input} --xi-bins {params.xi_bins}"
        " -o {output} > {log} 2>&1"
