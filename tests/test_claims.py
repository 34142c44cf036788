"""The claims table: verdict logic, derived errors, and every verdict reached on constructed
aggregate datasets (no packing is made)."""

import math
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from fricjam.stages import claims
from fricjam.stages.aggregate import QUANTITIES

MUS = np.array([1e-3, 1e-2, 1e-1, 1.0, 10.0])


# --------------------------------------------------------------------------- verdict rules


@pytest.mark.parametrize("args, expected", [
    # value: inside the tolerance with narrow bars / consistent only through 2 se / too wide
    (("value", 0.842, 0.001, 0.84, 0.005), "agrees"),
    (("value", 0.848, 0.002, 0.84, 0.005), "agrees"),
    (("value", 0.860, 0.002, 0.84, 0.005), "disagrees"),
    (("value", 0.840, 0.004, 0.84, 0.005), "not resolved"),
    (("value", 0.9, math.nan, 0.84, 0.005), "not resolved"),  # one packing, outside
    (("value", 0.842, math.nan, 0.84, 0.005), "agrees"),      # one packing, inside
    (("value", math.inf, 0.1, -1.0, 0.5), "disagrees"),       # crossover outside the range
    (("value", 0.1, 0.06, 0.0, 0.0, 0.1), "not resolved"),    # explicit resolution
    (("value", 0.01, 0.02, 0.0, 0.0, 0.1), "agrees"),
    # bounds
    (("above", 3.1, 0.02, 3.0), "agrees"),
    (("above", 3.02, 0.02, 3.0), "not resolved"),
    (("above", 2.9, 0.02, 3.0), "disagrees"),
    (("above", 3.1, math.nan, 3.0), "not resolved"),
    (("below", 0.005, 0.002, 0.02), "agrees"),
    (("below", 0.03, 0.002, 0.02), "disagrees"),
    (("exact", 17.0, math.nan, 17.0), "agrees"),
    (("exact", 16.0, math.nan, 17.0), "disagrees"),
    (("value", math.nan, 0.1, 0.0, 1.0), "not resolved"),
])
def test_verdict_rules(args, expected):
    assert claims.verdict(*args) == expected


def test_verdict_rejects_an_unknown_kind():
    with pytest.raises(ValueError, match="kind must be one of"):
        claims.verdict("about", 1.0, 0.1, 1.0)


def test_derived_errors():
    a, b = claims.Measure(2.0, 0.3, 4, ["a"]), claims.Measure(1.0, 0.4, 5, ["b", "a"])
    d = claims.difference(a, b)
    assert (d.value, d.sem, d.n_packings, d.points) == (1.0, pytest.approx(0.5), 9, ["a", "b"])
    r = claims.relative_excess(a, b)
    assert r.value == pytest.approx(1.0)
    assert r.sem == pytest.approx(2.0 * math.hypot(0.15, 0.4))


def test_isostaticity_is_judged_over_the_papers_range_and_beside_it_below():
    """A GA point below mu_eff = 1e-3 off isostatic by 5% leaves the claim over the paper's
    range agreeing and makes the row of the points below it disagree."""
    mus = np.array([1e-4, 1e-3, 0.01, 0.1, 1, 10])
    nu = np.array([1.05, 1.002, 1.002, 1.002, 1.002, 1.002])
    ga = aggregate("ga", na=32, mus=mus, nu=(nu, np.full(6, 0.001)))
    rows = rows_by_claim([ga, aggregate("cs")])
    assert rows["isostatic_ga"]["verdict"] == "agrees"
    assert float(rows["isostatic_ga"]["measured"]) == pytest.approx(0.002)
    assert rows["isostatic_ga_below_range"]["verdict"] == "disagrees"
    assert float(rows["isostatic_ga_below_range"]["measured"]) == pytest.approx(0.05)


def test_crossing_is_interpolated_in_log_mu():
    values = np.array([0.84, 0.84, 0.83, 0.76, 0.75])
    level = 0.5 * (0.84 + 0.75)  # 0.795, between mu = 0.1 and 1
    t = (level - 0.83) / (0.76 - 0.83)
    assert claims.crossing_log10(MUS, values) == pytest.approx(-1 + t)


