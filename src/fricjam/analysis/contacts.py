"""Contact tables, contact classes and mobilization of one packing
(docs/model.md#contacts-and-mobilization).

``contact_bonds(model, packing)`` returns a flat bond table, one row per contacting pair
``i < j`` (two disks are in contact when any of their asperity-level interactions (GA) or
their smooth surfaces (CS, frictionless) overlap). Columns:

- ``i``, ``j``: the disks (int64);
- ``f_n``, ``f_t``: the total force ``F`` on ``j`` from ``i`` projected on ``n``, the
  minimum-image unit vector from ``i`` to ``j``, and on ``t = (-n_y, n_x)``: ``f_n = F.n``
  (positive: repulsion), ``f_t = F.t``;
- ``xi = |f_t| / (mu f_n)``: mobilization, ``mu = mu_eff`` for GA, the Coulomb coefficient
  for CS; NaN for frictionless disks (``mu = 0``, ``f_t = 0``: undefined). GA ``xi`` can
  exceed 1 (finite overlaps, other pair types); a sliding CS contact has ``xi = 1``;
- ``n_asperity_contacts``: asperity-level interactions of the pair (GA: asperity-asperity +
  asperity-core + core-asperity; 1 for smooth disks), with the GA split in ``n_aa``,
  ``n_ac`` (asperity of ``i`` on the core of ``j``) and ``n_ca`` (zeros for smooth disks);
- ``sliding``: CS contacts at the Coulomb limit (``k_t |u_t| = mu f_n`` to 1e-9); False for
  the other models;
- ``overlap``: relative overlap, summed over the pair's interactions for GA
  (``sum (d0 - r) / sigma_ij``), ``(sigma_ij - r_ij) / sigma_ij`` for smooth disks.

The bond table is read off ``observables.contact_table``, the per-pair table of every model
in one layout (``observables.ContactTable``).

``ContactSummary().compute(model, packing)`` adds rattlers and the per-packing counts:
``N'``, ``Nr``, ``Npp``, ``z_pp``, ``Ncaa``, ``nu``, single/double/triple asperity contacts
and low/high mobilization, all over contacts between non-rattlers.
"""

import math
from dataclasses import dataclass, fields

import numpy as np

from ..geometry import wrap_positions
from ..models import KT_RATIO, get_model
from ..particles import mu_eff_from_rho
from ..observables import contact_table
from .rattlers import RULES, free_rotations, rattlers_by_rule

#: Mobilization threshold between low (``xi < XI_C``) and high (``xi >= XI_C``) contacts.
XI_C = 0.5
#: Default ``k_t / k_n`` of the CS model (``QuenchParameters.kt_ratio``).


