"""Frictionless FIRE minimization in fricjam, LAMMPS and jax-md, side by side.

The same configurations for every code: ``N`` bidisperse disks (diameter ratio 1.4, 50/50)
at uniform random positions in the unit periodic square, sized to packing fraction ``phi``,
with ``V = 1/(2 sigma_ij**2) (sigma_ij - r)**2`` for ``r < sigma_ij`` (unit masses). Each
code minimizes until the largest force component is below ``--ftol`` (absolute, box and
energy units):

- fricjam: ``minimize.relax_state`` with FIRE. Its stopping rule is relative,
  ``max |F| < ftol_rel * sqrt(2 V / N) / sigma_mean``; a first, untimed run gives the final
  energy, from which ``ftol_rel`` is set so that the threshold equals ``--ftol``.
- LAMMPS: ``pair_style harmonic/cut`` with ``k = 1/(2 sigma_ij**2)``, ``r_c = sigma_ij``,
  ``min_style fire`` with ``min_modify norm inf`` (max component), ``etol = 0``.
- jax-md: ``energy.soft_sphere_pair`` with ``alpha = 2``, ``epsilon = 1``, ``sigma_ij``
  (``U = 1/2 (1 - r/sigma)**2``, the same), ``minimize.fire_descent``, float64, iterated in
  a jitted ``lax.while_loop`` until ``max |F| < ftol``.

FIRE parameters are matched to fricjam's (semi-implicit Euler in fricjam and LAMMPS,
velocity Verlet in jax-md): time step ``0.5 sigma_min`` at start and at most, 5 steps
before it grows by 1.1, halved on uphill steps, ``alpha`` 0.1 shrinking by 0.99. Every
timing is CPU time of the process (the machine is shared), the fastest of ``--repeats``
runs of one minimization; the codes run one after the other, jax-md last (XLA's worker
threads keep spinning for a while after a run and would slow down what follows); JIT
compilation and other one-time start-up are timed separately. Read ratios within one run,
not absolute times across runs. Final states are compared through fricjam's energy
function: energy, largest force component, and the largest displacement of non-rattlers
from fricjam's minimum (minimum image, common translation removed). jax-md's FIRE adds
``1e-6`` to ``|F|**2`` in its mixing step, which weakens the mixing once forces are small:
one reason it needs more steps.

Two kinds of start: ``compressed``, fricjam's minimum at ``phi - dphi`` relaxed at ``phi``
(one step of a quench: every code should find the same minimum), and ``random``, uniform
positions (a deep quench: chaotic, so codes end in different minima of similar energy).

    python benchmarks/peers/fire_frictionless.py          # 64 disks, 2 phi, 10 seeds
    python benchmarks/peers/fire_frictionless.py --seeds 3 --codes fricjam lammps
"""

import _one_thread  # noqa: F401  (one thread before numerical libraries load)

import argparse
import ctypes
import math
import os
import sys
import tempfile
import time
from importlib import metadata

import numpy as np

from fricjam.analysis.rattlers import find_rattlers
from fricjam.geometry import candidate_pairs, pair_images
from fricjam.minimize import ZERO_ENERGY, Shapes, relax_state
from fricjam.models import disks
from fricjam.particles import smooth_disks
from fricjam.protocol import QuenchParameters, relaxation_settings

from _common import REPO, record  # noqa: E402  (benchmarks/, on the path by _one_thread)

RESULTS = REPO / "benchmarks" / "results" / "peers.md"

CODES = ("fricjam", "lammps", "jax-md")  # the order they run in


def sizes(n, phi):
    """Outer radii ``(N,)`` of the bidisperse mixture at packing fraction ``phi``."""
    unit = smooth_disks(n)
    return unit.outer_radius * math.sqrt(phi / float(np.sum(unit.area)))


def configuration(n, seed):
    """Uniform random positions ``x, y`` (each ``(N,)``) in the unit box."""
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)


def energy_and_fmax(x, y, s):
    """Energy and largest force component by fricjam's frictionless kernel."""
    n = x.shape[0]
    pi, pj = candidate_pairs(x, y, s, 1.0, 0.0, 0.0)
    fx, fy, fu = np.zeros(n), np.zeros(n), np.zeros(n)
    energy = disks.energy_forces(x, y, s, 1.0, 0.0, pi, pj, pair_images(x, y, 1.0, 0.0, pi, pj),
                                 fx, fy, fu)
    return energy, float(max(np.max(np.abs(fx)), np.max(np.abs(fy))))


