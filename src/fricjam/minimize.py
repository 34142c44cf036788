"""Relaxation to the nearest energy minimum: FIRE and damped dynamics.

Both integrate ``m_q dv_q/dt = F_q (- gamma_q v_q)`` on the generalized coordinates
``q = (x, y, u = s theta)`` with unit translational masses and per-particle rotational
masses ``mass_r``. Minima do not depend on the masses, so for GA they precondition: see
``rotational_masses``. For CS the path matters (history), and the masses are physical.

- ``FIRE`` (Bitzek et al., PRL 97, 170201 (2006)): semi-implicit Euler, velocity mixed
  towards the acceleration, adaptive time step, velocities zeroed when ``F . v < 0``.
- ``DAMPED``: the paper's dissipative dynamics, damping proportional to translational and
  angular velocities, ``gamma_q = damping * m_q / sigma_min``; integrated with the exact
  decay factor ``exp(-damping dt / sigma_min)`` each step.
- Projective steps of the damped dynamics (``projective`` > 0; the projective forward
  Euler of Gear and Kevrekidis, SIAM J. Sci. Comput. 24, 1091 (2003)): in a creep only slow,
  overdamped directions still move, far below the explicit step's stability limit. After
  every ``SETTLE`` ordinary steps the mean displacement per step of the window's second half
  is extrapolated over as many further steps as its change between the two halves allows
  (``_drift_steps``), inside the next step; the next window lets the fast modes settle
  again. The CS history takes the extrapolated displacement like any step, so a sliding
  contact stays at the Coulomb cap. A jump after which the energy rose halves the next
  one's limit.

Stopping rules (checked after every force evaluation):

- ``ZERO_ENERGY``: ``V/N < vtol`` (the protocol only needs to know the minimum is empty);
- ``CONVERGED``: ``max |F_q| < ftol * f0`` with the force scale
  ``f0 = sqrt(2 V / N) / sigma_mean`` of a spring carrying the mean energy per particle;
  with ``asperity_residual``, a GA rotation's residual is the torque over the rim radius,
  ``|tau| / R = |F_u| s / R`` (the force conjugate to the asperities' arc length ``R theta``)
  instead of ``|F_u| = |tau| / s``;
- ``MAX_STEPS`` or ``NON_FINITE`` otherwise (``NON_FINITE`` at once for non-finite input
  coordinates).

CS history advances with the displacement of every step.

The kernels take small records: ``Positions`` (the coordinates they move), ``System``
(``Shapes``, the particle sizes, with the box and its Lees-Edwards offset), ``History`` (the
CS tangential history and its law), ``RelaxSettings``, ``Neighbours`` (the lists a
relaxation reuses, with the state they were built at) and ``Work`` (forces, velocities, the
last step); every relaxation returns a ``RelaxResult``. ``relax_state`` is the
plain-Python entry for callers outside the quench loop.
"""

import math
from typing import NamedTuple

import numpy as np

from ._numeric import jit, jit_inline
from .geometry import candidate_pairs, pair_images, wrap_positions
from .models import CS, FRICTIONLESS, GA, cs, disks, ga, get_model

FIRE, DAMPED = 0, 1
METHODS = {"fire": FIRE, "damped": DAMPED}

# Kernel dispatch numbers (``Model.id``): module globals, so numba compiles them in as
# constants, as it would literals.
FRICTIONLESS_ID, GA_ID, CS_ID = FRICTIONLESS.id, GA.id, CS.id

# FIRE parameters (Bitzek et al. 2006, their recommended values):
FIRE_N_MIN = 5  # steps with F . v > 0 before the time step may grow
FIRE_F_INC = 1.1  # time step growth factor, up to dt_max
FIRE_F_DEC = 0.5  # time step shrink factor when F . v < 0
FIRE_ALPHA_START = 0.1  # initial (and reset) velocity mixing alpha
FIRE_F_ALPHA = 0.99  # alpha decay factor while the time step grows
# A reset at the largest time step means that step destabilises the stiffest mode (an
# asperity wedged in a deep groove); after ``RelaxSettings.fire_max_resets`` of them the
# largest step shrinks by this factor for the rest of the relaxation.
FIRE_F_MAX = 0.8

ZERO_ENERGY, CONVERGED, MAX_STEPS, NON_FINITE = 0, 1, 2, 3
RUNNING = -1  # no stopping rule met yet (``_stop``)


class Shapes(NamedTuple):
    """Particle sizes as the kernels read them, arrays of shape ``(N,)``: outer radii
    ``s``, rim radii ``R``, asperity radii ``a``, asperity counts (int64; zeros for smooth
    disks) and core radii (``particles.Particles.core_radius``; 0: no core)."""

    outer_radius: np.ndarray
    rim_radius: np.ndarray
    asperity_radius: np.ndarray
    n_asperities: np.ndarray
    core_radius: np.ndarray


