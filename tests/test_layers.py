"""Layer A (as printed) against B (adopted), and layer C (first principles) against B."""
import numpy as np
import pytest
import sympy as sp

from derivation import printed as A
from derivation.first_principles import tangent_matrices
from tlpgen.tethers import tether_stiffness
from tests.conftest import PLATFORMS
from tlpgen import Platform
from tlpgen.inputs import parameter_values

EQ = {eq.number: eq for eq in A.equations()}


def test_eq5_printed_has_no_equilibrium_and_eq7_agrees_with_adopted_eq5():
    at_rest = {A.x1: 0, A.dT1: 0}
    assert sp.simplify(EQ["5"].printed.subs(at_rest) - 5 * A.T0) == 0      # -3 T0 leaves 5 T0
    assert EQ["5"].adopted.subs(at_rest) == 0
    assert sp.simplify(EQ["7"].printed * A.x1 - EQ["5"].adopted.subs(A.n_t, 8)) == 0


def test_eq10_printed_adds_a_force_to_a_stiffness():
    assert A.units_verdict(EQ["10"].printed, A.STIFFNESS).startswith("inconsistent")
    assert A.units_verdict(EQ["10"].adopted, A.STIFFNESS) == "consistent"
    # the intended form by the stated substitution: A_c E -> EA, and the buoyancy term without d
    second = EQ["10"].printed.subs(A.E, A.EA / A.A_c) - 8 * A.EA / A.L
    assert sp.simplify(second / (A.rho * A.g * A.A_c)) == A.d
    assert sp.simplify(EQ["10"].printed.subs({A.E: A.EA / A.A_c, A.d: 1})
                       - EQ["10"].adopted.subs(A.n_t, 8)) == 0


def test_eq13_printed_moment_does_not_vanish_and_adopted_stiffness_is_4EAPa2():
    th = A.th5
    forward_leg = 2 * (A.T0 + A.dT5) * A.P_a
    assert sp.simplify(forward_leg.subs({A.dT5: 0}) - 2 * A.T0 * A.P_a) == 0   # nonzero at rest
    dT5 = EQ["11"].adopted
    moment = EQ["13"].adopted.subs(A.dT5, dT5)
    assert moment.subs(th, 0) == 0
    assert sp.simplify(sp.diff(moment, th).subs(th, 0) - (A.F_b * A.GM + 4 * A.EA / A.L * A.P_a ** 2)) == 0


@pytest.mark.parametrize("number,acc,expected", [("16", A.xdd, A.MASS), ("17", A.xdd, A.MASS)])
def test_eq16_17_printed_acceleration_belongs_to_the_force(number, acc, expected):
    eq = EQ[number]
    assert A.units_verdict(eq.printed, expected).startswith("inconsistent")
    assert sp.simplify(eq.printed / acc - eq.adopted) == 0
    assert A.units_verdict(eq.adopted, expected) == "consistent"


def test_eq18_to_20_from_the_G_referenced_integrals():
    z = sp.Symbol("z")
    ma = A.rho * (A.c_m - 1) * sp.pi * A.D ** 2 / 4
    at_swl = {A.z_G: 0, A.c_m: 2}
    i1 = sp.integrate(ma * (z - A.z_G), (z, -A.d, 0)).subs(at_swl)
    i2 = sp.integrate(ma * (z - A.z_G) ** 2, (z, -A.d, 0)).subs(at_swl)
    assert sp.simplify(EQ["19"].printed / A.xdd + i1) == 0            # Eq. 19 = integral, up to sign
    assert sp.simplify(EQ["20"].printed / A.thdd - i2) == 0           # Eq. 20 = integral
    ma51 = EQ["18"].printed / A.thdd
    assert A.units_verdict(ma51, A.MASS_LENGTH).startswith("inconsistent")   # kg, not kg m
    assert sp.simplify(ma51 * A.d + i1) == 0                          # d for d^2


def test_eq35_printed_drag_mixes_acceleration_and_velocity():
    assert "kg s^-3" in A.units_verdict(EQ["35"].printed, A.FORCE_PER_LENGTH)
    assert A.units_verdict(EQ["35"].adopted, A.FORCE_PER_LENGTH) == "consistent"


@pytest.mark.parametrize("name", PLATFORMS)
def test_layer_c_equals_b_where_b_is_exact_and_differs_by_the_pretension_lever(name):
    pl = Platform.preset(name)
    dv = pl.derived
    mats = tangent_matrices(parameter_values(pl))
    KB, KC = mats["K_B"], mats["K_C"]
    scale = np.abs(KB).max()
    differ = {(i, j) for i in range(3) for j in range(3) if abs(KB[i, j] - KC[i, j]) > 1e-12 * scale}
    assert differ == {(0, 2), (1, 1), (2, 2)}                          # K15, K33, K55
    for i, j in ((0, 0), (2, 0)):                                      # K11, K51
        assert KC[i, j] == pytest.approx(KB[i, j], rel=1e-12)
    assert KC[0, 2] == pytest.approx(KC[2, 0], rel=1e-12)              # C is symmetric
    # C's EA is over the unstretched length L_u, B's over the stretched L = h - d (MODEL.md 3.2)
    over_lu = pl.n_tethers * pl.tether_ea * (1 / dv.L_u - 1 / dv.L)
    assert KC[1, 1] - KB[1, 1] == pytest.approx(over_lu, rel=1e-9)
    lever = pl.n_tethers * dv.T0 * dv.dh * (1 + dv.dh / dv.L)
    assert KC[2, 2] - KB[2, 2] == pytest.approx(lever + over_lu * dv.P_a ** 2 / 2, rel=1e-9)
    assert mats["M_C"][1, 1] - dv.M == pytest.approx(
        pl.site.rho_water * pl.hydro.keel_ca * 2 / 3 * np.pi * (pl.diameter / 2) ** 3, rel=1e-12)