class Fricjam:
    def __init__(self, s, ftol, max_steps):
        self.s, self.ftol, self.n = s, ftol, s.shape[0]
        # vtol 1e-300: stop on V = 0 only, an unjammed state
        self.settings = relaxation_settings(
            QuenchParameters(max_steps=max_steps, vtol=1e-300, minimizer="fire"))

    def _relax(self, x, y, ftol_rel):
        n = self.n
        x, y = x.copy(), y.copy()
        start = time.process_time()
        energy, outcome, evals, _ = relax_state(
            "frictionless", Shapes(self.s, self.s, np.zeros(n), np.zeros(n, np.int64), self.s),
            x, y, np.zeros(n), self.settings._replace(ftol=ftol_rel), np.ones(n))
        return x, y, evals, time.process_time() - start, energy, outcome

    def calibrate(self, x, y):
        """Relative tolerance putting fricjam's threshold at ``ftol`` at this minimum."""
        energy = self._relax(x, y, 1e-12)[4]
        if energy <= 0.0:
            return 1.0  # unjammed: the run ends on V = 0 whatever the tolerance
        f0 = math.sqrt(2.0 * energy / self.n) / (2.0 * float(np.mean(self.s)))
        return self.ftol / f0

    def minimize(self, x, y, ftol_rel):
        x, y, evals, seconds, _, outcome = self._relax(x, y, ftol_rel)
        return x, y, evals, evals, seconds, "zero_energy" if outcome == ZERO_ENERGY else ""


class Lammps:
    def __init__(self, s, ftol, max_steps):
        libmpi = os.path.join(sys.prefix, "lib", "libmpi.so.12")
        if os.path.exists(libmpi):  # the mpich wheel installs it outside the loader path
            ctypes.CDLL(libmpi, mode=ctypes.RTLD_GLOBAL)
        from lammps import lammps

        self.n, self.ftol, self.max_steps = s.shape[0], ftol, max_steps
        self.log = os.path.join(tempfile.mkdtemp(), "log.lammps")
        self.lmp = lammps(cmdargs=["-screen", "none", "-log", self.log, "-nocite"])
        small, large = float(s[0]), float(s[-1])
        sig = {(1, 1): 2 * small, (1, 2): small + large, (2, 2): 2 * large}
        commands = [
            "units lj", "dimension 2", "boundary p p p", "atom_style atomic",
            "atom_modify map array sort 0 0.0", "region box block 0 1 0 1 -0.5 0.5",
            "create_box 2 box", "mass * 1.0", "pair_style harmonic/cut",
            *(f"pair_coeff {a} {b} {1.0 / (2.0 * v * v)!r} {v!r}" for (a, b), v in sig.items()),
            f"neighbor {0.1 * small!r} bin", "neigh_modify every 1 delay 0 check yes",
            "min_style fire",
            "min_modify integrator eulerimplicit tmax 1.0 tmin 1e-10 delaystep 5 dtgrow 1.1 "
            "dtshrink 0.5 alpha0 0.1 alphashrink 0.99 halfstepback no initialdelay no "
            "vdfmax 1000000000 dmax 1.0 norm inf",
            f"timestep {0.5 * 2 * small!r}", "fix 2d all enforce2d", "thermo 0",
        ]
        for command in commands:
            self.lmp.command(command)
        half = self.n // 2
        self.lmp.create_atoms(self.n, list(range(1, self.n + 1)), [1] * half + [2] * half,
                              [0.0] * (3 * self.n))

    def minimize(self, x, y, _unused=None):
        xyz = (ctypes.c_double * (3 * self.n))()
        xyz[0::3] = x.tolist()
        xyz[1::3] = y.tolist()
        self.lmp.scatter_atoms("x", 1, 3, xyz)
        self.lmp.command("reset_timestep 0")
        start = time.process_time()
        self.lmp.command(f"minimize 0.0 {self.ftol!r} {self.max_steps} {10 * self.max_steps}")
        seconds = time.process_time() - start
        out = np.array(self.lmp.gather_atoms("x", 1, 3)[:]).reshape(self.n, 3)
        steps = evals = 0
        criterion = ""
        with open(self.log) as log:
            for line in log:
                if line.strip().startswith("Iterations, force evaluations"):
                    steps, evals = (int(v) for v in line.split("=")[1].split())
                if line.strip().startswith("Stopping criterion"):
                    criterion = line.split("=")[1].strip()
        note = "" if criterion == "force tolerance" else criterion
        return out[:, 0].copy(), out[:, 1].copy(), steps, evals, seconds, note


