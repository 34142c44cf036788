"""Particle shapes: bidisperse outer sizes, GA asperity geometry, exact particle areas.

All lengths here are at unit scale (small outer radius 1); the protocol rescales them to the
packing fraction it needs. Shapes never change under rescaling.
"""

from dataclasses import dataclass, fields, replace

import numpy as np

from .models import GA_CORES, LARGE_ASPERITY_CONVENTIONS, LARGE_ASPERITY_SIZES, GAGeometry

SIZE_RATIO = 1.4


def validate_size(n_particles: int) -> None:
    """Fail with a one-line reason unless ``N`` is an even integer >= 2."""
    if int(n_particles) != n_particles or n_particles < 2:
        raise ValueError(f"N must be an integer >= 2, got {n_particles}")
    if n_particles % 2:
        raise ValueError(f"N must be even (50-50 bidisperse mixture), got {n_particles}")


def rho_from_mu_eff(mu_eff: float, n_asperities: int) -> float:
    """Asperity-to-rim radius ratio ``a/R`` giving effective friction ``mu_eff``.

    ``rho = sin(pi/Na) * sqrt(1 + 1/mu_eff**2) / 2`` (docs/model.md#effective-friction).
    """
    return 0.5 * np.sin(np.pi / n_asperities) * np.sqrt(1.0 + 1.0 / mu_eff**2)


def mu_eff_from_rho(rho: float, n_asperities: int) -> float:
    """Groove friction ``1/sqrt(((2 rho)/sin(pi/Na))**2 - 1)`` of two equal disks."""
    return 1.0 / np.sqrt((2.0 * rho / np.sin(np.pi / n_asperities)) ** 2 - 1.0)


def large_asperity_count(n_small: int, convention: str) -> int:
    """Asperities on a large disk: ``round(1.4 Na)`` ('similar') or ``Na`` ('same_count')."""
    if convention == "similar":
        return int(np.floor(SIZE_RATIO * n_small + 0.5))
    if convention == "same_count":
        return int(n_small)
    raise ValueError(
        f"large_asperities must be one of {LARGE_ASPERITY_CONVENTIONS}, got {convention!r}"
    )


def union_of_disks_area(cx, cy, radius) -> float:
    """Exact area of a union of disks, by Green's theorem over the exposed boundary arcs.

    For each circle the arcs not covered by any other disk contribute
    ``1/2 * integral (x dy - y dx)``; covered angular intervals come from pairwise circle
    intersections. Exact up to rounding.
    """
    cx, cy, radius = (np.asarray(v, dtype=float) for v in (cx, cy, radius))
    total = 0.0
    count = len(radius)
    for c in range(count):
        r = radius[c]
        covered = []
        hidden = False
        for o in range(count):
            if o == c:
                continue
            dx, dy = cx[o] - cx[c], cy[o] - cy[c]
            d = np.hypot(dx, dy)
            if d + r <= radius[o] and (d > 0 or r < radius[o] or o < c):
                hidden = True  # inside another disk (identical disks: keep the first)
                break
            if d >= r + radius[o] or d + radius[o] <= r:
                continue
            centre = np.arctan2(dy, dx)
            half = np.arccos(np.clip((d * d + r * r - radius[o] ** 2) / (2 * d * r), -1, 1))
            covered.append((centre - half, centre + half))
        if hidden:
            continue
        for lo, hi in _exposed_arcs(covered):
            total += 0.5 * (
                r * r * (hi - lo)
                + r * cx[c] * (np.sin(hi) - np.sin(lo))
                - r * cy[c] * (np.cos(hi) - np.cos(lo))
            )
    return total


def _exposed_arcs(covered):
    """Complement in ``[0, 2 pi)`` of a union of angular intervals (each at most 2 pi long)."""
    two_pi = 2 * np.pi
    pieces = []
    for lo, hi in covered:
        start = lo % two_pi
        end = start + (hi - lo)
        if end > two_pi:  # an interval through angle 0 covers both ends of [0, 2 pi)
            pieces += [(start, two_pi), (0.0, end - two_pi)]
        else:
            pieces.append((start, end))
    arcs, reach = [], 0.0
    for lo, hi in sorted(pieces):
        if lo > reach:
            arcs.append((reach, lo))
        reach = max(reach, hi)
    if reach < two_pi:
        arcs.append((reach, two_pi))
    return arcs


