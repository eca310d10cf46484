"""The model's parameter vector, filled by name from a platform, a load case and options.

The names and their order are the derivation's (``derivation.model.PARAMETERS``, recorded in
``generated/manifest.json``); this module only knows how each is computed from the data.
"""
from __future__ import annotations

import math

from .options import ModelOptions
from .schema import model_parameters
from .params import LoadCase, Platform


def parameter_values(platform: Platform, case: LoadCase | None = None, options: ModelOptions | None = None,
                     ramp: float = 0.0, hydro=None) -> dict:
    """Every model parameter by name (SI): the platform's and the load case's here, the model
    options' from their schema fields (tlpgen.schema.model_parameters), the hull's hydrodynamics
    (options.hydro_model; ``hydro``: its potential-flow coefficients about G, whose A_inf the
    mass matrix takes). The damping entries c11, c33, c55 are left at 0: they are filled from
    the generated ``rayleigh_damping`` of the same model."""
    options = options or ModelOptions()
    case = case or LoadCase(wave_height=0.0, wind_speed=0.0)
    dv, t, hy, s = platform.derived, platform.turbine, platform.hydro, platform.site
    given = options.rayleigh_alpha is not None or options.rayleigh_beta is not None
    return dict(
        rho_w=s.rho_water, g=s.g, h=s.water_depth,
        # Table 1: load cases without wind have air density 0 (no aerodynamic damping either)
        rho_air=s.rho_air if case.wind_speed > 0 else 0.0,
        D=platform.diameter, d=platform.draft, n_t=float(platform.n_tethers), EA=platform.tether_ea,
        L=dv.L, P_a=dv.P_a, L_s=platform.spoke_length, A_c=dv.A_c, V=dv.V, M=dv.M, z_G=dv.z_G,
        dh=dv.dh, T0=dv.T0, I55=dv.I55, GM=dv.GM, F_b=dv.buoyancy,
        Cm=hy.cm, Cd=hy.cd, D_s=hy.spoke_diameter, cos_beta=math.cos(math.radians(case.heading)),
        sin_beta=math.sin(math.radians(case.heading)),
        H_tw=t.tower_height, D_tb=t.tower_base_diameter, D_tt=t.tower_top_diameter, C_tw=t.tower_cd,
        z_hub=t.hub_height, A_rn=t.rotor_drag_area, C_rn=t.rotor_cd,
        V_hub=case.wind_speed, z0=case.roughness,
        c11=0.0, c33=0.0, c55=0.0, ray_given=1.0 if given else 0.0, T_ramp=float(ramp),
        L_u=dv.L_u, w_t=platform.tendon_weight, Ca_end=hy.keel_ca, mcf=float(options.hydro_model == "mcf"),
        pf=float(hydro is not None), zeta1=float(options.rayleigh_zeta[0]), zeta2=float(options.rayleigh_zeta[1]),
        **_added_mass(hydro), **model_parameters(options))


# the parameters of the hull's A_inf the mass matrix takes: name -> its (row, column) in A_inf
ADDED_MASS = dict(A11_inf=(0, 0), A15_inf=(0, 2), A33_inf=(1, 1), A55_inf=(2, 2))


def _added_mass(hydro) -> dict:
    """A_inf's entries the mass matrix takes (0 without potential flow)."""
    A = hydro.A_inf if hydro is not None else None
    return {name: float(A[i, j]) if A is not None else 0.0 for name, (i, j) in ADDED_MASS.items()}
