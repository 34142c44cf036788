"""Interaction kernels (GA asperities, CS tangential springs, frictionless disks) and the
descriptor of each model (docs/model.md#ga-model, #cs-model and #frictionless-disks).

Code above the kernels asks the descriptor what a model is (``get_model(name).rotates``,
``.dofs``, ...) instead of comparing its name; the kernels keep flat arrays and dispatch on
``Model.id``.
"""

from __future__ import annotations

from dataclasses import dataclass

MODELS = ("frictionless", "ga", "cs")
#: CS tangential-to-normal stiffness ratio ``k_t / k_n``, the default of every record and
#: function that takes one (docs/model.md#cs-model).
KT_RATIO = 1.0 / 3.0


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
