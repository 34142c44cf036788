# The paper's full grid (PRL 110, 198002): N = 6 to 96, Na = 8, 16, 32, mu = 1e-3 to 10.
# Cluster scale: see config/README.md for the cost (the paper used about 1e5 packings per
# point; this file asks for 1e4, raise `seeds` to go further: new seeds add only new jobs).
packings_per_seed: 100
seeds: 100
protocol: {}
analysis:
  rattler_rule: constraints
  eigen_tolerance: 1.0e-12
  xi_split: 0.5
  xi_bins: 50
figures:
  main_N: 48
studies:
  - model: ga
    N: [6, 12, 24, 48, 96]
    Na: [8, 16, 32]
    mu: [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1, 3, 10]
  - model: cs
    N: [6, 12, 24, 48, 96]
    mu: [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1, 3, 10]
  - model: frictionless
    N: [6, 12, 24, 48, 96]
