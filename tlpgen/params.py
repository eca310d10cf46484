"""Platform, turbine, site and load-case data (Tables 1-3, 7, 8 of Ebrahimi et al. 2014).

Every number carries its unit and its source next to it (field metadata ``unit`` and
``source``). Derived quantities (tether length, fairlead radius, system CG, pretension from
static equilibrium, pitch inertia about G, metacentric height, ...) are computed in
:class:`Derived`, never typed in. SI units throughout (m, kg, s, N, rad).

This module is plain data: it imports neither SymPy nor the compiled runtime, so the
derivation (build step) and the runtime share it.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from .dual import sqrt
from .errors import SEED_MAX, InputError, as_given, check_number, shown
from .schema import check, param

# The degrees of freedom q = (x1, x3, x5): surge (m), heave (m), pitch (rad), MODEL.md section 1
DOF = ("surge", "heave", "pitch")


@dataclass(frozen=True)
class Site:
    """Water, air and gravity at the site. Every field here and in the platform's sections has a
    range a real platform can have, at full or basin scale, with a wide margin: what lies outside
    is a typing error, and the floating-point range is never reached."""
    water_depth: float = param(150.0, "m", "Table 7 (water depth)", gt=0, le=11000)
    rho_water: float = param(1025.0, "kg/m^3", "assumption: sea water (MODEL.md section 2); 1000 reproduces Table 7's pretension", ge=500, le=2000)
    rho_air: float = param(1.225, "kg/m^3", "assumption: ISA sea level (MODEL.md section 2)", ge=0, le=10)
    g: float = param(9.80665, "m/s^2", "standard gravity", ge=1, le=30)

    def __post_init__(self):
        check(self, "site")


@dataclass(frozen=True)
class Turbine:
    """The NREL 5-MW turbine on the platform, parked (Tables 3 and 8)."""
    nacelle_mass: float = param(240000.0, "kg", "Table 8", ge=0, le=1e9)
    rotor_mass: float = param(110000.0, "kg", "Table 8", ge=0, le=1e9)
    tower_mass: float = param(347460.0, "kg", "Table 8", gt=0, le=1e9)
    cg_height: float = param(64.0, "m", "Table 3 (turbine centre of mass above SWL)", ge=-1e4, le=1e4)
    hub_height: float = param(90.0, "m", "Table 3", gt=0, le=1000)
    tower_height: float = param(87.6, "m", "NREL 5-MW tower top above SWL (MODEL.md section 2)", gt=0, le=1000)
    tower_base_diameter: float = param(6.0, "m", "NREL 5-MW tower (MODEL.md section 2)", gt=0, le=100)
    tower_top_diameter: float = param(3.87, "m", "NREL 5-MW tower (MODEL.md section 2)", gt=0, le=100)
    tower_cd: float = param(1.0, "-", "assumption: OpenFAST TwrCd (MODEL.md section 8)", ge=0, le=10)
    rotor_drag_area: float = param(0.0, "m^2", "assumption: off, the paper loads the tower only (MODEL.md section 8)", ge=0, le=1e5)
    rotor_cd: float = param(1.0, "-", "assumption: used only when rotor_drag_area > 0", ge=0, le=10)

    def __post_init__(self):
        check(self, "turbine")
        if self.hub_height < self.tower_height:
            raise InputError(f"turbine.hub_height = {as_given(self.hub_height)} m: must be >= turbine.tower_height "
                             f"({self.tower_height:g} m): the hub sits on the tower top")
        if not 0 < self.tower_cg < self.tower_height:
            raise InputError(f"turbine.cg_height = {self.cg_height:g} m: puts the tower's centre of mass at "
                             f"{self.tower_cg:.4g} m, outside the tower (0 to {self.tower_height:g} m above SWL); "
                             "the turbine's centre of mass must lie between the tower's and the hub")

    @property
    def mass(self):
        """Turbine mass, kg."""
        return self.nacelle_mass + self.rotor_mass + self.tower_mass

    @property
    def rna_mass(self):
        """Rotor + nacelle mass (a point mass at the hub), kg."""
        return self.nacelle_mass + self.rotor_mass

    @property
    def tower_cg(self):
        """Tower CG above SWL placed so that the turbine CG is at ``cg_height``, m (MODEL.md section 2)."""
        return (self.mass * self.cg_height - self.rna_mass * self.hub_height) / self.tower_mass


@dataclass(frozen=True)
class Hydro:
    """Morison coefficients and the spokes' size."""
    cm: float = param(2.0, "-", "paper section 2.2.2 (C_m = 2)", ge=1, le=10)
    cd: float = param(0.6, "-", "assumption: OpenFAST MIT/NREL TLP hull (MODEL.md section 2)", ge=0, le=10)
    spoke_diameter: float = param(2.0, "m", "assumption: the paper gives none; a slender arm, "
                                   "its volume 4 x 9 m x pi m^2 is 1 % of model 1's column", gt=0, le=100)
    keel_ca: float = param(1.0, "-", "layer C: the keel end plate's added-mass coefficient, its added mass and "
                            "its excitation rho Ca (2/3) pi R^3 (HydroDyn's axial Ca, RAFT's CaEnd; MODEL.md section 7)", ge=0, le=10)
    wamit: str | None = param(None, "-", "layer C, hydro potential: the hull's WAMIT files (the path without .1, .3, "
                              ".hst, relative to the platform file), about the still-water point on the column's "
                              "axis; null: Capytaine's (shipped for the presets, else solved once and cached)",
                              text=True, optional=True)
    wamit_ulen: float = param(1.0, "m", "WAMIT's ULEN, the length the files are made dimensionless with", gt=0,
                              le=1000, omit=True)

    def __post_init__(self):
        check(self, "hydro")


