"""The paper's protocol in plain numpy against fricjam's defaults, for GA packings.

The numpy peer is written for this benchmark, independently of fricjam's kernels (it shares
only the particle shapes, ``fricjam.particles.ga_disks``, and the seeded initial state):

- energy and generalized forces vectorized over the asperity-asperity, asperity-core and
  core-asperity interactions of every pair closer than ``s_i + s_j`` (all pairs tested at
  each evaluation; of each pair, the asperities that can reach the other disk), with
  ``V = 1/(2 sigma_ij**2) (d0 - r)**2`` for ``r < d0`` (docs/model.md#ga-energy);
- damped dynamics, damping proportional to translational and angular velocities,
  ``v <- exp(-g dt) v + dt F/m`` with ``g = 0.3 / sigma_min``, ``dt = 0.2 sigma_min``, unit
  translational masses and rotational masses ``(R/s)**2 min(1, 100 mu_eff)`` on
  ``u = s theta`` (minima do not depend on masses; these are the ones fricjam's damped
  dynamics uses, so both follow the same path and ``phi_J`` compares seed by seed); a
  relaxation stops when ``V/N < Vtol`` or ``max |F| < 1e-6 sqrt(2 V/N) / sigma_mean``;
- the compressive quench from zero density: ``phi = dphi, 2 dphi, ...`` with
  ``dphi = 1e-4``; compress while ``V/N < Vtol = 1e-14``, else decompress; halve ``dphi`` at
  each change of direction; stop when ``Vtol < V/N < 1.01 Vtol`` and the mean overlap is
  below ``1e-7``.

First the numpy energy and forces are checked against fricjam's on random configurations
(the run stops if they differ). Then fricjam makes packings with its defaults
(``fricjam.protocol.quench``: FIRE, jump to first contact) and with the paper's settings
(damped dynamics from zero density), and the numpy peer makes as many as ``--budget``
seconds allow, seeds ``0, 1, ...`` for each. Printed and recorded: packings, statuses, mean
and standard deviation of ``phi_J``, median time per packing and its ratio to fricjam's
defaults, a two-sample Kolmogorov-Smirnov test against fricjam's defaults, and for seeds
made by both the median ``|phi_J - phi_J(fricjam)|``. The machine is shared: read ratios
within one run.

    python benchmarks/peers/numpy_quench.py --N 24 --budget 1800
    python benchmarks/peers/numpy_quench.py --N 48 --fricjam-packings 40 --budget 3600
"""

import _one_thread  # noqa: F401  (one thread before numerical libraries load)

import argparse
import math
import time

import numpy as np
from scipy import stats

from fricjam.geometry import candidate_pairs
from fricjam.models import MAIN_NA, ga
from fricjam.particles import ga_disks
from fricjam.protocol import QuenchParameters, initial_state, quench

from _common import REPO, record  # noqa: E402  (benchmarks/, on the path by _one_thread)

RESULTS = REPO / "benchmarks" / "results" / "peers.md"

VTOL, WINDOW, MAX_OVERLAP, DPHI, FTOL = 1e-14, 1.01, 1e-7, 1e-4, 1e-6
DAMPING, DT = 0.3, 0.2
MAX_STEPS, MAX_MINIMIZATIONS = 1_000_000, 100_000


