"""Helpers shared by several test files."""

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from fricjam import io, protocol
from fricjam.particles import GAGeometry, ga_disks
from fricjam.protocol import Packing

# ------------------------------------------------------------------ workflow paths

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
SMOKE = ROOT / "config" / "smoke.yaml"

_exe = Path(sys.executable).with_name("snakemake")
SNAKEMAKE = str(_exe) if _exe.exists() else shutil.which("snakemake")

# ------------------------------------------------------------------ the command line


def start(*args):
    """``python -m fricjam ARGS`` started in a subprocess (text pipes)."""
    import subprocess

    return subprocess.Popen([sys.executable, "-m", "fricjam", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process):
    """A started process waited for, as a ``CompletedProcess``."""
    import subprocess

    stdout, stderr = process.communicate(timeout=600)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def run(*args):
    """``python -m fricjam ARGS`` run to its end."""
    return finish(start(*args))


# ------------------------------------------------------------------ hand-placed pairs

SCALE = 0.1  # small outer radius 0.1 in a unit box: sigma = 0.24 < L/2


def packing(particles, x, y, theta, ut=None):
    return Packing(particles=particles, x=np.array(x, float), y=np.array(y, float),
                   theta=np.array(theta, float), phi=0.0, energy=0.0, status="ok",
                   n_minimizations=0, n_force_evaluations=0, wall_time_s=0.0,
                   mean_overlap=0.0, ut=ut)


def ga_pair(mu_eff, contact, x0=0.3, y0=0.5, angle=0.0, geometry=GAGeometry()):
    """Two GA disks (small 0, large 1) placed for a single, double or triple contact, under
    the geometry readings ``geometry`` (default: fricjam's).

    The line of centres points along ``angle``. ``single``: asperity tips face each other
    (relative overlap 1e-4). ``double``: an asperity of 1 sits in the groove between two
    asperities of 0 (overlap 1e-4 with each). ``triple``: the same at mu_eff > sqrt(3), where
    the seated asperity also reaches the core of 0.
    """
    p = ga_disks(2, mu_eff, 16, geometry).scaled(SCALE)
    R, a = p.rim_radius, p.asperity_radius
    target = (a[0] + a[1]) * (1.0 - 1e-4)
    if contact == "single":
        dist = R[0] + R[1] + target
        th0 = 0.0
    else:
        c = math.pi / p.n_asperities[0]
        dist = R[0] * math.cos(c) + math.sqrt(target**2 - (R[0] * math.sin(c)) ** 2) + R[1]
        th0 = c
    x = [x0, x0 + dist * math.cos(angle)]
    y = [y0, y0 + dist * math.sin(angle)]
    return packing(p, x, y, [th0 + angle, math.pi + angle])


# ------------------------------------------------------------------ packing files

SEEDS = (0, 1, 2)


def make_packings(model, n, mu, na, seeds=SEEDS):
    return [protocol.quench(model, n, mu, na, np.random.default_rng(seed)) for seed in seeds]


def write_file(path, model, n, mu, na, seeds=SEEDS, seed_attr=0, packings=None):
    """Write a packing file of ``packings`` (made here when None); return (dataset, packings)."""
    if packings is None:
        packings = make_packings(model, n, mu, na, seeds)
    io.write_packings(path, packings, {"model": model, "Na": na, "mu": mu, "seed": seed_attr},
                      params=protocol.QuenchParameters())
    return io.read_packings(path), packings


def validated_files(directory, cases, seeds=SEEDS):
    """For each ``key: (model, n, mu, na)`` of ``cases``, a packing file written under
    ``directory`` and its stability dataset: ``key -> (dataset, packings, stability)``."""
    from fricjam.stages.validate import validate_packings

    out = {}
    for key, case in cases.items():
        ds, packings = write_file(directory / f"{key}.nc", *case, seeds=seeds)
        out[key] = (ds, packings, validate_packings(ds))
    return out


def assert_round_trips(ds, directory):
    """A stage dataset written and read back has its stage and every variable unchanged."""
    path = directory / "round_trip.nc"
    io.write_dataset(path, ds)
    back = io.read_packings(path)
    assert back.attrs["stage"] == ds.attrs["stage"]
    for name in ds.data_vars:
        np.testing.assert_array_equal(back[name].values, ds[name].values)


# ------------------------------------------------------------------ contacts datasets

STATUSES = "ok not_converged max_minimizations max_force_evaluations dphi_underflow"

def contacts_ds(model="ga", n=12, na=16, mu=0.1, seed=0, count=5, rng=None,
                status=None, stable=None, xi_split=0.5, frictionless=False):
    """A contacts-stage dataset (INTERFACES.md layout) with random but consistent counts."""
    rng = rng if rng is not None else np.random.default_rng(seed)
    status = np.zeros(count, np.int8) if status is None else np.asarray(status, np.int8)
    stable = np.ones(count, np.int8) if stable is None else np.asarray(stable, np.int8)
    n_r = rng.integers(0, 3, count)
    n_nr = n - n_r
    n_pp = rng.integers(14, 20, count)
    n_single = rng.integers(0, 6, count)
    n_triple = rng.integers(0, 2, count)
    n_double = n_pp - n_single - n_triple
    cp, xi, nasp = [], [], []
    n_low = np.zeros(count, np.int64)
    n_high = np.zeros(count, np.int64)
    for k in range(count):
        cp.append(np.full(n_pp[k], k))
        x = np.nan * np.ones(n_pp[k]) if frictionless else rng.uniform(0, 1.2, n_pp[k])
        x[:2] = [0.5, 1.0] if not frictionless else np.nan  # edge values
        xi.append(x)
        n_low[k] = np.sum(x < xi_split)
        n_high[k] = np.sum(x >= xi_split)
        nasp.append(np.concatenate([np.ones(n_single[k]), 2 * np.ones(n_double[k]),
                                    3 * np.ones(n_triple[k])]))
    cp = np.concatenate(cp)
    m = len(cp)
    n_caa = n_single + 2 * n_double + 3 * n_triple
    ds = xr.Dataset(
        {
            "status": ("packing", status, {"flag_values": np.arange(5, dtype=np.int8),
                                           "flag_meanings": STATUSES}),
            "mechanically_stable": ("packing", stable),
            "phi": ("packing", rng.uniform(0.75, 0.84, count)),
            "n_pp": ("packing", n_pp),
            "z_pp": ("packing", 2.0 * n_pp / n_nr),
            "n_rattlers": ("packing", n_r),
            "n_nonrattlers": ("packing", n_nr),
            "n_caa": ("packing", n_caa),
            "nu": ("packing", ((n_caa + 1) / 3 + n_r) / n),
            "n_single": ("packing", n_single),
            "n_double": ("packing", n_double),
            "n_triple": ("packing", n_triple),
            "n_low": ("packing", n_low),
            "n_high": ("packing", n_high),
            "n_sliding": ("packing", np.zeros(count, np.int64)),
            "contact_packing": ("contact", cp),
            "contact_i": ("contact", np.zeros(m, np.int64)),
            "contact_j": ("contact", np.ones(m, np.int64)),
            "f_n": ("contact", np.ones(m)),
            "f_t": ("contact", np.concatenate(xi) * mu),
            "xi": ("contact", np.concatenate(xi)),
            "n_asperity_contacts": ("contact", np.concatenate(nasp)),
            "sliding": ("contact", np.zeros(m, np.int8)),
        },
        coords={"packing": np.arange(count)},
        attrs={"model": model, "N": n, "Na": na, "mu": mu, "seed": seed, "xi_split": xi_split,
               "config_hash": f"hash-{mu:g}-{seed}"},
    )
    return ds


def assert_frame_is_table(frame, rows):
    """A ``pandas.DataFrame`` of the API holds the rows of the CSV table the CLI wrote
    (``io.read_rows``: text as text, numbers as floats), value for value, NaN for NaN."""
    import math

    assert len(frame) == len(rows)
    if rows:
        assert list(frame.columns) == list(rows[0])
    for made, written in zip(frame.to_dict("records"), rows):
        for name, value in written.items():
            if isinstance(value, float):
                assert (math.isnan(value) and math.isnan(made[name])) or \
                    float(made[name]) == value, name
            else:
                assert str(made[name]) == value, name