class JaxMd:
    def __init__(self, s, ftol, max_steps):
        import jax
        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp
        from jax_md import energy, minimize, space

        self.jax, self.jnp, self.n = jax, jnp, s.shape[0]
        half = self.n // 2
        small, large = float(s[0]), float(s[-1])
        species = jnp.array([0] * half + [1] * half)
        sigma = jnp.array([[2 * small, small + large], [small + large, 2 * large]])
        displacement, shift = space.periodic(1.0)
        energy_fn = energy.soft_sphere_pair(displacement, species=species, sigma=sigma,
                                            epsilon=1.0, alpha=2.0)
        dt = 0.5 * 2 * small
        init, apply = minimize.fire_descent(energy_fn, shift, dt_start=dt, dt_max=dt, n_min=5,
                                            f_inc=1.1, f_dec=0.5, alpha_start=0.1,
                                            f_alpha=0.99)

        def run(positions):
            def going(carry):
                state, steps = carry
                return (jnp.max(jnp.abs(state.force)) >= ftol) & (steps < max_steps)

            def step(carry):
                state, steps = carry
                return apply(state), steps + 1

            state, steps = jax.lax.while_loop(going, step, (init(positions), 0))
            return state.position, steps

        self.run = jax.jit(run)

    def minimize(self, x, y, _unused=None):
        positions = self.jnp.array(np.stack([x, y], axis=1))
        start = time.process_time()
        out, steps = self.run(positions)
        out.block_until_ready()
        seconds = time.process_time() - start
        out = np.asarray(out)
        steps = int(steps)
        return out[:, 0].copy(), out[:, 1].copy(), steps, steps + 1, seconds, ""


RUNNERS = {"fricjam": Fricjam, "lammps": Lammps, "jax-md": JaxMd}


def held(x, y, s):
    """Mask ``(N,)`` of non-rattlers: rattlers (fewer than 3 contacts, iterated) have no
    determined position in a minimum."""
    pi, pj = candidate_pairs(x, y, s, 1.0, 0.0, 0.0)
    ci, cj = disks.contact_table(x, y, s, 1.0, 0.0, pi, pj)[:2]
    return ~find_rattlers(x.shape[0], ci, cj, 1.0, 3)


def displacement(xa, ya, xb, yb, mask):
    """Largest minimum-image displacement of the disks in ``mask`` between two states,
    their common translation removed."""
    dx = xa - xb
    dy = ya - yb
    dx = (dx - np.round(dx))[mask]
    dy = (dy - np.round(dy))[mask]
    if not dx.size:
        return 0.0
    return float(np.max(np.hypot(dx - dx.mean(), dy - dy.mean())))


def compressed(n, seed, phi, dphi, ftol, max_steps):
    """fricjam's minimum at ``phi - dphi`` from the random start ``seed``: compressed to
    ``phi``, every code relaxes it into the same nearby minimum (a quench step)."""
    x, y = configuration(n, seed)
    runner = Fricjam(sizes(n, phi - dphi), ftol, max_steps)
    x, y = runner.minimize(x, y, runner.calibrate(x, y))[:2]
    return x % 1.0, y % 1.0


def run_code(code, n, phi, starts, ftol, max_steps, repeats):
    """Start-up CPU seconds and one result per start for one code at one ``phi``."""
    s = sizes(n, phi)
    began = time.process_time()
    runner = RUNNERS[code](s, ftol, max_steps)
    first = configuration(n, 10**6)  # a configuration outside the measured seeds
    runner.minimize(*first, runner.calibrate(*first) if code == "fricjam" else None)
    startup = time.process_time() - began
    results = []
    for x0, y0 in starts:
        arg = runner.calibrate(x0, y0) if code == "fricjam" else None
        runs = [runner.minimize(x0, y0, arg) for _ in range(repeats)]
        x, y, steps, evals, _, note = runs[0]
        energy, fmax = energy_and_fmax(x, y, s)
        results.append(dict(x=x, y=y, steps=steps, evals=evals, note=note, energy=energy,
                            fmax=fmax, seconds=min(r[4] for r in runs)))
    return startup, results


