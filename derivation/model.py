"""The TLP model of ``derivation/MODEL.md``, written once over a math namespace ``ns``.

Every function takes ``ns`` (:mod:`derivation.mathns`) and builds SymPy or CasADi
expressions from the same source. Layer B (the paper model, repaired) is the default; the
paper's "as printed" readings are switches in the parameter vector (off = 0). Layer C (first
principles: exact tether geometry, linear hydrostatics about G, keel added mass) shares the
geometry with B.

Frames (MODEL.md section 1): x along the wave, z up, z = 0 at SWL; q = (x1, x3, x5) surge (m),
heave (m), pitch (rad, positive about +y: tower top towards +x) of the system CG G.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tlpgen import airy   # plain formulas shared with the runtime (tlpgen/airy.py)

# -- parameters -----------------------------------------------------------------------------
# (name, unit, meaning). The runtime fills them by name from tlpgen.params (tlpgen/inputs.py).
PARAMETERS = [
    ("rho_w", "kg/m^3", "water density"),
    ("g", "m/s^2", "gravity"),
    ("h", "m", "water depth"),
    ("rho_air", "kg/m^3", "air density (0 when the load case has no wind, Table 1)"),
    ("D", "m", "column diameter"),
    ("d", "m", "draft"),
    ("n_t", "-", "number of tethers (4 legs)"),
    ("EA", "N", "tether axial stiffness"),
    ("L", "m", "tether length h - d"),
    ("P_a", "m", "fairlead radius D/2 + L_s (Eq. 14)"),
    ("L_s", "m", "spoke length"),
    ("A_c", "m^2", "column area"),
    ("V", "m^3", "displaced volume"),
    ("M", "kg", "system mass"),
    ("z_G", "m", "system CG below SWL (negative)"),
    ("dh", "m", "G to keel (Eq. 9)"),
    ("T0", "N", "pretension per tether"),
    ("I55", "kg m^2", "pitch inertia about G"),
    ("GM", "m", "metacentric height"),
    ("F_b", "N", "buoyancy (Eq. 12)"),
    ("Cm", "-", "Morison inertia coefficient"),
    ("Cd", "-", "Morison drag coefficient"),
    ("D_s", "m", "spoke diameter"),
    ("cos_beta", "-", "cos of the wave heading beta relative to the forward leg"),
    ("sin_beta", "-", "sin of the wave heading beta (the legs' directions need only these)"),
    ("H_tw", "m", "tower height above SWL"),
    ("D_tb", "m", "tower base diameter"),
    ("D_tt", "m", "tower top diameter"),
    ("C_tw", "-", "tower drag coefficient"),
    ("z_hub", "m", "hub height"),
    ("A_rn", "m^2", "rotor-nacelle drag area"),
    ("C_rn", "-", "rotor-nacelle drag coefficient"),
    ("V_hub", "m/s", "mean wind speed at hub height"),
    ("z0", "m", "roughness length (Eq. 41)"),
    ("c11", "N s/m", "damping, surge (filled from rayleigh_damping)"),
    ("c33", "N s/m", "damping, heave (filled from rayleigh_damping)"),
    ("c55", "N m s", "damping, pitch (filled from rayleigh_damping)"),
    ("zeta1", "-", "Rayleigh target damping ratio at w1"),
    ("zeta2", "-", "Rayleigh target damping ratio at w2"),
    ("w1", "rad/s", "Rayleigh target frequency 1 (0: surge natural frequency)"),
    ("w2", "rad/s", "Rayleigh target frequency 2 (0: heave natural frequency)"),
    ("ray_given", "-", "1: use ray_alpha, ray_beta as given"),
    ("ray_alpha", "1/s", "Rayleigh mass coefficient when given"),
    ("ray_beta", "s", "Rayleigh stiffness coefficient when given"),
    ("T_ramp", "s", "wave start-up ramp duration (0 = sudden start)"),
    ("stretch", "-", "0 Wheeler, 1 none (wet to z = 0), 2 vertical extrapolation"),
    ("freeze_lw", "-", "1: wetted length frozen at the still-water draft"),
    ("eq5_printed", "-", "1: Eq. 5 as printed (-3 T0)"),
    ("eq10_printed", "-", "1: Eq. 10 as printed (rho g A_c d)"),
    ("eq13_printed", "-", "1: Eq. 13 as printed (K55 = F_b GM + 2 (T0 + dT5) P_a)"),
    ("eq17_keel", "-", "1: heave added mass of the keel (layer C) instead of Eq. 17"),
    ("eq18_printed", "-", "1: Eq. 18 as printed (d for d^2)"),
    ("eq35_printed", "-", "1: Eqs. 35-36 as printed (drag on du/dt - dx/dt)"),
    ("layer_c", "-", "1: layer C (exact tethers that cannot push, hydrostatics about G, the keel's added mass and its excitation)"),
    ("L_u", "m", "unstretched tendon length (layer C)"),
    ("w_t", "N/m", "submerged tendon weight per unstretched length (layer C)"),
    ("Ca_end", "-", "keel end-plate added-mass coefficient (layer C: added mass and excitation)"),
    ("mcf", "-", "1: MacCamy-Fuchs inertia on the column (layer C option)"),
    ("pf", "-", "1: potential flow on the hull (layer C option): the column's Morison inertia, the keel's pressure "
                "and plate and the strip added mass give way to A_inf, the excitation and the radiation memory"),
    ("A11_inf", "kg", "the hull's infinite-frequency added mass, surge (potential flow)"),
    ("A15_inf", "kg m", "... surge-pitch, about G"),
    ("A33_inf", "kg", "... heave"),
    ("A55_inf", "kg m^2", "... pitch, about G"),
]
PARAMETER_NAMES = [p[0] for p in PARAMETERS]
# Drag regularisation: |v| ~ sqrt(v.v + eps^2) so that derivatives exist at v = 0
# (assumption: changes a drag force by at most 0.5 rho Cd D eps |v|, eps = 1e-6 m/s).
DRAG_EPS = 1e-6
# one wave component: amplitude m, omega rad/s, k 1/m, phase rad, and the MacCamy-Fuchs factor
# c = c_re + i c_im of its inertia force on the column (1 + 0i: Morison's), MODEL.md section 7
N_WAVE = 6
# per wet point: u, w (m/s), du/dt, dw/dt (m/s^2), dynamic pressure (Pa), and du/dt, dw/dt with the
# MacCamy-Fuchs factor (m/s^2), as the field writes them
KIN_FIELDS = tuple(airy.FIELDS)   # ku, kw, kax, kaz, kp, kax_c, kaz_c
N_KIN = len(KIN_FIELDS)


class Params:
    """Attribute access to the parameter symbols (or numbers) by name."""

    def __init__(self, values):
        self.__dict__.update(dict(zip(PARAMETER_NAMES, values)))

    @classmethod
    def symbols(cls, ns):
        return cls([ns.symbol(n) for n in PARAMETER_NAMES])


def _on(ns, flag):
    return flag > 0.5


# -- quadrature grids ------------------------------------------------------------------------
@dataclass(frozen=True)
class Strips:
    """Strip counts: Gauss-Legendre on the column, each spoke and the tower; Gauss-Chebyshev
    (second kind, exact for chord-weighted polynomials) across the keel disk. The defaults keep
    the wave-load quadrature error below 1e-6 relative on all three platforms and load cases
    (worst 7.1e-7 over 80 random states of each, against 64/32/32: tlpgen.bench.quadrature_error;
    make bench and a test measure it too): the drag's |v_r| v_r has a kink where v_r changes
    sign along a member, so the column and spokes converge algebraically (about n^-4; 20 column
    points reach 1.2e-6 on model 1); model 2's long spokes and wide keel need 6 points each
    (with 4, 2e-5)."""
    n_column: int = 24
    n_spoke: int = 6
    n_keel: int = 6
    n_tower: int = 8

    @property
    def n_line(self):
        """Morison strips: the column's, then the spokes'."""
        return self.n_column + 4 * self.n_spoke

    @property
    def n_wet(self):
        """All wet points: the line strips, then the keel disk's."""
        return self.n_line + self.n_keel

    def legendre(self, n):
        return np.polynomial.legendre.leggauss(n)

    def chebyshev_u(self):
        """Nodes u_j, weights w_j with sum w_j f(u_j) ~ int_{-1}^{1} f(u) sqrt(1 - u^2) du."""
        n = self.n_keel
        j = np.arange(1, n + 1)
        theta = j * np.pi / (n + 1)
        return np.cos(theta), np.pi / (n + 1) * np.sin(theta) ** 2