# --------------------------------------------------------------------------- constructed data


def aggregate(model, n=48, na=None, mus=MUS, **overrides):
    """An aggregate dataset with smooth friction curves; ``overrides``: name -> (mean, sem)
    arrays replacing a quantity."""
    m = len(mus)
    t = 1 / (1 + np.exp(-2.5 * (np.log10(mus) + 1)))  # crossover at mu = 0.1
    curves = {
        "phi": 0.84 - 0.09 * t, "z_pp": 4 - 0.8 * t, "rattler_fraction": 0.02 + 0.1 * t,
        "nu": np.full(m, 1.002), "p_single": 0.7 - 0.4 * t, "p_double": 0.3 + 0.4 * t,
        "p_triple": np.zeros(m), "p_low": 0.2 + 0.6 * t, "p_high": 0.8 - 0.6 * t,
        "z_pp_constraints": 4 - 0.8 * t, "z_pp_paper": 4 - 0.6 * t,
        "rattler_fraction_constraints": 0.02 + 0.1 * t,
        "rattler_fraction_paper": 0.04 + 0.2 * t, "single_per_particle": 2 - 1.9 * t,
        "double_per_particle": 2 + 0.9 * t, "p_low_measured": 0.2 + 0.6 * t,
        "p_high_measured": 0.8 - 0.6 * t, "p_xi_top": 0.4 * (1 - t) + 0.02,
        "p_xi_top_measured": 0.4 * (1 - t) + 0.02, "p_xi_next": np.full(m, 0.02),
        "p_xi_next_measured": np.full(m, 0.02)}
    data = {}
    for q in QUANTITIES:
        data[f"{q}_mean"] = ("mu", np.asarray(curves[q], float))
        data[f"{q}_sem"] = ("mu", np.full(m, 0.001))
    for name, (mean, sem) in overrides.items():
        data[f"{name}_mean"] = ("mu", np.asarray(mean, float))
        data[f"{name}_sem"] = ("mu", np.asarray(sem, float))
    data["n_included"] = ("mu", np.full(m, 64))
    na = (16 if model == "ga" else 0) if na is None else na
    return xr.Dataset(data, coords={"mu": mus},
                      attrs={"model": model, "N": n, "Na": na, "stage": "aggregate"})


def rows_by_claim(datasets, **kwargs):
    return {r["claim"]: r for r in claims.claim_rows(datasets, **kwargs)}


def test_agreeing_study_gives_agrees_where_the_curves_match_the_paper():
    cs = aggregate("cs")
    phi = cs["phi_mean"].values * [1, 1, 1, 1, 1.01]
    ga = aggregate("ga", phi=(phi, np.full(5, 0.001)))
    rows = rows_by_claim([ga, cs])
    assert rows["phi_low_friction_ga"]["verdict"] == "agrees"
    assert rows["z_pp_high_friction_cs"]["verdict"] == "agrees"
    assert rows["crossover_phi_cs"]["verdict"] == "agrees"
    assert rows["hyperstatic_cs_paper"]["verdict"] == "agrees"
    assert rows["rattlers_grow_ga"]["verdict"] == "agrees"
    assert rows["isostatic_ga"]["verdict"] == "agrees"
    assert rows["single_double_crossover"]["verdict"] == "agrees"
    assert rows["xi_peak_low_friction_cs"]["verdict"] == "agrees"
    # GA 1% above CS at mu = 10
    assert float(rows["phi_ga_above_cs"]["measured"]) == pytest.approx(0.01, rel=0.02)
    assert rows["phi_ga_above_cs"]["verdict"] == "agrees"
    assert rows["phi_ga_above_cs"]["points"] == "ga N48 Na16 mu=10; cs N48 mu=10"
    assert rows["phi_ga_above_cs"]["n_packings"] == 128


