"""Speed against accuracy on ensembles (fricjam.stages.speed_accuracy): the study plan, the
per-arm values of real small packings, the ensemble rows on constructed arms, the verb
and the figure."""

import json
import math
import os

import numpy as np
import pytest

import fricjam
from fricjam import io
from fricjam.cli import main
from fricjam.protocol import QuenchParameters, quench
from fricjam.stages import speed_accuracy as sa
from fricjam.stages.aggregate import aggregate
from fricjam.stages.contacts import contact_dataset
from fricjam.stages.validate import validate_packings

from helpers import assert_frame_is_table

RESOLUTION = {"phi": 0.005, "z_pp": 0.05, "rattler_fraction": 0.01, "p_xi_top": 0.02,
              "nu": 0.01, "lost_fraction": 0.05}


def study(**changes):
    """A completed study (the schema's defaults written out, as the workflow passes it)."""
    out = {
        "seed": 0, "scale": 1, "packings": 4, "default": "default", "alpha": 0.05,
        "resolution": dict(RESOLUTION),
        "points": [{"model": "ga", "N": 6, "Na": 16, "mu": [0.1], "packings": 4},
                   {"model": "cs", "N": 6, "mu": [0.5]},
                   {"model": "frictionless", "N": 6}],
        "settings": {
            "default": {"kind": "protocol", "models": ["ga", "cs", "frictionless"],
                        "max_packings": {}, "protocol": {}},
            "coarse": {"kind": "protocol", "models": ["ga", "cs", "frictionless"],
                       "max_packings": {"cs": 3}, "protocol": {"dphi": 0.01}},
            "skin_0": {"kind": "control", "models": ["ga"], "max_packings": {},
                       "protocol": {"asperity_skin": 0.0}},
        },
        "fidelity": {"smooth": {"model": "frictionless", "against": {"model": "ga", "Na": 16},
                                "N": 6, "mu": [0.1], "packings": 5}},
    }
    out.update(changes)
    return out


# ------------------------------------------------------------------ plan


def test_the_plan_has_one_independent_arm_per_setting_and_point():
    plan = sa.plan_study(study())
    keys = [arm.key for arm in plan.arms]
    assert len(keys) == len(set(keys))
    assert len({arm.seed for arm in plan.arms}) == len(plan.arms)  # no shared stream
    by_key = {arm.key: arm for arm in plan.arms}
    assert by_key[("coarse", "cs", 6, 0, 0.5)].packings == 3  # the setting's cap
    assert by_key[("default", "cs", 6, 0, 0.5)].packings == 4  # the study's count
    # the frictionless default arm serves its point (4) and the fidelity entry (5)
    assert by_key[("default", "frictionless", 6, 0, 0.0)].packings == 5
    assert ("skin_0", "cs", 6, 0, 0.5) not in by_key  # a ga-only setting
    kinds = sorted((c.name, c.kind, c.arm.model, c.reference.model) for c in plan.pairings)
    assert kinds == [("coarse", "protocol", "cs", "cs"),
                     ("coarse", "protocol", "frictionless", "frictionless"),
                     ("coarse", "protocol", "ga", "ga"),
                     ("skin_0", "control", "ga", "ga"),
                     ("smooth", "fidelity", "frictionless", "ga")]
    for c in plan.pairings:
        assert c.reference.setting == "default"
        if c.kind == "fidelity":  # frictionless disks against GA at the entry's mu_eff
            assert (c.arm.mu, c.reference.mu, c.reference.Na) == (0.0, 0.1, 16)
        else:  # the default arm of the same point
            assert c.reference.key[1:] == c.arm.key[1:]


def test_seeds_depend_on_the_arm_not_on_the_order_of_the_file():
    one = sa.plan_study(study())
    settings = dict(reversed(list(study()["settings"].items())))
    other = sa.plan_study(study(settings=settings, points=study()["points"][::-1]))
    assert {a.key: a.seed for a in one.arms} == {a.key: a.seed for a in other.arms}
    moved = sa.plan_study(study(seed=1))
    assert not set(a.seed for a in one.arms) & set(a.seed for a in moved.arms)
    arm = one.arms[0]
    assert arm.path("contacts") == (f"results/speed_accuracy/contacts/{arm.setting}/"
                                    f"{arm.model}/N6_Na{arm.Na}_mu{arm.mu:g}/seed{arm.seed}.nc")


