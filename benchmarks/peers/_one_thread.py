"""Imported first by every peer benchmark: one thread for every library, set before
numba, numpy, LAMMPS or XLA start their pools, and the folder above on the path, so that
the peers record with the shared helpers of benchmarks/_common.py."""

import os
import sys
from pathlib import Path

for _name in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"
os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                           + " --xla_cpu_multi_thread_eigen=false"
                           + " intra_op_parallelism_threads=1").strip()

sys.path.insert(1, str(Path(__file__).resolve().parents[1]))