# -- kinematics of body points (MODEL.md section 1) -----------------------------------------------
def body_point(ns, q, qd, P, xi, eta, zeta):
    """Position and velocity of body point (xi, eta, zeta) about G: x = x1 + xi c + zeta s,
    z = z_G + x3 - xi s + zeta c (m); velocity the time derivative (m/s)."""
    c, s = ns.cos(q[2]), ns.sin(q[2])
    x = q[0] + xi * c + zeta * s
    z = P.z_G + q[1] - xi * s + zeta * c
    vx = qd[0] + (-xi * s + zeta * c) * qd[2]
    vz = qd[1] + (-xi * c - zeta * s) * qd[2]
    return x, eta, z, vx, vz


def body_axis(ns, q, a, b, c):
    """Body-frame unit vector (a, b, c) rotated by pitch into inertial axes."""
    cs, sn = ns.cos(q[2]), ns.sin(q[2])
    return (a * cs + c * sn, b, -a * sn + c * cs)


def leg_direction(P, leg):
    """cos and sin of leg k's azimuth beta + k 90 deg, by exact quarter turns of (cos beta, sin beta)."""
    c, s = P.cos_beta, P.sin_beta
    return [(c, s), (-s, c), (-c, -s), (s, -c)][leg]


def generalised(q, P, x, z, fx, fz):
    """Surge, heave, pitch generalised force of a load (fx, fz) at (x, z): pitch moment about
    the current G, M_y = r_z F_x - r_x F_z (N, N, N m)."""
    return (fx, fz, (z - P.z_G - q[1]) * fx - (x - q[0]) * fz)


