"""Contacts stage: per-packing counts and the flat contact table agree with ContactSummary."""

import numpy as np
import pytest

from fricjam.analysis import ContactSummary
from fricjam.stages import _common, contacts, validate

from helpers import assert_round_trips, validated_files

CASES = {"ga": ("ga", 10, 0.3, 16), "cs": ("cs", 10, 0.1, 0),
         "frictionless": ("frictionless", 8, 0.0, 0)}


@pytest.fixture(scope="module")
def stages(tmp_path_factory):
    files = validated_files(tmp_path_factory.mktemp("contacts"), CASES)
    return {key: (ds, packings, st, contacts.contact_dataset(ds, st))
            for key, (ds, packings, st) in files.items()}


@pytest.mark.parametrize("key", list(CASES))
def test_counts_equal_a_direct_contact_summary(stages, key):
    ds, packings, st, c = stages[key]
    model = CASES[key][0]
    assert c.attrs["stage"] == "contacts" and c.attrs["xi_split"] == 0.5
    np.testing.assert_array_equal(c["status"].values, ds["status"].values)
    np.testing.assert_array_equal(c["mechanically_stable"].values,
                                  st["mechanically_stable"].values)
    np.testing.assert_array_equal(c["phi"].values, ds["phi"].values)
    cp = c["contact_packing"].values
    for k, packing in enumerate(packings):
        summary = ContactSummary().compute(model, packing)
        for name in ("n_pp", "n_rattlers", "n_nonrattlers", "n_caa", "n_single", "n_double",
                     "n_triple", "n_low", "n_high", "n_sliding"):
            assert c[name].values[k] == getattr(summary, name), (name, k)
        np.testing.assert_allclose(c["z_pp"].values[k], summary.z_pp, rtol=1e-12)
        np.testing.assert_allclose(c["nu"].values[k], summary.nu, rtol=1e-12, equal_nan=True)
        bonds = summary.bonds.select(summary.nonrattler_bonds)
        sel = cp == k
        assert sel.sum() == summary.n_pp
        np.testing.assert_array_equal(c["contact_i"].values[sel], bonds.i)
        np.testing.assert_array_equal(c["contact_j"].values[sel], bonds.j)
        np.testing.assert_allclose(c["f_n"].values[sel], bonds.f_n, rtol=1e-9)
        np.testing.assert_allclose(c["f_t"].values[sel], bonds.f_t, rtol=1e-9,
                                   atol=1e-12 * np.max(bonds.f_n))
        np.testing.assert_allclose(c["xi"].values[sel], bonds.xi, rtol=1e-8, atol=1e-9,
                                   equal_nan=True)
        np.testing.assert_array_equal(c["n_asperity_contacts"].values[sel],
                                      bonds.n_asperity_contacts)
        np.testing.assert_array_equal(c["sliding"].values[sel], bonds.sliding)
        rattler = st["rattler"].values[k].astype(bool)
        assert not rattler[c["contact_i"].values[sel]].any()
        assert not rattler[c["contact_j"].values[sel]].any()
    assert c["sliding"].dtype == np.int8
    if model == "frictionless":
        assert np.isnan(c["xi"].values).all() and c.sizes["contact"] > 0
        assert (c["n_low"].values == 0).all() and (c["n_high"].values == 0).all()
    else:
        assert np.isfinite(c["xi"].values).all()
        np.testing.assert_array_equal(c["n_low"].values + c["n_high"].values, c["n_pp"].values)


def test_ga_packings_are_nearly_isostatic(stages):
    _, _, st, c = stages["ga"]
    ok = c["mechanically_stable"].values == 1
    assert ok.any()
    caa = c["n_caa"].values[ok]
    kept = c["n_nonrattlers"].values[ok]
    assert np.all(np.abs(caa - (3 * kept - 1)) <= 1)


def test_xi_split_moves_contacts_between_classes(stages):
    ds, _, st, c = stages["cs"]
    high = contacts.contact_dataset(ds, st, xi_split=0.9)
    assert high.attrs["xi_split"] == 0.9
    xi = c["xi"].values
    cp = c["contact_packing"].values
    for k in range(ds.sizes["packing"]):
        assert high["n_high"].values[k] == int(np.sum(xi[cp == k] >= 0.9))
    assert high["n_high"].values.sum() <= c["n_high"].values.sum()
    np.testing.assert_array_equal(high["n_pp"].values, c["n_pp"].values)
    with pytest.raises(ValueError, match="xi_split"):
        contacts.contact_dataset(ds, st, xi_split=0.0)


