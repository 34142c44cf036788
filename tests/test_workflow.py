"""The Snakemake workflow: config validation, DAG shape, incremental builds, lint, smoke run.

Every test runs snakemake in a subprocess with `--directory` pointing into a temporary
directory and an explicit `--configfile`, so nothing is written into the repository.
"""

import copy
import os
import re
import subprocess

import pytest
import yaml

from fricjam.protocol import QuenchParameters

from helpers import ROOT, SMOKE, SNAKEFILE, SNAKEMAKE

DEFAULT = ROOT / "config" / "config.yaml"
PAPER = ROOT / "config" / "paper.yaml"

pytestmark = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")

STAGE_RULES = {"pack", "validate", "contacts", "aggregate"}
FIGURE_RULES = {"figure_fig2", "figure_fig3", "figure_fig4", "figure_fig3_measured"}
MODE_RULES = {"modes", "aggregate_modes", "figure_fig5", "figure_fig5_cs"}
FIG1_RULES = {"fig1_twins", "fig1_validate", "fig1_contacts", "fig1_slide", "figure_fig1"}


def run_snakemake(workdir, configfile, *args, timeout=300, env=None):
    cmd = [SNAKEMAKE, "-s", str(SNAKEFILE), "--directory", str(workdir),
           "--configfile", str(configfile), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          cwd=workdir, env=env)


def write_config(path, config):
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def smoke_config():
    return yaml.safe_load(SMOKE.read_text())


def job_stats(output):
    """{rule: count} from the 'Job stats' table of a (dry) run; {} when nothing to do."""
    stats = {}
    lines = output.splitlines()
    for start, line in enumerate(lines):
        if line.strip() == "Job stats:":
            break
    else:
        return stats
    for line in lines[start + 3:]:
        parts = line.split()
        if len(parts) != 2 or parts[0] == "total":
            break
        stats[parts[0]] = int(parts[1])
    return stats