# -- waves (Eqs. 22-26) ----------------------------------------------------------------------
def ramp(ns, t, P):
    """Half-cosine start-up factor over T_ramp (MODEL.md section 6); 1 after it, 1 when T_ramp = 0."""
    T = ns.fmax(P.T_ramp, 1e-9)
    return ns.if_else(t < P.T_ramp, (1 - ns.cos(ns.pi * t / T)) / 2, 1)


def wave_phase(ns, comp, x, t):
    """cos and sin of the phase theta = k x - omega t + phi of one component (Eqs. 22-26)."""
    _, om, k, ph = comp[:4]
    th = k * x - om * t + ph
    return ns.cos(th), ns.sin(th)


def component_constants(ns, comp, P):
    """Depth constants of one component, fixed for a run (tlpgen.airy.depth_constants)."""
    return airy.depth_constants(ns.exp, comp[2], P.h)


def wave_elevation(ns, comp, cs, r):
    """Eq. 22 surface elevation of one component: eta = r A cos theta (r the start-up ramp), m."""
    return r * comp[0] * cs[0]


def stretched_z(ns, z, eta, P):
    """Depth at which the Airy profile is evaluated: Wheeler z' = h (z - eta)/(h + eta),
    none z' = z, vertical extrapolation z' = min(z, 0) (MODEL.md section 6), m. min(z, 0) is
    written (z - |z|)/2, exact in floating point, because the C loop over wet points
    vectorises with it and not with a select on z."""
    wheeler = P.h * (z - eta) / (P.h + eta)
    return ns.if_else(P.stretch < 0.5, wheeler,
                      ns.if_else(P.stretch < 1.5, z, (z - ns.fabs(z)) / 2))


def wave_kinematics(ns, comp, aux, cs, zs, r, P):
    """Eqs. 23-26 and the dynamic pressure of one component at the stretched depth zs
    (:func:`stretched_z`), the fields of KIN_FIELDS in order: u, w (m/s), du/dt, dw/dt (m/s^2),
    p (Pa), and du/dt, dw/dt times the component's MacCamy-Fuchs factor c (MODEL.md section 7).
    The depth profiles and the phasors are tlpgen.airy's (one source with the runtime's grid);
    r is the start-up ramp."""
    A, om, k, _, c_re, c_im = comp
    profiles = airy.depth_profiles(ns.exp, ns.reciprocal, k, zs, aux)
    return tuple(airy.field(name, profiles, r * A, om, c_re, c_im, P.rho_w * P.g, cs[0], cs[1]) for name in KIN_FIELDS)


# -- wetted geometry --------------------------------------------------------------------------
def surface_probe_x(ns, q, P):
    """x where the column axis crosses z = 0; the free surface is sampled there (m)."""
    zeta0 = -(P.z_G + q[1]) / ns.cos(q[2])
    return q[0] + zeta0 * ns.sin(q[2])


def wetted_top(ns, q, eta_c, P):
    """Body coordinate zeta of the top of the wet column: the free surface eta_c at the axis
    (Wheeler, extrapolation), min(eta_c, 0) (no stretching), or SWL at rest (frozen), m."""
    z_top = ns.if_else(P.stretch < 0.5, eta_c, ns.if_else(P.stretch < 1.5, ns.fmin(eta_c, 0), eta_c))
    moving = (z_top - P.z_G - q[1]) / ns.cos(q[2])
    return ns.if_else(_on(ns, P.freeze_lw), -P.z_G, moving)


