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
``V = 0`` and changes nothing, and the phi grid is kept, so with single steps both starts
follow the same sequence of relaxations (an approach's coarse grid starts where the quench
does); they agree to rounding (most seeds give the same ``phi_J`` to the
last digit; rarely, rounding-level differences tip a packing into a neighbouring minimum).

Approach (``approach = m > 1``; by default 10 for CS, off for the other models,
``default_approach``): before the first overshoot the quench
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

Expansion (``expand = f > 1``; 2 by default, 1 is off): the bisection's bracket assumes the onset
stays where it was found. Under CS history it can move on: a jammed state, decompressed and
compressed back, can come back empty at the density it was jammed at (its contacts slid), and
the search then crawls upward by its last, halved ``dphi``, tens of thousands of relaxations
until the packing jams again. With ``expand``, a relaxed empty state at or above the latest
jammed density (within a quarter step) multiplies ``dphi`` by ``f`` before the next
compression, up to the first ``dphi``; the next overshoot halves it again as before. A
bracket that holds never meets the condition, so only searches whose onset moved change.

Capped relaxations (``capped_relaxations = c``; 2 by default, 0 is the engine before it): the
first ``c`` relaxations of a packing that reach ``max_steps`` count as jammed, never
accepted (their forces never balanced), and the search goes on; the next ends the packing
``not_converged``. A packing none of whose relaxations reaches the cap is unchanged.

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
    FRICTIONLESS_ID, GA_ID, MAX_STEPS, METHODS, NON_FINITE, History, Positions, RelaxSettings,
    Shapes, System, default_method, empty_neighbours, no_history, relax_with_pairs,
    rotational_masses,
)
from .models import KT_RATIO, cs, disks, ga, get_model
from .observables import virial_pressure
from .particles import GAGeometry, Particles, ga_disks, smooth_disks, validate_size
from .status import STATUSES

(OK, NOT_CONVERGED, MAX_MINIMIZATIONS, MAX_FORCE_EVALUATIONS, DPHI_UNDERFLOW, NON_FINITE_STATE,
 MINIMUM_IMAGE, INTERPENETRATED) = range(len(STATUSES))
STARTS = ("contact", "zero")
SEARCHES = ("bisection", "secant")
#: How the stopping rule measures a rotational residual (docs/model.md#relaxation).
ROTATION_RESIDUALS = ("coordinate", "asperity")
#: The approach's grid steps per compression for a model with history (CS).
HISTORY_APPROACH = 10


