"""Interaction kernels (GA asperities, CS tangential springs, frictionless disks) and the
descriptor of each model (docs/model.md#ga-model, #cs-model and #frictionless-disks).

Code above the kernels asks the descriptor what a model is (``get_model(name).rotates``,
``.dofs``, ...) instead of comparing its name; the kernels keep flat arrays and dispatch on
``Model.id``.
"""

from __future__ import annotations

from dataclasses import dataclass

#: The models, in the order tables and figures list them.
MODELS = ("frictionless", "ga", "cs")
#: The paper's main asperity number (its Figs. 2-5: N = 48, Na = 16): the GA curve that
#: figures, claims and the finite-size differences take where a study has several.
MAIN_NA = 16
#: CS tangential-to-normal stiffness ratio ``k_t / k_n``, the default of every record and
#: function that takes one (docs/model.md#cs-model).
KT_RATIO = 1.0 / 3.0


#: Asperities on a large GA disk: ``round(1.4 Na)`` (``similar``) or ``Na``
#: (``same_count``); ``particles.large_asperity_count``.
LARGE_ASPERITY_CONVENTIONS = ("similar", "same_count")
#: Readings of the asperity-core contact distance (docs/model.md#geometry-readings): the
#: core is the disk through the asperity centres (``rim``, radius ``R``), the disk inside
#: the ring of asperities (``inner``, radius ``R - a``), or absent (``none``).
GA_CORES = ("rim", "inner", "none")
#: Readings of the large disks' asperity size: one ``rho = a/R`` for both species
#: (``common_rho``), each species' ``rho`` from its own asperity count and ``mu_eff``
#: (``own_rho``), or one asperity radius ``a`` for both (``common_radius``).
LARGE_ASPERITY_SIZES = ("common_rho", "own_rho", "common_radius")


@dataclass(frozen=True)
class GAGeometry:
    """The readings of the paper's GA geometry that a set of GA disks is built under
    (docs/model.md#geometry-readings), each field named like its protocol parameter:
    ``large_asperities``, the large disks' asperity count (``LARGE_ASPERITY_CONVENTIONS``);
    ``ga_core``, the core (``GA_CORES``); ``large_asperity_size``, the large disks'
    asperity size (``LARGE_ASPERITY_SIZES``)."""

    large_asperities: str = "similar"
    ga_core: str = "rim"
    large_asperity_size: str = "own_rho"

    def validate(self) -> None:
        """One-line errors naming the bad reading."""
        for name, allowed in (("large_asperities", LARGE_ASPERITY_CONVENTIONS),
                              ("ga_core", GA_CORES),
                              ("large_asperity_size", LARGE_ASPERITY_SIZES)):
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {value!r}")


@dataclass(frozen=True)
class Model:
    """What the layers above the kernels need to know of one model.

    - ``name``: as in datasets, configs and the CLI;
    - ``id``: the kernel dispatch number (``minimize.evaluate``);
    - ``dofs``: generalized coordinates per particle, ``(x, y)`` or ``(x, y, u = s theta)``;
    - ``rotates``: orientations are degrees of freedom (``dofs == 3``);
    - ``asperities``: GA disks carry ``Na`` asperities (``Na = 0`` for the smooth models);
    - ``history``: the state includes the CS tangential-spring history ``ut``;
    - ``friction``: the name of the friction parameter ``mu`` (``mu_eff`` for GA), or None
      for frictionless disks;
    - ``hessian``: stability is judged by the dynamical matrix (GA, frictionless) rather
      than by force and torque balance (CS, path dependent);
    - ``isostatic``: the isostatic count applies, one constraint per asperity-level
      contact (GA) or pair (frictionless); not for CS, whose Coulomb contacts carry one or
      two.
    """

    name: str
    id: int
    dofs: int
    asperities: bool
    history: bool
    friction: str | None
    hessian: bool
    isostatic: bool

    @property
    def rotates(self) -> bool:
        return self.dofs == 3

    def isostatic_contacts(self, n_nonrattlers: int) -> int | None:
        """Contacts of an isostatic packing of ``n_nonrattlers`` disks, ``dofs N' - 1``
        (docs/model.md#isostaticity), or None when the model has no count (CS)."""
        return self.dofs * n_nonrattlers - 1 if self.isostatic else None


FRICTIONLESS = Model("frictionless", 0, dofs=2, asperities=False, history=False,
                     friction=None, hessian=True, isostatic=True)
GA = Model("ga", 1, dofs=3, asperities=True, history=False, friction="mu_eff", hessian=True,
           isostatic=True)
CS = Model("cs", 2, dofs=3, asperities=False, history=True, friction="mu", hessian=False,
           isostatic=False)
DESCRIPTORS = {m.name: m for m in (FRICTIONLESS, GA, CS)}
MODEL_ID = {name: m.id for name, m in DESCRIPTORS.items()}


def get_model(name) -> Model:
    """The descriptor of a model name (a ``Model`` is returned as it is); ``ValueError``
    naming the choices otherwise."""
    if isinstance(name, Model):
        return name
    try:
        return DESCRIPTORS[str(name)]
    except KeyError:
        raise ValueError(f"unknown model {name!r}: one of {', '.join(MODELS)}") from None
