"""GA at small mu_eff: the onset overlap against the depth of the grooves, and <nu>.

Between two neighbouring asperities (radius ``a``, centres ``d = 2 R sin(pi / Na)`` apart
on the rim) the groove is ``h = a - sqrt(a**2 - (d/2)**2)`` deep; at small ``mu_eff`` the
asperities are large circles (``a / R`` in the hundreds) and ``h`` shrinks like
``mu_eff**2``. Once the overlap at onset (set by the quench's ``vtol``) is comparable with
``h``, two disks in contact overlap several asperities because they are compressed, not
because they interlock, and the constraint count exceeds ``3N' - 1``. The table gives, per
packing file (with its contacts file): ``mu_eff``, ``vtol``, the mean asperity-level overlap
at onset, the groove depths of the small and the large disks, their ratio, ``<nu>`` and the
triple contacts per packing (and the stopping rule's ``rotation_residual``). Make the
packings with ``fricjam pack`` (``--vtol`` for the arms), ``fricjam validate`` and
``fricjam contacts``; appends the table (machine, date, commit) to
benchmarks/results/groove_overlap.md.

    python benchmarks/groove_overlap.py PACK.nc CONTACTS.nc [PACK.nc CONTACTS.nc ...]
"""

import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from fricjam.statistics import mean_sem
from _common import record  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "groove_overlap.md"


def groove_depth(rim, asperity, n_asperities):
    """``a - sqrt(a**2 - (d/2)**2)`` with ``d = 2 R sin(pi / Na)``, per disk."""
    half = rim * np.sin(np.pi / n_asperities)
    return asperity - np.sqrt(asperity**2 - half**2)


def row(pack_path, contacts_path):
    pack, contacts = xr.open_dataset(pack_path), xr.open_dataset(contacts_path)
    if str(pack.attrs["model"]) != "ga":
        raise SystemExit(f"groove_overlap: {pack_path} is not a GA packing file")
    ok = np.asarray(contacts["status"].values) == 0
    species = np.asarray(pack["species"].values)
    depth = groove_depth(pack["rim_radius"].values, pack["asperity_radius"].values,
                         pack["n_asperities"].values[None, :])[ok]
    small, large = depth[:, species == 0].mean(), depth[:, species == 1].mean()
    overlap = float(np.mean(pack["mean_overlap"].values[ok]))
    nu, nu_sem, _ = mean_sem(np.asarray(contacts["nu"].values[ok], float))
    triple = float(np.mean(contacts["n_triple"].values[ok]))
    rule = pack.attrs.get("protocol_rotation_residual", "coordinate")
    return (f"| {float(pack.attrs['mu']):g} | {float(pack.attrs['protocol_vtol']):g} | {rule} | "
            f"{int(ok.sum())} | {overlap:.3g} | {small:.3g} / {large:.3g} | "
            f"{overlap / small:.2f} | {nu:.4f} +- {nu_sem:.4f} | {triple:.2f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", metavar="PACK CONTACTS")
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    if len(args.files) % 2:
        parser.error("files come in pairs: a packing file and its contacts file")
    lines = ["| mu_eff | vtol | rotation residual | packings | mean overlap (L) "
             "| groove depth small / large (L) | overlap / depth (small) | <nu> "
             "| triples / packing |",
             "|---|---|---|---|---|---|---|---|---|"]
    lines += [row(p, c) for p, c in zip(args.files[0::2], args.files[1::2])]
    text = "\n".join(lines) + "\n"
    print(text)
    if not args.no_record:
        record(RESULTS, text)


if __name__ == "__main__":
    main()
