"""Fig. 1: twin CS and GA packings (fricjam.stages.twins), the figure and its CLI wiring."""

import math
import os

import numpy as np
import pytest
import xarray as xr

from fricjam import io
from fricjam.stages import twins
from fricjam.analysis.contacts import asperity_contact_points
from fricjam.analysis.rattlers import rattlers_by_rule
from fricjam.cli import main
from fricjam.geometry import minimum_image_array
from fricjam.plots import fig1
from reference import _simple_min_image, ga_energy_loops

SEEDS = [0, 1, 2, 3]


@pytest.fixture(scope="module")
def found():
    """The first twin of a short search (no rattler limit, so a few seeds suffice), one
    packing per seed as ``fricjam twins`` makes them."""
    return twins.search(SEEDS, n_particles=6, n_asperities=16, mu=0.3)


def reference_pairs(model, state):
    """Contacting pairs between non-rattlers from literal geometry: every asperity pair
    (GA, ``reference.ga_energy_loops``) or every disk pair (CS), minimum image."""
    x, y, th, box = state.x, state.y, state.theta, state.box_length
    if model == "ga":
        _, counts = ga_energy_loops(x, y, th, state.outer_radius, state.rim_radius,
                                    state.asperity_radius, state.core_radius,
                                    state.n_asperities, box, 0.0)
    else:
        counts = {}
        for i in range(state.n - 1):
            for j in range(i + 1, state.n):
                dx, dy = _simple_min_image(x[j] - x[i], y[j] - y[i], box, 0.0)
                if math.hypot(dx, dy) < state.outer_radius[i] + state.outer_radius[j]:
                    counts[(i, j)] = [1]
    pairs = sorted(counts)
    bi = np.array([p[0] for p in pairs], np.int64)
    bj = np.array([p[1] for p in pairs], np.int64)
    weight = np.array([sum(counts[p]) for p in pairs], np.int64)
    rattler = rattlers_by_rule(model, state.n, bi, bj, weight, "constraints")
    return {p for p in pairs if not (rattler[p[0]] or rattler[p[1]])}


def test_quench_starts_both_models_from_one_configuration(monkeypatch):
    from fricjam import protocol

    seen = []
    original = protocol.initial_state

    def recording(n, rng, box=1.0):
        out = original(n, rng, box)
        seen.append([a.copy() for a in out])
        return out

    monkeypatch.setattr(protocol, "initial_state", recording)
    stream = np.random.SeedSequence(7).spawn(3)[2]
    for model, na in (("cs", 0), ("ga", 16)):
        protocol.quench(model, 6, 0.3, na, np.random.default_rng(stream),
                        protocol.QuenchParameters(max_minimizations=1))
    assert len(seen) == 2
    for a, b in zip(*seen):
        np.testing.assert_array_equal(a, b)


def test_search_twin_has_identical_networks(found):
    twin, packings, contacts = found
    assert twin.seed in SEEDS and twin.packing == 0
    assert twin.searched == sum(twin.rejected.values()) + 1
    networks = {}
    for model in ("cs", "ga"):
        assert io.status_names(packings[model])[twin.packing] == "ok"
        assert int(contacts[model]["mechanically_stable"].values[twin.packing]) == 1
        state = io.packing_state(packings[model], twin.packing)
        networks[model] = reference_pairs(model, state)
    assert networks["cs"] == networks["ga"] == set(twin.pairs)
    assert len(twin.pairs) > 0
    # both files were made from the twin's root seed
    assert all(int(ds.attrs["seed"]) == twin.seed for ds in packings.values())


def test_search_writes_the_packings_of_the_twin(tmp_path):
    paths = {m: tmp_path / f"{m}.nc" for m in ("cs", "ga")}
    twin, packings, _ = twins.search(SEEDS, count=2, output=paths)
    assert twin.seed in SEEDS and twin.packing in (0, 1)
    for model, path in paths.items():
        back = io.read_packings(path)
        assert back.attrs["model"] == model and int(back.attrs["seed"]) == twin.seed
        np.testing.assert_array_equal(back["x"].values, packings[model]["x"].values)


