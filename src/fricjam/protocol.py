"""Compressive quench from zero density to jamming onset (docs/model.md#quench-protocol).

Point particles are placed uniformly at random with random orientations; all sizes grow by
one common factor in steps of ``dphi``; after each step the packing relaxes. If then
``V/N < vtol`` it is compressed again, otherwise decompressed, and ``dphi`` is halved at
each change of direction. It stops when ``vtol < V/N < window * vtol`` and the mean overlap
``d0 - r`` over overlapping interactions (asperity level for GA), in units of the box
length, is below ``max_overlap``. (Relative to ``sigma_ij`` the two criteria would nearly
coincide: ``V/N = 1e-14`` already means relative overlaps near ``1e-7``.)

Start: ``"zero"`` steps from ``phi = dphi``; ``"contact"`` jumps to the last grid point
``k * dphi`` below the density where the first pair touches. Below it every step has
``V = 0`` and changes nothing, and the phi grid is kept, so both starts follow the same
sequence of relaxations; they agree to rounding (most seeds give the same ``phi_J`` to the
last digit; rarely, rounding-level differences tip a packing into a neighbouring minimum).

Approach (``approach = m > 1``; off by default): before the first overshoot the quench
steps by ``m`` grid points, ``m dphi``, and keeps a copy of the latest empty state (CS
history included). Its first overshoot is not searched: the quench goes back to that copy
and walks on from the next grid point by single steps, as the default protocol does, so
only the path below the last ``m dphi`` before onset is coarser. The search then starts
at the first single-step overshoot.

Search (after the first overshoot, the first relaxed state with ``V/N >= vtol``):
``"bisection"`` halves ``dphi`` at each change of direction (docs/model.md#search).
``"secant"`` is the same loop, except that a decompression from a jammed state uses that
``g = sqrt(V/N)`` is linear in ``phi`` just above onset, ``g = c (phi - phi_J)``: it steps
to the root ``phi*`` of the line through the two latest jammed states at the middle of the
window in ``g``, ``g* = sqrt(vtol) (1 + sqrt(window)) / 2``, and that step becomes
``dphi``. Empty states (``V/N < vtol``) are not fitted: their relaxation stops as soon as
``V/N < vtol``. Safeguard: the secant step is taken only when the line rises and ``phi*``
lies between the latest empty state and the current one; otherwise it is a bisection step.
A compression from an empty state is always the bisection's, so a state whose history
moved its onset (CS creep, rearrangements) is searched as robustly as by bisection. Both
searches stop on the same criterion and end with the same statuses.

``saddle_escapes`` is read by the pack stage, not here: ``stages.pack.make_packing`` follows
the quench with the saddle escape (``fricjam.saddle``), which needs the stability analysis.
"""

import math
import time
from dataclasses import dataclass, field, fields
from typing import NamedTuple

import numpy as np

from ._numeric import jit
from .geometry import candidate_pairs, minimum_image, minimum_image_array, wrap_positions
from .minimize import (
    FRICTIONLESS_ID, GA_ID, MAX_STEPS, METHODS, NON_FINITE, RelaxSettings, Shapes,
    default_method, empty_neighbours, empty_reference, evaluate, kernel_shapes_of,
    pair_neighbours, relax_with_pairs, rotational_masses, work_arrays,
)
from .models import KT_RATIO, cs, disks, ga, get_model
from .particles import GAGeometry, Particles, ga_disks, smooth_disks, validate_size
from .status import STATUSES

(OK, NOT_CONVERGED, MAX_MINIMIZATIONS, MAX_FORCE_EVALUATIONS, DPHI_UNDERFLOW, NON_FINITE_STATE,
 MINIMUM_IMAGE, INTERPENETRATED) = range(len(STATUSES))
STARTS = ("contact", "zero")
SEARCHES = ("bisection", "secant")
#: How the stopping rule measures a rotational residual (docs/model.md#relaxation).
ROTATION_RESIDUALS = ("coordinate", "asperity")


