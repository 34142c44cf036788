"""The finite-size study (fricjam.stages.finite_size): the power-law fit against slow
references, the bootstrap against the linear error formula, the fits of ensembles drawn
from a known law, the per-point and GA-CS tables, the claims at N -> inf, and the verb on
real small packings."""

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from fricjam import io
from fricjam.cli import main
from fricjam.protocol import QuenchParameters
from fricjam.stages import claims
from fricjam.stages import finite_size as fs
from fricjam.stages import finite_size_report as report
from fricjam.stages.contacts import contact_dataset
from fricjam.stages.pack import pack_batch
from fricjam.stages.validate import validate_packings

from helpers import assert_frame_is_table

SIZES = np.array([24, 48, 96, 192, 384.0])


def law(n, q, a, w):
    return q - a * n ** -w


def reference_fixed(n, y, se, w):
    """(q_inf, A) by lstsq on the rows scaled by 1/se: the textbook weighted fit."""
    design = np.column_stack([np.ones_like(n), -n ** -w]) / se[:, None]
    (q, a), *_ = np.linalg.lstsq(design, y / se, rcond=None)
    return q, a


def chi2(n, y, se, q, a, w):
    return float(np.sum(((y - law(n, q, a, w)) / se) ** 2))


# ------------------------------------------------------------------ the fit


def test_a_noiseless_law_is_recovered_with_w_fixed_and_free():
    se = np.full(SIZES.size, 1e-3)
    y = law(SIZES, 0.842, 0.31, 0.7)
    fit = fs.PowerFit(SIZES, se)
    q, a, w, c = fit.fit(y, 0.7)
    assert (q, a) == pytest.approx((0.842, 0.31), abs=1e-12) and c < 1e-20
    q, a, w, c = fit.fit(y)
    assert (q, a, w) == pytest.approx((0.842, 0.31, 0.7), rel=1e-5)


@pytest.mark.parametrize("seed", range(5))
def test_the_fits_match_slow_references_on_noisy_data(seed):
    rng = np.random.default_rng(seed)
    se = rng.uniform(5e-4, 3e-3, SIZES.size)
    y = law(SIZES, 0.84, 0.3, 0.6) + rng.normal(0, se)
    fit = fs.PowerFit(SIZES, se)
    q, a, _, _ = fit.fit(y, 0.6)
    assert (q, a) == pytest.approx(reference_fixed(SIZES, y, se, 0.6), rel=1e-9)
    # w free: no worse than scipy's nonlinear least squares from the true parameters
    q, a, w, c = fit.fit(y)
    popt, _ = curve_fit(law, SIZES, y, p0=(0.84, 0.3, 0.6), sigma=se, absolute_sigma=True,
                        bounds=([0, -10, fs.W_GRID[0]], [2, 10, fs.W_GRID[-1]]))
    assert c == pytest.approx(chi2(SIZES, y, se, q, a, w), rel=1e-9)
    assert c <= chi2(SIZES, y, se, *popt) * (1 + 1e-6) + 1e-12


def test_bootstrap_replicates_fit_each_replicate():
    rng = np.random.default_rng(3)
    se = np.full(SIZES.size, 1e-3)
    many = law(SIZES, 0.84, 0.3, 0.7) + rng.normal(0, 1e-3, (7, SIZES.size))
    fit = fs.PowerFit(SIZES, se)
    q, a, w, c = fit.fit(many)
    for k in range(7):
        q_k, a_k, w_k, _ = fit.fit(many[k])
        assert w[k] == pytest.approx(w_k, abs=0.02)  # grid spacing against the refined fit
    q_fixed, a_fixed, _, _ = fit.fit(many, np.full(7, 0.7))
    for k in range(7):
        assert q_fixed[k] == pytest.approx(fit.fit(many[k], 0.7)[0], rel=1e-12)


# ------------------------------------------------------------------ ensembles from a known law

TRUTH = {("frictionless", 0, 0.0): (0.842, 0.30, 4.0, 2.0),
         ("ga", 16, 0.001): (0.838, 0.25, 4.0, 1.5),
         ("ga", 16, 10.0): (0.745, 0.40, 3.0, 1.0),
         ("cs", 0, 10.0): (0.735, 0.35, 3.0, 1.2)}
W_TRUE = 0.7