def test_each_verdict_is_reached():
    """disagrees (GA below CS, CS z_pp under 3), not resolved (wide bars), agrees."""
    wide = np.full(5, 0.05)
    ga = aggregate("ga", phi=(np.array([0.84, 0.84, 0.83, 0.76, 0.72]), np.full(5, 0.001)))
    cs = aggregate("cs", z_pp=(np.array([3.96, 3.9, 3.6, 3.1, 2.95]), np.full(5, 0.005)),
                   z_pp_constraints=(np.array([3.96, 3.9, 3.6, 3.1, 2.95]), np.full(5, 0.005)),
                   rattler_fraction=(0.02 + 0.1 * np.arange(5) / 4, wide))
    rows = rows_by_claim([ga, cs])
    assert rows["phi_ga_above_cs"]["verdict"] == "disagrees"
    assert float(rows["phi_ga_above_cs"]["measured"]) < 0
    assert rows["hyperstatic_cs_constraints"]["verdict"] == "disagrees"
    assert rows["hyperstatic_cs_paper"]["verdict"] == "agrees"
    assert rows["rattlers_grow_cs"]["verdict"] == "not resolved"
    assert rows["rattlers_grow_cs"]["note"] == "bound inside the error bars"
    assert rows["phi_low_friction_ga"]["verdict"] == "agrees"
    assert {r["verdict"] for r in rows.values()} == set(claims.VERDICTS)


def test_missing_points_are_named_and_not_resolved():
    """A smoke-like study: mu 0.01 and 1 only, N = 12, no vibrations or Fig. 1 files."""
    mus = np.array([0.01, 1.0])
    rows = rows_by_claim([aggregate("ga", n=12, mus=mus), aggregate("cs", n=12, mus=mus)],
                         study="smoke")
    row = rows["phi_low_friction_ga"]
    assert row["verdict"] == "not resolved"
    assert row["note"] == "missing: ga N12 Na16 mu=0.001"
    assert rows["crossover_phi_cs"]["note"].startswith("missing: at least 3 mu of phi")
    assert rows["omega_max_slope"]["note"] == "missing: vibrations aggregate of ga at N = 12"
    assert rows["fig1_phi_cs"]["note"] == "missing: the Fig. 1 cs contacts file"
    assert rows["hyperstatic_ga_paper"]["verdict"] != "not resolved" or \
        "missing" not in rows["hyperstatic_ga_paper"]["note"]
    assert all(r["study"] == "smoke" for r in rows.values())


def test_older_aggregates_without_the_new_variables_are_not_resolved():
    ga, cs = aggregate("ga"), aggregate("cs")
    ga = ga.drop_vars(["z_pp_paper_mean", "z_pp_paper_sem"])
    row = rows_by_claim([ga, cs])["hyperstatic_ga_paper"]
    assert row["verdict"] == "not resolved" and "z_pp_paper" in row["note"]


def test_plateau_and_peak_disappearance():
    plateau = np.array([0.02, 0.05, 0.09, 0.12, 0.121])
    still_rising = np.array([0.02, 0.04, 0.06, 0.08, 0.16])
    sem = np.full(5, 0.002)
    top_gone = (np.array([0.40, 0.3, 0.1, 0.021, 0.02]), np.full(5, 0.004))
    ga = aggregate("ga", rattler_fraction=(plateau, sem), p_xi_top=top_gone)
    top_left = (np.array([0.40, 0.3, 0.1, 0.07, 0.06]), np.full(5, 0.001))
    cs = aggregate("cs", rattler_fraction=(still_rising, sem), p_xi_top=top_left)
    rows = rows_by_claim([ga, cs])
    assert rows["rattlers_plateau_ga"]["verdict"] == "agrees"
    assert rows["rattlers_plateau_cs"]["verdict"] == "disagrees"
    # (0.16 - 0.08) / (0.16 - 0.02) of the rise in the last decade
    assert float(rows["rattlers_plateau_cs"]["measured"]) == pytest.approx(0.08 / 0.14, 1e-4)
    assert rows["xi_peak_high_friction_ga"]["verdict"] == "agrees"
    assert rows["xi_peak_high_friction_cs"]["verdict"] == "disagrees"  # 0.04 left


