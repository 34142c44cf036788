"""Cundall-Strack kernel (models/cs.py): tangential spring, Coulomb cap, history rules.

Conventions (cs.py docstring, docs/model.md#cs-model): for a pair i < j, ``n`` points
from i to j and ``t = (-n_y, n_x)``; ``u_t`` grows by ``(dr_i - dr_j) . t + du_i + du_j``
(``du = s dtheta``); the force on j is ``f_n n + k_t u_t t``, on i its opposite; both disks
get the generalized rotational force ``-k_t u_t``; ``k_n = 1/sigma^2``, ``k_t = k_n/3``.
"""

import numpy as np
import pytest

from fricjam import geometry, minimize, particles
from fricjam.models import KT_RATIO, cs
from fricjam.protocol import QuenchParameters, relaxation_settings

BOX = 1.0


class Pair:
    """Two disks in contact along x: i = 0 at (0.4, 0.5), j = 1 at distance ``gap_ratio sigma``."""

    def __init__(self, mu=0.5, gap_ratio=0.99, s=(0.05, 0.07)):
        self.mu = mu
        self.s = np.array(s, float)
        self.x = np.array([0.4, 0.4 + gap_ratio * self.sig])
        self.y = np.array([0.5, 0.5])
        self.ut = np.zeros((2, 2))
        self.pi, self.pj = np.array([0]), np.array([1])

    @property
    def sig(self):
        return self.s.sum()

    @property
    def kn(self):
        return 1.0 / self.sig**2

    @property
    def kt(self):
        return KT_RATIO * self.kn

    def fn(self):
        r = np.hypot(self.x[1] - self.x[0], self.y[1] - self.y[0])
        return self.kn * (self.s.sum() - r)

    def step(self, ddx=(0, 0), ddy=(0, 0), ddu=(0, 0), update=True):
        """Move by the given displacements (du = s dtheta) and evaluate with history update."""
        ddx, ddy, ddu = (np.array(v, float) for v in (ddx, ddy, ddu))
        self.x += ddx
        self.y += ddy
        fx, fy, fu = np.zeros(2), np.zeros(2), np.zeros(2)
        images = geometry.pair_images(self.x, self.y, BOX, 0.0, self.pi, self.pj)
        e = cs.energy_forces(self.x, self.y, self.s, BOX, 0.0, self.pi, self.pj, images, self.ut,
                             KT_RATIO, self.mu, fx, fy, fu, ddx, ddy, ddu, update)
        return e, fx, fy, fu

    def table(self):
        return cs.contact_table(self.x, self.y, self.s, BOX, 0.0, self.pi, self.pj, self.ut,
                                KT_RATIO, self.mu)


def test_tangential_spring_then_coulomb_cap():
    """f_t = k_t u_t (k_t = k_n/3 = 1/(3 sigma^2)) up to the Coulomb cap, then exactly mu f_n."""
    pair = Pair(mu=0.5)
    fn = pair.fn()
    delta = 1e-3 * pair.mu * fn / pair.kt  # 1000 steps to reach the cap
    n_stick = n_slide = 0
    for k in range(1, 1501):
        pair.step(ddu=(delta, 0.0))  # rotate i: pure tangential drive, f_n unchanged
        ci, cj, fn_tab, ft, u, sliding, _ = pair.table()
        assert len(ci) == 1 and fn_tab[0] == pytest.approx(fn, rel=1e-14)
        if pair.kt * k * delta < pair.mu * fn * (1 - 1e-6):
            n_stick += 1
            assert u[0] == pytest.approx(k * delta, rel=1e-11)
            assert ft[0] == pytest.approx(pair.kt * k * delta, rel=1e-11)
            assert not sliding[0]
        elif pair.kt * k * delta > pair.mu * fn * (1 + 1e-6):
            n_slide += 1
            assert ft[0] == pytest.approx(pair.mu * fn, rel=1e-14)
            assert pair.kt * u[0] == pytest.approx(pair.mu * fn, rel=1e-14)
            assert sliding[0]
    assert n_stick > 900 and n_slide > 400


