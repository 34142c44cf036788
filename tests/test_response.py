"""Response stage: quasistatic compression and shear against linear response."""

import numpy as np
import pytest

from fricjam import geometry, io
from fricjam.analysis import ContactSummary
from fricjam.models import ga
from fricjam.stages import validate
from fricjam.stages.response import (KINDS, ResponseParameters, deformation_vector,
                                     mode_overlaps, perturb, reference_state,
                                     response_dataset)

from helpers import write_file

PARAMS = ResponseParameters(steps=4)


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    directory = tmp_path_factory.mktemp("response")
    ds, _ = write_file(directory / "ga.nc", "ga", 10, 0.1, 16, seeds=(0, 1, 2))
    return ds, validate.validate_packings(ds)


def _forces(state, offset, scale=1.0):
    """Generalized forces ``(3, N)`` of a GA state (sizes times ``scale``, LE ``offset``)."""
    x, y = state.x.copy(), state.y.copy()
    s = state.outer_radius * scale
    geometry.wrap_positions(x, y, state.box_length, offset)
    pi, pj = geometry.candidate_pairs(x, y, s, state.box_length, offset, 0.0)
    f = np.zeros((3, state.n))
    ga.energy_forces(x, y, state.theta, s, state.rim_radius * scale,
                     state.asperity_radius * scale, state.core_radius * scale,
                     state.n_asperities, state.box_length,
                     offset, pi, pj, f[0], f[1], f[2], ga.scratch_buffer(state.n_asperities))
    return f


def _linear_response(reference, rattler, kind, amount, phi):
    """``H^+ dF``: the displacement the dynamical matrix predicts for a small perturbation."""
    h = 1e-10  # far below the overlaps (~1e-6 relative), so the forces stay linear
    if kind == "shear":
        df = (_forces(reference, h) - _forces(reference, -h)) / (2 * h) * amount
    else:  # sizes scale by sqrt(1 + dphi/phi)
        ds = 0.5 * amount / phi
        df = (_forces(reference, 0.0, 1 + h) - _forces(reference, 0.0, 1 - h)) / (2 * h) * ds
    hess = validate.dynamical_matrix("ga", reference, rattler)
    kept = np.flatnonzero(~rattler)
    rhs = df[:, kept].T.ravel()
    disp = np.zeros((3, reference.n))
    disp[:, kept] = (np.linalg.pinv(hess, rcond=1e-12) @ rhs).reshape(-1, 3).T
    return deformation_vector(disp, kept, 3)


@pytest.mark.parametrize("kind", KINDS)
def test_small_strain_response_matches_linear_response(packing, kind):
    ds, stab = packing
    k = int(np.flatnonzero(stab.mechanically_stable.values)[0])
    state = io.packing_state(ds, k)
    phi = float(ds.phi.values[k])
    reference, ok = reference_state("ga", state, PARAMS, phi)
    assert ok
    rattler = ContactSummary().compute("ga", reference).rattlers
    disp, ok = perturb("ga", reference, kind, PARAMS, phi + PARAMS.dphi0)
    assert ok
    measured = deformation_vector(disp, np.flatnonzero(~rattler), 3)
    linear = _linear_response(reference, rattler, kind, PARAMS.total, phi + PARAMS.dphi0)
    assert np.linalg.norm(measured - linear) < 1e-3 * np.linalg.norm(linear)


def test_response_dataset_overlaps_sum_to_one(packing):
    ds, stab = packing
    out = response_dataset(ds, stab, PARAMS)
    assert out.attrs["stage"] == "response" and out.attrs["response_steps"] == 4
    analysed = np.flatnonzero(out.response_status.values == 0)
    assert analysed.size == int(stab.mechanically_stable.values.sum())
    for k in analysed:
        sel = out.mode_packing.values == k
        assert sel.sum() == 3 * out.n_nonrattlers.values[k]
        for kind in KINDS:
            overlap = out[f"overlap_{kind}"].values[sel]
            assert overlap.sum() == pytest.approx(1.0)
            # the mean translation is removed: nothing on the two zero modes
            assert overlap[out.positive.values[sel] == 0].sum() < 1e-8
            assert out[f"norm_{kind}"].values[k] > 0


def test_overlap_of_an_eigenvector_is_one_on_it():
    rng = np.random.default_rng(1)
    q, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    o = mode_overlaps(q, 3.0 * q[:, 4])
    assert o[4] == pytest.approx(1.0) and o.sum() == pytest.approx(1.0)
    assert np.all(np.isnan(mode_overlaps(q, np.zeros(9))))


def test_response_refuses_cs_and_bad_parameters(packing):
    ds, stab = packing
    with pytest.raises(ValueError, match="steps must be >= 1"):
        response_dataset(ds, stab, ResponseParameters(steps=0))
    with pytest.raises(ValueError, match="total must be a positive number"):
        response_dataset(ds, stab, ResponseParameters(total=-1.0))
    cs_ds = ds.assign_attrs(model="cs")
    with pytest.raises(ValueError, match="not cs"):
        response_dataset(cs_ds, stab.assign_attrs(model="cs"), PARAMS)
