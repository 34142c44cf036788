# validate-mechanical-stability and compute-contacts / mobilization, per packing file.


rule validate:
    input:
        "results/packings/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/stability/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/validate/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    params:
        rattler_rule=config["analysis"]["rattler_rule"],
        eigen_tolerance=config["analysis"]["eigen_tolerance"],
        free_rotations=config["analysis"]["free_rotations"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam validate {input} --rattler-rule {params.rattler_rule}"
        " --eigen-tolerance {params.eigen_tolerance}"
        " --free-rotations {params.free_rotations} -o {output} > {log} 2>&1"


rule contacts:
    input:
        packings="results/packings/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
        stability="results/stability/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/contacts/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/contacts/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    params:
        xi_split=config["analysis"]["xi_split"],
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam contacts {input.packings} {input.stability}"
        " --xi-split {params.xi_split} -o {output} > {log} 2>&1"
