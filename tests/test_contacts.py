"""Contact tables on hand-placed pairs: GA contact classes, force projections, CS mobilization."""

import math

import numpy as np
import pytest

from fricjam.analysis import ContactSummary, contact_bonds, packing_mu
from fricjam.geometry import candidate_pairs, pair_images
from fricjam.models import cs
from fricjam.particles import GAGeometry, ga_disks, smooth_disks

from helpers import SCALE, ga_pair, packing


@pytest.mark.parametrize("mu_eff", [0.1, 0.5, 1.0])
def test_single_and_double_asperity_contacts(mu_eff):
    b = contact_bonds("ga", ga_pair(mu_eff, "single"))
    assert len(b) == 1 and (b.i[0], b.j[0]) == (0, 1)
    assert (b.n_aa[0], b.n_ac[0], b.n_ca[0], b.n_asperity_contacts[0]) == (1, 0, 0, 1)
    sigma = 0.24
    gap = 1e-4 * ga_disks(2, mu_eff, 16).scaled(SCALE).asperity_radius.sum()
    assert b.f_n[0] == pytest.approx(gap / sigma**2, rel=1e-9)
    assert abs(b.f_t[0]) < 1e-12 * b.f_n[0]
    assert b.xi[0] < 1e-9 and b.mu == pytest.approx(mu_eff, rel=1e-12)

    b = contact_bonds("ga", ga_pair(mu_eff, "double"))
    assert (b.n_aa[0], b.n_ac[0], b.n_ca[0], b.n_asperity_contacts[0]) == (2, 0, 0, 2)
    assert b.f_n[0] > 0 and abs(b.f_t[0]) < 1e-9 * b.f_n[0]


@pytest.mark.parametrize("size,counts", [("common_rho", (2, 0, 1, 3)),
                                         ("own_rho", (2, 2, 1, 5))])
def test_triple_asperity_contact(size, counts):
    """mu_eff = 3 > sqrt(3): the large disk's asperity in the small disk's groove also
    touches the small core (docs/model.md#effective-friction). With ``own_rho`` the large
    disk's asperities are smaller (a/R from its 22 asperities): the two small asperities
    the seated one touches then reach the large core too, 1.385 from its centre against a
    contact distance R + a = 1.395 (outer radius 1 units)."""
    b = contact_bonds("ga", ga_pair(3.0, "triple", geometry=GAGeometry(large_asperity_size=size)))
    assert (b.n_aa[0], b.n_ac[0], b.n_ca[0], b.n_asperity_contacts[0]) == counts


@pytest.mark.parametrize("contact", ["single", "double", "triple"])
def test_bond_table_is_invariant_under_rotation_and_periodic_shift(contact):
    mu_eff = 3.0 if contact == "triple" else 0.3
    ref = contact_bonds("ga", ga_pair(mu_eff, contact))
    for angle, x0, y0 in [(0.7, 0.3, 0.5), (2.5, 0.95, 0.02), (-1.9, 0.01, 0.97)]:
        b = contact_bonds("ga", ga_pair(mu_eff, contact, x0, y0, angle))
        assert len(b) == 1
        assert b.n_asperity_contacts[0] == ref.n_asperity_contacts[0]
        assert b.f_n[0] == pytest.approx(ref.f_n[0], rel=1e-6)
        assert b.f_t[0] == pytest.approx(ref.f_t[0], rel=1e-6, abs=1e-9 * ref.f_n[0])


