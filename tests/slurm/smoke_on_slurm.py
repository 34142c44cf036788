"""Run the smoke study on a one-node SLURM cluster and compare it with a local run.

    python tests/slurm/smoke_on_slurm.py [--workdir DIR] [--keep]

Needs root and Debian's slurm-wlm, slurmdbd, munge and mariadb-server. The script re-runs
itself inside a new network namespace (`unshare --net`) that has only loopback, with the
extra address 127.0.0.2/8 on `lo` (name resolution of the node fails without it), because
slurmctld, slurmdbd and mariadbd listen on all addresses. Inside it starts, in order,
munged (own key and socket), mariadbd (scratch data directory), slurmdbd (accounting: the
executor plugin polls job states with sacct), slurmctld and slurmd; runs the smoke study
twice at the same time, once with `--cores 2` and once with `--executor slurm --workflow-profile
workflow/profiles/slurm`, the pack jobs as a job array; compares the netCDF data variables
of every results file of the two runs (every stage) (attributes and the variables in seconds, wall
and CPU time per packing, are excluded: they measure the machine); and stops
every daemon it started, by pid, in reverse order.

The configuration goes to /etc/slurm/slurm.conf and /etc/slurm/slurmdbd.conf, because the
plugin's job step removes SLURM_* variables (SLURM_CONF too) before calling srun. Files
already there are moved aside and put back at the end.

It prints (and writes to WORKDIR/slurm_test.log) the daemon start time, the number of SLURM
jobs, the wall time of both runs and the comparison; the exit code is 0 only when every
file is equal.
"""

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEFILE = ROOT / "Snakefile"
SMOKE = ROOT / "config" / "smoke.yaml"
PROFILE = ROOT / "workflow" / "profiles" / "slurm"
ETC = Path("/etc/slurm")
CONFIGS = ("slurm.conf", "slurmdbd.conf")
BINARIES = ("munged", "munge", "unmunge", "mariadbd", "mariadb-install-db", "mariadb-admin",
            "slurmdbd", "slurmctld", "slurmd", "sbatch", "sacct", "sacctmgr", "scontrol",
            "sinfo", "squeue", "scancel", "srun", "unshare", "ip")
CLUSTER = "fricjamtest"
DB_PORT = 3306


def missing_prerequisites():
    """Why this machine cannot run the test, or None."""
    if os.geteuid() != 0:
        return "needs root (daemons, /etc/slurm, network namespace)"
    missing = [name for name in BINARIES if shutil.which(name) is None]
    if missing:
        return ("missing " + ", ".join(missing)
                + " (apt-get install slurm-wlm slurmdbd munge mariadb-server)")
    running = sorted(name for name in running_commands()
                     if name in ("slurmctld", "slurmd", "slurmdbd"))
    if running:
        return f"a SLURM daemon already runs on this machine ({', '.join(running)})"
    return None


def running_commands():
    names = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                names.add((entry / "comm").read_text().strip())
            except OSError:
                pass
    return names


class Log:
    """Lines with a time stamp to stdout and to a file."""

    def __init__(self, path):
        self.file = open(path, "a")
        self.start = time.monotonic()

    def __call__(self, message):
        line = f"[{time.monotonic() - self.start:7.1f} s] {message}"
        print(line, flush=True)
        self.file.write(line + "\n")
        self.file.flush()