def test_scale_multiplies_every_count_and_keeps_two():
    plan = sa.plan_study(study(scale=0.25))
    assert {a.packings for a in plan.arms} == {2}
    with pytest.raises(ValueError, match="default setting 'nope'"):
        sa.plan_study(study(default="nope"))


# ------------------------------------------------------------------ rows on constructed arms


def constructed(rng, n, shift=0.0, lost=0, model="ga"):
    kept = np.ones(n, bool)
    kept[:lost] = False
    values = {"kept": kept, "status": np.array(["ok"] * n, object),
              "cpu_time_s": np.full(n, 2.0), "n_force_evaluations": np.full(n, 1e5)}
    for name, (mean, spread) in {"phi": (0.8, 0.01), "z_pp": (3.5, 0.1),
                                 "rattler_fraction": (0.05, 0.02), "p_xi_top": (0.1, 0.03),
                                 "nu": (1.0, 0.005)}.items():
        values[name] = np.where(kept, rng.normal(mean, spread, n), np.nan)
    values["phi"] = values["phi"] + shift
    if model == "cs":
        values["nu"][:] = np.nan
    return values


def plan_of(*names, model="ga", n=6):
    ref = sa.Arm("default", model, n, 16 if model == "ga" else 0, 0.1, 1, 64)
    comparisons = tuple(sa.Pairing(name, kind, sa.Arm(name, model, n, ref.Na, 0.1, k + 2, 64),
                                      ref) for k, (name, kind) in enumerate(names))
    return sa.StudyPlan((ref,) + tuple(c.arm for c in comparisons), comparisons)


def test_rows_find_a_shift_and_call_an_equal_ensemble_same():
    rng = np.random.default_rng(0)
    plan = plan_of(("shifted", "protocol"), ("equal", "control"))
    values = {plan.arms[0].key: constructed(rng, 4000),
              plan.arms[1].key: constructed(rng, 4000, shift=0.003, lost=400),
              plan.arms[2].key: constructed(rng, 4000)}
    rows = sa.ensemble_rows(plan, values, RESOLUTION)
    assert [r["observable"] for r in rows[:6]] == list(sa.OBSERVABLES)
    assert set(rows[0]) == set(sa.COLUMNS)
    got = {(r["setting"], r["observable"]): r for r in rows}
    phi = got[("shifted", "phi")]
    assert phi["verdict"] == "differs" and phi["difference"] == pytest.approx(0.003, abs=5e-4)
    assert phi["ks_p"] < 1e-6 and phi["kept"] == 3600 and phi["packings"] == 4000
    assert got[("shifted", "lost_fraction")]["verdict"] == "differs"
    assert got[("shifted", "lost_fraction")]["lost_fraction"] == pytest.approx(0.1)
    assert all(got[("equal", name)]["verdict"] == "same" for name in sa.OBSERVABLES)
    assert all(r["p_holm"] >= r["p"] for r in rows)
    assert got[("equal", "phi")]["speedup"] == 1.0


def test_small_arms_are_not_resolved_and_observables_follow_the_models():
    rng = np.random.default_rng(1)
    plan = plan_of(("few", "protocol"), model="cs")
    values = {plan.arms[0].key: constructed(rng, 64, model="cs"),
              plan.arms[1].key: constructed(rng, 3, model="cs")}
    rows = sa.ensemble_rows(plan, values, RESOLUTION)
    assert "nu" not in {r["observable"] for r in rows}  # CS is not isostatic
    assert {r["verdict"] for r in rows if r["observable"] != "lost_fraction"} == {
        "not resolved"}
    with pytest.raises(ValueError, match="resolution: no value for the observable 'nu'"):
        sa.ensemble_rows(plan, values, {k: v for k, v in RESOLUTION.items() if k != "nu"})


# ------------------------------------------------------------------ real packings