def dry_run(workdir, configfile, *targets, env=None):
    result = run_snakemake(workdir, configfile, "-n", *targets, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    return job_stats(result.stdout + result.stderr)


# ------------------------------------------------------------------- configuration


@pytest.mark.parametrize("configfile", [SMOKE, DEFAULT, PAPER], ids=lambda p: p.name)
def test_shipped_configs_validate(tmp_path, configfile):
    if configfile is PAPER:
        # the full grid has ~5e4 jobs: only check that the config validates
        result = run_snakemake(tmp_path, configfile, "--lint", "text")
        output = result.stdout + result.stderr
        assert "Invalid config" not in output, output
        return
    stats = dry_run(tmp_path, configfile)
    assert set(stats) == (STAGE_RULES | FIGURE_RULES | MODE_RULES | FIG1_RULES
                          | {"response", "claims", "results_document", "all"}), stats
    assert stats["pack"] == stats["validate"] == stats["contacts"]


def test_default_study_job_counts(tmp_path):
    config = yaml.safe_load(DEFAULT.read_text())
    points = set()
    for entry in config["studies"]:
        for N in entry["N"]:
            for Na in entry.get("Na", [0]):
                for mu in entry.get("mu", [0]):
                    points.add((entry["model"], N, Na, mu))
    groups = {p[:3] for p in points}
    stats = dry_run(tmp_path, DEFAULT)
    assert stats["pack"] == len(points) * config["seeds"]
    assert stats["aggregate"] == len(groups)


def test_study_entry_sets_its_own_packings_per_seed(tmp_path):
    """An entry's packings_per_seed reaches its pack jobs only; the others keep the
    top-level value."""
    config = smoke_config()
    config["studies"][1]["packings_per_seed"] = 5
    configfile = write_config(tmp_path / "own.yaml", config)
    result = run_snakemake(tmp_path, configfile, "-n", "-p")
    assert result.returncode == 0, result.stdout + result.stderr
    counts = {}
    for line in result.stdout.splitlines():
        if "fricjam pack --model" in line:
            words = line.split()
            counts.setdefault(words[words.index("--model") + 1], set()).add(
                int(words[words.index("--count") + 1]))
    assert counts["ga"] == {5}
    assert counts["cs"] == counts["frictionless"] == {config["packings_per_seed"]}


def test_point_with_two_packings_per_seed_is_refused(tmp_path):
    config = smoke_config()
    twin = dict(config["studies"][1], packings_per_seed=config["packings_per_seed"] + 1)
    config["studies"].append(twin)
    configfile = write_config(tmp_path / "twice.yaml", config)
    result = run_snakemake(tmp_path, configfile, "-n")
    output = result.stdout + result.stderr
    assert result.returncode != 0
    assert "gets packings_per_seed" in output and "give it one value" in output, output


def _mutate(config, path, value):
    target = config
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return config


_DELETE = object()

# (id, path into the smoke config, new value, strings the error must contain: the place
# and value, then what the rule allows)
BAD_CONFIGS = [
    ("unknown-top-level-key", ("bogus",), 1,
     ["bogus = 1", "unknown key; allowed keys: packings_per_seed, seeds,"]),
    ("unknown-analysis-key", ("analysis", "xi_bin"), 10,
     ["analysis.xi_bin = 10", "did you mean 'xi_bins'?"]),
    ("unknown-protocol-key", ("protocol", "dphii"), 1e-4,
     ["protocol.dphii = 0.0001", "did you mean 'dphi'?"]),
    ("unknown-study-key", ("studies", 1, "Nz"), [16], ["studies[1].Nz = [16]", "unknown key"]),
    ("unknown-figures-key", ("figures", "main"), 12,
     ["figures.main = 12", "did you mean 'main_N'?"]),
    ("wrong-type-seeds", ("seeds",), "two", ["seeds = 'two'", "expected an integer"]),
    ("wrong-type-dphi", ("protocol", "dphi"), "small",
     ["protocol.dphi = 'small'", "expected a number"]),
    ("wrong-type-N", ("studies", 1, "N"), 12, ["studies[1].N = 12", "expected a list"]),
    ("bad-rattler-rule", ("analysis", "rattler_rule"), "iterated",
     ["analysis.rattler_rule = 'iterated'", "expected one of: 'constraints', 'paper'"]),
    ("odd-N", ("studies", 1, "N"), [6, 7], ["studies[1].N[1] = 7", "expected a multiple of 2"]),
    ("zero-N", ("studies", 0, "N"), [0], ["studies[0].N[0] = 0", "expected a value >= 2"]),
    ("negative-N", ("studies", 0, "N"), [-4], ["studies[0].N[0] = -4", "expected a value >= 2"]),
    ("Na-below-3", ("studies", 1, "Na"), [2], ["studies[1].Na[0] = 2", "expected a value >= 3"]),
    ("mu-zero", ("studies", 1, "mu"), [0], ["studies[1].mu[0] = 0", "expected a value > 0"]),
    ("mu-negative", ("studies", 2, "mu"), [-0.1],
     ["studies[2].mu[0] = -0.1", "expected a value > 0"]),
    ("empty-studies", ("studies",), [], ["studies = []", "expected at least 1 entry"]),
    ("ga-without-Na", ("studies", 1, "Na"), _DELETE,
     ["studies[1].Na is missing", "required when model is 'ga'"]),
    ("cs-with-Na", ("studies", 2, "Na"), [16],
     ["studies[2].Na = [16]", "cs has no asperities: omit Na"]),
    ("frictionless-with-mu", ("studies", 0, "mu"), [0.1],
     ["studies[0].mu = [0.1]", "frictionless disks have mu = 0: omit mu"]),
    ("zero-packings-per-seed", ("packings_per_seed",), 0,
     ["packings_per_seed = 0", "expected a value >= 1"]),
    ("zero-entry-packings-per-seed", ("studies", 1, "packings_per_seed"), 0,
     ["studies[1].packings_per_seed = 0", "expected a value >= 1"]),
    ("odd-main-N", ("figures", "main_N"), 13, ["figures.main_N = 13", "expected a multiple of 2"]),
]


@pytest.mark.parametrize("path, value, expected", [c[1:] for c in BAD_CONFIGS],
                         ids=[c[0] for c in BAD_CONFIGS])
def test_bad_config_stops_dry_run_naming_the_key(tmp_path, path, value, expected):
    config = smoke_config()
    assert [e["model"] for e in config["studies"]] == ["frictionless", "ga", "cs"]
    configfile = write_config(tmp_path / "bad.yaml", _mutate(config, path, value))
    result = run_snakemake(tmp_path, configfile, "-n")
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    lines = output.splitlines()
    # the whole output is the error (fricjam.configuration: at most five lines)
    assert lines[0].startswith("Invalid config: ") and len(lines) <= 5, output
    for text in expected:
        assert text in output, f"{text!r} missing from:\n{output}"
    assert not (tmp_path / "results").exists()


def test_mu_written_1e_minus_3_is_a_number(tmp_path):
    """YAML 1.1 reads an unquoted 1e-3 as a string; at a number place it counts as 0.001."""
    config = smoke_config()
    config["studies"][2]["mu"] = ["1e-3"]
    configfile = tmp_path / "c.yaml"
    configfile.write_text(yaml.safe_dump(config, sort_keys=False).replace("'1e-3'", "1e-3"))
    assert yaml.safe_load(configfile.read_text())["studies"][2]["mu"] == ["1e-3"]
    result = run_snakemake(tmp_path, configfile, "-n", "-p",
                           "results/packings/cs/N6_Na0_mu0.001/seed0.nc")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "--mu 0.001 " in output


def test_mu_that_percent_g_would_round_is_an_error(tmp_path):
    config = smoke_config()
    config["studies"][1]["mu"] = [0.1234567]
    result = run_snakemake(tmp_path, write_config(tmp_path / "c.yaml", config), "-n")
    assert result.returncode != 0
    assert "mu = 0.1234567" in result.stdout + result.stderr


def test_defaults_fill_missing_sections(tmp_path):
    config = {"studies": [{"model": "frictionless", "N": [6]}]}
    configfile = write_config(tmp_path / "minimal.yaml", config)
    result = run_snakemake(tmp_path, configfile, "-n", "-p",
                           "results/contacts/frictionless/N6_Na0_mu0/seed0.nc")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "--count 8" in output  # packings_per_seed default
    assert "--rattler-rule constraints --eigen-tolerance 1e-12" in output
    assert "--xi-split 0.5" in output


def test_protocol_overrides_become_pack_options(tmp_path):
    config = smoke_config()
    config["protocol"] = {"dphi": 0.001, "max_overlap": 1e-6, "minimizer": "fire"}
    configfile = write_config(tmp_path / "c.yaml", config)
    result = run_snakemake(tmp_path, configfile, "-n", "-p",
                           "results/packings/cs/N6_Na0_mu0.01/seed0.nc")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "--dphi 0.001 --max-overlap 1e-06 --minimizer fire" in output
    assert "--threads 1" in output


def test_derived_rules_run_the_commands_of_their_base_rules(tmp_path):
    """fig1_validate, fig1_contacts and the speed-accuracy pack, validate and contacts
    rules are `use rule` copies of validate, contacts and pack: the same command lines on
    their own paths, with each arm's own seed, count and protocol."""
    from fricjam.stages.speed_accuracy import arm_seed

    result = run_snakemake(tmp_path, SMOKE, "-n", "-p", "figs/fig1.pdf",
                           "figs/speed_accuracy.pdf")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    damped = arm_seed(0, "damped", "ga", 48, 16, 0.001)
    strict = arm_seed(0, "strict", "cs", 48, 0, 0.1)
    arm = f"strict/cs/N48_Na0_mu0.1/seed{strict}.nc"
    for command in (
        "fricjam validate results/fig1/packings_ga.nc --rattler-rule constraints"
        " --eigen-tolerance 1e-12 --free-rotations exempt -o results/fig1/stability_ga.nc"
        " > logs/fig1/validate_ga.log 2>&1",
        "fricjam contacts results/fig1/packings_cs.nc results/fig1/stability_cs.nc"
        " --xi-split 0.5 -o results/fig1/contacts_cs.nc > logs/fig1/contacts_cs.log 2>&1",
        # a setting's own protocol and its cap on the count; the ga-only setting has no
        # cs job
        f"fricjam pack --model ga --N 48 --Na 16 --mu 0.001 --seed {damped} --count 16"
        f" --threads 1 --minimizer damped -o results/speed_accuracy/packings/damped/ga/"
        f"N48_Na16_mu0.001/seed{damped}.nc > logs/speed_accuracy/pack/damped/ga/"
        f"N48_Na16_mu0.001/seed{damped}.log 2>&1",
        f"fricjam pack --model cs --N 48 --Na 0 --mu 0.1 --seed {strict} --count 16"
        f" --threads 1 --vtol 1e-16 -o results/speed_accuracy/packings/{arm}",
        f"fricjam validate results/speed_accuracy/packings/{arm} --rattler-rule constraints"
        f" --eigen-tolerance 1e-12 --free-rotations exempt"
        f" -o results/speed_accuracy/stability/{arm}",
        f"fricjam contacts results/speed_accuracy/packings/{arm}"
        f" results/speed_accuracy/stability/{arm} --xi-split 0.5"
        f" -o results/speed_accuracy/contacts/{arm}",
    ):
        assert command in output, command
    assert "results/speed_accuracy/packings/damped/cs/" not in output
    assert output.count("fricjam speed-accuracy ensemble --study") == 1


def test_a_smaller_speed_accuracy_study_is_one_override(tmp_path):
    """--config 'speed_accuracy={scale: 0.25}' scales every arm's count (config/README.md);
    a bad override is refused naming the study file's key."""
    damped = "results/speed_accuracy/packings/damped/ga/N48_Na16_mu0.001/"
    result = run_snakemake(tmp_path, SMOKE, "-n", "-p", "figs/speed_accuracy.pdf",
                           "--config", "speed_accuracy={scale: 0.25}")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    line = next(line for line in output.splitlines()
                if "fricjam pack" in line and damped in line)
    assert " --count 4 " in line  # 16 * 0.25
    result = run_snakemake(tmp_path, SMOKE, "-n", "figs/speed_accuracy.pdf",
                           "--config", "speed_accuracy={scale: -1}")
    assert result.returncode != 0
    assert "Invalid" in result.stderr and "scale = -1" in result.stderr, result.stderr


def test_sliding_curves_use_the_protocol_geometry(tmp_path):
    """The sliding curves get every GA geometry reading of the packings: fricjam's default
    when the protocol has none (and the packings get no option for it), else its value."""
    result = run_snakemake(tmp_path, SMOKE, "-n", "-p", "results/fig1/slide_ga.csv",
                           "results/packings/ga/N6_Na16_mu0.01/seed0.nc")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    default = QuenchParameters()
    assert (f"--large-asperities {default.large_asperities} --ga-core {default.ga_core}"
            f" --large-asperity-size {default.large_asperity_size}"
            " -o results/fig1/slide_ga.csv") in output
    assert output.count("--ga-core") == output.count("--large-asperity-size") == 1
    config = smoke_config()
    config["protocol"] = {"large_asperities": "same_count", "ga_core": "inner"}
    result = run_snakemake(tmp_path, write_config(tmp_path / "c.yaml", config), "-n", "-p",
                           "results/fig1/slide_ga.csv")
    output = result.stdout + result.stderr
    assert "--large-asperities same_count --ga-core inner" in output, output


def test_side_studies_read_the_working_directory_copy_first(tmp_path):
    """config/<study>.yaml of the working directory, else the workflow's (config/README.md)."""
    targets = ("figs/stability.pdf", "figs/speed_accuracy.pdf")
    shipped = dry_run(tmp_path, SMOKE, *targets)
    assert shipped["speed_accuracy_pack"] == 76 and shipped["stability_friction"] == 3
    (tmp_path / "config").mkdir()
    write_config(tmp_path / "config" / "stability.yaml",
                 {"points": [{"model": "cs", "N": [6], "mu": [0.1]}],
                  "friction": {"Na": [16], "mu": [0.1]}})
    write_config(tmp_path / "config" / "speed_accuracy.yaml",
                 {"points": [{"model": "cs", "N": 6, "mu": [0.1]}],
                  "settings": {"strict": {}, "default": {}, "damped": {"models": ["ga"]}}})
    local = dry_run(tmp_path, SMOKE, *targets)
    assert local["speed_accuracy_pack"] == 2 and local["stability_friction"] == 1, local
    assert local["pack"] == 1 and local["validate"] == 1, local


# ------------------------------------------------------------------- DAG shape


def test_fig2_schedules_only_the_stages_it_needs(tmp_path):
    stats = dry_run(tmp_path, DEFAULT, "figs/fig2.pdf")
    assert set(stats) == STAGE_RULES | {"figure_fig2"}, stats
    # fig2 needs every aggregate file, so every packing
    full = dry_run(tmp_path, DEFAULT)
    assert stats["pack"] == full["pack"] and stats["aggregate"] == full["aggregate"]


def test_fig5_schedules_modes_and_response_only_where_needed(tmp_path):
    stats = dry_run(tmp_path, SMOKE, "figs/fig5.pdf")
    assert set(stats) == {"pack", "validate", "modes", "response", "aggregate_modes",
                          "figure_fig5"}, stats
    # smoke: main_N 12 -> ga N12 (2 mu) and frictionless N12; response at ga mu 0.01 and 1
    assert stats["modes"] == 3 and stats["response"] == 2 and stats["aggregate_modes"] == 2


def test_fig3_needs_only_the_main_size(tmp_path):
    stats = dry_run(tmp_path, SMOKE, "figs/fig3.pdf")
    assert set(stats) == STAGE_RULES | {"figure_fig3"}, stats
    # smoke: main_N 12 -> ga N12 (2 mu) and cs N12 (2 mu), one seed
    assert stats["pack"] == 4 and stats["aggregate"] == 2


def test_paths_use_percent_g_mu_and_zero_for_smooth_disks(tmp_path):
    config = smoke_config()
    config["studies"][1]["mu"] = [1e-5, 0.001, 10.0]
    configfile = write_config(tmp_path / "c.yaml", config)
    result = run_snakemake(tmp_path, configfile, "--summary")
    output = result.stdout
    assert result.returncode == 0, result.stderr
    for path in ("results/packings/ga/N6_Na16_mu1e-05/seed0.nc",
                 "results/packings/ga/N6_Na16_mu0.001/seed0.nc",
                 "results/packings/ga/N6_Na16_mu10/seed0.nc",
                 "results/packings/cs/N12_Na0_mu0.01/seed0.nc",
                 "results/packings/frictionless/N12_Na0_mu0/seed0.nc"):
        assert path in output, path


FAKE_FRICJAM = """#!/bin/sh
# stands in for fricjam: writes a placeholder at the path after -o and every --*-output
while [ $# -gt 0 ]; do
    case "$1" in
        -o|--*-output) mkdir -p "$(dirname "$2")" && echo placeholder > "$2" ;;
    esac
    shift
done
"""


@pytest.fixture
def fake_fricjam(tmp_path):
    """An environment whose PATH starts with a placeholder-writing `fricjam`."""
    bindir = tmp_path / "fakebin"
    bindir.mkdir()
    script = bindir / "fricjam"
    script.write_text(FAKE_FRICJAM)
    script.chmod(0o755)
    return {**os.environ, "PATH": f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}"}


def _completed_run(workdir, configfile, env):
    """Run the workflow with the placeholder fricjam, so outputs and metadata exist."""
    result = run_snakemake(workdir, configfile, "--cores", "2", env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert dry_run(workdir, configfile, env=env) == {}, "a completed run must have nothing to do"


def test_adding_a_mu_builds_only_the_new_point(tmp_path, fake_fricjam):
    base = smoke_config()
    base_file = write_config(tmp_path / "base.yaml", base)
    _completed_run(tmp_path, base_file, fake_fricjam)

    extended = copy.deepcopy(base)
    extended["studies"][1]["mu"].append(0.1)  # ga, N 6 and 12, Na 16
    extended_file = write_config(tmp_path / "extended.yaml", extended)
    stats = dry_run(tmp_path, extended_file, env=fake_fricjam)
    n_new = len(base["studies"][1]["N"]) * base["seeds"]
    assert stats["pack"] == stats["validate"] == stats["contacts"] == n_new, stats
    assert stats["aggregate"] == len(base["studies"][1]["N"])  # the two ga groups
    # the figures plotting a ga group are redrawn, the modes of the new point at the
    # main size (12) feed Fig. 5; nothing else runs (0.1 gets no response stage)
    assert set(stats) == (STAGE_RULES | FIGURE_RULES | MODE_RULES
                          | {"claims", "results_document", "all"}), stats
    assert stats["modes"] == base["seeds"] and stats["aggregate_modes"] == 1

    result = run_snakemake(tmp_path, extended_file, "-n", "-p", env=fake_fricjam)
    new_packs = re.findall(r"fricjam pack .*?-o (\S+)", result.stdout)
    assert sorted(new_packs) == sorted(
        f"results/packings/ga/N{N}_Na16_mu0.1/seed{s}.nc"
        for N in base["studies"][1]["N"] for s in range(base["seeds"]))
    aggregates = re.findall(r"fricjam aggregate .*?-o (\S+)", result.stdout)
    assert sorted(aggregates) == ["results/aggregate/ga/N12_Na16.nc",
                                  "results/aggregate/ga/N12_Na16_modes.nc",
                                  "results/aggregate/ga/N6_Na16.nc"]


def test_adding_a_seed_builds_only_the_new_seed(tmp_path, fake_fricjam):
    base = smoke_config()
    base_file = write_config(tmp_path / "base.yaml", base)
    _completed_run(tmp_path, base_file, fake_fricjam)
    more = copy.deepcopy(base)
    more["seeds"] = base["seeds"] + 1
    result = run_snakemake(tmp_path, write_config(tmp_path / "more.yaml", more), "-n", "-p",
                           env=fake_fricjam)
    assert result.returncode == 0, result.stderr
    new_packs = re.findall(r"fricjam pack .*?-o (\S+)", result.stdout)
    assert new_packs and all(p.endswith(f"/seed{base['seeds']}.nc") for p in new_packs)
    assert len(new_packs) == 10  # one per smoke point


def test_protocol_change_reruns_packings(tmp_path, fake_fricjam):
    base = smoke_config()
    _completed_run(tmp_path, write_config(tmp_path / "base.yaml", base), fake_fricjam)
    changed = copy.deepcopy(base)
    changed["protocol"] = {"dphi": 0.001}
    stats = dry_run(tmp_path, write_config(tmp_path / "changed.yaml", changed),
                    "--rerun-triggers", "mtime", "params", "input", env=fake_fricjam)
    assert stats.get("pack") == 10, stats


# ------------------------------------------------------------------- lint


def test_lint_is_clean(tmp_path):
    result = run_snakemake(tmp_path, SMOKE, "--lint", "text")
    output = result.stdout + result.stderr
    lints = [line.strip() for line in output.splitlines() if line.startswith("    * ")]
    if not (ROOT / "envs" / "fricjam.yaml").exists():
        # the rules name envs/fricjam.yaml only once it exists (common.smk: CONDA_ENV)
        lints = [lint for lint in lints
                 if not lint.startswith("* Specify a conda environment or container")]
    else:
        assert result.returncode == 0, output
    assert lints == [], output
    assert "Error" not in output, output


# ------------------------------------------------------------------- end to end


@pytest.mark.slow
def test_smoke_study_end_to_end(tmp_path):
    result = run_snakemake(tmp_path, SMOKE, "--cores", "2", "--show-failed-logs",
                           timeout=900)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-6000:]
    for name in ("fig1", "fig2", "fig3", "fig4", "fig5", "fig5_cs", "fig3_measured"):
        figure = tmp_path / "figs" / f"{name}.pdf"
        assert figure.exists() and figure.stat().st_size > 0, name
        assert figure.read_bytes().startswith(b"%PDF")
    # the claims table of the smoke study: missing points are named, not guessed
    from fricjam.stages.claims import read_csv

    rows = {r["claim"]: r for r in read_csv(tmp_path / "results" / "claims.csv")}
    assert rows["phi_low_friction_ga"]["verdict"] == "not resolved"
    assert rows["phi_low_friction_ga"]["note"] == "missing: ga N12 Na16 mu=0.001"
    assert rows["fig1_isostatic_ga"]["verdict"] in ("agrees", "disagrees")
    assert all(r["study"].startswith("smoke.yaml: 10 points") for r in rows.values())
    # every job left a log
    assert len(list((tmp_path / "logs" / "pack").rglob("*.log"))) == 10
    # a second run has nothing to do
    assert dry_run(tmp_path, SMOKE) == {}
    # the report embeds the three figures with their rendered captions
    result = run_snakemake(tmp_path, SMOKE, "--report", "report.html")
    assert result.returncode == 0, result.stdout + result.stderr
    html = (tmp_path / "report.html").read_text()
    assert "Paper&#39;s claim" in html or "Paper's claim" in html
    assert "N = 12" in html  # figures.main_N of the smoke config, rendered by Jinja
    assert "claims against this run" in html


@pytest.mark.slow
def test_a_small_speed_accuracy_study_end_to_end(tmp_path):
    """snakemake figs/speed_accuracy.pdf builds every arm through the standard stages,
    the ensemble table (one row per comparison and observable) and the figure."""
    from fricjam.stages.speed_accuracy import read_ensemble

    (tmp_path / "config").mkdir()
    write_config(tmp_path / "config" / "speed_accuracy.yaml", {
        "points": [{"model": "ga", "N": 6, "Na": 16, "mu": [0.1], "packings": 3},
                   {"model": "cs", "N": 6, "mu": [0.5], "packings": 3}],
        "settings": {"default": {}, "coarse": {"protocol": {"dphi": 0.01}}},
        "fidelity": {"smooth": {"model": "frictionless", "against": {"model": "ga", "Na": 16},
                                "N": 6, "mu": [0.1], "packings": 3}}})
    result = run_snakemake(tmp_path, SMOKE, "--cores", "2", "--show-failed-logs",
                           "figs/speed_accuracy.pdf", timeout=900)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-6000:]
    assert (tmp_path / "figs" / "speed_accuracy.pdf").read_bytes().startswith(b"%PDF")
    rows = read_ensemble(tmp_path / "results" / "speed_accuracy" / "ensemble.csv")
    # coarse: 6 observables at GA, 5 at CS (no nu); smooth against GA: 5 (no xi)
    assert len(rows) == 16
    assert {(r["setting"], r["model"]) for r in rows} == {
        ("coarse", "ga"), ("coarse", "cs"), ("smooth", "ga")}
    assert all(r["packings"] == 3 for r in rows)
    assert "## Every row" in (tmp_path / "results" / "speed_accuracy" / "ensemble.md").read_text()


