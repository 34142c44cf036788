# compute-DOS and shear/compress-overlap stages, and their aggregate over mu and seeds
# (Fig. 5). Only the figures that need them request these files.


rule modes:
    input:
        packings="results/packings/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
        stability="results/stability/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/modes/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/modes/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam modes {input.packings} {input.stability} -o {output} > {log} 2>&1"


rule response:
    input:
        packings="results/packings/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
        stability="results/stability/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    output:
        "results/response/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc",
    log:
        "logs/response/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.log",
    wildcard_constraints:
        model="ga|frictionless",
    params:
        options="".join(
            f" --{key.replace('_', '-')} {config['response'][key]}"
            for key in ("dphi0", "total", "steps", "ftol")
        ),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam response {input.packings} {input.stability}{params.options}"
        " -o {output} > {log} 2>&1"


rule aggregate_modes:
    input:
        modes_of_group,
    output:
        "results/aggregate/{model}/N{N}_Na{Na}_modes.nc",
    log:
        "logs/aggregate/{model}/N{N}_Na{Na}_modes.log",
    params:
        bins=(
            f" --omega-min {config['modes']['omega_min']}"
            f" --omega-max {config['modes']['omega_max']}"
            f" --omega-bins {config['modes']['omega_bins']}"
        ),
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam aggregate {input}{params.bins} -o {output} > {log} 2>&1"