def vibrations(na=16, peaks=(True, True, True, False, False), mus=MUS, **values):
    m = len(mus)
    data = {name: ("mu", np.full(m, v)) for name, v in values.items()}
    omega = np.where(peaks, 10 * mus, np.nan)
    data["omega_max"] = ("mu", omega)
    data["dos_max"] = ("mu", 5 / mus * np.where(peaks, 1, np.nan))
    data["omega_max_log10_sem"] = ("mu", np.where(peaks, 0.03, np.nan))
    data["dos_max_log10_sem"] = ("mu", np.where(peaks, 0.03, np.nan))
    data["n_analysed"] = ("mu", np.full(m, 8))
    return xr.Dataset(data, coords={"mu": mus},
                      attrs={"model": "ga", "N": 48, "Na": na, "stage": "aggregate_modes"})


def test_mode_claims():
    modes = vibrations(na=32, low_q_opt_mean=-0.48, low_q_opt_sem=0.01, high_q_opt_mean=0.2,
                       high_q_opt_sem=0.01)
    rows = rows_by_claim([aggregate("ga"), aggregate("cs"), modes])
    # three peaks (1e-3 to 0.1): a line through three points is no scaling law
    assert rows["omega_max_slope"]["verdict"] == "not resolved"
    assert "at 4 mu_eff" in rows["omega_max_slope"]["note"]
    slope_mus = np.array([1e-4, 3.16228e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0])
    more = vibrations(na=32, peaks=(True,) * 5 + (False,) * 2, mus=slope_mus)
    rows_more = rows_by_claim([aggregate("ga"), aggregate("cs"), more])
    assert float(rows_more["omega_max_slope"]["measured"]) == pytest.approx(1.0)
    assert rows_more["omega_max_slope"]["verdict"] == "agrees"
    assert float(rows_more["dos_max_slope"]["measured"]) == pytest.approx(-1.0)
    assert rows_more["omega_max_slope"]["n_packings"] == 5 * 8
    assert float(rows["peak_disappears"]["measured"]) == pytest.approx(-0.5)
    assert rows["peak_disappears"]["verdict"] == "not resolved"  # a decade-wide bracket
    assert rows["q_opt_low_frequency"]["verdict"] == "agrees"
    assert rows["q_opt_high_frequency"]["verdict"] == "disagrees"
    assert rows["q_opt_literal_low_frequency"]["note"].startswith("missing: variable")
    everywhere = vibrations(peaks=(True,) * 5)
    row = rows_by_claim([aggregate("ga"), aggregate("cs"), everywhere])["peak_disappears"]
    assert row["verdict"] == "disagrees"
    # a study above mu* only, or below it only, cannot place the disappearance
    for peaks, mus in (((False, False), np.array([1.0, 10.0])),
                       ((True, True), np.array([1e-3, 0.1]))):
        row = rows_by_claim([aggregate("ga"), aggregate("cs"),
                             vibrations(peaks=peaks, mus=mus)])["peak_disappears"]
        assert row["verdict"] == "not resolved" and row["note"].startswith("missing: ")


def test_fig1_rows_from_twin_contacts_files():
    twin = {}
    for model, phi, n_pp, n_caa in (("cs", 0.758, 9, 9), ("ga", 0.7587, 9, 17)):
        twin[model] = xr.Dataset({"phi": ("packing", [phi]), "n_pp": ("packing", [n_pp]),
                                  "n_caa": ("packing", [n_caa])},
                                 attrs={"model": model, "N": 6, "Na": 16 if model == "ga" else 0,
                                        "stage": "contacts", "seed": 1})
    rows = rows_by_claim([aggregate("ga"), aggregate("cs"), *twin.values()])
    assert rows["fig1_phi_ga"]["verdict"] == "agrees"
    assert rows["fig1_phi_cs"]["verdict"] == "not resolved"  # one packing, 0.022 off
    assert rows["fig1_contacts_cs"]["verdict"] == "agrees"
    assert rows["fig1_isostatic_ga"]["verdict"] == "agrees"


