"""Run the speed-accuracy study (config/speed_accuracy.yaml) in a clone and record it.

Runs ``snakemake --cores C figs/speed_accuracy.pdf`` in DIRECTORY (a fresh clone, with the
package installed in DIRECTORY/.venv), measures its wall time and the CPU time of
snakemake and every job, then appends to benchmarks/results/speed_accuracy.md: the machine,
date and commit of DIRECTORY, the times, the quench CPU seconds per model (the packings'
``cpu_time_s``), the verdict counts and the summary of ``results/speed_accuracy/ensemble.csv``
(``fricjam speed-accuracy report``).

    python benchmarks/speed_accuracy_run.py /path/to/clone --cores 2
    python benchmarks/speed_accuracy_run.py /path/to/clone --config 'speed_accuracy={scale: 0.25}'
    python benchmarks/speed_accuracy_run.py /path/to/clone --no-run --wall 7200 --cpu 14000 \\
        --note "how the run was made"   # record a run made by hand

With ``--no-run`` it records the study already in DIRECTORY, with the times given.
"""

import argparse
import glob
import os
import resource
import subprocess
import time
from pathlib import Path

from _common import publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "speed_accuracy.md"


def run(directory: Path, cores: int, config: list[str],
        targets: tuple[str, ...] = ("figs/speed_accuracy.pdf",)) -> tuple[float, float]:
    """Wall and CPU seconds (snakemake and its jobs) of ``snakemake targets`` in
    ``directory`` (no targets: the workflow's default, the default study)."""
    command = [str(directory / ".venv" / "bin" / "snakemake"), "--cores", str(cores),
               "--workflow-profile", "workflow/profiles/default", *targets]
    if config:
        command += ["--config", *config]
    # the clone's own package, not one a PYTHONPATH of this process names
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, cwd=directory, check=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def quench_cpu(pattern: str, key=lambda ds: str(ds.attrs["model"])) -> dict:
    """``key(ds)`` (by default the model) -> (packings, sum of their quench CPU seconds)
    over the packing files that match the glob ``pattern``."""
    import xarray as xr

    out: dict = {}
    for path in glob.glob(pattern):
        with xr.open_dataset(path) as ds:
            name = key(ds)
            count, total = out.get(name, (0, 0.0))
            out[name] = (count + ds.sizes["packing"], total + float(ds["cpu_time_s"].sum()))
    return out


def commit_of(directory: Path) -> str:
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=directory,
                          capture_output=True, text=True, check=True).stdout.strip()


def run_parser(description: str) -> argparse.ArgumentParser:
    """The options of a recorded study run: the clone, the cores, a run made by hand."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("directory", type=Path, help="a clone with .venv installed")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--no-run", action="store_true",
                        help="record the study already in DIRECTORY (give --wall, --cpu)")
    parser.add_argument("--wall", type=float, help="wall seconds of a run made by hand")
    parser.add_argument("--cpu", type=float, help="CPU seconds of a run made by hand")
    parser.add_argument("--note", default="", help="a line on how the run was made")
    parser.add_argument("--no-record", action="store_true")
    return parser


def times(parser, args, config: list[str], targets: tuple[str, ...]) -> tuple[float, float]:
    """Wall and CPU seconds: of the run made now, or given for a run made by hand."""
    if not args.no_run:
        return run(args.directory.resolve(), args.cores, config, targets)
    if args.wall is None or args.cpu is None:
        parser.error("--no-run needs --wall and --cpu")
    return args.wall, args.cpu


def main():
    parser = run_parser(__doc__.splitlines()[0])
    parser.add_argument("--config", nargs="*", default=[],
                        help="snakemake --config items, e.g. 'speed_accuracy={scale: 0.25}'")
    args = parser.parse_args()
    directory = args.directory.resolve()
    wall, cpu = times(parser, args, args.config, ("figs/speed_accuracy.pdf",))

    from fricjam.stages import speed_accuracy as sa

    rows = sa.read_ensemble(directory / "results" / "speed_accuracy" / "ensemble.csv")
    quench = quench_cpu(str(directory / "results" / "speed_accuracy" / "packings" / "*" / "*"
                            / "*" / "*.nc"))
    packings = sum(count for count, _ in quench.values())
    lines = [
        f"Study of commit {commit_of(directory)}, `snakemake --cores {args.cores} "
        f"figs/speed_accuracy.pdf`{' --config ' + ' '.join(args.config) if args.config else ''}"
        f" from a fresh clone. {args.note}".strip(),
        "",
        f"Wall {wall / 60:.1f} min, CPU {cpu / 3600:.2f} h ({cpu / max(wall, 1e-9):.2f} "
        f"cores busy); {packings} packings, quench CPU "
        + ", ".join(f"{m} {total:.0f} s for {count}" for m, (count, total)
                    in sorted(quench.items()))
        + f" ({sum(t for _, t in quench.values()):.0f} s).",
        "",
        f"Verdicts per kind: {sa.verdict_counts(rows)}.",
        "",
        sa.brief_markdown(rows),
        "",
        sa.summary_markdown(rows),
        "",
    ]
    publish(RESULTS, "\n".join(lines), keep=not args.no_record)


if __name__ == "__main__":
    main()
