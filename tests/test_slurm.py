"""The smoke study on a real one-node SLURM cluster equals a local run.

tests/slurm/smoke_on_slurm.py does the work (daemons in a network namespace, both runs, the
comparison); this wrapper runs it where it can and skips, saying why, where it cannot.
"""

import importlib.util
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "slurm"))
import smoke_on_slurm  # noqa: E402

# the script took 4.7 minutes on a 2-core machine, 10.5 when it was shared with other
# work; past 30 minutes something hangs
TIMEOUT = 1800


def skip_reason():
    reason = smoke_on_slurm.missing_prerequisites()
    if reason is None and importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        reason = 'snakemake-executor-plugin-slurm is not installed (pip install -e ".[slurm]")'
    return reason


def etc_slurm_files():
    """{name: bytes or None} of the configuration files the script replaces for its run."""
    return {name: (smoke_on_slurm.ETC / name).read_bytes()
            if (smoke_on_slurm.ETC / name).exists() else None
            for name in smoke_on_slurm.CONFIGS}


@pytest.mark.slurm
@pytest.mark.slow
def test_smoke_study_on_slurm_equals_local_run(tmp_path):
    reason = skip_reason()
    if reason:
        pytest.skip(f"SLURM test not run: {reason}")
    work = tmp_path / "slurm-test"
    before = etc_slurm_files()
    # own session, so a timeout can SIGTERM the script, its namespace child and daemons
    process = subprocess.Popen(
        [sys.executable, smoke_on_slurm.__file__, "--workdir", str(work)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        output, _ = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGTERM)
        output, _ = process.communicate(timeout=60)
        pytest.fail(f"timed out after {TIMEOUT} s:\n{output[-6000:]}")
    print(output)
    assert process.returncode == 0, output[-6000:]
    log = (work / "slurm_test.log").read_text()
    assert "daemons up in" in log and "SLURM jobs:" in log and log.rstrip().endswith("PASSED")
    # every daemon was stopped, and /etc/slurm is as it was
    assert log.count("stopped ") == 5
    assert etc_slurm_files() == before


def test_skip_reason_names_what_is_missing(monkeypatch):
    # without the binaries on PATH the reason lists them and says how to install them
    monkeypatch.setenv("PATH", "/nonexistent")
    reason = smoke_on_slurm.missing_prerequisites()
    if os.geteuid() != 0:
        assert reason.startswith("needs root")
    else:
        assert "missing munged" in reason and "apt-get install" in reason
