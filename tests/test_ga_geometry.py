"""Readings of the GA geometry (fricjam.stages.ga_geometry): the study plan, the arm rows
of real small packings, the statements judged on constructed rows, the verb, the figure
and the workflow's plan of the study."""

import json
import math

import pytest
import yaml

from fricjam import io
from fricjam.cli import main
from fricjam.protocol import QuenchParameters
from fricjam.stages import ga_geometry as gg
from fricjam.stages.aggregate import aggregate
from fricjam.stages.contacts import contact_dataset
from fricjam.stages.pack import pack_batch
from fricjam.stages.speed_accuracy import arm_seed
from fricjam.stages.validate import validate_packings

from helpers import ROOT, SMOKE, SNAKEFILE, SNAKEMAKE


def study(**changes):
    """A completed study of today's protocol fields (the schema's defaults written out)."""
    out = {
        "seed": 0, "scale": 1, "packings": 3, "cs_reference_mu": [],
        "points": [{"model": "ga", "N": [6], "Na": [16], "mu": [0.1, 10]},
                   {"model": "ga", "N": [8], "Na": [16], "mu": [10], "packings": 2},
                   {"model": "cs", "N": [6], "mu": [0.1, 10], "packings": 2}],
        "readings": {"similar": {"protocol": {}},
                     "same_count": {"protocol": {"large_asperities": "same_count"}}},
    }
    out.update(changes)
    return out


# ------------------------------------------------------------------ plan


def test_every_reading_at_every_ga_point_and_one_reference_arm_per_cs_point():
    arms = gg.plan_study(study())
    keys = [arm.key for arm in arms]
    assert len(keys) == len(set(keys)) == 2 * 3 + 2
    assert {a.reading for a in arms if a.model == "cs"} == {gg.REFERENCE}
    assert len({arm.seed for arm in arms}) == len(arms)  # no shared stream
    by_key = {arm.key: arm for arm in arms}
    assert by_key[("same_count", "ga", 6, 16, 10.0)].packings == 3  # the study's count
    assert by_key[("similar", "ga", 8, 16, 10.0)].packings == 2  # the point's count
    assert by_key[(gg.REFERENCE, "cs", 6, 0, 0.1)].packings == 2
    arm = by_key[("similar", "ga", 6, 16, 0.1)]
    assert arm.seed == arm_seed(0, "similar", "ga", 6, 16, 0.1)
    assert arm.path("contacts") == (f"results/ga_geometry/contacts/similar/ga/N6_Na16_mu0.1/"
                                    f"seed{arm.seed}.nc")
    assert gg.reading_protocol(study(), "same_count") == {"large_asperities": "same_count"}
    assert gg.reading_protocol(study(), gg.REFERENCE) == {}


def test_seeds_follow_the_arm_and_scale_multiplies_every_count():
    one = {a.key: a.seed for a in gg.plan_study(study())}
    readings = dict(reversed(list(study()["readings"].items())))
    other = gg.plan_study(study(readings=readings, points=study()["points"][::-1]))
    assert one == {a.key: a.seed for a in other}
    moved = {a.key: a.seed for a in gg.plan_study(study(seed=1))}
    assert not set(one.values()) & set(moved.values())
    assert {a.packings for a in gg.plan_study(study(scale=0.25))} == {2}
    assert {a.packings for a in gg.plan_study(study(scale=4))} == {8, 12}


def test_cs_reference_mu_adds_cs_arms_at_the_cs_sizes():
    arms = gg.plan_study(study(cs_reference_mu=[1.45]))
    extra = [a for a in arms if a.mu == 1.45]
    assert [(a.reading, a.model, a.N, a.packings) for a in extra] == [
        (gg.REFERENCE, "cs", 6, 3)]
    with pytest.raises(ValueError, match="cs_reference_mu: no cs point"):
        gg.plan_study(study(cs_reference_mu=[1.45], points=study()["points"][:1]))
    with pytest.raises(ValueError, match="'reference' names the arms"):
        gg.plan_study(study(readings={"reference": {"protocol": {}}}))


