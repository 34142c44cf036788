"""fricjam export (docs/export.md): one packing as an extended XYZ frame or a LAMMPS data
file, read back exactly by plain parsers written here and by ASE, and the verb's one-line
errors."""

import math
import os
import re

import numpy as np
import pytest

from fricjam import io
from fricjam.cli import export
from fricjam.cli._common import CLIError, Parser
from fricjam.stages.export import FORMATS, extxyz_text, lammps_data_text

from helpers import write_file
from reference import ga_energy

CASES = {"ga": ("ga", 6, 0.1, 16), "cs": ("cs", 6, 0.1, 0)}
SEEDS = (0, 1)
ASE_REASON = "ASE is optional: pip install 'fricjam[interop]'"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """``model -> (path, dataset)``: packing files of two N = 6 packings, ga and cs."""
    directory = tmp_path_factory.mktemp("export")
    out = {}
    for key, case in CASES.items():
        path = directory / f"{key}.nc"
        ds, _ = write_file(path, *case, seeds=SEEDS)
        out[key] = (path, ds)
    return out


def fricjam_export(*args):
    """Exit status and error message of ``fricjam export ARGS``, handled as
    ``fricjam.cli.main`` handles a verb (the parser is built here from the verb module)."""
    parser = Parser(prog="fricjam")
    export.add_parsers(parser.add_subparsers(dest="verb", required=True, parser_class=Parser),
                       "export")
    argv = ["export", *map(str, args)]
    try:
        parsed = parser.parse_args(argv)
        return parsed.func(parsed, argv), ""
    except CLIError as err:
        return 2, " ".join(str(err).split())


# ------------------------------------------------------------------ plain readers


def parse_extxyz(text):
    """``(info, columns)`` of one extended XYZ frame: the comment line's ``key=value``
    pairs (quotes removed, values as text) and each ``Properties`` column as an array
    (``pos`` as three arrays)."""
    lines = text.splitlines()
    n = int(lines[0])
    info = {key: value.strip('"') for key, value in re.findall(r'(\w+)=("[^"]*"|\S+)', lines[1])}
    spec = info.pop("Properties").split(":")
    rows = [line.split() for line in lines[2:]]
    assert len(rows) == n
    cast = {"S": str, "R": float, "I": int}
    columns, start = {}, 0
    for name, kind, width in zip(spec[::3], spec[1::3], map(int, spec[2::3])):
        parts = [np.array([cast[kind](row[start + c]) for row in rows]) for c in range(width)]
        columns[name] = parts[0] if width == 1 else parts
        start += width
    assert all(len(row) == start for row in rows)
    return info, columns


def parse_lammps_data(text):
    """``(title, header, style, atoms)`` of a LAMMPS data file with one Atoms section: the
    first line, header keyword -> numbers, the section's comment and its rows as lists of
    words."""
    lines = text.splitlines()
    header, atoms, style = {}, [], None
    body = iter(lines[1:])
    for line in body:
        words, _, comment = line.partition("#")
        fields = words.split()
        if not fields:
            continue
        if fields == ["Atoms"]:
            style = comment.strip()
            assert next(body).strip() == ""
            atoms = [next(body).split() for _ in range(int(header["atoms"][0]))]
            continue
        count = 2 if fields[-1].endswith("hi") else 1
        header[" ".join(fields[count:])] = [float(v) for v in fields[:count]]
    assert all(not line.strip() for line in body)
    return lines[0], header, style, atoms


def expected_metadata(ds, k):
    return {"model": ds.attrs["model"], "N": str(ds.attrs["N"]), "Na": str(ds.attrs["Na"]),
            "mu": repr(float(ds.attrs["mu"])), "phi": repr(float(ds["phi"].values[k])),
            "status": io.status_names(ds)[k], "seed": "0", "packing": str(k),
            "fricjam_version": ds.attrs["fricjam_version"]}


# ------------------------------------------------------------------ formats


def test_cli_choices_are_the_stage_formats():
    assert export.FORMATS == tuple(FORMATS)