class Cluster:
    """munged, mariadbd, slurmdbd, slurmctld and slurmd, started in that order under `work`."""

    def __init__(self, work, log):
        self.work = work
        self.log = log
        self.daemons = []  # (name, Popen), in start order
        self.moved = []  # (original, backup) of /etc/slurm files moved aside
        self.written = []
        self.host = socket.gethostname().split(".")[0]

    # ------------------------------------------------------------------ configuration
    def write_configs(self):
        w = self.work
        for name in ("state", "spool", "munge", "db", "run"):
            (w / name).mkdir(mode=0o700, parents=True, exist_ok=True)
        key = w / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        self.munge_socket = w / "munge" / "munge.socket"
        auth = f"AuthType=auth/munge\nAuthInfo=socket={self.munge_socket}\n"
        cpus = os.cpu_count()
        with open("/proc/meminfo") as meminfo:
            total_kb = int(meminfo.readline().split()[1])
        memory_mb = int(total_kb / 1024 * 0.9)
        slurm_conf = (
            f"ClusterName={CLUSTER}\n"
            f"SlurmctldHost={self.host}(127.0.0.1)\n"
            "SlurmUser=root\n"
            "SlurmdUser=root\n"
            + auth +
            f"StateSaveLocation={w / 'state'}\n"
            f"SlurmdSpoolDir={w / 'spool'}\n"
            f"SlurmctldPidFile={w / 'run' / 'slurmctld.pid'}\n"
            f"SlurmdPidFile={w / 'run' / 'slurmd.pid'}\n"
            f"SlurmctldLogFile={w / 'slurmctld.log'}\n"
            f"SlurmdLogFile={w / 'slurmd.log'}\n"
            "ProctrackType=proctrack/linuxproc\n"
            "TaskPlugin=task/none\n"
            "MpiDefault=none\n"
            "SelectType=select/cons_tres\n"
            "SelectTypeParameters=CR_CPU\n"
            "SchedulerType=sched/backfill\n"
            "AccountingStorageType=accounting_storage/slurmdbd\n"
            "AccountingStorageHost=localhost\n"
            # the munge socket of connections to slurmdbd (AuthInfo covers the others)
            f"AccountingStoragePass={self.munge_socket}\n"
            "JobAcctGatherType=jobacct_gather/none\n"
            "JobCompType=jobcomp/none\n"
            "ReturnToService=2\n"
            "MailProg=/bin/true\n"
            "MinJobAge=300\n"
            f"NodeName={self.host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb}"
            " State=UNKNOWN\n"
            "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n"
        )
        slurmdbd_conf = (
            auth +
            "DbdHost=localhost\n"
            "SlurmUser=root\n"
            f"PidFile={w / 'run' / 'slurmdbd.pid'}\n"
            f"LogFile={w / 'slurmdbd.log'}\n"
            "StorageType=accounting_storage/mysql\n"
            "StorageHost=127.0.0.1\n"
            f"StoragePort={DB_PORT}\n"
            "StorageUser=root\n"
            "StorageLoc=slurm_acct_db\n"
        )
        ETC.mkdir(parents=True, exist_ok=True)
        for name, text in zip(CONFIGS, (slurm_conf, slurmdbd_conf)):
            path = ETC / name
            if path.exists():
                backup = path.with_name(f"{name}.before-fricjam-test")
                os.replace(path, backup)
                self.moved.append((path, backup))
            path.write_text(text)
            path.chmod(0o600)
            self.written.append(path)

    def restore_configs(self):
        for path in self.written:
            path.unlink(missing_ok=True)
        for path, backup in self.moved:
            os.replace(backup, path)
        self.written, self.moved = [], []

    # ------------------------------------------------------------------ daemons
    def spawn(self, name, argv):
        out = open(self.work / f"{name}.out", "w")
        process = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL)
        self.daemons.append((name, process))
        self.log(f"started {name} (pid {process.pid})")
        return process

    def wait_for(self, name, check, timeout=60):
        """Poll `check()` until it is true; fail if a daemon died or time ran out."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for daemon, process in self.daemons:
                if process.poll() is not None:
                    raise RuntimeError(
                        f"{daemon} exited with {process.returncode}: "
                        + (self.work / f"{daemon}.out").read_text()[-2000:])
            if check():
                return
            time.sleep(0.5)
        raise RuntimeError(f"{name} not ready after {timeout} s")

    def start(self):
        w = self.work
        self.write_configs()
        self.spawn("munged", [
            "munged", "--foreground", "--force", f"--socket={self.munge_socket}",
            f"--key-file={w / 'munge' / 'munge.key'}", f"--pid-file={w / 'run' / 'munged.pid'}",
            f"--log-file={w / 'munged.log'}", f"--seed-file={w / 'munge' / 'munged.seed'}"])
        self.wait_for("munged", lambda: succeeds(
            f"munge -S {self.munge_socket} -n | unmunge -S {self.munge_socket}", shell=True))

        subprocess.run(["mariadb-install-db", "--no-defaults", f"--datadir={w / 'db'}",
                        "--user=root", "--auth-root-authentication-method=normal",
                        "--skip-test-db"],
                       check=True, capture_output=True)
        self.db_socket = w / "run" / "mariadb.sock"
        self.spawn("mariadbd", [
            "mariadbd", "--no-defaults", f"--datadir={w / 'db'}", "--user=root",
            f"--socket={self.db_socket}", "--bind-address=127.0.0.1", f"--port={DB_PORT}",
            f"--pid-file={w / 'run' / 'mariadb.pid'}", "--skip-grant-tables",
            "--innodb-buffer-pool-size=64M"])
        self.wait_for("mariadbd", lambda: succeeds(
            ["mariadb-admin", "--no-defaults", f"--socket={self.db_socket}", "ping"]))

        self.spawn("slurmdbd", ["slurmdbd", "-D"])
        self.wait_for("slurmdbd", lambda: succeeds(["sacctmgr", "-n", "list", "cluster"]))

        self.spawn("slurmctld", ["slurmctld", "-D", "-i"])
        self.wait_for("slurmctld", lambda: succeeds(["scontrol", "ping"]))
        self.spawn("slurmd", ["slurmd", "-D", "-N", self.host])
        self.wait_for("slurmd", self.node_idle)

    def node_idle(self):
        result = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"],
                                capture_output=True, text=True)
        return result.returncode == 0 and result.stdout.strip() == "idle"

    def stop(self):
        """Cancel the cluster's jobs (all of them are this run's; slurmstepd would outlive
        slurmd), then SIGTERM to each daemon, newest first, by pid; SIGKILL after 20 s."""
        if any(name == "slurmctld" and process.poll() is None
               for name, process in self.daemons):
            subprocess.run(["scancel", "--user=root"], capture_output=True)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline and subprocess.run(
                    ["squeue", "-h", "-o", "%i"], capture_output=True, text=True).stdout.strip():
                time.sleep(1)
        for name, process in reversed(self.daemons):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
            self.log(f"stopped {name} (pid {process.pid}, exit {process.returncode})")
        self.daemons = []
        self.restore_configs()


def succeeds(command, shell=False):
    return subprocess.run(command, shell=shell, capture_output=True).returncode == 0


class Snakemake:
    """One Snakemake run of the smoke study in `workdir`, started at once; `wait()` gives
    (wall time in s, output) and raises when it failed."""

    def __init__(self, workdir, *args):
        exe = Path(sys.executable).with_name("snakemake")
        command = [str(exe) if exe.exists() else "snakemake", "-s", str(SNAKEFILE),
                   "--directory", str(workdir), "--configfile", str(SMOKE), *args]
        self.args = args
        self.log = workdir / "snakemake.log"
        self.start = time.monotonic()
        with open(self.log, "w") as out:
            self.process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, cwd=workdir)
        # notes the end time while the caller waits for something else
        self.waiter = threading.Thread(target=self._note_end, daemon=True)
        self.waiter.start()

    def _note_end(self):
        self.process.wait()
        self.end = time.monotonic()

    def wait(self):
        self.waiter.join()
        wall = self.end - self.start
        output = self.log.read_text()
        if self.process.returncode != 0:
            raise RuntimeError(f"snakemake {' '.join(self.args)} failed:\n{output[-6000:]}")
        return wall, output

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait()


def steps_done(output):
    """The final 'N of M steps (100%) done' of a Snakemake log, or '?'."""
    lines = [line for line in output.splitlines() if line.endswith("steps (100%) done")]
    return lines[-1].split(" of ")[0] if lines else "?"


def compare(local, remote):
    """(equal, different) lists of results files; raises when the file sets differ."""
    import numpy as np
    import xarray as xr

    files = {}
    for run in (local, remote):
        # every stage: packings, stability, contacts, aggregate and any added later
        files[run] = sorted(p.relative_to(run) for p in (run / "results").rglob("*.nc"))
    if not files[local]:
        raise RuntimeError(f"the local run wrote no results files under {local}")
    if files[local] != files[remote]:
        raise RuntimeError("different sets of results files: "
                           f"{sorted(set(files[local]) ^ set(files[remote]))}")
    equal, different = [], []
    for name in files[local]:
        with xr.open_dataset(local / name) as a, xr.open_dataset(remote / name) as b:
            names = sorted(set(a.data_vars) - timings(a))
            same = names == sorted(set(b.data_vars) - timings(b)) and all(
                a[v].dims == b[v].dims and a[v].shape == b[v].shape
                and np.array_equal(a[v].values, b[v].values,
                                   equal_nan=a[v].dtype.kind in "fc")
                for v in names)
        (equal if same else different).append(str(name))
    return equal, different


def timings(dataset):
    """Data variables that measure the machine, not the physics: those in seconds, such as
    wall_time_s and cpu_time_s per packing (the models have no time unit of their own)."""
    return {name for name, variable in dataset.data_vars.items()
            if variable.attrs.get("units") == "s" or name.endswith("_time_s")}


def slurm_job_count():
    """SLURM jobs (array tasks counted singly) in the accounting database, which is new and
    holds this study's jobs only: (count, job arrays among them, {state: count})."""
    result = subprocess.run(["sacct", "-X", "-n", "-P", "-a", "-o", "JobID,State",
                             "-S", "now-1days"], capture_output=True, text=True, check=True)
    rows = [line.split("|") for line in result.stdout.splitlines() if line]
    states = {}
    for _, state in rows:
        states[state] = states.get(state, 0) + 1
    arrays = len({job.split("_")[0] for job, _ in rows if "_" in job})
    return len(rows), arrays, states


