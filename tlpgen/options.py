"""The model options and the run settings, each field defined once (tlpgen.schema): the Python
API (``ModelOptions``, ``RunSettings``, the keywords of :func:`tlpgen.simulate`), the command
line's flags, a sweep file's ``run:`` keys and the README's tables all come from these fields."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .errors import InputError, as_given
from .schema import check, fields, param, split

# The "stretch" option's values, in the order derivation.model.stretched_z reads the parameter (0, 1, 2)
STRETCH_MODES = ("wheeler", "none", "extrapolation")
# The paper's evaluable "as printed" readings (MODEL.md, layers A/B): name -> parameter switch.
# eq17 is not a printed reading: it puts layer C's keel added mass into model B (MODEL.md).
PRINTED_READINGS = {
    "eq5": "eq5_printed",     # K31 x1 with -3 T0
    "eq10": "eq10_printed",   # K33 = n_t EA/L + rho g A_c d
    "eq13": "eq13_printed",   # K55 = F_b GM + 2 (T0 + dT5) P_a as the stiffness
    "eq17": "eq17_keel",      # heave added mass of the keel (layer C's) instead of the paper's
    "eq18": "eq18_printed",   # Ma51 with d for d^2
    "eq35": "eq35_printed",   # drag on du/dt - dx/dt
}
HYDRO = ("morison", "mcf", "potential")   # the hull's hydrodynamics (layer C)
RAYLEIGH_ZETA = (0.02, 0.02)               # the Rayleigh damping ratios' default (MODEL.md section 5)
LAYER_C_HYDRO = "potential"                 # layer C's default (README, "Potential flow": its pitch response)
METHODS = ("dopri5", "rk4")            # the driver's (derivation/contract.py: METHODS; a test checks)
BACKENDS = ("sympy", "casadi")
KINEMATICS = ("auto", "direct", "grid")
# The states' scales (m, m, rad, m/s, m/s, rad/s) that atol is multiplied by (assumption: a pitch
# of 0.01 rad moves the tower top about as much as 1 m of surge), and that Newton's steps are
# measured in.
STATE_SCALE = np.array([1.0, 1.0, 0.01, 1.0, 1.0, 0.01])


# damping_omega's range, rad/s (assumption: a platform's modes lie between a 100 min and a 0.06 s
# period; equal or far-off frequencies gave a Rayleigh damping of zero, or a beta past its 100 s)
MIN_DAMPING_OMEGA, MAX_DAMPING_OMEGA = 1e-3, 100.0


@dataclass(frozen=True)
class ModelOptions:
    """The model: its layer, wave stretching, wetted length, the paper's printed readings, damping."""
    layer: str = param("B", "-", "B: the paper's model (the default, what make paper holds against Tables 4-6); C: "
                       "first principles, the engineering model (tethers that go slack and snap, hydrostatics about G, "
                       "the keel's added mass and its excitation)", choices=("B", "C"), model_param="layer_c")
    hydro: str | None = param(None, "-", "the hull's hydrodynamics in layer C: morison (strip theory, C_m), mcf "
                              "(MacCamy-Fuchs inertia on the column) or potential (BEM coefficients: A_inf, the "
                              "excitation X(omega) and the radiation memory as states, Morison drag kept on every "
                              "member; MODEL.md section 7.2); none: the layer's default (morison for B, "
                              f"{LAYER_C_HYDRO} for C)", choices=HYDRO, optional=True)
    stretch: str = param("wheeler", "-", "wave kinematics above the still-water level: Wheeler stretching, none "
                         "(wet to z = 0) or vertical extrapolation", choices=STRETCH_MODES, model_param="stretch")
    freeze_wetted: bool = param(False, "-", "the column's wetted length frozen at the still-water draft",
                                model_param="freeze_lw")
    printed: tuple = param((), "-", "the paper's equations as printed instead of as repaired (MODEL.md); eq17 puts "
                           "layer C's keel added mass into model B", choices=tuple(PRINTED_READINGS), many=True,
                           model_param=PRINTED_READINGS)
    damping_zeta: tuple | None = param(None, "-", "Rayleigh damping ratios at the two frequencies damping_omega "
                                       "(Eq. 21); none: 2 % (assumption, MODEL.md section 5: the paper's stand-in "
                                       "for the structure's and the water's damping), 0 with potential flow (its "
                                       "radiation memory and the Morison drag are the water's damping)", ge=0, lt=1,
                                       pair=True, optional=True)
    damping_omega: tuple = param((0.0, 0.0), "rad/s", "the two frequencies of damping_zeta (0: the uncoupled surge and "
                                 "heave natural frequencies; a given one from 0.001 to 100 rad/s, the two 0.1 % apart)",
                                 ge=0, pair=True, model_param=("w1", "w2"))
    rayleigh_alpha: float | None = param(None, "1/s", "Rayleigh's alpha given directly, instead of damping_zeta (with "
                                         "rayleigh_beta, whose absence is 0)", ge=0, le=100, optional=True,
                                         model_param="ray_alpha")
    rayleigh_beta: float | None = param(None, "s", "Rayleigh's beta given directly (with rayleigh_alpha)", ge=0, le=100,
                                        optional=True, model_param="ray_beta")

    def __post_init__(self):
        check(self, "")
        if self.hydro not in (None, "morison") and self.layer != "C":
            raise InputError(f"hydro = '{self.hydro}': an option of layer C (layer B is the paper's Morison model); "
                             "use layer = 'C'")
        if "eq17" in self.printed and self.layer == "C":
            raise InputError("printed = eq17: puts layer C's keel added mass into model B; layer C has it already "
                             "(use it with layer = 'B')")
        if "eq18" in self.printed and self.hydro_model == "potential":
            raise InputError("printed = eq18: Eq. 18's strip coupling of the added mass, which potential flow replaces "
                             "by the hull's A_inf: use it with hydro = 'morison' or 'mcf'")
        w = self.damping_omega
        if any(0 < v < MIN_DAMPING_OMEGA or v > MAX_DAMPING_OMEGA for v in w) or (
                min(w) > 0 and not abs(w[0] - w[1]) > 1e-3 * max(w)):
            raise InputError(f"damping_omega = {w[0]:g} {w[1]:g} rad/s: two different frequencies (0.1 % apart or more), "
                             f"each 0 (the uncoupled natural frequency) or from {MIN_DAMPING_OMEGA:g} to "
                             f"{MAX_DAMPING_OMEGA:g} rad/s: Rayleigh's alpha and beta come from the two ratios there")
        defaults = {f.name: f.default for f in fields(self)}
        ratios = [k for k in ("damping_zeta", "damping_omega") if getattr(self, k) != defaults[k]]
        if ratios and (self.rayleigh_alpha is not None or self.rayleigh_beta is not None):
            raise InputError(f"{' and '.join(f'{k} = {getattr(self, k)}' for k in ratios)}: the damping ratios' "
                             "way to Rayleigh's alpha and beta, which rayleigh_alpha and rayleigh_beta give directly: "
                             "give one way")

    def replace(self, **changes) -> "ModelOptions":
        return replace(self, **changes)

    @property
    def hydro_model(self) -> str:
        """The hydrodynamics the run uses: ``hydro``, or the layer's default."""
        return self.hydro or ("morison" if self.layer == "B" else LAYER_C_HYDRO)

    @property
    def mcf(self) -> bool:
        return self.hydro_model == "mcf"

    @property
    def rayleigh_zeta(self) -> tuple:
        """The Rayleigh damping ratios the run uses: damping_zeta, or its default (RAYLEIGH_ZETA;
        0 with potential flow)."""
        if self.damping_zeta is not None:
            return self.damping_zeta
        return (0.0, 0.0) if self.hydro_model == "potential" else RAYLEIGH_ZETA


