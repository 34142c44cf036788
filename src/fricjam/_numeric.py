"""One place for numeric flags shared by every numba kernel.

Physics kernels are float64, cached on disk so that workflow jobs do not recompile, and
never use fastmath (it would reorder sums and break bitwise reproducibility).
"""

import hashlib
import os
import pathlib

import numba


def _cache_dir(root: pathlib.Path = pathlib.Path(__file__).parent) -> str | None:
    """Where numba caches the kernels: a folder named by a hash of every source file of
    the package ``root`` (under ``$XDG_CACHE_HOME/fricjam``, by default ``~/.cache/fricjam``), or
    None when ``NUMBA_CACHE_DIR`` is set (the user's choice stands).

    Numba invalidates a cached function only when its own file changes, not when a kernel
    it calls (and inlines) from another file does: after an update that touches only
    ``minimize.py``, the cached quench loop would keep the old relaxation. One folder per
    state of the sources makes every change recompile everything (about a minute).
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    base = pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache")
    return str(base / "fricjam" / f"numba-{digest.hexdigest()[:16]}")


_CACHE_DIR = _cache_dir()
if _CACHE_DIR is not None:  # read when a kernel is decorated, so before any is
    numba.config.CACHE_DIR = _CACHE_DIR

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
