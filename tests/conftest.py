"""Shared fixtures for the physics tests (reference implementations live in reference.py)."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture
def rng():
    """A fixed-seed generator, so every test is reproducible."""
    return np.random.default_rng(20130517)