@dataclass(frozen=True)
class QuenchParameters:
    """Every knob of the protocol and of the relaxation, with the defaults of
    docs/model.md#quench-protocol."""

    dphi: float = 1e-4
    vtol: float = 1e-14
    window: float = 1.01
    max_overlap: float = 1e-7
    start: str = "contact"
    search: str = "bisection"
    minimizer: str = ""  # "" = model default: FIRE for GA/frictionless, damped for CS
    ftol: float = 1e-6
    max_steps: int = 3_000_000
    max_minimizations: int = 100_000
    max_force_evaluations: int = 50_000_000
    dt_max: float = 0.5
    dt_start: float = 0.5
    damping: float = 0.3
    dt_damped: float = 0.5  # original engine: 0.2 with max_steps 1e6, projective 0 (docs/performance.md)
    skin: float = 0.1
    kt_ratio: float = KT_RATIO
    large_asperities: str = GAGeometry.large_asperities  # the readings' defaults: GAGeometry
    ga_core: str = GAGeometry.ga_core
    large_asperity_size: str = GAGeometry.large_asperity_size
    asperity_skin: float = 0.05  # GA asperity-level neighbour list; 0: windows (previous)
    projective: float = 1e5  # damped dynamics: longest projective step, in steps; 0: off
    approach: int = 1  # steps of dphi per compression before the first overshoot; 1: off
    fire_max_resets: int = 0  # FIRE resets at the largest step before it shrinks; 0: never
    rotation_residual: str = "coordinate"  # GA rotations judged as tau / s; "asperity": tau / R
    saddle_escapes: int = 4  # kicks along a soft mode of an unstable onset state; 0: off

    def resolved_minimizer(self, model) -> str:
        """The minimizer name; by default damped dynamics for a model with history, whose
        path matters, else FIRE."""
        if self.minimizer:
            return self.minimizer
        return {code: name for name, code in METHODS.items()}[default_method(model)]

    def validate(self) -> None:
        """One-line errors naming the bad parameter."""
        positive = ("dphi", "vtol", "max_overlap", "ftol", "dt_max", "dt_start", "dt_damped",
                    "skin", "kt_ratio", "damping")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        for name in ("asperity_skin", "projective", "fire_max_resets"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a number >= 0, got {value!r}")
        if not self.window > 1:
            raise ValueError(f"window must be > 1, got {self.window!r}")
        for name in ("max_steps", "max_minimizations", "max_force_evaluations", "approach"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if self.start not in STARTS:
            raise ValueError(f"start must be one of {STARTS}, got {self.start!r}")
        if self.search not in SEARCHES:
            raise ValueError(f"search must be one of {SEARCHES}, got {self.search!r}")
        if self.rotation_residual not in ROTATION_RESIDUALS:
            raise ValueError(f"rotation_residual must be one of {ROTATION_RESIDUALS}, "
                             f"got {self.rotation_residual!r}")
        if not (isinstance(self.saddle_escapes, int) and self.saddle_escapes >= 0):
            raise ValueError(f"saddle_escapes must be an integer >= 0, got "
                             f"{self.saddle_escapes!r}")
        if self.minimizer not in ("",) + tuple(METHODS):
            raise ValueError(f"minimizer must be one of {tuple(METHODS)}, got {self.minimizer!r}")
        self.ga_geometry.validate()

    @property
    def ga_geometry(self) -> GAGeometry:
        """The GA geometry readings of these parameters (``particles.GAGeometry``)."""
        return GAGeometry(**{f.name: getattr(self, f.name) for f in fields(GAGeometry)})


class UnitShapes(NamedTuple):
    """The unit-scale particles as the quench loop reads them: arrays of shape ``(N,)``
    and the total particle area."""

    outer_radius: np.ndarray
    rim_radius: np.ndarray
    asperity_radius: np.ndarray
    n_asperities: np.ndarray
    core_radius: np.ndarray
    area: float


class SearchSettings(NamedTuple):
    """The ``QuenchParameters`` that steer the quench loop (``_quench``), as numba reads
    them: the first ``dphi``, the energy window, the overlap bound, a start from
    ``phi = dphi`` (else at first contact), the two budgets and the secant search."""

    dphi: float
    window: float
    max_overlap: float
    start_zero: bool
    max_minimizations: int
    max_force_evaluations: int
    secant: bool
    approach: int


@dataclass
class Packing:
    """One packing: particle state, scalars of the final state and protocol counters."""

    particles: Particles
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    phi: float
    energy: float
    status: str
    n_minimizations: int
    n_force_evaluations: int
    wall_time_s: float
    mean_overlap: float
    box_length: float = 1.0
    model: str = ""
    mu: float | None = None  # mu_eff for GA, Coulomb coefficient for CS, 0 frictionless
    kt_ratio: float = KT_RATIO
    ut: np.ndarray | None = None  # CS history, shape (N, N), read at [i, j] with i < j
    extra: dict = field(default_factory=dict)

    @property
    def phi_outer(self) -> float:
        return float(np.sum(np.pi * self.particles.outer_radius**2) / self.box_length**2)


def make_particles(model, n_particles: int, mu: float, n_asperities: int,
                   geometry: GAGeometry = GAGeometry()) -> Particles:
    """Unit-scale particles for a model (a name or a ``models.Model``), GA disks under the
    readings ``geometry``; validates ``N``, ``Na`` and ``mu``."""
    m = get_model(model)
    validate_size(n_particles)
    if m.asperities:
        return ga_disks(n_particles, mu, n_asperities, geometry)
    if m.friction is not None and not (mu > 0 and math.isfinite(mu)):
        raise ValueError(f"mu must be a positive finite number, got {mu}")
    return smooth_disks(n_particles)


def initial_state(n_particles: int, rng: np.random.Generator, box: float = 1.0):
    """Uniform random positions in the box and orientations in ``[0, 2 pi)``."""
    x = rng.uniform(0.0, box, n_particles)
    y = rng.uniform(0.0, box, n_particles)
    theta = rng.uniform(0.0, 2.0 * np.pi, n_particles)
    return x, y, theta


@jit
def _touch_scale(x, y, s_unit, box):
    """Scale factor at which the first pair of unit-scale disks touches."""
    best = np.inf
    n = x.shape[0]
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx, dy = minimum_image(x[j] - x[i], y[j] - y[i], box, 0.0)
            best = min(best, math.sqrt(dx * dx + dy * dy) / (s_unit[i] + s_unit[j]))
    return best


@jit
def mean_overlap(model, x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, ut, kt_ratio,
                 mu, buf):
    """Mean overlap ``d0 - r`` (box units) over overlapping interactions (GA: asperity level)
    of the model ``Model.id`` ``model``."""
    if model == GA_ID:
        tab = ga.contact_table(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, buf)
        ci, cj, relative = tab[0], tab[1], tab[7]
        count = np.sum(tab[2]) + np.sum(tab[3]) + np.sum(tab[4])
    elif model == FRICTIONLESS_ID:
        tab = disks.contact_table(x, y, s, box, offset, pi, pj)
        ci, cj, relative = tab[0], tab[1], tab[4]
        count = ci.shape[0]
    else:
        tab = cs.contact_table(x, y, s, box, offset, pi, pj, ut, kt_ratio, mu)
        ci, cj, relative = tab[0], tab[1], tab[6]
        count = ci.shape[0]
    total = 0.0
    for c in range(ci.shape[0]):
        total += relative[c] * (s[ci[c]] + s[cj[c]])
    return total / max(count, 1)


@jit
def _search(n_eval, eval_at_overshoot):
    return n_eval - eval_at_overshoot if eval_at_overshoot >= 0 else 0


@jit
def _secant_guess(p1, g1, p2, g2, n_jammed, target):
    """Root at ``g = target`` of the line through the two latest jammed states ``(p1, g1)``,
    ``(p2, g2)`` (``g = sqrt(V/N)``); NaN when there are fewer than two or the line does
    not rise with ``phi``."""
    if n_jammed < 2 or p1 == p2:
        return math.nan
    slope = (g2 - g1) / (p2 - p1)
    if not slope > 0.0:
        return math.nan
    return p2 + (target - g2) / slope


@jit
def _quench(method, model, x, y, th, ut, shapes, box, mass_r, settings, search,
            trace):
    """The quench loop of the particles ``shapes`` (``UnitShapes``) under the
    ``SearchSettings`` ``search`` (``secant``: the secant search after the first overshoot,
    else bisection; module docstring). Row ``m`` of ``trace`` (shape ``(rows, 3)``, may have
    no rows) receives ``phi``, ``V/N`` and the force evaluations of relaxation ``m``.

    Returns ``(phi, energy, status, n_min, n_eval, mean_overlap, n_eval_search)``: ``phi``
    of the last relaxed state (whatever the status), and the force evaluations spent after
    the first decompression (the search).
    """
    s_unit, rim_unit, asp_unit, nasp, core_unit, area_unit = shapes
    dphi0, window, max_overlap, start_zero, max_min, max_eval, secant, approach = search
    n = x.shape[0]
    vtol = settings.vtol
    buf = ga.scratch_buffer(nasp)
    if start_zero:
        k = 1
    else:
        k = max(int(math.floor(_touch_scale(x, y, s_unit, box) ** 2 * area_unit
                               / (box * box) / dphi0)), 1)
    phi = k * dphi0
    dphi = dphi0
    halved = False
    direction = 1
    n_min = 0
    n_eval = 0
    energy = 0.0
    overlap = 0.0
    eval_at_overshoot = -1
    smax = np.max(s_unit)
    phi_relaxed = phi  # the packing fraction the returned state was relaxed at
    neighbours = empty_neighbours()
    ref = empty_reference(n)
    # secant search: the latest empty phi, the two latest jammed (phi, sqrt(V/N))
    target = math.sqrt(vtol) * 0.5 * (1.0 + math.sqrt(window))
    lo = 0.0
    p1 = g1 = p2 = g2 = 0.0
    n_jammed = 0
    # the approach: the latest empty state (at grid point k_empty), to go back to at its
    # first overshoot; the start counts as empty at the grid point below it
    coarse = approach > 1
    k_empty = k - 1
    x_empty = x.copy()
    y_empty = y.copy()
    th_empty = th.copy()
    ut_empty = ut.copy() if coarse else ut[:0, :0].copy()
    while True:
        scale = math.sqrt(phi * box * box / area_unit)
        if 2.0 * smax * scale >= 0.5 * box:
            return (phi_relaxed, energy, MINIMUM_IMAGE, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))
        s = s_unit * scale
        rim = rim_unit * scale
        asp = asp_unit * scale
        core = core_unit * scale
        energy, outcome, evals, neighbours = relax_with_pairs(
            method, model, x, y, th, Shapes(s, rim, asp, nasp, core), box, 0.0, ut, mass_r,
            settings, buf, neighbours, ref)
        if n_min < trace.shape[0]:
            trace[n_min, 0] = phi
            trace[n_min, 1] = energy / n
            trace[n_min, 2] = evals
        n_min += 1
        n_eval += evals
        phi_relaxed = phi
        if outcome == NON_FINITE:
            return (phi_relaxed, energy, NON_FINITE_STATE, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))
        if outcome == MAX_STEPS:
            return (phi_relaxed, energy, NOT_CONVERGED, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))
        per_particle = energy / n
        if vtol < per_particle < window * vtol:
            overlap = mean_overlap(model, x, y, th, s, rim, asp, core, nasp, box, 0.0,
                                   neighbours.pi, neighbours.pj, ut,
                                   settings.kt_ratio, settings.mu, buf)
            if overlap < max_overlap:
                return (phi_relaxed, energy, OK, n_min, n_eval, overlap,
                        _search(n_eval, eval_at_overshoot))
        if per_particle < vtol:
            lo = phi
            if direction < 0:
                dphi *= 0.5
                direction = 1
            if halved:
                phi += dphi
            elif coarse:
                k_empty = k
                x_empty[:] = x
                y_empty[:] = y
                th_empty[:] = th
                ut_empty[:] = ut
                k += approach
                phi = k * dphi0
            else:
                k += 1
                phi = k * dphi0
        elif coarse:  # the approach overshot: back to its latest empty state, single steps
            coarse = False
            x[:] = x_empty
            y[:] = y_empty
            th[:] = th_empty
            ut[:] = ut_empty
            neighbours = empty_neighbours()
            ref = empty_reference(n)
            k = k_empty + 1
            phi = k * dphi0
            phi_relaxed = k_empty * dphi0
        else:
            if direction > 0:
                dphi *= 0.5
                direction = -1
                if not halved:
                    eval_at_overshoot = n_eval
                halved = True
            if secant:
                p1, g1 = p2, g2
                p2, g2 = phi, math.sqrt(per_particle)
                n_jammed += 1
                guess = _secant_guess(p1, g1, p2, g2, n_jammed, target)
                if lo < guess < phi:  # NaN fails too: then a bisection step
                    dphi = phi - guess
            phi -= dphi
            if phi <= 0.0:  # jammed at every size: disks inside one another
                return (phi_relaxed, energy, INTERPENETRATED, n_min, n_eval, overlap,
                        _search(n_eval, eval_at_overshoot))
        if n_min >= max_min:
            return (phi_relaxed, energy, MAX_MINIMIZATIONS, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))
        if n_eval >= max_eval:
            return (phi_relaxed, energy, MAX_FORCE_EVALUATIONS, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))
        if dphi < 1e-15 * phi:
            return (phi_relaxed, energy, DPHI_UNDERFLOW, n_min, n_eval, overlap,
                    _search(n_eval, eval_at_overshoot))


