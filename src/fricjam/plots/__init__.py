"""Figures of the paper: 2, 3, 4 (and ``fig3_measured``, GA mobilization against the measured
friction) from aggregate datasets (``fricjam.stages.aggregate``), 5 and
``fig5_cs`` from vibrations aggregates (``fricjam.stages.aggregate_modes``), 1 from packing and
contacts datasets (``fig1``, see ``INPUT_STAGES``).

``make_figure(name, aggregate_datasets, output_path)`` picks the datasets it needs by their
``model``, ``N``, ``Na`` attributes, draws the figure (``fig2``, ``fig3``, ``fig4`` modules)
and writes it atomically (``fricjam.io.atomic_write``); the format follows the suffix of
``output_path`` (pdf by default). Every aggregate figure needs a GA and a CS aggregate; a
frictionless aggregate (``mu = 0``) is optional and drawn as a horizontal reference line
(the ``mu -> 0`` limit) where the paper has one. matplotlib is imported only here, lazily,
with the Agg canvas.
"""

from __future__ import annotations

from typing import Sequence

from ..io import curve_of
from ..models import MAIN_NA

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig5_cs", "fig3_measured")
#: Stages (the ``stage`` attribute) of the datasets each figure reads. Aggregate figures get
#: a ``Selection``; the others get the datasets and the figure's keyword options.
INPUT_STAGES = {"fig1": ("packing", "contacts"), "fig2": ("aggregate",),
                "fig3": ("aggregate",), "fig4": ("aggregate",), "fig3_measured": ("aggregate",),
                "fig5": ("aggregate_modes",), "fig5_cs": ("aggregate_modes",)}
#: Models each figure cannot do without (the workflow's default rule skips a figure whose
#: models the study lacks).
REQUIRED_MODELS = {"fig2": ("ga", "cs"), "fig3": ("ga", "cs"), "fig4": ("ga", "cs"),
                   "fig3_measured": ("ga",), "fig5": ("ga",), "fig5_cs": ("ga", "cs")}


class Selection:
    """Aggregate datasets by model, checked for duplicates."""

    def __init__(self, datasets: Sequence):
        self.by_key = {}
        for ds in datasets:
            key = curve_of(ds)
            if key in self.by_key:
                raise ValueError(f"two aggregate datasets for model={key[0]}, N={key[1]}, "
                                 f"Na={key[2]}")
            if "mu" not in ds.coords and "mu" not in ds.variables:
                raise ValueError(f"aggregate dataset {key} has no mu coordinate")
            self.by_key[key] = ds

    def model(self, model: str) -> list:
        """Datasets of ``model`` sorted by ``(N, Na)``."""
        return [self.by_key[k] for k in sorted(k for k in self.by_key if k[0] == model)]

    def require(self, figure: str, models: Sequence[str]) -> None:
        missing = [m for m in models if not self.model(m)]
        if missing:
            have = ", ".join(f"{m} N={n} Na={a}" for m, n, a in sorted(self.by_key)) or "none"
            raise ValueError(f"{figure} needs aggregate datasets of model(s) "
                             f"{', '.join(missing)} (given: {have})")

    def main(self, model: str):
        """The largest-N dataset of ``model`` (GA: ``Na = 16`` when present, else the
        smallest Na at that N); None when there is none."""
        items = self.model(model)
        if not items:
            return None
        n_max = max(int(ds.attrs["N"]) for ds in items)
        at_n = [ds for ds in items if int(ds.attrs["N"]) == n_max]
        for ds in at_n:
            if int(ds.attrs["Na"]) == MAIN_NA:
                return ds
        return min(at_n, key=lambda ds: int(ds.attrs["Na"]))

    def frictionless(self, n: int | None = None):
        """The frictionless dataset at ``N = n`` if present, else the largest N; or None."""
        items = self.model("frictionless")
        if not items:
            return None
        for ds in items:
            if n is not None and int(ds.attrs["N"]) == int(n):
                return ds
        return items[-1]


def make_figure(name: str, aggregate_datasets: Sequence, output_path, **options):
    """Draw figure ``name`` into ``output_path`` from datasets of its ``INPUT_STAGES``
    (fig2-4: aggregate datasets; fig1: packing and contacts datasets, options ``curves``
    and ``max_rattlers`` of ``fig1.draw``). Returns None, or the figure's one-line
    description of what it drew (fig1). Raises ``ValueError`` for an unknown name, a
    missing dataset or an option the figure does not take."""
    if name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}: choose one of {', '.join(FIGURES)}")
    datasets = list(aggregate_datasets)
    if not datasets:
        raise ValueError(f"{name} needs {' and '.join(INPUT_STAGES[name])} datasets, none given")
    if INPUT_STAGES[name] == ("aggregate",):
        if options:
            raise ValueError(f"{name} takes no options, got {', '.join(sorted(options))}")
        selection = Selection(datasets)
        selection.require(name, REQUIRED_MODELS[name])
        inputs, options = (selection,), {}
    else:
        inputs = (datasets,)

    from importlib import import_module

    from .style import style_context, write_figure

    module = import_module(f".{name}", __name__)
    with style_context():
        drawn = module.draw(*inputs, **options)
        fig, summary = drawn if isinstance(drawn, tuple) else (drawn, None)
        write_figure(fig, output_path)
    return summary