def test_projection_on_an_oblique_asperity_contact():
    """Tips of unequal disks tilted by the same angle: the force has a tangential part."""
    mu_eff = 0.5
    p = ga_disks(2, mu_eff, 16).scaled(SCALE)
    R, a = p.rim_radius, p.asperity_radius
    tilt = 0.15
    target = (a[0] + a[1]) * (1.0 - 1e-3)
    rise = (R[1] - R[0]) * math.sin(tilt)
    dist = (R[0] + R[1]) * math.cos(tilt) + math.sqrt(target**2 - rise**2)
    for angle in (0.0, 1.1):
        n = np.array([math.cos(angle), math.sin(angle)])
        t = np.array([-n[1], n[0]])
        ri = np.array([0.4, 0.4])
        rj = ri + dist * n
        b = contact_bonds("ga", packing(p, [ri[0], rj[0]], [ri[1], rj[1]],
                                        [angle + tilt, angle + math.pi - tilt]))
        assert b.n_asperity_contacts.tolist() == [1]
        pi_ = ri + R[0] * np.array([math.cos(angle + tilt), math.sin(angle + tilt)])
        pj_ = rj + R[1] * np.array([math.cos(angle + math.pi - tilt),
                                    math.sin(angle + math.pi - tilt)])
        sep = pj_ - pi_
        force_on_j = (target / (1.0 - 1e-3) - np.linalg.norm(sep)) / 0.24**2 * sep / np.linalg.norm(sep)
        assert b.f_n[0] == pytest.approx(force_on_j @ n, rel=1e-9)
        assert b.f_t[0] == pytest.approx(force_on_j @ t, rel=1e-9)
        assert b.f_t[0] > 0.05 * b.f_n[0]
        assert b.xi[0] == pytest.approx(abs(force_on_j @ t) / (mu_eff * (force_on_j @ n)),
                                        rel=1e-9)


def test_no_contact_just_outside_and_mu_recovered_from_geometry():
    p = ga_disks(2, 0.2, 16).scaled(SCALE)
    pk = packing(p, [0.3, 0.3 + 0.24 * (1 + 1e-9)], [0.5, 0.5], [0.0, math.pi])
    assert len(contact_bonds("ga", pk)) == 0
    assert packing_mu("ga", pk) == pytest.approx(0.2, rel=1e-12)
    assert packing_mu("ga", pk, mu=0.7) == 0.7
    assert packing_mu("frictionless", pk) == 0.0


def test_frictionless_pair():
    p = smooth_disks(2).scaled(SCALE)
    dist = 0.24 * (1 - 1e-3)
    angle = 0.4
    pk = packing(p, [0.9, 0.9 + dist * math.cos(angle)], [0.9, 0.9 + dist * math.sin(angle)],
                 [0.0, 0.0])
    b = contact_bonds("frictionless", pk)
    assert len(b) == 1
    assert b.f_n[0] == pytest.approx(0.24e-3 / 0.24**2, rel=1e-9)
    assert abs(b.f_t[0]) < 1e-12
    assert np.isnan(b.xi[0]) and b.n_asperity_contacts[0] == 1 and not b.sliding[0]


def cs_pair(mu, spin):
    """Two overlapping CS disks; rotate disk 0 by ``spin`` (u = s theta) with the history on."""
    p = smooth_disks(2).scaled(SCALE)
    s = p.outer_radius
    box = 1.0
    x = np.array([0.3, 0.3 + 0.24 * (1 - 1e-3)])
    y = np.array([0.5, 0.5])
    n = 2
    ut = np.zeros((n, n))
    pi, pj = candidate_pairs(x, y, s, box, 0.0, 0.0)
    f = [np.zeros(n) for _ in range(3)]
    dd = [np.zeros(n), np.zeros(n), np.array([spin, 0.0])]
    cs.energy_forces(x, y, s, box, 0.0, pi, pj, pair_images(x, y, box, 0.0, pi, pj), ut, 1.0 / 3.0,
                     mu, *f, *dd, True)
    return packing(p, x, y, [0.0, 0.0], ut=ut), ut


@pytest.mark.parametrize("mu", [0.01, 0.3, 2.0])
def test_sliding_cs_contact_has_mobilization_one(mu):
    pk, ut = cs_pair(mu, spin=1e-2)  # far beyond the Coulomb cap
    b = contact_bonds("cs", pk, mu=mu)
    assert len(b) == 1 and bool(b.sliding[0])
    assert abs(b.xi[0] - 1.0) < 1e-9
    kn = 1.0 / 0.24**2
    assert b.f_n[0] == pytest.approx(kn * 0.24e-3, rel=1e-9)
    assert b.f_t[0] == pytest.approx(kn / 3.0 * ut[0, 1], rel=1e-12)

    # a small rotation stays below the cap: the contact sticks
    fn = kn * 0.24e-3
    spin = 0.5 * mu * fn / (kn / 3.0)
    pk, ut = cs_pair(mu, spin=spin)
    b = contact_bonds("cs", pk, mu=mu)
    assert not b.sliding[0]
    assert b.xi[0] == pytest.approx(0.5, rel=1e-9)