class NumpyGA:
    """GA energy and generalized forces ``(fx, fy, fu = tau/s)`` in plain numpy, box 1.

    Each disk is a set of interaction points: its asperities (radius ``a``, lever arm
    ``R (cos, sin)(theta + 2 pi k / n)``) and its core (radius ``R``, lever arm 0). Two
    disks interact through every point pair but core-core, with contact distance the sum of
    the point radii. A point of ``i`` can only touch ``j`` if it lies within its radius plus
    ``s_j`` of ``r_j``, so only pairs of such points are formed (exact, docs/model.md#ga-energy).
    """

    def __init__(self, n_asperities):
        n = n_asperities.shape[0]
        kmax = int(n_asperities.max())
        k = np.arange(kmax + 1)
        self.is_core = np.broadcast_to(k == kmax, (n, kmax + 1))
        self.valid = (k[None, :] < n_asperities[:, None]) | self.is_core  # (N, K + 1)
        self.angle = np.where(k[None, :] < n_asperities[:, None],
                              2.0 * np.pi * k[None, :] / n_asperities[:, None], 0.0)
        self.pi, self.pj = np.triu_indices(n, 1)
        self.n = n

    def __call__(self, x, y, th, s, rim, asp, overlaps=False):
        """``(V, F)`` with ``F`` of shape ``(3, N)``; with ``overlaps`` also the mean
        ``d0 - r`` over overlapping interactions."""
        n = self.n
        dx = x[self.pj] - x[self.pi]
        dy = y[self.pj] - y[self.pi]
        dx -= np.round(dx)
        dy -= np.round(dy)
        close = dx * dx + dy * dy < (s[self.pi] + s[self.pj]) ** 2
        i, j, dx, dy = self.pi[close], self.pj[close], dx[close], dy[close]
        # points of every disk: lever arms (N, K + 1), radii, validity
        lever = np.where(self.is_core, 0.0, rim[:, None])
        lx = lever * np.cos(th[:, None] + self.angle)
        ly = lever * np.sin(th[:, None] + self.angle)
        radius = np.where(self.is_core, rim[:, None], asp[:, None])
        # points of i within reach of disk j, and of j within reach of disk i: (P, K + 1)
        reach_i = (((dx[:, None] - lx[i]) ** 2 + (dy[:, None] - ly[i]) ** 2
                    < (radius[i] + s[j][:, None]) ** 2) & self.valid[i])
        reach_j = (((dx[:, None] + lx[j]) ** 2 + (dy[:, None] + ly[j]) ** 2
                    < (radius[j] + s[i][:, None]) ** 2) & self.valid[j])
        pa, a = np.nonzero(reach_i)
        pb, b = np.nonzero(reach_j)
        # every (point of i, point of j) of the same pair: pa's entries repeated, pb's tiled
        count_b = np.bincount(pb, minlength=i.shape[0])
        first_b = np.cumsum(count_b) - count_b
        rep = count_b[pa]
        ia = np.repeat(np.arange(pa.shape[0]), rep)
        ib = first_b[pa[ia]] + np.arange(ia.shape[0]) - np.repeat(np.cumsum(rep) - rep, rep)
        p, a, b = pa[ia], a[ia], b[ib]
        keep = ~(self.is_core[0, a] & self.is_core[0, b])  # cores do not interact
        p, a, b = p[keep], a[keep], b[keep]
        ip, jp = i[p], j[p]
        ex = dx[p] + lx[jp, b] - lx[ip, a]  # from the point on i to the point on j
        ey = dy[p] + ly[jp, b] - ly[ip, a]
        d0 = radius[ip, a] + radius[jp, b]
        hit = ex * ex + ey * ey < d0 * d0
        p, a, b, ip, jp, ex, ey, d0 = (v[hit] for v in (p, a, b, ip, jp, ex, ey, d0))
        k = 1.0 / (s[ip] + s[jp]) ** 2
        r = np.hypot(ex, ey)
        gap = d0 - r
        energy = 0.5 * float(np.sum(k * gap * gap))
        mag = k * gap / r
        fjx, fjy = mag * ex, mag * ey  # on j; minus this on i
        force = np.empty((3, n))
        force[0] = np.bincount(jp, fjx, n) - np.bincount(ip, fjx, n)
        force[1] = np.bincount(jp, fjy, n) - np.bincount(ip, fjy, n)
        force[2] = (np.bincount(jp, lx[jp, b] * fjy - ly[jp, b] * fjx, n)
                    - np.bincount(ip, lx[ip, a] * fjy - ly[ip, a] * fjx, n)) / s
        if overlaps:
            return energy, force, float(gap.mean()) if gap.size else 0.0
        return energy, force


