"""Particle shapes: exact union-of-disks areas, the mu_eff <-> rho map, GA disk sets."""

import math

import numpy as np
import pytest

import reference as ref
from fricjam import particles

MU_EFFS = [1e-3, 0.1, 1.0, 10.0]
NAS = [8, 16, 32]


# --- union of disks: closed forms -------------------------------------------------------


def test_single_disk_area():
    """One disk has area pi r^2 wherever it sits."""
    for cx, cy, r in [(0.0, 0.0, 1.0), (0.3, -0.2, 1.7), (-12.5, 4.0, 0.01)]:
        assert particles.union_of_disks_area([cx], [cy], [r]) == pytest.approx(
            math.pi * r * r, rel=1e-14)


@pytest.mark.parametrize("r1,r2", [(1.0, 1.0), (1.0, 0.7), (0.3, 1.1)])
@pytest.mark.parametrize("d", [0.05, 0.45, 0.9, 1.3, 1.69, 1.95])
def test_two_disks_lens_formula(r1, r2, d):
    """Two overlapping disks: pi r1^2 + pi r2^2 minus the lens (closed form), any direction."""
    expected = ref.lens_union_area(r1, r2, d)
    for angle in (0.0, 0.7, 2.5, -2.0):
        cx = [0.2, 0.2 + d * math.cos(angle)]
        cy = [-0.1, -0.1 + d * math.sin(angle)]
        assert particles.union_of_disks_area(cx, cy, [r1, r2]) == pytest.approx(
            expected, rel=1e-12)
        # and in the other order
        assert particles.union_of_disks_area(cx[::-1], cy[::-1], [r2, r1]) == pytest.approx(
            expected, rel=1e-12)


def test_disk_inside_another_and_disjoint_and_identical():
    """Nested disks count once, disjoint disks add, identical disks count once."""
    assert particles.union_of_disks_area([0, 0.2], [0, -0.1], [1.0, 0.5]) == pytest.approx(
        math.pi, rel=1e-14)
    assert particles.union_of_disks_area([0.2, 0], [-0.1, 0], [0.5, 1.0]) == pytest.approx(
        math.pi, rel=1e-14)
    assert particles.union_of_disks_area([0, 3.0], [0, 0], [1.0, 0.5]) == pytest.approx(
        math.pi * 1.25, rel=1e-14)
    assert particles.union_of_disks_area([0.1, 0.1, 0.1], [0, 0, 0], [0.8] * 3) == pytest.approx(
        math.pi * 0.64, rel=1e-14)


def test_reference_quadrature_is_exact_on_closed_forms():
    """The test's own quadrature reference reproduces the closed forms (so it can judge)."""
    for r1, r2, d in [(1.0, 0.7, 0.4), (1.0, 1.0, 1.5), (0.3, 1.1, 1.0)]:
        got = ref.union_area_quadrature([0.0, d * 0.6], [0.0, d * 0.8], [r1, r2], order=60)
        assert got == pytest.approx(ref.lens_union_area(r1, r2, d), rel=1e-11)


# --- union of disks: general sets -------------------------------------------------------


def _wraparound_case():
    """A unit disk whose first covered arc (+-0.1 rad around angle 0) is overlapped by a
    second covered arc [-0.8, 0.2] that wraps past the start of the first."""

    def covering(angle, half, rad):  # disk of radius rad cutting the unit circle at angle+-half
        c = math.cos(half)
        d = c + math.sqrt(c * c - 1 + rad * rad)
        return d * math.cos(angle), d * math.sin(angle)

    a = covering(0.0, 0.1, 0.3)
    b = covering(-0.3, 0.5, 0.8)
    return [0.0, a[0], b[0]], [0.0, a[1], b[1]], [1.0, 0.3, 0.8]


def test_union_area_wraparound_of_covered_arcs(rng):
    """Three disks where one covered arc wraps past another: area equals Monte Carlo."""
    cx, cy, r = _wraparound_case()
    got = particles.union_of_disks_area(cx, cy, r)
    exact = ref.union_area_quadrature(cx, cy, r, order=60)
    mc, err = ref.union_area_monte_carlo(cx, cy, r, 1_000_000, rng)
    assert abs(exact - mc) < 5 * err  # the reference itself is sound
    assert got == pytest.approx(exact, rel=1e-9)