@dataclass
class BondTable:
    """Flat per-contact table of one packing; every array has shape ``(M,)``.

    See the module docstring for the meaning of each column. ``mu`` is the friction
    coefficient used in ``xi`` (0 for frictionless disks), ``model`` the model name.
    """

    model: str
    mu: float
    i: np.ndarray
    j: np.ndarray
    f_n: np.ndarray
    f_t: np.ndarray
    xi: np.ndarray
    n_asperity_contacts: np.ndarray
    n_aa: np.ndarray
    n_ac: np.ndarray
    n_ca: np.ndarray
    sliding: np.ndarray
    overlap: np.ndarray

    def __len__(self) -> int:
        return len(self.i)

    def columns(self) -> dict:
        """The per-contact arrays by name (for a dataset or a DataFrame)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in ("model", "mu")}

    def select(self, mask) -> "BondTable":
        """The rows where ``mask`` is True."""
        mask = np.asarray(mask, dtype=bool)
        return BondTable(self.model, self.mu,
                         **{name: value[mask] for name, value in self.columns().items()})


def _shapes(packing):
    """The particle shapes of a ``protocol.Packing`` (its ``particles``) or of an
    ``io.PackingState`` (the state itself)."""
    return packing if hasattr(packing, "outer_radius") else packing.particles


def packing_mu(model, packing, mu=None) -> float:
    """Friction coefficient of a packing: ``mu`` if given, else the packing's own.

    The packing's own: a ``mu`` attribute (``io.PackingState``) or ``packing.extra['mu']``;
    failing those, for GA, ``mu_eff = 1/sqrt((2 rho / sin(pi/Na))**2 - 1)`` of the small
    disks (``rho = a/R``), the nominal control parameter. CS without any: an error.
    Frictionless: always 0.
    """
    m = get_model(model)
    if m.friction is None:
        return 0.0
    if mu is None:
        mu = getattr(packing, "mu", None)
    if mu is None:
        mu = getattr(packing, "extra", {}).get("mu")
    if mu is None and m.asperities:
        shapes = _shapes(packing)
        small = int(np.argmin(shapes.outer_radius))
        mu = float(mu_eff_from_rho(float(shapes.asperity_radius[small])
                                   / float(shapes.rim_radius[small]),
                                   int(shapes.n_asperities[small])))
    if mu is None:
        raise ValueError("the CS friction coefficient is not stored in the packing: pass mu")
    mu = float(mu)
    if not (mu > 0 and math.isfinite(mu)):
        raise ValueError(f"mu must be a positive finite number, got {mu}")
    return mu


def contact_bonds(model, packing, mu=None, kt_ratio=None,
                  offset: float = 0.0) -> BondTable:
    """Bond table of one ``protocol.Packing`` or ``io.PackingState`` (module docstring).

    ``model``: a name or a ``models.Model``. ``mu``: see ``packing_mu`` (needed for a CS
    ``protocol.Packing``). ``kt_ratio``: the CS ``k_t/k_n`` the packing was made with;
    default the packing's ``kt_ratio`` attribute if it has one, else 1/3 (the
    ``QuenchParameters`` default). ``offset``: Lees-Edwards shift (shear strain times the
    box side), 0 for quench packings. Positions are wrapped into the box on a copy; the
    packing is not modified.
    """
    m = get_model(model)
    mu = packing_mu(m, packing, mu)
    if kt_ratio is None:
        kt_ratio = getattr(packing, "kt_ratio", KT_RATIO)
    box = float(packing.box_length)
    x = np.array(packing.x, dtype=float)
    y = np.array(packing.y, dtype=float)
    wrap_positions(x, y, box, offset)
    tab = contact_table(m, _shapes(packing), x, y, packing.theta, box, offset,
                        getattr(packing, "ut", None) if m.history else None, kt_ratio, mu)
    if m.friction is None:
        xi = np.full(len(tab.i), np.nan)
    else:
        xi = np.abs(tab.f_t) / (mu * tab.f_n)
    return BondTable(model=m.name, mu=mu, i=tab.i, j=tab.j, f_n=tab.f_n, f_t=tab.f_t, xi=xi,
                     n_asperity_contacts=tab.n_asperity_contacts, n_aa=tab.n_aa,
                     n_ac=tab.n_ac, n_ca=tab.n_ca, sliding=tab.sliding,
                     overlap=tab.overlap)


class ContactSummary:
    """Rattlers, contact numbers, contact classes and mobilization of one packing.

    Call ``compute(model, packing, rule='constraints')``; it returns ``self``. Results
    (counts over contacts whose two disks are non-rattlers, unless said otherwise):

    - ``bonds``: the full ``BondTable`` (all contacts, rattlers included);
    - ``rule``: the rattler rule used (``constraints`` or ``paper``, see ``rattler_rule``);
    - ``rattlers``: bool mask, shape ``(N,)``; ``nonrattler_bonds``: bool mask over bonds;
    - ``n_particles`` (N), ``n_nonrattlers`` (N'), ``n_rattlers`` (Nr);
    - ``rattlers_paper``, ``n_rattlers_paper``: the paper's literal rule (fewer than 3
      interparticle contacts, applied once), for comparison; ``rattlers_constraints``,
      ``n_rattlers_constraints``: the iterated constraint-counting rule;
    - ``n_pp`` (Npp): contacting pairs; ``z_pp = 2 Npp / N'`` (NaN when ``N' = 0``);
    - ``n_caa`` (Ncaa): asperity-level contacts (GA); equals ``Npp`` for smooth disks;
    - ``nu``: isostaticity parameter. GA: ``((Ncaa + 1)/3 + Nr)/N`` (1 when
      ``Ncaa = 3N' - 1``); frictionless: ``((Npp + 1)/2 + Nr)/N`` (1 when
      ``Npp = 2N' - 1``); CS: NaN (the count depends on sliding contacts);
    - ``n_isostatic``: the isostatic constraint count, ``3N' - 1`` (GA) or ``2N' - 1``
      (frictionless); NaN for CS;
    - ``n_single``, ``n_double``, ``n_triple``: pairs with 1, 2 and 3 or more asperity-level
      contacts (GA; for smooth disks every pair is single);
    - ``n_low``, ``n_high``: contacts with ``xi < 0.5`` and ``xi >= 0.5`` (both 0 for
      frictionless disks, whose ``xi`` is NaN); ``n_sliding``: CS contacts at the Coulomb limit;
    - ``free_rotations``: bool mask, shape ``(N,)``, of the GA non-rattlers whose rotation no
      contact holds (``rattlers.free_rotations``; all False for smooth disks), and their
      number ``n_free_rotations``.
    """

    SCALARS = ("n_particles", "n_nonrattlers", "n_rattlers", "n_rattlers_paper",
               "n_rattlers_constraints", "n_pp", "z_pp", "n_caa", "nu", "n_isostatic",
               "n_single", "n_double", "n_triple", "n_low", "n_high", "n_sliding",
               "n_free_rotations")

    def compute(self, model: str, packing, rule: str = "constraints", mu=None,
                kt_ratio=None, offset: float = 0.0) -> "ContactSummary":
        """Analyse one packing; ``mu``, ``kt_ratio``, ``offset`` as in ``contact_bonds``."""
        if rule not in RULES:
            raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
        descriptor = get_model(model)
        bonds = contact_bonds(descriptor, packing, mu=mu, kt_ratio=kt_ratio, offset=offset)
        n = len(packing.x)
        by_rule = {r: rattlers_by_rule(descriptor, n, bonds.i, bonds.j,
                                       bonds.n_asperity_contacts, r)
                   for r in RULES}
        rattlers = by_rule[rule]
        kept = ~(rattlers[bonds.i] | rattlers[bonds.j])
        n_kept = n - int(rattlers.sum())
        asp = bonds.n_asperity_contacts[kept]
        xi = bonds.xi[kept]

        self.model = descriptor.name
        self.rule = rule
        self.bonds = bonds
        self.rattlers = rattlers
        self.rattlers_paper = by_rule["paper"]
        self.rattlers_constraints = by_rule["constraints"]
        self.nonrattler_bonds = kept
        self.n_particles = n
        self.n_nonrattlers = n_kept
        self.n_rattlers = n - n_kept
        self.n_rattlers_paper = int(self.rattlers_paper.sum())
        self.n_rattlers_constraints = int(self.rattlers_constraints.sum())
        self.n_pp = int(kept.sum())
        self.z_pp = 2.0 * self.n_pp / n_kept if n_kept else math.nan
        self.n_caa = int(asp.sum())
        if descriptor.isostatic:
            # n_caa: the constraints (one per pair for smooth disks, n_asperity_contacts = 1)
            self.n_isostatic = descriptor.isostatic_contacts(n_kept)
            self.nu = ((self.n_caa + 1) / descriptor.dofs + self.n_rattlers) / n
        else:
            self.n_isostatic = math.nan
            self.nu = math.nan
        self.n_single = int(np.sum(asp == 1))
        self.n_double = int(np.sum(asp == 2))
        self.n_triple = int(np.sum(asp >= 3))
        self.n_low = int(np.sum(xi < XI_C))
        self.n_high = int(np.sum(xi >= XI_C))
        self.n_sliding = int(bonds.sliding[kept].sum())
        self.free_rotations = np.zeros(n, bool)
        if descriptor.asperities:
            self.free_rotations = free_rotations(n, bonds.i, bonds.j, bonds.n_aa + bonds.n_ac,
                                                 bonds.n_aa + bonds.n_ca, rattlers)
        self.n_free_rotations = int(self.free_rotations.sum())
        return self

    def scalars(self) -> dict:
        """The per-packing numbers by name."""
        return {name: getattr(self, name) for name in self.SCALARS}

    def __repr__(self) -> str:
        if not hasattr(self, "bonds"):
            return "ContactSummary(not computed)"
        body = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in self.scalars().items())
        return f"ContactSummary(model={self.model!r}, rule={self.rule!r}, {body})"


def asperity_contact_points(state, i: int, j: int) -> np.ndarray:
    """Contact points ``(m, 2)`` of the GA asperity-level interactions of pair ``(i, j)`` of
    a packing state (``io.PackingState``), measured from the centre of ``i``: on the
    segment between the two interacting centres (asperity or core), at the share of
    ``i``'s radius (``a_i`` or the core radius ``C_i``). The interactions are those of the
    GA pair routine (``models.ga.pair_interactions``), as in the energy and the contact
    table."""
    from ..models import ga

    rows = ga.pair_interactions(i, j, state.x, state.y, state.theta, state.outer_radius,
                                state.rim_radius, state.asperity_radius, state.core_radius,
                                state.n_asperities, state.box_length)
    ri = np.where(rows[:, ga.KI] >= 0, state.asperity_radius[i], state.core_radius[i])
    rj = np.where(rows[:, ga.KJ] >= 0, state.asperity_radius[j], state.core_radius[j])
    share = ri / (ri + rj)
    px = rows[:, ga.LIX] - share * rows[:, ga.DX]
    py = rows[:, ga.LIY] - share * rows[:, ga.DY]
    return np.column_stack([px, py])