def core_radius_of(rim_radius, asperity_radius, core: str):
    """The core radius of a reading (``GA_CORES``): ``R``, ``R - a`` or 0 (no core).

    An inner core exists only while ``a < R``: larger asperities (``rho > 1``, ``mu_eff``
    below about ``sin(pi/Na) / 2``) cover the disk centre themselves, and the core radius
    is then 0."""
    if core == "rim":
        return rim_radius
    if core == "inner":
        return np.maximum(rim_radius - asperity_radius, 0.0)
    if core == "none":
        return 0.0 * rim_radius
    raise ValueError(f"ga_core must be one of {GA_CORES}, got {core!r}")


def ga_particle_area(rim_radius: float, asperity_radius: float, n_asperities: int,
                     core_radius: float | None = None) -> float:
    """Area of a GA disk: the region its outline encloses, the union of its asperity disks
    and a central disk.

    The central disk is the core (``core_radius``, by default ``R``) or, with no core
    (``core_radius = 0``), the disk ``R - a`` inside the ring of asperities; where two
    neighbouring asperities overlap (``a > R sin(pi/n)``) the ring is closed and the disk
    reaching their inner crossing points, at ``R cos(pi/n) - sqrt(a**2 - (R sin(pi/n))**2)``
    from the centre, fills the inside of the ring as well. With the default core (the
    asperity centres on its rim) the central disk already covers the inside, and this is
    the union of the core and the asperity disks.
    """
    n, rim, a = int(n_asperities), float(rim_radius), float(asperity_radius)
    body = rim if core_radius is None else float(core_radius)
    if body <= 0.0:
        body = rim - a
    half_gap = rim * np.sin(np.pi / n)
    if a > half_gap:
        body = max(body, rim * np.cos(np.pi / n) - np.sqrt(a * a - half_gap * half_gap))
    angles = 2 * np.pi * np.arange(n) / n
    cx = np.concatenate([[0.0], rim * np.cos(angles)])
    cy = np.concatenate([[0.0], rim * np.sin(angles)])
    radius = np.concatenate([[body], np.full(n, a)])
    return union_of_disks_area(cx, cy, radius)