def test_cs_needs_mu_and_history():
    pk, _ = cs_pair(0.3, 1e-2)
    with pytest.raises(ValueError, match="pass mu"):
        contact_bonds("cs", pk)
    pk.ut = None
    with pytest.raises(ValueError, match="history"):
        contact_bonds("cs", pk, mu=0.3)
    with pytest.raises(ValueError, match="model"):
        contact_bonds("hertz", pk)


def test_summary_of_a_two_disk_packing():
    # a triple contact holds both disks under the GA rule; the paper rule removes both
    # (common_rho: the geometry where the pair has exactly three asperity-level contacts)
    s = ContactSummary().compute("ga", ga_pair(3.0, "triple",
                                               geometry=GAGeometry(large_asperity_size="common_rho")))
    assert (s.n_nonrattlers, s.n_rattlers, s.n_pp, s.n_caa) == (2, 0, 1, 3)
    assert (s.n_single, s.n_double, s.n_triple) == (0, 0, 1)
    assert s.z_pp == 1.0 and s.n_isostatic == 5
    assert s.nu == pytest.approx((4 / 3) / 2)
    assert s.n_rattlers_paper == 2 and s.n_rattlers_constraints == 0
    assert s.n_low + s.n_high == 1

    s = ContactSummary().compute("ga", ga_pair(3.0, "triple"), rule="paper")
    assert s.n_rattlers == 2 and s.n_pp == 0 and s.n_caa == 0 and math.isnan(s.z_pp)
    assert s.nu == pytest.approx((1 / 3 + 2) / 2)

    s = ContactSummary().compute("ga", ga_pair(0.5, "double"))
    assert s.n_rattlers == 2 and s.n_pp == 0
    assert len(s.bonds) == 1 and not s.nonrattler_bonds[0]
    assert set(s.scalars()) == set(ContactSummary.SCALARS)
    assert "n_rattlers=2" in repr(s)
    with pytest.raises(ValueError, match="rule"):
        ContactSummary().compute("ga", ga_pair(0.5, "double"), rule="literal")


def test_summary_counts_mobilization_classes():
    pk, _ = cs_pair(0.3, 1e-2)
    s = ContactSummary().compute("cs", pk, mu=0.3)
    # each CS disk has 1 contact: rattlers under the 2-contact rule
    assert s.n_rattlers == 2 and s.n_high == 0
    assert s.bonds.sliding.tolist() == [True]
    # on the bond table itself the classes are direct
    assert (s.bonds.xi >= 0.5).sum() == 1
    assert math.isnan(s.nu)


def test_io_packing_state_gives_the_same_table():
    """A packing read back from a dataset (``io.PackingState``) carries its own mu, kt_ratio."""
    io = pytest.importorskip("fricjam.io")
    pk, ut = cs_pair(0.3, 1e-2)
    p = pk.particles
    state = io.PackingState(model="cs", mu=0.3, box_length=1.0, x=pk.x, y=pk.y,
                            theta=pk.theta, outer_radius=p.outer_radius,
                            rim_radius=p.rim_radius, asperity_radius=p.asperity_radius,
                            n_asperities=p.n_asperities, ut=ut)
    a = contact_bonds("cs", pk, mu=0.3)
    b = contact_bonds("cs", state)
    for name, value in a.columns().items():
        assert np.array_equal(value, getattr(b, name)), name
    ga_pk = ga_pair(0.5, "double")
    q = ga_pk.particles
    state = io.PackingState(model="ga", mu=0.5, box_length=1.0, x=ga_pk.x, y=ga_pk.y,
                            theta=ga_pk.theta, outer_radius=q.outer_radius,
                            rim_radius=q.rim_radius, asperity_radius=q.asperity_radius,
                            n_asperities=q.n_asperities, ut=None)
    assert ContactSummary().compute("ga", state).n_caa == 0  # 2 asperity contacts: rattlers
    assert contact_bonds("ga", state).n_asperity_contacts.tolist() == [2]