def test_a_foreign_stability_file_is_refused(stages):
    ga_ds, _, ga_st, _ = stages["ga"]
    cs_ds, _, cs_st, _ = stages["cs"]
    with pytest.raises(ValueError, match="model differs"):
        contacts.contact_dataset(cs_ds, ga_st)
    assert "model differs" in _common.stability_mismatch(cs_ds, ga_st)
    assert _common.stability_mismatch(ga_ds, ga_st) is None
    other = ga_st.copy()
    other.attrs = dict(ga_st.attrs, seed=5)
    assert _common.stability_mismatch(ga_ds, other).startswith("seed differs")
    other.attrs = dict(ga_st.attrs, mu=0.5)
    assert _common.stability_mismatch(ga_ds, other).startswith("mu differs")
    fewer = ga_st.isel(packing=slice(0, 2))
    fewer.attrs = dict(ga_st.attrs)
    assert _common.stability_mismatch(ga_ds, fewer).startswith("packings differs")
    assert "not a stability file" in _common.stability_mismatch(ga_ds, ga_ds)
    with pytest.raises(ValueError, match="not a packing file"):
        contacts.contact_dataset(ga_st, ga_st)


def test_rattler_masks_must_agree(stages):
    ds, _, st, _ = stages["ga"]
    tampered = st.copy(deep=True)
    mask = tampered["rattler"].values
    mask[0, :] = 1 - mask[0, :]
    tampered["rattler"].values = mask
    with pytest.raises(ValueError, match="rattlers"):
        contacts.contact_dataset(ds, tampered)


def test_paper_rule_stability_file_is_followed(stages):
    ds, packings, _, _ = stages["ga"]
    st = validate.validate_packings(ds, rattler_rule="paper")
    c = contacts.contact_dataset(ds, st)
    assert c.attrs["rattler_rule"] == "paper"
    for k, packing in enumerate(packings):
        summary = ContactSummary().compute("ga", packing, rule="paper")
        assert c["n_pp"].values[k] == summary.n_pp
        assert c["n_rattlers"].values[k] == summary.n_rattlers_paper


def test_contacts_file_round_trips(stages, tmp_path):
    _, _, _, c = stages["frictionless"]
    assert c.attrs["stage"] == "contacts"
    assert_round_trips(c, tmp_path)


@pytest.mark.parametrize("key", list(CASES))
def test_contact_numbers_under_both_rattler_rules(stages, key):
    """z_pp under each rule from the bond table directly: the configured rule reproduces
    z_pp; the paper's literal rule (fewer than 3 contacts, once) is the stability file's."""
    ds, packings, st, c = stages[key]
    for k, packing in enumerate(packings):
        bonds = ContactSummary().compute(CASES[key][0], packing).bonds
        degree = np.bincount(bonds.i, minlength=len(packing.x)) + \
            np.bincount(bonds.j, minlength=len(packing.x))
        paper = degree < 3
        assert c["n_rattlers_paper"].values[k] == paper.sum() == st["n_rattlers_paper"].values[k]
        kept = ~(paper[bonds.i] | paper[bonds.j])
        n_kept = len(paper) - paper.sum()
        np.testing.assert_allclose(c["z_pp_paper"].values[k], 2 * kept.sum() / n_kept)
        assert c["n_pp_paper"].values[k] == kept.sum()
        np.testing.assert_allclose(c["z_pp_constraints"].values[k], c["z_pp"].values[k])
        assert c["n_rattlers_constraints"].values[k] == c["n_rattlers"].values[k]


def test_measured_mobilization_divides_by_the_pair_types_friction(stages):
    ds, packings, st, _ = stages["ga"]
    friction = {"small_small": 0.25, "small_large": 0.2, "large_large": 0.15}
    ds = ds.assign_attrs({f"measured_mu_eff_{p}": v for p, v in friction.items()})
    c = contacts.contact_dataset(ds, st)
    mu = float(ds.attrs["mu"])
    s = ds["outer_radius"].values[c["contact_packing"].values]
    rows = np.arange(c.sizes["contact"])
    large_i = np.isclose(s[rows, c["contact_i"].values], s.max(axis=1))
    large_j = np.isclose(s[rows, c["contact_j"].values], s.max(axis=1))
    mu_pair = np.choose(large_i.astype(int) + large_j, list(friction.values()))
    assert len(set(mu_pair)) > 1  # the packings hold more than one pair type
    np.testing.assert_allclose(c["xi_measured"].values * mu_pair, c["xi"].values * mu,
                               rtol=1e-12)
    split = c.attrs["xi_split"]
    for k in range(c.sizes["packing"]):
        xi = c["xi_measured"].values[c["contact_packing"].values == k]
        assert c["n_low_measured"].values[k] == np.sum(xi < split)
        assert c["n_high_measured"].values[k] == np.sum(xi >= split)
    # without the attributes there is no measured friction; CS friction is exact
    assert np.all(np.isnan(stages["ga"][3]["xi_measured"].values))
    np.testing.assert_array_equal(stages["cs"][3]["xi_measured"].values,
                                  stages["cs"][3]["xi"].values)
