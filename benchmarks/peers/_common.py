"""Shared pieces of the peer benchmarks: one thread everywhere, machine line, recording."""

import datetime
import os
import platform
import subprocess
from pathlib import Path

# One thread for every library, set before numba, numpy, LAMMPS or XLA start their pools.
for _name in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"
os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                           + " --xla_cpu_multi_thread_eigen=false"
                           + " intra_op_parallelism_threads=1").strip()

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "benchmarks" / "results" / "peers.md"


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine() -> str:
    """Date, commit and machine, for the heading of a recorded table."""
    return (f"{datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}, "
            f"commit {commit()}, {platform.platform()}, {cpu_model()}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}")


def record(title: str, lines: list[str]) -> None:
    """Append a titled table with the machine line to benchmarks/results/peers.md."""
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    with RESULTS.open("a") as out:
        out.write(f"\n## {title}\n\n{machine()}\n\n" + "\n".join(lines) + "\n")
    print(f"recorded in {RESULTS}")
