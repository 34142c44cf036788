# fricjam workflow: packings -> stability -> contacts -> aggregate -> figures, claims.
# Paths and CLI verbs: workflow/INTERFACES.md; configuration: config/README.md.
from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


# order: configuration and common first; a derived rule (`use rule`) after its base rule;
# claims after fig1 (it reads the twins' contacts)
include: "workflow/rules/configuration.smk"
include: "workflow/rules/common.smk"
include: "workflow/rules/packings.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/modes.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/fig1.smk"
include: "workflow/rules/claims.smk"
include: "workflow/rules/stability_study.smk"
include: "workflow/rules/speed_accuracy.smk"
include: "workflow/rules/finite_size.smk"
include: "workflow/rules/ga_geometry.smk"


rule all:
    input:
        default_targets,
    default_target: True
