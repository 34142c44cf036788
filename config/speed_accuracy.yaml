# Speed against accuracy of the protocol settings: figs/speed_accuracy.pdf
# (workflow/rules/speed_accuracy.smk, schema workflow/schemas/speed_accuracy.schema.yaml).
# Every setting makes `packings` packings of seed `seed` at every point (fewer when the
# setting says so); packing k of a seed starts from the same random configuration in every
# setting, so each is compared with the reference packing k. Settings vary one protocol
# option at a time around the defaults; `reference` is the strictest. Cost and statistics:
# config/README.md (speed against accuracy).
seed: 0
packings: 4
reference: reference
default: default
points:
  - model: ga
    N: 48
    Na: 16
    mu: [0.001, 0.1, 1]
  - model: cs
    N: 48
    mu: [0.1, 1]
settings:
  reference:
    protocol: {vtol: 1.0e-16}
  default: {}
  # the mean-overlap cap scales with sqrt(vtol) (overlaps do): at 1e-7 no packing with
  # vtol 1e-10 or 1e-12 can stop (every one ends dphi_underflow)
  vtol_1e-10:
    protocol: {vtol: 1.0e-10, max_overlap: 1.0e-5}
  vtol_1e-12:
    protocol: {vtol: 1.0e-12, max_overlap: 1.0e-6}
  dphi_1e-3:
    protocol: {dphi: 0.001}
  start_zero:
    protocol: {start: zero}
  secant:
    protocol: {search: secant}
  dphi_1e-3_secant:
    protocol: {dphi: 0.001, search: secant}
  # the other minimizer of each model (FIRE is GA's default, damped dynamics CS's)
  damped:
    models: [ga]
    packings: 2
    protocol: {minimizer: damped}
  fire:
    models: [cs]
    protocol: {minimizer: fire}