def solid_cylinder_inertia(mass, diameter, draft):
    """Pitch inertia of a solid cylinder about its own CG, m (D^2/16 + d^2/12), kg m^2."""
    return mass * (diameter ** 2 / 16 + draft ** 2 / 12)


def assumed_platform_cg(draft):
    """Platform CG for models 2, 3: model 1's fraction of the draft, -40.612/47.89 = -0.848, m
    (assumption, MODEL.md section 2)."""
    m1 = Platform()   # the defaults are model 1
    return m1.cg_z / m1.draft * draft


def assumed_platform_inertia(mass, diameter, draft):
    """Platform pitch inertia about its own CG for models 2, 3, kg m^2 (assumption, MODEL.md
    section 2): the solid cylinder's times model 1's ratio of its inertia to its solid cylinder's."""
    m1 = Platform()
    ratio = m1.pitch_inertia / solid_cylinder_inertia(m1.mass, m1.diameter, m1.draft)
    return ratio * solid_cylinder_inertia(mass, diameter, draft)


@dataclass(frozen=True)
class Platform:
    """A TLP: column, spokes, tethers, with its turbine, hydrodynamic coefficients and site."""
    name: str = "custom"
    diameter: float = param(18.0, "m", "Table 2", gt=0, le=1000)
    draft: float = param(47.89, "m", "Table 2", gt=0, le=11000)
    mass: float = param(8.6e6, "kg", "Table 2 (platform mass)", gt=0, le=1e12)
    cg_z: float = param(-40.612, "m", "platform's own CG below SWL", ge=-11000, le=0)
    pitch_inertia: float = param(5.71624e8, "kg m^2", "platform's own pitch inertia about its CG", gt=0, le=1e16)
    spoke_length: float = param(9.0, "m", "Table 2", gt=0, le=1000)
    n_tethers: int = param(8, "-", "Table 2 (4 legs x 2)", gt=0, le=400, integer=True)
    tether_ea: float = param(1.5e9, "N", "Table 7 (tether stiffness 1,500,000 kN read as EA)", gt=0, le=1e16)
    fairlead_radius: float | None = param(None, "m", "null: D/2 + spoke_length (Eq. 14, the paper's)", gt=0, le=1000,
                                           optional=True)
    pretension: float | None = param(None, "N", "top tension per tether at rest, which must balance buoyancy and "
                                      "weight; null: from the tendon length, or from the static balance (rho V - M) g / n_t; "
                                      "at least 1 N (assumption: below, the surge period passes a day)",
                                      ge=1, le=1e10, optional=True)
    tendon_length: float | None = param(None, "m", "unstretched tendon length L_u as built (layer C; the platform then "
                                         "finds its own equilibrium); null: from the pretension", gt=0, le=20000, optional=True)
    tendon_weight: float = param(0.0, "N/m", "submerged tendon weight per unstretched length (layer C); 0: "
                                  "massless tendons (the paper)", ge=0, le=1e6, omit=True)
    turbine: Turbine = field(default_factory=Turbine)
    hydro: Hydro = field(default_factory=Hydro)
    site: Site = field(default_factory=Site)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError(f"platform.name = {self.name!r}: must be a name (text)")
        for key, cls in (("turbine", Turbine), ("hydro", Hydro), ("site", Site)):
            if not isinstance(getattr(self, key), cls):
                raise InputError(f"platform.{key} = {getattr(self, key)!r}: must be a tlpgen.params.{cls.__name__} "
                                 f"(or, in replace() and a file, a mapping of its fields)")
        check(self, "platform")
        if self.n_tethers % 4:
            raise InputError(f"platform.n_tethers = {self.n_tethers}: must be a multiple of 4 (four legs)")
        if not self.draft < self.site.water_depth:
            raise InputError(f"platform.draft = {as_given(self.draft)} m: must be > 0 and < site.water_depth "
                             f"({self.site.water_depth:g} m)")
        if not -self.draft <= self.cg_z:
            raise InputError(f"platform.cg_z = {as_given(self.cg_z)} m: must be >= -draft ({-self.draft:g} m) and <= 0")
        try:
            dv = self.derived
            bad = [f.name for f in dataclasses.fields(dv) if not math.isfinite(getattr(dv, f.name))]
        except (OverflowError, ZeroDivisionError):      # Python's float powers raise where products give inf
            bad = ["quantities"]
        if bad:
            raise InputError(f"platform: its derived {', '.join(bad)} (MODEL.md section 2) overflow the floating-point "
                             "range: check the sizes and masses, which must be of a real platform")
        _check_tendons(self, dv)

    @cached_property
    def derived(self) -> "Derived":
        return Derived.of(self)

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> "Platform":
        """A preset platform: the paper's "model1" (its simplified MIT/NREL TLP), "model2", "model3", or
        "mit_nrel_tlp" (OpenFAST's MIT/NREL TLP of the r-test, with its tendons)."""
        if not isinstance(name, str) or name not in _PRESETS:
            raise InputError(f"platform preset {name!r}: must be one of {', '.join(_PRESETS)}")
        return _PRESETS[name]()

    def replace(self, **changes) -> "Platform":
        """A copy with some fields changed (validated again); a section (turbine, hydro, site) may
        be given as a mapping of the fields of it to change."""
        check_known(self, changes, "platform")
        for key in ("turbine", "hydro", "site"):
            if isinstance(changes.get(key), dict):
                check_known(getattr(self, key), changes[key], key)
                changes[key] = dataclasses.replace(getattr(self, key), **changes[key])
        return dataclasses.replace(self, **changes)

    def scaled(self, scale: float, rho: float | None = None) -> "Platform":
        """This platform Froude-scaled by ``scale`` (1/135: to model scale) in water of density
        ``rho`` kg/m^3 (default unchanged); see :mod:`tlpgen.scaling`."""
        from .scaling import scale_platform
        return scale_platform(self, 1.0 / check_number("scale", scale, ">= 1e-4 and <= 1e4 (1/135: to model scale)",
                                                        lambda v: 1e-4 <= v <= 1e4), rho)

    @classmethod
    def from_dict(cls, data: dict, source: str = "platform") -> "Platform":
        """Build from a nested mapping of the same fields as :meth:`to_yaml` writes."""
        if not isinstance(data, dict):
            raise InputError(f"{source}: must be a mapping of platform fields, got {type(data).__name__}")
        nested = {"turbine": Turbine, "hydro": Hydro, "site": Site}
        kwargs = {}
        top = {f.name for f in dataclasses.fields(cls)}
        for key, value in data.items():
            if key not in top:
                raise InputError(f"{source}: unknown field {key!r}; allowed: {', '.join(sorted(top))}")
            if key in nested:
                kwargs[key] = _section(nested[key], value, key, source)
            else:
                kwargs[key] = value
        missing = [f.name for f in dataclasses.fields(cls)
                   if f.name not in data and f.name not in ("name", *nested) and not f.metadata.get("omit")]
        if missing:
            raise InputError(f"{source}: missing field {missing[0]!r} (all of {', '.join(missing)} missing)")
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path) -> "Platform":
        """Load a user platform from a YAML file (the template is what :meth:`to_yaml` writes);
        numbers as engineers write them (1.5e9) are numbers (tlpgen.yamlio)."""
        from .yamlio import load_file
        data = load_file(path, "platform file")
        wamit = data.get("hydro", {}).get("wamit") if isinstance(data, dict) and isinstance(data.get("hydro"), dict) \
            else None
        if isinstance(wamit, str) and wamit.strip() and not Path(wamit).is_absolute():   # relative to the file
            data = {**data, "hydro": {**data["hydro"], "wamit": str(Path(path).parent / wamit)}}
        return cls.from_dict(data, source=str(path))

    def to_yaml(self, path) -> Path:
        """Write this platform as a commented YAML template (unit and source on every line)."""
        lines = [f"# tlpgen platform '{self.name}': SI units; edit and load with Platform.from_yaml",
                 f"name: {self.name}"]
        lines += _yaml_lines(self, "")
        for sec in ("turbine", "hydro", "site"):
            lines.append(f"{sec}:")
            lines += _yaml_lines(getattr(self, sec), "  ")
        from .files import atomic_write
        return atomic_write(Path(path), ("\n".join(lines) + "\n").encode())


