# Finite-size study (figs/finite_size.pdf, results/finite_size/fits.csv): <phi_J>, <z_pp>
# and Nr/N against N, and their limits N -> infinity.
# Read by workflow/rules/finite_size.smk, checked by workflow/schemas/finite_size.schema.yaml;
# method: fricjam.stages.finite_size (docs/finite_size.md).
#
# The points reuse the standard per-point files results/packings/..., results/stability/...,
# results/contacts/... and the standard pack, validate and contacts rules, so the workflow
# config sets their protocol and analysis options and a point shared with the default study
# is computed once. A point gets ceil(packings / n) seed files of n packings each, n being
# the point's packings_per_seed in the workflow config (the default study's count at its
# points, else the top-level value): at least `packings` packings.
#
# Cost. Estimated before the run from CPU seconds per packing at N <= 384 (one thread):
# frictionless N 96: 1.4, 384: 8, 768: 18; GA (Na = 16) N 96: 3, 192: 8-13, 384: 20-25;
# CS N 48: 2-9, N 96: 3-25, N 192: 15-100 (mu 1e-3 to 10): about 11,400 CPU s. The first
# jobs measured more at large N (CPU s per packing, means): GA N = 384 43-67 at mu_eff = 10,
# 67 at 1e-3, GA N = 768 at 1e-3 175, CS N = 192 51 at mu = 1, 165 at 10, which put the study
# near 17,000 CPU s; with job start-up and the analysis stages the first 80 minutes
# showed that it would take over 3 hours. To fit about 2 hours on 2 cores the budget
# forced, at the points that were still to do: GA N = 768 8 packings (not 16), GA N = 384
# at 1e-3 8, GA N = 192 8 (not 32), GA N = 96 at 1e-3 16; CS at mu = 10 36 at N = 48,
# 16 at 96 and 8 at 192, CS N = 96 at 1e-3 16, CS N = 192 8 (not 16); CS N = 384 is
# left out (16 packings at mu = 1 alone would cost over 4,000 CPU s). The recorded run:
# docs/finite_size.md.
bootstrap: 1000  # replicates of the fits' standard errors
points:
  - model: frictionless
    N: [24, 48, 96]
    packings: 64
  - model: frictionless
    N: [192]
    packings: 32
  - model: frictionless
    N: [384, 768]
    packings: 16
  - model: ga
    N: [24, 48]
    Na: [16]
    mu: [0.001, 1, 10]
    packings: 64
  - model: ga  # 16 at mu_eff = 1e-3 (1.5 times dearer)
    N: [96]
    Na: [16]
    mu: [1, 10]
    packings: 64
  - model: ga
    N: [96]
    Na: [16]
    mu: [0.001]
    packings: 16
  - model: ga
    N: [192]
    Na: [16]
    mu: [0.001, 1]
    packings: 8
  - model: ga  # 32 at mu_eff = 10: the unstable share at N 48, 96 and 192
    N: [192]
    Na: [16]
    mu: [10]
    packings: 32
  - model: ga  # 8 at mu_eff 1e-3 (67 CPU s each), 16 at 1 and 10
    N: [384]
    Na: [16]
    mu: [0.001]
    packings: 8
  - model: ga
    N: [384]
    Na: [16]
    mu: [1, 10]
    packings: 16
  - model: ga  # 8 packings, not 16: 175 CPU s each
    N: [768]
    Na: [16]
    mu: [0.001]
    packings: 8
  - model: cs
    N: [24]
    mu: [0.001, 1, 10]
    packings: 64
  - model: cs  # one seed file of 36 at mu = 10
    N: [48]
    mu: [0.001, 1]
    packings: 64
  - model: cs
    N: [48]
    mu: [10]
    packings: 36
  - model: cs  # creep: 16 at mu 1e-3, 64 at 1, 16 at 10
    N: [96]
    mu: [0.001]
    packings: 16
  - model: cs
    N: [96]
    mu: [1]
    packings: 64
  - model: cs
    N: [96]
    mu: [10]
    packings: 16
  - model: cs  # 8 each; mu = 10: about 165 CPU s each
    N: [192]
    mu: [0.001, 1]
    packings: 8
  - model: cs
    N: [192]
    mu: [10]
    packings: 8