def packing_file(path, model, mu, na, count, seed, **protocol):
    params = QuenchParameters(**protocol)
    packings = [quench(model, 6, mu, na, np.random.default_rng(s), params)
                for s in np.random.SeedSequence(seed).spawn(count)]
    io.write_packings(path, packings, {"model": model, "Na": na, "mu": mu, "seed": seed},
                      params=params)
    return io.read_packings(path)


def write_arm(root, arm, protocol):
    paths = {stage: root / arm.path(stage) for stage in ("packings", "stability", "contacts")}
    for path in paths.values():
        path.parent.mkdir(parents=True, exist_ok=True)
    ds = packing_file(paths["packings"], arm.model, arm.mu, arm.Na, arm.packings, arm.seed,
                      **protocol)
    stability = validate_packings(ds)
    io.write_dataset(paths["stability"], stability)
    io.write_dataset(paths["contacts"], contact_dataset(ds, stability))


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("speed_accuracy")
    config = study()
    for arm in sa.plan_study(config).arms:
        write_arm(root, arm, config["settings"][arm.setting]["protocol"])
    return root, config


def test_arm_values_are_the_aggregate_stage_values_of_kept_packings(study_dir):
    root, config = study_dir
    arm = next(a for a in sa.plan_study(config).arms if a.model == "ga")
    packings = io.read_packings(root / arm.path("packings"))
    contacts = io.read_packings(root / arm.path("contacts"))
    values = sa.arm_values(packings, contacts)
    agg = aggregate([contacts]).isel(mu=0)
    assert values["kept"].sum() == int(agg["n_included"])
    for name in ("phi", "z_pp", "rattler_fraction", "p_xi_top", "nu"):
        assert np.nanmean(values[name]) == pytest.approx(float(agg[f"{name}_mean"]),
                                                         rel=1e-12), name
    np.testing.assert_array_equal(values["cpu_time_s"], packings["cpu_time_s"].values)
    with pytest.raises(ValueError, match="differ in their number of packings"):
        sa.arm_values(packings.isel(packing=[0]), contacts)


def test_the_verb_writes_the_table_the_summary_and_the_figure(study_dir, monkeypatch, capsys):
    root, config = study_dir
    monkeypatch.chdir(root)
    out = root / "ensemble.csv"
    code = main(["speed-accuracy", "ensemble", "--study", json.dumps(config), "-o", str(out),
                 "--summary", str(root / "ensemble.md")])
    assert code == 0
    rows = sa.read_ensemble(out)
    plan = sa.plan_study(config)
    observables = {"ga": 6, "cs": 5, "frictionless": 5}  # no nu for CS, no xi for smooth
    assert len(rows) == sum(observables[c.arm.model] if c.kind != "fidelity" else 5
                            for c in plan.pairings)
    assert {r["verdict"] for r in rows} <= set(("differs", "same", "not resolved"))
    text = (root / "ensemble.md").read_text()
    assert "study hash" in text and "| phi | coarse |" in text
    assert "| difference ± se |" in text
    assert_frame_is_table(fricjam.speed_accuracy(config, root=root), rows)
    readme = root / "README.md"
    readme.write_text("intro\n<!-- speed-accuracy:begin -->\nold\n<!-- speed-accuracy:end -->"
                      "\nrest\n")
    assert main(["speed-accuracy", "report", str(out), "--into", str(readme),
                 "--source", "run of today"]) == 0
    updated = readme.read_text()
    assert updated.startswith("intro\n<!-- speed-accuracy:begin -->\nrun of today\n")
    assert "old" not in updated and updated.endswith("<!-- speed-accuracy:end -->\nrest\n")
    assert main(["speed-accuracy", "report", str(out), "--brief"]) == 0
    assert "- Null controls: " in capsys.readouterr().out
    assert main(["speed-accuracy", "figure", str(out), "-o", str(root / "sa.pdf")]) == 0
    assert (root / "sa.pdf").stat().st_size > 1000
    capsys.readouterr()


