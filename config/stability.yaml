# Stability study (figs/stability.pdf): where the quench and the stability check fail.
# Read by workflow/rules/stability_study.smk, checked by workflow/schemas/stability.schema.yaml.
#
# The points reuse the standard per-point files results/packings/..., results/stability/...
# and the standard pack and validate rules, so the workflow config (config/config.yaml or
# --configfile) sets their protocol, packings_per_seed and analysis options, and a point
# shared with the default study is computed once. No protocol key belongs here.
#
# Cost (8 packings per point, config/README.md and README.md: Speed): about 1,000 s of
# packing CPU and 130 jobs; about 10-12 minutes on 2 cores from a clean clone.
seeds: 1  # per point: seeds 0 .. seeds-1, one pack job of packings_per_seed packings each
points:
  # GA, Na = 16: every size of the paper up to 48 over the whole friction range
  - model: ga
    N: [6, 12, 24, 48]
    Na: [16]
    mu: [0.001, 0.01, 0.1, 1, 10]
  # N = 96 costs about 12 s per packing: the two ends of the friction range only
  - model: ga
    N: [96]
    Na: [16]
    mu: [0.001, 1]
  # Na = 8 and 32 at the small sizes over the whole range, Na = 8 also at N = 48
  - model: ga
    N: [6, 12, 24]
    Na: [8, 32]
    mu: [0.001, 0.01, 0.1, 1, 10]
  - model: ga
    N: [48]
    Na: [8]
    mu: [0.001, 10]
  # CS: status fractions (damped dynamics creeps at large mu and N)
  - model: cs
    N: [12, 24]
    mu: [0.01, 0.1, 1, 10]
  - model: cs
    N: [48]
    mu: [0.1, 10]
# Two-disk sliding test (fricjam slide): measured against nominal mu_eff per pair type
friction:
  Na: [8, 16, 32]
  mu: [0.001, 0.01, 0.1, 0.3, 0.5, 1, 1.5, 2, 3, 5, 10]
  overlap: 1.0e-6
