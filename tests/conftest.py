"""Shared fixtures for the physics tests (reference implementations live in reference.py)."""

import numpy as np
import pytest


@pytest.fixture
def rng():
    """A fixed-seed generator, so every test is reproducible."""
    return np.random.default_rng(20130517)
