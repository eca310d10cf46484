"""Layer A: the paper's equations as printed, beside layer B's adopted forms, with units.

Each :class:`Equation` holds the literal transcription (typos included, the paper's n_t = 8
written as 8) and the adopted form of :mod:`derivation.model`, both in SymPy, and the
dimension every additive term should have. :func:`units_verdict` checks each term with
``sympy.physics.units`` (dimension system SI), so a test and the report can say exactly where
and why a printed equation is wrong.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.physics.units import Dimension, acceleration, force, length, mass, time, velocity
from sympy.physics.units.systems.si import dimsys_SI

# Motions, loads, coordinates and time are real and may be negative; everything else is a size.
# (Defined whole before any symbol is made: S reads it when the symbol is created.)
SIGNED = {"x1", "x3", "theta5", "dT1", "dT5", "xdd", "thetadd", "xd", "u", "ud", "z", "z_G", "zeta",
          "t", "x", "w", "wd", "theta_x", "theta_z"}


def S(name):
    """Sizes are positive (so sqrt(L^2) = L); motions and loads are real."""
    return sp.Symbol(name, real=True) if name in SIGNED else sp.Symbol(name, positive=True)


x1, x3, th5, L, T0, dT1, dT5, EA, E, A_c, A_t = (S(n) for n in ("x1", "x3", "theta5", "L", "T0", "dT1", "dT5",
                                                             "EA", "E", "A_c", "A_t"))
rho, g, d, D, F_b, GM, P_a, L_s, dh, n_t, c_m, c_d = (S(n) for n in ("rho", "g", "d", "D", "F_b", "GM", "P_a",
                                                                  "L_spoke", "dh", "n_t", "c_m", "c_d"))
xdd, thdd, xd, u, ud, U_N, z, z_G, zeta = (S(n) for n in ("xdd", "thetadd", "xd", "u", "ud", "U_N", "z",
                                                          "z_G", "zeta"))
K11, V_r, z_r, z0, C_aero, rho_air, A_sec, V_sec = (S(n) for n in ("K11", "V_r", "z_r", "z0", "C_aero",
                                                                 "rho_air", "A_sec", "V_sec"))
# waves, damping, wind statistics and the equation of motion
A_w, k_w, om, t_, x_, h_, th_x, th_z, w_, wd = (S(n) for n in ("A", "K", "omega", "t", "x", "h", "theta_x",
                                                              "theta_z", "w", "wd"))
alpha, beta_r, M_, K_, sigma, V_w, F_, C_ = (S(n) for n in ("alpha", "beta", "M_s", "K_s", "sigma", "V_w", "F",
                                                            "C_s"))
cos_th = L / sp.sqrt(x1 ** 2 + L ** 2)

ONE = Dimension(1)  # dimensionless symbols (a plain 1 would make c_m - 1 vanish)
_EXTRA = {}
DIMENSIONS = {
    x1: length, x3: length, th5: ONE, L: length, T0: force, dT1: force, dT5: force, EA: force,
    E: force / length ** 2, A_c: length ** 2, A_t: length ** 2, rho: mass / length ** 3,
    g: acceleration, d: length, D: length, F_b: force, GM: length, P_a: length, L_s: length,
    dh: length, n_t: ONE, c_m: ONE, c_d: ONE, xdd: acceleration, thdd: 1 / time ** 2, xd: velocity,
    u: velocity, ud: acceleration, U_N: velocity, z: length, z_G: length, zeta: length,
    K11: force / length, V_r: velocity, z_r: length, z0: length, C_aero: ONE, rho_air: mass / length ** 3,
    A_sec: length ** 2, V_sec: velocity,
    A_w: length, k_w: 1 / length, om: 1 / time, t_: time, x_: length, h_: length, th_x: ONE, th_z: ONE,
    w_: velocity, wd: acceleration, alpha: 1 / time, beta_r: time, M_: mass, K_: force / length, sigma: velocity,
    V_w: velocity, F_: force, C_: force * time / length,
}
STIFFNESS = force / length
PITCH_STIFFNESS = force * length
MASS, MASS_LENGTH, INERTIA = mass, mass * length, mass * length ** 2
FORCE_PER_LENGTH = force / length


@dataclass(frozen=True)
class Equation:
    """One paper equation: as printed (layer A) and as adopted (layer B)."""
    number: str
    quantity: str
    printed: sp.Expr
    adopted: sp.Expr
    dimension: object       # what every term should be
    why: str


def _dims(expr):
    return dimsys_SI.get_dimensional_dependencies(sp.sympify(expr).subs(DIMENSIONS))


def units_verdict(expr, expected):
    """'consistent' when every additive term has the expected dimension, else a description
    of each term's dimension (the test and the report use the same words)."""
    want = _dims(expected)
    terms = sp.Add.make_args(sp.expand(expr, log=False))
    found = []
    for term in terms:
        try:
            found.append(_dims(term))
        except (TypeError, ValueError):
            found.append(None)
    if all(f == want for f in found):
        return "consistent"
    names = sorted({_dim_text(f) for f in found})
    return f"inconsistent: terms in {', '.join(names)}, expected {_dim_text(want)}"


