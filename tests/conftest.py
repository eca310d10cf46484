"""Shared fixtures: the three platforms and the model evaluated in both engines."""
import numpy as np
import pytest

from derivation.evaluate import Evaluator, parameter_vector
from tlpgen import Platform, load_case
from tlpgen.inputs import ModelOptions, parameter_values

PLATFORMS = ("model1", "model2", "model3")


@pytest.fixture(scope="session")
def sympy_model():
    return Evaluator("sympy")


@pytest.fixture(scope="session")
def casadi_model():
    return Evaluator("casadi")


def pvec(platform, case=None, options=None, ramp=0.0, model=None):
    """Parameter vector of a platform and load case, with Eq. 21 damping filled in."""
    v = parameter_vector(parameter_values(platform, case, options or ModelOptions(), ramp=ramp))
    return model.with_damping(v) if model is not None else v


def random_state(rng):
    """A state within the motions the paper's load cases produce (and beyond)."""
    q = rng.uniform([-5, -0.5, -0.05], [5, 0.5, 0.05])
    qd = rng.uniform([-1.5, -0.3, -0.03], [1.5, 0.3, 0.03])
    return np.concatenate([q, qd])
