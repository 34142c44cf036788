# Readings of the GA geometry against the paper's statements: results/ga_geometry/table.csv,
# statements.csv, statements.md and figs/ga_geometry.pdf (workflow/rules/ga_geometry.smk,
# schema workflow/schemas/ga_geometry.schema.yaml, method fricjam.stages.ga_geometry).
# Every reading is an independent ensemble at every GA point, with its own seed; CS arms
# at the same N and mu are the reference of the GA/CS statements.
#
# Readings: the core of a disk (ga_core: rim, the disk through the asperity centres,
# radius R; inner, radius R - a; none, no asperity-core interaction) crossed with the
# asperity size of the large disks (large_asperity_size: common_rho, one a/R for both
# species; own_rho, each species' a/R from its own asperity count and mu_eff;
# common_radius, one asperity radius a for both species). rim_own_rho is fricjam's
# default model.
#
# Cost. A packing costs about as much under every reading at mu_eff <= 1; in the deep
# grooves of the inner and none cores at mu_eff = 10 FIRE stalled (a quarter of the
# packings lost, up to 3 minutes each) until fire_max_resets (docs/model.md#relaxation),
# which every arm here uses. The shipped counts fit one working session on 2 cores (the
# recorded run's cost: docs/ga_geometry.md); scale: 2 gives the 64 packings an arm (128 at
# mu_eff = 10) that resolve the GA/CS statements to about 0.5%.
#   snakemake --cores 2 figs/ga_geometry.pdf --config 'ga_geometry={scale: 0.25}'
seed: 0
scale: 1
packings: 32
protocol: {fire_max_resets: 10}
points:
  - {model: ga, N: [48], Na: [16], mu: [0.1, 1, 3.16228]}
  # mu_eff = 10 carries the statements on stability, <phi_J> and <z_pp>: twice the packings
  - {model: ga, N: [48], Na: [16], mu: [10], packings: 64}
  - {model: cs, N: [48], mu: [0.1, 1, 3.16228]}
  - {model: cs, N: [48], mu: [10], packings: 64}
# CS arms at further mu (at the N of the cs points), e.g. a GA arm's measured small-small
# friction from table.csv (measured_mu_eff_small_small), for the statements S4m and S5m,
# which take the CS arm within 5% of it. The measured friction is known once the GA
# packings exist, so this list is filled in by hand after a first run: 1.45 is the
# small-small friction under the rim core at mu_eff 3.16 and 10 (1.443, 1.453 at Na 16);
# under the inner core and none it is mu_eff itself.
cs_reference_mu: [1.45]
readings:
  rim_common_rho: {protocol: {ga_core: rim, large_asperity_size: common_rho}}
  rim_own_rho: {protocol: {ga_core: rim, large_asperity_size: own_rho}}
  rim_common_radius: {protocol: {ga_core: rim, large_asperity_size: common_radius}}
  inner_common_rho: {protocol: {ga_core: inner, large_asperity_size: common_rho}}
  inner_own_rho: {protocol: {ga_core: inner, large_asperity_size: own_rho}}
  inner_common_radius: {protocol: {ga_core: inner, large_asperity_size: common_radius}}
  none_common_rho: {protocol: {ga_core: none, large_asperity_size: common_rho}}
  none_own_rho: {protocol: {ga_core: none, large_asperity_size: own_rho}}
  none_common_radius: {protocol: {ga_core: none, large_asperity_size: common_radius}}