def trapped(particles: Particles, x, y, theta, box: float) -> bool:
    """Whether a GA disk is trapped inside another rather than jammed against it.

    With a core (``core_radius > 0``): two cores overlap (centre distance below
    ``C_i + C_j``); GA has no core-core term. Without one: an asperity centre of one disk
    lies inside the polygon of another's asperity centres, deeper than the chord between
    two of them (``|r_i^k - r_j| < R_j cos(pi / n_j)``), which no asperity reaches without
    passing between two of them.
    """
    p = particles
    pi, pj = candidate_pairs(x, y, p.outer_radius, box, 0.0, 0.0)
    dx, dy = minimum_image_array(x[pj] - x[pi], y[pj] - y[pi], box, 0.0)
    cored = (p.core_radius[pi] > 0) & (p.core_radius[pj] > 0)
    reach = p.core_radius[pi] + p.core_radius[pj]
    if np.any(cored & (dx * dx + dy * dy < reach * reach)):
        return True
    for a, b, sign in ((pi, pj, 1.0), (pj, pi, -1.0)):  # asperities of a in the ring of b
        hollow = p.core_radius[b] <= 0
        if not np.any(hollow):
            continue
        a, b, cx, cy = a[hollow], b[hollow], sign * dx[hollow], sign * dy[hollow]
        count = int(p.n_asperities[a].max())
        angle = theta[a][:, None] + 2 * np.pi * np.arange(count) / p.n_asperities[a][:, None]
        real = np.arange(count) < p.n_asperities[a][:, None]
        ux = p.rim_radius[a][:, None] * np.cos(angle) - cx[:, None]
        uy = p.rim_radius[a][:, None] * np.sin(angle) - cy[:, None]
        gate = p.rim_radius[b] * np.cos(np.pi / p.n_asperities[b])
        if np.any(real & (ux * ux + uy * uy < (gate * gate)[:, None])):
            return True
    return False


