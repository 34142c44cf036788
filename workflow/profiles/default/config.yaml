# Local workstation profile. Snakemake auto-loads only profiles/default, so name it:
#   snakemake --workflow-profile workflow/profiles/default [--configfile ...]
cores: 2
# Outputs are keyed on (model, N, Na, mu, seed), so a new parameter point only adds jobs.
# params: a change of protocol / analysis options reruns the stages that use them.
# input: a changed input set (new mu or seed of a group) reruns that aggregate.
# "code" and "software-env" are left out on purpose: editing a rule's shell line or
# reinstalling fricjam must not rebuild hours of packings (use --forcerun for that).
rerun-triggers:
  - mtime
  - params
  - input
printshellcmds: true
keep-going: true
rerun-incomplete: true
show-failed-logs: true