def ensembles(seed=0, packings=64, lose=1, sizes=SIZES):
    """point -> point_values of synthetic packings: phi and z_pp from the law with noise
    shrinking as N^-1/2; the first `lose` packings of each point lost."""
    rng = np.random.default_rng(seed)
    out = {}
    for (model, na, mu), (q, a, z_inf, b) in TRUTH.items():
        for n in sizes:
            n = int(n)
            kept = np.ones(packings, bool)
            kept[:lose] = False
            status = np.array(["ok"] * packings, dtype=object)
            status[:lose] = "not_converged"
            noise = 0.05 / math.sqrt(n)
            phi = law(n, q, a, W_TRUE) + rng.normal(0, noise, packings)
            z = z_inf - b / n + rng.normal(0, 2 * noise, packings)
            out[(model, n, na, mu)] = {
                "kept": kept, "status": status, "phi_stopped": phi - 0.01 * ~kept,
                "cpu_time_s": np.ones(packings), "n_force_evaluations": np.ones(packings),
                "phi": np.where(kept, phi, np.nan), "z_pp": np.where(kept, z, np.nan),
                "rattler_fraction": np.where(kept, rng.uniform(0, 0.1, packings), np.nan)}
    return out


def test_fits_of_ensembles_find_the_law_within_their_errors():
    rows = fs.fit_rows(ensembles(), bootstrap=400, seed=1)
    assert set(rows[0]) == set(fs.FIT_COLUMNS)
    by = {(r["model"], r["mu"], r["observable"], r["fit"]): r for r in rows}
    reference_w = by[("frictionless", 0.0, "phi", "free")]["w"]
    for (model, na, mu), (q, *_) in TRUTH.items():
        for kind in ("free", "fixed") if model != "frictionless" else ("free",):
            row = by[(model, mu, "phi", kind)]
            assert 0 < row["se"] < 0.01
            assert abs(row["value_inf"] - q) < 4 * row["se"], (model, mu, kind, row)
            assert row["packings"] == 5 * 64 and row["lost"] == 5
            assert (row["N_min"], row["N_max"], row["points"]) == (24, 384, 5)
            if kind == "fixed":
                assert row["w"] == reference_w
    assert ("frictionless", 0.0, "phi", "fixed") not in by


def test_the_bootstrap_error_matches_the_linear_formula_with_w_fixed():
    values = ensembles(seed=2, packings=200)
    values = {k: v for k, v in values.items() if k[0] == "ga" and k[3] == 10.0}
    values.update({k: v for k, v in ensembles(seed=3, packings=200).items()
                   if k[0] == "frictionless"})
    # a fixed fit carries the spread of the frictionless w; with a w known exactly the
    # bootstrap must give the textbook error of q_inf
    curve = [values[("ga", int(n), 16, 10.0)]["phi"] for n in SIZES]
    means = np.array([np.nanmean(c) for c in curve])
    se = np.array([np.nanstd(c, ddof=1) / math.sqrt(np.isfinite(c).sum()) for c in curve])
    design = np.column_stack([np.ones_like(SIZES), -SIZES ** -W_TRUE]) / se[:, None]
    textbook = math.sqrt(np.linalg.inv(design.T @ design)[0, 0])
    samples = [c[np.isfinite(c)] for c in curve]
    rng = np.random.default_rng(0)
    boot = fs._replicates(samples, 2000, rng)
    q_boot = fs.PowerFit(SIZES, se).fit(boot, W_TRUE)[0]
    assert np.std(q_boot, ddof=1) == pytest.approx(textbook, rel=0.1)
    assert fs.PowerFit(SIZES, se).fit(means, W_TRUE)[0] == pytest.approx(
        reference_fixed(SIZES, means, se, W_TRUE)[0], rel=1e-12)


def test_fits_are_reproducible_and_need_enough_points():
    values = ensembles(sizes=SIZES[:3])  # three sizes: fixed fits only, and no reference
    assert fs.fit_rows(values, 50, 0) == []
    values = ensembles()
    assert fs.fit_rows(values, 50, 7) == fs.fit_rows(values, 50, 7)
    three = {k: v for k, v in values.items() if k[0] == "frictionless" or k[1] <= 96}
    rows = fs.fit_rows(three, 50, 0)
    assert {r["fit"] for r in rows if r["model"] == "ga"} == {"fixed"}
    with pytest.raises(ValueError, match="bootstrap"):
        fs.fit_rows(values, 1)


# ------------------------------------------------------------------ tables