def test_the_shipped_study_plans_every_reading_with_the_session_counts():
    shipped = yaml.safe_load((ROOT / "config" / "ga_geometry.yaml").read_text())
    arms = gg.plan_study(shipped)
    readings = set(shipped["readings"])
    assert len(readings) == 9
    ga = [a for a in arms if a.model == "ga"]
    assert len(ga) == 9 * 4
    counts = {(a.N, a.Na, a.mu, a.packings) for a in ga}
    assert counts == {(48, 16, mu, 64 if mu == 10 else 32) for mu in (0.1, 1, 3.16228, 10)}
    assert {(a.mu, a.packings) for a in arms if a.model == "cs"} == {
        (0.1, 32), (1, 32), (1.45, 32), (3.16228, 32), (10, 64)}
    # every arm relaxes with the FIRE step that deep grooves need
    for reading in [gg.REFERENCE, *readings]:
        assert gg.reading_protocol(shipped, reading)["fire_max_resets"] == 10


def test_a_reading_overrides_the_study_protocol():
    both = study(protocol={"dphi": 0.01, "large_asperities": "similar"})
    assert gg.reading_protocol(both, "same_count") == {"dphi": 0.01,
                                                       "large_asperities": "same_count"}
    assert gg.reading_protocol(both, gg.REFERENCE) == both["protocol"]


# ------------------------------------------------------------------ arm rows of real packings


@pytest.fixture(scope="module")
def arm_files(tmp_path_factory):
    """Packing and contacts datasets of a GA arm (N = 6, 4 packings) and a CS arm."""
    root = tmp_path_factory.mktemp("ga_geometry")
    out = {}
    for model, na in (("ga", 16), ("cs", 0)):
        packings = pack_batch(model, 6, 10.0, na, 3, 4, QuenchParameters(dphi=0.01))
        stability = validate_packings(packings)
        contacts = contact_dataset(packings, stability)
        for stage, ds in (("packings", packings), ("contacts", contacts)):
            io.write_dataset(root / f"{stage}_{model}.nc", ds)
        out[model] = (io.read_packings(root / f"packings_{model}.nc"),
                      io.read_packings(root / f"contacts_{model}.nc"))
    return out


def test_arm_row_is_the_aggregate_of_the_kept_packings(arm_files):
    packings, contacts = arm_files["ga"]
    row = gg.arm_row(packings, contacts, "similar")
    assert list(row) == list(gg.COLUMNS)
    agg = aggregate([contacts]).isel(mu=0)
    assert row["kept"] == int(agg["n_included"])
    assert row["packings"] == 4 and row["lost"] + row["unstable"] + row["kept"] == 4
    for name in ("phi", "z_pp", "rattler_fraction", "nu", "single_per_particle"):
        if row["kept"]:
            assert row[f"{name}_mean"] == pytest.approx(float(agg[f"{name}_mean"]),
                                                        rel=1e-12), name
    kept = (io.status_names(contacts) == "ok") & (contacts["mechanically_stable"].values == 1)
    if kept.any():
        assert row["phi_outer_mean"] == pytest.approx(
            float(packings["phi_outer"].values[kept].mean()), rel=1e-12)
        assert row["phi_outer_mean"] > row["phi_mean"]  # outer disks cover the grooves
    assert row["measured_mu_eff_small_small"] == packings.attrs[
        "measured_mu_eff_small_small"]
    assert 0 < row["measured_mu_eff_large_large"] < 10
    assert row["cpu_s_median"] > 0 and row["force_evaluations_mean"] > 0
    cs = gg.arm_row(*arm_files["cs"], gg.REFERENCE)
    assert math.isnan(cs["measured_mu_eff_small_small"]) and math.isnan(cs["nu_mean"])


def test_shares_count_lost_and_unstable_packings_with_wilson_errors(arm_files):
    packings, contacts = arm_files["ga"]
    contacts = contacts.copy()
    stable = contacts["mechanically_stable"].values.copy()
    stable[0] = 0  # one converged packing made unstable
    contacts["mechanically_stable"].values[:] = stable
    status = io.status_names(contacts)
    row = gg.arm_row(packings, contacts, "similar")
    lost = int((status != "ok").sum())
    assert row["lost"] == lost and row["lost_share"] == lost / 4
    unstable = int(((status == "ok") & (stable == 0)).sum())
    assert row["unstable"] == unstable >= 1
    assert row["unstable_share"] == unstable / (4 - lost)
    # the Wilson interval's half-width in standard errors: not 0 at 0 of n
    assert row["lost_share_sem"] > 0
    with pytest.raises(ValueError, match="differ in their number of packings"):
        gg.arm_row(packings.isel(packing=[0]), contacts, "similar")