@dataclass
class Strip:
    """One quadrature point of a member: body coords, inertial position/velocity, axis, weight."""
    xi: object
    eta: object
    zeta: object
    x: object
    z: object
    vx: object
    vz: object
    axis: tuple
    weight: object     # m (line strips) or m^2 (keel disk)
    diameter: object
    on_column: object = 0   # 1 on the column (the MacCamy-Fuchs member), 0 elsewhere


# A wet point in the body frame, fixed for a run except through the column's wetted length l_w:
# body coordinates (xi, eta_b, zeta0 + zeta_lw l_w) (m), member axis (ax_a, ax_b, ax_c) in the
# body frame, quadrature weight w0 + w_lw l_w (m, or m^2 on the keel disk), member diameter (m),
# 1 on the column (0 on the spokes and the keel).
BODY_FIELDS = ("xi", "eta_b", "zeta0", "zeta_lw", "ax_a", "ax_b", "ax_c", "w0", "w_lw", "diameter", "on_column")


def body_points(ns, P, strips):
    """The wet quadrature points as BODY_FIELDS rows, in order: column (Gauss-Legendre over the
    wetted length), 4 spokes at the keel (Gauss-Legendre), keel disk (Gauss-Chebyshev), MODEL.md
    section 7."""
    rows = []
    u, w = strips.legendre(strips.n_column)
    for ui, wi in zip(u, w):
        rows.append([0, 0, -P.dh, ns.const((1 + ui) / 2), 0, 0, 1, 0, ns.const(wi / 2), P.D, 1])
    u, w = strips.legendre(strips.n_spoke)
    for leg in range(4):
        cp, sp = leg_direction(P, leg)
        for ui, wi in zip(u, w):
            r = P.D / 2 + P.L_s * ns.const((1 + ui) / 2)
            rows.append([r * cp, r * sp, -P.dh, 0, cp, sp, 0, P.L_s * ns.const(wi / 2), 0, P.D_s, 0])
    u, w = strips.chebyshev_u()
    R = P.D / 2
    for ui, wi in zip(u, w):
        rows.append([R * ns.const(ui), 0, -P.dh, 0, 0, 0, 1, 2 * R ** 2 * ns.const(wi), 0, P.D, 0])
    return rows


def wetted_length(ns, q, eta_c, P):
    """l_w: the wet column from the keel up to :func:`wetted_top`, m."""
    return wetted_top(ns, q, eta_c, P) + P.dh


def strip_at(ns, q, qd, lw, row, P):
    """The Strip of a body point (a BODY_FIELDS row) at the pose q, q' with the column wet over l_w."""
    xi, eta, zeta0, zeta_lw, a, b, c, w0, w_lw, diameter, on_column = row
    zeta = zeta0 + zeta_lw * lw
    x, _, z, vx, vz = body_point(ns, q, qd, P, xi, eta, zeta)
    return Strip(xi, eta, zeta, x, z, vx, vz, body_axis(ns, q, a, b, c), w0 + w_lw * lw, diameter, on_column)


# What the C point loops read of each wet point: inertial position (m), velocity (m/s), member
# axis, quadrature weight (m, or m^2 on the keel disk), member diameter (m), body y (m), 1 on the column.
STRIP_FIELDS = ("x", "z", "vx", "vz", "ex", "ey", "ez", "weight", "diameter", "yb", "on_column")


def strip_fields(s):
    """A Strip's STRIP_FIELDS values."""
    return [s.x, s.z, s.vx, s.vz, *s.axis, s.weight, s.diameter, s.eta, s.on_column]


def strip_of(fields):
    """A Strip from its STRIP_FIELDS values (the loads need no body xi, zeta)."""
    x, z, vx, vz, ex, ey, ez, weight, diameter, yb, on_column = fields
    return Strip(None, yb, None, x, z, vx, vz, (ex, ey, ez), weight, diameter, on_column)


# -- Morison (Eqs. 27-39) and keel pressure ---------------------------------------------------
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _normal(v, e):
    d = _dot(v, e)
    return (v[0] - d * e[0], v[1] - d * e[1], v[2] - d * e[2])


def _norm(ns, v):
    return ns.sqrt(_dot(v, v) + DRAG_EPS ** 2)