def test_point_rows_count_lost_packings_and_their_phi():
    values = ensembles(lose=3)
    values[("ga", 24, 16, 0.001)]["kept"][3] = False  # ok but unstable
    rows = fs.point_rows(values)
    row = next(r for r in rows if (r["model"], r["N"], r["mu"]) == ("ga", 24, 0.001))
    assert set(row) == set(fs.POINT_COLUMNS)
    assert (row["packings"], row["kept"], row["lost"]) == (64, 60, 4)
    assert row["lost_statuses"] == "not_converged:3 unstable:1"
    v = values[("ga", 24, 16, 0.001)]
    assert row["lost_phi_mean"] == pytest.approx(np.mean(v["phi_stopped"][:4]))
    assert row["phi_mean"] == pytest.approx(np.nanmean(np.where(v["kept"], v["phi"], np.nan)))


def test_ga_minus_cs_per_size_and_at_the_limit():
    values = ensembles()
    points = fs.point_rows(values)
    fits = fs.fit_rows(values, 100, 0)
    rows = fs.difference_rows(points, fits)
    assert [r["N"] for r in rows] == [24, 48, 96, 192, 384, math.inf]
    assert {r["mu"] for r in rows} == {10.0}  # mu = 1e-3 is below DIFFERENCE_MU_MIN
    first = rows[0]
    assert first["difference"] == pytest.approx(first["phi_ga"] - first["phi_cs"])
    assert first["se"] == pytest.approx(math.hypot(first["phi_ga_se"], first["phi_cs_se"]))
    assert abs(rows[-1]["difference"] - (0.745 - 0.735)) < 4 * rows[-1]["se"]


# ------------------------------------------------------------------ claims at N -> inf


def test_limit_claims_judge_the_fits_by_the_claims_rules():
    fits = fs.fit_rows(ensembles(), 200, 0)
    rows = {r["claim"]: r for r in claims.limit_rows(fits, "fixed", "synthetic")}
    low = rows["phi_low_friction_ga_N_inf"]
    fit = next(f for f in fits if (f["model"], f["mu"], f["observable"], f["fit"])
               == ("ga", 0.001, "phi", "fixed"))
    assert low["measured"] == fit["value_inf"] and low["sem"] == fit["se"]
    assert low["verdict"] == claims.verdict("value", fit["value_inf"], fit["se"], 0.84, 0.005)
    assert "N -> inf" in low["statement"] and low["study"] == "synthetic"
    # CS has no mu = 1e-3 curve here: its row says what is missing
    assert rows["phi_low_friction_cs_N_inf"]["verdict"] == "not resolved"
    assert "missing" in rows["phi_low_friction_cs_N_inf"]["note"]
    ratio = rows["phi_ga_above_cs_N_inf"]
    ga = next(f for f in fits if (f["model"], f["mu"], f["observable"], f["fit"])
              == ("ga", 10.0, "phi", "fixed"))
    cs = next(f for f in fits if (f["model"], f["mu"], f["observable"], f["fit"])
              == ("cs", 10.0, "phi", "fixed"))
    assert ratio["measured"] == pytest.approx(ga["value_inf"] / cs["value_inf"] - 1)
    assert len(rows) == sum(entry.limit for entry in claims.entries())
    assert set(rows) == {f"{e.claim}_N_inf" for e in claims.entries() if e.limit}