class RelaxSettings(NamedTuple):
    """The settings of one relaxation, as the kernels read them (``protocol.
    relaxation_settings`` builds them from a ``QuenchParameters``): the ``method``
    (``FIRE`` or ``DAMPED``); the stopping rules
    ``vtol``, ``ftol`` and ``max_steps``; FIRE's ``dt_max`` and ``dt_start`` and the damped
    dynamics' ``damping`` and ``dt_damped`` (time steps in units of ``sigma_min``); the pair
    list ``skin`` (units of the smallest outer radius);
    ``asperity_skin`` > 0 makes GA use the asperity-level neighbour list with that skin (in
    units of ``_asperity_skin_unit``, capped at the pair skin), 0 searches asperity windows
    at every evaluation; ``near_skin`` > 0 (same units, at most ``asperity_skin``) makes GA
    evaluate only the listed interactions within that skin, filtered again from the list
    as often as that skin requires, 0 evaluates the whole list; ``projective`` > 0, the
    longest projective step of the damped dynamics, in steps, and ``drift_budget``, the
    largest relative change of the drift over one (``_drift_steps``); ``fire_max_resets``
    > 0, the FIRE velocity resets at the largest time step after which that step shrinks
    by ``FIRE_F_MAX`` (0: never);
    ``asperity_residual``: the stopping rule judges GA rotations by ``|tau| / R`` (module
    docstring), else by ``|F_u| = |tau| / s``."""

    method: int
    vtol: float
    ftol: float
    max_steps: int
    dt_max: float
    dt_start: float
    damping: float
    dt_damped: float
    skin: float
    asperity_skin: float
    near_skin: float
    projective: float
    drift_budget: float
    fire_max_resets: int
    asperity_residual: bool


class Neighbours(NamedTuple):
    """Neighbour lists a relaxation reuses (``empty_neighbours``): candidate pairs ``pi <
    pj`` (``geometry.candidate_pairs``), their periodic ``images`` at the present positions
    (``geometry.pair_images``, shape ``(P, 2)``) and, for GA with ``asperity_skin`` > 0,
    the asperity-level list it evaluates, ``first``, ``ends``, ``point_first``,
    ``asperity``, ``direction`` (``models.ga.interaction_list``: each pair's interactions
    by their two points, rows of a table of the listed points) with ``points`` (shape
    ``(Q, 3)``), which every listed evaluation overwrites with the points' lever arms and
    radii (``models.ga.energy_forces_listed``); the ``reference`` the pairs and the
    ``wide`` list (the same six arrays, skin ``asperity_skin``) were built at: positions
    ``(x, y, theta)`` and outer radii ``s`` (``empty_reference``), which a rebuild
    overwrites; and the ``near_reference`` the evaluated list was filtered from the wide
    one at (``near_skin``; with ``near_skin`` 0 it is the wide list)."""

    pi: np.ndarray
    pj: np.ndarray
    images: np.ndarray
    first: np.ndarray
    ends: np.ndarray
    point_first: np.ndarray
    asperity: np.ndarray
    direction: np.ndarray
    points: np.ndarray
    reference: tuple
    wide: tuple
    near_reference: tuple


class Work(NamedTuple):
    """Per-particle arrays of a force evaluation and a step, shape ``(N,)``: generalized
    forces ``f*``, velocities ``v*`` and the last step's displacement ``dd*`` (which the CS
    history advances by); ``work_arrays`` makes them."""

    fx: np.ndarray
    fy: np.ndarray
    fu: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vu: np.ndarray
    ddx: np.ndarray
    ddy: np.ndarray
    ddu: np.ndarray