def test_coulomb_cap_negative_and_unloading():
    """Negative drive caps at -mu f_n; reversing from the cap unloads elastically."""
    pair = Pair(mu=0.2)
    fn = pair.fn()
    cap = pair.mu * fn / pair.kt
    for _ in range(30):
        pair.step(ddu=(0.0, -0.1 * cap))  # rotating j adds to u_t like rotating i
    ft, u, sliding = pair.table()[3:6]
    assert ft[0] == pytest.approx(-pair.mu * fn, rel=1e-14) and sliding[0]
    pair.step(ddu=(0.25 * cap, 0.0))
    ft, u, sliding = pair.table()[3:6]
    assert u[0] == pytest.approx(-0.75 * cap, rel=1e-12)
    assert ft[0] == pytest.approx(-0.75 * pair.mu * fn, rel=1e-12)
    assert not sliding[0]


def test_both_rotations_and_translation_add_to_u_t():
    """u_t grows by (dr_i - dr_j).t + du_i + du_j: each drive counts once, with its sign."""
    d = 1e-6
    results = []
    for drive in (dict(ddu=(d, 0)), dict(ddu=(0, d)), dict(ddy=(d, 0)), dict(ddy=(0, -d))):
        pair = Pair(mu=1.0)
        pair.step(**drive)
        results.append(pair.table()[4][0])
    np.testing.assert_allclose(results, d, rtol=1e-6)
    pair = Pair(mu=1.0)
    pair.step(ddx=(d, 0))  # normal motion: no tangential displacement
    assert abs(pair.table()[4][0]) < 1e-15


def test_force_and_torque_signs():
    """Positive relative displacement of i along t: force on i along -t, on j along +t, and
    generalized rotational force -k_t u_t on both disks."""
    pair = Pair(mu=1.0)
    d = 1e-4
    _, fx, fy, fu = pair.step(ddy=(d, 0.0))  # i moves by +d along t = (0, 1)
    r = np.hypot(pair.x[1] - pair.x[0], pair.y[1] - pair.y[0])
    nx, ny = (pair.x[1] - pair.x[0]) / r, (pair.y[1] - pair.y[0]) / r
    tx, ty = -ny, nx
    u = pair.ut[0, 1]
    assert u == pytest.approx(d, rel=1e-6)
    fn = pair.kn * (pair.sig - r)
    # force on i: -f_n n - k_t u t ; on j: the opposite
    assert fx[0] == pytest.approx(-fn * nx - pair.kt * u * tx, rel=1e-12)
    assert fy[0] == pytest.approx(-fn * ny - pair.kt * u * ty, rel=1e-12)
    assert fx[0] * tx + fy[0] * ty == pytest.approx(-pair.kt * u, rel=1e-12)
    assert fx[1] == -fx[0] and fy[1] == -fy[0]
    assert fu[0] == pytest.approx(-pair.kt * u, rel=1e-14)
    assert fu[1] == pytest.approx(-pair.kt * u, rel=1e-14)
    assert pair.table()[3][0] > 0  # f_t = F_on_j . t


def test_history_resets_when_contact_opens():
    """u_t returns to 0 as soon as the pair stops overlapping, and restarts from 0."""
    pair = Pair(mu=1.0)
    for _ in range(5):
        pair.step(ddu=(1e-5, 0.0))
    assert pair.ut[0, 1] == pytest.approx(5e-5, rel=1e-9)
    gap = 0.02 * pair.sig
    e, fx, fy, fu = pair.step(ddx=(0.0, gap))  # now r = 1.01 sigma
    assert pair.ut[0, 1] == 0.0
    assert e == 0.0 and np.all(fx == 0) and np.all(fy == 0) and np.all(fu == 0)
    assert len(pair.table()[0]) == 0
    pair.step(ddx=(0.0, -gap))  # back into contact, no tangential motion
    ft, u = pair.table()[3:5]
    assert u[0] == 0.0 and ft[0] == 0.0


@pytest.mark.parametrize("factor", [1.002, 0.9995])
def test_history_survives_size_change(factor):
    """Rescaling both radii (quench step) keeps u_t of a surviving contact unchanged."""
    pair = Pair(mu=1.0)
    for _ in range(3):
        pair.step(ddu=(1e-5, 0.0))
    u0 = pair.ut[0, 1]
    pair.s *= factor
    assert pair.fn() > 0
    pair.step(update=False)
    assert pair.ut[0, 1] == u0
    pair.step(update=True)  # zero displacement
    assert pair.ut[0, 1] == u0
    ft = pair.table()[3][0]
    assert ft == pytest.approx(KT_RATIO * u0 / pair.sig**2, rel=1e-14)  # k_t of the new size


