"""The two-disk sliding test: ``f_t/f_n`` against tangential displacement at fixed overlap.

GA: disk ``i`` sits at the origin, disk ``j`` on the +x axis with one asperity (phase 0)
or one groove (phase 1/2) facing ``i``. Disk ``i`` turns through one asperity period; at
each angle the centre distance is set (bisection) so that the deepest asperity-level
overlap is ``overlap * sigma_ij``. ``u_t = R_i * angle`` is the arc travelled by the
asperities of ``i``, reported in units of ``sigma_ij``. ``f_n``, ``f_t`` are the components
of the total force on ``j`` along ``n = +x`` and ``t = +y``. The largest ``|f_t/f_n|``,
refined around the best sample by bounded maximization, is the measured effective
friction of the pair type; as ``overlap -> 0`` it tends to the groove value ``mu_eff``
unless an asperity resting in a groove reaches the core (large ``mu_eff``), which caps it.

CS: two disks at fixed overlap; the tangential spring is loaded by relative tangential
displacement through the real kernel (history update), so the curve is linear with slope
``k_t / f_n`` up to the Coulomb cap ``mu``.
"""

import math

import numpy as np

from .models import KT_RATIO, get_model
from .particles import GAGeometry

PAIRS = ("small-small", "small-large", "large-large")
_BOX = 100.0
_CENTRE = 10.0


def _species(pair: str) -> tuple[int, int]:
    if pair not in PAIRS:
        raise ValueError(f"pair must be one of {PAIRS}, got {pair!r}")
    first, second = pair.split("-")
    return (0 if first == "small" else 1), (0 if second == "small" else 1)


class _GAPair:
    """Two GA disks (unit scale) and the kernel calls needed to slide them."""

    def __init__(self, pair, mu, n_asperities, geometry):
        from .models import ga
        from .particles import ga_disks

        self._ga = ga
        self.disks = ga_disks(2, mu, n_asperities, geometry).select(np.array(_species(pair)))
        self.s = self.disks.outer_radius
        self.rim = self.disks.rim_radius
        self.asp = self.disks.asperity_radius
        self.core = self.disks.core_radius
        self.nasp = self.disks.n_asperities
        self.sigma = float(self.s.sum())
        self.buf = ga.scratch_buffer(self.nasp)
        self.y = np.array([_CENTRE, _CENTRE])

    def _state(self, distance, angle, phase):
        x = np.array([_CENTRE, _CENTRE + distance])
        theta = np.array([angle, math.pi + phase * 2 * math.pi / self.nasp[1]])
        return x, theta

    def deepest_overlap(self, distance, angle, phase):
        x, theta = self._state(distance, angle, phase)
        cth, sth = self._ga.orientations(theta)
        count = self._ga._pair_interactions(0, 1, x, self.y, theta, cth, sth, self.s, self.rim,
                                            self.asp, self.core, self.nasp, _BOX, 0.0,
                                            self.buf, 0.0)
        if count == 0:
            return -1.0
        gaps = self.buf[:count, self._ga.D0] - self.buf[:count, self._ga.DIST]
        return float(gaps.max()) / self.sigma

    def distance_at_overlap(self, overlap, angle, phase):
        # closer than the cores' contact, or than a disk without core lets an asperity
        # reach the chord between two of its asperities, the overlap is deep
        reach = np.where(self.core > 0, self.core, self.rim * np.cos(np.pi / self.nasp))
        lo, hi = float(reach.sum()), self.sigma
        if not self.deepest_overlap(lo, angle, phase) > overlap:
            return math.nan  # nothing holds the disks apart: an asperity passes through
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if self.deepest_overlap(mid, angle, phase) > overlap:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def ratio(self, overlap, angle, phase):
        from .observables import contact_table

        distance = self.distance_at_overlap(overlap, angle, phase)
        if math.isnan(distance):
            return math.nan
        x, theta = self._state(distance, angle, phase)
        tab = contact_table("ga", self.disks, x, self.y, theta, _BOX)
        return tab.f_t[0] / tab.f_n[0]


def _ga_curve(pair, mu, n_asperities, overlap, n_points, geometry, phase):
    slider = _GAPair(pair, mu, n_asperities, geometry)
    period = 2 * math.pi / slider.nasp[0]
    angles = np.linspace(-0.5 * period, 0.5 * period, n_points)
    ratio = np.array([slider.ratio(overlap, a, phase) for a in angles])
    u_t = slider.rim[0] * angles / slider.sigma
    return slider, angles, u_t, ratio