def check_platform(value, where: str = "") -> "Platform":
    """``value`` if it is a :class:`Platform`, else one InputError (after ``where``: what asked)."""
    if not isinstance(value, Platform):
        raise InputError(f"{where + ': ' if where else ''}platform = {shown(value)}: must be a tlpgen.Platform "
                         "(Platform.preset('model1'), Platform.from_yaml(path))")
    return value


def check_known(obj, changes, where):
    """Refuse a field ``obj`` (a dataclass) does not have, naming the ones it has."""
    names = {f.name for f in dataclasses.fields(obj)}
    unknown = sorted(set(changes) - names)
    if unknown:
        raise InputError(f"{where}: unknown field {unknown[0]!r}; allowed: {', '.join(sorted(names))}")


BALANCE_TOL = 1e-3   # relative to the buoyancy: what a platform's weight and pretension may leave out
MAX_STRAIN = 0.1     # the tethers' strain at rest T0 / EA, beyond which linear elasticity (Eq. 2) does not hold
                     # (assumption: steel tendons yield near 0.2 %, synthetic ropes fail near 10 %)


def _check_tendons(pl, dv):
    """The tendons of a platform: taut at rest, consistent with each other, and, unless their length
    is given as built, in balance with buoyancy and weight (MODEL.md section 2); each refusal names
    the field and the numbers."""
    net = dv.buoyancy - dv.M * pl.site.g          # what the tendons must carry at rest, N
    if pl.pretension is None and not net > 0:
        most = pl.site.rho_water * dv.V - pl.turbine.mass
        fix = (f"allowed platform.mass < {most:.6g} kg" if most > 0 else
               f"the column displaces {pl.site.rho_water * dv.V:.4g} kg, less than the turbine's {pl.turbine.mass:.4g} "
               "kg alone: a larger diameter or draft")
        raise InputError(
            f"platform.mass = {pl.mass:g} kg: buoyancy {dv.buoyancy:.4g} N must exceed the weight "
            f"{dv.M * pl.site.g:.4g} N (system mass {dv.M:.4g} kg), else the tethers are slack at rest; {fix}")
    if pl.tendon_length is not None and not pl.tendon_length < dv.L:
        raise InputError(f"platform.tendon_length = {as_given(pl.tendon_length)} m: must be < the fairlead-to-anchor "
                         f"distance h - d = {dv.L:g} m, else the tendons are slack at rest")
    if pl.pretension is not None and pl.tendon_length is not None:
        implied = pretension_of(pl.tendon_length, pl.tether_ea, dv.L, pl.tendon_weight)
        if abs(implied - pl.pretension) > BALANCE_TOL * pl.pretension:
            raise InputError(f"platform.pretension = {pl.pretension:.6g} N and platform.tendon_length = "
                             f"{pl.tendon_length:g} m disagree: that length gives {implied:.6g} N "
                             f"(give one of them, the other follows)")
    if pl.tendon_length is not None and pl.pretension is None:
        # as built: the platform finds its own equilibrium (Derived.imbalance), as OpenFAST's does; a
        # tendon so short that it would pull the hull under is no platform (its strain at q = 0)
        strain = (dv.L - pl.tendon_length) / pl.tendon_length
        if not strain < MAX_STRAIN:
            raise InputError(f"platform.tendon_length = {pl.tendon_length:g} m: over the {dv.L:g} m from fairlead to "
                             f"anchor it is stretched by {100 * strain:.3g} % at rest, past the {100 * MAX_STRAIN:g} % a "
                             f"tendon's linear elasticity holds to: allowed > {dv.L / (1 + MAX_STRAIN):.6g} m")
        _check_taut(pl, dv)
        return
    if abs(pl.n_tethers * dv.T0 - net) > BALANCE_TOL * dv.buoyancy:
        ballast = (net - pl.n_tethers * dv.T0) / pl.site.g
        fix = (f"platform.mass = {pl.mass + ballast:.7g} kg ({ballast:+.5g} kg of ballast)" if pl.mass + ballast > 0
               else f"platform.pretension = {net / pl.n_tethers:.6g} N" if net > 0 else "a larger draft or diameter")
        raise InputError(
            f"platform: the tendons carry {pl.n_tethers} x {dv.T0:.6g} N = {pl.n_tethers * dv.T0:.6g} N at rest but "
            f"buoyancy minus weight is {net:.6g} N: they do not balance (allowed within {BALANCE_TOL:g} of the "
            f"buoyancy); {fix} would balance them")
    strain = dv.T0 / pl.tether_ea
    if not strain < MAX_STRAIN:
        raise InputError(f"platform.tether_ea = {pl.tether_ea:g} N: the pretension {dv.T0:.4g} N stretches the tethers "
                         f"by {100 * strain:.3g} %, past the {100 * MAX_STRAIN:g} % a tendon's linear elasticity "
                         "holds to (MODEL.md section 3): a larger EA, or a smaller pretension")
    _check_taut(pl, dv)


