"""GA kernel (models/ga.py) against a literal, windowless reference of docs/model.md#ga-energy.

Configurations are dense on purpose: N = 10 random disks in a unit box at an outer packing
fraction of 1.1 (many deep overlaps, every interaction kind present), random orientations in
[-20, 20] rad (the window must handle any angle), with and without a Lees-Edwards offset.
"""

import functools
import math

import numpy as np
import pytest

import reference as ref
from fricjam import geometry, particles
from fricjam.models import ga

MU_EFFS = [1e-3, 1e-2, 0.1, 1.0, 10.0]
NAS = [8, 16, 32]
BOX = 1.0
N = 10
LE_OFFSET = 0.29


class Config:
    """A GA configuration with its candidate pairs and scratch buffer."""

    def __init__(self, x, y, th, p, offset):
        self.x, self.y, self.th = x, y, th
        self.s, self.rim, self.asp = p.outer_radius, p.rim_radius, p.asperity_radius
        self.core, self.nasp = p.core_radius, p.n_asperities
        self.offset = offset
        self.n = len(x)
        assert 2 * self.s.max() < 0.5 * BOX  # the minimum image is exact
        self.pi, self.pj = geometry.candidate_pairs(x, y, self.s, BOX, offset, 0.1 * self.s.min())
        self.buf = ga.scratch_buffer(self.nasp)

    def forces(self, x=None, y=None, th=None, pi=None, pj=None):
        """Kernel energy and generalized forces (optionally at other coordinates/pairs)."""
        x = self.x if x is None else x
        y = self.y if y is None else y
        th = self.th if th is None else th
        pi = self.pi if pi is None else pi
        pj = self.pj if pj is None else pj
        fx, fy, fu = np.zeros(self.n), np.zeros(self.n), np.zeros(self.n)
        e = ga.energy_forces(x, y, th, self.s, self.rim, self.asp, self.core, self.nasp, BOX,
                             self.offset, pi, pj, fx, fy, fu, self.buf)
        return e, fx, fy, fu

    def reference_args(self):
        return (self.x, self.y, self.th, self.s, self.rim, self.asp, self.core, self.nasp, BOX,
                self.offset)

    def table(self):
        return ga.contact_table(self.x, self.y, self.th, self.s, self.rim, self.asp, self.core,
                                self.nasp, BOX, self.offset, self.pi, self.pj, self.buf)

    def hessian(self, index=None):
        index = np.arange(self.n) if index is None else index
        return ga.hessian(self.x, self.y, self.th, self.s, self.rim, self.asp, self.core,
                          self.nasp, BOX, self.offset, self.pi, self.pj, index, self.buf)


@functools.lru_cache(maxsize=None)
def dense_config(mu_eff, na, offset, seed, phi_outer=1.1, n=N, core="rim"):
    g = np.random.default_rng([seed, int(na), int(round(1e6 * mu_eff))])
    p = particles.ga_disks(n, mu_eff, na, particles.GAGeometry(ga_core=core))
    p = p.scaled(np.sqrt(phi_outer * BOX**2 / np.sum(np.pi * p.outer_radius**2)))
    x = g.uniform(0.0, BOX, n)
    y = g.uniform(0.0, BOX, n)
    th = g.uniform(-20.0, 20.0, n)
    return Config(x, y, th, p, offset)