def table_rows(n, phi, start, codes, results, startup):
    """One row per code at one ``phi`` and start, ratios against ``codes[0]``."""
    s = sizes(n, phi)
    sigma_small = 2.0 * float(s[0])
    ref = results[codes[0]]
    rows = []
    for code in codes:
        res = results[code]
        seconds = np.array([r["seconds"] for r in res])
        steps = np.array([r["steps"] for r in res])
        per_step = seconds / np.maximum(steps, 1)
        ratio = seconds / np.array([r["seconds"] for r in ref])
        step_ratio = per_step / (np.array([r["seconds"] for r in ref])
                                 / np.maximum([r["steps"] for r in ref], 1))
        de = [abs(r["energy"] - q["energy"]) / max(q["energy"], 1e-300)
              for r, q in zip(res, ref)]
        disp = [displacement(r["x"], r["y"], q["x"], q["y"], held(q["x"], q["y"], s))
                / sigma_small for r, q in zip(res, ref)]
        same = sum(d < 1e-6 for d in disp)
        notes = sorted({r["note"] for r in res if r["note"]})
        rows.append(
            f"| {phi:g} | {start} | {code} | {len(res)} | {np.median(seconds) * 1e3:.2f} | "
            f"{np.median(steps):.0f} | {np.median(per_step) * 1e6:.2f} | "
            f"{np.median(ratio):.2f} | {np.median(step_ratio):.2f} | "
            f"{max(r['fmax'] for r in res):.1e} | {np.median([r['energy'] for r in res]) / n:.3e}"
            f" | {max(de):.1e} | {same}/{len(res)} | {np.median(disp):.1e} | "
            f"{startup[code]:.2f} | {', '.join(notes)} |")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=64)
    parser.add_argument("--phis", type=float, nargs="+", default=[0.845, 0.86])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--codes", nargs="+", default=list(CODES), choices=CODES)
    parser.add_argument("--ftol", type=float, default=1e-10,
                        help="absolute tolerance on the largest force component")
    parser.add_argument("--starts", nargs="+", default=["compressed", "random"],
                        choices=["compressed", "random"],
                        help="compressed: fricjam's minimum at phi - dphi; random: uniform "
                        "positions (a deep quench; codes end in different minima)")
    parser.add_argument("--dphi", type=float, default=1e-3)
    parser.add_argument("--max-steps", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=3, help="timed runs, fastest kept")
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    args = parser.parse_args()
    args.codes = [c for c in CODES if c in args.codes or c == "fricjam"]
    lines = [
        f"N = {args.N}, seeds 0..{args.seeds - 1}, largest force component below {args.ftol:g}, "
        f"CPU time, fastest of {args.repeats} runs; ratios are per configuration against "
        "fricjam, then the median. 'same min' counts final states whose non-rattlers lie "
        "within 1e-6 small diameters of fricjam's; 'disp' is the median of that largest "
        "displacement; dE is relative to fricjam's final energy; start-up includes JIT "
        "compilation and one minimization.", "",
        "| phi | start | code | minimizations | ms/min | steps | us/step | time ratio | "
        "step-time ratio | largest final force | median V/N | max dE | same min | disp | "
        "start-up s | notes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    print("\n".join(lines), flush=True)
    cases = [(start, phi) for start in args.starts for phi in args.phis]
    starts = {}
    for start, phi in cases:
        if start == "random":
            starts[start, phi] = [configuration(args.N, seed) for seed in range(args.seeds)]
        else:
            starts[start, phi] = [compressed(args.N, seed, phi, args.dphi, args.ftol,
                                             args.max_steps) for seed in range(args.seeds)]
    # Code by code, jax-md last: XLA's worker threads keep spinning after a run and would
    # slow down, and be charged to, whatever is timed next in this process.
    results, startup = {}, {}
    for code in args.codes:
        for case in cases:
            startup[code, case], results[code, case] = run_code(
                code, args.N, case[1], starts[case], args.ftol, args.max_steps, args.repeats)
    for case in cases:
        rows = table_rows(args.N, case[1], case[0], args.codes,
                          {code: results[code, case] for code in args.codes},
                          {code: startup[code, case] for code in args.codes})
        print("\n".join(rows), flush=True)
        lines += rows
    versions = []
    for package in ("numpy", "numba", "lammps", "jax", "jax-md"):
        try:
            versions.append(f"{package} {metadata.version(package)}")
        except metadata.PackageNotFoundError:
            pass
    lines += ["", "Versions: " + ", ".join(versions) + "."]
    if not args.no_record:
        record(RESULTS, "Frictionless FIRE: fricjam, LAMMPS, jax-md\n\n"
               + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
