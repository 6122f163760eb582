"""Shared helpers: the repository's root (for experiment files) and a planar two-link arm."""

import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def root() -> pathlib.Path:
    return ROOT


class PlanarArm:
    """Two links of 0.5 and 0.4 from the origin: the hand's position is the signal."""

    def __init__(self, upper=0.5, fore=0.4):
        self.upper, self.fore = upper, fore

    def hand(self, phi):
        a, b = phi[0], phi[0] + phi[1]
        return np.array([self.upper * np.cos(a) + self.fore * np.cos(b),
                         self.upper * np.sin(a) + self.fore * np.sin(b)])

    def targets(self, n, seed):
        rng = np.random.default_rng(seed)
        phi = np.column_stack([rng.uniform(0.0, 1.5, n), rng.uniform(0.4, 2.4, n)])
        return np.array([self.hand(p) for p in phi])


@pytest.fixture
def arm() -> PlanarArm:
    return PlanarArm()
