# SLURM cluster profile (snakemake-executor-plugin-slurm, `pip install -e ".[slurm]"`):
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# The plugin takes the user's default account and partition; set others below under
# default-resources (slurm_account, slurm_partition), or pass --slurm-no-account.
# docs/cluster.md.

# Submit every job with sbatch; the plugin polls job states with sacct.
executor: slurm
# At most this many jobs queued or running at once (SLURM sites cap jobs per user).
jobs: 500
# sbatch calls per second, so a wide DAG does not flood slurmctld.
max-jobs-per-second: 10
# Seconds to wait for an output to appear on the shared file system after a job ends.
latency-wait: 60
# Resubmit a failed job once; `attempt` below doubles its time limit (TIMEOUT on a busy node).
retries: 1
# Same rerun policy as the local profile (workflow/profiles/default/config.yaml): keys, not
# code, decide what reruns, so reinstalling fricjam does not rebuild hours of packings.
rerun-triggers:
  - mtime
  - params
  - input
# Echo each job's fricjam command line.
printshellcmds: true
# One failed point (e.g. a bad node) must not stop the other thousands of jobs.
keep-going: true
# Jobs killed mid-write (node failure, scancel) are rerun; their outputs are not trusted.
rerun-incomplete: true
# Print the rule log of a failed job.
show-failed-logs: true
# Array jobs: `--slurm-array-jobs pack` submits the ready pack jobs as SLURM job arrays
# (plugin 2.8; tests/test_slurm.py runs them on a one-node cluster). Left off here: with the
# plugin's current scheduling, a wave of pack jobs smaller than the number of ready pack
# jobs is held back and never submitted (plugin issue 473), which only stays clear when
# every pack job fits into the first wave, i.e. `jobs` >= the number of pack jobs.
# slurm-array-jobs: pack

# Resources of every rule not listed under set-resources (the Figure 1 helpers fig1_*, the
# rules of the side studies config/speed_accuracy.yaml and config/stability.yaml).
default-resources:
  # minutes
  runtime: 30
  # MB; a fricjam job peaks near 300 MB (Python, numba, xarray)
  mem_mb: 1000
  # every rule runs one single-threaded process
  cpus_per_task: 1
  # sbatch -A and -p, where the defaults do not fit:
  # slurm_account: NAME
  # slurm_partition: NAME

# Per-rule resources. Expressions are Python, evaluated per job with `wildcards` (model, N,
# Na, mu, seed), `input` (its size_mb) and `attempt` (1, then 2 after a retry).
# The time limits of pack and response are fricjam.cluster.job_minutes: 5 minutes of
# start-up and margin plus twice an upper estimate of the batch's CPU seconds, from the
# cost per packing that benchmarks/scaling.py fits to the finite-size study
# (fricjam.cluster.PACKING_COST; GA at other asperity counts scaled by the factors of
# benchmarks/asperity_cost.py, fricjam.cluster.ASPERITY_FACTOR), doubled by `attempt` on
# the retry.
# packings=100 is the batch, packings_per_seed of config/paper.yaml: set it to the batch
# of another study in a copy of this profile (docs/cluster.md).
set-resources:
  pack:
    # minutes (above)
    runtime: &batch_minutes "__import__('fricjam.cluster').cluster.job_minutes(wildcards.model, int(wildcards.N), int(wildcards.Na), float(wildcards.mu), packings=100, attempt=attempt)"
    # MB; a batch keeps only its finished packings (a few kB each) in memory
    mem_mb: 1000
    # the rule runs `fricjam pack --threads 1`
    cpus_per_task: 1
  validate:
    # minutes: Hessians of at most 3N coordinates per packing, seconds for a batch
    runtime: "attempt * (10 + int(wildcards.N) // 4)"
    # MB
    mem_mb: 1000
    # single process
    cpus_per_task: 1
  contacts:
    # minutes: contact tables, cheaper than validate
    runtime: "attempt * (10 + int(wildcards.N) // 4)"
    # MB
    mem_mb: 1000
    # single process
    cpus_per_task: 1
  modes:
    # minutes: one eigendecomposition of at most 3N coordinates per packing, like validate
    runtime: "attempt * (10 + int(wildcards.N) // 4)"
    # MB: eigenvectors of all packings of a batch, (3N)^2 floats each
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  response:
    # minutes: quasistatic compression and shear with relaxations, given the pack time
    # limit (not yet measured; an upper bound)
    runtime: *batch_minutes
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  aggregate:
    # minutes: reads every contacts file of one (model, N, Na), up to 900 in config/paper.yaml
    runtime: "attempt * 60"
    # MB: the contact tables of a group are concatenated in memory; 4x their size on disk
    mem_mb: "max(2000, 500 + 4 * int(input.size_mb))"
    # single process
    cpus_per_task: 1
  aggregate_modes:
    # minutes: D(omega) of every modes file of one (model, N, Na)
    runtime: "attempt * 60"
    # MB: like aggregate
    mem_mb: "max(2000, 500 + 4 * int(input.size_mb))"
    # single process
    cpus_per_task: 1
  figure_fig1:
    # minutes: figures read aggregate files only (fig1 a few packings)
    runtime: 30
    # MB: matplotlib
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  figure_fig2:
    # minutes
    runtime: 30
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  figure_fig3:
    # minutes
    runtime: 30
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  figure_fig4:
    # minutes
    runtime: 30
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  figure_fig5:
    # minutes
    runtime: 30
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
  figure_fig5_cs:
    # minutes
    runtime: 30
    # MB
    mem_mb: 2000
    # single process
    cpus_per_task: 1
