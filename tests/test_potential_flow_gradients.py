"""Design gradients with potential flow (tlpgen.hydro.sensitivity, MODEL.md section 10.5): the
hull's coefficients' derivatives are central differences of BEM solves at the perturbed hull,
the rest of the chain exact. On the coarse mesh (a solve in about 10 s, three in all), so that the
test is quick: the chain is the same on every mesh."""
import dataclasses

import numpy as np
import pytest

import tlpgen.compiled
from tlpgen.gradients import at_rest, finite_differences, relative_error
from tlpgen.hydro.sensitivity import STEP
from tlpgen.options import ModelOptions
from tlpgen.params import Platform
from tlpgen.sea import Jonswap
from tlpgen.spectral_gradients import spectral

PF = ModelOptions(layer="C", hydro="potential")
MODEL1 = Platform.preset("model1")


@pytest.fixture(autouse=True)
def coarse(monkeypatch):
    monkeypatch.setattr(tlpgen.compiled, "mesh_for", lambda platform: "coarse")


def central(values, keys, platform, field, step=STEP):
    """Central differences of values(platform)[key] at the coefficients' own step (their solves, cached)."""
    x = getattr(platform, field)
    h = step * max(abs(x), 1.0)
    hi, lo = (values(dataclasses.replace(platform, **{field: x + s * h})) for s in (1, -1))
    return {k: (np.asarray(hi[k]) - np.asarray(lo[k])) / (2 * h) for k in keys}


def test_fields_that_keep_the_hull_are_exact():
    """The CG's height moves the coefficients to another G (exactly: HydroCoefficients.about), the
    mass not at all: no solve, and Richardson differences agree as with Morison."""
    fields = ["cg_z", "mass"]
    g = at_rest(MODEL1, fields, PF)
    assert relative_error(g, finite_differences(MODEL1, fields, PF)) < 1e-6


def test_the_hulls_diameter_through_bem_differences():
    """Along the diameter the coefficients' derivative is the difference of two solves (D +- 1 %);
    the whole answers' differences at the same step (the same solves) agree with the chain within
    its other parts' curvature over that step: the heave and pitch periods within 1e-3, the spectral
    sigmas and tension sigmas within 3e-3."""
    g = at_rest(MODEL1, ["diameter"], PF)
    fd = central(lambda p: at_rest(p, (), PF)["periods"], ("heave", "pitch"), MODEL1, "diameter")
    for mode in ("heave", "pitch"):
        assert g["d_periods"][mode][0] == pytest.approx(fd[mode], rel=1e-3), mode
    sea = Jonswap(hs=6.6, tp=9.5)
    s = spectral(MODEL1, sea, ["diameter"], PF)
    keys = ("sigma", "tension_sigma", "tension_low")
    fd = central(lambda p: spectral(p, sea, (), PF, omegas=s["omega"]), keys, MODEL1, "diameter")
    for key in keys:
        scale = np.max(np.abs(fd[key]))
        assert np.max(np.abs(s[f"d_{key}"][:, 0] - fd[key])) < 3e-3 * scale, key