def morison_per_length(ns, s, kin, P):
    """Morison force per unit length on a strip (Eqs. 30-36, relative-velocity drag), N/m:
    f = C_m rho (pi D^2/4) a_n + (1/2) rho C_d D |v_r| v_r, normal to the member axis.
    The -(C_m - 1) rho A x'' term of Eqs. 35-36 is the added mass of Eqs. 16-20, not here. On the
    column with the mcf switch, a_n is that of the MacCamy-Fuchs-corrected acceleration (MODEL.md
    section 7), so that the inertia force is MacCamy and Fuchs' diffraction force."""
    u, w, ax0, az0, _, ax_c, az_c = kin
    use_c = P.mcf * s.on_column   # 0 or 1, fixed for a point: no branch in the loop
    inertia = 1 - P.pf * s.on_column   # potential flow covers the column's inertia (its drag stays)
    ax, az = ax0 + use_c * (ax_c - ax0), az0 + use_c * (az_c - az0)
    e = s.axis
    a_n = _normal((ax, 0, az), e)
    v_r = _normal((u - s.vx, 0, w - s.vz), e)
    area = ns.pi * s.diameter ** 2 / 4
    drag = P.rho_w * P.Cd * s.diameter / 2
    # Eqs. 35-36 as printed: |U_N| of the water alone times (du/dt - dx/dt), normal parts.
    # The vectors are selected first, so that one norm serves either reading.
    printed = _normal((ax - s.vx, 0, az - s.vz), e)
    u_n = _normal((u, 0, w), e)
    on = _on(ns, P.eq35_printed)
    speed_of = [ns.if_else(on, u_n[i], v_r[i]) for i in range(3)]
    times = [ns.if_else(on, printed[i], v_r[i]) for i in range(3)]
    speed = _norm(ns, speed_of)
    return [inertia * P.Cm * P.rho_w * area * a_n[i] + drag * speed * times[i] for i in range(3)]


def strip_wave_load(ns, q, s, kin, P, keel):
    """One wet point's share of Eqs. 37-39: the Morison force on a line strip (or the dynamic
    pressure on a keel-disk point, along the axis) times its weight, as (F_x N, F_z N, M_y N m)
    generalised and the out-of-plane (F_y N, M_x N m, M_z N m) that the 3-DOF model drops."""
    if keel:
        # Froude-Krylov pressure, and in layer C the end plate's added-mass (diffraction) force
        # rho Ca_end (2/3) pi R^3 a.e, shared by the disk's points by area (MODEL.md section 7)
        a_axial = kin[2] * s.axis[0] + kin[3] * s.axis[2]
        plate = P.layer_c * P.rho_w * P.Ca_end * 2 * (P.D / 2) / 3 * a_axial
        f = [(1 - P.pf) * (kin[4] + plate) * s.weight * ei for ei in s.axis]   # potential flow covers the keel
    else:
        f = [fi * s.weight for fi in morison_per_length(ns, s, kin, P)]
    rx, ry, rz = s.x - q[0], s.eta, s.z - P.z_G - q[1]
    return list(generalised(q, P, s.x, s.z, f[0], f[2])) + [f[1], ry * f[2] - rz * f[1], rx * f[1] - ry * f[0]]


# -- wind (Eqs. 41-43) -------------------------------------------------------------------------
def wind_speed(ns, z, u_turb, P):
    """Eq. 41 log profile V_hub ln(z/z0)/ln(z_hub/z0), zero below z0, plus the turbulence u'(t)
    added uniformly over height (MODEL.md section 8), m/s."""
    return P.V_hub * ns.log(ns.if_else(z > P.z0, z, P.z0) / P.z0) / ns.log(P.z_hub / P.z0) + u_turb


# A tower drag point: body coordinate zeta about G (m) and drag area C D dz (m^2).
TOWER_FIELDS = ("zeta", "cda")


def tower_points(ns, P, strips):
    """Eq. 43's drag points as TOWER_FIELDS rows: Gauss strips of the tower from SWL at rest
    to H_tw, diameter D_tb to D_tt linearly, then the rotor-nacelle drag at the hub."""
    u, w = strips.legendre(strips.n_tower)
    base = -P.z_G  # body coordinate of the tower base (SWL at rest)
    rows = []
    for ui, wi in zip(u, w):
        frac = ns.const((1 + ui) / 2)
        dia = P.D_tb + (P.D_tt - P.D_tb) * frac
        rows.append([base + P.H_tw * frac, P.C_tw * dia * P.H_tw * ns.const(wi / 2)])
    rows.append([P.z_hub - P.z_G, P.C_rn * P.A_rn])
    return rows