# ------------------------------------------------------------------ statements


def row(reading, model="ga", N=48, Na=16, mu=10.0, **values):
    """A constructed table row: GA near the paper's values, CS 1% and 5% below."""
    out = {c: math.nan for c in gg.COLUMNS}
    out.update(reading=reading, model=model, N=float(N), Na=float(Na), mu=mu,
               packings=64.0, kept=64.0, lost=0.0, lost_share=0.0, lost_share_sem=0.014,
               unstable=0.0, unstable_share=0.0, unstable_share_sem=0.007,
               phi_mean=0.8, phi_sem=0.0005, z_pp_mean=3.15, z_pp_sem=0.005, nu_mean=1.0,
               nu_sem=0.002, single_per_particle_mean=0.05, single_per_particle_sem=0.01)
    if model == "ga":
        out.update(measured_mu_eff_small_small=mu, measured_mu_eff_small_large=mu,
                   measured_mu_eff_large_large=mu)
    else:
        out.update(reading=gg.REFERENCE, Na=0.0, phi_mean=0.8 / 1.01, z_pp_mean=3.0,
                   nu_mean=math.nan)
    out.update(values)
    return out


def judged(rows):
    return {(c.statement, c.reading): c for c in gg.cells(rows)}


def test_a_reading_that_matches_the_paper_agrees_everywhere():
    rows = [row("good", mu=mu) for mu in (0.1, 10.0)] + [row("", model="cs")]
    got = judged(rows)
    for sid in ("S1", "S2a", "S2b", "S3", "S4", "S5", "S6", "S7"):
        assert got[(sid, "good")].verdict == "agrees", got[(sid, "good")]
    assert got[("S4", "good")].value == pytest.approx(0.01)
    assert got[("S1", "good")].error == 0.0 and got[("S1", "good")].points == 2
    assert got[("S8", "good")].verdict == ""  # reported, not judged
    assert got[("S4m", "good")].verdict == "agrees"  # measured = nominal: CS at mu 10


def test_the_worst_point_decides_and_a_wide_error_is_not_resolved():
    rows = [row("capped", mu=0.1), row("capped", mu=10.0, measured_mu_eff_small_small=1.45,
                                        phi_mean=0.78),
            row("noisy", phi_sem=0.01), row("", model="cs"), row("", model="cs", mu=1.45)]
    got = judged(rows)
    s1 = got[("S1", "capped")]
    assert s1.verdict == "disagrees" and s1.value == pytest.approx(0.145)
    assert s1.point == "N 48, Na 16, mu 10"
    assert got[("S4", "capped")].verdict == "disagrees"
    # the CS arm at the measured friction, 1.45, is found; without it: not resolved
    assert got[("S4m", "capped")].verdict == "disagrees" and not got[("S4m", "capped")].note
    alone = judged(rows[:-1])[("S4m", "capped")]
    assert alone.verdict == "not resolved"
    assert alone.note == "missing: no cs arm at N = 48, mu = 1.45"
    assert got[("S4", "noisy")].verdict == "not resolved"
    table = gg.statements(rows)
    assert [r["statement"] for r in table] == [s.id for s in gg.STATEMENTS]
    assert list(table[0])[3:] == ["capped", "noisy"]
    # the sliding test is exact: no error shown
    assert table[0]["capped"] == "0.145: disagrees (N 48, Na 16, mu 10)"
    markdown = gg.statements_markdown(table)
    assert markdown.splitlines()[0].startswith("| statement | paper | test | capped |")
    assert "0.000 ± 0.014 (N 48, Na 16, mu 10)" in markdown  # a share and its error


# ------------------------------------------------------------------ verb and figure