class ContactTable(NamedTuple):
    """Contacting pairs ``i < j`` of one state, the same columns for every model; every
    array has shape ``(M,)``.

    - ``i``, ``j``: the disks (int64);
    - ``dx``, ``dy``: the minimum-image separation ``r_j - r_i``;
    - ``fx``, ``fy``: the total force ``F`` on ``j`` from ``i``;
    - ``f_n = F.n``, ``f_t = F.t``: its components along ``n = (dx, dy) / r`` and
      ``t = (-n_y, n_x)`` (the CS kernel gives these, and ``F`` follows from them; the
      other kernels give ``F``);
    - ``n_aa``, ``n_ac``, ``n_ca``: GA asperity-level interactions by kind (zeros for smooth
      disks); ``n_asperity_contacts``: their sum for GA, 1 for smooth disks;
    - ``sliding``: CS contacts at the Coulomb limit, False otherwise;
    - ``overlap``: relative overlap, summed over the pair's interactions for GA
      (``sum (d0 - r) / sigma_ij``), ``(sigma_ij - r_ij) / sigma_ij`` for smooth disks.
    """

    i: np.ndarray
    j: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    f_n: np.ndarray
    f_t: np.ndarray
    n_aa: np.ndarray
    n_ac: np.ndarray
    n_ca: np.ndarray
    n_asperity_contacts: np.ndarray
    sliding: np.ndarray
    overlap: np.ndarray