def default_approach(model) -> int:
    """The approach of ``QuenchParameters.approach = 0``: ``HISTORY_APPROACH`` for a
    model with history (CS), 1 (off) for the others. CS packings passed the ensemble gate
    against single steps at ``mu`` 1e-3, 0.1, 1 and 10 (``N = 48``, 256 packings an arm;
    ``N = 96`` at 1e-3 and 10), with 1.5 to 3 times fewer force evaluations, and ``phi_J``
    higher by about 0.001 across the points (docs/performance.md#cs-relaxation); GA and
    frictionless packings did not (denser by more). ``model``: a name or a
    ``models.Model``."""
    return HISTORY_APPROACH if get_model(model).history else 1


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
    capped_relaxations: int = 2  # relaxations at max_steps counted as jammed; the next ends it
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
    near_skin: float = 0.01  # GA: skin of the evaluated part of that list; 0: all of it
    projective: float = 1e5  # damped dynamics: longest projective step, in steps; 0: off
    drift_budget: float = 0.2  # largest relative change of the drift over a projective step
    approach: int = 0  # steps of dphi per compression before the first overshoot; 1: off,
    # 0: the model's default (default_approach)
    expand: float = 2.0  # dphi factor per compression above a broken bracket's top; 1: off
    fire_max_resets: int = 0  # FIRE resets at the largest step before it shrinks; 0: never
    rotation_residual: str = "coordinate"  # GA rotations judged as tau / s; "asperity": tau / R
    saddle_escapes: int = 4  # kicks along a soft mode of an unstable onset state; 0: off

    def resolved_approach(self, model) -> int:
        """The grid steps per compression of the approach; ``approach`` 0 is the model's
        default (``default_approach``)."""
        return int(self.approach) or default_approach(model)

    def resolved_minimizer(self, model) -> str:
        """The minimizer name; by default damped dynamics for a model with history, whose
        path matters, else FIRE."""
        if self.minimizer:
            return self.minimizer
        return {code: name for name, code in METHODS.items()}[default_method(model)]

    def validate(self) -> None:
        """One-line errors naming the bad parameter."""
        positive = ("dphi", "vtol", "max_overlap", "ftol", "dt_max", "dt_start", "dt_damped",
                    "skin", "kt_ratio", "damping", "drift_budget")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        for name in ("asperity_skin", "near_skin", "projective", "fire_max_resets"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a number >= 0, got {value!r}")
        if not (isinstance(self.expand, (int, float)) and 1 <= self.expand < math.inf):
            raise ValueError(f"expand must be a number >= 1, got {self.expand!r}")
        if not self.window > 1:
            raise ValueError(f"window must be > 1, got {self.window!r}")
        if not (isinstance(self.capped_relaxations, (int, np.integer))
                and self.capped_relaxations >= 0):
            raise ValueError(f"capped_relaxations must be an integer >= 0, got "
                             f"{self.capped_relaxations!r}")
        for name in ("max_steps", "max_minimizations", "max_force_evaluations"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if not (isinstance(self.approach, (int, np.integer)) and self.approach >= 0):
            raise ValueError(f"approach must be an integer >= 0 (0: the model's default), "
                             f"got {self.approach!r}")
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
    ``phi = dphi`` (else at first contact), the two budgets, the secant search, the
    approach's stride, the expansion factor and how many relaxations that reach their
    step cap count as jammed before the next one ends the quench."""

    dphi: float
    window: float
    max_overlap: float
    start_zero: bool
    max_minimizations: int
    max_force_evaluations: int
    secant: bool
    approach: int
    expand: float
    capped_relaxations: int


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
def mean_overlap(model, positions, system, neighbours, history, buf):
    """Mean overlap ``d0 - r`` (box units) over overlapping interactions (GA: asperity level)
    of the model ``Model.id`` ``model`` among the candidate pairs of ``neighbours``;
    ``buf``: ``models.ga.scratch_buffer``."""
    x, y, th = positions
    (s, rim, asp, nasp, core), box, offset = system
    pi, pj = neighbours.pi, neighbours.pj
    if model == GA_ID:
        tab = ga.contact_table(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, buf)
        ci, cj, relative = tab.i, tab.j, tab.overlap
        count = np.sum(tab.n_aa) + np.sum(tab.n_ac) + np.sum(tab.n_ca)
    elif model == FRICTIONLESS_ID:
        tab = disks.contact_table(x, y, s, box, offset, pi, pj)
        ci, cj, relative = tab.i, tab.j, tab.overlap
        count = ci.shape[0]
    else:
        tab = cs.contact_table(x, y, s, box, offset, pi, pj, history.ut, history.kt_ratio,
                               history.mu)
        ci, cj, relative = tab.i, tab.j, tab.overlap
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


class QuenchResult(NamedTuple):
    """What ``_quench`` ends with: ``phi`` of the last relaxed state (whatever the status),
    its energy, the status (``status.STATUSES`` index), the relaxations and force
    evaluations, the mean overlap of the last state it was measured at, the force
    evaluations spent after the first overshoot (the search) and the relaxations that
    reached their step cap."""

    phi: float
    energy: float
    status: int
    n_minimizations: int
    n_force_evaluations: int
    mean_overlap: float
    n_force_evaluations_search: int
    n_capped_relaxations: int


@jit
def _first_grid_point(x, y, shapes, box, search):
    """The grid point ``k`` (``phi = k dphi``) the quench starts at: 1 from zero, else the
    last one below the first contact."""
    if search.start_zero:
        return 1
    touch = _touch_scale(x, y, shapes.outer_radius, box)
    return max(int(math.floor(touch ** 2 * shapes.area / (box * box) / search.dphi)), 1)


@jit
def _sized(shapes, scale, box):
    """The ``minimize.System`` of the unit-scale ``shapes`` (``UnitShapes``) grown by
    ``scale``."""
    return System(Shapes(shapes.outer_radius * scale, shapes.rim_radius * scale,
                         shapes.asperity_radius * scale, shapes.n_asperities,
                         shapes.core_radius * scale), box, 0.0)


@jit
def _outcome_status(outcome, capped, capped_relaxations):
    """The quench status that a relaxation's outcome ends the quench with, or ``-1``; a
    relaxation that reached its step cap, the quench's ``capped``-th, ends it only beyond
    ``capped_relaxations``."""
    if outcome == NON_FINITE:
        return NON_FINITE_STATE
    if outcome == MAX_STEPS and capped > capped_relaxations:
        return NOT_CONVERGED
    return -1


@jit
def _budget_status(n_min, n_eval, dphi, phi, search):
    """The status a spent budget or an underflowing step ends the quench with, or ``-1``."""
    if n_min >= search.max_minimizations:
        return MAX_MINIMIZATIONS
    if n_eval >= search.max_force_evaluations:
        return MAX_FORCE_EVALUATIONS
    if dphi < 1e-15 * phi:
        return DPHI_UNDERFLOW
    return -1


@jit
def _compress(phi, dphi, direction, halved, k, stride, dphi0):
    """The next, denser state after an empty one: ``dphi`` halved at a change of direction;
    before the first overshoot (not ``halved``) ``stride`` grid points on, after it
    ``dphi`` on. Returns ``(phi, dphi, direction, k)``."""
    if direction < 0:
        dphi *= 0.5
        direction = 1
    if halved:
        return phi + dphi, dphi, direction, k
    k += stride
    return k * dphi0, dphi, direction, k


@jit
def _decompress(phi, dphi, direction, lo, jammed, per_particle, target, secant):
    """The next, looser state after a jammed one: ``dphi`` halved at a change of direction;
    with ``secant``, the secant step to the root of the line through the two latest jammed
    states ``jammed = (p1, g1, p2, g2, count)`` when it lies above the latest empty ``lo``.
    Returns ``(phi, dphi, direction, jammed)``."""
    if direction > 0:
        dphi *= 0.5
        direction = -1
    if secant:
        _, _, p2, g2, count = jammed
        jammed = (p2, g2, phi, math.sqrt(per_particle), count + 1)
        guess = _secant_guess(*jammed, target)
        if lo < guess < phi:  # NaN fails too: then a bisection step
            dphi = phi - guess
    return phi - dphi, dphi, direction, jammed


@jit
def _copy_state(to, source):
    """Copy the state ``source`` = ``(x, y, theta, ut)`` into the arrays ``to``."""
    to[0][:] = source[0]
    to[1][:] = source[1]
    to[2][:] = source[2]
    to[3][:] = source[3]


@jit
def _quench(model, positions, history, shapes, box, mass_r, settings, search, trace):
    """The quench loop of the particles ``shapes`` (``UnitShapes``) from ``positions``
    (``minimize.Positions``, moved in place; the CS ``history`` advanced in place) under the
    ``SearchSettings`` ``search`` (``secant``: the secant search after the first overshoot,
    else bisection; module docstring). Row ``m`` of ``trace`` (shape ``(rows, 3)`` or
    ``(rows, 4)``, may have no rows) receives ``phi``, ``V/N`` and the force evaluations of
    relaxation ``m``, and in a fourth column 1 if it reached its step cap, else 0.
    Returns a ``QuenchResult``.
    """
    x, y, th = positions
    ut = history.ut
    n = x.shape[0]
    vtol = settings.vtol
    buf = ga.scratch_buffer(shapes.n_asperities)
    smax = np.max(shapes.outer_radius)
    k = _first_grid_point(x, y, shapes, box, search)
    phi = phi_relaxed = k * search.dphi  # phi_relaxed: where the state was last relaxed
    dphi, halved, direction = search.dphi, False, 1
    n_min = n_eval = n_capped = 0
    energy = overlap = 0.0
    eval_at_overshoot = -1
    neighbours = empty_neighbours(n)
    # secant search: the latest empty phi, the two latest jammed (phi, sqrt(V/N))
    target = math.sqrt(vtol) * 0.5 * (1.0 + math.sqrt(search.window))
    lo = 0.0
    jammed = (0.0, 0.0, 0.0, 0.0, 0)  # (p1, g1, p2, g2, count)
    hi = math.inf  # the latest jammed phi, the top of the bisection's bracket
    # the approach: the latest empty state (at grid point k_empty), to go back to at its
    # first overshoot; the start counts as empty at the grid point below it
    coarse = search.approach > 1
    k_empty = k - 1
    empty = (x.copy(), y.copy(), th.copy(), ut.copy() if coarse else ut[:0, :0].copy())
    status = -1
    while status < 0:
        scale = math.sqrt(phi * box * box / shapes.area)
        if 2.0 * smax * scale >= 0.5 * box:
            status = MINIMUM_IMAGE
            break
        system = _sized(shapes, scale, box)
        energy, outcome, evals, neighbours = relax_with_pairs(
            model, positions, system, history, mass_r, settings, neighbours, buf)
        # a capped relaxation counts as jammed, never accepted (its forces never balanced);
        # its V/N is at least vtol, or it would have stopped ZERO_ENERGY
        capped = outcome == MAX_STEPS
        if n_min < trace.shape[0]:
            trace[n_min, 0] = phi
            trace[n_min, 1] = energy / n
            trace[n_min, 2] = evals
            if trace.shape[1] > 3:
                trace[n_min, 3] = capped
        n_min += 1
        n_eval += evals
        phi_relaxed = phi
        n_capped += capped
        status = _outcome_status(outcome, n_capped, search.capped_relaxations)
        per_particle = energy / n
        if status >= 0:
            break
        if vtol < per_particle < search.window * vtol and not capped:
            overlap = mean_overlap(model, positions, system, neighbours, history, buf)
            if overlap < search.max_overlap:
                status = OK
                break
        if per_particle < vtol:
            lo = phi
            if search.expand > 1.0 and halved and phi >= hi - 0.25 * dphi:  # the bracket
                # broke: the onset moved
                dphi = min(dphi * search.expand, search.dphi)
            if coarse and not halved:
                k_empty = k
                _copy_state(empty, (x, y, th, ut))
            phi, dphi, direction, k = _compress(phi, dphi, direction, halved, k,
                                                search.approach if coarse else 1, search.dphi)
        elif coarse:  # the approach overshot: back to its latest empty state, single steps
            coarse = False
            _copy_state((x, y, th, ut), empty)
            neighbours = empty_neighbours(n)
            k = k_empty + 1
            phi = k * search.dphi
            phi_relaxed = k_empty * search.dphi
        else:
            if not halved:
                eval_at_overshoot = n_eval
                halved = True
            hi = phi
            phi, dphi, direction, jammed = _decompress(phi, dphi, direction, lo, jammed,
                                                       per_particle, target, search.secant)
            if phi <= 0.0:  # jammed at every size: disks inside one another
                status = INTERPENETRATED
                break
        status = _budget_status(n_min, n_eval, dphi, phi, search)
    return QuenchResult(phi_relaxed, energy, status, n_min, n_eval, overlap,
                        _search(n_eval, eval_at_overshoot), n_capped)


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


def relaxation_settings(params: QuenchParameters, model) -> RelaxSettings:
    """The ``minimize.RelaxSettings`` of ``params`` for ``model`` (a name or a
    ``models.Model``: its default minimizer unless ``params.minimizer`` names one)."""
    return RelaxSettings(
        method=METHODS[params.resolved_minimizer(get_model(model))],
        vtol=float(params.vtol), ftol=float(params.ftol), max_steps=int(params.max_steps),
        dt_max=float(params.dt_max), dt_start=float(params.dt_start),
        damping=float(params.damping), dt_damped=float(params.dt_damped),
        skin=float(params.skin), asperity_skin=float(params.asperity_skin),
        near_skin=float(params.near_skin),
        projective=float(params.projective), drift_budget=float(params.drift_budget),
        fire_max_resets=int(params.fire_max_resets),
        asperity_residual=params.rotation_residual == "asperity")


def quench(model, n_particles: int, mu: float, n_asperities: int,
           rng: np.random.Generator, params: QuenchParameters = QuenchParameters(),
           box: float = 1.0, trace: np.ndarray | None = None) -> Packing:
    """Make one packing at jamming onset by the compressive quench.

    ``model``: a name or a ``models.Model``. ``mu`` is ``mu_eff`` for GA, the Coulomb
    coefficient for CS, ignored for frictionless.
    ``trace``: optional array of shape ``(rows, 3)`` that receives, per relaxation,
    ``phi``, ``V/N`` and its force evaluations (profiling; see ``benchmarks/``); with a
    fourth column, also 1 where the relaxation reached ``max_steps``, else 0.
    """
    params.validate()
    m = get_model(model)
    unit = make_particles(m, n_particles, mu, n_asperities, params.ga_geometry)
    x, y, theta = initial_state(n_particles, rng, box)
    mass_r = rotational_masses(unit, m, mu)
    mu = mu if m.friction is not None else 0.0
    history = (History(np.zeros((n_particles, n_particles)), float(params.kt_ratio), mu)
               if m.history else no_history())
    packing = Packing(particles=unit, x=x, y=y, theta=theta, phi=math.nan, energy=math.nan,
                      status=STATUSES[NON_FINITE_STATE], n_minimizations=0,
                      n_force_evaluations=0, wall_time_s=0.0, mean_overlap=math.nan,
                      box_length=box, model=m.name, mu=mu, kt_ratio=params.kt_ratio,
                      ut=history.ut if m.history else None,
                      extra={"n_force_evaluations_search": 0, "n_capped_relaxations": 0,
                             "pressure": math.nan,
                             "cpu_time_s": 0.0})
    if not all(np.all(np.isfinite(a)) for a in (x, y, theta)):
        return packing
    shapes = UnitShapes(unit.outer_radius, unit.rim_radius, unit.asperity_radius,
                        unit.n_asperities, unit.core_radius, float(np.sum(unit.area)))
    search = SearchSettings(float(params.dphi), float(params.window),
                            float(params.max_overlap), params.start == "zero",
                            int(params.max_minimizations), int(params.max_force_evaluations),
                            params.search == "secant", params.resolved_approach(m),
                            float(params.expand), int(params.capped_relaxations))
    start = time.perf_counter()
    cpu_start = time.process_time()
    result = _quench(m.id, Positions(x, y, theta), history, shapes, box, mass_r,
                     relaxation_settings(params, m), search,
                     np.zeros((0, 3)) if trace is None else trace)
    packing.wall_time_s = time.perf_counter() - start
    # unlike wall time, CPU time is not stretched by other load
    packing.extra["cpu_time_s"] = time.process_time() - cpu_start
    wrap_positions(x, y, box, 0.0)
    packing.particles = unit.scaled(math.sqrt(result.phi * box * box / shapes.area))
    status = result.status
    if status == OK and m.asperities and trapped(packing.particles, x, y, theta, box):
        status = INTERPENETRATED  # held by asperities on a core it sits inside
    packing.phi, packing.energy, packing.status = result.phi, result.energy, STATUSES[status]
    packing.n_minimizations = result.n_minimizations
    packing.n_force_evaluations = result.n_force_evaluations
    packing.mean_overlap = result.mean_overlap
    packing.extra["n_force_evaluations_search"] = result.n_force_evaluations_search
    packing.extra["n_capped_relaxations"] = result.n_capped_relaxations
    packing.extra["pressure"] = virial_pressure(m, packing.particles, x, y, theta, box,
                                                history.ut, mu, params.kt_ratio)
    return packing
