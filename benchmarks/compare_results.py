"""Are two result trees the same study? Compares every file under ``A/results`` with the
one at the same path under ``B/results``: netCDF datasets variable by variable (values,
dtype, dimensions, attributes) and by their global attributes; other files byte for byte.

Measured times (``wall_time_s``, ``cpu_time_s``) and the ``history`` attribute (dates and
commands) differ between any two runs and are left out. Use it to check that a change
which must not move results (a refactoring, a faster kernel said to be exact) leaves a
study bit-identical:

    python benchmarks/compare_results.py RUN_BEFORE RUN_AFTER

Prints one line per file that differs, saying what differs, then the counts; exits 1 when
a file differs or exists on one side only.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

#: Variables and attributes that differ between any two runs of the same study.
TIMINGS = ("wall_time_s", "cpu_time_s")
RUN_ATTRIBUTES = ("history",)


def _same_values(u, v) -> bool:
    import numpy as np

    return (u.dtype == v.dtype and u.dims == v.dims
            and np.array_equal(u.values, v.values, equal_nan=u.dtype.kind in "fc"))


def _text(attrs, skip=()) -> dict:
    return {key: str(value) for key, value in attrs.items() if key not in skip}


def dataset_differences(path_a, path_b) -> list[str]:
    """What differs between two netCDF datasets (empty when they are the same study)."""
    import xarray as xr

    with xr.open_dataset(path_a, decode_times=False) as a, \
            xr.open_dataset(path_b, decode_times=False) as b:
        a, b = a.load(), b.load()
    found = []
    names_a = [n for n in a.variables if n not in TIMINGS]
    names_b = [n for n in b.variables if n not in TIMINGS]
    if sorted(names_a) != sorted(names_b):
        found.append(f"variables {sorted(set(names_a) ^ set(names_b))}")
    for name in sorted(set(names_a) & set(names_b)):
        if not _same_values(a[name], b[name]):
            found.append(f"values of {name}")
        elif _text(a[name].attrs) != _text(b[name].attrs):
            found.append(f"attributes of {name}")
    attrs_a, attrs_b = _text(a.attrs, RUN_ATTRIBUTES), _text(b.attrs, RUN_ATTRIBUTES)
    if attrs_a != attrs_b:
        keys = sorted(k for k in set(attrs_a) | set(attrs_b) if attrs_a.get(k) != attrs_b.get(k))
        found.append(f"global attributes {keys}")
    return found


def compare_trees(root_a, root_b) -> tuple[list[str], int]:
    """Lines describing each difference between ``root_a/results`` and ``root_b/results``,
    and the number of files that are the same."""
    base_a, base_b = pathlib.Path(root_a) / "results", pathlib.Path(root_b) / "results"
    files_a = {p.relative_to(base_a) for p in base_a.rglob("*") if p.is_file()}
    files_b = {p.relative_to(base_b) for p in base_b.rglob("*") if p.is_file()}
    lines = [f"only in {root_a}: {p}" for p in sorted(files_a - files_b)]
    lines += [f"only in {root_b}: {p}" for p in sorted(files_b - files_a)]
    same = 0
    for rel in sorted(files_a & files_b):
        a, b = base_a / rel, base_b / rel
        if rel.suffix == ".nc":
            found = dataset_differences(a, b)
        else:
            found = [] if a.read_bytes() == b.read_bytes() else ["bytes"]
        if found:
            lines.append(f"{rel}: {'; '.join(found)}")
        else:
            same += 1
    return lines, same


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", help="a run directory (holding results/)")
    parser.add_argument("after", help="another run directory")
    args = parser.parse_args(argv)
    for root in (args.before, args.after):
        if not (pathlib.Path(root) / "results").is_dir():
            parser.error(f"{root} has no results directory")
    lines, same = compare_trees(args.before, args.after)
    print("\n".join(lines + [f"{same} files the same, {len(lines)} differ "
                             f"(timings {', '.join(TIMINGS)} and history left out)"]))
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