@dataclass(frozen=True)
class Particles:
    """Sizes and shapes of ``N`` disks (first half small, second half large).

    Arrays have shape ``(N,)``. ``core_radius`` is the radius of the core that the
    asperities of other disks meet (``GA_CORES``; 0: no core). For smooth disks
    ``rim_radius = core_radius = outer_radius``, ``asperity_radius = 0`` and
    ``n_asperities = 0``.
    """

    outer_radius: np.ndarray
    rim_radius: np.ndarray
    asperity_radius: np.ndarray
    n_asperities: np.ndarray
    area: np.ndarray
    core_radius: np.ndarray

    @property
    def n(self) -> int:
        return len(self.outer_radius)

    @classmethod
    def from_radii(cls, outer_radius, rim_radius, asperity_radius, n_asperities,
                   core_radius=None) -> "Particles":
        """The particles of stored radii, with exact areas: ``ga_particle_area`` for disks
        with asperities (computed once per distinct shape), ``pi s**2`` for smooth ones.
        ``core_radius`` defaults to the rim radius (files written before the core became a
        reading)."""
        outer = np.array(outer_radius, dtype=np.float64)
        rim = np.array(rim_radius, dtype=np.float64)
        asp = np.array(asperity_radius, dtype=np.float64)
        nasp = np.array(n_asperities)
        core = rim.copy() if core_radius is None else np.array(core_radius, dtype=np.float64)
        area = np.pi * outer**2
        shapes = {}
        for i in np.flatnonzero(nasp > 0):
            key = (rim[i], asp[i], int(nasp[i]), core[i])
            if key not in shapes:
                shapes[key] = ga_particle_area(*key)
            area[i] = shapes[key]
        return cls(outer, rim, asp, nasp, area, core)

    def select(self, index) -> "Particles":
        """The particles ``index`` (indices into ``0..N-1``), in that order."""
        return replace(self, **{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def scaled(self, factor: float) -> "Particles":
        """The same shapes with every length multiplied by ``factor``."""
        return replace(
            self,
            outer_radius=self.outer_radius * factor,
            rim_radius=self.rim_radius * factor,
            asperity_radius=self.asperity_radius * factor,
            core_radius=self.core_radius * factor,
            area=self.area * factor**2,
        )


def _species_outer_radius(n_particles: int) -> np.ndarray:
    validate_size(n_particles)
    half = n_particles // 2
    return np.concatenate([np.ones(half), np.full(half, SIZE_RATIO)])


def smooth_disks(n_particles: int) -> Particles:
    """Bidisperse smooth disks at unit scale (CS and frictionless models)."""
    s = _species_outer_radius(n_particles)
    return Particles(s, s.copy(), np.zeros_like(s), np.zeros(len(s), np.int64), np.pi * s**2,
                     s.copy())


def species_shapes(mu_eff: float, n_asperities: int, geometry: GAGeometry = GAGeometry()
                   ) -> tuple[tuple[float, float, int], tuple[float, float, int]]:
    """``(R, a, n)`` of a small and of a large GA disk at unit scale (small outer radius 1,
    large ``SIZE_RATIO``) under ``geometry``.

    Small disks: ``rho = a/R`` from ``mu_eff`` and ``Na``. Large disks carry
    ``large_asperity_count`` asperities of the size ``geometry.large_asperity_size`` says:
    the small disks' ``rho`` (``common_rho``), ``rho`` from ``mu_eff`` and their own count
    (``own_rho``: the same groove friction between large disks) or the small disks'
    asperity radius (``common_radius``). The outer diameter ratio is exactly 1.4 in every
    reading.
    """
    geometry.validate()
    rho = rho_from_mu_eff(mu_eff, n_asperities)
    rim_small = 1.0 / (1.0 + rho)
    asp_small = rho * rim_small
    n_large = large_asperity_count(int(n_asperities), geometry.large_asperities)
    if geometry.large_asperity_size == "common_radius":
        asp_large = asp_small
        rim_large = SIZE_RATIO - asp_small
    else:
        rho_large = rho if geometry.large_asperity_size == "common_rho" else \
            rho_from_mu_eff(mu_eff, n_large)
        rim_large = SIZE_RATIO / (1.0 + rho_large)
        asp_large = rho_large * rim_large
    return (rim_small, asp_small, int(n_asperities)), (rim_large, asp_large, n_large)


def ga_disks(n_particles: int, mu_eff: float, n_asperities: int,
             geometry: GAGeometry = GAGeometry()) -> Particles:
    """Bidisperse GA disks at unit scale under the readings ``geometry``
    (``species_shapes``; docs/model.md#geometry-readings)."""
    if not mu_eff > 0 or not np.isfinite(mu_eff):
        raise ValueError(f"mu must be a positive finite number, got {mu_eff}")
    if int(n_asperities) != n_asperities or n_asperities < 3:
        raise ValueError(f"Na must be an integer >= 3, got {n_asperities}")
    s = _species_outer_radius(n_particles)
    half = n_particles // 2
    columns = []
    for rim, asp, count in species_shapes(mu_eff, n_asperities, geometry):
        core = core_radius_of(rim, asp, geometry.ga_core)
        columns.append((rim, asp, count, core, ga_particle_area(rim, asp, count, core)))
    rim, asp, counts, core, area = (
        np.concatenate([np.full(half, small), np.full(half, large)])
        for small, large in zip(*columns))
    return Particles(s, rim, asp, counts.astype(np.int64), area, core)