MIN_TENSION = 1.0    # N: a tendon's least top tension at rest (assumption: below, model 1's surge period passes a day)


def _check_taut(pl, dv):
    """A tendon taut at rest from top to bottom: its top tension T0 at least MIN_TENSION and carrying
    its submerged weight w L_u (MODEL.md section 3.2); a heavier tendon hangs slack from the anchor
    up, and its natural periods are infinite."""
    if not dv.T0 >= MIN_TENSION:
        raise InputError(f"platform: the tendons' top tension at rest is {dv.T0:.4g} N, less than {MIN_TENSION:g} N: they "
                         "are all but slack (a larger buoyancy over the weight, a shorter tendon_length, or a pretension)")
    if not pl.tendon_weight * dv.L_u < dv.T0:
        raise InputError(f"platform.tendon_weight = {as_given(pl.tendon_weight)} N/m: over its {dv.L_u:.6g} m the tendon "
                         f"weighs {pl.tendon_weight * dv.L_u:.4g} N, more than its top tension at rest {dv.T0:.4g} N, so its "
                         f"bottom is slack at rest: a weight well under {dv.T0 / dv.L_u:.3g} N/m (the bound moves a little with the "
                         "weight, which stretches the tendon)")


def pretension_of(tendon_length, ea, span, weight):
    """Top tension per tether at rest of a vertical tendon of unstretched length L_u over the
    fairlead-to-anchor distance L: EA/L_u (L - L_u) + w L_u / 2 (N; MODEL.md section 3.2)."""
    return ea / tendon_length * (span - tendon_length) + weight * tendon_length / 2