def _dense_cs(seed=4, n=10, phi=1.0, mu=0.4):
    g = np.random.default_rng([seed, 3])
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(phi / np.sum(p.area))
    x, y = g.uniform(0, 1, n), g.uniform(0, 1, n)
    pi, pj = geometry.candidate_pairs(x, y, s, BOX, 0.0, 0.1 * s.min())
    ut = np.zeros((n, n))
    # random sticking histories, at most half the Coulomb limit
    for i, j in zip(pi, pj):
        dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, 0.0)
        sig = s[i] + s[j]
        r = np.hypot(dx, dy)
        if r < sig:
            ut[i, j] = g.uniform(-0.5, 0.5) * mu * (sig - r) / KT_RATIO
    return x, y, s, pi, pj, ut, mu


def _eval(x, y, s, pi, pj, ut, mu, dd=None, update=False):
    n = len(x)
    fx, fy, fu = np.zeros(n), np.zeros(n), np.zeros(n)
    ddx, ddy, ddu = (np.zeros(n),) * 3 if dd is None else dd
    e = cs.energy_forces(x, y, s, BOX, 0.0, pi, pj, geometry.pair_images(x, y, BOX, 0.0, pi, pj),
                         ut, KT_RATIO, mu, fx, fy, fu, ddx, ddy, ddu, update)
    return e, fx, fy, fu


def test_normal_forces_are_gradient_at_fixed_history():
    """At fixed u_t, -dE/dr gives the normal forces only, and -dE/du = 0.

    E = sum k_n/2 (sigma - r)^2 + k_t/2 u_t^2 with k_t depending on sigma only: at fixed
    history the tangential term does not depend on positions, so the FD of E in positions is
    the normal force, not the total force. (The tangential force is the gradient of E along
    the history update, checked in test_incremental_work_identity.)
    """
    x, y, s, pi, pj, ut, mu = _dense_cs()
    n = len(x)
    _, fx, fy, fu = _eval(x, y, s, pi, pj, ut.copy(), mu)
    ci, cj, fn, ft, u, sliding, _ = cs.contact_table(x, y, s, BOX, 0.0, pi, pj, ut, KT_RATIO, mu)
    assert len(ci) > 5 and not np.any(sliding) and np.any(u != 0)
    tan_x, tan_y = np.zeros(n), np.zeros(n)
    for i, j, f in zip(ci, cj, ft):
        dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, 0.0)
        r = np.hypot(dx, dy)
        tx, ty = -dy / r, dx / r
        tan_x[j] += f * tx
        tan_y[j] += f * ty
        tan_x[i] -= f * tx
        tan_y[i] -= f * ty
    scale = max(np.max(np.abs(fx)), np.max(np.abs(fy)))
    for p in range(n):
        h = 1e-7 * s[p]
        for comp, total, tang in ((0, fx, tan_x), (1, fy, tan_y)):
            vals = []
            for sign in (1, -1):
                xx, yy = x.copy(), y.copy()
                (xx if comp == 0 else yy)[p] += sign * h
                vals.append(_eval(xx, yy, s, pi, pj, ut.copy(), mu)[0])
            fd = -(vals[0] - vals[1]) / (2 * h)
            assert total[p] - tang[p] == pytest.approx(fd, abs=1e-6 * scale)
    # E does not depend on orientations at all at fixed u_t (theta is not even an argument
    # of the kernel), yet the rotational forces are not zero: they come from the history.
    assert np.max(np.abs(fu)) > 0


def test_incremental_work_identity():
    """Sticking contacts are elastic: E(q + dq) - E(q) = -F_mid . dq along the history update."""
    x, y, s, pi, pj, ut, mu = _dense_cs(seed=5)
    n = len(x)
    g = np.random.default_rng(8)
    e0, fx0, fy0, fu0 = _eval(x, y, s, pi, pj, ut, mu)
    for _ in range(5):
        dd = tuple(1e-6 * s.min() * g.standard_normal(n) for _ in range(3))
        x1, y1 = x + dd[0], y + dd[1]
        ut1 = ut.copy()
        e1, fx1, fy1, fu1 = _eval(x1, y1, s, pi, pj, ut1, mu, dd=dd, update=True)
        work = -0.5 * np.sum((fx0 + fx1) * dd[0] + (fy0 + fy1) * dd[1] + (fu0 + fu1) * dd[2])
        assert abs(work) > 0
        assert e1 - e0 == pytest.approx(work, rel=1e-5)


