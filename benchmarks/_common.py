"""What the benchmarks share (``benchmarks/*.py`` and ``benchmarks/peers/*.py``): the
machine, date and commit that head a recorded table, the append-to-results helpers, the
resolutions of the ensemble gates, and the ``KEY=VALUE`` protocol overrides of their
command lines."""

import datetime
import os
import platform
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def commit() -> str:
    """Short hash of the repository's checked-out commit, or 'unknown'."""
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo``), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> str:
    """Date, fricjam version, commit and machine, for the heading of a recorded table."""
    from fricjam import __version__

    return (f"{datetime.datetime.now().isoformat(timespec='seconds')}, fricjam {__version__}, "
            f"commit {commit()}, {platform.node()} ({cpu_model()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()})")


def resolutions() -> dict:
    """Observable -> the difference an ensemble comparison calls negligible: the defaults
    of the speed-accuracy study (workflow/schemas/speed_accuracy.schema.yaml), so that the
    benchmarks' gates judge at the same resolution as the study."""
    import yaml

    schema = yaml.safe_load((REPO / "workflow" / "schemas" /
                             "speed_accuracy.schema.yaml").read_text())
    return {name: spec["default"]
            for name, spec in schema["properties"]["resolution"]["properties"].items()}


def packing_rng(k: int):
    """The generator of packing ``k`` of seed 0, whatever the packings' count (the stream
    ``SeedSequence(0).spawn(k + 1)[k]`` of ``fricjam pack``)."""
    import numpy as np

    return np.random.default_rng(np.random.SeedSequence(0).spawn(k + 1)[k])


def overrides(items):
    """``QuenchParameters`` overrides from ``KEY=VALUE`` words, typed like the fields."""
    import dataclasses

    from fricjam.protocol import QuenchParameters

    types = {f.name: type(f.default) for f in dataclasses.fields(QuenchParameters)}
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in types:
            raise SystemExit(f"{Path(sys.argv[0]).name}: error: {item!r} is not KEY=VALUE "
                             f"with KEY a QuenchParameters field ({', '.join(types)})")
        out[key] = types[key](value)
    QuenchParameters(**out).validate()
    return out


def record(path, text: str) -> None:
    """Append ``text`` to ``path`` under a heading naming the machine, date and commit,
    a blank line before the heading and a newline after the text whatever ``text`` ends
    with."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as out:
        out.write(f"\n## {machine()}\n\n{text.rstrip()}\n")
    print(f"recorded in {path}")


def add_row(lines: list, row: str) -> None:
    """Append a table row to ``lines`` and print it at once, so a long run shows its
    progress."""
    lines.append(row)
    print(row, flush=True)


def publish(path, text: str, keep: bool = True) -> None:
    """Print ``text`` and, when ``keep``, ``record`` it in ``path``."""
    print(text)
    if keep:
        record(path, text)
