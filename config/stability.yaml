# Stability study (figs/stability.pdf): where the quench and the stability check fail.
# Read by workflow/rules/stability_study.smk, checked by workflow/schemas/stability.schema.yaml.
#
# The points reuse the standard per-point files results/packings/..., results/stability/...
# and the standard pack and validate rules, so the workflow config (config/config.yaml or
# --configfile) sets their protocol, packings_per_seed and analysis options, and a point
# shared with the default study is computed once. No protocol key belongs here.
#
# Cost: 60 points, 8 packings each, 124 jobs. A first version with 64 points (also GA
# N = 96 at mu_eff = 1, Na = 8 at N = 48, CS N = 48 at mu = 0.1) used 1,620 CPU-seconds
# (user + sys of the whole run, on a machine shared with other jobs); this one about
# 1,250 by the force-evaluation counts of that run: about 10-11 minutes on 2 cores from a
# clean clone. GA N = 96 costs about 12 s per packing, N = 48 about 5 s, CS N = 48 at
# mu = 10 about 15 s.
seeds: 1  # per point: seeds 0 .. seeds-1, one pack job of packings_per_seed packings each
points:
  # GA, Na = 16: every size of the paper up to 48 over the whole friction range
  - model: ga
    N: [6, 12, 24, 48]
    Na: [16]
    mu: [0.001, 0.01, 0.1, 1, 10]
  # N = 96 costs about 12 s per packing: only the worst-conditioned end of the range
  - model: ga
    N: [96]
    Na: [16]
    mu: [0.001]
  # Na = 8 and 32 at the small sizes over the whole range
  - model: ga
    N: [6, 12, 24]
    Na: [8, 32]
    mu: [0.001, 0.01, 0.1, 1, 10]
  # CS: status fractions (damped dynamics creeps at large mu and N)
  - model: cs
    N: [12, 24]
    mu: [0.01, 0.1, 1, 10]
  - model: cs
    N: [48]
    mu: [10]
# Two-disk sliding test (fricjam slide): measured against nominal mu_eff per pair type
friction:
  Na: [8, 16, 32]
  mu: [0.001, 0.01, 0.1, 0.3, 0.5, 1, 1.5, 2, 3, 5, 10]
  overlap: 1.0e-6
