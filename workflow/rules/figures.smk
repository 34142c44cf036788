# Figures of the paper from the aggregate files; which (model, N, Na) each one needs is
# derived from the studies in common.smk (figure_groups). One rule per figure because a
# report caption is fixed per rule.


rule figure_fig2:
    input:
        figure_inputs("fig2"),
    output:
        report(
            "figs/fig2.pdf",
            caption="../report/fig2.rst",
            category="Fig. 2",
            labels={"figure": "2", "shows": "phi_J, z_pp, Nr/N vs mu"},
        ),
    log:
        "logs/figure/fig2.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig2 {input} -o {output} > {log} 2>&1"


rule figure_fig3:
    input:
        figure_inputs("fig3"),
    output:
        report(
            "figs/fig3.pdf",
            caption="../report/fig3.rst",
            category="Fig. 3",
            labels={"figure": "3", "shows": "mobilization A(xi)"},
        ),
    log:
        "logs/figure/fig3.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig3 {input} -o {output} > {log} 2>&1"


rule figure_fig3_measured:
    input:
        figure_inputs("fig3_measured"),
    output:
        report(
            "figs/fig3_measured.pdf",
            caption="../report/fig3_measured.rst",
            category="Fig. 3 (measured friction)",
            labels={"figure": "3 measured", "shows": "GA A(xi) against the measured friction"},
        ),
    log:
        "logs/figure/fig3_measured.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig3_measured {input} -o {output} > {log} 2>&1"


rule figure_fig4:
    input:
        figure_inputs("fig4"),
    output:
        report(
            "figs/fig4.pdf",
            caption="../report/fig4.rst",
            category="Fig. 4",
            labels={"figure": "4", "shows": "isostaticity nu, contact classes"},
        ),
    log:
        "logs/figure/fig4.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig4 {input} -o {output} > {log} 2>&1"


rule figure_fig5:
    input:
        mode_figure_inputs("fig5"),
    output:
        report(
            "figs/fig5.pdf",
            caption="../report/fig5.rst",
            category="Fig. 5",
            labels={"figure": "5", "shows": "D(omega), Otilde, R/T, omega_max vs mu_eff"},
        ),
    log:
        "logs/figure/fig5.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig5 {input} -o {output} > {log} 2>&1"


rule figure_fig5_cs:
    input:
        mode_figure_inputs("fig5_cs"),
    output:
        report(
            "figs/fig5_cs.pdf",
            caption="../report/fig5_cs.rst",
            category="Fig. 5 (CS)",
            labels={"figure": "5 CS", "shows": "D(omega) of GA and CS side by side"},
        ),
    log:
        "logs/figure/fig5_cs.log",
    threads: 1
    conda:
        CONDA_ENV
    shell:
        "fricjam figure fig5_cs {input} -o {output} > {log} 2>&1"