def tower_point_load(ns, q, qd, u_turb, row, P):
    """Eq. 43 drag (1/2) rho_air C D dz |V - v| (V - v) at one tower point, with the relative
    velocity so that the wind damps the motion; generalised (N, N, N m)."""
    zeta, cda = row
    x, _, z, vx, vz = body_point(ns, q, qd, P, 0, 0, zeta)
    vrel = wind_speed(ns, z, u_turb, P) - vx
    fx = P.rho_air * cda / 2 * ns.sqrt(vrel ** 2 + DRAG_EPS ** 2) * vrel
    return list(generalised(q, P, x, z, fx, 0))


# -- stiffness, model B (Eqs. 1-14) ------------------------------------------------------------
def restoring_b(ns, q, P):
    """Model B restoring force R(q) = K(q) q (N, N, N m):
    K11 = n_t (T0 + dT1)/sqrt(x1^2 + L^2) (Eq. 4), dT1 = (EA/L)(sqrt(x1^2 + L^2) - L);
    K31 x1 = n_t [T0 (cos th - 1) + dT1 cos th] (Eqs. 5, 7); K33 = n_t EA/L + rho g A_c (Eq. 10);
    K51 = -K11 dh (Eq. 9); K55 x5 = F_b GM x5 + (n_t/2) dT5 P_a, dT5 = (EA/L) P_a cos x5 x5
    (Eqs. 11, 13). Switches give Eqs. 5, 10, 13 as printed."""
    x1, x3, x5 = q
    r = ns.sqrt(x1 ** 2 + P.L ** 2)
    dT1 = P.EA / P.L * (r - P.L)
    cos_th = P.L / r
    K11 = P.n_t * (P.T0 + dT1) / r
    k31x1 = ns.if_else(_on(ns, P.eq5_printed), P.n_t * (P.T0 + dT1) * cos_th - 3 * P.T0,
                       P.n_t * (P.T0 * (cos_th - 1) + dT1 * cos_th))
    K33 = P.n_t * P.EA / P.L + P.rho_w * P.g * P.A_c * ns.if_else(_on(ns, P.eq10_printed), P.d, 1)
    dT5 = P.EA / P.L * P.P_a * ns.cos(x5) * x5
    legs = P.n_t / 4  # tethers per leg ("2" in Eq. 13)
    k55x5 = ns.if_else(_on(ns, P.eq13_printed), (P.F_b * P.GM + 2 * legs * (P.T0 + dT5) * P.P_a) * x5,
                       P.F_b * P.GM * x5 + 2 * legs * dT5 * P.P_a)
    return [K11 * x1, k31x1 + K33 * x3, -K11 * P.dh * x1 + k55x5]


# -- tethers and first principles (layer C) ----------------------------------------------------
def leg_chords(ns, q, P, about_x=0):
    """Each leg's fairlead on the body and the chord from it to its anchor (MODEL.md section 3.2):
    fairlead at (P_a cos psi, P_a sin psi, -dh) in the body frame, psi = beta + k 90 deg, anchor
    straight below the fairlead's rest position on the seabed. Per leg: the fairlead's (x, z), the
    chord (dx, dy, dz) and its length l (m); the n_t/4 tethers of a leg share a fairlead. x is
    measured from a reference point ``about_x`` ahead of the body's axis (0: the axis, G)."""
    out = []
    for leg in range(4):
        cp, sp = leg_direction(P, leg)
        a, b = P.P_a * cp - about_x, P.P_a * sp
        x, y, z, _, _ = body_point(ns, q, (0, 0, 0), P, a, b, -P.dh)
        chord = (a - x, b - y, (P.z_G - P.dh - P.L) - z)
        out.append(((x, z), chord, ns.sqrt(chord[0] ** 2 + chord[1] ** 2 + chord[2] ** 2)))
    return out


def tension_b(P, l):
    """Model B's tether: T0 + (EA/L)(l - L), N, linear in the stretch and negative (pushing) when
    the tether is shorter than it would be at zero tension (MODEL.md section 3.1)."""
    return P.T0 + P.EA / P.L * (l - P.L)