def test_sliding_dissipates():
    """A sliding contact stores less energy than the work done on it (Coulomb friction)."""
    pair = Pair(mu=0.3)
    cap = pair.mu * pair.fn() / pair.kt
    e0, fx0, fy0, fu0 = pair.step(ddu=(0.9 * cap, 0.0))
    d = 0.2 * cap
    e1, fx1, fy1, fu1 = pair.step(ddu=(d, 0.0))
    assert pair.table()[5][0]  # sliding now
    work = -0.5 * (fu0[0] + fu1[0]) * d
    assert e1 - e0 < work * (1 - 1e-3)


def test_forget_unlisted_keeps_only_listed_history():
    ut = np.arange(16.0).reshape(4, 4)
    pi, pj = np.array([0, 1]), np.array([2, 3])
    cs.forget_unlisted(ut, pi, pj)
    expected = np.zeros((4, 4))
    expected[0, 2], expected[1, 3] = 2.0, 7.0
    np.testing.assert_array_equal(ut, expected)


def _cs_params(max_steps):
    """Every slot of the relaxation's settings (short FIRE start, strong damping)."""
    params = QuenchParameters(max_steps=max_steps, dt_max=0.7, dt_start=0.1, damping=1.0,
                              dt_damped=0.05)
    return relaxation_settings(params, "cs")


@pytest.mark.parametrize("method", ["fire", "damped"])
def test_relaxed_cs_history_obeys_coulomb_and_reset(method):
    """After a CS relaxation every contact has k_t |u_t| <= mu f_n and open pairs u_t = 0."""
    n, mu = 12, 0.3
    g = np.random.default_rng(21)
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(0.9 / np.sum(p.area))
    x, y, th = g.uniform(0, 1, n), g.uniform(0, 1, n), np.zeros(n)
    ut = np.zeros((n, n))
    nasp = np.zeros(n, np.int64)
    settings = _cs_params(300_000)._replace(method=minimize.METHODS[method])
    e, outcome, evals, _ = minimize.relax_state(
        "cs", minimize.Shapes(s, s.copy(), np.zeros(n), nasp, s.copy()), x, y, th, settings,
        np.full(n, 0.5), BOX, history=minimize.History(ut, KT_RATIO, mu))
    assert outcome in (minimize.CONVERGED, minimize.ZERO_ENERGY), (outcome, evals)
    geometry.wrap_positions(x, y, BOX, 0.0)
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, 0.0)
            sig = s[i] + s[j]
            r = np.hypot(dx, dy)
            if r >= sig:
                assert ut[i, j] == 0.0, (i, j)
            else:
                fn = (sig - r) / sig**2
                assert KT_RATIO / sig**2 * abs(ut[i, j]) <= mu * fn * (1 + 1e-9)
    assert np.all(np.tril(ut) == 0.0)  # only [i, j] with i < j is used


def _cs_forces_after_step(x, y, s, ut, mu, step):
    """Generalized forces after moving by ``step`` (shape (3, N): dx, dy, du), history advancing."""
    n = x.size
    xs, ys = x + step[0], y + step[1]
    pi, pj = geometry.candidate_pairs(xs, ys, s, BOX, 0.0, 0.0)
    f = np.zeros((3, n))
    cs.energy_forces(xs, ys, s, BOX, 0.0, pi, pj, geometry.pair_images(xs, ys, BOX, 0.0, pi, pj),
                     ut.copy(), KT_RATIO, mu, f[0], f[1], f[2],
                     step[0].copy(), step[1].copy(), step[2].copy(), True)
    return f