def unstretched_length(pretension, ea, span, weight):
    """The unstretched length L_u (m) whose top tension at rest is ``pretension``: the root of
    (w/2) L_u^2 - (T0 + EA) L_u + EA L = 0 (the inverse of :func:`pretension_of`)."""
    b = pretension + ea        # the smaller root, written without the cancellation of b - sqrt(...)
    disc = b * b - 2 * weight * ea * span
    if not disc >= 0:
        raise InputError(f"platform.tendon_weight = {weight:g} N/m: no tendon of EA {ea:g} N over {span:g} m carries "
                         f"{pretension:.6g} N at its top under that weight (it would hang below its anchor): a "
                         "lighter tendon, or a larger pretension")
    return 2 * ea * span / (b + sqrt(disc))


def _section(cls, value, key, source):
    if not isinstance(value, dict):
        raise InputError(f"{source}: field {key!r} must be a mapping")
    names = {f.name for f in dataclasses.fields(cls)}
    for k in value:
        if k not in names:
            raise InputError(f"{source}: unknown field {key}.{k}; allowed: {', '.join(sorted(names))}")
    return cls(**value)


def _yaml_lines(obj, indent):
    out = []
    for f in dataclasses.fields(obj):
        if "unit" in f.metadata:
            value = getattr(obj, f.name)
            text = "null" if value is None else repr(value)
            out.append(f"{indent}{f.name}: {text}  # [{f.metadata['unit']}] {f.metadata['source']}")
    return out


