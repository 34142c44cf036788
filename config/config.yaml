# Default study: the paper's parameter points for Figs. 1-5 at workstation statistics:
# 32 packings per point at N = 48 (GA and frictionless disks, fewer for GA Na = 32 below
# mu_eff = 1e-3; 36 for CS, which loses up to 5 of 64 at mu = 10), 8 elsewhere
# (config/README.md: Cost of the default study).
packings_per_seed: 8
seeds: 1
protocol: {}
analysis:
  rattler_rule: constraints
  eigen_tolerance: 1.0e-12
  xi_split: 0.5
  xi_bins: 50
figures:
  main_N: 48
studies:
  # main panels: N = 48 over the whole friction range
  - model: ga
    N: [48]
    Na: [16]
    mu: [0.001, 0.01, 0.1, 1, 3.16228, 10]
    packings_per_seed: 32
  - model: cs
    N: [48]
    mu: [0.001, 0.01, 0.1, 1, 10]
    packings_per_seed: 36
  # Na dependence at the main size; Fig. 5 (mu_eff = 10**0.5 written 3.16228) and the
  # omega_max, D(omega_max) scaling at Na = 32 over the half decades from 1e-4 to 0.03
  # (where the low-frequency peak exists), at least four points over two decades
  - model: ga
    N: [48]
    Na: [32]
    mu: [0.001, 0.00316228, 0.01, 0.0316228, 0.1, 1, 3.16228]
    packings_per_seed: 32
  # below 1e-3 a packing costs 20-40 CPU s (1e-3: 11 s): fewer packings
  - model: ga
    N: [48]
    Na: [32]
    mu: [0.000316228]
    packings_per_seed: 16
  - model: ga
    N: [48]
    Na: [32]
    mu: [0.0001]
    packings_per_seed: 8
  # size and Na dependence (insets, Fig. 4)
  - model: ga
    N: [6, 12, 24]
    Na: [16, 32]
    mu: [0.001, 0.01, 0.1, 1, 10]
  - model: cs
    N: [12, 24]
    mu: [0.01, 0.1, 1]
  # mu = 0 reference
  - model: frictionless
    N: [6, 12, 24]
  - model: frictionless
    N: [48]
    packings_per_seed: 32
