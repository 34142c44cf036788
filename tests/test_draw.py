"""``fricjam draw`` (fricjam.plots.packing, fricjam.cli.draw): one packing drawn with its
rattlers and contact network, from the packing file alone or with its stage files."""

import os

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from fricjam import cli, io
from fricjam.cli import claims, draw
from fricjam.cli._common import CLIError
from fricjam.particles import ga_disks, ga_particle_area
from fricjam.plots import packing as plot
from fricjam.stages.contacts import contact_dataset
from fricjam.stages.validate import validate_packings

from helpers import validated_files

CASES = {"ga": ("ga", 12, 0.1, 16), "cs": ("cs", 12, 0.1, 0),
         "frictionless": ("frictionless", 12, 0.0, 0)}
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """``key -> (packing dataset, stability dataset, contacts dataset, paths)``, the stage
    files written beside the packing file."""
    root = tmp_path_factory.mktemp("draw")
    out = {}
    for key, (ds, _, stability) in validated_files(root, CASES, seeds=SEEDS).items():
        contacts = contact_dataset(ds, stability)
        paths = {"packing": root / f"{key}.nc", "stability": root / f"{key}_stability.nc",
                 "contacts": root / f"{key}_contacts.nc"}
        io.write_dataset(paths["stability"], stability)
        io.write_dataset(paths["contacts"], contacts)
        out[key] = (ds, stability, contacts, {name: str(p) for name, p in paths.items()})
    return out


def _registered() -> bool:
    try:
        cli.build_parser("draw").parse_args(["draw", "FILE", "-o", "OUT.png"])
    except CLIError:
        return False
    return True


@pytest.fixture
def main(monkeypatch):
    """``fricjam.cli.main`` with the draw verb (added here while fricjam.cli lacks it)."""
    if not _registered():
        original = claims.add_parsers

        def add_parsers(verbs, verb):
            original(verbs, verb)
            draw.add_parsers(verbs, verb)

        monkeypatch.setattr(claims, "add_parsers", add_parsers)
    return cli.main


def artists(fig) -> dict:
    """What a drawing shows, by gid: disk and image patches (hollow ones apart), the
    contact segments with their widths and colours, the image segments."""
    ax = fig.axes[0]
    patches = {p.get_gid(): p for p in ax.patches if p.get_gid()}
    lines = {c.get_gid(): c for c in ax.collections}
    return {
        "disks": sorted(g for g in patches if g.startswith("disk-")),
        "images": sorted(g for g in patches if g.startswith("image-")),
        "hollow": sorted(g for g, p in patches.items() if g != "box" and not p.get_fill()),
        "segments": np.array(lines["contacts"].get_segments()).reshape(-1, 2, 2),
        "widths": np.asarray(lines["contacts"].get_linewidths(), dtype=float),
        "colors": np.asarray(lines["contacts"].get_colors()),
        "image_segments": np.array(lines["contact-images"].get_segments()).reshape(-1, 2, 2),
        "title": ax.get_title(),
    }


def expected_images(state) -> list[str]:
    """Gids of the periodic images that reach into the box, counted here from scratch."""
    box, out = state.box_length, []
    for i in range(state.n):
        s, n = state.outer_radius[i], 0
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):
                x, y = state.x[i] + a * box, state.y[i] + b * box
                if (a or b) and max(abs(x - box / 2), abs(y - box / 2)) < box / 2 + s:
                    n += 1
                    out.append(f"image-{i}-{n}")
    return sorted(out)


