"""Run the default study (config/config.yaml) in a clone and record its cost.

Runs the README's main job, ``snakemake --cores C --workflow-profile
workflow/profiles/default``, in DIRECTORY (a fresh clone, with the package installed in
DIRECTORY/.venv), measures its wall time and the CPU time of snakemake and every job, and
appends to benchmarks/results/default_study.md: the machine, date and commit, the times,
the jobs run and the quench CPU seconds per model (the packings' ``cpu_time_s``). The
README and config/README.md show the latest record (``python -m fricjam.records``).

    python benchmarks/default_study.py /path/to/clone --cores 2
    python benchmarks/default_study.py /path/to/clone --no-run --wall 2132 --cpu 4008 \\
        --jobs 239 --note "how the run was made"   # record a run made by hand
"""

import re
from pathlib import Path

from _common import publish  # noqa: E402  (same folder)
from speed_accuracy_run import commit_of, quench_cpu, run_parser, times  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "default_study.md"


def jobs_done(directory: Path) -> int | None:
    """The jobs of the latest snakemake log in ``directory`` (its last ``N of M steps``
    line); None without a log."""
    logs = sorted((directory / ".snakemake" / "log").glob("*.snakemake.log"))
    if not logs:
        return None
    steps = re.findall(r"(\d+) of (\d+) steps", logs[-1].read_text())
    return int(steps[-1][0]) if steps else None


#: How many of the dearest points (quench CPU) the record names.
DEAREST = 4


def point_name(ds) -> str:
    """A packing file's point, as the record names it: ``ga N48 Na32 mu0.0001``."""
    from fricjam.io import point_of

    point = point_of(ds)
    return f"{point.model} N{point.N} Na{point.Na} mu{point.mu:g}"


def summary(commit: str, cores: int, wall: float, cpu: float, jobs: int | None,
            quench: dict[str, tuple[int, float]], note: str = "",
            points: dict[str, tuple[int, float]] | None = None) -> str:
    """The record's text: what ran, the times, the jobs, the quench CPU per model and the
    ``DEAREST`` points of ``points`` (point -> packings, quench CPU seconds)."""
    total = sum(t for _, t in quench.values())
    minutes, seconds = divmod(round(wall), 60)
    per_model = ", ".join(f"{model} {t:.0f} s for {count}"
                          for model, (count, t) in sorted(quench.items()))
    share = f", {100 * total / cpu:.0f}% of the CPU time" if cpu > 0 else ""
    return (f"Default study of commit {commit}, `snakemake --cores {cores} --workflow-profile "
            f"workflow/profiles/default` from a fresh clone. {note}".strip() + "\n\n"
            + f"{minutes} min {seconds} s wall, {cpu / 60:.1f} CPU-minutes (user + sys of "
            f"Snakemake and its jobs), {jobs if jobs is not None else 'unknown'} jobs. The "
            f"quenches' own CPU time is {total:.0f} s{share}: {per_model}.\n"
            + dearest_text(points or {}, total))


def dearest_text(points: dict[str, tuple[int, float]], total: float) -> str:
    """The ``DEAREST`` points by quench CPU: seconds, packings and seconds a packing."""
    ranked = sorted(points.items(), key=lambda item: -item[1][1])[:DEAREST]
    if not ranked:
        return ""
    share = sum(t for _, (_, t) in ranked) / total if total > 0 else float("nan")
    return ("\nDearest points (quench CPU): " + "; ".join(
        f"{name} {t:.0f} s for {count} ({t / count:.1f} s a packing)"
        for name, (count, t) in ranked) + f"; together {share:.0%} of the quench CPU.\n")


def main():
    parser = run_parser(__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, help="jobs of a run made by hand")
    args = parser.parse_args()
    directory = args.directory.resolve()
    wall, cpu = times(parser, args, [], ())
    jobs = args.jobs if args.no_run else jobs_done(directory)
    points = quench_cpu(str(directory / "results" / "packings" / "*" / "*" / "*.nc"),
                        point_name)
    models: dict[str, tuple[int, float]] = {}
    for name, (count, seconds) in points.items():  # a point's name starts with its model
        so_far = models.get(name.split()[0], (0, 0))
        models[name.split()[0]] = (so_far[0] + count, so_far[1] + seconds)
    publish(RESULTS, summary(commit_of(directory), args.cores, wall, cpu, jobs, models,
                             args.note, points), keep=not args.no_record)


if __name__ == "__main__":
    main()
