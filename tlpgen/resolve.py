"""What a user names, resolved into the objects a run takes, the same way for the command line and
for sweep files: a platform from a preset's name, a paper model's number or a YAML file; a sea
state from the --sea flags (a sweep file's SeaState names are tlpgen.sea.from_hydrodyn's); the
run settings and model options from flags or a mapping (tlpgen.schema)."""
from __future__ import annotations

from pathlib import Path

from .errors import InputError
from .options import ModelOptions, RunSettings
from .params import Platform
from .schema import add_arguments, fields, from_arguments, split


def is_platform_file(spec) -> bool:
    """A platform given as a file: its name ends in .yaml or .yml (any case)."""
    return str(spec).lower().endswith((".yaml", ".yml"))


def platform(spec, base: Path | None = None) -> Platform:
    """A platform: "1", "2", "3" (the paper's models), a preset's name, or a YAML file (a
    relative path is relative to ``base`` when given)."""
    spec = str(spec)
    if spec in ("1", "2", "3"):
        return Platform.preset(f"model{spec}")
    if is_platform_file(spec):
        path = Path(spec)
        return Platform.from_yaml(path if base is None or path.is_absolute() else base / path)
    if "/" in spec or "\\" in spec or Path(spec).exists():
        raise InputError(f"--model {spec}: a platform file's name must end in .yaml or .yml (presets: "
                         "model1, model2, model3, mit_nrel_tlp)")
    return Platform.preset(spec)


def settings_from_mapping(mapping, source: str):
    """(RunSettings, ModelOptions) from a mapping of any of their fields (a sweep file's run
    section): unknown keys refused naming the allowed ones, every value checked."""
    if mapping is None:
        mapping = {}
    if not isinstance(mapping, dict):
        raise InputError(f"{source}: must be a mapping of settings ({', '.join(f.name for f in fields(RunSettings))}, "
                         f"{', '.join(f.name for f in fields(ModelOptions))})")
    run, model = split(mapping, RunSettings, ModelOptions, source=source)
    from .schema import from_mapping
    return from_mapping(RunSettings, run, source), from_mapping(ModelOptions, model, source)


def add_setting_flags(parser, skip=()):
    """Every run setting's and model option's flag (tlpgen.schema.add_arguments)."""
    add_arguments(parser, RunSettings, skip)
    add_arguments(parser, ModelOptions, skip)


def add_option_flags(parser):
    """The model options' flags alone (a command with no run: eigen, rao, spectral)."""
    add_arguments(parser, ModelOptions)


def options_from_flags(args) -> ModelOptions:
    """The model options from their flags (:func:`add_option_flags`)."""
    return from_arguments(ModelOptions, args)


def settings_from_flags(args, **run_defaults):
    """(RunSettings, ModelOptions) from the parsed flags; ``run_defaults``: a command's own
    defaults for settings whose flag was not given."""
    given = {k: v for k, v in run_defaults.items() if getattr(args, k, None) is None}
    return from_arguments(RunSettings, args, **given), from_arguments(ModelOptions, args)


# -- the sea from flags (a sweep file's are SeaState's names: tlpgen.sea.from_hydrodyn) ----------
SEA_KINDS = ("still", "regular", "jonswap", "spectrum", "elev")


def add_sea_flags(parser, default_hs=6.6, default_tp=9.5):
    """The flags of a sea state (SeaState's names in brackets)."""
    g = parser.add_argument_group("sea state (SeaState's inputs)")
    g.add_argument("--hs", type=float, default=None, help=f"significant wave height WaveHs, m (regular: the height; "
                                                          f"default {default_hs:g})")
    g.add_argument("--tp", type=float, default=None, help=f"peak period WaveTp, s (regular: the period; default "
                                                          f"{default_tp:g})")
    g.add_argument("--gamma", type=float, default=None, help="peak shape WavePkShp (default: IEC's DEFAULT from "
                                                             "Tp/sqrt(Hs); 1: Pierson-Moskowitz)")
    g.add_argument("--seed", type=int, nargs="+", default=None, help="WaveSeed: one or two integers (default 1)")
    g.add_argument("--low-cutoff", type=float, default=None, help="WvLowCOff, rad/s (default 0.1)")
    g.add_argument("--high-cutoff", type=float, default=None, help="WvHiCOff, rad/s (default 3.5)")
    g.add_argument("--wave-tmax", type=float, default=None, help="WaveTMax, s (default: the run's length)")
    g.add_argument("--wave-dt", type=float, default=None, help="WaveDT, s (default 0.25)")
    g.add_argument("--nd-amp", action="store_true", default=None, help="WaveNDAmp: Rayleigh-distributed amplitudes")
    parser.set_defaults(_sea_defaults=(default_hs, default_tp))


SEA_FLAGS = ("hs", "tp", "gamma", "seed", "low_cutoff", "high_cutoff", "wave_tmax", "wave_dt", "nd_amp")
_SPECTRAL = ("seed", "low_cutoff", "high_cutoff", "wave_tmax", "wave_dt", "nd_amp")
SEA_KIND_FLAGS = {"still": (), "regular": ("hs", "tp"), "jonswap": ("hs", "tp", "gamma", *_SPECTRAL),
                  "spectrum": _SPECTRAL, "elev": ()}    # the flags each kind of sea uses


def sea_flags_given(args):
    """The sea flags given on the command line (their option names)."""
    return ["--" + k.replace("_", "-") for k in SEA_FLAGS if getattr(args, k, None) is not None]


def sea_from_flags(args, kind):
    """The sea state of ``kind`` ("still", "regular", "jonswap", "spectrum", "elev") from the flags
    (:func:`add_sea_flags`), or None for no kind (the load case's wave)."""
    from . import sea
    if kind is None:
        return None
    unused = [f for f in sea_flags_given(args) if f[2:].replace("-", "_") not in SEA_KIND_FLAGS[kind]]
    if unused:
        uses = ", ".join("--" + k.replace("_", "-") for k in SEA_KIND_FLAGS[kind]) or "none of the sea flags"
        raise InputError(f"{', '.join(unused)}: not used by --sea {kind}, which takes {uses}")
    hs_default, tp_default = args._sea_defaults
    hs = args.hs if args.hs is not None else hs_default
    tp = args.tp if args.tp is not None else tp_default
    common = {k: v for k, v in dict(low_cutoff=args.low_cutoff, high_cutoff=args.high_cutoff, tmax=args.wave_tmax,
                                    dt=args.wave_dt, seed=tuple(args.seed) if args.seed else (1,),
                                    nd_amp=args.nd_amp).items() if v is not None}
    if kind == "still":
        return sea.Still()
    if kind == "regular":
        return sea.Regular(height=hs, period=tp)
    if kind == "jonswap":
        return sea.Jonswap(hs=hs, tp=tp, gamma=args.gamma if args.gamma is not None else "DEFAULT", **common)
    path = getattr(args, "sea_file", None)
    if not path:
        raise InputError(f"--sea {kind}: give the file (--sea {kind} FILE)")
    if kind == "spectrum":
        return sea.UserSpectrum(path=path, **common)
    return sea.ElevationSeries(path=path)