def contact_table(model, shapes, x, y, theta, box: float, offset: float = 0.0, ut=None,
                  kt_ratio: float = KT_RATIO, mu: float = 0.0) -> ContactTable:
    """The ``ContactTable`` of a state as given (positions are not wrapped, the CS history
    ``ut`` is read, not advanced).

    ``model``: a name or a ``models.Model``; ``shapes``: anything with ``outer_radius``,
    ``rim_radius``, ``asperity_radius`` and ``n_asperities`` of shape ``(N,)`` (a
    ``particles.Particles``, an ``io.PackingState``); ``ut``: the CS history, shape
    ``(N, N)``; ``kt_ratio``, ``mu``: CS ``k_t/k_n`` and Coulomb coefficient (read by CS
    only); ``offset``: Lees-Edwards shift.
    """
    m = get_model(model)
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    s = np.ascontiguousarray(shapes.outer_radius, dtype=float)
    pi, pj = candidate_pairs(x, y, s, box, offset, 0.0)
    if m.asperities:
        nasp = np.ascontiguousarray(shapes.n_asperities, dtype=np.int64)
        ci, cj, n_aa, n_ac, n_ca, fx, fy, overlap = ga.contact_table(
            x, y, np.ascontiguousarray(theta, dtype=float), s,
            np.ascontiguousarray(shapes.rim_radius, dtype=float),
            np.ascontiguousarray(shapes.asperity_radius, dtype=float),
            np.ascontiguousarray(shapes.core_radius, dtype=float), nasp, box, offset,
            pi, pj, ga.scratch_buffer(nasp))
        sliding = np.zeros(len(ci), dtype=bool)
    elif m.history:
        n = len(x)
        if ut is None or np.shape(ut) != (n, n):
            raise ValueError(f"a CS packing needs its tangential history ut of shape ({n}, {n})")
        ci, cj, f_n, f_t, _, sliding, overlap = cs.contact_table(
            x, y, s, box, offset, pi, pj, np.ascontiguousarray(ut, dtype=float),
            float(kt_ratio), float(mu))
    else:
        ci, cj, fx, fy, overlap = disks.contact_table(x, y, s, box, offset, pi, pj)
        sliding = np.zeros(len(ci), dtype=bool)
    dx, dy = minimum_image_array(x[cj] - x[ci], y[cj] - y[ci], box, offset)
    r = np.hypot(dx, dy)
    nx, ny = dx / r, dy / r
    if m.history:
        fx = f_n * nx - f_t * ny
        fy = f_n * ny + f_t * nx
    else:
        f_n = fx * nx + fy * ny
        f_t = -fx * ny + fy * nx
    if m.asperities:
        n_contacts = n_aa + n_ac + n_ca
    else:
        count = len(ci)
        n_aa = np.zeros(count, np.int64)
        n_ac = np.zeros(count, np.int64)
        n_ca = np.zeros(count, np.int64)
        n_contacts = np.ones(count, np.int64)
    return ContactTable(i=ci, j=cj, dx=dx, dy=dy, fx=fx, fy=fy, f_n=f_n, f_t=f_t, n_aa=n_aa,
                        n_ac=n_ac, n_ca=n_ca, n_asperity_contacts=n_contacts,
                        sliding=sliding, overlap=overlap)


