"""Dataset schema v1: round trips, metadata, atomic writes, schema checks."""

import os

import numpy as np
import pytest
import xarray as xr

from fricjam import io
from fricjam.particles import ga_disks, smooth_disks
from fricjam.observables import forces
from fricjam.protocol import STATUSES, Packing, QuenchParameters, quench
from fricjam.stages._common import state_particles

N = 8


def synthetic(model, k, n=N, status="ok", **extra):
    """A packing with arbitrary (non-physical) state: enough to test the I/O exactly."""
    rng = np.random.default_rng(100 + k)
    unit = ga_disks(n, 1.0, 8) if model == "ga" else smooth_disks(n)
    ut = None
    if model == "cs":
        ut = np.zeros((n, n))
        for i, j in [(0, 3), (1, 2), (2, 7), (5, 6)][: 2 + k]:
            ut[i, j] = rng.normal() * 1e-7
    return Packing(
        particles=unit.scaled(0.05 + 0.01 * k),
        x=rng.uniform(0, 1, n), y=rng.uniform(0, 1, n), theta=rng.uniform(0, 2 * np.pi, n),
        phi=0.8 + 0.01 * k + rng.uniform() * 1e-3, energy=8.1e-14 + k * 1e-17, status=status,
        n_minimizations=100 + k, n_force_evaluations=123456 + k, wall_time_s=0.25 + k,
        mean_overlap=3e-8 + k * 1e-9, ut=ut, extra=dict(extra))


def attrs_for(model, **more):
    return {"model": model, "Na": 8 if model == "ga" else 0, "mu": 0.0 if model ==
            "frictionless" else 1.0, "seed": 42, **more}


