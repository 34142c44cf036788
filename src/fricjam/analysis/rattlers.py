"""Rattlers: disks that the contact network does not hold (docs/model.md#rattlers).

A contact network is a flat bond table ``(bond_i, bond_j, weight)``: one row per contacting
pair, with ``weight`` the number of constraints that pair puts on each of its two disks.
A disk is a rattler when the sum of ``weight`` over its bonds to non-rattlers is below
``min_constraints``. With ``iterate=True`` rattlers are removed and the rule is applied again
until nothing changes (the result is the weighted ``min_constraints``-core of the network and
does not depend on the order of removal); with ``iterate=False`` the rule is applied once,
with every disk counted as a non-rattler.

Rules by model (``rattler_rule``):

============  ===============  =====================  =========  =======
model         rule             weight                 threshold  iterate
============  ===============  =====================  =========  =======
ga            ``constraints``  asperity-level contacts    3       yes
frictionless  ``constraints``  1 per contacting pair      3       yes
cs            ``constraints``  1 per contacting pair      2       yes
any           ``paper``        1 per contacting pair      3       no
============  ===============  =====================  =========  =======

``constraints`` counts constraints, which is what isostaticity is about: an asperity-level
contact is one central force on a rigid disk with 3 degrees of freedom; a frictionless contact
is one central force on a disk with 2 translational degrees of freedom (rotation is free); two
frictional CS contacts can balance force and torque. ``paper`` is the paper's literal wording,
"fewer than three interparticle contacts", applied once: iterating it removes nearly every disk
of a high-friction packing, where ``z`` is near 3.

A GA non-rattler can still have a *free rotation* (``free_rotations``): when every contact
it has is an asperity of another disk pressing on its core, each force points through its
centre, its orientation does not enter the energy, and its rotation is an exact zero mode
of the dynamical matrix although its translations are held.
"""

from typing import NamedTuple

import numpy as np

from ..models import get_model

RULES = ("constraints", "paper")
WEIGHT_KINDS = ("asperity_contacts", "contacts")


class RattlerRule(NamedTuple):
    """A rattler criterion: ``threshold`` constraints, ``weight`` kind, ``iterate`` or not.

    ``weight`` is ``"asperity_contacts"`` (a pair weighs its number of asperity-level
    interactions) or ``"contacts"`` (every contacting pair weighs 1).
    """

    threshold: int
    weight: str
    iterate: bool


def rattler_rule(model, rule: str = "constraints") -> RattlerRule:
    """The rattler criterion of a model: ``(threshold, weight kind, iterate)``.

    ``model`` is a name (``ga``, ``cs``, ``frictionless``) or a ``models.Model``; ``rule``
    is ``constraints`` (default, iterated constraint counting) or ``paper`` (fewer than 3
    interparticle contacts, once).
    """
    m = get_model(model)
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if rule == "paper":
        return RattlerRule(3, "contacts", False)
    if m.asperities:
        return RattlerRule(3, "asperity_contacts", True)
    if m.friction is not None:  # two frictional contacts balance force and torque
        return RattlerRule(2, "contacts", True)
    return RattlerRule(3, "contacts", True)