def tether_force_c(ns, P, chord, l):
    """Layer C's tether on the body at its fairlead (N, 3), MODEL.md section 3.2: the chord tension
    T = max(0, EA/L_u (l - L_u)) over the unstretched length L_u, zero when slack (a tether cannot
    push), along the chord, and the tendon's submerged weight w that the fairlead carries,
    straight down: half of w L_u while the tendon is taut from end to end, the weight of its
    suspended part w s (1 - w s / 2 EA), s = min(l, L_u), once its lower part lies slack; the larger
    of the two, which is continuous. fmax and fmin have no branch in C."""
    T = ns.fmax(0, P.EA / P.L_u * (l - P.L_u))
    s = ns.fmin(l, P.L_u)
    weight = ns.fmax(P.w_t * P.L_u / 2, P.w_t * s * (1 - P.w_t * s / (2 * P.EA)) - T)
    return (T * chord[0] / l, T * chord[1] / l, T * chord[2] / l - weight)


def leg_tensions(ns, q, P):
    """The top tension of one tether of each leg (N): layer C's (with the layer_c switch) or B's."""
    out = []
    for _, chord, l in leg_chords(ns, q, P):
        f = tether_force_c(ns, P, chord, l)
        out.append(ns.if_else(_on(ns, P.layer_c), ns.sqrt(f[0] ** 2 + f[1] ** 2 + f[2] ** 2), tension_b(P, l)))
    return out


def output_channels(ns, q, qd, u_turb, P):
    """The output channels that are algebraic in the state and the turbulence, by their contract
    slot (derivation/contract.py: OUTPUT_SLOTS): each leg's tether tension (N, :func:`leg_tensions`)
    and the hub wind speed (m/s, Eq. 41 at z_hub plus u'(t): V_hub + u')."""
    out = {f"tension_leg{k + 1}": T for k, T in enumerate(leg_tensions(ns, q, P))}
    out["wind_hub"] = wind_speed(ns, P.z_hub, u_turb, P)
    return out


def slack_margins(ns, q, P):
    """What decides each leg's slack (N): layer C's unclamped EA/L_u (l - L_u), negative while the
    tethers are slack; B's linear tension, negative while they push. The driver locates the sign
    changes (slack events)."""
    return [ns.if_else(_on(ns, P.layer_c), P.EA / P.L_u * (l - P.L_u), tension_b(P, l))
            for _, _, l in leg_chords(ns, q, P)]


def tethers_generalised(ns, q, P, about_x=0):
    """The generalised force of the exact tethers (:func:`tether_force_c`) on the body at pose q
    of the reference point (G, or a point ``about_x`` ahead of the axis at height P.z_G), moments
    about it (N, N, N m)."""
    Q = [0, 0, 0]
    for (x, z), chord, l in leg_chords(ns, q, P, about_x):
        f = tether_force_c(ns, P, chord, l)
        g = generalised(q, P, x, z, P.n_t / 4 * f[0], P.n_t / 4 * f[2])
        Q = [Q[j] + g[j] for j in range(3)]
    return Q


def restoring_c(ns, q, P):
    """Layer C restoring force (N, N, N m): minus the generalised force of the exact tethers
    (:func:`tethers_generalised`), gravity and linear hydrostatics about G
    (F_z = F_b - M g - rho g A_wp x3, M_y = -F_b GM x5)."""
    Q = tethers_generalised(ns, q, P)
    Q[1] += P.F_b - P.M * P.g - P.rho_w * P.g * P.A_c * q[1]
    Q[2] += -P.F_b * P.GM * q[2]
    return [-v for v in Q]


def restoring(ns, q, P):
    """The restoring force of the run: model B, or layer C with the layer_c switch (N, N, N m)."""
    return [ns.if_else(_on(ns, P.layer_c), c, b) for b, c in zip(restoring_b(ns, q, P), restoring_c(ns, q, P))]


