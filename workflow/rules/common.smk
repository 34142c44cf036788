# Shared definitions: the expansion of config["studies"] into job keys, path helpers, the
# protocol as `fricjam pack` options, the wildcard constraints that keep every path
# unambiguous, the jobs' software environment, and every function of the rule files
# (snakemake --lint asks for rules and functions in separate files), grouped by the rule
# file that uses them. A stage's or study's own values live in its rule file.
import dataclasses
import os
import shlex
import shutil
import sys

from snakemake.exceptions import WorkflowError

from fricjam.configuration import (
    ConfigError,
    expand_studies,
    format_mu,
    packings_per_point,
    point_key,
)
from fricjam.models import MODELS, GAGeometry, get_model
from fricjam.plots import REQUIRED_MODELS
from fricjam.protocol import QuenchParameters
from fricjam.stages.pack import quench_identity as packing_identity


wildcard_constraints:
    model="|".join(MODELS),
    # integers without leading zeros, so N6 and N06 cannot both name one point
    N="[1-9][0-9]*",
    Na="0|[1-9][0-9]*",
    # %g style: 0, 0.001, 0.5, 10, 1e-05, 1.5e+06 (no trailing zeros, 2-digit exponent)
    mu=r"(0|[1-9][0-9]*)(\.[0-9]*[1-9])?(e[-+][0-9][0-9]+)?",
    seed="0|[1-9][0-9]*",


# The rules call `fricjam` from PATH (an activated venv, or the conda env of --sdm conda).
# When snakemake is started through a venv's absolute path without activating it, put
# that venv's bin directory in front of the jobs' PATH, so they find the fricjam installed
# next to it. (Kept out of params: another venv path must not trip the params trigger.)
_BINDIR = os.path.dirname(sys.executable)
if shutil.which("fricjam") is None and os.path.exists(os.path.join(_BINDIR, "fricjam")):
    shell.prefix(f'export PATH={shlex.quote(_BINDIR)}:"$PATH"; ')


# Software stack for --sdm conda (docs/design.md#workflow-layout: envs/fricjam.yaml, same
# pins as pyproject), named relative to the rule files. Snakemake hashes the file into
# every job's metadata even without --sdm conda, so the directive is set only once the
# file exists.
CONDA_ENV = (
    "../../envs/fricjam.yaml"
    if os.path.exists(os.path.join(workflow.basedir, "envs", "fricjam.yaml"))
    else None
)


# ------------------------------------------------------------------ studies and paths


try:  # a point the paths cannot name ends the run with the message alone
    POINTS = expand_studies(config["studies"])
    PACKINGS = packings_per_point(config["studies"], config["packings_per_seed"])
except ConfigError as error:
    sys.exit(str(error))
SEEDS = list(range(config["seeds"]))
# (model, N, Na) groups, one aggregate file each, with their mu values
GROUPS = {}
for _model, _N, _Na, _mu in POINTS:
    GROUPS.setdefault((_model, _N, _Na), []).append(_mu)


def stage_file(stage, model, N, Na, mu, seed):
    return f"results/{stage}/{point_key(model, N, Na, mu)}/seed{seed}.nc"


def aggregate_file(model, N, Na):
    return f"results/aggregate/{model}/N{N}_Na{Na}.nc"


def modes_aggregate_file(model, N, Na):
    return f"results/aggregate/{model}/N{N}_Na{Na}_modes.nc"


def fig1_file(kind, model):
    """A file of Fig. 1's twins (fig1.smk; claims.smk reads their contacts)."""
    suffix = "csv" if kind == "slide" else "nc"
    return f"results/fig1/{kind}_{model}.{suffix}"


# the paper's figures; the Snakefile's default rule asks for those the studies can make
# (buildable_figures) and for the claims table
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig3_measured", "fig5", "fig5_cs")
CLAIMS_FILES = ["results/claims.csv", "figs/claims.html", "results/results.md"]


# ------------------------------------------------------------------ protocol


def protocol_options(protocol):
    """A protocol section (QuenchParameters overrides) as `fricjam pack` options in a fixed
    order, each with a leading space."""
    return "".join(
        f" --{field.replace('_', '-')} {shlex.quote(str(value))}"
        for field, value in sorted(protocol.items())
    )


def quench_identity(protocol, model):
    """stages.pack.quench_identity of the parameters a pack job of `model` resolves from
    `protocol` (its overrides): a param of the pack rules, so that a changed fricjam
    default reruns the packings it changes."""
    return packing_identity(QuenchParameters(**protocol), model)


def geometry_options():
    """The GA geometry readings the packings use (protocol_value of each GAGeometry
    field) as options of `fricjam slide` and `fricjam stability-study friction`, each with
    a leading space."""
    return "".join(
        f" --{field.name.replace('_', '-')} {shlex.quote(str(protocol_value(field.name)))}"
        for field in dataclasses.fields(GAGeometry)
    )


def protocol_value(field):
    """The QuenchParameters field the packings use: config["protocol"]'s override, else
    fricjam's own default. Not a schema default: an absent protocol key must stay absent,
    so that `fricjam pack` gets no option for it (protocol_options) and its command line
    and config hash stay those of fricjam's defaults."""
    return config["protocol"].get(field, getattr(QuenchParameters(), field))


# ------------------------------------------------------------------ packings.smk