@pytest.mark.parametrize("key", CASES)
@pytest.mark.parametrize("k", range(len(SEEDS)))
def test_extxyz_reads_back_exactly(files, key, k):
    _, ds = files[key]
    state = io.packing_state(ds, k)
    text = extxyz_text(ds, k)
    box, lz = repr(state.box_length), repr(2 * float(np.max(state.outer_radius)))
    ga = key == "ga"
    properties = "species:S:1:pos:R:3:Z:I:1:radius:R:1:theta:R:1" + (
        ":n_asperities:I:1:asperity_radius:R:1:rim_radius:R:1:core_radius:R:1" if ga else "")
    assert text.splitlines()[1].startswith(
        f'Lattice="{box} 0 0 0 {box} 0 0 0 {lz}" Properties={properties} pbc="T T F" ')
    info, columns = parse_extxyz(text)
    assert info.pop("Lattice") == f"{box} 0 0 0 {box} 0 0 0 {lz}"
    assert info.pop("pbc") == "T T F"
    assert info == expected_metadata(ds, k)
    species = ds["species"].values
    assert list(columns["species"]) == ["S" if t == 0 else "L" for t in species]
    assert list(columns["species"]) == ["S"] * 3 + ["L"] * 3
    np.testing.assert_array_equal(columns["Z"], species + 1)
    x, y, z = columns["pos"]
    np.testing.assert_array_equal(x, state.x)
    np.testing.assert_array_equal(y, state.y)
    np.testing.assert_array_equal(z, 0.0)
    np.testing.assert_array_equal(columns["radius"], state.outer_radius)
    np.testing.assert_array_equal(columns["theta"], state.theta)
    if ga:
        np.testing.assert_array_equal(columns["n_asperities"], state.n_asperities)
        np.testing.assert_array_equal(columns["asperity_radius"], state.asperity_radius)
        np.testing.assert_array_equal(columns["rim_radius"], state.rim_radius)


def test_ga_asperities_rebuild_from_the_columns_alone(files):
    """Asperity j of disk i at (x_i, y_i) + R_i (cos, sin)(theta_i + 2 pi j / n_i): the
    literal GA energy of docs/model.md (tests/reference.py, no fricjam code) of the
    exported columns is the stored energy, and turning every disk by half an asperity
    spacing is not."""
    _, ds = files["ga"]
    for k in range(len(SEEDS)):
        info, c = parse_extxyz(extxyz_text(ds, k))
        x, y, _ = c["pos"]
        box = float(info["Lattice"].split()[0])
        np.testing.assert_allclose(c["rim_radius"] + c["asperity_radius"], c["radius"],
                                   rtol=1e-15)
        stored = float(ds["energy_per_particle"].values[k]) * ds.attrs["N"]
        assert stored > 0

        def energy(theta):
            return ga_energy(x, y, theta, c["radius"], c["rim_radius"], c["asperity_radius"],
                             c["core_radius"], c["n_asperities"], box, 0.0)

        assert energy(c["theta"]) == pytest.approx(stored, rel=1e-6)
        turned = energy(c["theta"] + np.pi / c["n_asperities"])
        assert not turned == pytest.approx(stored, rel=1e-2)


@pytest.mark.parametrize("key", CASES)
def test_lammps_data_reads_back_exactly(files, key):
    _, ds = files[key]
    k = 1
    state = io.packing_state(ds, k)
    title, header, style, atoms = parse_lammps_data(lammps_data_text(ds, k))
    words = title.split()
    assert words[:2] == ["fricjam", "packing"]
    assert dict(w.split("=", 1) for w in words[2:]) == expected_metadata(ds, k)
    half = float(np.max(state.outer_radius))
    assert header == {"atoms": [6.0], "atom types": [2.0], "xlo xhi": [0.0, state.box_length],
                      "ylo yhi": [0.0, state.box_length], "zlo zhi": [-half, half]}
    assert style == "sphere"
    assert len(atoms) == state.n and all(len(row) == 7 for row in atoms)
    ids, types = ([int(row[c]) for row in atoms] for c in (0, 1))
    diameter, density, x, y, z = (np.array([float(row[c]) for row in atoms]) for c in range(2, 7))
    assert ids == list(range(1, state.n + 1))
    assert types == list(ds["species"].values + 1) == [1, 1, 1, 2, 2, 2]
    np.testing.assert_array_equal(diameter / 2, state.outer_radius)
    np.testing.assert_array_equal(density, 1.0)
    np.testing.assert_array_equal(x, state.x)
    np.testing.assert_array_equal(y, state.y)
    np.testing.assert_array_equal(z, 0.0)


def test_packing_index_and_non_finite_packings(files, tmp_path):
    _, ds = files["cs"]
    for write in FORMATS.values():
        with pytest.raises(IndexError):
            write(ds, len(SEEDS))
    assert extxyz_text(ds, -1) == extxyz_text(ds, len(SEEDS) - 1)
    broken = ds.copy(deep=True)
    broken["x"].values[1, 2] = math.nan
    for write in FORMATS.values():
        assert write(broken, 0) == write(ds, 0)
        with pytest.raises(ValueError, match="packing 1 has non-finite"):
            write(broken, 1)
    path = tmp_path / "broken.nc"
    io.write_dataset(path, broken)
    status, message = fricjam_export(path, "--format", "lammps", "--packing", 1,
                                     "-o", tmp_path / "out.data")
    assert status == 2 and message.startswith("argument --packing: packing 1 has non-finite")
    assert sorted(os.listdir(tmp_path)) == ["broken.nc"]


# ------------------------------------------------------------------ ASE