class Positions(NamedTuple):
    """The coordinates a relaxation moves, in place: centres ``x``, ``y`` and orientations
    ``theta``, arrays of shape ``(N,)``."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray


class System(NamedTuple):
    """What the particles are and where they live: their ``Shapes``, the periodic box
    length and the Lees-Edwards ``offset``."""

    shapes: Shapes
    box: float
    offset: float


class History(NamedTuple):
    """The CS tangential history ``ut`` (shape ``(N, N)``, read at ``[i, j]`` with
    ``i < j``; advanced in place) and its law, ``kt_ratio = k_t / k_n`` and the Coulomb
    ``mu``. The other models read none of it (``no_history``)."""

    ut: np.ndarray
    kt_ratio: float
    mu: float


class RelaxResult(NamedTuple):
    """What a relaxation ends with: the energy, the stopping rule met (``outcome``), the
    force evaluations and the neighbour lists for the next relaxation."""

    energy: float
    outcome: int
    evaluations: int
    neighbours: Neighbours


# Projective steps of the damped dynamics (``projective`` > 0): the window of ordinary
# steps between jumps and the longest jump of one particle in units of sigma_min
# (``_drift_steps``).
SETTLE = 128
JUMP_LENGTH = 1e-3


@jit
def work_arrays(n):
    """A ``Work`` record of zeros for ``n`` particles."""
    return Work(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
                np.zeros(n), np.zeros(n), np.zeros(n))


def no_history() -> History:
    """The ``History`` of a model without one."""
    return History(np.zeros((1, 1)), 0.0, 0.0)


@jit_inline
def evaluate(model, positions, system, pairs, history, work, update, buf):
    """Energy of the model ``Model.id`` ``model`` (``GA_ID``, ``FRICTIONLESS_ID`` or
    ``CS_ID``) at ``positions`` (``Positions``) in ``system`` (``System``) over the
    candidate pairs ``pairs = (pi, pj, images)`` of a ``Neighbours`` (GA searches the
    asperity windows of each pair), its generalized forces written to ``work.f*``; CS reads
    ``history`` and, when ``update``, advances it by the step ``work.dd*``; ``buf``:
    ``models.ga.scratch_buffer``."""
    x, y, th = positions
    (s, rim, asp, nasp, core), box, offset = system
    pi, pj, images = pairs
    if model == GA_ID:
        return ga.energy_forces(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj,
                                work.fx, work.fy, work.fu, buf)
    if model == FRICTIONLESS_ID:
        return disks.energy_forces(x, y, s, box, offset, pi, pj, images, work.fx, work.fy,
                                   work.fu)
    return cs.energy_forces(x, y, s, box, offset, pi, pj, images, history.ut,
                            history.kt_ratio, history.mu, work.fx, work.fy, work.fu, work.ddx,
                            work.ddy, work.ddu, update)


@jit
def _asperity_skin_unit(rim, asp):
    """Length unit of the asperity skin: ``R max(1, a/R)**0.4`` of the smallest disk.

    A wider skin lists more interactions, a narrower one rebuilds more often: points move by
    up to ``R dtheta`` under rotation, and for ``a >> R`` (small ``mu_eff``) the interactions
    within a skin grow slowly with it. This unit, times ``asperity_skin = 0.05``, was the
    fastest at every ``mu_eff`` from 1e-3 to 10 (benchmarks/pack_speed.py); results do not
    depend on it.
    """
    r = np.min(rim)
    return r * max(1.0, np.min(asp) / r) ** 0.4


@jit
def empty_reference(n):
    """Positions ``(x, y, theta)`` and outer radii ``s`` that lists were built at, for
    lists not built yet: sizes ``-inf`` force the first rebuild."""
    return np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, -np.inf)


@jit
def empty_neighbours(n):
    """Empty ``Neighbours`` of ``n`` particles, which the first relaxation rebuilds."""
    return _unlisted(np.empty(0, np.int64), np.empty(0, np.int64), np.empty((0, 2)), n,
                     empty_reference(n), empty_reference(n))


@jit
def _unlisted(pi, pj, images, n, reference, near_reference):
    """``Neighbours`` of the pairs ``pi, pj`` in their ``images`` with empty
    asperity-level lists for ``n`` particles, built at ``reference``."""
    listed = (np.zeros(1, np.int64), np.empty((0, 2), np.int64), np.zeros(n + 1, np.int64),
              np.empty(0, np.int64), np.empty((0, 2)), np.empty((0, 3)))
    return Neighbours(pi, pj, images, listed[0], listed[1], listed[2], listed[3], listed[4],
                      listed[5], reference, listed, near_reference)


@jit
def _pairs_at(x, y, s, box, offset, skin, reference, near_reference):
    """``Neighbours`` with the candidate pairs (``geometry.candidate_pairs``) and their
    images at these positions, without an asperity-level list, built at ``reference``."""
    pi, pj = candidate_pairs(x, y, s, box, offset, skin)
    return _unlisted(pi, pj, pair_images(x, y, box, offset, pi, pj), x.shape[0], reference,
                     near_reference)


@jit
def pair_neighbours(x, y, s, box, offset, skin):
    """``_pairs_at`` these positions, with references that make a relaxation rebuild
    them."""
    return _pairs_at(x, y, s, box, offset, skin, empty_reference(x.shape[0]),
                     empty_reference(x.shape[0]))


@jit_inline
def _take_reference(x, y, th, s, reference):
    """Overwrite the arrays ``reference`` with the present state."""
    xref, yref, thref, sref = reference
    xref[:] = x
    yref[:] = y
    thref[:] = th
    sref[:] = s


@jit
def _rebuild(positions, system, skin, asperity_skin, near_skin, buf, reference,
             near_reference):
    """``Neighbours`` with the pairs and the wide asperity-level list (``asperity_skin``)
    at the current state, which becomes their ``reference`` (the arrays ``reference``,
    overwritten), and the list to evaluate filtered from it (``_refine``)."""
    x, y, th = positions
    (s, rim, asp, nasp, core), box, offset = system
    _take_reference(x, y, th, s, reference)
    pi, pj = candidate_pairs(x, y, s, box, offset, skin)
    first, ends, point_first, asperity, direction = ga.interaction_list(
        x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, asperity_skin, buf,
        near_skin > 0.0)
    wide = (first, ends, point_first, asperity, direction,
            np.empty((asperity.shape[0], 3)))
    return _refine(positions, system, pi, pj, pair_images(x, y, box, offset, pi, pj), wide,
                   near_skin, reference, near_reference)


@jit
def _with_pairs(neighbours, pairs):
    """``neighbours`` with the candidate pairs ``pairs = (pi, pj, images)``."""
    return Neighbours(pairs[0], pairs[1], pairs[2], neighbours.first, neighbours.ends,
                      neighbours.point_first, neighbours.asperity, neighbours.direction,
                      neighbours.points, neighbours.reference, neighbours.wide,
                      neighbours.near_reference)


@jit
def _refine(positions, system, pi, pj, images, wide, near_skin, reference, near_reference):
    """``Neighbours`` of the pairs ``pi, pj`` in their ``images`` that evaluate the
    interactions of the ``wide`` list closer than ``d0 + near_skin`` at the current state
    (``models.ga.near_interactions``), which becomes their ``near_reference`` (overwritten);
    with ``near_skin`` 0, the wide list itself."""
    x, y, th = positions
    (s, rim, asp, _, core), box, offset = system
    _take_reference(x, y, th, s, near_reference)
    first, ends, point_first, asperity, direction, points = wide
    if near_skin > 0.0:
        first, ends, point_first, asperity, direction = ga.near_interactions(
            x, y, th, rim, asp, core, box, offset, pi, pj, images, wide[0], wide[1],
            wide[2], wide[3], wide[4], wide[5], near_skin)
        points = np.empty((asperity.shape[0], 3))
    return Neighbours(pi, pj, images, first, ends, point_first, asperity, direction, points,
                      reference, wide, near_reference)


@jit
def _rebuild_pairs(model, positions, system, skin, ut, reference, near_reference):
    """``pair_neighbours`` of the present state, which becomes their ``reference`` (the
    arrays ``reference``, overwritten); CS history of pairs that left the list is cleared
    (``cs.forget_unlisted``)."""
    x, y, th = positions
    s, box, offset = system.shapes.outer_radius, system.box, system.offset
    _take_reference(x, y, th, s, reference)
    neighbours = _pairs_at(x, y, s, box, offset, skin, reference, near_reference)
    if model == CS_ID:
        cs.forget_unlisted(ut, neighbours.pi, neighbours.pj)
    return neighbours


@jit_inline
def _displacement(x, y, th, rim, ref):
    """The largest displacement of a centre and the largest arc ``R |dtheta|`` of a rim
    since the state ``ref``."""
    xref, yref, thref, _ = ref
    moved2 = 0.0
    arc = 0.0
    for i in range(x.shape[0]):
        dx = x[i] - xref[i]
        dy = y[i] - yref[i]
        moved2 = max(moved2, dx * dx + dy * dy)
        arc = max(arc, rim[i] * abs(th[i] - thref[i]))
    return math.sqrt(moved2), arc


@jit
def _stale(x, y, th, rim, growth, skin, asperity_skin, ref):
    """Whether lists built at ``ref`` may miss an interaction, given the largest growth
    of an outer radius since then: the pair list once twice the largest displacement plus
    twice the growth exceeds ``skin``; an asperity list once twice the largest point
    displacement (bounded by ``|dr| + R |dtheta|``) plus twice the growth exceeds
    ``asperity_skin`` (growth moves a point by ``dR`` and widens ``d0`` by ``da`` on each
    side, and ``dR + da = ds``). Displacements are raw differences: a particle wrapped
    across the box since the build counts as moved by about ``L`` and forces a rebuild."""
    moved, arc = _displacement(x, y, th, rim, ref)
    if 2.0 * (moved + growth) > skin:
        return True
    return 2.0 * (moved + arc + growth) > asperity_skin


@jit_inline
def _evaluated_skin(near_skin, asperity_skin):
    """The skin of the asperity-level list a relaxation evaluates: ``near_skin``, or the
    whole list's ``asperity_skin`` when ``near_skin`` is 0."""
    return near_skin if near_skin > 0.0 else asperity_skin