def find_rattlers(n_particles, bond_i, bond_j, weight, min_constraints, iterate=True):
    """Boolean mask, shape ``(n_particles,)``, ``True`` for rattlers.

    Parameters
    ----------
    n_particles : int
        Number of disks; disks without any bond count as having zero constraints.
    bond_i, bond_j : array of int, shape ``(M,)``
        The two disks of each bond (``0 <= i, j < n_particles``, ``i != j``). A pair listed
        twice counts twice.
    weight : float or array, shape ``(M,)``
        Constraints each bond puts on each of its disks (a scalar applies to every bond).
    min_constraints : float
        A disk is a rattler when its weighted degree over bonds to non-rattlers is below this.
    iterate : bool
        Remove rattlers and repeat until stable (default), or apply the rule once.
    """
    n = int(n_particles)
    if n != n_particles or n < 0:
        raise ValueError(f"n_particles must be a non-negative integer, got {n_particles!r}")
    bi = np.asarray(bond_i)
    bj = np.asarray(bond_j)
    if bi.ndim != 1 or bi.shape != bj.shape:
        raise ValueError(f"bond_i and bond_j must be 1-d of equal length, got {bi.shape}, {bj.shape}")
    if bi.size and not (np.issubdtype(bi.dtype, np.integer) and np.issubdtype(bj.dtype, np.integer)):
        raise ValueError("bond_i and bond_j must be integer arrays")
    bi = bi.astype(np.int64)
    bj = bj.astype(np.int64)
    if bi.size and (min(bi.min(), bj.min()) < 0 or max(bi.max(), bj.max()) >= n):
        raise ValueError(f"bond indices must lie in [0, {n})")
    if np.any(bi == bj):
        raise ValueError("a bond joins a disk to itself")
    w = np.broadcast_to(np.asarray(weight, dtype=float), bi.shape)
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError("weights must be finite and non-negative")

    rattler = np.zeros(n, dtype=bool)
    while True:
        alive = ~(rattler[bi] | rattler[bj])
        degree = (np.bincount(bi[alive], weights=w[alive], minlength=n)
                  + np.bincount(bj[alive], weights=w[alive], minlength=n))
        new = ~rattler & (degree < min_constraints)
        if not new.any():
            return rattler
        rattler |= new
        if not iterate:
            return rattler


def bond_weights(weight_kind: str, n_asperity_contacts) -> np.ndarray:
    """Per-bond weights for a weight kind (see ``RattlerRule``)."""
    n_asperity_contacts = np.asarray(n_asperity_contacts)
    if weight_kind == "asperity_contacts":
        return n_asperity_contacts.astype(float)
    if weight_kind == "contacts":
        return np.ones(n_asperity_contacts.shape)
    raise ValueError(f"weight kind must be one of {WEIGHT_KINDS}, got {weight_kind!r}")


def rattlers_by_rule(model, n_particles, bond_i, bond_j, n_asperity_contacts,
                     rule="constraints"):
    """Rattler mask of a model's contact network under ``rule`` (see ``rattler_rule``).

    ``n_asperity_contacts`` gives each bond's asperity-level contact count (1 for smooth
    disks); it is used only by the GA ``constraints`` rule.
    """
    threshold, kind, iterate = rattler_rule(model, rule)
    return find_rattlers(n_particles, bond_i, bond_j, bond_weights(kind, n_asperity_contacts),
                         threshold, iterate)


def free_rotations(n_particles, bond_i, bond_j, torques_i, torques_j, rattler) -> np.ndarray:
    """Boolean mask, shape ``(n_particles,)``: the non-rattlers whose rotation no contact
    holds (module docstring).

    ``torques_i`` (``torques_j``), shape ``(M,)``: the asperity-level contacts of each bond
    that can exert a torque on disk ``bond_i`` (``bond_j``): for GA, its asperity-asperity
    contacts and its own asperities on the other disk's core (``n_aa + n_ac`` for ``i``,
    ``n_aa + n_ca`` for ``j``); another disk's asperity on its core pushes through its
    centre. Only bonds between two non-rattlers (``rattler`` False) count.
    """
    rattler = np.asarray(rattler, dtype=bool)
    bi = np.asarray(bond_i, dtype=np.int64)
    bj = np.asarray(bond_j, dtype=np.int64)
    alive = ~(rattler[bi] | rattler[bj])
    n = int(n_particles)
    held = (np.bincount(bi[alive], weights=np.asarray(torques_i, float)[alive], minlength=n)
            + np.bincount(bj[alive], weights=np.asarray(torques_j, float)[alive], minlength=n))
    return ~rattler & (held == 0)