# ------------------------------------------------------------------- studies of one's own

OWN_STUDIES = {
    "ga-only": ({"studies": [{"model": "ga", "N": [12], "Na": [16], "mu": [0.001]}],
                 "figures": {"main_N": 12}},
                ["figs/fig2.pdf: skipped, no cs point",
                 "figs/fig3.pdf: skipped, no cs point at N = 12 (figures: main_N)",
                 "figs/fig4.pdf: skipped, no cs point at N = 12 (figures: main_N)",
                 "figs/fig5_cs.pdf: skipped, no cs point at N = 12 (figures: main_N)"]),
    "cs-only": ({"studies": [{"model": "cs", "N": [12], "mu": [0.1]}],
                 "figures": {"main_N": 12}},
                ["figs/fig2.pdf: skipped, no ga point",
                 "figs/fig3.pdf: skipped, no ga point at N = 12 (figures: main_N)",
                 "figs/fig4.pdf: skipped, no ga point",
                 "figs/fig3_measured.pdf: skipped, no ga point at N = 12 (figures: main_N)",
                 "figs/fig5.pdf: skipped, no ga point at N = 12 (figures: main_N)",
                 "figs/fig5_cs.pdf: skipped, no ga point at N = 12 (figures: main_N)"]),
    "frictionless-only": ({"studies": [{"model": "frictionless", "N": [12]}],
                           "figures": {"main_N": 12}}, 6),
    "no-main-N": ({"studies": [{"model": "ga", "N": [12], "Na": [16], "mu": [0.1]},
                               {"model": "cs", "N": [12], "mu": [0.1]}]},
                  ["figs/fig3.pdf: skipped, no ga and no cs point at N = 48 "
                   "(figures: main_N)",
                   "figs/fig4.pdf: skipped, no cs point at N = 48 (figures: main_N)",
                   "figs/fig3_measured.pdf: skipped, no ga point at N = 48 (figures: main_N)",
                   "figs/fig5.pdf: skipped, no ga point at N = 48 (figures: main_N)",
                   "figs/fig5_cs.pdf: skipped, no ga and no cs point at N = 48 "
                   "(figures: main_N)"]),
}