@jit
def _points_stale(x, y, th, rim, growth, near_skin, ref):
    """Whether an asperity-level list filtered at ``ref`` with ``near_skin`` may miss an
    interaction (the asperity part of ``_stale``)."""
    moved, arc = _displacement(x, y, th, rim, ref)
    return 2.0 * (moved + arc + growth) > near_skin


@jit
def _refresh(positions, system, skin, asperity_skin, near_skin, growth, buf, neighbours):
    """The lists once the evaluated one may miss an interaction (``_points_stale``): filtered
    again from the wide list while that still holds every interaction within the near skin
    (``_stale`` with the difference of the skins), else rebuilt; ``near_skin`` 0 evaluates
    the wide list (rebuilt each time). Returns ``(neighbours, rebuilt)``."""
    x, y, th = positions
    rim = system.shapes.rim_radius
    near = _evaluated_skin(near_skin, asperity_skin)
    if _stale(x, y, th, rim, growth, skin, asperity_skin - near, neighbours.reference):
        return _rebuild(positions, system, skin, asperity_skin, near_skin, buf,
                        neighbours.reference, neighbours.near_reference), True
    return _refine(positions, system, neighbours.pi, neighbours.pj, neighbours.images,
                   neighbours.wide, near_skin, neighbours.reference,
                   neighbours.near_reference), False