def check_against_fricjam(n, mu, n_asperities, configurations=6):
    """Largest relative energy and force differences, numpy against fricjam, on random
    configurations at phi 0.7 to 0.95 with random orientations."""
    unit = ga_disks(n, mu, n_asperities)
    model = NumpyGA(unit.n_asperities)
    buf = ga.scratch_buffer(unit.n_asperities)
    worst_e = worst_f = 0.0
    contacts = 0
    for seed in range(configurations):
        rng = np.random.default_rng(1000 + seed)
        x, y, th = initial_state(n, rng)
        p = unit.scaled(math.sqrt(rng.uniform(0.7, 0.95) / float(np.sum(unit.area))))
        pi, pj = candidate_pairs(x, y, p.outer_radius, 1.0, 0.0, 0.0)
        fx, fy, fu = np.zeros(n), np.zeros(n), np.zeros(n)
        e_ref = ga.energy_forces(x, y, th, p.outer_radius, p.rim_radius, p.asperity_radius,
                                 p.core_radius, p.n_asperities, 1.0, 0.0, pi, pj, fx, fy, fu,
                                 buf)
        energy, force = model(x, y, th, p.outer_radius, p.rim_radius, p.asperity_radius)
        ref = np.stack([fx, fy, fu])
        worst_e = max(worst_e, abs(energy - e_ref) / e_ref)
        worst_f = max(worst_f, float(np.max(np.abs(force - ref)) / np.max(np.abs(ref))))
        contacts += int(np.sum(np.abs(ref) > 0))
    return worst_e, worst_f, contacts


def numpy_relax(model, x, y, th, s, rim, asp, mass, stop_at):
    """Damped dynamics in place. Returns ``(V, outcome, steps)``, outcome 'zero',
    'converged', 'max_steps', 'non_finite' or 'time_limit' (wall clock past ``stop_at``)."""
    n = x.shape[0]
    sigma_min, sigma_mean = 2.0 * s.min(), 2.0 * s.mean()
    dt = DT * sigma_min
    decay = math.exp(-DAMPING * dt / sigma_min)
    v = np.zeros((3, n))
    energy, force = model(x, y, th, s, rim, asp)
    steps = 1
    while True:
        if not (math.isfinite(energy) and np.all(np.isfinite(force))):
            return energy, "non_finite", steps
        if energy / n < VTOL:
            return energy, "zero", steps
        if np.max(np.abs(force)) < FTOL * math.sqrt(2.0 * energy / n) / sigma_mean:
            return energy, "converged", steps
        if steps > MAX_STEPS:
            return energy, "max_steps", steps
        if steps % 1000 == 0 and time.time() > stop_at:
            return energy, "time_limit", steps
        v = decay * v + dt * force / mass
        x += dt * v[0]
        y += dt * v[1]
        th += dt * v[2] / s
        energy, force = model(x, y, th, s, rim, asp)
        steps += 1


def numpy_quench(n, mu, n_asperities, seed, stop_at=math.inf):
    """One packing by the paper's protocol: ``(phi_J, status, relaxations, steps, CPU s)``;
    status 'time_limit' when abandoned at wall-clock time ``stop_at``."""
    unit = ga_disks(n, mu, n_asperities)
    model = NumpyGA(unit.n_asperities)
    x, y, th = initial_state(n, np.random.default_rng(seed))
    area = float(np.sum(unit.area))
    mass = np.ones((3, n))
    mass[2] = (unit.rim_radius / unit.outer_radius) ** 2 * min(1.0, 100.0 * mu)
    start = time.process_time()
    k, phi, dphi, direction, halved = 1, DPHI, DPHI, 1, False
    relaxations = steps = 0
    while True:
        scale = math.sqrt(phi / area)
        s, rim, asp = (unit.outer_radius * scale, unit.rim_radius * scale,
                       unit.asperity_radius * scale)
        energy, outcome, used = numpy_relax(model, x, y, th, s, rim, asp, mass, stop_at)
        relaxations += 1
        steps += used
        if outcome in ("max_steps", "non_finite", "time_limit"):
            return phi, outcome, relaxations, steps, time.process_time() - start
        per_particle = energy / n
        if VTOL < per_particle < WINDOW * VTOL:
            if model(x, y, th, s, rim, asp, overlaps=True)[2] < MAX_OVERLAP:
                return phi, "ok", relaxations, steps, time.process_time() - start
        if per_particle < VTOL:
            if direction < 0:
                dphi *= 0.5
                direction = 1
            if halved:
                phi += dphi
            else:
                k += 1
                phi = k * DPHI
        else:
            if direction > 0:
                dphi *= 0.5
                direction = -1
                halved = True
            phi -= dphi
        if relaxations >= MAX_MINIMIZATIONS or dphi < 1e-15 * phi:
            return phi, "not_converged", relaxations, steps, time.process_time() - start