def grazing_config(mu_eff, na, seed, offset=LE_OFFSET, core="rim"):
    """Pairs of disks with tiny overlaps of their outer circles, at many orientations:
    the interactions sit at the edge of the angular window."""
    g = np.random.default_rng([seed, int(na), 7])
    p = particles.ga_disks(16, mu_eff, na, particles.GAGeometry(ga_core=core)).scaled(0.03)
    s = p.outer_radius
    x, y = np.zeros(16), np.zeros(16)
    order = g.permutation(16)
    for k in range(8):
        i, j = order[2 * k], order[2 * k + 1]
        cx, cy = 0.125 + 0.25 * (k % 4), 0.05 + 0.25 * (k // 4) * 3 + 0.01
        ang = g.uniform(0, 2 * np.pi)
        d = (s[i] + s[j]) * (1.0 - 10 ** g.uniform(-4, -1.5))
        x[i], y[i] = cx, cy
        x[j], y[j] = cx + d * np.cos(ang), cy + d * np.sin(ang)
    geometry.wrap_positions(x, y, BOX, offset)
    th = g.uniform(-20.0, 20.0, 16)
    return Config(x, y, th, p, offset)


PARAMS = [(mu, na) for mu in MU_EFFS for na in NAS]
#: Every core reading at a few points (the default reading runs at every point).
CORE_PARAMS = [(mu, na, core) for core in particles.GA_CORES
               for mu, na in ((1e-2, 8), (1.0, 16), (10.0, 32), (10.0, 16))]


def _max_abs(*arrays):
    return max(float(np.max(np.abs(a))) for a in arrays)


@pytest.mark.parametrize("mu_eff,na,core", [(mu, na, "rim") for mu, na in PARAMS]
                         + CORE_PARAMS)
def test_energy_and_interactions_match_windowless_reference(mu_eff, na, core):
    """Kernel energy = literal all-asperity reference (1e-12), and same interactions per pair.

    Equal per-pair counts of asperity-asperity, asperity-core and core-asperity overlaps prove
    the angular window misses nothing; every kind must occur, but the asperity-core kinds
    on disks without a core, where none may.
    """
    kinds = np.zeros(3, int)
    for offset, seed in ((0.0, 1), (LE_OFFSET, 2)):
        c = dense_config(mu_eff, na, offset, seed, core=core)
        e = c.forces()[0]
        e_ref, counts = ref.ga_energy_loops(*c.reference_args())
        assert e > 0
        assert e == pytest.approx(e_ref, rel=1e-12)
        ci, cj, n_aa, n_ac, n_ca = c.table()[:5]
        got = {(int(i), int(j)): [int(a), int(b), int(d)]
               for i, j, a, b, d in zip(ci, cj, n_aa, n_ac, n_ca)}
        assert got == counts
        kinds += np.sum(list(counts.values()), axis=0)
    if not np.all(c.core > 0):  # no core, or asperities that cover the centre (a > R)
        assert kinds[0] > 0 and kinds[1] == kinds[2] == 0, f"kinds (aa, ac, ca) = {kinds}"
    else:
        assert np.all(kinds > 0), f"interaction kinds (aa, ac, ca) = {kinds}"


@pytest.mark.parametrize("mu_eff,na,core", [(mu, na, core) for core in particles.GA_CORES
                                             for mu, na in ((1e-2, 8), (0.1, 16), (1.0, 32),
                                                            (10.0, 8))])
def test_grazing_contacts_match_reference(mu_eff, na, core):
    """Barely overlapping outer circles (window edges) give the reference energy and counts."""
    for seed in range(3):
        c = grazing_config(mu_eff, na, seed, core=core)
        e_ref, counts = ref.ga_energy_loops(*c.reference_args())
        e = c.forces()[0]
        assert e == pytest.approx(e_ref, rel=1e-12, abs=1e-300)
        ci, cj, n_aa, n_ac, n_ca = c.table()[:5]
        got = {(int(i), int(j)): [int(a), int(b), int(d)]
               for i, j, a, b, d in zip(ci, cj, n_aa, n_ac, n_ca)}
        assert got == counts


@pytest.mark.parametrize("mu_eff,na", [(1e-3, 8), (0.1, 32), (10.0, 16)])
def test_vectorized_reference_equals_loop_reference(mu_eff, na):
    """The numpy reference used for finite differences equals the literal loop reference."""
    c = dense_config(mu_eff, na, LE_OFFSET, 2)
    assert ref.ga_energy(*c.reference_args()) == pytest.approx(
        ref.ga_energy_loops(*c.reference_args())[0], rel=1e-12)


@pytest.mark.parametrize("mu_eff,na,core", [(mu, na, "rim") for mu, na in PARAMS]
                         + CORE_PARAMS)
def test_forces_are_minus_gradient_of_reference_energy(mu_eff, na, core):
    """Generalized forces (fx, fy, fu = torque/s) = -central FD of the reference energy."""
    c = dense_config(mu_eff, na, LE_OFFSET, 2, core=core)
    _, fx, fy, fu = c.forces()
    gx, gy, gu = ref.ga_forces_fd(*c.reference_args(), rel_step=1e-7)
    scale = _max_abs(fx, fy, fu)
    for got, want in ((fx, gx), (fy, gy), (fu, gu)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * scale)
    # rotations are weak at low mu_eff: check them on their own scale where FD resolves them
    if np.max(np.abs(fu)) > 1e-3 * scale:
        np.testing.assert_allclose(fu, gu, rtol=0, atol=1e-5 * np.max(np.abs(fu)))


@pytest.mark.parametrize("mu_eff,na", PARAMS)
def test_newton_third_law(mu_eff, na):
    """Internal forces sum to zero: sum fx = sum fy = 0 to rounding."""
    for offset, seed in ((0.0, 1), (LE_OFFSET, 2)):
        _, fx, fy, _ = dense_config(mu_eff, na, offset, seed).forces()
        assert abs(np.sum(fx)) < 1e-13 * np.sum(np.abs(fx))
        assert abs(np.sum(fy)) < 1e-13 * np.sum(np.abs(fy))


@pytest.mark.parametrize("mu_eff,na", [(1e-2, 16), (0.1, 8), (1.0, 32), (10.0, 16)])
def test_pair_forces_conserve_angular_momentum(mu_eff, na):
    """Per pair: s_i fu_i + s_j fu_j + (r_j - r_i) x F_j = 0 (torques are true torques)."""
    c = dense_config(mu_eff, na, LE_OFFSET, 2)
    ci, cj = c.table()[:2]
    assert len(ci) > 5
    for i, j in zip(ci, cj):
        _, fx, fy, fu = c.forces(pi=np.array([i]), pj=np.array([j]))
        dx, dy = geometry.minimum_image(c.x[j] - c.x[i], c.y[j] - c.y[i], BOX, c.offset)
        total = c.s[i] * fu[i] + c.s[j] * fu[j] + dx * fy[j] - dy * fx[j]
        lever = max(c.s[i], c.s[j]) * _max_abs(fx, fy)
        assert abs(total) < 1e-12 * lever


@pytest.mark.parametrize("mu_eff,na", [(1e-3, 32), (0.1, 16), (10.0, 8)])
def test_contact_table_force_is_pair_force(mu_eff, na):
    """contact_table's force on j equals the kernel force on j from the pair alone."""
    c = dense_config(mu_eff, na, 0.0, 1)
    ci, cj, _, _, _, fxj, fyj, overlap = c.table()
    for k, (i, j) in enumerate(zip(ci, cj)):
        _, fx, fy, _ = c.forces(pi=np.array([i]), pj=np.array([j]))
        assert fxj[k] == pytest.approx(fx[j], rel=1e-12, abs=1e-15 * _max_abs(fx, fy))
        assert fyj[k] == pytest.approx(fy[j], rel=1e-12, abs=1e-15 * _max_abs(fx, fy))
        assert overlap[k] > 0


def _hessian_fd(c, rel_step=1e-7):
    """Central differences of the kernel forces: H_ab = -dF_a/dq_b."""
    n = c.n
    h_fd = np.zeros((3 * n, 3 * n))
    for p in range(n):
        h = rel_step * c.s[p]
        for comp in range(3):
            cols = []
            for sign in (1.0, -1.0):
                x, y, th = c.x.copy(), c.y.copy(), c.th.copy()
                if comp == 0:
                    x[p] += sign * h
                elif comp == 1:
                    y[p] += sign * h
                else:
                    th[p] += sign * h / c.s[p]
                _, fx, fy, fu = c.forces(x, y, th)
                cols.append(np.column_stack([fx, fy, fu]).ravel())
            h_fd[:, 3 * p + comp] = -(cols[0] - cols[1]) / (2 * h)
    return h_fd


@pytest.mark.parametrize("mu_eff,na,core", [(mu, na, "rim") for mu, na in PARAMS]
                         + CORE_PARAMS)
def test_hessian_matches_fd_of_forces(mu_eff, na, core):
    """Analytic Hessian = central FD of the kernel forces; symmetric; 2 translation zero modes."""
    c = dense_config(mu_eff, na, LE_OFFSET, 2, core=core)
    hess = c.hessian()
    assert hess.shape == (3 * N, 3 * N)
    scale = np.max(np.abs(hess))
    np.testing.assert_allclose(hess, hess.T, rtol=0, atol=1e-12 * scale)
    h_fd = _hessian_fd(c)
    np.testing.assert_allclose(hess, h_fd, rtol=0, atol=1e-6 * scale)
    rot = np.ix_(np.arange(2, 3 * N, 3), np.arange(2, 3 * N, 3))
    if np.max(np.abs(hess[rot])) > 1e-3 * scale:
        np.testing.assert_allclose(hess[rot], h_fd[rot], rtol=0,
                                   atol=1e-5 * np.max(np.abs(hess[rot])))
    for comp in (0, 1):  # uniform translations cost no energy
        t = np.zeros(3 * N)
        t[comp::3] = 1.0
        assert np.max(np.abs(hess @ t)) < 1e-11 * scale * N


def test_hessian_index_permutation():
    """Reordering particles through ``index`` permutes the Hessian blocks accordingly."""
    c = dense_config(0.1, 16, LE_OFFSET, 2)
    full = c.hessian()
    perm = np.random.default_rng(3).permutation(N)
    hp = c.hessian(perm)
    rows = (3 * perm[:, None] + np.arange(3)).ravel()
    np.testing.assert_array_equal(hp[np.ix_(rows, rows)], full)


@pytest.mark.parametrize("mu_eff,na", [(0.1, 8), (1.0, 16), (10.0, 32)])
def test_energy_has_particle_symmetry(mu_eff, na):
    """Rotating a disk by 2 pi / n_i (its symmetry) or by 2 pi leaves the energy unchanged."""
    c = dense_config(mu_eff, na, 0.0, 1)
    e0 = c.forces()[0]
    th = c.th + 2 * np.pi / c.nasp
    assert c.forces(th=th)[0] == pytest.approx(e0, rel=1e-11)
    assert c.forces(th=c.th - 6 * np.pi)[0] == pytest.approx(e0, rel=1e-11)


def test_scratch_buffer_holds_every_interaction():
    """The scratch buffer has room for all n_i n_j + n_i + n_j interactions of a pair."""
    nasp = np.array([16, 16, 22, 22])
    buf = ga.scratch_buffer(nasp)
    assert buf.shape[0] >= 22 * 22 + 2 * 22
    # two concentric-ish large disks: every asperity pair overlaps
    p = particles.ga_disks(4, 1e-3, 16).scaled(0.05)
    x = np.array([0.2, 0.7, 0.5, 0.5 + 1e-3])
    y = np.array([0.2, 0.7, 0.5, 0.5])
    c = Config(x, y, np.array([0.0, 0.0, 0.1, 0.3]), p, 0.0)
    tab = c.table()
    k = list(zip(tab[0], tab[1])).index((2, 3))
    assert tab[2][k] == 22 * 22
    e_ref, _ = ref.ga_energy_loops(*c.reference_args())
    assert c.forces()[0] == pytest.approx(e_ref, rel=1e-12)


def _listed(c, skin, x=None, y=None, th=None, sizes=None, lists=None):
    """``energy_forces_listed`` at (optionally) other coordinates and sizes ``(s, rim, asp,
    core)``, over the interaction list built at the configuration itself (or ``lists``)."""
    x, y, th = (c.x if x is None else x), (c.y if y is None else y), (c.th if th is None else th)
    s, rim, asp, core = (c.s, c.rim, c.asp, c.core) if sizes is None else sizes
    if lists is None:
        lists = ga.interaction_list(c.x, c.y, c.th, c.s, c.rim, c.asp, c.core, c.nasp, BOX,
                                    c.offset, c.pi, c.pj, skin, c.buf)
    fx, fy, fu = np.zeros(c.n), np.zeros(c.n), np.zeros(c.n)
    images = geometry.pair_images(x, y, BOX, c.offset, c.pi, c.pj)
    e = ga.energy_forces_listed(x, y, th, s, rim, asp, core, BOX, c.offset, c.pi, c.pj, images,
                                *lists, fx, fy, fu, np.empty((lists[3].shape[0], 3)))
    return e, fx, fy, fu


def _listed_naive(c, lists, x, y, th):
    """The listed energy and forces computed plainly: every interaction computes both lever
    arms ``R (cos(theta) c - sin(theta) s, sin(theta) c + cos(theta) s)`` from its points'
    directions ``(c, s)`` and its ``d0`` from their kinds, summed in the kernel's order (pair
    by pair, interaction by interaction), in Python floats."""
    first, ends, point_first, asperity, direction = lists
    disk = np.repeat(np.arange(c.n), np.diff(point_first))
    images = geometry.pair_images(x, y, BOX, c.offset, c.pi, c.pj)
    fx, fy, fu = np.zeros(c.n), np.zeros(c.n), np.zeros(c.n)
    energy = 0.0
    for p, (i, j) in enumerate(zip(c.pi, c.pj)):
        row, column = images[p]
        cdy = y[j] - y[i] - row * BOX  # geometry.pair_separation
        cdx = x[j] - x[i] - row * c.offset - column * BOX
        sig = c.s[i] + c.s[j]
        k = 1.0 / (sig * sig)
        for a, b in ends[first[p]:first[p + 1]]:
            assert disk[a] == i and disk[b] == j
            levers = []
            for q, d in ((a, i), (b, j)):
                cd, sd = math.cos(th[d]), math.sin(th[d])
                levers += [c.rim[d] * (cd * direction[q, 0] - sd * direction[q, 1]),
                           c.rim[d] * (sd * direction[q, 0] + cd * direction[q, 1])]
            lix, liy, ljx, ljy = levers
            d0 = ((c.core[i] if asperity[a] < 0 else c.asp[i])
                  + (c.core[j] if asperity[b] < 0 else c.asp[j]))
            dx = lix - cdx - ljx
            dy = liy - cdy - ljy
            r2 = dx * dx + dy * dy
            if r2 >= d0 * d0:
                continue
            r = math.sqrt(r2)
            gap = d0 - r
            energy += 0.5 * k * gap * gap
            mag = k * gap / r
            ffx = mag * dx
            ffy = mag * dy
            fx[i] += ffx
            fy[i] += ffy
            fx[j] -= ffx
            fy[j] -= ffy
            fu[i] += (lix * ffy - liy * ffx) / c.s[i]
            fu[j] -= (ljx * ffy - ljy * ffx) / c.s[j]
    return energy, fx, fy, fu


def _pair_force_scale(c, x, y, th, sizes):
    """Sum of the magnitudes of the pair forces: the scale rounding errors live on."""
    tab = ga.contact_table(x, y, th, *sizes, c.nasp, BOX, c.offset, c.pi, c.pj, c.buf)
    return float(np.sum(np.hypot(tab[5], tab[6])))


@pytest.mark.parametrize("mu_eff,na,core", [(mu, na, "rim") for mu, na in PARAMS]
                         + CORE_PARAMS)
def test_listed_kernel_equals_window_kernel(mu_eff, na, core):
    """The asperity-level list gives the window kernel's energy and forces to rounding, on
    dense and on grazing configurations, with and without a skin."""
    for c in (dense_config(mu_eff, na, 0.0, 1, core=core),
              dense_config(mu_eff, na, LE_OFFSET, 2, core=core),
              grazing_config(mu_eff, na, 3, core=core)):
        e, fx, fy, fu = c.forces()
        scale = _pair_force_scale(c, c.x, c.y, c.th, (c.s, c.rim, c.asp, c.core))
        for skin in (0.0, 0.1 * c.rim.min()):
            el, gx, gy, gu = _listed(c, skin)
            assert el == pytest.approx(e, rel=1e-12, abs=1e-300)
            assert _max_abs(gx - fx, gy - fy, gu - fu) <= 1e-12 * scale


def test_listed_kernel_skin_zero_lists_only_overlaps():
    """With no skin the list holds exactly the overlapping interactions, of each kind; its
    point table holds each point the interactions use once, by disk, core first, with the
    body-frame direction of its asperity."""
    c = dense_config(0.1, 16, 0.0, 1)
    first, ends, point_first, asperity, direction = ga.interaction_list(
        c.x, c.y, c.th, c.s, c.rim, c.asp, c.core, c.nasp, BOX, c.offset, c.pi, c.pj, 0.0,
        c.buf)
    n_aa, n_ac, n_ca = c.table()[2:5]
    core_i, core_j = asperity[ends[:, 0]] < 0, asperity[ends[:, 1]] < 0
    assert ends.shape == (first[-1], 2) and np.all(np.diff(first) >= 0)
    assert not np.any(core_i & core_j)
    assert np.sum(~core_i & ~core_j) == n_aa.sum() and np.sum(core_j) == n_ac.sum()
    assert np.sum(core_i) == n_ca.sum()
    assert np.array_equal(np.unique(ends), np.arange(asperity.shape[0]))  # each point used
    disk = np.repeat(np.arange(c.n), np.diff(point_first))
    for d in range(c.n):
        k = asperity[point_first[d]:point_first[d + 1]]
        assert np.all(np.diff(k) > 0) and np.all((k >= -1) & (k < c.nasp[d]))
    angle = 2 * np.pi * asperity / c.nasp[disk]
    expected = np.where((asperity < 0)[:, None], 0.0, np.column_stack([np.cos(angle),
                                                                      np.sin(angle)]))
    assert np.allclose(direction, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("mu_eff,na,core", [(1e-3, 32, "rim"), (0.1, 8, "rim"),
                                             (1.0, 16, "rim"), (10.0, 16, "inner"),
                                             (1.0, 16, "none")])
def test_listed_kernel_equals_naive_levers_bit_for_bit(mu_eff, na, core):
    """Computing each listed point's lever arm once and gathering it changes no bit against
    computing both lever arms in every interaction, at the build state and after moves
    within the skin, on dense and grazing configurations; both equal the window kernel to
    rounding."""
    g = np.random.default_rng(5)
    for c in (dense_config(mu_eff, na, LE_OFFSET, 3, core=core),
              grazing_config(mu_eff, na, 4, core=core)):
        skin = 0.1 * c.rim.min()
        lists = ga.interaction_list(c.x, c.y, c.th, c.s, c.rim, c.asp, c.core, c.nasp, BOX,
                                    c.offset, c.pi, c.pj, skin, c.buf)
        step = 0.1 * skin
        for x, y, th in ((c.x, c.y, c.th),
                         (c.x + g.uniform(-step, step, c.n), c.y + g.uniform(-step, step, c.n),
                          c.th + g.uniform(-step, step, c.n) / c.rim)):
            listed = _listed(c, skin, x, y, th, lists=lists)
            naive = _listed_naive(c, lists, x, y, th)
            assert listed[0] == naive[0]
            for got, want in zip(listed[1:], naive[1:]):
                assert np.array_equal(got, want)
            e, fx, fy, fu = c.forces(x, y, th)
            scale = _pair_force_scale(c, x, y, th, (c.s, c.rim, c.asp, c.core))
            assert listed[0] == pytest.approx(e, rel=1e-12, abs=1e-300)
            assert _max_abs(listed[1] - fx, listed[2] - fy, listed[3] - fu) <= 1e-12 * scale


@pytest.mark.parametrize("mu_eff,na,core", [(1e-3, 16, "rim"), (0.1, 8, "rim"),
                                             (1.0, 16, "rim"), (10.0, 32, "rim"),
                                             (10.0, 16, "inner"), (1.0, 16, "none")])
def test_interaction_list_stays_complete_within_its_skin(mu_eff, na, core):
    """After moves the staleness rule allows (point displacement |dr| + R |dtheta| plus size
    growth just inside half the skin), the list built before still gives the window
    kernel's energy and forces: no interaction that can overlap is missing. A skin-free list
    under the same moves misses some (the test can fail)."""
    from fricjam.minimize import _stale

    g = np.random.default_rng(11)
    missed = 0
    for seed in range(4):
        c = grazing_config(mu_eff, na, seed, core=core)
        skin = 0.1 * c.rim.min()
        lists = ga.interaction_list(c.x, c.y, c.th, c.s, c.rim, c.asp, c.core, c.nasp, BOX,
                                    c.offset, c.pi, c.pj, skin, c.buf)
        # share the allowed budget between translation, rotation and growth
        budget = 0.49 * skin
        growth = 0.2 * budget
        factor = 1.0 + growth / c.s.max()
        sizes = (c.s * factor, c.rim * factor, c.asp * factor, c.core * factor)
        s, rim = sizes[:2]
        ang = g.uniform(0, 2 * np.pi, c.n)
        step = 0.5 * (budget - growth)
        x = c.x + step * np.cos(ang)
        y = c.y + step * np.sin(ang)
        th = c.th + g.choice([-1, 1], c.n) * (budget - growth - step) / rim
        ref_state = (c.x, c.y, c.th, c.s)
        grown = float(np.max(s - c.s))
        assert not _stale(x, y, th, rim, grown, 0.1 * c.s.min(), skin, ref_state)
        fx, fy, fu = np.zeros(c.n), np.zeros(c.n), np.zeros(c.n)
        e = ga.energy_forces(x, y, th, *sizes, c.nasp, BOX, c.offset, c.pi, c.pj,
                             fx, fy, fu, c.buf)
        el, gx, gy, gu = _listed(c, skin, x, y, th, sizes, lists)
        scale = _pair_force_scale(c, x, y, th, sizes)
        assert el == pytest.approx(e, rel=1e-12, abs=1e-300)
        assert _max_abs(gx - fx, gy - fy, gu - fu) <= 1e-12 * scale
        bare = _listed(c, 0.0, x, y, th, sizes)[0]
        missed += bare != pytest.approx(e, rel=1e-12, abs=1e-300)
        assert _stale(x + 2 * budget, y, th, rim, grown, 0.1 * c.s.min(), skin, ref_state)
    assert missed > 0, "the moves never changed the overlapping set: the test proves nothing"