def _random_sticking_cluster(rng, n=6, mu=10.0):
    """Overlapping disks with random histories well inside the Coulomb cone."""
    s = rng.uniform(0.05, 0.07, n)
    x = 0.5 + rng.uniform(-0.06, 0.06, n)
    y = 0.5 + rng.uniform(-0.06, 0.06, n)
    ut = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            r = np.hypot(x[j] - x[i], y[j] - y[i])
            fn = max(s[i] + s[j] - r, 0.0) / (s[i] + s[j]) ** 2
            cap = mu * fn / (KT_RATIO / (s[i] + s[j]) ** 2)
            ut[i, j] = rng.uniform(-0.5, 0.5) * cap
    return x, y, s, ut


@pytest.mark.parametrize("seed", range(4))
def test_stiffness_matches_finite_differences_of_forces_sticking(seed):
    rng = np.random.default_rng(seed)
    mu = 10.0
    x, y, s, ut = _random_sticking_cluster(rng, mu=mu)
    n = x.size
    pi, pj = geometry.candidate_pairs(x, y, s, BOX, 0.0, 0.0)
    tab = cs.contact_table(x, y, s, BOX, 0.0, pi, pj, ut, KT_RATIO, mu)
    assert len(tab[0]) >= 4 and not tab[5].any()  # several contacts, none sliding
    K = cs.stiffness(x, y, s, BOX, 0.0, pi, pj, ut, KT_RATIO, mu, np.arange(n))
    h = 1e-7
    numeric = np.zeros((3 * n, 3 * n))
    for p in range(n):
        for d in range(3):
            step = np.zeros((3, n))
            step[d, p] = h
            plus = _cs_forces_after_step(x, y, s, ut, mu, step)
            minus = _cs_forces_after_step(x, y, s, ut, mu, -step)
            numeric[:, 3 * p + d] = -((plus - minus) / (2 * h)).T.ravel()
    scale = np.abs(numeric).max()
    assert np.abs(K - numeric).max() < 1e-6 * scale
    # the rotating tangential force is the only asymmetry: none without history
    assert np.abs(K - K.T).max() > 1e-3 * scale
    K0 = cs.stiffness(x, y, s, BOX, 0.0, pi, pj, np.zeros_like(ut), KT_RATIO, mu, np.arange(n))
    assert np.abs(K0 - K0.T).max() < 1e-12 * scale


def test_stiffness_sliding_contact_keeps_only_the_normal_spring():
    pair = Pair(mu=0.1, gap_ratio=0.99)
    pair.ut[0, 1] = 10.0  # beyond the cone: the evaluation caps it, the contact slides
    pair.step(update=False)
    assert pair.table()[5][0]
    K = cs.stiffness(pair.x, pair.y, pair.s, BOX, 0.0, pair.pi, pair.pj, pair.ut, KT_RATIO,
                     pair.mu, np.arange(2))
    r = pair.x[1] - pair.x[0]
    expected_xx = pair.kn  # n along x
    expected_yy = -pair.fn() / r  # t along y: the prestress term only
    assert K[0, 0] == pytest.approx(expected_xx) and K[3, 3] == pytest.approx(expected_xx)
    assert K[1, 1] == pytest.approx(expected_yy)
    assert np.all(K[:, [2, 5]] == 0) and np.all(K[[2, 5], :] == 0)


def test_stiffness_rattler_rows_are_dropped():
    rng = np.random.default_rng(7)
    x, y, s, ut = _random_sticking_cluster(rng)
    pi, pj = geometry.candidate_pairs(x, y, s, BOX, 0.0, 0.0)
    full = cs.stiffness(x, y, s, BOX, 0.0, pi, pj, ut, KT_RATIO, 10.0, np.arange(6))
    index = np.array([0, 1, -1, 2, 3, 4])
    kept = cs.stiffness(x, y, s, BOX, 0.0, pi, pj, ut, KT_RATIO, 10.0, index)
    rows = [3 * p + d for p in (0, 1, 3, 4, 5) for d in range(3)]
    # dropping disk 2 removes its rows, columns and its contacts' diagonal terms
    pi2 = pi[(pi != 2) & (pj != 2)]
    pj2 = pj[(pi != 2) & (pj != 2)]
    reference = cs.stiffness(x, y, s, BOX, 0.0, pi2, pj2, ut, KT_RATIO, 10.0, np.arange(6))
    assert kept.shape == (15, 15)
    assert np.allclose(kept, reference[np.ix_(rows, rows)])
    assert not np.allclose(kept, full[np.ix_(rows, rows)])