def potential_energy(model, particles: Particles, x, y, theta, box: float, ut=None,
                     mu: float = 0.0, kt_ratio: float = KT_RATIO, offset: float = 0.0
                     ) -> float:
    """Total potential energy ``V`` of a state as stored: no relaxation, and the CS history
    ``ut`` is read, not advanced."""
    m = get_model(model)
    p = particles
    n = len(x)
    x, y = np.array(x, dtype=np.float64), np.array(y, dtype=np.float64)
    neighbours = pair_neighbours(x, y, np.asarray(p.outer_radius, dtype=np.float64), box,
                                 offset, 0.0)
    history = np.array(ut, dtype=np.float64) if ut is not None else np.zeros((1, 1))
    shapes = kernel_shapes_of(p)
    return float(evaluate(m.id, x, y, np.array(theta, dtype=np.float64),
                          shapes, box, offset, neighbours, history, kt_ratio,
                          mu if m.history else 0.0, work_arrays(n), False,
                          ga.scratch_buffer(p.n_asperities)))


def virial_pressure(model, particles: Particles, x, y, theta, box: float, ut=None,
                    mu: float = 0.0, kt_ratio: float = KT_RATIO) -> float:
    """``P = sum_pairs (r_j - r_i) . F_ij / (2 L**2)`` with ``F_ij`` the force on ``j``."""
    tab = contact_table(model, particles, x, y, theta, box, 0.0, ut, kt_ratio, mu)
    return float(np.sum(tab.dx * tab.fx + tab.dy * tab.fy) / (2.0 * box * box))


