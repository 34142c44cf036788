"""One place for numeric flags shared by every numba kernel.

Physics kernels are float64, cached on disk so that workflow jobs do not recompile, and
never use fastmath (it would reorder sums and break bitwise reproducibility).
"""

import os

import numba

# error_model="numpy": a division by zero gives inf/nan (caught as a non-finite status by
# the protocol) instead of raising inside a kernel.
JIT_OPTIONS = {"cache": True, "fastmath": False, "nogil": True, "error_model": "numpy"}

jit = numba.njit(**JIT_OPTIONS)
# for small helpers called in the innermost loops (inlined at numba IR level)
jit_inline = numba.njit(inline="always", **JIT_OPTIONS)


def set_threads(threads: int | None) -> None:
    """Set the number of numba threads (Snakemake passes the rule's ``threads``)."""
    if threads is None:
        env = os.environ.get("FRICJAM_THREADS")
        if env is None:
            return
        threads = int(env)
    if threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