@pytest.mark.parametrize("key", list(CASES))
@pytest.mark.parametrize("k", range(len(SEEDS)))
def test_drawings_with_and_without_stage_files_agree(files, key, k):
    ds, stability, contacts, _ = files[key]
    alone = artists(plot.draw_packing(ds, k))
    given = artists(plot.draw_packing(ds, k, stability, contacts))
    for name in ("disks", "images", "hollow", "title"):
        assert alone[name] == given[name], name
    for name in ("segments", "widths", "image_segments"):
        np.testing.assert_allclose(alone[name], given[name], rtol=1e-12, err_msg=name)
    np.testing.assert_array_equal(alone["colors"], given["colors"])

    state = io.packing_state(ds, k)
    n = CASES[key][1]
    assert given["disks"] == sorted(f"disk-{i}" for i in range(n))
    assert given["images"] == expected_images(state) and given["images"]
    rattler = stability["rattler"].values[k].astype(bool)
    hollow = {int(g.split("-")[1]) for g in given["hollow"]}
    assert hollow == set(np.flatnonzero(rattler))
    assert sum(g.startswith("disk-") for g in given["hollow"]) == \
        int(stability["n_rattlers"].values[k])
    assert f"packing {k}" in given["title"] and f"$N={n}$" in given["title"]

    sel = contacts["contact_packing"].values == k
    i, j = contacts["contact_i"].values[sel], contacts["contact_j"].values[sel]
    f_n, xi = contacts["f_n"].values[sel], contacts["xi"].values[sel]
    segments = given["segments"]
    assert len(segments) == sel.sum() > 0
    np.testing.assert_allclose(segments[:, 0], np.column_stack([state.x[i], state.y[i]]))
    length = np.hypot(*(segments[:, 1] - segments[:, 0]).T)
    reach = state.outer_radius[i] + state.outer_radius[j]
    assert np.all((length < reach) & (length > 0.9 * reach))  # touching, minimum image
    np.testing.assert_allclose(given["widths"], plot.widest_line(state) * f_n / f_n.max())
    sliding = np.nan_to_num(xi) >= plot.XI_SLIDING
    colors = [tuple(c) for c in given["colors"]]
    assert colors == [to_rgba(plot.SLIDING_COLOR if s else plot.CONTACT_COLOR)
                      for s in sliding]
    box = state.box_length
    assert len(given["image_segments"]) > 0
    for segment in given["image_segments"]:  # a shifted copy of a contact, in the box
        shift = np.round((segment[0] - segments[:, 0]) / box)
        match = np.all(np.abs(segment - segments - shift[:, None, :] * box) < 1e-12,
                       axis=(1, 2)) & np.any(shift != 0, axis=1)
        assert match.any()
        assert np.all(segment.max(axis=0) > 0) and np.all(segment.min(axis=0) < box)


def test_cs_packings_show_sliding_contacts(files):
    colors = [tuple(c) for k in range(len(SEEDS))
              for c in artists(plot.draw_packing(files["cs"][0], k))["colors"]]
    assert to_rgba(plot.SLIDING_COLOR) in colors and to_rgba(plot.CONTACT_COLOR) in colors


@pytest.mark.parametrize("mu_eff", [0.01, 0.1, 0.5, 1.0, 5.0])
def test_ga_outline_is_the_boundary_of_the_union(mu_eff):
    disks = ga_disks(2, mu_eff, 16)
    rim, a, n = disks.rim_radius[1], disks.asperity_radius[1], int(disks.n_asperities[1])
    theta = 0.3
    v = plot.disk_outline(0.5, -0.2, theta, rim, a, n) - [0.5, -0.2]
    angles = theta + 2 * np.pi * np.arange(n) / n
    cx, cy = np.r_[0.0, rim * np.cos(angles)], np.r_[0.0, rim * np.sin(angles)]
    gap = np.hypot(v[:, :1] - cx, v[:, 1:] - cy) - np.r_[rim, np.full(n, a)]
    assert np.all(np.abs(gap).min(axis=1) < 1e-12 * rim)  # on a circle
    assert np.all(gap > -1e-12 * rim)  # inside none
    polar = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    assert np.all(np.diff(polar) > 0) and polar[-1] - polar[0] < 2 * np.pi  # one turn
    x, y = v.T
    area = 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))
    assert area == pytest.approx(ga_particle_area(rim, a, n), rel=5e-3)


def test_one_packing_keeps_the_cs_history_of_its_packing(files):
    ds = files["cs"][0]
    one = plot.one_packing(ds, 1)
    assert one.sizes["packing"] == 1 and int(one["packing"].values[0]) == 1
    np.testing.assert_array_equal(io.packing_state(one, 0).ut, io.packing_state(ds, 1).ut)
    assert io.packing_state(ds, 1).ut.any()


def test_packing_inputs_errors(files):
    ds, stability, contacts, _ = files["ga"]
    with pytest.raises(ValueError, match="^packing 2 out of range"):
        plot.packing_inputs(ds, 2)
    with pytest.raises(ValueError, match="^stability dataset does not belong .*model"):
        plot.packing_inputs(ds, 0, files["cs"][1])
    with pytest.raises(ValueError, match="^contacts dataset does not belong .*packings"):
        plot.packing_inputs(ds, 0, contacts=contacts.isel(packing=[0]))
    paper = validate_packings(ds, rattler_rule="paper")
    with pytest.raises(ValueError, match="^contacts dataset uses rattler rule 'constraints'"):
        plot.packing_inputs(ds, 0, paper, contacts)
    # the contacts' rule is the one a computed stability uses
    inputs = plot.packing_inputs(ds, 1, contacts=contacts)
    assert inputs.stability.attrs["rattler_rule"] == "constraints"
    np.testing.assert_array_equal(inputs.stability["rattler"].values[0],
                                  stability["rattler"].values[1])


MAGIC = {"pdf": b"%PDF-", "png": b"\x89PNG\r\n\x1a\n", "svg": b"<?xml"}