@dataclass(frozen=True)
class Derived:
    """Quantities computed from a :class:`Platform` (MODEL.md section 2). Units in each comment."""
    L: float        # m, tether length h - d (Table 7: 102.11 m for model 1)
    P_a: float      # m, fairlead radius: given, or D/2 + L_s (Eq. 14)
    A_c: float      # m^2, column cross-section = waterplane area pi D^2/4
    V: float        # m^3, displaced volume A_c d
    M: float        # kg, system mass m_p + m_turbine
    z_G: float      # m, system CG relative to SWL
    dh: float       # m, G to keel d + z_G (Eq. 9)
    T0: float       # N, top tension per tether at rest (q = 0): given, from L_u, or (rho V - M) g / n_t
    L_u: float      # m, unstretched tendon length (given, or from T0: layer C)
    imbalance: float  # N, buoyancy - weight - n_t T0 at q = 0: 0 but for tendons given as built (layer C then
                      #    finds its equilibrium; layer B, the paper's model, takes q = 0 as balanced)
    I55: float      # kg m^2, system pitch inertia about G
    I_wp: float     # m^4, waterplane second moment pi D^4/64
    z_B: float      # m, centre of buoyancy -d/2
    GM: float       # m, metacentric height z_B - z_G + I_wp/V
    buoyancy: float  # N, F_b = rho g V (Eq. 12)

    @classmethod
    def of(cls, p: Platform) -> "Derived":
        t, s = p.turbine, p.site
        A_c = math.pi * p.diameter ** 2 / 4
        V = A_c * p.draft
        M = p.mass + t.mass
        z_G = (p.mass * p.cg_z + t.mass * t.cg_height) / M
        I_wp = math.pi * p.diameter ** 4 / 64
        z_B = -p.draft / 2
        I55 = (p.pitch_inertia + p.mass * (p.cg_z - z_G) ** 2
               + t.rna_mass * (t.hub_height - z_G) ** 2
               + t.tower_mass * (t.tower_height ** 2 / 12 + (t.tower_cg - z_G) ** 2))
        L = s.water_depth - p.draft
        if p.pretension is not None:
            T0 = p.pretension
        elif p.tendon_length is not None:
            T0 = pretension_of(p.tendon_length, p.tether_ea, L, p.tendon_weight)
        else:
            T0 = (s.rho_water * V - M) * s.g / p.n_tethers
        L_u = (p.tendon_length if p.tendon_length is not None else
               unstretched_length(T0, p.tether_ea, L, p.tendon_weight) if T0 > 0 else L)
        buoyancy = s.rho_water * s.g * V
        return cls(L=L, P_a=p.fairlead_radius if p.fairlead_radius is not None else p.diameter / 2 + p.spoke_length,
                   A_c=A_c, V=V, M=M, z_G=z_G, dh=p.draft + z_G, T0=T0, L_u=L_u, imbalance=buoyancy - M * s.g - p.n_tethers * T0,
                   I55=I55, I_wp=I_wp, z_B=z_B, GM=z_B - z_G + I_wp / V, buoyancy=buoyancy)


def _model1():
    return Platform(name="model1")  # the defaults are the MIT/NREL TLP (model 1)


def _paper_model(name, diameter, draft, mass):
    return Platform(name=name, diameter=diameter, draft=draft, mass=mass, cg_z=assumed_platform_cg(draft),
                    pitch_inertia=assumed_platform_inertia(mass, diameter, draft))


