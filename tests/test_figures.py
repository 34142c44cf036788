"""Figures 2, 3, 4 render from small hand-built aggregate datasets."""

import numpy as np
import pytest
import xarray as xr

from fricjam.stages.aggregate import QUANTITIES
from fricjam.plots import make_figure

MUS = [1e-3, 1e-2, 1e-1, 1.0, 10.0]


def aggregate_ds(model, n, na, mus=MUS, xi_bins=10, seed=0):
    """A hand-built dataset with the aggregate layout (INTERFACES.md)."""
    rng = np.random.default_rng(seed + n + na)
    mus = np.asarray(mus, dtype=float)
    m = len(mus)
    s = np.log10(np.maximum(mus, 1e-4)) + 4  # 0..5
    t = 1 / (1 + np.exp(-2 * (s - 3)))  # crossover near mu = 0.1
    values = {
        "phi": 0.84 - 0.09 * t, "z_pp": 4 - t, "rattler_fraction": 0.02 + 0.08 * t,
        "nu": 1 + 0.01 * rng.standard_normal(m) if model != "cs" else np.full(m, np.nan),
        "p_single": 0.5 * (1 - t), "p_double": 0.5 + 0.5 * t, "p_triple": np.zeros(m),
        "p_low": 0.1 + 0.8 * t, "p_high": 0.9 - 0.8 * t,
    }
    values.update({
        "z_pp_constraints": values["z_pp"], "z_pp_paper": values["z_pp"] + 0.2 * t,
        "rattler_fraction_constraints": values["rattler_fraction"],
        "rattler_fraction_paper": values["rattler_fraction"] + 0.1 * t,
        "single_per_particle": 4 * values["p_single"], "double_per_particle":
        4 * values["p_double"], "p_low_measured": 0.1 + 0.5 * t,
        "p_high_measured": 0.9 - 0.5 * t, "p_xi_top": 0.4 * (1 - t),
        "p_xi_top_measured": 0.4 * (1 - t), "p_xi_next": np.full(m, 0.02),
        "p_xi_next_measured": np.full(m, 0.02)})
    if model == "frictionless":
        for q in ("p_low", "p_high", "p_low_measured", "p_high_measured"):
            values[q] = np.full(m, np.nan)
    data = {}
    for q in QUANTITIES:
        data[f"{q}_mean"] = ("mu", values[q])
        data[f"{q}_sem"] = ("mu", np.abs(0.005 * rng.standard_normal(m)))
    edges = np.linspace(1 / xi_bins, 1, xi_bins)
    if model == "frictionless":
        a = np.full((m, xi_bins), np.nan)
    else:
        a = np.array([np.minimum(1, edges ** (0.3 + 2 * ti)) * (1 - 0.5 * (1 - ti))
                      for ti in t])
        a[:, -1] = 1.0
    data["A_xi"] = (("mu", "xi"), a)
    data["A_xi_measured"] = (("mu", "xi"), a ** 1.5)
    data["n_packings"] = ("mu", np.full(m, 10))
    data["n_included"] = ("mu", np.full(m, 9))
    data["n_xi_contacts"] = ("mu", np.full(m, 150))
    data["n_xi_measured_contacts"] = ("mu", np.full(m, 150))
    return xr.Dataset(data, coords={"mu": mus, "xi": edges},
                      attrs={"model": model, "N": n, "Na": na, "xi_split": 0.5})


@pytest.fixture
def datasets():
    out = [aggregate_ds("ga", n, na) for n in (6, 12) for na in (16, 32)]
    out += [aggregate_ds("cs", n, 0) for n in (6, 12)]
    out += [aggregate_ds("frictionless", 12, 0, mus=[0.0])]
    return out


@pytest.mark.parametrize("name", ["fig2", "fig3", "fig4", "fig3_measured"])
def test_figure_renders_pdf(tmp_path, datasets, name):
    path = tmp_path / f"{name}.pdf"
    make_figure(name, datasets, path)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:5] == b"%PDF-"
    assert [p.name for p in tmp_path.iterdir()] == [f"{name}.pdf"]  # no temporary left


@pytest.mark.parametrize("name", ["fig2", "fig3", "fig4", "fig3_measured"])
def test_figure_minimal_inputs(tmp_path, name):
    """One GA and one CS aggregate, no frictionless, mu values not among Fig. 3's."""
    ds = [aggregate_ds("ga", 6, 16, mus=[0.05, 0.5]), aggregate_ds("cs", 6, 0, mus=[0.05, 0.5])]
    path = tmp_path / f"{name}.pdf"
    make_figure(name, ds, path)
    assert path.stat().st_size > 1000


@pytest.mark.parametrize("name", ["fig2", "fig3", "fig4"])
def test_missing_dataset_is_clear_error(tmp_path, datasets, name):
    only_ga = [ds for ds in datasets if ds.attrs["model"] == "ga"]
    with pytest.raises(ValueError, match=f"{name} needs aggregate datasets of model.*cs"):
        make_figure(name, only_ga, tmp_path / "x.pdf")
    assert not (tmp_path / "x.pdf").exists()