@pytest.mark.parametrize("model", ["frictionless", "ga", "cs"])
def test_round_trip_is_exact(tmp_path, model):
    packings = [synthetic(model, 0, n_force_evaluations_search=17),
                synthetic(model, 1, status="dphi_underflow", n_force_evaluations_search=3)]
    path = tmp_path / "p.nc"
    params = QuenchParameters(dphi=2e-4, minimizer="fire")
    io.write_packings(path, packings, attrs_for(model, config_hash="abc",
                                                measured_mu_eff={"small-small": 0.97}),
                      params=params, command="pytest round trip")
    ds = io.read_packings(path)
    assert ds.sizes["packing"] == 2 and ds.sizes["particle"] == N
    for k, p in enumerate(packings):
        for name, ref in [("x", p.x), ("y", p.y), ("theta", p.theta),
                          ("outer_radius", p.particles.outer_radius)]:
            np.testing.assert_array_equal(ds[name].values[k], ref)
        assert ds["phi"].values[k] == p.phi
        assert ds["phi_outer"].values[k] == p.phi_outer
        assert ds["energy_per_particle"].values[k] == p.energy / N
        assert ds["n_minimizations"].values[k] == p.n_minimizations
        assert ds["n_force_evaluations"].values[k] == p.n_force_evaluations
        assert ds["wall_time_s"].values[k] == p.wall_time_s
        assert ds["mean_overlap"].values[k] == p.mean_overlap
        assert ds["shear_strain"].values[k] == 0.0
        assert np.isnan(ds["pressure"].values[k])
        assert ds["n_force_evaluations_search"].values[k] == p.extra["n_force_evaluations_search"]
        state = io.packing_state(ds, k)
        np.testing.assert_array_equal(state.x, p.x)
        np.testing.assert_array_equal(state.theta, p.theta)
        np.testing.assert_array_equal(state.outer_radius, p.particles.outer_radius)
        if model == "ga":
            np.testing.assert_array_equal(ds["rim_radius"].values[k], p.particles.rim_radius)
            np.testing.assert_array_equal(ds["asperity_radius"].values[k],
                                          p.particles.asperity_radius)
            np.testing.assert_array_equal(state.n_asperities, p.particles.n_asperities)
            np.testing.assert_allclose(state_particles(state).area, p.particles.area, rtol=1e-12)
        else:
            assert "rim_radius" not in ds and "n_asperities" not in ds
        if model == "cs":
            np.testing.assert_array_equal(state.ut, p.ut)
        else:
            assert state.ut is None and "contact" not in ds.sizes
    assert list(io.status_names(ds)) == ["ok", "dphi_underflow"]
    np.testing.assert_array_equal(ds["species"].values, [0] * (N // 2) + [1] * (N // 2))

    a = ds.attrs
    assert a["fricjam_schema"] == 1 and a["Conventions"] == "CF-1.10"
    assert (a["model"], a["N"], a["Na"], a["seed"], a["box_length"]) == (
        model, N, 8 if model == "ga" else 0, 42, 1.0)
    assert a["config_hash"] == "abc"
    assert a["measured_mu_eff_small_small"] == 0.97
    assert ("mu_eff" in a) == (model == "ga")
    assert a["protocol_dphi"] == 2e-4 and a["protocol_minimizer"] == "fire"
    for name in QuenchParameters.__dataclass_fields__:
        assert f"protocol_{name}" in a
    assert "pytest round trip" in a["history"] and a["history"][:4].isdigit()
    assert a["fricjam_version"]


def test_every_variable_has_units_and_long_name(tmp_path):
    for model in ("frictionless", "ga", "cs"):
        path = tmp_path / f"{model}.nc"
        io.write_packings(path, [synthetic(model, 0)], attrs_for(model),
                          params=QuenchParameters())
        with xr.open_dataset(path, engine="netcdf4", decode_timedelta=False) as ds:
            for name, var in ds.variables.items():
                assert var.attrs.get("long_name"), (model, name)
                assert "units" in var.attrs, (model, name)


def test_status_flags_follow_protocol_statuses(tmp_path):
    path = tmp_path / "s.nc"
    packings = [synthetic("frictionless", k, status=s) for k, s in enumerate(STATUSES)]
    io.write_packings(path, packings, attrs_for("frictionless"), params=QuenchParameters())
    ds = io.read_packings(path)
    status = ds["status"]
    assert status.dtype == np.int8
    assert status.attrs["flag_meanings"].split() == list(STATUSES)
    np.testing.assert_array_equal(status.attrs["flag_values"], np.arange(len(STATUSES)))
    assert list(io.status_names(ds)) == list(STATUSES)


def test_pressure_from_extra(tmp_path):
    path = tmp_path / "p.nc"
    io.write_packings(path, [synthetic("frictionless", 0, pressure=1.5e-7)],
                      attrs_for("frictionless"), params=QuenchParameters())
    assert io.read_packings(path)["pressure"].values[0] == 1.5e-7


def test_cs_contacts_are_the_upper_triangle_nonzeros(tmp_path):
    packings = [synthetic("cs", 0), synthetic("cs", 1)]
    path = tmp_path / "c.nc"
    io.write_packings(path, packings, attrs_for("cs"), params=QuenchParameters())
    ds = io.read_packings(path)
    assert ds.sizes["contact"] == sum(np.count_nonzero(p.ut) for p in packings)
    assert np.all(ds["contact_i"].values < ds["contact_j"].values)
    assert np.all(ds["ut"].values != 0)
    bad = synthetic("cs", 0)
    bad.ut[3, 0] = 1e-9
    with pytest.raises(ValueError, match="below the diagonal"):
        io.write_packings(tmp_path / "bad.nc", [bad], attrs_for("cs"), params=QuenchParameters())
    assert not (tmp_path / "bad.nc").exists()


def test_missing_protocol_parameters_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="params"):
        io.write_packings(tmp_path / "x.nc", [synthetic("frictionless", 0)],
                          attrs_for("frictionless"))


def test_config_hash_is_canonical():
    a = io.config_hash({"b": 1, "a": {"y": 2.5, "x": [1, 2]}})
    b = io.config_hash({"a": {"x": [1, 2], "y": 2.5}, "b": 1})
    assert a == b and len(a) == 64
    assert a != io.config_hash({"b": 2, "a": {"y": 2.5, "x": [1, 2]}})


def _leftovers(directory, name):
    return [f for f in os.listdir(directory) if f != name]


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    path = tmp_path / "a.nc"
    io.write_packings(path, [synthetic("frictionless", 0)], attrs_for("frictionless"),
                      params=QuenchParameters())
    io.write_packings(path, [synthetic("frictionless", 1)], attrs_for("frictionless"),
                      params=QuenchParameters())  # overwrite
    assert _leftovers(tmp_path, "a.nc") == []
    assert io.read_packings(path)["phi"].values[0] == synthetic("frictionless", 1).phi


def test_failed_write_keeps_the_existing_file(tmp_path, monkeypatch):
    path = tmp_path / "a.nc"
    io.write_packings(path, [synthetic("frictionless", 0)], attrs_for("frictionless"),
                      params=QuenchParameters())
    before = path.read_bytes()

    def crash(self, target, *args, **kwargs):
        with open(target, "wb") as handle:
            handle.write(b"partial garbage")
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", crash)
    with pytest.raises(OSError, match="simulated"):
        io.write_packings(path, [synthetic("frictionless", 1)], attrs_for("frictionless"),
                          params=QuenchParameters())
    assert path.read_bytes() == before
    assert _leftovers(tmp_path, "a.nc") == []
    fresh = tmp_path / "fresh.nc"
    with pytest.raises(OSError):
        io.write_packings(fresh, [synthetic("frictionless", 1)], attrs_for("frictionless"),
                          params=QuenchParameters())
    assert not fresh.exists() and _leftovers(tmp_path, "a.nc") == []


def test_schema_version_is_checked(tmp_path):
    plain = tmp_path / "plain.nc"
    xr.Dataset({"v": ("a", np.arange(3))}).to_netcdf(plain, engine="netcdf4")
    with pytest.raises(io.SchemaError, match="fricjam_schema"):
        io.read_packings(plain)
    future = tmp_path / "future.nc"
    xr.Dataset({"v": ("a", np.arange(3))}, attrs={"fricjam_schema": 2}).to_netcdf(
        future, engine="netcdf4")
    with pytest.raises(io.SchemaError, match="2"):
        io.read_packings(future)
    with pytest.raises(FileNotFoundError):
        io.read_packings(tmp_path / "missing.nc")


@pytest.mark.parametrize("model,mu,na", [("frictionless", 0.0, 0), ("ga", 1.0, 8)])
def test_file_alone_rebuilds_the_energy(tmp_path, model, mu, na):
    params = QuenchParameters()
    packing = quench(model, N, mu, na, np.random.default_rng(3), params)
    path = tmp_path / "q.nc"
    io.write_packings(path, [packing], {"model": model, "Na": na, "mu": mu, "seed": 3},
                      params=params)
    state = io.packing_state(io.read_packings(path), 0)
    assert np.all((state.x >= 0) & (state.x < 1) & (state.y >= 0) & (state.y < 1))
    # positions are wrapped into the box after the last relaxation: equal up to rounding
    particles = state_particles(state)
    energy = forces(model, state).energy
    assert energy == pytest.approx(packing.energy, rel=1e-6)
    assert np.sum(particles.area) / state.box_length**2 == pytest.approx(packing.phi, rel=1e-12)


def test_stage_of_reads_the_stage_attribute_and_defaults_to_packing():
    """One rule for a file's stage: its ``stage`` attribute; none, or an empty one, is a
    packing file."""
    import xarray as xr

    assert io.stage_of(xr.Dataset(attrs={"stage": "contacts"})) == "contacts"
    assert io.stage_of(xr.Dataset()) == "packing"
    assert io.stage_of(xr.Dataset(attrs={"stage": ""})) == "packing"