@jit_inline
def _advance(i, dt, work, x, y, th, s, xref, yref):
    """Move particle ``i`` by ``dt`` times its velocity (the step is kept in ``work.dd*``
    for the CS history); returns its squared displacement since the pair list was built."""
    work.ddx[i] = dt * work.vx[i]
    work.ddy[i] = dt * work.vy[i]
    work.ddu[i] = dt * work.vu[i]
    x[i] += work.ddx[i]
    y[i] += work.ddy[i]
    th[i] += work.ddu[i] / s[i]
    ex = x[i] - xref[i]
    ey = y[i] - yref[i]
    return ex * ex + ey * ey


@jit
def _drift_jump(i, steps, window, work, x, y, th, s, xref, yref):
    """Move particle ``i`` on by ``steps`` times its mean step of the second half window
    ``d2* / (SETTLE / 2)``, adding to the step in ``work.dd*``; clears both half windows;
    returns its squared displacement since the pair list was built."""
    d1x, d1y, d1u, d2x, d2y, d2u = window
    f = steps / (SETTLE // 2)
    ex = f * d2x[i]
    ey = f * d2y[i]
    eu = f * d2u[i]
    work.ddx[i] += ex
    work.ddy[i] += ey
    work.ddu[i] += eu
    x[i] += ex
    y[i] += ey
    th[i] += eu / s[i]
    d1x[i] = d1y[i] = d1u[i] = d2x[i] = d2y[i] = d2u[i] = 0.0
    ex = x[i] - xref[i]
    ey = y[i] - yref[i]
    return ex * ex + ey * ey


@jit
def _drift_steps(window, sigma_min, most, budget):
    """Steps to extrapolate along the mean drift of the second half window ``d2*`` (the
    displacements summed over ``SETTLE / 2`` steps; ``d1*`` the first half; ``window =
    (d1x, d1y, d1u, d2x, d2y, d2u)``): at most ``most``, few enough that the drift changes
    by at most ``budget`` of itself at its rate between the halves, and no particle moves
    more than ``JUMP_LENGTH * sigma_min``."""
    d1x, d1y, d1u, d2x, d2y, d2u = window
    w2 = 0.0
    change2 = 0.0
    wmax = 0.0
    for i in range(d2x.shape[0]):
        w2 += d2x[i] * d2x[i] + d2y[i] * d2y[i] + d2u[i] * d2u[i]
        change2 += (d2x[i] - d1x[i]) ** 2 + (d2y[i] - d1y[i]) ** 2 + (d2u[i] - d1u[i]) ** 2
        wmax = max(wmax, abs(d2x[i]), abs(d2y[i]), abs(d2u[i]))
    if not w2 > 0.0:
        return 0.0
    half = SETTLE // 2
    rate = math.sqrt(change2 / w2) / half  # relative change of the drift per step
    steps = most
    if rate > 0.0:
        steps = min(steps, budget / rate)
    return min(steps, JUMP_LENGTH * sigma_min * half / wmax)


@jit_inline
def _rotation_scale(model, s, rim, asperity_residual):
    """``s / R`` per particle for GA with ``asperity_residual`` (``|F_u| s / R = |tau| / R``),
    else ones."""
    scale = np.ones(s.shape[0])
    if asperity_residual and model == GA_ID:
        for i in range(s.shape[0]):
            scale[i] = s[i] / rim[i]
    return scale


@jit_inline
def _stop(energy, work, rotation_scale, vtol, ftol, sigma_mean, evaluations, max_steps):
    """The stopping rule met (module docstring), or ``RUNNING``; ``rotation_scale`` ``(N,)``
    multiplies each rotational force before it is judged (``_rotation_scale``)."""
    n = work.fx.shape[0]
    if not math.isfinite(energy):
        return NON_FINITE
    if energy / n < vtol:
        return ZERO_ENERGY
    fmax = 0.0
    for i in range(n):
        fmax = max(fmax, abs(work.fx[i]), abs(work.fy[i]),
                   abs(work.fu[i]) * rotation_scale[i])
    if not math.isfinite(fmax):  # (max() passes a NaN over: it shows in the next energy)
        return NON_FINITE
    if fmax < ftol * math.sqrt(2.0 * energy / n) / sigma_mean:
        return CONVERGED
    if evaluations > max_steps:
        return MAX_STEPS
    return RUNNING


@jit_inline
def _fire_step(work, x, y, th, s, mass_r, rotates, dt, dt_max, alpha, n_positive,
               xref, yref):
    """One FIRE step (module docstring): time step and mixing adapted to the power
    ``F . v``, velocities, positions. Returns ``(dt, alpha, n_positive, moved2, reset)``:
    ``moved2`` the largest squared displacement since the pair list was built, ``reset``
    whether the velocities were zeroed (``F . v < 0``)."""
    fx, fy, fu, vx, vy, vu = work.fx, work.fy, work.fu, work.vx, work.vy, work.vu
    n = fx.shape[0]
    power = 0.0
    for i in range(n):
        power += fx[i] * vx[i] + fy[i] * vy[i] + fu[i] * vu[i]
    if power > 0.0:
        n_positive += 1
        if n_positive > FIRE_N_MIN:
            dt = min(FIRE_F_INC * dt, dt_max)
            alpha *= FIRE_F_ALPHA
    reset = power < 0.0
    if reset:  # (zero only at rest, at the start: nothing to undo)
        n_positive = 0
        dt *= FIRE_F_DEC
        alpha = FIRE_ALPHA_START
        vx[:] = 0.0
        vy[:] = 0.0
        vu[:] = 0.0
    vnorm = 0.0
    anorm = 0.0
    for i in range(n):
        vx[i] += dt * fx[i]
        vy[i] += dt * fy[i]
        vnorm += vx[i] * vx[i] + vy[i] * vy[i]
        anorm += fx[i] * fx[i] + fy[i] * fy[i]
        if rotates:
            vu[i] += dt * fu[i] / mass_r[i]
            vnorm += vu[i] * vu[i]
            anorm += fu[i] * fu[i] / (mass_r[i] * mass_r[i])
    if anorm > 0.0:
        mix = alpha * math.sqrt(vnorm / anorm)
        for i in range(n):
            vx[i] = (1.0 - alpha) * vx[i] + mix * fx[i]
            vy[i] = (1.0 - alpha) * vy[i] + mix * fy[i]
            if rotates:
                vu[i] = (1.0 - alpha) * vu[i] + mix * fu[i] / mass_r[i]
    moved2 = 0.0
    for i in range(n):
        moved2 = max(moved2, _advance(i, dt, work, x, y, th, s, xref, yref))
    return dt, alpha, n_positive, moved2, reset


@jit
def _projective_jump(window, work, x, y, th, s, sigma_min, most, budget, xref, yref):
    """The jump that ends a projective window: ``_drift_steps`` steps (at most ``most``,
    within the drift ``budget``; none when fewer than one) along the mean drift,
    ``_drift_jump``, which clears the window. Returns ``(steps, moved2)``, the largest
    squared displacement since the pair list was built."""
    steps = _drift_steps(window, sigma_min, most, budget)
    if steps < 1.0:
        steps = 0.0
    moved2 = 0.0
    for i in range(x.shape[0]):
        moved2 = max(moved2, _drift_jump(i, steps, window, work, x, y, th, s, xref, yref))
    return steps, moved2


@jit
def _finite(x, y, th):
    """Whether every coordinate is finite."""
    for i in range(x.shape[0]):
        if not (math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(th[i])):
            return False
    return True


@jit_inline
def _growth(s, reference):
    """The largest growth of an outer radius since the state ``reference``."""
    growth = 0.0
    for i in range(s.shape[0]):
        growth = max(growth, s[i] - reference[3][i])
    return growth


@jit
def _lists_at_start(model, listed, positions, system, ut, skin, asperity_skin, near_skin,
                    neighbours, buf):
    """The lists a relaxation starts from, with the largest growth of an outer radius since
    the pairs and since the evaluated asperity-level list were built: the same pairs in
    their images at the present (wrapped) positions, the asperity-level lists refreshed
    when the evaluated one may miss an interaction (``_refresh``); the pair list of the
    other models rebuilt once twice the growth exceeds the skin."""
    x, y, th = positions
    s, rim = system.shapes.outer_radius, system.shapes.rim_radius
    reference = neighbours.reference
    near_reference = neighbours.near_reference
    growth = _growth(s, reference)
    if not listed and 2.0 * growth > skin:
        return _rebuild_pairs(model, positions, system, skin, ut, reference,
                              near_reference), 0.0, 0.0
    pi, pj = neighbours.pi, neighbours.pj
    images = pair_images(x, y, system.box, system.offset, pi, pj)
    neighbours = _with_pairs(neighbours, (pi, pj, images))
    near_growth = _growth(s, near_reference)
    near = _evaluated_skin(near_skin, asperity_skin)
    if listed and _points_stale(x, y, th, rim, near_growth, near, near_reference):
        neighbours, rebuilt = _refresh(positions, system, skin, asperity_skin, near_skin,
                                       growth, buf, neighbours)
        return neighbours, 0.0 if rebuilt else growth, 0.0
    return neighbours, growth, near_growth


@jit
def relax_with_pairs(model, positions, system, history, mass_r, settings, neighbours, buf):
    """Relax ``positions`` (``Positions``, in place) of the model ``Model.id`` ``model``
    in ``system`` (``System``) by ``settings.method``, reusing ``neighbours`` (see
    ``empty_neighbours``), with the rotational masses ``mass_r`` (shape ``(N,)``) and GA's
    ``buf`` (``models.ga.scratch_buffer``); CS advances ``history``. Returns a
    ``RelaxResult``.

    Each step: the stopping rules (``_stop``); a FIRE step (``_fire_step``) or a damped one,
    with the projective steps (the window's sums, a jump every ``SETTLE`` steps:
    ``_projective_jump``); the lists refreshed when they may miss an interaction (GA with
    ``asperity_skin`` > 0: ``_refresh`` once ``_points_stale`` says so of the evaluated
    asperity-level list; else the pair list once twice the largest displacement plus twice
    the largest radius growth exceeds the skin); the forces evaluated. The damped step, the
    window's sums, the refresh and the evaluation stay written out in this loop, over 80
    lines: as inlined helpers their records' arrays cost reference counting at every step,
    1.1 to 1.3 times the step at N 24 to 48 (``benchmarks/relax_step.py``).
    """
    x, y, th = positions
    s, rim, asp, _, core = system.shapes
    box, offset = system.box, system.offset
    n = x.shape[0]
    skin = settings.skin * np.min(s)  # in units of the smallest outer radius
    sigma_min = 2.0 * np.min(s)
    sigma_mean = 2.0 * np.mean(s)
    rotates = model != FRICTIONLESS_ID
    rotation_scale = _rotation_scale(model, s, rim, settings.asperity_residual)
    work = work_arrays(n)
    fx, fy, fu, vx, vy, vu, ddx, ddy, ddu = work
    ut = history.ut
    listed = model == GA_ID and settings.asperity_skin > 0.0
    asperity_skin = min(settings.asperity_skin * _asperity_skin_unit(rim, asp), skin)
    near_skin = min(settings.near_skin * _asperity_skin_unit(rim, asp), asperity_skin)
    near = _evaluated_skin(near_skin, asperity_skin)
    # a non-finite coordinate would never enter a pair and pass for an empty state
    if not _finite(x, y, th):
        return RelaxResult(math.nan, NON_FINITE, 0, neighbours)
    # Wrapping only here, at a fixed point of the protocol, keeps rounding independent of
    # when the pair list happens to be rebuilt.
    wrap_positions(x, y, box, offset)
    neighbours, growth, near_growth = _lists_at_start(model, listed, positions, system, ut,
                                                      skin, asperity_skin, near_skin,
                                                      neighbours, buf)
    reference = neighbours.reference
    xref, yref = reference[0], reference[1]
    fire = settings.method == FIRE
    dt_max = settings.dt_max * sigma_min
    dt = (settings.dt_start if fire else settings.dt_damped) * sigma_min
    decay = math.exp(-settings.damping * dt / sigma_min)
    alpha = FIRE_ALPHA_START
    n_positive = resets_at_max = since_jump = 0
    projective = 0.0 if fire else settings.projective
    jump_scale = 1.0
    energy_before_jump = math.inf
    # displacements summed over the two halves of a projective window
    window = (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))
    d1x, d1y, d1u, d2x, d2y, d2u = window
    evaluations = 0
    # Steps run in an inner loop that never reassigns a whole record (the other models' pair
    # rebuilds reassign the pairs alone); the outer loop refreshes GA's asperity-level lists.
    # A record reassigned in the loop of steps costs reference counting of all its arrays
    # at every step, about 0.1 us at N 48, a tenth of a frictionless step.
    pairs = (neighbours.pi, neighbours.pj, neighbours.images)
    while True:
        while True:  # evaluate (the first evaluation reads the CS history, every later one
            # advances it), stop, step, refresh the lists
            if listed:
                energy = ga.energy_forces_listed(
                    x, y, th, s, rim, asp, core, box, offset, neighbours.pi, neighbours.pj,
                    neighbours.images, neighbours.first, neighbours.ends,
                    neighbours.point_first, neighbours.asperity, neighbours.direction, fx, fy,
                    fu, neighbours.points)
            else:
                energy = evaluate(model, positions, system, pairs, history, work,
                                  evaluations > 0, buf)
            evaluations += 1
            outcome = _stop(energy, work, rotation_scale, settings.vtol, settings.ftol,
                            sigma_mean, evaluations, settings.max_steps)
            if outcome != RUNNING:
                return RelaxResult(energy, outcome, evaluations,
                                   _with_pairs(neighbours, pairs))
            if fire:
                at_max = dt >= dt_max
                dt, alpha, n_positive, moved2, reset = _fire_step(work, x, y, th, s, mass_r,
                                                                  rotates, dt, dt_max, alpha,
                                                                  n_positive, xref, yref)
                if reset and at_max and settings.fire_max_resets > 0:
                    resets_at_max += 1
                    if resets_at_max == settings.fire_max_resets:
                        resets_at_max = 0
                        dt_max *= FIRE_F_MAX
            else:  # damped: one pass, a particle's velocities and position depend on it
                # alone
                moved2 = 0.0
                for i in range(n):
                    vx[i] = decay * vx[i] + dt * fx[i]
                    vy[i] = decay * vy[i] + dt * fy[i]
                    if rotates:
                        vu[i] = decay * vu[i] + dt * fu[i] / mass_r[i]
                    moved2 = max(moved2, _advance(i, dt, work, x, y, th, s, xref, yref))
                if projective > 0.0:
                    if energy_before_jump < math.inf:  # judge the previous jump: halve
                        if energy > energy_before_jump:  # the next one when it raised the energy
                            jump_scale *= 0.5
                        else:
                            jump_scale = min(1.0, 2.0 * jump_scale)
                        energy_before_jump = math.inf
                    since_jump += 1
                    if since_jump <= SETTLE // 2:
                        d1x += ddx
                        d1y += ddy
                        d1u += ddu
                    else:
                        d2x += ddx
                        d2y += ddy
                        d2u += ddu
                    if since_jump == SETTLE:
                        since_jump = 0
                        steps, jumped2 = _projective_jump(window, work, x, y, th, s, sigma_min,
                                                          projective * jump_scale,
                                                          settings.drift_budget, xref, yref)
                        moved2 = max(moved2, jumped2)
                        if steps >= 1.0:
                            energy_before_jump = energy
            if listed:  # refresh the lists
                if _points_stale(x, y, th, rim, near_growth, near, neighbours.near_reference):
                    break
            elif 2.0 * (math.sqrt(moved2) + growth) > skin:
                fresh = _rebuild_pairs(model, positions, system, skin, ut, reference,
                                       neighbours.near_reference)
                pairs = (fresh.pi, fresh.pj, fresh.images)
                growth = 0.0
        neighbours, rebuilt = _refresh(positions, system, skin, asperity_skin, near_skin,
                                       growth, buf, neighbours)
        pairs = (neighbours.pi, neighbours.pj, neighbours.images)
        near_growth = 0.0
        if rebuilt:
            growth = 0.0


