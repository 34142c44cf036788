# Speed against accuracy on ensembles: results/speed_accuracy/ensemble.csv and
# figs/speed_accuracy.pdf (workflow/rules/speed_accuracy.smk, schema
# workflow/schemas/speed_accuracy.schema.yaml, method fricjam.stages.speed_accuracy).
# Every arm (a setting, or a simpler model, at one point) is an independent ensemble with
# its own seed; each is compared with the default setting's arm at its point.
#
# Cost. First estimate, before any run, from CPU seconds per packing at N = 48 (GA 1.0-1.9
# s, CS 2-2.5 s, CS strict about 23 s, damped GA 5-9 s): about 12,000 CPU s, 100 min on 2
# cores. The first arms measured more (mean CPU s per packing, heavy tails): CS 2.4-3.1 s
# at mu = 1 and about 9 s at mu = 10, explicit CS steps 12-16 s, GA 1.8 s at
# mu_eff = 1e-3, which put the study at about 16,000 CPU s. To fit about 2 hours the dear
# arms were capped (CS strict 16, explicit CS steps 24, damped GA 16) and two arms left
# out (start: zero, the same packings as the default; Na 8 and 32 at mu_eff = 1e-3):
# about 12,500 CPU s. The recorded run: benchmarks/results/speed_accuracy.md. Since then
# CS takes the coarse approach by default (about 1.3 s a packing at mu = 1) and the
# approach_1 arm (CS single steps, about 2.2 s, 256 packings) adds about 560 CPU s.
# A quarter of every count, for a quick look:
#   snakemake --cores 2 figs/speed_accuracy.pdf --config 'speed_accuracy={scale: 0.25}'
seed: 0
scale: 1
default: default
alpha: 0.05
# the difference of each observable that the study calls negligible ('same' needs the
# whole 2-SE interval of the difference inside +-resolution)
resolution:
  phi: 0.005  # the paper's precision of phi_J
  z_pp: 0.05  # about one contact more or less at N = 48 (2 / N')
  rattler_fraction: 0.02  # about one rattler in 48 disks
  p_xi_top: 0.02
  nu: 0.01  # about one asperity contact in 3N at N = 48
  lost_fraction: 0.05
points:
  - model: ga
    N: 48
    Na: 16
    mu: [0.1, 1]
    packings: 128
  - model: ga
    N: 48
    Na: 16
    mu: [0.001, 10]
    packings: 64
  - model: cs
    N: 48
    mu: [1]
    packings: 128
  - model: cs
    N: 48
    mu: [0.1, 10]
    packings: 64
  - model: frictionless
    N: 48
    packings: 64
settings:
  default: {}
  # the strictest stopping rule: is the default converged? dear for CS (about 23 s)
  strict:
    kind: strict
    protocol: {vtol: 1.0e-16}
    max_packings: {cs: 16}
  dphi_1e-3:
    protocol: {dphi: 0.001}
  dphi_1e-3_secant:
    protocol: {dphi: 0.001, search: secant}
  # `start: zero` is left out: it reproduces the default's packings bit for bit
  # (benchmarks/results/start_equivalence.md), so its ensemble is the default's and it
  # costs as much; add `start_zero: {protocol: {start: zero}}` to compare it anyway.
  # the mean-overlap cap scales with sqrt(vtol) (overlaps do): at 1e-7 no packing with
  # vtol 1e-10 or 1e-12 can stop (every one ends dphi_underflow)
  vtol_1e-10:
    protocol: {vtol: 1.0e-10, max_overlap: 1.0e-5}
  vtol_1e-12:
    protocol: {vtol: 1.0e-12, max_overlap: 1.0e-6}
  # the other minimizer of each model (FIRE is GA's and frictionless disks' default,
  # damped dynamics CS's); damped GA is dear (5-9 s)
  damped:
    models: [ga, frictionless]
    protocol: {minimizer: damped}
    max_packings: {ga: 16, frictionless: 32}
  fire:
    models: [cs]
    protocol: {minimizer: fire}
  # the search without its expansion (docs/model.md#expansion): CS's long crawls
  expand_1:
    models: [cs]
    protocol: {expand: 1}
  # single dphi steps all the way to onset (CS takes 10 up to its first overshoot by
  # default, docs/model.md#approach)
  approach_1:
    models: [cs]
    protocol: {approach: 1}
  # null controls: the same physics by another route, whose ensembles must be the same
  asperity_skin_0:
    kind: control
    models: [ga]
    protocol: {asperity_skin: 0}
  # explicit damped steps creep: about 16 s per packing at mu = 1 (heavy tail), so fewer
  projective_0:
    kind: control
    models: [cs]
    protocol: {projective: 0}
    max_packings: {cs: 24}
# simpler models: the default arm of `model` against the default arm of `against` at the
# same mu (mu_eff for GA)
fidelity:
  Na_8:
    model: ga
    Na: 8
    against: {model: ga, Na: 16}
    N: 48
    mu: [0.1, 1, 10]
    packings: 64
  Na_32:
    model: ga
    Na: 32
    against: {model: ga, Na: 16}
    N: 48
    mu: [0.1, 1, 10]
    packings: 64
  frictionless_vs_ga:
    model: frictionless
    against: {model: ga, Na: 16}
    N: 48
    mu: [0.001]
    packings: 64
  frictionless_vs_cs:
    model: frictionless
    against: {model: cs}
    N: 48
    mu: [0.001]
    packings: 64