@pytest.mark.parametrize("name", OWN_STUDIES)
def test_the_default_rule_builds_what_a_study_supports(tmp_path, name):
    """rule all asks for every figure the study's points can make and names each other
    one in a line; the stages, aggregates and claims of every point are built."""
    config, expected = OWN_STUDIES[name]
    result = run_snakemake(tmp_path, write_config(tmp_path / "c.yaml", config), "-n")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    skipped = [line for line in output.splitlines() if ": skipped, " in line]
    if isinstance(expected, int):
        assert len(skipped) == expected, skipped
    else:
        assert skipped == expected
    stats = job_stats(output)
    assert stats["claims"] == 1 and stats["aggregate"] >= 1 and stats["pack"] >= 1, stats
    made = {f"figs/{n}.pdf" for n in ("fig1", "fig2", "fig3", "fig4", "fig3_measured",
                                       "fig5", "fig5_cs")}
    for line in skipped:
        made.discard(line.split(":")[0])
    rules = {f"figure_{path[5:-4]}" for path in made}
    assert {rule for rule in stats if rule.startswith("figure_")} == rules


def test_asking_for_a_figure_the_study_cannot_make_is_one_line(tmp_path):
    config, _ = OWN_STUDIES["ga-only"]
    result = run_snakemake(tmp_path, write_config(tmp_path / "c.yaml", config), "-n",
                           "figs/fig5_cs.pdf")
    assert result.returncode != 0
    output = result.stdout + result.stderr
    assert "Traceback" not in output and "Exception" not in output, output
    tail = output.split("Building DAG of jobs...")[-1].strip().splitlines()
    assert tail == ["figs/fig5_cs.pdf: cannot be made from this config: no cs point at "
                    "N = 12 (figures: main_N)"], output
    assert ": skipped, " not in output  # the default rule was not asked for


@pytest.mark.slow
def test_a_ga_only_study_runs_to_completion(tmp_path):
    """A newcomer's GA-only study at N = 12 (README): every stage, the claims and the
    figures it supports."""
    config = {"packings_per_seed": 2, "studies": [
        {"model": "ga", "N": [12], "Na": [16], "mu": [0.001, 0.1]}], "figures": {"main_N": 12}}
    result = run_snakemake(tmp_path, write_config(tmp_path / "c.yaml", config), "--cores", "2",
                           timeout=900)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-6000:]
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "claims.html", "fig1.pdf", "fig3_measured.pdf", "fig5.pdf"]
    assert (tmp_path / "results" / "aggregate" / "ga" / "N12_Na16.nc").exists()