def test_the_verb_writes_table_statements_and_figure(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    config = study(points=[{"model": "ga", "N": [6], "Na": [16], "mu": [10]},
                           {"model": "cs", "N": [6], "mu": [10]}], packings=2)
    for arm in gg.plan_study(config):
        params = QuenchParameters(dphi=0.01, **gg.reading_protocol(config, arm.reading))
        packings = pack_batch(arm.model, arm.N, arm.mu, arm.Na, arm.seed, arm.packings,
                              params)
        stability = validate_packings(packings)
        for stage, ds in (("packings", packings),
                          ("contacts", contact_dataset(packings, stability))):
            (tmp_path / arm.path(stage)).parent.mkdir(parents=True, exist_ok=True)
            io.write_dataset(tmp_path / arm.path(stage), ds)
    assert main(["ga-geometry", "table", "--study", json.dumps(config),
                 "-o", "table.csv"]) == 0
    rows = gg.read_table(tmp_path / "table.csv")
    assert [(r["reading"], r["model"]) for r in rows] == [
        (gg.REFERENCE, "cs"), ("same_count", "ga"), ("similar", "ga")]
    assert main(["ga-geometry", "statements", "table.csv", "--markdown", "s.md",
                 "-o", "s.csv"]) == 0
    assert "| S1 |" in (tmp_path / "s.md").read_text()
    assert main(["ga-geometry", "figure", "table.csv", "-o", "f.pdf"]) == 0
    assert (tmp_path / "f.pdf").read_bytes().startswith(b"%PDF")
    # every file is checked before any is read: a missing one names its arm
    (tmp_path / gg.plan_study(config)[0].path("contacts")).unlink()
    capsys.readouterr()
    assert main(["ga-geometry", "table", "--study", json.dumps(config), "-o", "t.csv"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fricjam: error: argument --study: arm reference cs N=6")
    assert not (tmp_path / "t.csv").exists()


@pytest.mark.parametrize("args, message", [
    (["table", "--study", "[", "-o", "t.csv"], "argument --study: not JSON text"),
    (["table", "--study", "{}", "-o", "t.csv"], "argument --study: KeyError('readings')"),
    (["statements", "nope.csv", "-o", "s.csv"], "argument CSV: no such file: nope.csv"),
    (["statements", "bad.csv", "-o", "s.csv"], "argument CSV: bad.csv is not a ga-geometry"),
    (["figure", "empty.csv", "-o", "f.pdf"], "argument CSV: empty.csv has no rows"),
    (["figure", "cs.csv", "-o", "f.pdf"], "argument CSV: the table has no arm with"),
    (["statements", "cs.csv", "-o", "s.csv"], "argument CSV: the table has no arm with"),
])
def test_bad_arguments_are_one_line_naming_the_argument(tmp_path, monkeypatch, capsys, args,
                                                        message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    io.write_rows(tmp_path / "empty.csv", [], gg.COLUMNS)
    io.write_rows(tmp_path / "cs.csv", [row("", model="cs")], gg.COLUMNS)
    assert main(["ga-geometry", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fricjam: error: {message}"), err
    assert err.count("\n") == 1


# ------------------------------------------------------------------ workflow


needs_snakemake = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")


def snakemake(workdir, *args):
    import subprocess

    return subprocess.run([SNAKEMAKE, "-s", str(SNAKEFILE), "--directory", str(workdir),
                           "--configfile", str(SMOKE), *args], capture_output=True,
                          text=True, timeout=300, cwd=workdir)


@needs_snakemake
def test_the_workflow_plans_every_arm_with_its_reading_protocol(tmp_path):
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "ga_geometry.yaml").write_text(yaml.safe_dump(study()))
    result = snakemake(tmp_path, "-n", "-p", "figs/ga_geometry.pdf",
                       "results/ga_geometry/statements.md")
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    packs = [line for line in output.splitlines() if "fricjam pack " in line]
    assert len(packs) == 8
    same = [line for line in packs if "/same_count/" in line]
    assert len(same) == 3 and all("--large-asperities same_count" in line for line in same)
    assert not any("--large-asperities" in line for line in packs if "/same_count/" not in line)
    arm = gg.plan_study(study())[0]
    assert any(f" --seed {arm.seed} --count {arm.packings} " in line and
               arm.path("packings") in line for line in packs)
    for command in ("fricjam ga-geometry table --study", "fricjam ga-geometry statements",
                    "fricjam ga-geometry figure"):
        assert output.count(command) == 1, command


@needs_snakemake
def test_a_refused_study_file_stops_only_its_own_targets(tmp_path):
    (tmp_path / "config").mkdir()
    bad = study(readings={"x": {"protocol": {"no_such_field": 1}}})
    (tmp_path / "config" / "ga_geometry.yaml").write_text(yaml.safe_dump(bad))
    assert snakemake(tmp_path, "-n", "results/packings/ga/N6_Na16_mu0.01/seed0.nc"
                     ).returncode == 0
    result = snakemake(tmp_path, "-n", "figs/ga_geometry.pdf")
    assert result.returncode != 0
    assert "Invalid config/ga_geometry.yaml: readings.x.protocol.no_such_field" in \
        result.stderr, result.stderr


@needs_snakemake
def test_the_shipped_study_plans_once_the_protocol_schema_lists_its_keys(tmp_path):
    """The shipped readings name protocol fields; with every one of them in the main
    schema's protocol section (a copy of the workflow), the whole study plans."""
    import shutil

    copy = tmp_path / "workflow_copy"
    copy.mkdir()
    for name in ("Snakefile", "config", "workflow", "envs"):
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, copy / name)
        elif source.exists():
            shutil.copy(source, copy / name)
    schema_path = copy / "workflow" / "schemas" / "config.schema.yaml"
    schema = yaml.safe_load(schema_path.read_text())
    known = schema["properties"]["protocol"]["properties"]
    shipped = yaml.safe_load((ROOT / "config" / "ga_geometry.yaml").read_text())
    for reading in shipped["readings"].values():
        for key, value in reading["protocol"].items():
            known.setdefault(key, {"type": "string"})
    schema_path.write_text(yaml.safe_dump(schema, sort_keys=False))
    import subprocess

    result = subprocess.run([SNAKEMAKE, "-s", str(copy / "Snakefile"), "--directory",
                             str(copy), "--configfile", str(copy / "config" / "smoke.yaml"),
                             "-n", "figs/ga_geometry.pdf"], capture_output=True, text=True,
                            timeout=300, cwd=copy)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-3000:]
    counts = {line.split()[0]: line.split()[1] for line in output.splitlines()
              if line.startswith("ga_geometry_") and len(line.split()) == 2}
    assert counts["ga_geometry_pack"] == str(len(gg.plan_study(shipped))), counts


def test_the_schema_completes_a_study_and_refuses_the_reserved_reading_name():
    from fricjam.configuration import ConfigError, validate_config

    schema = ROOT / "workflow" / "schemas" / "ga_geometry.schema.yaml"
    completed = validate_config({"points": study()["points"],
                                 "readings": {"plain": {}}}, schema)
    assert (completed["seed"], completed["scale"], completed["packings"]) == (0, 1, 64)
    assert completed["cs_reference_mu"] == [] and completed["readings"]["plain"] == {
        "protocol": {}}
    with pytest.raises(ConfigError, match="'reference' names the arms without asperities"):
        validate_config({"points": study()["points"], "readings": {"reference": {}}}, schema)
    with pytest.raises(ConfigError, match=r"readings.x.protocol.dphi = 0"):
        validate_config({"points": study()["points"],
                         "readings": {"x": {"protocol": {"dphi": 0}}}}, schema)


def test_the_report_lists_the_statements_and_every_arm(tmp_path, capsys):
    rows = [row("good", mu=mu) for mu in (0.1, 10.0)] + [row("", model="cs")]
    text = gg.report_markdown(rows)
    assert "| S4 |" in text and "0.01000 ± 0.00090: agrees (N 48, Na 16, mu 10)" in text
    arms = gg.arms_markdown(rows)
    assert len(arms.splitlines()) == 2 + len(rows)
    assert "| good | ga | 48 | 16 | 10 | 64 / 64 |" in arms
    assert "0.80000 ± 0.00050" in arms  # <phi_J> to the digits of its error
    table = tmp_path / "table.csv"
    io.write_rows(table, rows, gg.COLUMNS)
    doc = tmp_path / "doc.md"
    doc.write_text("a\n<!-- ga-geometry:begin -->\nold\n<!-- ga-geometry:end -->\nb\n")
    assert main(["ga-geometry", "report", str(table), "--into", str(doc),
                 "--source", "run of today"]) == 0
    written = doc.read_text()
    assert written.startswith("a\n<!-- ga-geometry:begin -->\nrun of today\n")
    assert "old" not in written and "| good | ga |" in written and written.endswith("b\n")
    assert main(["ga-geometry", "report", str(table), "--brief"]) == 0
    assert "| good | ga |" not in capsys.readouterr().out
