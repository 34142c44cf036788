"""One packing of a packing file as text that other tools read (docs/export.md;
``fricjam export``): an extended XYZ frame (OVITO, ASE, and freud through ASE) or a LAMMPS
data file (``atom_style sphere``).

Both keep the particle order of the packing file (the first half small disks, the second
half large) and write every float as its ``repr``, so it reads back to the same double.
Lengths are in box units, the simulation length unit ``L`` of the packing file (the box
side is ``box_length`` of them, 1 by default); angles in rad. Both carry the metadata
``model N Na mu phi status seed packing fricjam_version`` as ``key=value`` pairs (the
extended XYZ comment line, the LAMMPS title line): ``packing`` is the index ``k`` in the
file, ``fricjam_version`` the version that wrote the packing file.
"""

from __future__ import annotations

import numpy as np

#: Species letter of the extended XYZ ``species`` column, by ``species`` (0 small, 1 large).
SPECIES = ("S", "L")


def _real(value) -> str:
    return repr(float(value))


def _packing(ds, k: int):
    """``(k, state, species)`` of packing ``k`` (``io.packing_state``, ``k`` made
    non-negative); ``ValueError`` when its coordinates or radii are not finite."""
    from .. import io
    from ._common import finite_state

    state = io.packing_state(ds, k)
    k = k % ds.sizes["packing"]
    if not finite_state(state):
        raise ValueError(f"packing {k} has non-finite coordinates or radii (status "
                         f"{io.status_names(ds)[k]}): nothing to export")
    return k, state, np.asarray(ds["species"].values, dtype=np.int64)


def metadata(ds, k: int) -> str:
    """The ``key=value`` pairs of packing ``k``: ``model N Na mu phi status seed packing
    fricjam_version`` (floats as ``repr``)."""
    from ..io import status_names

    a = ds.attrs
    values = {"model": a["model"], "N": int(a["N"]), "Na": int(a["Na"]), "mu": float(a["mu"]),
              "phi": float(ds["phi"].values[k]), "status": status_names(ds)[k],
              "seed": int(a["seed"]), "packing": k, "fricjam_version": a["fricjam_version"]}
    return " ".join(f"{key}={_real(v) if isinstance(v, float) else v}"
                    for key, v in values.items())


def extxyz_text(ds, k: int) -> str:
    """Packing ``k`` of a packing dataset as one extended XYZ frame.

    Line 1: the number of disks. Line 2::

        Lattice="L 0 0 0 L 0 0 0 Lz" Properties=... pbc="T T F" model=... N=... ...

    ``L`` is the box side; the disks lie in the plane z = 0 of a box periodic in x and y
    only, whose z extent ``Lz`` is the largest outer diameter (a flat but non-degenerate
    cell). Then one line per disk, with the columns of ``Properties``:

    - ``species:S:1``: ``S`` small, ``L`` large;
    - ``pos:R:3``: ``x y 0``, with ``x, y`` in ``[0, L)``;
    - ``Z:I:1``: 1 small, 2 large (the LAMMPS atom type). ASE needs atomic numbers and takes
      them from this column, so it reads the disks as H and He: labels, not chemistry;
    - ``radius:R:1``: the outer radius ``s``;
    - ``theta:R:1``: the orientation (rad);
    - GA only, ``n_asperities:I:1``, ``asperity_radius:R:1`` (``a``), ``rim_radius:R:1``
      (``R``) and ``core_radius:R:1`` (``C``): asperity ``j`` of disk ``i`` is a disk of
      radius ``a_i`` centred at ``(x_i, y_i) + R_i (cos, sin)(theta_i + 2 pi j / n_i)``,
      ``j = 0 .. n_i - 1``, around a core of radius ``C_i`` (``R_i``, ``R_i - a_i``, or 0
      for no core: the file's ``ga_core`` reading); ``s_i = R_i + a_i``.

    Then the metadata pairs (module docstring). ``IndexError`` when ``k`` is out of range,
    ``ValueError`` when the packing is not finite.
    """
    from ..models import get_model

    k, state, species = _packing(ds, k)
    box = _real(state.box_length)
    lz = _real(2.0 * np.max(state.outer_radius))
    properties = "species:S:1:pos:R:3:Z:I:1:radius:R:1:theta:R:1"
    columns = [[SPECIES[t] for t in species], state.x, state.y, [0.0] * state.n, species + 1,
               state.outer_radius, state.theta]
    if get_model(state.model).asperities:
        properties += (":n_asperities:I:1:asperity_radius:R:1:rim_radius:R:1"
                       ":core_radius:R:1")
        columns += [state.n_asperities, state.asperity_radius, state.rim_radius,
                    state.core_radius]
    header = (f'Lattice="{box} 0 0 0 {box} 0 0 0 {lz}" Properties={properties} '
              f'pbc="T T F" {metadata(ds, k)}')
    rows = [" ".join(_real(v) if isinstance(v, float) else str(v) for v in row)
            for row in zip(*[np.asarray(c).tolist() for c in columns])]
    return "\n".join([str(state.n), header, *rows]) + "\n"


def lammps_data_text(ds, k: int) -> str:
    """Packing ``k`` of a packing dataset as a LAMMPS data file for ``atom_style sphere``.

    Title line (skipped by LAMMPS): ``fricjam packing`` and the metadata pairs (module
    docstring). Header: ``N atoms``, ``2 atom types`` (1 small, 2 large), the box
    ``0 L xlo xhi``, ``0 L ylo yhi`` and ``-s_max s_max zlo zhi`` (``s_max`` the largest
    outer radius: a thin slab around the plane z = 0 of the disks, as ``dimension 2``
    wants). ``Atoms # sphere``: one line ``atom-ID atom-type diameter density x y z`` per
    disk, with IDs ``1..N`` in file order, the diameter ``2 s``, density 1 (the packing has
    no masses; LAMMPS derives each mass from diameter and density, reset it with ``set``
    as needed) and ``z = 0``. ``atom_style sphere`` has no orientation nor asperities: GA
    disks are written as their outer disks, and ``theta`` and the asperity geometry are in
    the extended XYZ export only. ``IndexError`` when ``k`` is out of range, ``ValueError``
    when the packing is not finite.
    """
    k, state, species = _packing(ds, k)
    box = _real(state.box_length)
    half = float(np.max(state.outer_radius))
    lines = [f"fricjam packing {metadata(ds, k)}", "",
             f"{state.n} atoms", "2 atom types", "",
             f"0.0 {box} xlo xhi", f"0.0 {box} ylo yhi", f"{_real(-half)} {_real(half)} zlo zhi",
             "", "Atoms # sphere", ""]
    for i in range(state.n):
        lines.append(f"{i + 1} {species[i] + 1} {_real(2.0 * state.outer_radius[i])} 1.0 "
                     f"{_real(state.x[i])} {_real(state.y[i])} 0.0")
    return "\n".join(lines) + "\n"


#: Export formats: name -> function ``(ds, k) -> text``.
FORMATS = {"extxyz": extxyz_text, "lammps": lammps_data_text}
