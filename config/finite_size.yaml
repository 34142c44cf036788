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
# jobs measured more at large N: GA N = 384 took 45 s per packing at mu_eff = 10 and 75 s
# at 1e-3, GA N = 768 at 1e-3 about 270 s, CS N = 192 at mu = 1 56 s, which put the study
# near 17,000 CPU s. To fit about 2 hours on 2 cores, GA N = 768 was cut to 8 packings
# (about 2,200 CPU s saved), CS at mu = 10 to 32 packings at N = 96 and 8 at N = 192 (about
# 1,800 CPU s), CS N = 192 at mu 1e-3 and 1 kept at 16; CS N = 384 is left out (16
# packings at mu = 1 alone would cost over 4,000 CPU s). The recorded run:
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
    N: [24, 48, 96]
    Na: [16]
    mu: [0.001, 1, 10]
    packings: 64
  - model: ga
    N: [192]
    Na: [16]
    mu: [0.001, 1, 10]
    packings: 32
  - model: ga
    N: [384]
    Na: [16]
    mu: [0.001, 1, 10]
    packings: 16
  - model: ga  # 8 packings, not 16: about 270 CPU s each
    N: [768]
    Na: [16]
    mu: [0.001]
    packings: 8
  - model: cs
    N: [24, 48, 96]
    mu: [0.001, 1]
    packings: 64
  - model: cs  # mu = 10 creeps: 32 at N = 96, 8 at 192 (about 125 CPU s each)
    N: [24, 48]
    mu: [10]
    packings: 64
  - model: cs
    N: [96]
    mu: [10]
    packings: 32
  - model: cs
    N: [192]
    mu: [0.001, 1]
    packings: 16
  - model: cs
    N: [192]
    mu: [10]
    packings: 8