# OpenFAST's regression test of the MIT/NREL TLP (repository OpenFAST/r-test, folder
# glue-codes/openfast/5MW_TLP_DLL_WTurb_WavesIrr_WavesMulti); "file:line" below is in that folder
# (ElastoDyn.dat: NRELOffshrBsline5MW_MIT_NREL_TLP_ElastoDyn.dat at 2668efa; HydroDyn.dat:
# NRELOffshrBsline5MW_MIT_NREL_TLP_HydroDyn.dat at 26caf02; MoorDyn.dat: ..._MoorDyn.dat at 6bdd4df;
# ED.sum, MAP.sum: linux-gnu/5MW_TLP_DLL_WTurb_WavesIrr_WavesMulti.ED.sum at 2668c76, .MAP.sum at 22aa3c8).
# The NREL 5-MW tower's mass per length (kg/m) at its 20 nodes (m above SWL), 4.38 m apart: ED.sum,
# "Interpolated tower properties" (HNodes, TMassDen)
_NREL5MW_TOWER = (
    (2.19, 6.57, 10.95, 15.33, 19.71, 24.09, 28.47, 32.85, 37.23, 41.61, 45.99, 50.37, 54.75, 59.13, 63.51, 67.89,
     72.27, 76.65, 81.03, 85.41),
    (5501.260, 5322.040, 5145.763, 4972.428, 4802.038, 4634.592, 4470.090, 4308.530, 4149.915, 3994.245, 3841.515,
     3691.725, 3544.880, 3400.980, 3260.025, 3122.015, 2986.945, 2854.815, 2725.630, 2599.390))


def _mit_nrel_tlp():
    """The MIT/NREL TLP of OpenFAST's r-test (source of every value beside it; MODEL.md section 2)."""
    z, rho_l = _NREL5MW_TOWER
    tower = [r * 4.38 for r in rho_l]                       # kg per node
    tower_mass = sum(tower)                                 # 347,460 kg (ED.sum: Tower Mass 347460.232)
    tower_cg = sum(m_ * z_ for m_, z_ in zip(tower, z)) / tower_mass
    rotor, nacelle = 109389.842, 240000.0                   # kg: ED.sum Rotor Mass; ElastoDyn.dat:78 NacMass
    nacelle_z = 87.6 + 1.75                                 # m: ElastoDyn.dat:64 TowerHt + :59 NacCMzn
    cg = (tower_mass * tower_cg + rotor * 90.0 + nacelle * nacelle_z) / (tower_mass + rotor + nacelle)
    turbine = Turbine(nacelle_mass=nacelle, rotor_mass=rotor, tower_mass=tower_mass, cg_height=cg, hub_height=90.0,
                      tower_height=87.6)   # hub: ED.sum Hub-Height; tower top: ElastoDyn.dat:64
    return Platform(
        name="mit_nrel_tlp", diameter=18.0,      # m: HydroDyn.dat:109 PropD
        draft=47.89,                             # m: HydroDyn.dat:103 joint 1 z; MoorDyn.dat:19-26 fairlead z
        mass=8600410.0,                          # kg: ElastoDyn.dat:81 PtfmMass
        cg_z=-40.612,                            # m: ElastoDyn.dat:68 PtfmCMzt
        pitch_inertia=571624000.0,               # kg m^2: ElastoDyn.dat:83 PtfmPIner
        spoke_length=18.0, fairlead_radius=27.0,  # m: MoorDyn.dat:19-26 fairleads at 27 m, the column's radius 9 m
        n_tethers=8, tether_ea=1.5e9,            # MoorDyn.dat:30-37 lines; :7 EA
        tendon_length=151.73,                    # m: MoorDyn.dat:30-37 UnstrLen (MAP.dat:14), as built
        tendon_weight=1010.50,                   # N/m: MAP.sum:14 omega (MoorDyn.dat:7: 116.027 kg/m, 0.127 m)
        turbine=turbine,
        hydro=Hydro(cd=0.6),                     # HydroDyn.dat:113 SimplCd; Cm 2 and the 2 m spokes: MODEL.md section 2
        site=Site(water_depth=200.0, rho_water=1025.0))   # m, kg/m^3: HydroDyn.dat:6 WtrDpth, :5 WtrDens


_PRESETS = {
    "model1": _model1,
    # Table 2: D, d, platform mass; CG and inertia by the documented assumptions
    "model2": lambda: _paper_model("model2", 34.0, 10.79, 8.0e6),
    "model3": lambda: _paper_model("model3", 29.0, 21.73, 8.3e6),
    # OpenFAST's MIT/NREL TLP (r-test): the real platform, with its tendons and 200 m of water
    "mit_nrel_tlp": _mit_nrel_tlp,
}