@pytest.mark.parametrize("key", CASES)
def test_ase_reads_the_extxyz_file(files, key, tmp_path):
    ase_io = pytest.importorskip("ase.io", reason=ASE_REASON)
    path, ds = files[key]
    out = tmp_path / "packing.xyz"
    assert fricjam_export(path, "--format", "extxyz", "--packing", 1, "-o", out) == (0, "")
    atoms = ase_io.read(out, format="extxyz")
    state = io.packing_state(ds, 1)
    assert len(atoms) == state.n
    np.testing.assert_array_equal(atoms.positions[:, 0], state.x)
    np.testing.assert_array_equal(atoms.positions[:, 1], state.y)
    np.testing.assert_array_equal(atoms.positions[:, 2], 0.0)
    lz = 2 * float(np.max(state.outer_radius))
    np.testing.assert_array_equal(atoms.cell.array,
                                  np.diag([state.box_length, state.box_length, lz]))
    assert list(atoms.pbc) == [True, True, False]
    np.testing.assert_array_equal(atoms.numbers, ds["species"].values + 1)
    np.testing.assert_array_equal(atoms.arrays["radius"], state.outer_radius)
    np.testing.assert_array_equal(atoms.arrays["theta"], state.theta)
    if key == "ga":
        np.testing.assert_array_equal(atoms.arrays["n_asperities"], state.n_asperities)
        np.testing.assert_array_equal(atoms.arrays["asperity_radius"], state.asperity_radius)
        np.testing.assert_array_equal(atoms.arrays["rim_radius"], state.rim_radius)
    else:
        assert "n_asperities" not in atoms.arrays
    assert atoms.info["model"] == key and atoms.info["N"] == 6 and atoms.info["packing"] == 1
    assert atoms.info["phi"] == float(ds["phi"].values[1])
    assert atoms.info["mu"] == 0.1 and atoms.info["status"] == io.status_names(ds)[1]


def test_ase_reads_the_lammps_data_file(files, tmp_path):
    ase = pytest.importorskip("ase", reason=ASE_REASON)
    import ase.io

    path, ds = files["ga"]
    out = tmp_path / "packing.data"
    assert fricjam_export(path, "--format", "lammps", "-o", out) == (0, "")
    try:
        atoms = ase.io.read(out, format="lammps-data", atom_style="sphere")
    except RuntimeError as err:
        if "sphere" not in str(err):
            raise
        pytest.skip(f"ASE {ase.__version__} reads no atom_style sphere data files ({err})")
    state = io.packing_state(ds, 0)
    np.testing.assert_array_equal(atoms.positions[:, 0], state.x)
    np.testing.assert_array_equal(atoms.positions[:, 1], state.y)
    np.testing.assert_array_equal(atoms.cell.array[:2, :2], np.eye(2) * state.box_length)


# ------------------------------------------------------------------ the verb


@pytest.mark.parametrize("fmt", FORMATS)
def test_verb_writes_the_stage_text(files, fmt, tmp_path, capsys):
    path, ds = files["ga"]
    out = tmp_path / "new" / "dir" / f"packing.{fmt}"
    assert fricjam_export(path, "--format", fmt, "--packing", 1, "-o", out) == (0, "")
    assert out.read_text() == FORMATS[fmt](ds, 1)
    assert os.listdir(out.parent) == [out.name]  # parents made, no temporary file left
    assert f"fricjam export: wrote {out}: packing 1 of {path}" in capsys.readouterr().err


def test_verb_errors_name_the_argument_and_write_nothing(files, tmp_path):
    path, ds = files["cs"]
    (tmp_path / "notes.txt").write_text("not a packing file\n")
    contacts = tmp_path / "contacts.nc"
    staged = ds.copy(deep=True)
    staged.attrs["stage"] = "contacts"
    io.write_dataset(contacts, staged)
    (tmp_path / "a_dir").mkdir()
    before = sorted(os.listdir(tmp_path))
    out = tmp_path / "out.xyz"
    cases = [
        ((path, "--packing", 2, "-o", out), "argument --packing: ", "holds packings 0 to 1"),
        ((path, "--packing", -1, "-o", out), "argument --packing: ", "must be >= 0"),
        ((tmp_path / "missing.nc", "-o", out), "argument FILE: ", "no such file"),
        ((tmp_path / "notes.txt", "-o", out), "argument FILE: ", "not a readable netCDF"),
        ((contacts, "-o", out), "argument FILE: ", "is a contacts file, not a packing file"),
        ((path, "-o", tmp_path / "notes.txt" / "out.xyz"), "argument -o/--output: ",
         "is not a directory"),
        ((path, "-o", tmp_path / "a_dir"), "argument -o/--output: ", "is a directory"),
        ((path, "-o", path), "argument -o/--output: ", "is FILE itself"),
        ((path, "--format", "pdb", "-o", out), "argument --format: ", "invalid choice"),
    ]
    for args, start, reason in cases:
        if "--format" not in args:
            args = (*args, "--format", "extxyz")
        status, message = fricjam_export(*args)
        assert status == 2 and message.startswith(start) and reason in message, (args, message)
    assert sorted(os.listdir(tmp_path)) == before
    assert io.read_packings(path).identical(ds)