def run(work, log):
    log(f"work directory {work}")
    local = work / "local"
    remote = work / "slurm"
    local.mkdir()
    remote.mkdir()
    # The local run is CPU-bound and the SLURM run mostly waits (sbatch, job start-up,
    # polling), so they run side by side.
    local_run = Snakemake(local, "--cores", "2")
    cluster = Cluster(work / "cluster", log)
    (work / "cluster").mkdir()
    t0 = time.monotonic()
    try:
        cluster.start()
        log(f"daemons up in {time.monotonic() - t0:.1f} s "
            f"(munged, mariadbd, slurmdbd, slurmctld, slurmd on {cluster.host})")
        wall, output = Snakemake(
            remote, "--executor", "slurm", "--workflow-profile", str(PROFILE),
            "--slurm-no-account", "--slurm-init-seconds-before-status-checks", "2",
            "--slurm-array-jobs", "pack", "--latency-wait", "5").wait()
        log(f"SLURM run: {steps_done(output)} Snakemake jobs, {wall:.0f} s wall time")
        jobs, arrays, states = slurm_job_count()
        log(f"SLURM jobs: {jobs} ({arrays} job array(s) among them), states {states}")
        wall, output = local_run.wait()
        log(f"local run (--cores 2): {steps_done(output)} Snakemake jobs, "
            f"{wall:.0f} s wall time")
    finally:
        local_run.stop()
        cluster.stop()
    equal, different = compare(local, remote)
    stages = sorted({Path(name).parts[1] for name in equal + different})
    log(f"equal to the local run: {len(equal)} of {len(equal) + len(different)} results "
        f"files ({', '.join(stages)}); different: {different or 'none'}")
    return not different and states == {"COMPLETED": jobs}


