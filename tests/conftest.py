"""Shared fixtures: the three platforms and the model evaluated in both engines."""
import signal

import numpy as np
import pytest

from derivation.evaluate import Evaluator, parameter_vector
from tlpgen import Platform
from tlpgen.inputs import parameter_values
from tlpgen.options import PRINTED_READINGS, STRETCH_MODES, ModelOptions
from tlpgen.params import LoadCase

PLATFORMS = ("model1", "model2", "model3")

# A suite started in the background (nohup, a shell's &, some CI runners) inherits SIGINT ignored,
# and so would every child it starts: the interrupt tests send Ctrl-C to those children, which must
# take it as a user's terminal would (a caught signal is reset to the default in a child, an
# ignored one stays ignored).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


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


def random_setup(rng, i):
    """Platform, load case (random wave, 23 m/s wind, heading), options (every stretching mode,
    frozen or moving wetted length, random "as printed" readings) and ramp for the i-th sample."""
    pl = Platform.preset(PLATFORMS[i % 3])
    case = LoadCase(wave_height=rng.uniform(1, 8), wave_period=rng.uniform(6, 14), wind_speed=23.0,
                    heading=rng.uniform(-45, 45))
    opts = ModelOptions(stretch=STRETCH_MODES[i % 3], freeze_wetted=bool(i % 2),
                        printed=tuple(k for k in PRINTED_READINGS if rng.random() < 0.2))
    return pl, case, opts, rng.uniform(0, 200)