@pytest.mark.parametrize("heading", [0.0, 45.0, 20.0])
def test_tether_stiffness_about_the_fairlead_plane_closed_form(heading):
    pl = Platform.preset("model1")
    dv = pl.derived
    K = tether_stiffness(pl, about=(0.0, -pl.draft), heading_deg=heading)
    n, EA, L, L_u = pl.n_tethers, pl.tether_ea, dv.L, dv.L_u
    assert K[0, 0] == pytest.approx(n * dv.T0 / L, rel=1e-12)         # a string's n T/l
    assert K[1, 1] == pytest.approx(n * EA / L_u, rel=1e-12)
    assert K[2, 2] == pytest.approx(n * EA * dv.P_a ** 2 / (2 * L_u), rel=1e-12)
    assert abs(K[0, 2]) < 1e-9 * K[0, 0]
    for about in ((0.0, 0.0), (3.0, -20.0)):
        K = tether_stiffness(pl, about=about, heading_deg=heading)
        assert np.allclose(K, K.T, rtol=0, atol=1e-9 * np.abs(K).max())


def test_tether_stiffness_of_a_user_platform_without_a_preset():
    K = tether_stiffness(None, about=(0.0, -10.0), n_tethers=4, ea=1e8, length=50.0, pretension=1e6, weight=0.0,
                         fairlead_radius=10.0, fairlead_z=-10.0)
    L_u = 1e8 * 50.0 / (1e8 + 1e6)   # EA L / (EA + T0): the unstretched length of that pretension
    assert K[1, 1] == pytest.approx(4 * 1e8 / L_u) and K[0, 0] == pytest.approx(4 * 1e6 / 50.0)


def test_signed_quantities_are_real_and_not_positive():
    # sizes are positive (so sqrt(L^2) = L); motions, coordinates and time may be negative
    for sym in A.DIMENSIONS:
        if sym.name in A.SIGNED:
            assert sym.is_real and sym.is_positive is None, sym
        else:
            assert sym.is_positive, sym
    assert {"t", "x", "w", "theta_x", "theta_z"} <= {s.name for s in A.DIMENSIONS if not s.is_positive}


def test_adopted_forms_are_what_model_py_computes():
    forms, shorthands = A.model_counterparts()
    rng = np.random.default_rng(1)
    for number, expr in forms.items():
        adopted = EQ[number].adopted.subs(shorthands)
        symbols = adopted.free_symbols | expr.free_symbols
        for _ in range(5):
            values = {s: rng.uniform(0.5, 2.0) for s in symbols}
            values[A.n_t] = 8                                     # the printed forms write 8 for n_t
            # the kinematics below SWL, the wind profile above its roughness length
            values[A.z] = values[A.z0] + rng.uniform(0.5, 2.0) if number == "41" else -rng.uniform(0.5, 2.0)
            a, b = complex(adopted.evalf(subs=values)), complex(expr.evalf(subs=values))
            assert abs(a - b) <= 1e-12 * abs(a), f"Eq. {number}: {a} against model.py's {b}"


@pytest.mark.parametrize("name", ["model1", "model2", "mit_nrel_tlp"])
def test_the_runtimes_tether_stiffness_is_layer_cs_restoring_less_its_hydrostatics(name):
    """tlpgen.tethers (generated from the derivation's tether expressions for any reference point)
    about G at a displaced pose against central finite differences of the compiled layer-C
    restoring force there, less its linear hydrostatics diag(0, rho g A_wp, F_b GM)."""
    from tlpgen.compiled import CompiledModel
    from tlpgen.options import ModelOptions
    pl = Platform.preset(name)
    model = CompiledModel(pl, options=ModelOptions(layer="C", hydro="morison"))
    q0, h = np.array([1.5, -0.02, 0.004]), np.array([1e-4, 1e-6, 1e-7])
    K_fd = np.column_stack([(model.lib.call("restoring_c", q0 + e, model.p) - model.lib.call("restoring_c", q0 - e, model.p))
                            / (2 * e[j]) for j, e in enumerate(np.diag(h))])
    dv = pl.derived
    K_fd -= np.diag([0.0, pl.site.rho_water * pl.site.g * dv.A_c, dv.buoyancy * dv.GM])
    K = tether_stiffness(pl, about=(0.0, None), at=q0)
    scale = np.sqrt(np.outer(np.abs(np.diag(K)), np.abs(np.diag(K))))
    assert np.max(np.abs(K - K_fd) / scale) < 1e-6