# -- mass and added mass (Eqs. 15-20) ----------------------------------------------------------
def mass_matrix(ns, q, eta_c, P, layer="B"):
    """M(q) = [[M + Ma11, 0, Ma15], [0, M + Ma33, 0], [Ma51, 0, I55 + Ma55]] (kg, kg m, kg m^2)
    with m_a = rho (C_m - 1) A_c over the wet column zeta in [-dh, top] (Eqs. 16-20 about G):
    Ma11 = Ma33 = m_a l_w, Ma15 = m_a (top^2 - dh^2)/2, Ma55 = m_a (top^3 + dh^3)/3.
    Layer C (or the eq17_keel or layer_c switch): Ma33 = rho Ca_end (2/3) pi R^3, the keel's end plate.
    With the pf switch (potential flow, layer C) the hull's A_inf instead of the strips' (MODEL.md
    section 7.2)."""
    top = wetted_top(ns, q, eta_c, P)
    ma = P.rho_w * (P.Cm - 1) * P.A_c * (1 - P.pf)
    lw = top + P.dh
    ma15 = ma * (top ** 2 - P.dh ** 2) / 2
    keel = P.rho_w * P.Ca_end * 2 * ns.pi * (P.D / 2) ** 3 / 3 * (1 - P.pf)
    ma33 = keel if layer == "C" else ns.if_else(_on(ns, P.eq17_keel + P.layer_c), keel, ma * lw)
    ma51 = ns.if_else(_on(ns, P.eq18_printed), ns.pi * P.rho_w * P.D ** 2 * P.d / 8, ma15)
    return [[P.M + ma * lw + P.pf * P.A11_inf, 0, ma15 + P.pf * P.A15_inf],
            [0, P.M + ma33 + P.pf * P.A33_inf, 0],
            [ma51 + P.pf * P.A15_inf, 0, P.I55 + ma * (top ** 3 + P.dh ** 3) / 3 + P.pf * P.A55_inf]]


def solve_mass(Mq, r):
    """Solve M a = r for the surge-pitch coupled, heave-decoupled structure of Eq. 15."""
    a, b, c, e, m33 = Mq[0][0], Mq[0][2], Mq[2][0], Mq[2][2], Mq[1][1]
    det = a * e - b * c
    return [(e * r[0] - b * r[2]) / det, r[1] / m33, (a * r[2] - c * r[0]) / det]


# -- damping (Eq. 21) ---------------------------------------------------------------------------
def rest_diagonals(ns, P):
    """Diagonals of the mass matrix and of the tangent stiffness at rest (kg, kg, kg m^2;
    N/m, N/m, N m/rad): M0 and K0 of Eq. 21 (of layer C with the layer_c switch)."""
    q = [ns.symbol("x1_rest"), ns.symbol("x3_rest"), ns.symbol("x5_rest")]
    K = ns.jacobian_at_zero(restoring(ns, q, P), q)
    M = mass_matrix(ns, [0, 0, 0], 0, P)
    return [M[i][i] for i in range(3)], [K[i][i] for i in range(3)]


def rayleigh_damping(ns, P, rest=None):
    """Eq. 21: C = alpha M0 + beta K0 (diagonal), with alpha, beta from zeta_i = alpha/(2 w_i)
    + beta w_i/2 at two frequencies (default the uncoupled surge and heave natural
    frequencies), or as given; ``rest`` is :func:`rest_diagonals` if already at hand.
    Returns (c11 N s/m, c33 N s/m, c55 N m s)."""
    M0, K0 = rest if rest is not None else rest_diagonals(ns, P)
    w1 = ns.if_else(P.w1 > 0, P.w1, ns.sqrt(K0[0] / M0[0]))
    w2 = ns.if_else(P.w2 > 0, P.w2, ns.sqrt(K0[1] / M0[1]))
    beta = 2 * (P.zeta2 * w2 - P.zeta1 * w1) / (w2 ** 2 - w1 ** 2)
    alpha = 2 * w1 * w2 * (P.zeta1 * w2 - P.zeta2 * w1) / (w2 ** 2 - w1 ** 2)
    alpha = ns.if_else(_on(ns, P.ray_given), P.ray_alpha, alpha)
    beta = ns.if_else(_on(ns, P.ray_given), P.ray_beta, beta)
    return [alpha * M0[i] + beta * K0[i] for i in range(3)]


# -- equation of motion (Eq. 44) ---------------------------------------------------------------
def accelerations(ns, q, qd, eta_c, wave, wind, hydro, P):
    """Eq. 44 solved for q'': M(q) q'' = F_wave + F_wind + F_hydro - C q' - R(q), with the wave
    loads (the sum of :func:`strip_wave_load` over the wet points), the wind loads (the sum of
    :func:`tower_point_load` over the tower points), the potential-flow loads F_hydro (the hull's
    excitation and radiation memory, which the driver integrates: 0 without potential flow), the
    Rayleigh damping C = diag(c11, c33, c55) of Eq. 21 and R of model B (or layer C with the
    layer_c switch); m/s^2, m/s^2, rad/s^2."""
    R = restoring(ns, q, P)
    C = (P.c11, P.c33, P.c55)
    rhs = [wave[i] + wind[i] + hydro[i] - C[i] * qd[i] - R[i] for i in range(3)]
    return solve_mass(mass_matrix(ns, q, eta_c, P), rhs)