def in_namespace(args):
    """The part that runs inside the network namespace."""
    # a SIGTERM (CI, pytest timeout) unwinds through the finally that stops the daemons
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    subprocess.run(["ip", "addr", "add", "127.0.0.2/8", "dev", "lo"], check=True)
    work = Path(args.workdir)
    log = Log(work / "slurm_test.log")
    try:
        ok = run(work, log)
    except Exception as error:  # noqa: BLE001 - report any failure in the log, then fail
        log(f"FAILED: {error}")
        return 1
    log("PASSED" if ok else "FAILED")
    return 0 if ok else 1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workdir", help="scratch directory (default: a new temporary one)")
    parser.add_argument("--keep", action="store_true", help="keep the scratch directory")
    parser.add_argument("--in-namespace", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.in_namespace:
        return in_namespace(args)
    reason = missing_prerequisites()
    if reason:
        print(f"smoke_on_slurm: cannot run: {reason}", file=sys.stderr)
        return 2
    work = Path(args.workdir or tempfile.mkdtemp(prefix="fricjam-slurm-"))
    work.mkdir(parents=True, exist_ok=True)
    code = subprocess.call(["unshare", "--net", sys.executable, __file__,
                            "--in-namespace", "--workdir", str(work)])
    if not args.keep and not args.workdir and code == 0:
        shutil.rmtree(work, ignore_errors=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