def test_the_verb_names_a_missing_arm_and_a_bad_study(study_dir, monkeypatch, capsys):
    root, config = study_dir
    monkeypatch.chdir(root)
    extra = study(points=study()["points"] + [{"model": "ga", "N": 8, "Na": 16, "mu": [1.0]}])
    assert main(["speed-accuracy", "ensemble", "--study", json.dumps(extra),
                 "-o", "x.csv"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such file: results/speed_accuracy/packings/" in err[0]
    assert main(["speed-accuracy", "ensemble", "--study", json.dumps(extra), "--available",
                 "-o", "part.csv", "--summary", "part.md"]) == 0
    rows = sa.read_ensemble(root / "part.csv")  # the extra point's arms are all missing
    assert len(rows) == 6 + 6 + 5 + 5 + 5 and {r["N"] for r in rows} == {6}
    assert "partial: 5 of 7 comparisons, 3 arms missing" in (root / "part.md").read_text()
    assert_frame_is_table(fricjam.speed_accuracy(extra, root=root, available=True), rows)
    with pytest.raises(ValueError, match="arm coarse ga N=8 Na=16 mu=1: no such file"):
        fricjam.speed_accuracy(extra, root=root)
    capsys.readouterr()
    assert main(["speed-accuracy", "ensemble", "--study", "{", "-o", "x.csv"]) == 2
    assert "argument --study: not JSON text" in capsys.readouterr().err
    assert not os.path.exists(root / "x.csv")
    readme = root / "plain.md"
    readme.write_text("no markers\n")
    assert main(["speed-accuracy", "report", str(root / "ensemble.csv"), "--into",
                 str(readme)]) == 2
    assert "argument --into:" in capsys.readouterr().err
    assert readme.read_text() == "no markers\n"


def test_cheapest_same_counts_verdicts_per_setting():
    rows = [{"observable": "phi", "kind": "protocol", "setting": s, "verdict": v,
             "speedup": x, "packings": 64}
            for s, v, x in (("a", "same", 2.0), ("a", "same", 3.0), ("b", "differs", 5.0),
                            ("b", "same", 4.0))]
    rows.append({"observable": "phi", "kind": "fidelity", "setting": "m", "verdict":
                 "not resolved", "speedup": math.nan, "packings": 64})
    entries = {e["name"]: e for e in sa.cheapest_same(rows)}
    assert (entries["a"]["same"], entries["a"]["speedup_min"], entries["a"]["speedup_max"]) \
        == (2, 2.0, 3.0)
    assert entries["b"]["differs"] == 1 and entries["m"]["group"] == "models"
    text = sa.summary_markdown(rows)
    assert "- phi, settings: a (x2)" in text and "- phi, simpler models: none" in text
    brief = sa.brief_markdown(rows)
    assert "- <phi_J>: same everywhere: a; differs: b (1 of 2)." in brief


def test_lost_shares_list_every_arm_once():
    base = {"observable": "lost_fraction", "model": "ga", "Na": 16, "mu": 0.1,
            "reference_mean": 0.0, "reference_packings": 128}
    rows = [dict(base, setting="fast", kind="protocol", arm_model="ga", arm_Na=16,
                 mean=0.25, packings=64),
            dict(base, setting="Na_8", kind="fidelity", arm_model="ga", arm_Na=8,
                 mean=0.5, packings=4),
            dict(base, observable="phi", setting="x", kind="protocol", arm_model="ga",
                 arm_Na=16, mean=0.8, packings=64)]
    shares = sa.lost_shares(rows)
    assert [(a["setting"], a["Na"], a["lost"], a["packings"]) for a in shares] == [
        ("Na_8", 8, 2, 4), ("default", 16, 0, 128), ("fast", 16, 16, 64)]


def test_same_everywhere_needs_every_observable_and_point():
    rows = [{"observable": o, "kind": "protocol", "setting": s, "verdict": v, "speedup": 2.0,
             "packings": n}
            for s, v, n in (("fast", "same", 300), ("risky", "not resolved", 300),
                            ("small", "same", 64))
            for o in ("phi", "z_pp")]
    assert sa.same_everywhere(rows) == [("fast", 300, 2.0), ("small", 64, 2.0)]
    text = sa.summary_markdown(rows)
    assert "offered for large studies: fast (x2)." in text


def test_a_plan_whose_arms_would_share_a_seed_is_refused(monkeypatch):
    monkeypatch.setattr(sa, "arm_seed", lambda *key: 7)
    with pytest.raises(ValueError, match="seed: two arms get one root seed"):
        sa.plan_study(study())