def relaxation_settings(params: QuenchParameters, mu: float) -> RelaxSettings:
    """The ``minimize.RelaxSettings`` of ``params`` at friction ``mu`` (CS Coulomb
    coefficient; 0 for the other models)."""
    return RelaxSettings(
        vtol=float(params.vtol), ftol=float(params.ftol), max_steps=int(params.max_steps),
        dt_max=float(params.dt_max), dt_start=float(params.dt_start),
        damping=float(params.damping), dt_damped=float(params.dt_damped),
        skin=float(params.skin), kt_ratio=float(params.kt_ratio), mu=float(mu),
        asperity_skin=float(params.asperity_skin), projective=float(params.projective),
        fire_max_resets=int(params.fire_max_resets),
        asperity_residual=params.rotation_residual == "asperity")


def quench(model, n_particles: int, mu: float, n_asperities: int,
           rng: np.random.Generator, params: QuenchParameters = QuenchParameters(),
           box: float = 1.0, trace: np.ndarray | None = None) -> Packing:
    """Make one packing at jamming onset by the compressive quench.

    ``model``: a name or a ``models.Model``. ``mu`` is ``mu_eff`` for GA, the Coulomb
    coefficient for CS, ignored for frictionless.
    ``trace``: optional array of shape ``(rows, 3)`` that receives, per relaxation,
    ``phi``, ``V/N`` and its force evaluations (profiling; see ``benchmarks/``).
    """
    params.validate()
    m = get_model(model)
    unit = make_particles(m, n_particles, mu, n_asperities, params.ga_geometry)
    x, y, theta = initial_state(n_particles, rng, box)
    ut = np.zeros((n_particles, n_particles)) if m.history else np.zeros((1, 1))
    method = METHODS[params.resolved_minimizer(m)]
    mass_r = rotational_masses(unit, m, mu)
    mu = mu if m.friction is not None else 0.0
    settings = relaxation_settings(params, mu)
    if not all(np.all(np.isfinite(a)) for a in (x, y, theta)):
        return Packing(
            particles=unit, x=x, y=y, theta=theta, phi=math.nan, energy=math.nan,
            status=STATUSES[NON_FINITE_STATE], n_minimizations=0, n_force_evaluations=0,
            wall_time_s=0.0, mean_overlap=math.nan, box_length=box, model=m.name,
            mu=mu, kt_ratio=params.kt_ratio, ut=ut if m.history else None,
            extra={"n_force_evaluations_search": 0, "pressure": math.nan, "cpu_time_s": 0.0})
    shapes = UnitShapes(unit.outer_radius, unit.rim_radius, unit.asperity_radius,
                        unit.n_asperities, unit.core_radius, float(np.sum(unit.area)))
    search = SearchSettings(float(params.dphi), float(params.window),
                            float(params.max_overlap), params.start == "zero",
                            int(params.max_minimizations), int(params.max_force_evaluations),
                            params.search == "secant", int(params.approach))
    start = time.perf_counter()
    cpu_start = time.process_time()
    phi, energy, status, n_min, n_eval, overlap, n_search = _quench(
        method, m.id, x, y, theta, ut, shapes, box, mass_r, settings, search,
        np.zeros((0, 3)) if trace is None else trace)
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start  # unlike wall time, not stretched by other load
    scale = math.sqrt(phi * box * box / shapes.area)
    wrap_positions(x, y, box, 0.0)
    particles = unit.scaled(scale)
    if status == OK and m.asperities and trapped(particles, x, y, theta, box):
        status = INTERPENETRATED  # held by asperities on a core it sits inside
    pressure = virial_pressure(m, particles, x, y, theta, box, ut, mu, params.kt_ratio)
    return Packing(
        particles=particles, x=x, y=y, theta=theta, phi=phi, energy=energy,
        status=STATUSES[status], n_minimizations=n_min, n_force_evaluations=n_eval,
        wall_time_s=wall, mean_overlap=overlap, box_length=box, model=m.name,
        mu=mu, kt_ratio=params.kt_ratio, ut=ut if m.history else None,
        extra={"n_force_evaluations_search": n_search, "pressure": pressure,
               "cpu_time_s": cpu},
    )