def test_union_area_independent_of_disk_order(rng):
    """The area of a union does not depend on the order the disks are listed in."""
    cx, cy, r = (np.array(v) for v in _wraparound_case())
    areas = [particles.union_of_disks_area(cx[p], cy[p], r[p])
             for p in ([0, 1, 2], [0, 2, 1], [1, 0, 2], [2, 1, 0])]
    np.testing.assert_allclose(areas, areas[0], rtol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_union_area_random_sets_vs_quadrature(seed):
    """Random clusters of 3-7 overlapping disks: area equals an independent quadrature."""
    g = np.random.default_rng(seed)
    n = g.integers(3, 8)
    cx = g.uniform(-1, 1, n)
    cy = g.uniform(-1, 1, n)
    r = g.uniform(0.3, 1.0, n)
    got = particles.union_of_disks_area(cx, cy, r)
    assert got == pytest.approx(ref.union_area_quadrature(cx, cy, r, order=60), rel=1e-9)


# --- GA particle areas ------------------------------------------------------------------


def _shape(mu_eff, na, n_asp):
    rho = particles.rho_from_mu_eff(mu_eff, na)
    rim = 1.0 / (1.0 + rho)
    return rim, rho * rim, n_asp


def _counts(na):
    return sorted({na, particles.large_asperity_count(na, "similar")})


@pytest.mark.parametrize("mu_eff", MU_EFFS)
@pytest.mark.parametrize("na", NAS)
def test_ga_area_vs_monte_carlo(rng, mu_eff, na):
    """GA particle area (core + asperities, small and large counts) equals Monte Carlo."""
    for n_asp in _counts(na):
        rim, asp, _ = _shape(mu_eff, na, n_asp)
        got = particles.ga_particle_area(rim, asp, n_asp)
        mc, err = ref.union_area_monte_carlo(*ref.ga_shape_disks(rim, asp, n_asp),
                                             1_000_000, rng)
        assert abs(got - mc) < 5 * err, (n_asp, got, mc, err)


@pytest.mark.parametrize("mu_eff", MU_EFFS)
@pytest.mark.parametrize("na", NAS)
def test_ga_area_vs_quadrature(mu_eff, na):
    """GA particle area equals an independent high-order quadrature to 1e-9."""
    for n_asp in _counts(na):
        rim, asp, _ = _shape(mu_eff, na, n_asp)
        got = particles.ga_particle_area(rim, asp, n_asp)
        exact = ref.union_area_quadrature(*ref.ga_shape_disks(rim, asp, n_asp), order=40)
        assert got == pytest.approx(exact, rel=1e-9)
        assert got < math.pi * (rim + asp) ** 2  # strictly inside the outer circle
        assert got > math.pi * rim**2


@pytest.mark.parametrize("na", NAS)
@pytest.mark.parametrize("rho", [1.97, 1.99, 1.999])
def test_ga_area_near_core_tangency(na, rho):
    """a/R just below 2 (core almost inside each asperity): area still exact, < pi s^2.

    These are mu_eff of about 0.097 (Na = 8), 0.049 (Na = 16), 0.0245 (Na = 32), inside the
    paper's range.
    """
    mu_eff = particles.mu_eff_from_rho(rho, na)
    p = particles.ga_disks(2, mu_eff, na)
    for k in (0, 1):
        rim, asp, n_asp = p.rim_radius[k], p.asperity_radius[k], int(p.n_asperities[k])
        exact = ref.union_area_quadrature(*ref.ga_shape_disks(rim, asp, n_asp), order=40)
        assert p.area[k] < math.pi * p.outer_radius[k] ** 2
        assert p.area[k] == pytest.approx(exact, rel=1e-9), (mu_eff, n_asp)


def test_ga_area_limits():
    """Huge asperities (mu_eff -> 0) fill the outer disk (s = 1): area -> pi."""
    for na in NAS:
        area = particles.ga_particle_area(*_shape(1e-4, na, na))
        assert area == pytest.approx(math.pi, rel=1e-3)
        assert area < math.pi


# --- mu_eff <-> rho ----------------------------------------------------------------------


@pytest.mark.parametrize("na", [3, 8, 11, 16, 22, 32, 45])
def test_rho_and_mu_eff_are_inverses(na):
    """rho_from_mu_eff and mu_eff_from_rho invert each other."""
    for mu in np.logspace(-3, 1, 13):
        rho = particles.rho_from_mu_eff(mu, na)
        assert particles.mu_eff_from_rho(rho, na) == pytest.approx(mu, rel=1e-9)
        assert particles.rho_from_mu_eff(particles.mu_eff_from_rho(rho, na), na) == \
            pytest.approx(rho, rel=1e-12)


@pytest.mark.parametrize("na", NAS)
@pytest.mark.parametrize("mu_eff", MU_EFFS)
def test_mu_eff_is_groove_tilt(na, mu_eff):
    """mu_eff = tan of the contact-normal tilt of an asperity resting in a groove."""
    rho = particles.rho_from_mu_eff(mu_eff, na)
    rim, asp = 1.0, rho
    # two adjacent asperities of the lower disk at angles -+pi/na around the y axis
    p1 = np.array([rim * math.sin(-math.pi / na), rim * math.cos(math.pi / na)])
    p2 = np.array([-p1[0], p1[1]])
    # the resting asperity touches both (distance 2a), on the symmetry axis x = 0
    h = math.sqrt((2 * asp) ** 2 - p1[0] ** 2)
    c = np.array([0.0, p1[1] + h])
    normal = (c - p2) / np.linalg.norm(c - p2)
    # the line of centres of the two disks is the symmetry axis (0, 1)
    tilt = abs(normal[0]) / abs(normal[1])
    assert tilt == pytest.approx(mu_eff, rel=1e-9)


# --- GA particle sets --------------------------------------------------------------------


@pytest.mark.parametrize("convention", ["similar", "same_count"])
@pytest.mark.parametrize("mu_eff", MU_EFFS)
@pytest.mark.parametrize("na", NAS)
def test_ga_disks_shapes(convention, mu_eff, na):
    """Outer radii 1 : 1.4 exactly, s = R + a, one rho (``common_rho``), asperity counts per
    convention."""
    n = 10
    p = particles.ga_disks(n, mu_eff, na, particles.GAGeometry(
        large_asperities=convention, large_asperity_size="common_rho"))
    small, large = slice(0, n // 2), slice(n // 2, n)
    assert p.n == n
    np.testing.assert_array_equal(p.outer_radius[small], 1.0)
    assert np.all(p.outer_radius[large] / p.outer_radius[small] == 1.4)
    np.testing.assert_allclose(p.rim_radius + p.asperity_radius, p.outer_radius, rtol=1e-15)
    rho = particles.rho_from_mu_eff(mu_eff, na)
    np.testing.assert_allclose(p.asperity_radius / p.rim_radius, rho, rtol=1e-14)
    assert np.all(p.n_asperities[small] == na)
    expected_large = round(1.4 * na) if convention == "similar" else na
    assert np.all(p.n_asperities[large] == expected_large)
    np.testing.assert_allclose(
        p.area[small], particles.ga_particle_area(p.rim_radius[0], p.asperity_radius[0], na),
        rtol=1e-14)
    np.testing.assert_allclose(
        p.area[large],
        particles.ga_particle_area(p.rim_radius[-1], p.asperity_radius[-1], expected_large),
        rtol=1e-14)


def test_large_asperity_counts():
    """'similar' gives round(1.4 Na): 11, 22, 45 for Na = 8, 16, 32."""
    assert [particles.large_asperity_count(na, "similar") for na in NAS] == [11, 22, 45]
    assert [particles.large_asperity_count(na, "same_count") for na in NAS] == NAS


def test_scaling_keeps_shapes():
    """A common size factor scales lengths by f and areas by f^2, shapes unchanged."""
    p = particles.ga_disks(6, 0.3, 16)
    q = p.scaled(0.07)
    np.testing.assert_allclose(q.outer_radius, 0.07 * p.outer_radius, rtol=1e-15)
    np.testing.assert_allclose(q.asperity_radius / q.rim_radius,
                               p.asperity_radius / p.rim_radius, rtol=1e-14)
    np.testing.assert_allclose(q.area, 0.07**2 * p.area, rtol=1e-14)
    np.testing.assert_array_equal(q.n_asperities, p.n_asperities)


def test_smooth_disks():
    """Smooth disks: rim = outer radius, no asperities, area pi s^2, ratio 1.4."""
    p = particles.smooth_disks(8)
    np.testing.assert_array_equal(p.outer_radius, [1, 1, 1, 1, 1.4, 1.4, 1.4, 1.4])
    np.testing.assert_array_equal(p.rim_radius, p.outer_radius)
    assert np.all(p.asperity_radius == 0) and np.all(p.n_asperities == 0)
    np.testing.assert_allclose(p.area, np.pi * p.outer_radius**2, rtol=1e-15)


@pytest.mark.parametrize("n", [7, 1, 0, -2, 3, 2.5])
def test_bad_particle_number_raises(n):
    """Odd N, N < 2 or non-integer N is a ValueError naming N."""
    with pytest.raises(ValueError, match=r"\bN\b"):
        particles.ga_disks(n, 0.1, 16)
    with pytest.raises(ValueError, match=r"\bN\b"):
        particles.smooth_disks(n)


@pytest.mark.parametrize("na", [2, 0, -8, 3.5])
def test_bad_asperity_count_raises(na):
    """Na < 3 or non-integer Na is a ValueError naming Na."""
    with pytest.raises(ValueError, match=r"\bNa\b"):
        particles.ga_disks(8, 0.1, na)


@pytest.mark.parametrize("mu", [0.0, -0.1, float("nan"), float("inf")])
def test_bad_friction_raises(mu):
    """mu_eff <= 0 (or not finite) is a ValueError naming mu."""
    with pytest.raises(ValueError, match=r"\bmu"):
        particles.ga_disks(8, mu, 16)


@pytest.mark.parametrize("field,key", [("large_asperities", "large_asperities"),
                                       ("ga_core", "ga_core"),
                                       ("large_asperity_size", "large_asperity_size")])
def test_bad_geometry_reading_raises(field, key):
    """An unknown reading is a ValueError naming the protocol key."""
    with pytest.raises(ValueError, match=f"^{key} must be one of"):
        particles.ga_disks(8, 0.1, 16, particles.GAGeometry(**{field: "bigger"}))


@pytest.mark.parametrize("mu_eff", MU_EFFS)
@pytest.mark.parametrize("na", NAS)
def test_large_asperity_sizes(mu_eff, na):
    """``own_rho``: each species' rho from mu_eff and its own count, so the large-large
    groove formula gives mu_eff; ``common_radius``: one asperity radius. Outer radii 1 : 1.4
    and s = R + a in every reading."""
    n = 4
    own = particles.ga_disks(n, mu_eff, na, particles.GAGeometry(large_asperity_size="own_rho"))
    one = particles.ga_disks(n, mu_eff, na,
                             particles.GAGeometry(large_asperity_size="common_radius"))
    common = particles.ga_disks(n, mu_eff, na,
                                particles.GAGeometry(large_asperity_size="common_rho"))
    for p in (own, one):
        assert np.all(p.outer_radius[2:] / p.outer_radius[:2] == 1.4)
        np.testing.assert_allclose(p.rim_radius + p.asperity_radius, p.outer_radius,
                                   rtol=1e-15)
        np.testing.assert_array_equal(p.n_asperities, common.n_asperities)
        np.testing.assert_array_equal(p.asperity_radius[:2], common.asperity_radius[:2])
    n_large = int(own.n_asperities[-1])
    assert particles.mu_eff_from_rho(own.asperity_radius[-1] / own.rim_radius[-1],
                                     n_large) == pytest.approx(mu_eff, rel=1e-9)
    assert one.asperity_radius[-1] == one.asperity_radius[0]


@pytest.mark.parametrize("mu_eff", MU_EFFS)
def test_core_readings(mu_eff):
    """Core radius R (``rim``), max(R - a, 0) (``inner``), 0 (``none``)."""
    radii = {core: particles.ga_disks(4, mu_eff, 16, particles.GAGeometry(ga_core=core))
             for core in particles.GA_CORES}
    rim = radii["rim"]
    np.testing.assert_array_equal(rim.core_radius, rim.rim_radius)
    np.testing.assert_array_equal(radii["inner"].core_radius,
                                  np.maximum(rim.rim_radius - rim.asperity_radius, 0.0))
    np.testing.assert_array_equal(radii["none"].core_radius, 0.0)
    np.testing.assert_array_equal(rim.scaled(0.3).core_radius, 0.3 * rim.core_radius)


def _filled_area_reference(rim, asp, n, core):
    """Area enclosed by the outline of a GA disk, by quadrature of the union of its disks
    and the central disk ``ga_particle_area`` documents (the inside of a closed ring
    filled), written from the geometry: the ring is closed when neighbouring asperities
    overlap, and then every point nearer the centre than their crossings is inside."""
    half_gap = rim * np.sin(np.pi / n)
    body = core if core > 0 else rim - asp
    if asp > half_gap:
        body = max(body, rim * np.cos(np.pi / n) - np.sqrt(asp**2 - half_gap**2))
    return ref.union_area_quadrature(*ref.ga_shape_disks(rim, asp, n, body), order=40)


@pytest.mark.parametrize("core", ["inner", "none"])
@pytest.mark.parametrize("mu_eff", [0.3, 1.0, 10.0])
def test_particle_area_under_core_readings(core, mu_eff):
    """The area of a disk under a deeper core: the union of its asperities and its core,
    the inside of the ring filled where neighbouring asperities close it (mu_eff < 1/sqrt 3
    for Na = 16); never more than the default reading's area, which fills up to R."""
    p = particles.ga_disks(2, mu_eff, 16, particles.GAGeometry(ga_core=core))
    default = particles.ga_disks(2, mu_eff, 16)
    for k in (0, 1):
        rim, asp, n = p.rim_radius[k], p.asperity_radius[k], int(p.n_asperities[k])
        want = _filled_area_reference(rim, asp, n, p.core_radius[k])
        assert p.area[k] == pytest.approx(want, rel=1e-8)
        assert p.area[k] <= default.area[k] * (1 + 1e-12)
    if mu_eff > 1 / np.sqrt(3):  # an open ring: the grooves reach down to the core
        assert p.area[0] < default.area[0] * (1 - 1e-3)