_NAMED = {"m kg s^-2": "N", "kg s^-2": "N/m", "m^2 kg s^-2": "N m", "m^-1 kg s^-2": "Pa",
          "kg s^-1": "N s/m", "kg s^-3": "N/(m s)"}


def _dim_text(deps):
    if deps is None:
        return "mixed units"
    if not deps:
        return "1"
    text = _base_text(deps)
    return f"{_NAMED[text]} ({text})" if text in _NAMED else text


def _base_text(deps):
    sym = {"mass": "kg", "length": "m", "time": "s"}
    parts = []
    for k, v in sorted(deps.items(), key=lambda kv: str(kv[0])):
        name = sym.get(str(k.name), str(k.name))
        parts.append(name if v == 1 else f"{name}^{v}")
    return " ".join(parts)


ma = rho * (c_m - 1) * sp.pi * D ** 2 / 4  # added mass per unit length of the column


def equations():
    """The paper's equations (those with a formula), printed vs adopted, in the paper's order."""
    phase = k_w * x_ - om * t_
    prof_c = sp.cosh(k_w * (h_ + z)) / sp.sinh(k_w * h_)
    prof_s = sp.sinh(k_w * (h_ + z)) / sp.sinh(k_w * h_)
    kinematic = [
        Equation("22", "water particle / surface", A_w * sp.cosh(k_w * (d + z)) / sp.sinh(k_w * h_) * sp.cos(phase),
                 A_w * sp.cos(phase), length,
                 "printed is the horizontal particle excursion with d for the water depth; adopted is the "
                 "free surface eta = A cos(kx - wt) that Eqs. 23-26 go with (the kinematics use h)"),
        Equation("23", "horizontal water velocity u", A_w * om * sp.cos(phase) * sp.cosh(k_w * (d + z)) / sp.sinh(k_w * h_),
                 A_w * om * sp.cos(phase) * prof_c, velocity, "d read as the water depth h; z at the strip's "
                 "instantaneous (Wheeler-stretched) position"),
        Equation("24", "horizontal water acceleration", A_w * om ** 2 * sp.sin(phase) * sp.cosh(k_w * (d + z)) / sp.sinh(k_w * h_),
                 A_w * om ** 2 * sp.sin(phase) * prof_c, acceleration, "as Eq. 23"),
        Equation("25", "vertical water velocity w", A_w * om * sp.sin(phase) * sp.sinh(k_w * (d + z)) / sp.sinh(k_w * h_),
                 A_w * om * sp.sin(phase) * prof_s, velocity, "as Eq. 23"),
        Equation("26", "vertical water acceleration", -A_w * om ** 2 * sp.cos(phase) * sp.sinh(k_w * (d + z)) / sp.sinh(k_w * h_),
                 -A_w * om ** 2 * sp.cos(phase) * prof_s, acceleration, "as Eq. 23"),
    ]
    return [
        Equation("2", "surge restoring force K11 x1", 8 * (T0 + dT1) * x1 / sp.sqrt(x1 ** 2 + L ** 2),
                 n_t * (T0 + dT1) * x1 / sp.sqrt(x1 ** 2 + L ** 2), force, "as printed with Eq. 3 (8 = n_t)"),
        Equation("3", "sin theta_x", x1 / sp.sqrt(x1 ** 2 + L ** 2), x1 / sp.sqrt(x1 ** 2 + L ** 2), ONE, "as printed"),
        Equation("4", "surge stiffness K11", 8 * (T0 + dT1) / sp.sqrt(x1 ** 2 + L ** 2),
                 n_t * (T0 + dT1) / sp.sqrt(x1 ** 2 + L ** 2), STIFFNESS,
                 "as printed (8 = n_t)"),
        Equation("5", "set-down force K31 x1", 8 * T0 * cos_th + 8 * dT1 * cos_th - 3 * T0,
                 n_t * (T0 * (cos_th - 1) + dT1 * cos_th), force,
                 "printed -3 T0 leaves 5 T0 at x1 = 0 (no equilibrium); Eq. 7 has -8 T0"),
        Equation("6", "cos theta_x", cos_th, cos_th, ONE, "as printed"),
        Equation("7", "K31", (8 * T0 * (cos_th - 1) + 8 * dT1 * cos_th) / x1,
                 n_t * (T0 * (cos_th - 1) + dT1 * cos_th) / x1, STIFFNESS,
                 "as printed; 0/0 at x1 = 0, so the code generates K31 x1"),
        Equation("8", "pitch moment from surge K51 x1", -K11 * x1 * dh, -K11 * x1 * dh, force * length,
                 "as printed: the tethers' horizontal pull at the keel, dh below G"),
        Equation("9", "K51", -K11 * dh, -K11 * dh, force, "as printed"),
        Equation("10", "heave stiffness K33", 8 * A_c * E / L + rho * g * A_c * d,
                 n_t * EA / L + rho * g * A_c, STIFFNESS,
                 "rho g A_c d is the buoyancy (a force), not a stiffness; A_c E is the tethers' EA"),
        Equation("11", "tension change from pitch dT5", A_t * E / L * (D / 2 + L_s) * sp.cos(th5) * th5,
                 EA / L * P_a * sp.cos(th5) * th5, force, "as printed (A_t E = EA, D/2 + L_spoke = P_a)"),
        Equation("12", "buoyancy F_b", rho * g * A_c * d, rho * g * A_c * d, force, "as printed"),
        Equation("13", "pitch restoring moment K55 x5", (F_b * GM + 2 * (T0 + dT5) * P_a) * th5,
                 F_b * GM * th5 + (2 * (T0 + dT5) - 2 * (T0 - dT5)) * P_a, PITCH_STIFFNESS,
                 "printed is the forward leg's moment alone; the aft leg's 2 (T0 - dT5) P_a "
                 "cancels its T0 part, so K55 = F_b GM + 4 (EA/L) P_a^2 cos x5"),
        Equation("14", "fairlead radius P_a", D / 2 + L_s, D / 2 + L_s, length, "as printed"),
        Equation("16", "surge added mass Ma11", A_c * (c_m - 1) * rho * d * xdd, A_c * (c_m - 1) * rho * d,
                 MASS, "the printed x-double-dot belongs to the force, not the mass"),
        Equation("17", "heave added mass Ma33", A_c * (c_m - 1) * rho * d * xdd, A_c * (c_m - 1) * rho * d,
                 MASS, "as Eq. 16; layer C uses the keel's rho (2/3) pi R^3 instead"),
        Equation("18", "coupling added mass Ma51", sp.Rational(1, 8) * sp.pi * rho * D ** 2 * thdd * d,
                 sp.integrate(ma * (zeta), (zeta, -d, 0)), MASS_LENGTH,
                 "printed d where d^2 is meant (kg instead of kg m); adopted is the integral "
                 "of m_a (z - z_G) over the wet column (here z_G -> 0)"),
        Equation("19", "coupling added mass Ma15", sp.Rational(1, 8) * sp.pi * rho * D ** 2 * xdd * d ** 2,
                 sp.integrate(ma * (zeta), (zeta, -d, 0)), MASS_LENGTH,
                 "equals the G-referenced integral with z_G -> 0, C_m = 2, up to sign; the paper "
                 "refers it to SWL, inconsistent with moments about G"),
        Equation("20", "pitch added inertia Ma55", sp.Rational(1, 12) * sp.pi * rho * D ** 2 * thdd * d ** 3,
                 sp.integrate(ma * zeta ** 2, (zeta, -d, 0)), INERTIA,
                 "equals the G-referenced integral with z_G -> 0, C_m = 2 (times thetadd, as Eq. 16)"),
        Equation("21", "Rayleigh damping", alpha * M_ + beta_r * K_, alpha * M_ + beta_r * K_, force * time / length,
                 "as printed, with the diagonals at rest; alpha, beta from 2 % at the surge and heave frequencies "
                 "(the paper gives none)"),
        *kinematic,
        Equation("28-29", "direction factors C_x, C_z", sp.sin(th_z) * sp.cos(th_x) + sp.cos(th_z),
                 sp.sin(th_z) * sp.cos(th_x) + sp.cos(th_z), ONE,
                 "as printed; the code projects on each member's 3-D axis, the same in the x-z plane"),
        Equation("30", "normal water velocity u_x", u - sp.sin(th_z) * (sp.sin(th_z) * u + sp.cos(th_z) * w_),
                 u - sp.sin(th_z) * (sp.sin(th_z) * u + sp.cos(th_z) * w_), velocity,
                 "as printed (theta_x = 0), applied to the relative velocity for the drag"),
        Equation("34", "normal speed |U_N|", sp.sqrt(u ** 2 + w_ ** 2), sp.sqrt(u ** 2 + w_ ** 2), velocity,
                 "as printed, of the relative velocity for the drag"),
        Equation("35", "Morison force per length f_x",
                 c_m * rho * sp.pi * D ** 2 / 4 * ud + c_d * rho / 2 * D * U_N * (ud - xd)
                 - sp.pi * D ** 2 / 4 * (c_m - 1) * rho * xdd,
                 c_m * rho * sp.pi * D ** 2 / 4 * ud + c_d * rho / 2 * D * V_r * V_r, FORCE_PER_LENGTH,
                 "drag printed on du/dt - dx/dt (acceleration minus velocity): read as the relative "
                 "velocity; the last term is the added mass, moved to the mass matrix"),
        Equation("36", "Morison force per length f_z",
                 c_m * rho * sp.pi * D ** 2 / 4 * wd + c_d * rho / 2 * D * U_N * (wd - xd)
                 - sp.pi * D ** 2 / 4 * (c_m - 1) * rho * xdd,
                 c_m * rho * sp.pi * D ** 2 / 4 * wd + c_d * rho / 2 * D * V_r * V_r, FORCE_PER_LENGTH, "as Eq. 35"),
        Equation("41", "log wind profile V(z)", V_r * sp.log(z / z0) / sp.log(z_r / z0),
                 V_r * sp.log(z / z0) / sp.log(z_r / z0), velocity, "as printed (zero below z0 added)"),
        Equation("42", "turbulence intensity", sigma / V_w, sigma / V_w, ONE, "as printed (12 %, GL)"),
        Equation("43", "wind load on a tower section", C_aero * rho_air * A_sec * V_sec ** 2 / 2,
                 C_aero * rho_air * A_sec * V_sec ** 2 / 2, force,
                 "as printed, with the velocity relative to the moving tower"),
        Equation("44", "equation of motion", M_ * xdd + C_ * xd + K_ * x1 - F_, M_ * xdd + C_ * xd + K_ * x1 - F_,
                 force, "as printed, with M(q), the nonlinear restoring R(q) = K(q) q and loads at the moving body"),
    ]


