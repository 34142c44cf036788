"""Interaction kernels: GA (asperities), CS (tangential springs), frictionless disks."""

MODELS = ("frictionless", "ga", "cs")
MODEL_ID = {"frictionless": 0, "ga": 1, "cs": 2}