def point_count(point):
    """packings_per_seed of a point (model, N, Na, mu); a point outside the studies (a side
    study's) gets the top-level value."""
    return PACKINGS.get(point, config["packings_per_seed"])


def pack_count(wildcards):
    """packings_per_seed of the point a pack job makes (point_count)."""
    return point_count((wildcards.model, int(wildcards.N), int(wildcards.Na), wildcards.mu))


# ------------------------------------------------------------------ finite_size.smk


def seed_files(entries):
    """(point, seeds) of side-study entries that ask for `packings` packings per point:
    ceil(packings / point_count(point)) seed files each, the most any entry asks for."""
    seeds = {}
    for entry in entries:
        for point in expand_studies([entry]):
            needed = -(-entry["packings"] // point_count(point))
            seeds[point] = max(seeds.get(point, 0), needed)
    return sorted(seeds.items(), key=lambda item: item[0])


# ------------------------------------------------------------------ ga_geometry.smk


def ga_geometry_files(stage):
    """Input function of the GA-geometry table: the `stage` files of every arm; a study
    file its schema refused ends the run with the refusal (GG_REFUSED)."""

    def inputs(wildcards):
        if GG_REFUSED:
            sys.exit(GG_REFUSED)
        return [arm.path(stage) for arm in GG_ARMS]

    return inputs


# ------------------------------------------------------------------ aggregate.smk


def contacts_of_group(wildcards):
    """Every contacts file of one (model, N, Na): all its mu values and seeds."""
    group = (wildcards.model, int(wildcards.N), int(wildcards.Na))
    if group not in GROUPS:
        raise WorkflowError(
            f"results/aggregate/{wildcards.model}/N{wildcards.N}_Na{wildcards.Na}.nc: "
            "no study in the config has this (model, N, Na)"
        )
    return [
        stage_file("contacts", *group, mu, seed)
        for mu in GROUPS[group]
        for seed in SEEDS
    ]


# ------------------------------------------------------------------ modes.smk


def response_points(group):
    """mu values of a group that get the response stage: GA at figures.main_N with Na and
    mu in config["response"]."""
    model, N, Na = group
    wanted = {format_mu(m) for m in config["response"]["mu"]}
    if model != "ga" or N != config["figures"]["main_N"] or Na not in config["response"]["Na"]:
        return []
    return [mu for mu in GROUPS[group] if mu in wanted]


def modes_of_group(wildcards):
    """Every modes file of one (model, N, Na) and its response files (response_points)."""
    group = (wildcards.model, int(wildcards.N), int(wildcards.Na))
    if group not in GROUPS:
        raise WorkflowError(
            f"{modes_aggregate_file(*group)}: no study in the config has this (model, N, Na)"
        )
    modes = [stage_file("modes", *group, mu, seed) for mu in GROUPS[group] for seed in SEEDS]
    response = [
        stage_file("response", *group, mu, seed)
        for mu in response_points(group)
        for seed in SEEDS
    ]
    return modes + response


# ------------------------------------------------------------------ figures.smk


def figure_groups(name):
    """(model, N, Na) groups a figure plots, derived from the studies, and why the
    studies cannot make it: (groups, None), or ([], "no cs point at N = 12 ...") when a
    model the figure cannot do without (fricjam.plots.REQUIRED_MODELS) has no group."""
    main_N = config["figures"]["main_N"]
    # models of the figure and whether it takes them at the main size only
    scope = {
        "fig2": {"ga": False, "cs": False, "frictionless": False},
        "fig3": {"ga": True, "cs": True},
        "fig3_measured": {"ga": True},
        "fig4": {"ga": False, "cs": True},
        "fig5": {"ga": True, "frictionless": True},
        "fig5_cs": {"ga": True, "cs": True, "frictionless": True},
    }
    if name not in scope:
        raise WorkflowError(f"unknown figure {name!r}")
    groups = [
        g
        for g in GROUPS
        if g[0] in scope[name] and (g[1] == main_N or not scope[name][g[0]])
    ]
    missing = [m for m in REQUIRED_MODELS[name] if not any(g[0] == m for g in groups)]
    if missing:
        where = f" at N = {main_N} (figures: main_N)" if scope[name][missing[0]] else ""
        return [], f"no {' and no '.join(missing)} point{where}"
    return groups, None


def default_targets(wildcards):
    """Input function of the default rule: the figures of FIGURES the studies can make,
    then the claims table; one line on stderr for each figure it leaves out, naming what
    that figure lacks (evaluated only when the run asks for the default rule)."""
    out = []
    for name in FIGURES:
        reason = figure_groups(name)[1] if name != "fig1" else None
        if reason is None:
            out.append(f"figs/{name}.pdf")
        else:
            print(f"figs/{name}.pdf: skipped, {reason}", file=sys.stderr)
    return out + CLAIMS_FILES


def figure_inputs(name, aggregate=aggregate_file):
    """Input function of a figure rule, evaluated only when the figure is requested. It
    gives the aggregate files; a figure the studies cannot make ends the run with one
    line."""

    def inputs(wildcards):
        groups, reason = figure_groups(name)
        if reason:
            sys.exit(f"figs/{name}.pdf: cannot be made from this config: {reason}")
        return [aggregate(*g) for g in groups]

    return inputs


def mode_figure_inputs(name):
    """figure_inputs of a vibrations figure: the groups' modes aggregates."""
    return figure_inputs(name, modes_aggregate_file)