@dataclass(frozen=True)
class LoadCase:
    """Environmental conditions (Table 1): a regular wave and, optionally, turbulent sheared wind.
    ``sea``: a sea state of :mod:`tlpgen.sea` (JONSWAP, a user spectrum, an .Elev series, still
    water) instead of the regular wave of wave_height and wave_period (None: that wave)."""
    number: int = 0
    wave_height: float = param(6.6, "m", "Table 1", ge=0, le=1000)
    wave_period: float = param(9.5, "s", "Table 1", gt=0, le=1000)
    heading: float = param(0.0, "deg", "assumption: wave along the forward leg (MODEL.md section 7)", gt=-180, le=180)
    wind_speed: float = param(0.0, "m/s", "Table 1 (V_hub, 1-hour mean; 0 = no wind); at most 80: past IEC "
                               "61400-1 class I's 50-year gust (70 m/s)", ge=0, le=80)
    turbulence_intensity: float = param(0.12, "-", "Eq. 42, GL offshore", ge=0, lt=1)
    roughness: float = param(0.05, "m", "Eq. 41, DNV", gt=0, le=10)
    seed: int = param(1, "-", "assumption: turbulence phases' seed", ge=0, le=SEED_MAX, integer=True)
    sea: object = None

    def __post_init__(self):
        check(self, "load_case")
        from .wind import MIN_TURBULENT_SPEED
        if 0 < self.wind_speed < MIN_TURBULENT_SPEED and self.turbulence_intensity > 0:     # as the run's turbulence
            raise InputError(f"load_case.wind_speed = {as_given(self.wind_speed)} m/s: must be 0 or >= "
                             f"{MIN_TURBULENT_SPEED:g} m/s for turbulence (Kaimal's spectrum is of a wind that blows), or "
                             "turbulence_intensity 0")
        from .sea import SeaState
        if self.sea is not None and not isinstance(self.sea, SeaState):
            raise InputError(f"load_case.sea = {self.sea!r}: must be a sea state of tlpgen.sea (Jonswap, "
                             "UserSpectrum, ElevationSeries, Regular, Still) or None")

    @property
    def sea_state(self):
        """The sea this case runs: its ``sea``, else the regular wave (still water if wave_height = 0)."""
        from .sea import Regular, Still
        if self.sea is not None:
            return self.sea
        return Regular(self.wave_height, self.wave_period) if self.wave_height > 0 else Still()

    def replace(self, **changes) -> "LoadCase":
        """A copy with some fields changed (validated again)."""
        check_known(self, changes, "load_case")
        return dataclasses.replace(self, **changes)

    def describe_sea(self) -> str:
        """The case's sea in a few words ("load case 2: regular wave H 6.6 m, T 9.5 s")."""
        sea = self.sea_state.describe()
        return f"load case {self.number}: {sea}" if self.number and self.sea is None else sea

    def describe_wind(self) -> str:
        """The case's wind in a few words ("wind 23 m/s at the hub, turbulence 12 %")."""
        if self.wind_speed <= 0:
            return "no wind"
        return f"wind {self.wind_speed:g} m/s at the hub, turbulence {100 * self.turbulence_intensity:g} %"

    def scaled(self, scale: float) -> "LoadCase":
        """This load case Froude-scaled by ``scale`` (1/135: to model scale)."""
        from .scaling import scale_case
        return scale_case(self, 1.0 / check_number("scale", scale, ">= 1e-4 and <= 1e4 (1/135: to model scale)",
                                                    lambda v: 1e-4 <= v <= 1e4))

    @property
    def amplitude(self):
        """Wave amplitude H/2, m (Eq. 22)."""
        return self.wave_height / 2

    @property
    def omega(self):
        """Wave angular frequency 2 pi / T, rad/s."""
        return 2 * math.pi / self.wave_period


_LOAD_CASES = {
    1: dict(wave_height=3.3, wave_period=9.5),
    2: dict(wave_height=6.6, wave_period=9.5),
    3: dict(wave_height=6.6, wave_period=9.5, wind_speed=23.0),
}


def load_case(number: int) -> LoadCase:
    """Load case 1, 2 or 3 of Table 1."""
    if isinstance(number, bool) or not isinstance(number, numbers.Integral) or number not in _LOAD_CASES:
        raise InputError(f"load case {number!r}: must be 1, 2 or 3 (Table 1)")
    return LoadCase(number=int(number), **_LOAD_CASES[int(number)])