# ------------------------------------------------------------------ the verb


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Packing and contacts files of frictionless disks at four small sizes, two seed
    files each (three packings per file)."""
    root = tmp_path_factory.mktemp("finite_size")
    packings, contacts = [], []
    for n in (6, 8, 10, 12):
        for seed in (0, 1):
            ds = pack_batch("frictionless", n, 0.0, 0, seed, 3, QuenchParameters())
            path = root / f"N{n}_seed{seed}.nc"
            io.write_dataset(path, ds)
            ds = io.read_packings(path)
            stability = validate_packings(ds)
            c_path = root / f"N{n}_seed{seed}_contacts.nc"
            io.write_dataset(c_path, contact_dataset(ds, stability))
            packings.append(str(path))
            contacts.append(str(c_path))
    return root, packings, contacts


def test_the_verb_writes_tables_claims_and_the_figure(files):
    root, packings, contacts = files
    out = {name: str(root / f"{name}.csv") for name in ("fits", "points", "table", "diff")}
    assert main(["finite-size", "fit", "--packings", *packings, "--contacts", *contacts,
                 "--bootstrap", "50", "--points", out["points"], "--table", out["table"],
                 "--differences", out["diff"], "-o", out["fits"]]) == 0
    points = io.read_rows(out["points"], ("model", "lost_statuses"), "points", "kept")
    assert [(r["N"], r["packings"]) for r in points] == [(6, 6), (8, 6), (10, 6), (12, 6)]
    fits = io.read_rows(out["fits"], ("model", "observable", "fit"), "fits", "value_inf")
    assert {(r["observable"], r["fit"]) for r in fits} >= {("phi", "free")}
    table = io.read_rows(out["table"], ("model", "status"), "table", "phi_stopped")
    assert len(table) == 24
    claims_csv = str(root / "claims.csv")
    assert main(["finite-size", "claims", out["fits"], "-o", claims_csv]) == 0
    assert all(r["verdict"] == "not resolved" for r in claims.read_csv(claims_csv))
    figure = root / "finite_size.png"
    assert main(["finite-size", "figure", "--points", out["points"], "--table", out["table"],
                 "--fits", out["fits"], "--differences", out["diff"], "-o", str(figure)]) == 0
    assert figure.stat().st_size > 0


def test_the_api_returns_the_tables_the_verb_writes(files):
    import fricjam

    root, packings, contacts = files
    paths = {name: str(root / f"api_{name}.csv") for name in fs.TABLE_COLUMNS}
    assert main(["finite-size", "fit", "--packings", *packings, "--contacts", *contacts,
                 "--bootstrap", "20", "--points", paths["points"], "--table",
                 paths["packings"], "--differences", paths["differences"],
                 "-o", paths["fits"]]) == 0
    tables = fricjam.finite_size(packings, contacts, bootstrap=20)
    text = ("model", "observable", "fit", "lost_statuses", "status")
    for name, path in paths.items():
        assert_frame_is_table(tables[name], io.read_rows(path, text, name,
                                                         fs.TABLE_COLUMNS[name][0]))
    with pytest.raises(ValueError, match="contacts: no such file: nowhere.nc"):
        fricjam.finite_size(packings[:1], ["nowhere.nc"])
    with pytest.raises(ValueError, match="contacts dataset 1 does not belong to packing "
                                         "dataset 1"):
        fricjam.finite_size([io.read_packings(packings[0])], [io.read_packings(contacts[1])])


def test_the_verb_refuses_mismatched_files(files, capsys):
    root, packings, contacts = files
    args = ["finite-size", "fit", "--points", str(root / "p.csv"), "--table",
            str(root / "t.csv"), "--differences", str(root / "d.csv"), "-o",
            str(root / "f.csv")]
    assert main([*args, "--packings", *packings, "--contacts", *contacts[:-1]]) == 2
    assert "--contacts" in capsys.readouterr().err
    assert main([*args, "--packings", packings[0], "--contacts", contacts[1]]) == 2
    assert "does not belong" in capsys.readouterr().err
    assert not (root / "f.csv").exists()


def test_the_report_reads_each_claim_against_n_and_at_the_limit(tmp_path):
    values = ensembles(lose=3)
    points, fits = fs.point_rows(values), fs.fit_rows(values, 100, 0)
    text = report.report_markdown(points, fits, fs.difference_rows(points, fits), main_n=48)
    # GA phi at mu_eff = 1e-3 tends to 0.838 (paper: 0.84 +- 0.005) from 0.838 - 0.25/48^0.7
    line = next(ln for ln in text.splitlines() if ln.startswith("| phi_low_friction_ga |"))
    assert "**disagrees**" in line and line.endswith("finite-size effect |")
    # 3 of 64 lost at every point: above 1 in 32 up to N = 192 (four sizes, four curves)
    assert text.count("| not_converged:3 |") == 4 * 4
    assert report.reading("disagrees", "disagrees", 48) == "remains at N -> inf"
    assert report.reading("agrees", "agrees", 48) == "agrees at N = 48, agrees at N -> inf"
    readme = tmp_path / "doc.md"
    readme.write_text("a\n<!-- finite-size:begin -->\nold\n<!-- finite-size:end -->\nb\n")
    io.replace_block(readme, "finite-size", text)
    assert readme.read_text().startswith("a\n<!-- finite-size:begin -->\n### Limits")
    assert readme.read_text().endswith("<!-- finite-size:end -->\nb\n")


def test_the_brief_report_has_one_line_per_claim_at_both_sizes():
    values = ensembles()
    points, fits = fs.point_rows(values), fs.fit_rows(values, 100, 0)
    lines = report.brief_markdown(points, fits, 48).splitlines()
    assert lines and all(line.startswith("- `") for line in lines)
    assert any("phi_low_friction_ga" in ln and "finite-size effect" in ln for ln in lines)
    assert "| ga Na 16 | 0.001 | 1 s, 1 |" in report.report_markdown(points, fits, [], 48)
