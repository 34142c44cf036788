# Smoke study: every stage and every figure in about a minute (CI).
packings_per_seed: 2
seeds: 1
protocol: {}
analysis:
  rattler_rule: constraints
  eigen_tolerance: 1.0e-12
  xi_split: 0.5
  xi_bins: 20
figures:
  main_N: 12
response:
  mu: [0.01, 1]
  steps: 2
studies:
  - model: frictionless
    N: [6, 12]
  - model: ga
    N: [6, 12]
    Na: [16]
    mu: [0.01, 1]
  - model: cs
    N: [6, 12]
    mu: [0.01, 1]