def test_csv_roundtrip_markdown_and_html(tmp_path):
    rows = claims.claim_rows([aggregate("ga"), aggregate("cs")], study="constructed")
    path = tmp_path / "claims.csv"
    path.write_text(claims.to_csv(rows))
    back = claims.read_csv(path)
    assert [r["claim"] for r in back] == [r["claim"] for r in rows]
    assert back[0]["verdict"] == rows[0]["verdict"]
    text = claims.to_markdown(back)
    assert text.startswith("Study: constructed. ")
    assert f"| `{rows[0]['claim']}` |" in text
    # every table line has the six columns: no '|' or HTML tag of a statement breaks it
    table = [line for line in text.splitlines() if line.startswith("| `")]
    assert all(line.replace("\\|", "").count("|") == 7 for line in table)
    assert "&lt;nu&gt;" in text and "<nu>" not in text
    assert "<table>" in claims.to_html(back)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a claims table"):
        claims.read_csv(bad)


def test_cli_writes_the_table_and_prints_markdown(tmp_path):
    paths = []
    for ds in (aggregate("ga"), aggregate("cs")):
        path = tmp_path / f"{ds.attrs['model']}.nc"
        ds.attrs.update({"fricjam_schema": 1})
        ds.to_netcdf(path)
        paths.append(str(path))
    out, html = tmp_path / "claims.csv", tmp_path / "claims.html"
    run = [sys.executable, "-m", "fricjam", "claims"]
    result = subprocess.run(run + paths + ["--study", "t", "-o", str(out), "--html-output",
                                           str(html)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert out.read_text().startswith(",".join(claims.COLUMNS))
    result = subprocess.run(run + ["--markdown", str(out)], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.startswith("Study: t.")
    result = subprocess.run(run + ["--markdown", str(out), "--select", "hyperstatic"],
                            capture_output=True, text=True)
    table = [line for line in result.stdout.splitlines() if line.startswith("| `")]
    assert len(table) == 4 and all("hyperstatic" in line for line in table)
    assert "4 " in result.stdout.splitlines()[0]  # the counts are of the rows shown
    result = subprocess.run(run + ["--catalogue"], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout == claims.catalogue_markdown() + "\n"
    for wrong, message in (([str(out), "--catalogue"], "argument --catalogue: takes no INPUT"),
                           (["--into", "x.md", "--markdown", str(out)],
                            "argument --into: only with --catalogue")):
        result = subprocess.run(run + wrong, capture_output=True, text=True)
        assert result.returncode == 2 and message in result.stderr
    result = subprocess.run(run + ["--markdown", str(tmp_path / "none.csv")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.strip() == (f"fricjam: error: argument --markdown: no such file: "
                                     f"{tmp_path / 'none.csv'}")
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    result = subprocess.run(run + ["--markdown", str(tmp_path / "other.csv")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.startswith(f"fricjam: error: argument --markdown: "
                                    f"{tmp_path / 'other.csv'} is not a claims table")


def test_claims_do_not_import_matplotlib():
    code = ("import sys, fricjam.stages.claims as c; c.Study; "
            "assert 'matplotlib' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_results_document_reads_every_number_from_the_data(tmp_path, capsys):
    from fricjam.cli import main

    datasets = [aggregate("ga"), aggregate("cs"), aggregate("ga", n=24)]
    for ds in datasets:
        ds["n_packings"] = ("mu", np.full(ds.sizes["mu"], 70))
        ds.attrs.update({"fricjam_schema": 1})
    paths = []
    for k, ds in enumerate(datasets):
        paths.append(tmp_path / f"agg{k}.nc")
        ds.to_netcdf(paths[-1])
    table = tmp_path / "claims.csv"
    assert main(["claims", *map(str, paths), "--main-N", "48", "-o", str(table)]) == 0
    out = tmp_path / "results.md"
    assert main(["results", str(table), *map(str, paths), "--source", "run of today",
                 "-o", str(out)]) == 0
    text = out.read_text()
    assert "run of today" in text and "### ga N48 Na16" in text and "### cs N48" in text
    assert "### ga N24" not in text  # main curves at the largest N only
    # the error to 2 significant digits, the value to its decimal
    first = f"| 0.001 | 64 / 70 | {float(datasets[0]['phi_mean'][0]):.4f} ± 0.0010 |"
    assert first in text
    rows = claims.read_csv(table)
    assert f"{claims.summary(rows)}." in text
    assert main(["results", str(tmp_path / "none.csv"), "-o", str(out)]) == 2
    assert "CLAIMS" in capsys.readouterr().err
