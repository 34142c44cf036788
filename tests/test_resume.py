"""Loss-free runs: atomic writes, a workflow killed midway and resumed, the report.

The slow tests run the smoke study twice at the same time: uninterrupted with
``--cores 2``, and with ``--cores 1`` killed by SIGKILL (Snakemake and every job: its
whole process group) during a pack job once a third of the packing files exist, then
resumed. The resumed results must equal the uninterrupted ones, which also checks that
results do not depend on the core count or the job order. The report is built from the
uninterrupted run.
"""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from fricjam import io
from helpers import ROOT, SMOKE, SNAKEFILE, SNAKEMAKE

PROFILE = ROOT / "workflow" / "profiles" / "default"
SMOKE_CONFIG = yaml.safe_load(SMOKE.read_text())
# what records when or how long, not what: the history attribute and timings in
# seconds (wall_time_s, cpu_time_s, ...)
VOLATILE_ATTRS = {"history"}


def volatile_variable(name):
    return name.endswith("_time_s")


def snakemake_command(workdir, *args):
    return [SNAKEMAKE, "-s", str(SNAKEFILE), "--directory", str(workdir),
            "--configfile", str(SMOKE), "--workflow-profile", str(PROFILE), *args]


def snakemake(workdir, *args, timeout=900):
    result = subprocess.run(snakemake_command(workdir, *args), capture_output=True, text=True,
                            timeout=timeout, cwd=workdir)
    assert result.returncode == 0, (result.stdout + result.stderr)[-6000:]
    return result


def netcdf_files(workdir):
    return sorted(p.relative_to(workdir) for p in (workdir / "results").rglob("*.nc"))


def packing_files(workdir):
    return list((workdir / "results" / "packings").rglob("*.nc"))


def running_pack_jobs(workdir):
    """Pack jobs started (their log exists) whose packing file is not written yet."""
    logs = workdir / "logs" / "pack"
    return [log for log in logs.rglob("*.log") if not (
        workdir / "results" / "packings" / log.relative_to(logs)).with_suffix(".nc").exists()]


def temporary_files(workdir):
    return sorted(p.relative_to(workdir) for p in workdir.rglob("*.tmp")
                  if ".snakemake" not in p.parts)


# ----------------------------------------------------------------- atomic writes (fast)


def test_interrupted_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "seed0.nc"
    path.write_bytes(b"complete old result")
    seen = []

    def write(tmp):
        seen.append(tmp)
        with open(tmp, "wb") as handle:
            handle.write(b"half of a new ")
        raise KeyboardInterrupt  # not an Exception: Ctrl-C mid-write

    with pytest.raises(KeyboardInterrupt):
        io.atomic_write(path, write)
    assert path.read_bytes() == b"complete old result"
    assert os.listdir(tmp_path) == ["seed0.nc"]
    # the temporary was a hidden sibling, so the rename is atomic (same file system)
    tmp = Path(seen[0])
    assert tmp.parent == tmp_path and tmp.name.startswith(".seed0.nc.")
    assert tmp.name.endswith(".tmp")


