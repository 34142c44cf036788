"""Outcome names of a quench: the protocol assigns them, packing datasets store them as the
``status`` flag (``flag_values`` are the positions in ``STATUSES``)."""

STATUSES = (
    "ok",
    "not_converged",
    "max_minimizations",
    "max_force_evaluations",
    "dphi_underflow",
    "non_finite",
    "minimum_image",
    "interpenetrated",
)
