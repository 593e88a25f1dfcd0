import os
import sys
from pathlib import Path

# The suite runs on every core already (pytest-xdist, the README's command): experiments'
# sweeps run inline instead of each starting a process pool whose spawned workers import
# Drake again (mpdrake.sweep, BACKEND_ENV). Tests of the backends name theirs.
os.environ.setdefault("MPDRAKE_SWEEP_BACKEND", "inline")

import numpy as np
import pytest

# The benchmark-only builders (C++ reference diagrams) live in benchmarks/; a few tests check
# that they drive the robot like the blocks they stand in for.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from mpdrake.demonstrations import discrete_periodic_demo, periodic_demo, reach_demo


@pytest.fixture(scope="session")
def reach():
    return reach_demo()


@pytest.fixture(scope="session")
def periodic():
    return periodic_demo()


@pytest.fixture(scope="session")
def dp_demo():
    return discrete_periodic_demo()


def resample(t_new, t, Y):
    """Linear interpolation of every column of Y at t_new."""
    return np.column_stack([np.interp(t_new, t, y) for y in np.asarray(Y).T])
