"""The workflow's stages, one module per ``fricjam`` verb and Snakemake rule (the
``validate`` verb and rule write ``results/stability`` files).

Each stage reads datasets (or parameters), computes with the physics and analysis layers,
and returns a new dataset that ``fricjam.io`` writes; none of them parses arguments or
prints. ``_common`` holds what the per-packing stages share, ``_markdown`` the table
layout of the side studies' Markdown.

- ``pack``: a batch of packings of one parameter point and seed (``results/packings``).
- ``validate``: rattlers and mechanical stability (``results/stability``).
- ``contacts``: contact numbers, mobilization and the flat bond table (``results/contacts``).
- ``modes``: vibrational modes of stable packings (``results/modes``).
- ``response``: quasistatic response to compression and shear (``results/response``).
- ``aggregate``: per-(model, N, Na) averages of contacts files over seeds and ``mu``.
- ``aggregate_modes``: the same for modes and response files (densities of states,
  overlaps).
- ``twins``: the first CS and GA packings of one seed with one contact network (Fig. 1).
- ``speed_accuracy``: ensembles of protocol settings and simpler models against the
  default setting's (``figs/speed_accuracy.pdf``).
- ``ga_geometry``: readings of the GA geometry, each an ensemble per point, and the
  paper's statements judged per reading (``figs/ga_geometry.pdf``).
- ``stability_study``: statuses, iterations and condition numbers against friction, and
  the sliding test's friction tables (``figs/stability.pdf``).
- ``finite_size``: the observables against ``N``, their fits and limits ``N -> inf``
  (``figs/finite_size.pdf``); ``finite_size_report`` reads its tables as text.
- ``claims``: the paper's headline claims measured on a study's aggregates.
- ``info``: the summary ``fricjam info`` prints of any dataset.
- ``export``: one packing as extended XYZ or LAMMPS data text (docs/export.md).
"""
