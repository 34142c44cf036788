"""Look inside a CS relaxation that hits the step cap: energy, max |F|, kinetic energy and
sliding contacts against the step.

Quenches CS packings ``default_rng(seed)`` for the given seeds until one ends
``not_converged``, replays the quench up to the relaxation that hit
the cap, and integrates that relaxation again step by step with the engine's damped
dynamics (same kernel, same masses, same damping and time step), printing a row every
``--every`` steps.

    python benchmarks/cs_creep.py --N 48 --mu 1 --seeds 0 1 2 3 4 5
"""

import argparse
import math
import time

import numpy as np

from fricjam.geometry import candidate_pairs, pair_images
from fricjam.models import cs
from fricjam.protocol import QuenchParameters, quench


def failing_seed(n, mu, seeds, params):
    """The first seed whose packing is ``not_converged``, with its trace (or ``None``)."""
    for seed in seeds:
        trace = np.zeros((100_000, 3))
        start = time.process_time()
        packing = quench("cs", n, mu, 0, np.random.default_rng(seed), params, trace=trace)
        print(f"seed {seed}: {packing.status}, phi {packing.phi:.6f}, "
              f"{packing.n_minimizations} relaxations, "
              f"{packing.n_force_evaluations} evaluations, "
              f"{time.process_time() - start:.1f} s")
        if packing.status == "not_converged":
            return seed, trace[:packing.n_minimizations]
    return None, None


def replay(n, mu, seed, params, trace):
    """State just before the last relaxation of ``trace`` and that relaxation's ``phi``."""
    last = trace.shape[0] - 1
    before = quench("cs", n, mu, 0, np.random.default_rng(seed),
                    QuenchParameters(**{**params.__dict__, "max_minimizations": last}))
    assert before.n_minimizations == last, before.status
    return before, trace[last, 0]


def integrate(before, phi, params, steps, every):
    """Damped dynamics of ``fricjam.minimize`` for ``steps`` steps from rest, printing."""
    s = before.particles.outer_radius * math.sqrt(phi / before.phi)  # radii grow as sqrt(phi)
    x, y, ut = before.x.copy(), before.y.copy(), before.ut.copy()
    box, n = before.box_length, x.shape[0]
    pi, pj = candidate_pairs(x, y, s, box, 0.0, 1e9)  # every pair: no list rebuilds
    sigma_min, sigma_mean = 2 * s.min(), 2 * s.mean()
    dt = params.dt_damped * sigma_min
    decay = math.exp(-params.damping * dt / sigma_min)
    mass_t, mass_r = np.ones(n), np.full(n, 0.5)
    f = [np.zeros(n) for _ in range(3)]
    v = [np.zeros(n) for _ in range(3)]
    dd = [np.zeros(n) for _ in range(3)]
    energy = cs.energy_forces(x, y, s, box, 0.0, pi, pj, pair_images(x, y, box, 0.0, pi, pj),
                              ut, params.kt_ratio, before.mu, *f, *dd, False)
    print("| step | V/N | max F / f0 | KE/N | contacts | sliding | max |du_t| per step |")
    print("|---|---|---|---|---|---|---|")
    previous = ut.copy()
    for step in range(steps + 1):
        f0 = math.sqrt(2 * energy / n) / sigma_mean
        fmax = max(np.abs(a).max() for a in f)
        done = fmax < params.ftol * f0 or energy / n < params.vtol
        if step % every == 0 or done:
            table = cs.contact_table(x, y, s, box, 0.0, pi, pj, ut, params.kt_ratio,
                                     before.mu)
            kinetic = 0.5 * (np.sum(mass_t * (v[0]**2 + v[1]**2)) + np.sum(mass_r * v[2]**2))
            print(f"| {step} | {energy / n:.4e} | {fmax / f0:.3e} | {kinetic / n:.3e} | "
                  f"{table.i.size} | {int(table.sliding.sum())} | "
                  f"{np.abs(ut - previous).max():.2e} |")
            if done:
                print(f"{'converged' if energy / n >= params.vtol else 'empty'} at step "
                      f"{step}")
                return
        previous[:] = ut
        for q, m in ((0, mass_t), (1, mass_t), (2, mass_r)):
            v[q] = decay * v[q] + dt * f[q] / m
            dd[q] = dt * v[q]
        x += dd[0]
        y += dd[1]
        energy = cs.energy_forces(x, y, s, box, 0.0, pi, pj,
                                  pair_images(x, y, box, 0.0, pi, pj), ut, params.kt_ratio,
                                  before.mu, *f, *dd, True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--mu", type=float, default=1.0)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(8)))
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--every", type=int, default=50_000)
    parser.add_argument("--damping", type=float, default=QuenchParameters.damping)
    parser.add_argument("--dt-damped", type=float, default=QuenchParameters.dt_damped)
    args = parser.parse_args()
    params = QuenchParameters()
    seed, trace = failing_seed(args.N, args.mu, args.seeds, params)
    if seed is None:
        print("no packing of these seeds hit the cap")
        return
    before, phi = replay(args.N, args.mu, seed, params, trace)
    print(f"seed {seed}: relaxation {trace.shape[0] - 1} at phi {phi:.8f} hit the cap "
          f"({trace[-1, 2]:.0f} evaluations, V/N {trace[-1, 1]:.3e})")
    params = QuenchParameters(damping=args.damping, dt_damped=args.dt_damped)
    integrate(before, phi, params, args.steps, args.every)


if __name__ == "__main__":
    main()
