# generate-packing: one job per (model, N, Na, mu, seed), a batch of packings_per_seed
# (the study entry's, else the top-level one)
# packings whose random streams are SeedSequence(seed).spawn(count).


rule pack:
    output:
        "results/packings/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/pack/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    params:
        packings=pack_count,
        protocol=protocol_options(config["protocol"]),
        quench=lambda wildcards: quench_identity(config["protocol"], wildcards.model),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam pack --model {wildcards.model} --N {wildcards.N}"
        " --Na {wildcards.Na} --mu {wildcards.mu} --seed {wildcards.seed}"
        " --count {params.packings} --threads {threads}{params.protocol}"
        " -o {output} > {log} 2>&1"