def sliding_curve(model, pair="small-small", mu=0.1, n_asperities=16, overlap=1e-6,
                  n_points=400, geometry=GAGeometry(), phase=0.0):
    """``f_t/f_n`` against ``u_t`` (units of ``sigma_ij``) for one pair at fixed overlap.

    Returns a dict with arrays ``u_t`` and ``ratio``. For CS, ``u_t`` runs from 0 to twice
    the Coulomb displacement ``mu f_n / k_t``.
    """
    if not overlap > 0:
        raise ValueError(f"overlap must be positive, got {overlap}")
    m = get_model(model)
    if m.asperities:
        _, _, u_t, ratio = _ga_curve(pair, mu, n_asperities, overlap, n_points,
                                     geometry, phase)
        return {"u_t": u_t, "ratio": ratio}
    if m.history:
        return _cs_curve(pair, mu, overlap, n_points)
    raise ValueError(f"model must be 'ga' or 'cs', got {model!r}")


def _cs_curve(pair, mu, overlap, n_points, kt_ratio=KT_RATIO):
    from .observables import contact_table
    from .geometry import pair_images
    from .models import cs
    from .particles import smooth_disks

    disks = smooth_disks(2).select(np.array(_species(pair)))
    s = disks.outer_radius
    sigma = float(s.sum())
    x = np.array([_CENTRE, _CENTRE + sigma * (1 - overlap)])
    y = np.array([_CENTRE, _CENTRE])
    ut = np.zeros((2, 2))
    pi, pj = np.array([0], np.int64), np.array([1], np.int64)
    f = [np.zeros(2) for _ in range(3)]
    zero = np.zeros(2)
    u_slide = mu * overlap * sigma / kt_ratio  # k_t u = mu k_n (overlap * sigma)
    step = 2 * u_slide / (n_points - 1)
    ddu = np.array([step, 0.0])  # turn disk i: contact point moves by +step along t
    u_t, ratio = [0.0], [0.0]
    images = pair_images(x, y, _BOX, 0.0, pi, pj)  # the disks do not move
    cs.energy_forces(x, y, s, _BOX, 0.0, pi, pj, images, ut, kt_ratio, mu, *f, zero, zero, zero,
                     False)
    for k in range(1, n_points):
        cs.energy_forces(x, y, s, _BOX, 0.0, pi, pj, images, ut, kt_ratio, mu, *f, zero, zero, ddu,
                         True)
        tab = contact_table("cs", disks, x, y, zero, _BOX, 0.0, ut, kt_ratio, mu)
        u_t.append(k * step / sigma)
        ratio.append(tab.f_t[0] / tab.f_n[0])
    return {"u_t": np.array(u_t), "ratio": np.array(ratio)}


def largest_ratio(pair, mu, n_asperities, overlap=1e-6, geometry=GAGeometry(),
                  n_points=200):
    """Largest ``|f_t/f_n|`` of a GA pair type over sliding positions (both phases of ``j``);
    NaN when at some position nothing holds the disks apart (without a core, an asperity
    small enough passes between two of the other disk's: no friction bounds the pair)."""
    from scipy.optimize import minimize_scalar

    best = 0.0
    for phase in (0.0, 0.5):
        slider, angles, _, ratio = _ga_curve(pair, mu, n_asperities, overlap, n_points,
                                             geometry, phase)
        if np.any(np.isnan(ratio)):
            return math.nan
        k = int(np.argmax(np.abs(ratio)))
        lo = angles[max(k - 1, 0)]
        hi = angles[min(k + 1, len(angles) - 1)]
        res = minimize_scalar(lambda a: -abs(slider.ratio(overlap, a, phase)),
                              bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-10 * (hi - lo + 1e-300)})
        best = max(best, float(np.abs(ratio).max()), -float(res.fun))
    return best


def measured_effective_friction(mu, n_asperities, overlap=1e-6, geometry=GAGeometry()):
    """Measured effective friction (largest ``|f_t/f_n|``) per GA pair type."""
    return {pair: largest_ratio(pair, mu, n_asperities, overlap, geometry)
            for pair in PAIRS}