def fricjam_packings(n, mu, n_asperities, count, params):
    """``(seed, phi_J, status, CPU s, force evaluations, packing)`` of ``count`` packings."""
    out = []
    for seed in range(count):
        start = time.process_time()
        p = quench("ga", n, mu, n_asperities, np.random.default_rng(seed), params)
        out.append((seed, p.phi, p.status, time.process_time() - start,
                    p.n_force_evaluations, p))
    return out


def numpy_evaluation_cost(packing, repeats=300):
    """CPU microseconds per numpy energy-and-force evaluation at a jammed packing."""
    p = packing.particles
    model = NumpyGA(p.n_asperities)
    args = (packing.x, packing.y, packing.theta, p.outer_radius, p.rim_radius,
            p.asperity_radius)
    start = time.process_time()
    for _ in range(repeats):
        model(*args)
    return 1e6 * (time.process_time() - start) / repeats


def numpy_packings(n, mu, n_asperities, budget, hard_limit, limit):
    """Numpy packings for seeds 0, 1, ... started while ``budget`` wall seconds last; one
    still running after ``hard_limit`` seconds is abandoned (status 'time_limit')."""
    out = []
    began = time.time()
    for seed in range(limit):
        if time.time() - began > budget:
            break
        phi, status, relaxations, steps, seconds = numpy_quench(n, mu, n_asperities, seed,
                                                                began + hard_limit)
        out.append((seed, phi, status, seconds))
        print(f"numpy seed {seed}: phi_J {phi:.6f} {status} {relaxations} relaxations "
              f"{steps} steps {seconds:.1f} CPU s", flush=True)
    return out