def test_bad_inputs(tmp_path, datasets):
    with pytest.raises(ValueError, match="unknown figure"):
        make_figure("fig9", datasets, tmp_path / "x.pdf")
    with pytest.raises(ValueError, match="none given"):
        make_figure("fig2", [], tmp_path / "x.pdf")
    with pytest.raises(ValueError, match="two aggregate datasets"):
        make_figure("fig2", datasets + [datasets[0]], tmp_path / "x.pdf")


def test_main_selection_prefers_largest_n_na16(datasets):
    from fricjam.plots import Selection

    sel = Selection(datasets + [aggregate_ds("ga", 48, 32), aggregate_ds("ga", 48, 16)])
    main = sel.main("ga")
    assert (main.attrs["N"], main.attrs["Na"]) == (48, 16)
    assert sel.main("cs").attrs["N"] == 12
    assert sel.frictionless(48).attrs["N"] == 12


def test_figure_from_aggregate_stage(tmp_path):
    """End to end: contacts-layout inputs -> aggregate() -> written file -> figure."""
    from helpers import contacts_ds

    from fricjam.io import write_dataset
    from fricjam.stages.aggregate import aggregate

    paths = []
    for model, na in (("ga", 16), ("cs", 0)):
        agg = aggregate([contacts_ds(model=model, na=na, mu=mu, seed=s)
                         for mu in (0.001, 0.1, 1.0) for s in (0, 1)])
        paths.append(tmp_path / f"{model}.nc")
        write_dataset(paths[-1], agg)
    loaded = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            loaded.append(ds.load())
    for name in ("fig2", "fig3", "fig4"):
        make_figure(name, loaded, tmp_path / f"{name}.pdf")
        assert (tmp_path / f"{name}.pdf").stat().st_size > 1000


def test_fig2_draws_the_other_rattler_rule_where_the_aggregates_carry_it(tmp_path, datasets):
    from fricjam.plots import Selection, fig2
    from fricjam.plots.style import style_context

    main = {m: Selection(datasets).main(m) for m in ("cs", "ga")}
    assert fig2.other_rule(main["ga"]) == "paper"
    with style_context():
        fig = fig2.draw(Selection(datasets))
    labels = [t.get_text() for ax in fig.axes if ax.get_legend() for t in
              ax.get_legend().get_texts()]
    assert sum("paper rattler rule" in text for text in labels) == 2  # GA and CS
    without = [ds.drop_vars([v for v in ds.data_vars if "_paper" in v]) for ds in datasets]
    with style_context():
        fig = fig2.draw(Selection(without))
    labels = [t.get_text() for ax in fig.axes if ax.get_legend() for t in
              ax.get_legend().get_texts()]
    assert not any("rattler rule" in text for text in labels)


def test_fig3_measured_needs_the_measured_distribution(tmp_path, datasets):
    old = [ds.drop_vars("A_xi_measured") for ds in datasets]
    with pytest.raises(ValueError, match="A_xi_measured"):
        make_figure("fig3_measured", old, tmp_path / "x.pdf")


@pytest.mark.parametrize("name", ["fig2", "fig3", "fig4"])
def test_figures_fit_one_column_of_the_paper(tmp_path, datasets, name):
    """Drawn at the paper's column width, legends included (the saved bounding box)."""
    from importlib import import_module

    from fricjam.plots import Selection
    from fricjam.plots.style import COLUMN_WIDTH, style_context

    with style_context():
        fig = import_module(f"fricjam.plots.{name}").draw(Selection(datasets))
        box = fig.get_tightbbox(fig.canvas.get_renderer())
    assert fig.get_size_inches()[0] == COLUMN_WIDTH
    assert box.width <= COLUMN_WIDTH * 1.05, box.width


def test_fig4_gives_each_contact_class_its_colour_and_each_model_its_line(datasets):
    """Four GA curves and two CS curves in the top panel: one colour per class (whose
    lightness differs, so greyscale keeps them apart), solid GA, dashed CS."""
    from matplotlib.colors import to_rgb

    from fricjam.plots import Selection, fig4
    from fricjam.plots.style import CLASS_COLORS, style_context

    with style_context():
        top = fig4.draw(Selection(datasets)).axes[0]
    lines = {c.get_label(): c.lines[0] for c in top.containers}
    assert len(lines) == 6, sorted(lines)
    colors = {label: to_rgb(line.get_color()) for label, line in lines.items()}
    assert len({colors[label] for label in lines if label.startswith("GA")}) == 4
    for label, line in lines.items():
        assert line.get_linestyle() == ("-" if label.startswith("GA") else "--"), label
    assert colors["GA high, $\\xi\\geq\\xi_c$"] == colors["CS high, $\\xi\\geq\\xi_c$"]
    grey = sorted(0.299 * r + 0.587 * g + 0.114 * b
                  for r, g, b in map(to_rgb, CLASS_COLORS.values()))
    assert min(np.diff(grey)) > 0.1, grey