@dataclass(frozen=True)
class RunSettings:
    """A run: its length, output step, integrator and tolerances, start-up, kinematics, outputs."""
    duration: float = param(1000.0, "s", "length of the run", gt=0)
    dt: float = param(0.05, "s", "output step (and RK4's step over rk4_substeps)", gt=0)
    method: str = param("dopri5", "-", "the integrator: Dormand-Prince 5(4) with error control (ode45's) or classical "
                        "RK4 at a fixed step", choices=METHODS)
    rtol: float = param(1e-6, "-", "relative tolerance (dopri5; below 1e-12, past double precision, the step "
                        "collapses)", ge=1e-12, lt=1)
    atol: float = param(1e-8, "-", "absolute tolerance (dopri5), times each state's scale: 1 m, 1 m, 0.01 rad and the "
                        "same per s", ge=1e-14, lt=1)
    rk4_substeps: int = param(1, "-", "RK4 steps per output step", ge=1, le=10000, integer=True)
    ramp: float | None = param(None, "s", "the waves' start-up ramp (half cosine; none: twice the longest natural "
                               "period; 0: the paper's sudden start)", ge=0, optional=True)
    event_tol: float = param(1e-6, "s", "slack events are located to this time (1e-12 s least: below it a step's "
                             "rounding)", ge=1e-12, le=1)
    backend: str = param("sympy", "-", "the generated C the library is built from: SymPy's or CasADi's",
                         choices=BACKENDS)
    kinematics: str = param("auto", "-", "the wave field: summed over the components at every step (direct), "
                            "interpolated from a precomputed grid (grid), or the grid for irregular seas (auto)",
                            choices=KINEMATICS)
    grid_dt: float | None = param(None, "s", "the kinematics grid's time step (none: twice WaveDT)", gt=0, le=1,
                                  optional=True)
    grid_reach: float | None = param(None, "m", "how far the kinematics grid reaches from each wet point's rest "
                                     "position (none: 10 m + 2 Hs)", ge=1, le=1000, optional=True)
    channels: bool = param(True, "-", "every output channel of every row (false: the states only, a third fewer "
                           "right-hand sides)")
    force: bool = param(False, "-", "run a sea past the breaking steepness (H/wavelength > 1/7) or 0.78 of the depth")

    def __post_init__(self):
        check(self, "")
        if self.dt > self.duration:
            raise InputError(f"dt = {as_given(self.dt)} s: must be <= duration ({self.duration:g} s)")
        unused = [k for k in ("grid_dt", "grid_reach") if getattr(self, k) is not None]
        if self.kinematics == "direct" and unused:
            raise InputError(f"{' and '.join(f'{k} = {getattr(self, k):g}' for k in unused)}: the kinematics grid's, "
                             "which kinematics = 'direct' does not use")
        if self.method == "dopri5" and self.rk4_substeps != 1:
            raise InputError(f"rk4_substeps = {self.rk4_substeps}: RK4's, which method = 'dopri5' does not use "
                             "(its step is set by rtol and atol)")
        defaults = {f.name: f.default for f in fields(self)}
        tuned = [k for k in ("rtol", "atol") if getattr(self, k) != defaults[k]]
        if self.method == "rk4" and tuned:
            raise InputError(f"{' and '.join(f'{k} = {getattr(self, k):g}' for k in tuned)}: the error control's, "
                             "which method = 'rk4' (a fixed step: dt / rk4_substeps) does not use")

    def replace(self, **changes) -> "RunSettings":
        return replace(self, **changes)


def check_options(options) -> None:
    """Refuse (InputError) model options that are neither a ModelOptions nor None."""
    if options is not None and not isinstance(options, ModelOptions):
        raise InputError(f"options = {options!r}: must be a tlpgen.options.ModelOptions or None")


def settings_and_options(settings=None, options=None, **overrides):
    """(RunSettings, ModelOptions) from the given ones (None: the defaults) with keyword overrides
    of any of their fields; an unknown keyword is refused naming the allowed ones."""
    if settings is not None and not isinstance(settings, RunSettings):
        raise InputError(f"settings = {settings!r}: must be a tlpgen.options.RunSettings")
    check_options(options)
    run, model = split(overrides, RunSettings, ModelOptions, source="simulate()")
    return (settings or RunSettings()).replace(**run), (options or ModelOptions()).replace(**model)


def names():
    """Every setting's name: the run settings', then the model options'."""
    return [f.name for f in fields(RunSettings)] + [f.name for f in fields(ModelOptions)]
