"""The summary ``fricjam info`` prints of any fricjam dataset: provenance, key attributes,
every attribute, status counts, packing-fraction statistics and the range of each numeric
per-packing (or per-``mu``) variable."""

from __future__ import annotations

import numpy as np


def _statistics(label: str, values: np.ndarray) -> str:
    if values.size == 0:
        return f"{label}: no packings"
    std = f"{np.std(values, ddof=1):.6g}" if values.size > 1 else "n/a"
    return f"{label}: mean {np.mean(values):.6g}, std {std} ({values.size} packings)"


def describe(ds, path: str) -> str:
    """The summary of dataset ``ds`` read from ``path``, as lines of text."""
    from ..io import status_names
    from ..progress import format_duration

    a = ds.attrs
    mu = a.get("mu")
    lines = [f"{path}: fricjam schema {a.get('fricjam_schema')}, written by fricjam "
             f"{a.get('fricjam_version', '?')}, stage {a.get('stage', 'packings')}",
             f"model {a.get('model')}, N {a.get('N')}, Na {a.get('Na')}"
             + (f", mu {mu:g}" if isinstance(mu, (int, float, np.number)) else "")
             + f", seed {a.get('seed', '-')}, " + ", ".join(f"{k} {v}" for k, v in ds.sizes.items()),
             "attributes:"]
    for key, value in a.items():
        text = str(value).replace("\n", "\n    ")
        lines.append(f"  {key} = {text}")
    if "status" in ds:
        lines.append("status counts:")
        names = status_names(ds)
        meanings = str(ds["status"].attrs["flag_meanings"]).split()
        for name in meanings + sorted(set(names) - set(meanings)):
            lines.append(f"  {name:<24}{int(np.sum(names == name))}")
    if "phi" in ds and "status" in ds and ds["phi"].dims == ("packing",):
        phi = ds["phi"].values.astype(float)
        lines.append(_statistics("phi (all)", phi))
        lines.append(_statistics("phi (status ok)", phi[status_names(ds) == "ok"]))
    dim = "packing" if "packing" in ds.sizes else "mu"
    lines.append(f"variables along {dim} (finite values):")
    for name, var in ds.data_vars.items():
        if var.dims != (dim,) or var.dtype.kind not in "biuf" or name == "status":
            continue
        values = np.asarray(var.values, dtype=float)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            lines.append(f"  {name:<32} no finite values")
            continue
        std = f"{np.std(finite, ddof=1):.6g}" if finite.size > 1 else "n/a"
        lines.append(f"  {name:<32} mean {np.mean(finite):.6g}, std {std}, "
                     f"min {np.min(finite):.6g}, max {np.max(finite):.6g} ({finite.size})")
    if "wall_time_s" in ds:
        lines.append(f"wall time: total {format_duration(float(np.sum(ds['wall_time_s'].values)))}")
    return "\n".join(lines)