def default_method(model) -> int:
    """``DAMPED`` for a model with history, whose path matters (CS), else ``FIRE``.
    ``model``: a name or a ``models.Model``."""
    return DAMPED if get_model(model).history else FIRE


def kernel_shapes_of(shapes) -> Shapes:
    """The ``Shapes`` of anything with its fields (a ``particles.Particles``, an
    ``io.PackingState``) as float64 and int64 arrays."""
    return Shapes(np.asarray(shapes.outer_radius, dtype=np.float64),
                  np.asarray(shapes.rim_radius, dtype=np.float64),
                  np.asarray(shapes.asperity_radius, dtype=np.float64),
                  np.ascontiguousarray(shapes.n_asperities, dtype=np.int64),
                  np.asarray(shapes.core_radius, dtype=np.float64))


def relax_state(model, shapes, x, y, theta, settings: RelaxSettings, rotational_mass,
                box: float = 1.0, offset: float = 0.0,
                history: History | None = None) -> RelaxResult:
    """Relax one state in place (``x``, ``y``, ``theta``: float64 arrays of shape ``(N,)``)
    by ``settings.method`` and return its ``RelaxResult``; for callers outside the quench
    loop.

    ``model``: a name or a ``models.Model``; ``shapes``: a ``Shapes`` or anything with its
    fields (a ``particles.Particles``, an ``io.PackingState``); ``rotational_mass``: shape
    ``(N,)`` (``rotational_masses``); translational masses are 1; ``offset``: Lees-Edwards
    shift; ``history``: the CS ``History`` (its ``ut`` advanced in place), none for the
    other models.
    """
    m = get_model(model)
    kernel_shapes = kernel_shapes_of(shapes)
    return relax_with_pairs(m.id, Positions(x, y, theta),
                            System(kernel_shapes, float(box), float(offset)),
                            no_history() if history is None else history,
                            np.asarray(rotational_mass, dtype=np.float64), settings,
                            empty_neighbours(len(x)),
                            ga.scratch_buffer(kernel_shapes.n_asperities))


def rotational_masses(particles, model, mu: float) -> np.ndarray:
    """Rotational masses (in ``u = s theta`` units) used by the relaxation.

    - GA: ``(R/s)**2 * min(1, 100 mu_eff)``. Rotating a disk by ``du`` moves its asperities
      by ``(R/s) du``, so the rotational stiffness carries ``(R/s)**2``; dividing it out
      makes the coordinate the asperity arc length. Contact normals tilted by about
      ``mu_eff`` lower it further, but prestress terms (``f_n R / s**2``) do not shrink with
      ``mu_eff``, so the extra factor is milder than ``mu_eff**2``; ``min(1, 100 mu_eff)`` was
      the fastest stable choice in measurements at ``mu_eff = 1e-3`` (benchmarks/). Minima
      do not depend on masses.
    - CS: a uniform disk, ``I / s**2 = 1/2`` (the history depends on the path).
    - frictionless: unused.

    ``model``: a name or a ``models.Model``.
    """
    if get_model(model).asperities:
        ratio = particles.rim_radius / particles.outer_radius
        return ratio**2 * min(1.0, 100.0 * mu)
    return np.full(particles.n, 0.5)