def _contacts(model, seed, statuses, stable, rattlers, networks):
    """A hand-built contacts dataset with the fields twins.candidates reads."""
    meanings = "ok not_converged minimum_image"
    codes = [meanings.split().index(s) for s in statuses]
    rows = [(k, i, j) for k, net in enumerate(networks) for i, j in net]
    return xr.Dataset(
        {"status": ("packing", np.array(codes, np.int8),
                    {"flag_values": np.arange(3, dtype=np.int8), "flag_meanings": meanings}),
         "mechanically_stable": ("packing", np.array(stable, np.int8)),
         "n_rattlers": ("packing", np.array(rattlers, np.int32)),
         "contact_packing": ("contact", np.array([r[0] for r in rows], np.int32)),
         "contact_i": ("contact", np.array([r[1] for r in rows], np.int32)),
         "contact_j": ("contact", np.array([r[2] for r in rows], np.int32))},
        attrs={"stage": "contacts", "model": model, "seed": seed, "N": 4})


NET = [(0, 1), (1, 2), (2, 3), (0, 3)]


def test_find_twin_tests_every_condition_in_order():
    cs = [_contacts("cs", 5, ["ok"] * 5, [1, 1, 1, 1, 1], [0, 0, 1, 0, 0], [NET] * 5),
          _contacts("cs", 2, ["minimum_image", "ok"], [0, 1], [0, 0], [NET, NET])]
    ga = [_contacts("ga", 2, ["ok", "ok"], [1, 0], [0, 0], [NET, NET]),
          _contacts("ga", 5, ["ok", "not_converged", "ok", "ok", "ok"], [1, 0, 1, 1, 1],
                    [0, 0, 0, 0, 0], [NET[:3], NET, NET, NET, NET])]
    reasons = [(c.seed, c.packing, c.reason) for c in twins.candidates(cs, ga, 0)]
    assert reasons == [(2, 0, "status"), (2, 1, "unstable"), (5, 0, "network"),
                       (5, 1, "status"), (5, 2, "rattlers"), (5, 3, None), (5, 4, None)]
    twin = twins.find_twin(cs, ga, max_rattlers=0)
    assert (twin.seed, twin.packing, twin.searched) == (5, 3, 6)
    assert twin.rejected == {"status": 2, "unstable": 1, "rattlers": 1, "network": 1}
    assert twin.statuses["cs"] == {"minimum_image": 1, "ok": 5}
    assert twin.pairs == tuple(sorted(NET))
    # without a rattler limit, packing 2 of seed 5 is the first twin
    assert twins.find_twin(cs, ga).packing == 2


def test_find_twin_errors():
    one = [_contacts("cs", 0, ["ok"], [1], [0], [NET])]
    other = [_contacts("ga", 0, ["ok"], [1], [0], [NET[:2]])]
    with pytest.raises(LookupError, match=r"no twin among 1 candidates .*network 1"):
        twins.find_twin(one, other)
    with pytest.raises(ValueError, match="different seeds"):
        twins.find_twin(one, [_contacts("ga", 1, ["ok"], [1], [0], [NET])])
    with pytest.raises(ValueError, match="1 packings, ga has 2"):
        twins.find_twin(one, [_contacts("ga", 0, ["ok", "ok"], [1, 1], [0, 0], [NET, NET])])
    with pytest.raises(ValueError, match="expected cs contacts datasets"):
        twins.find_twin(other, one)


def test_asperity_contact_points_lie_on_both_outlines(found):
    twin, packings, contacts = found
    state = io.packing_state(packings["ga"], twin.packing)
    sel = contacts["ga"]["contact_packing"].values == twin.packing
    n_contacts = contacts["ga"]["n_asperity_contacts"].values[sel]
    for (i, j), expected in zip(twin.pairs, n_contacts):
        points = asperity_contact_points(state, i, j)
        assert len(points) == expected
        d = np.array(minimum_image_array(state.x[j] - state.x[i], state.y[j] - state.y[i],
                                         state.box_length, 0.0))
        for p in points:
            for centre, k in ((np.zeros(2), i), (d, j)):
                rim, a, n = state.rim_radius[k], state.asperity_radius[k], \
                    int(state.n_asperities[k])
                phi = state.theta[k] + 2 * np.pi * np.arange(n) / n
                asp = centre + rim * np.column_stack([np.cos(phi), np.sin(phi)])
                gaps = np.abs(np.hypot(*(p - asp).T) - a)
                gap = min(gaps.min(), abs(np.hypot(*(p - centre)) - rim))
                assert gap < 1e-5 * state.outer_radius[k]


def test_sliding_displacement_of_cs_is_the_coulomb_displacement():
    from fricjam.slide import sliding_curve

    mu, overlap, n = 0.3, 1e-3, 201
    curve = sliding_curve("cs", "small-small", mu, 0, overlap, n_points=n)
    expected = mu * overlap * 3.0  # u_a = mu f_n / k_t in units of sigma, k_t = k_n / 3
    assert fig1.sliding_displacement(curve) == pytest.approx(expected, abs=2 * expected / n)