def summary_row(n, label, runs, reference, paired_with=None):
    """A table row; KS against ``reference``, per-seed differences against ``paired_with``
    (default ``reference``)."""
    phis = np.array([r[1] for r in runs if r[2] == "ok"])
    ref_phis = np.array([r[1] for r in reference if r[2] == "ok"])
    finished = [r[3] for r in runs if r[2] != "time_limit"]
    seconds = np.median(finished) if finished else float("nan")
    ratio = seconds / np.median([r[3] for r in reference])
    statuses = {s: [r[2] for r in runs].count(s) for s in sorted({r[2] for r in runs})}
    if runs is reference or len(phis) < 2:
        ks = "-"
    else:
        test = stats.ks_2samp(phis, ref_phis)
        ks = f"D = {test.statistic:.2f}, p = {test.pvalue:.2f}"
    ref_by_seed = {r[0]: r[1] for r in (paired_with or reference) if r[2] == "ok"}
    paired = [abs(r[1] - ref_by_seed[r[0]]) for r in runs
              if r[2] == "ok" and r[0] in ref_by_seed]
    paired_text = (f"{np.median(paired):.1e} ({sum(d < 1e-6 for d in paired)}/{len(paired)} "
                   "within 1e-6)") if runs is not reference and paired else "-"
    mean = phis.mean() if len(phis) else float("nan")
    std = phis.std(ddof=1) if len(phis) > 1 else float("nan")
    return (f"| {n} | {label} | {len(runs)} | {statuses} | {mean:.4f} | {std:.4f} | "
            f"{seconds:.2f} | {ratio:.1f} | {ks} | {paired_text} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=24)
    parser.add_argument("--mu", type=float, default=0.1, help="mu_eff")
    parser.add_argument("--Na", type=int, default=MAIN_NA)
    parser.add_argument("--fricjam-packings", type=int, default=40,
                        help="packings with fricjam's defaults")
    parser.add_argument("--fricjam-damped-packings", type=int, default=10,
                        help="packings with fricjam, damped dynamics from zero density")
    parser.add_argument("--budget", type=float, default=1800.0,
                        help="wall seconds in which numpy packings may start")
    parser.add_argument("--hard-limit", type=float, default=None,
                        help="wall seconds after which a running numpy packing is abandoned "
                        "(default 1.5 budget)")
    parser.add_argument("--max-numpy-packings", type=int, default=1000)
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    args = parser.parse_args()

    worst_e, worst_f, contacts = check_against_fricjam(args.N, args.mu, args.Na)
    check = (f"numpy against fricjam GA energy and forces on 6 random configurations "
             f"(phi 0.7 to 0.95, {contacts} non-zero force components): largest relative "
             f"energy difference {worst_e:.1e}, largest force difference / max |F| "
             f"{worst_f:.1e}")
    print(check, flush=True)
    if not (worst_e < 1e-10 and worst_f < 1e-10):
        raise SystemExit("numpy GA energy or forces disagree with fricjam's; not timing")

    defaults = fricjam_packings(args.N, args.mu, args.Na, args.fricjam_packings,
                                QuenchParameters())
    print(summary_row(args.N, "fricjam defaults", defaults, defaults), flush=True)
    damped = fricjam_packings(args.N, args.mu, args.Na, args.fricjam_damped_packings,
                              QuenchParameters(minimizer="damped", start="zero"))
    numpy_us = numpy_evaluation_cost(defaults[0][5])
    # fricjam's cost per evaluation inside its quench (pair lists, dynamics and all)
    fricjam_us = 1e6 * np.median([r[3] / r[4] for r in damped or defaults])
    evals = np.median([r[4] for r in damped]) if damped else float("nan")
    cost = (f"CPU per evaluation: numpy {numpy_us:.0f} us at a jammed packing, fricjam "
            f"{fricjam_us:.2f} us per evaluation inside its quenches, ratio "
            f"{numpy_us / fricjam_us:.0f}; fricjam's damped "
            f"quench from zero density takes a median {evals:.3g} evaluations, so a numpy "
            f"packing costs about {numpy_us * 1e-6 * evals:.0f} CPU s "
            f"({numpy_us * 1e-6 * evals / np.median([r[3] for r in defaults]):.0f} times "
            "fricjam's defaults)")
    print(cost, flush=True)
    plain = numpy_packings(args.N, args.mu, args.Na, args.budget,
                           args.hard_limit or 1.5 * args.budget, args.max_numpy_packings)
    lines = [
        f"GA, N = {args.N}, Na = {args.Na}, mu_eff = {args.mu:g}, dphi = 1e-4, Vtol = 1e-14. "
        f"{check}. Times are CPU seconds of the process (the machine is shared); time "
        "ratio: median per packing over fricjam's defaults' median; packings abandoned at "
        "the time limit count in 'packings' and 'statuses' only. KS: two-sample "
        "Kolmogorov-Smirnov test of phi_J (ok packings) against fricjam's defaults. "
        "Paired: median |phi_J - phi_J(fricjam defaults)| over common seeds (for the numpy "
        "row, against fricjam damped, the same protocol). " + cost + ".", "",
        "| N | code and settings | packings | statuses | mean phi_J | std phi_J | "
        "median CPU s/packing | time ratio | KS vs fricjam defaults | paired |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, runs, paired_with in (
            ("fricjam defaults (FIRE, jump to first contact)", defaults, defaults),
            ("fricjam damped, from zero density", damped, defaults),
            ("plain numpy, damped, from zero density", plain, damped)):
        if runs:
            lines.append(summary_row(args.N, label, runs, defaults, paired_with))
    print("\n".join(lines), flush=True)
    if not args.no_record:
        record(RESULTS, f"GA quench: plain numpy protocol against fricjam, N = {args.N}\n\n"
               + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