def test_killed_write_leaves_only_a_hidden_temporary(tmp_path):
    """SIGKILL cannot be caught: the old file survives and the partial one keeps its
    temporary name."""
    path = tmp_path / "seed0.nc"
    path.write_bytes(b"complete old result")
    code = (
        "import sys, time\n"
        "from fricjam import io\n"
        "def write(tmp):\n"
        "    with open(tmp, 'wb') as handle:\n"
        "        handle.write(b'partial')\n"
        "        handle.flush()\n"
        "    print('writing', flush=True)\n"
        "    time.sleep(60)\n"
        f"io.atomic_write({str(path)!r}, write)\n"
    )
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline() == "writing\n"
    finally:
        process.kill()
        process.wait(timeout=30)
    assert path.read_bytes() == b"complete old result"
    leftovers = [name for name in os.listdir(tmp_path) if name != "seed0.nc"]
    assert len(leftovers) == 1 and re.fullmatch(r"\.seed0\.nc\..+\.tmp", leftovers[0])


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_no_rule_produces_a_temporary_name(tmp_path):
    """A leftover temporary can never be taken for (or requested as) a rule output."""
    finals = ["results/packings/ga/N6_Na16_mu1/seed0.nc",
              "results/contacts/cs/N12_Na0_mu0.01/seed0.nc",
              "results/aggregate/frictionless/N6_Na0.nc",
              "figs/fig2.pdf"]
    names = []
    for final in finals:
        target = tmp_path / final
        target.parent.mkdir(parents=True, exist_ok=True)
        io.atomic_write(target, lambda tmp: names.append(
            os.path.relpath(tmp, tmp_path)) or Path(tmp).write_bytes(b"x"))
    result = subprocess.run(snakemake_command(tmp_path, "-n", *names), capture_output=True,
                            text=True, timeout=120, cwd=tmp_path)
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    assert "MissingRuleException" in output or "No rule to produce" in output, output
    # the final names themselves are rule outputs (the check above can fail)
    result = subprocess.run(snakemake_command(tmp_path, "-n", "--forcerun", *finals),
                            capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr


# ----------------------------------------------------------------- workflow runs (slow)


def _group_alive(pgid):
    """Whether a non-zombie process of group ``pgid`` is left (Linux /proc)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # the process ended meanwhile
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


def _start(workdir, log, *args):
    """Snakemake in its own session: its process group id is its pid, inherited by jobs."""
    return subprocess.Popen(snakemake_command(workdir, *args), stdout=log,
                            stderr=subprocess.STDOUT, cwd=workdir, start_new_session=True)


def _problems(workdir):
    """{path: what is wrong} for the netCDF files under results/ (every one must load)."""
    problems = {}
    for path in netcdf_files(workdir):
        try:
            with xr.open_dataset(workdir / path, engine=io.ENGINE, decode_times=False) as ds:
                ds.load()  # a truncated file fails here
                if (path.parts[1] == "packings"
                        and ds.sizes["packing"] != SMOKE_CONFIG["packings_per_seed"]):
                    problems[path] = f"{ds.sizes['packing']} packings"
        except Exception as err:  # noqa: BLE001 - any failure to read is the finding
            problems[path] = repr(err)
    return problems


def _kill_during_packing(workdir, log, total):
    """Run with ``--cores 1`` and SIGKILL the whole process group while a pack job runs,
    once a third of the packing files exist; the packing files at the kill."""
    process = _start(workdir, log, "--cores", "1")
    deadline = time.monotonic() + 600
    try:
        while len(packing_files(workdir)) < max(1, total // 3) or not running_pack_jobs(workdir):
            assert process.poll() is None, "the run ended before it could be killed"
            assert time.monotonic() < deadline, "no pack job running after 600 s"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=60)
    at_kill = sorted(packing_files(workdir))
    for _ in range(100):  # the jobs, reparented, are reaped by init
        if not _group_alive(process.pid):
            break
        time.sleep(0.1)
    assert not _group_alive(process.pid), "a job of the killed run survived SIGKILL"
    return at_kill


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The smoke study uninterrupted with ``--cores 2`` and, at the same time (they share
    only the CPU), killed with ``--cores 1`` and resumed. Returns both workdirs and what
    was seen between the kill and the resumption."""
    if SNAKEMAKE is None:
        pytest.skip("snakemake is not installed")
    reference = tmp_path_factory.mktemp("uninterrupted")
    workdir = tmp_path_factory.mktemp("killed")
    total = sum(len(entry["N"]) * len(entry.get("Na", [0])) * len(entry.get("mu", [0]))
                for entry in SMOKE_CONFIG["studies"]) * SMOKE_CONFIG["seeds"]
    logs = reference.parent
    with open(logs / "uninterrupted.log", "w") as reference_log, \
            open(logs / "killed.log", "w") as killed_log:
        background = _start(reference, reference_log, "--cores", "2")
        try:
            at_kill = _kill_during_packing(workdir, killed_log, total)
            seen = {"at_kill": at_kill, "problems": _problems(workdir),
                    "temporaries": temporary_files(workdir),
                    "output": (logs / "killed.log").read_text()}
            # SIGKILL leaves Snakemake's lock behind (README: --unlock, then rerun)
            seen["locked"] = subprocess.run(
                snakemake_command(workdir, "--cores", "1"), capture_output=True, text=True,
                timeout=600, cwd=workdir)
            snakemake(workdir, "--unlock")
            # the profile's rerun-incomplete reruns the jobs that were running
            snakemake(workdir, "--cores", "1")
            assert background.wait(timeout=900) == 0, \
                (logs / "uninterrupted.log").read_text()[-6000:]
        finally:
            if background.poll() is None:
                os.killpg(background.pid, signal.SIGKILL)
                background.wait(timeout=60)
    return {"reference": reference, "resumed": workdir, "total": total, **seen}


@pytest.fixture(scope="module")
def uninterrupted(runs):
    return runs["reference"]


@pytest.mark.slow
def test_kill_leaves_only_complete_files(runs):
    assert 0 < len(runs["at_kill"]) < runs["total"], runs["output"][-3000:]
    assert "steps (100%) done" not in runs["output"]
    assert runs["problems"] == {}
    # a job killed mid-write can leave only its hidden temporary, never a final name
    for path in runs["temporaries"]:
        assert re.fullmatch(r"\..+\.(nc|pdf)\..+\.tmp", path.name), path
    locked = runs["locked"]
    assert locked.returncode != 0 and "cannot be locked" in locked.stdout + locked.stderr


@pytest.mark.slow
def test_resumed_run_equals_uninterrupted_run(runs):
    reference, workdir = runs["reference"], runs["resumed"]
    assert "Nothing to be done" in snakemake(workdir, "-n").stdout
    files = netcdf_files(reference)
    assert netcdf_files(workdir) == files
    for stage in ("packings", "stability", "contacts"):  # one file per job key each
        assert sum(path.parts[1] == stage for path in files) == runs["total"], stage
    for path in files:
        with xr.open_dataset(reference / path, engine=io.ENGINE, decode_times=False) as a, \
                xr.open_dataset(workdir / path, engine=io.ENGINE, decode_times=False) as b:
            assert sorted(a.data_vars) == sorted(b.data_vars), path
            assert sorted(a.coords) == sorted(b.coords), path
            for name in [*a.data_vars, *a.coords]:
                if volatile_variable(name):
                    continue
                np.testing.assert_array_equal(a[name].values, b[name].values,
                                              err_msg=f"{path}: {name}")
            attrs_a = {k: v for k, v in a.attrs.items() if k not in VOLATILE_ATTRS}
            attrs_b = {k: v for k, v in b.attrs.items() if k not in VOLATILE_ATTRS}
            assert attrs_a.keys() == attrs_b.keys(), path
            for key, value in attrs_a.items():
                np.testing.assert_array_equal(value, attrs_b[key], err_msg=f"{path}: {key}")
    for figure in (reference / "figs").glob("*.pdf"):
        assert (workdir / "figs" / figure.name).read_bytes().startswith(b"%PDF")


@pytest.mark.slow
def test_pack_logs_record_progress(uninterrupted):
    count = SMOKE_CONFIG["packings_per_seed"]
    logs = list((uninterrupted / "logs" / "pack").rglob("*.log"))
    assert logs
    for log in logs:
        lines = [line for line in log.read_text().splitlines() if " ETA " in line]
        assert [line.split()[2] for line in lines] == [f"{k}/{count}"
                                                       for k in range(1, count + 1)], log
        assert "\r" not in log.read_text()


def report_variable(html, name):
    """The JSON value of ``var NAME = ...`` in a Snakemake report (the last definition:
    the bundled JavaScript libraries define short names too)."""
    import json

    start = html.rindex(f"var {name} = ") + len(f"var {name} = ")
    return json.JSONDecoder().raw_decode(html, start)[0]


@pytest.mark.slow
def test_report_captions_every_figure(uninterrupted):
    snakemake(uninterrupted, "--report", "report.html")
    html = (uninterrupted / "report.html").read_text()
    results = report_variable(html, "results")
    categories = report_variable(html, "categories")
    figures = sorted(f"figs/{p.name}" for p in (uninterrupted / "figs").glob("*.pdf"))
    assert {"figs/fig2.pdf", "figs/fig3.pdf", "figs/fig4.pdf"} <= set(figures)
    for path in figures:
        assert results[path]["caption"].strip(), path
        # categorized by figure: figs/figN*.pdf under a category "Fig. N..."
        (category,) = [name for name, subs in categories.items()
                       if any(path in items for items in subs.values())]
        number = re.match(r"figs/fig(\d+)", path)
        if number:
            assert category.startswith(f"Fig. {number.group(1)}"), (path, category)
    for path in ("figs/fig2.pdf", "figs/fig3.pdf", "figs/fig4.pdf"):
        caption = " ".join(results[path]["caption"].split())
        assert "Shows." in caption and "Paper's claim." in caption, path
        # rendered with the run's config and inputs
        assert "snakemake." not in caption and "{{" not in caption, path
        assert (f"{SMOKE_CONFIG['packings_per_seed']}</tt> packings per parameter point"
                in caption), path
    assert "results/aggregate/ga/N12_Na16.nc" in results["figs/fig3.pdf"]["caption"]
    assert "N = 12" in results["figs/fig3.pdf"]["caption"]  # figures.main_N of the smoke config
    description = report_variable(html, "workflow_desc")
    assert "Configuration of this run" in description and "snakemake." not in description
    for entry in SMOKE_CONFIG["studies"]:
        assert f"N = {entry['N']}" in description