@pytest.fixture(scope="module")
def fig1_files(tmp_path_factory):
    """The workflow's chain on the command line: twins, validate, contacts, slide."""
    root = tmp_path_factory.mktemp("fig1")
    packings = {m: root / f"packings_{m}.nc" for m in ("cs", "ga")}
    assert main(["twins", "--seed", "0", "--max-seeds", "4", "--cs-output", packings["cs"],
                 "--ga-output", packings["ga"]]) == 0
    files = [str(packings["cs"]), str(packings["ga"])]
    for model in ("cs", "ga"):
        stability, contacts = root / f"stability_{model}.nc", root / f"contacts_{model}.nc"
        assert main(["validate", packings[model], "-o", stability]) == 0
        assert main(["contacts", packings[model], stability, "-o", contacts]) == 0
        files.append(str(contacts))
        na = ["--Na", "16"] if model == "ga" else []
        assert main(["slide", "--model", model, "--mu", "0.3", *na, "--overlap", "1e-3",
                     "--n-points", "41", "-o", str(root / f"slide_{model}.csv")]) == 0
    return root, files


def test_twins_verb_matches_search(fig1_files, found):
    root, files = fig1_files
    twin = found[0]  # twins.search over the same seeds, no rattler limit
    for model in ("cs", "ga"):
        back = io.read_packings(root / f"packings_{model}.nc")
        assert int(back.attrs["seed"]) == twin.seed and back.sizes["packing"] == 1
        assert back.attrs["twin_candidates"] == twin.searched
        assert back.attrs["history"].splitlines()[0].endswith(
            f"--ga-output {root / 'packings_ga.nc'}")
    contacts = [io.read_packings(f) for f in files[2:]]
    again = twins.find_twin([contacts[0]], [contacts[1]])
    assert (again.seed, again.packing, again.pairs) == (twin.seed, 0, twin.pairs)


@pytest.mark.parametrize("extra,message", [
    (["--max-seeds", "0"], "argument --max-seeds: must be >= 1, got 0"),
    (["--N", "5"], "argument --N: N must be even"),
    (["--max-rattlers", "-2"], "argument --max-rattlers: must be >= 0"),
    (["--dphi", "-1"], "argument --dphi: dphi must be a positive number"),
])
def test_twins_verb_bad_input(tmp_path, capsys, extra, message):
    args = ["twins", *extra, "--cs-output", tmp_path / "c.nc", "--ga-output",
            tmp_path / "g.nc"]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"fricjam: error: {message}") and "\n" not in err
    assert os.listdir(tmp_path) == []


def test_figure_fig1_renders_pdf(fig1_files, found, capsys):
    root, files = fig1_files
    out = root / "figs" / "fig1.pdf"
    assert main(["figure", "fig1", *files, "--slide", f"cs={root / 'slide_cs.csv'}",
                 "--slide", f"ga={root / 'slide_ga.csv'}", "-o", str(out)]) == 0
    assert out.stat().st_size > 5000
    with open(out, "rb") as handle:
        assert handle.read(5) == b"%PDF-"
    log = capsys.readouterr().err
    assert f"twin seed {found[0].seed} packing 0" in log
    assert os.listdir(out.parent) == ["fig1.pdf"]


@pytest.mark.parametrize("extra,message", [
    (["--slide", "xs=a.csv"], "argument --slide: expected cs=CSV or ga=CSV"),
    (["--slide", "cs=missing.csv"], "argument --slide: no such file: missing.csv"),
    (["--max-rattlers", "-1"], "argument --max-rattlers: must be >= 0"),
])
def test_figure_fig1_option_errors(fig1_files, extra, message, capsys):
    _, files = fig1_files
    assert main(["figure", "fig1", *files, *extra, "-o", "never.pdf"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"fricjam: error: {message}") and "\n" not in err
    assert not os.path.exists("never.pdf")


def test_figure_fig1_input_errors(fig1_files, capsys, tmp_path):
    root, files = fig1_files
    assert main(["figure", "fig1", *files[:2], "-o", str(tmp_path / "a.pdf")]) == 2
    assert "argument INPUT: fig1 needs cs contacts datasets" in capsys.readouterr().err
    assert main(["figure", "fig2", files[1], "--slide", f"cs={root / 'slide_cs.csv'}",
                 "-o", str(tmp_path / "b.pdf")]) == 2
    assert "argument --slide: only fig1 takes it" in capsys.readouterr().err
    assert os.listdir(tmp_path) == []