@pytest.mark.parametrize("suffix", list(MAGIC))
def test_make_packing_figure_writes_each_format(files, tmp_path, suffix):
    ds, stability, contacts, _ = files["ga"]
    out = tmp_path / f"packing.{suffix}"
    plot.make_packing_figure(ds, out, 1, stability, contacts)
    with open(out, "rb") as handle:
        assert handle.read(len(MAGIC[suffix])) == MAGIC[suffix]
    assert os.listdir(tmp_path) == [out.name]
    with pytest.raises(ValueError, match="unknown figure format 'jpg'"):
        plot.make_packing_figure(ds, tmp_path / "packing.jpg")
    assert os.listdir(tmp_path) == [out.name]


def test_draw_verb_with_and_without_stage_files(files, tmp_path, main, capsys):
    paths = files["ga"][3]
    out = tmp_path / "figs" / "ga.svg"
    assert main(["draw", paths["packing"], "--packing", "1", "--stability",
                 paths["stability"], "--contacts", paths["contacts"], "-o", out]) == 0
    with open(out, "rb") as handle:
        assert handle.read(5) == b"<?xml"
    log = capsys.readouterr().err.strip()
    assert log.startswith(f"fricjam draw: wrote {out}: packing 1 of {paths['packing']}")
    assert "computed" not in log
    png = tmp_path / "figs" / "ga.png"
    assert main(["draw", paths["packing"], "-o", png]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert "stability and contacts computed in memory" in capsys.readouterr().err
    assert sorted(os.listdir(out.parent)) == ["ga.png", "ga.svg"]


@pytest.fixture(scope="module")
def foreign(files, tmp_path_factory):
    """Contacts files that do not belong to the GA file: another N, fewer packings; a
    stability file under the other rattler rule."""
    root = tmp_path_factory.mktemp("foreign")
    ds, _, contacts, _ = files["ga"]
    other_n = contacts.copy()
    other_n.attrs["N"] = 14
    paths = {"other_n": root / "other_n.nc", "fewer": root / "fewer.nc",
             "paper": root / "paper.nc"}
    io.write_dataset(paths["other_n"], other_n)
    io.write_dataset(paths["fewer"], contacts.isel(packing=[0]))
    io.write_dataset(paths["paper"], validate_packings(ds, rattler_rule="paper"))
    return {name: str(p) for name, p in paths.items()}


@pytest.mark.parametrize("extra,output,message", [
    (["--packing", "2"], "a.png", "argument --packing: {ga} holds packings 0 to 1, got 2"),
    (["--packing", "-1"], "a.png", "argument --packing: must be >= 0, got -1"),
    (["--stability", "{ga_contacts}"], "a.png",
     "argument --stability: {ga_contacts} is a contacts file, not a stability file"),
    (["--stability", "{cs_stability}"], "a.png",
     "argument --stability: {cs_stability} does not belong to {ga}: model differs"),
    (["--contacts", "{ga_stability}"], "a.png",
     "argument --contacts: {ga_stability} is a stability file, not a contacts file"),
    (["--contacts", "{other_n}"], "a.png",
     "argument --contacts: {other_n} does not belong to {ga}: N differs: 14 in the contacts "
     "file, 12 in the packing file"),
    (["--contacts", "{fewer}"], "a.png",
     "argument --contacts: {fewer} does not belong to {ga}: packings differs"),
    (["--stability", "{paper}", "--contacts", "{ga_contacts}"], "a.png",
     "argument --contacts: contacts dataset uses rattler rule 'constraints', the stability "
     "dataset 'paper'"),
    ([], "a.jpg", "argument -o/--output: unknown figure format 'jpg'"),
    ([], "a", "argument -o/--output: unknown figure format '(no suffix)'"),
    ([], "blocker/a.png", "argument -o/--output: cannot create directory"),
])
def test_draw_verb_bad_input(files, foreign, tmp_path, main, capsys, extra, output, message):
    names = {"ga": files["ga"][3]["packing"], **foreign}
    for key in ("ga", "cs"):
        for stage in ("stability", "contacts"):
            names[f"{key}_{stage}"] = files[key][3][stage]
    (tmp_path / "blocker").write_text("a file, not a directory")
    args = [a.format(**names) for a in extra]
    assert main(["draw", names["ga"], *args, "-o", tmp_path / output]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"fricjam: error: {message.format(**names)}") and "\n" not in err
    assert os.listdir(tmp_path) == ["blocker"]


def test_draw_verb_reads_only_a_packing_file(files, tmp_path, main, capsys):
    stability = files["ga"][3]["stability"]
    assert main(["draw", stability, "-o", tmp_path / "a.pdf"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"fricjam: error: argument FILE: {stability} is a stability file, not a "
                   "packing file")
    assert main(["draw", tmp_path / "missing.nc", "-o", tmp_path / "a.pdf"]) == 2
    assert "argument FILE: no such file" in capsys.readouterr().err
    assert os.listdir(tmp_path) == []