def printed_divided(eq):
    """The printed form with a stray acceleration factor divided out (Eqs. 16-20), else itself."""
    for acc in (xdd, thdd):
        if eq.printed.has(acc) and eq.number in ("16", "17", "18", "19", "20"):
            return sp.simplify(eq.printed / acc)
    return eq.printed


def model_counterparts():
    """The adopted forms as derivation/model.py computes them, in this module's symbols, so that a
    test can hold each Equation.adopted equal to the model: {Eq.: expression}, and the definitions
    of the paper's shorthands (dT1, dT5, K11) that the adopted forms use."""
    from . import model as m
    from .mathns import SymPyMath
    ns = SymPyMath()
    M_tot, I55 = S("M"), S("I55")
    known = {"T0": T0, "EA": EA, "L": L, "n_t": n_t, "dh": d + z_G, "P_a": P_a, "F_b": F_b, "GM": GM, "rho_w": rho,
             "g": g, "A_c": A_c, "d": d, "Cm": c_m, "D": D, "z_G": z_G, "M": M_tot, "I55": I55, "h": h_, "z0": z0,
             "z_hub": z_r, "V_hub": V_r, "rho_air": rho_air}
    switches = {"stretch", "freeze_lw", "layer_c", "mcf", "pf"} | {n for n in m.PARAMETER_NAMES if n.startswith("eq")}
    P = m.Params([known.get(n, 0 if n in switches else sp.Symbol(n)) for n in m.PARAMETER_NAMES])
    R1 = m.restoring_b(ns, [x1, 0, 0], P)
    at_swl = {z_G: 0}
    Mq = m.mass_matrix(ns, [0, 0, 0], 0, P)
    comp = [A_w, om, k_w, 0, 1, 0]   # Morison's inertia (no MacCamy-Fuchs factor)
    cs = m.wave_phase(ns, comp, x_, t_)
    kin = m.wave_kinematics(ns, comp, m.component_constants(ns, comp, P), cs, z, 1, P)
    forms = {
        "2": R1[0], "4": R1[0] / x1, "5": R1[1], "7": R1[1] / x1, "8": R1[2], "9": R1[2] / x1,
        "10": sp.diff(m.restoring_b(ns, [0, x3, 0], P)[1], x3), "13": m.restoring_b(ns, [0, 0, th5], P)[2],
        "16": Mq[0][0] - M_tot, "17": Mq[1][1] - M_tot, "18": Mq[2][0].subs(at_swl), "19": Mq[0][2].subs(at_swl),
        "20": (Mq[2][2] - I55).subs(at_swl), "22": m.wave_elevation(ns, comp, cs, 1),
        "23": kin[0], "24": kin[2], "25": kin[1], "26": kin[3],
        "41": m.wind_speed(ns, z, 0, P),
    }
    r = sp.sqrt(x1 ** 2 + L ** 2)
    shorthands = {dT1: EA / L * (r - L), dT5: EA / L * P_a * sp.cos(th5) * th5, K11: n_t * (T0 + EA / L * (r - L)) / r,
                  dh: d + z_G, A_c: sp.pi * D ** 2 / 4}
    return {k: sp.sympify(v).doit().subs(shorthands) for k, v in forms.items()}, shorthands
