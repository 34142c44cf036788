"""Analysis of packings: rattlers, contact tables, contact classes, mobilization.

Per-contact data are flat bond tables (``i``, ``j``, values); per-packing results live on
analysis objects with a ``compute(...)`` method (freud style).
"""

from .contacts import XI_C, BondTable, ContactSummary, contact_bonds, packing_mu
from .rattlers import (RULES, RattlerRule, find_rattlers, free_rotations, rattler_rule,
                       rattlers_by_rule)

__all__ = [
    "BondTable", "ContactSummary", "RULES", "RattlerRule", "XI_C", "contact_bonds",
    "find_rattlers", "free_rotations", "packing_mu", "rattler_rule", "rattlers_by_rule",
]
