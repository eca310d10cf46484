"""The one contract between the generator, the C driver and the Python runtime.

Every layout that crosses the C boundary is defined here once: the named slots of the
accelerations output, of an output row's channels and of a run's info vector; the status codes;
the integration methods; the fields of the run and output structs. ``make derive`` emits them
into ``generated/tlp_model.h`` (``#define``s and ``typedef struct``s) and ``generated/manifest.json``;
the driver reads the macros and the runtime (``tlpgen/contract.py``) reads the manifest, so no
index into a C output array is written by hand anywhere else.
"""
from __future__ import annotations

PREFIX = "tlp_model"

# Every quantity a run outputs: (slot, kind of quantity for Froude scaling (tlpgen.scaling.KINDS),
# SI unit, the name it has in files (OpenFAST's where OpenFAST has one: ElastoDyn's Ptfm*,
# HydroDyn's Hydro*, SeaState's Wave1Elev, MoorDyn's FairTen#; "{tether}" is expanded to the legs'
# tethers, numbered 1 to n_t), meaning[, the time-history plot's panel it is drawn in, True for a
# column of its max and min in a sweep's table]). Files write angles in degrees, as OpenFAST
# does; the runtime keeps SI. tlpgen's results, writers, plots and sweep tables iterate these.
# The state y (6): positions and rates of G.
STATE_SLOTS = (
    ("surge", "length", "m", "PtfmSurge", "surge x1 of G", "surge"),
    ("heave", "length", "m", "PtfmHeave", "heave x3 of G", "heave"),
    ("pitch", "angle", "rad", "PtfmPitch", "pitch x5, positive with the tower top towards +x", "pitch"),
    ("surge_rate", "velocity", "m/s", "PtfmTVxi", "surge velocity x1'"),
    ("heave_rate", "velocity", "m/s", "PtfmTVzi", "heave velocity x3'"),
    ("pitch_rate", "angular_velocity", "rad/s", "PtfmRVyi", "pitch rate x5'"),
)
# The accelerations and loads of a right-hand side (the stage table's "accelerations" piece).
ACC_SLOTS = (
    ("qdd_surge", "acceleration", "m/s^2", "PtfmTAxi", "surge acceleration x1''"),
    ("qdd_heave", "acceleration", "m/s^2", "PtfmTAzi", "heave acceleration x3''"),
    ("qdd_pitch", "angular_acceleration", "rad/s^2", "PtfmRAyi", "pitch acceleration x5''"),
    ("wave_fx", "force", "N", "HydroFxi", "wave force, surge (Eqs. 37-39)"),
    ("wave_fz", "force", "N", "HydroFzi", "wave force, heave"),
    ("wave_my", "moment", "N m", "HydroMyi", "wave moment about G, pitch"),
    ("wind_fx", "force", "N", "WindFxi", "wind force, surge (Eq. 43)"),
    ("wind_fz", "force", "N", "WindFzi", "wind force, heave"),
    ("wind_my", "moment", "N m", "WindMyi", "wind moment about G, pitch"),
    ("wave_fy", "force", "N", "HydroFyi", "wave force out of plane, sway (dropped by the 3-DOF model)"),
    ("wave_mx", "moment", "N m", "HydroMxi", "wave moment out of plane, roll (dropped)"),
    ("wave_mz", "moment", "N m", "HydroMzi", "wave moment out of plane, yaw (dropped)"),
)
N_LEGS = 4
# The free surface, from the sea hooks (the driver's).
SEA_SLOTS = (
    ("eta_column", "length", "m", "ColWaveElev", "free surface where the column axis crosses z = 0 (sets the wetted length)"),
    ("eta_ref", "length", "m", "Wave1Elev", "free surface at the fixed reference point x = 0", "wave elevation at x = 0"),
)
# The hull's potential-flow loads (MODEL.md section 7.2), from the driver: the first-order wave
# excitation (ramped with the waves) and the radiation memory's force -Cr z; 0 without potential flow.
HYDRO_SLOTS = (
    ("excitation_fx", "force", "N", "B1WvsFxi", "potential flow: first-order wave excitation, surge", "potential-flow loads"),
    ("excitation_fz", "force", "N", "B1WvsFzi", "potential flow: first-order wave excitation, heave"),
    ("excitation_my", "moment", "N m", "B1WvsMyi", "potential flow: first-order wave excitation, pitch (about G)"),
    ("radiation_fx", "force", "N", "B1RdtFxi", "potential flow: radiation memory force, surge (beside -A_inf q'')"),
    ("radiation_fz", "force", "N", "B1RdtFzi", "potential flow: radiation memory force, heave"),
    ("radiation_my", "moment", "N m", "B1RdtMyi", "potential flow: radiation memory moment, pitch (about G)"),
)
# Algebraic functions of the state and the turbulence: one generated piece ("outputs") computes them
# all, each from derivation.model.output_channels by its slot name. A new such channel is a line
# here and its expression there.
OUTPUT_SLOTS = tuple((f"tension_leg{k + 1}", "force", "N", "FairTen{tether}",
                      f"top tension of each tether of leg {k + 1} (exact geometry)", "tension per tether")
                     for k in range(N_LEGS)) + (
    ("wind_hub", "velocity", "m/s", "HorWndVx", "wind speed at the hub: the mean V_hub plus the turbulence u'(t)"),
)
# An output row's channels, in order.
CHANNEL_SLOTS = ACC_SLOTS + SEA_SLOTS + HYDRO_SLOTS + OUTPUT_SLOTS
# A run's info vector: what the driver reports besides the output rows.
INFO_SLOTS = (
    ("status", "status code (STATUS)"),
    ("t", "time of a failure, s"),
    *((f"y{i}", f"state {i} at a failure (last finite)") for i in range(6)),
    ("n_rhs", "right-hand-side evaluations"),
    ("n_steps", "accepted and rejected steps"),
    ("n_rejected", "rejected steps"),
    ("n_written", "output rows written"),
    ("n_events", "slack events found (all of them, also past the events buffer's capacity)"),
    ("n_offgrid", "wet-point evaluations outside the kinematics grid, summed directly instead"),
)
# A slack event: a leg's slack margin (derivation/model.py: slack_margins) changes sign.
EVENT_FIELDS = (
    ("t", "time of the sign change, s (located to run.event_tol)"),
    ("leg", "the leg, 1-4"),
    ("kind", "+1: goes slack (layer C) or starts to push (model B); -1: taut again"),
)
# Limits the driver is built with, and what the runtime must respect: (name, value, meaning).
LIMITS = (
    ("MAX_BOXES", 8, "wet-point boxes a kinematics grid may have"),
    ("BOX_FIELDS", 4, "fields per node of a wet-point box: the width of the driver's vector gather"),
    ("RUNAWAY_PITCH", 1.0, "rad: a run whose |pitch| passes this stops with status runaway (the geometry fails at 90 deg)"),
    ("MAX_RAD", 48, "radiation states a run may have (potential flow: tlpgen/hydro/radiation.py)"),
    ("MAX_SENS", 16, "design directions a run's forward sensitivities may follow (tlpgen/time_gradients.py)"),
)
LIMIT = {n: v for n, v, _ in LIMITS}

# (name, message). The code is the position; 0 is success.
STATUS = (
    ("ok", "ok"),
    ("nonfinite", "non-finite state"),
    ("step_collapse", "step size collapsed"),
    ("max_steps", "too many steps"),
    ("runaway", f"pitch beyond {LIMIT['RUNAWAY_PITCH']:g} rad (runaway)"),
    ("nomem", "no memory for the sea's components"),
    ("bad_grid", "the kinematics grid is malformed (tlpgen/kinematics.py builds it)"),
    ("bad_run", "the run's settings are malformed (a negative count, no output row, no handle)"),
    ("interrupted", "interrupted (the run's stop flag was set)"),
)
METHODS = ("dopri5", "rk4")

# C structs of the run interface: (field, C type, size, meaning). A pointer's size is an expression
# (Python syntax: + - * //, "a if c else b", comparisons) over the struct's own fields, the
# constants (NP, NWAVE, NCHAN, NINFO, NEVENT, NWET and the LIMITS) and, in tlp_out, the run's
# fields (run.n_out): tlpgen checks every array against it before a call (a NULL pointer is
# allowed where the size is 0); scalars have none.
# A box of the precomputed wave kinematics (tlpgen/kinematics.py): tensor-product B-spline
# coefficients of order x_order in x, cubic in a mapped stretched depth s, quintic in time (periodic
# over the record). A wet-point box has BOX_FIELDS fields and the free surface on its x nodes (its
# points' elevations, for the stretching, share their x weights with their kinematics); the
# surface box (the probe at the column, the reference point) one field and no depth.
KIN_BOX = (
    ("nx", "long", None, "x nodes (>= 4): x0 + i dx, i = 0 .. nx - 1"),
    ("ns", "long", None, "depth nodes (>= 4), or 1: the surface box, without depth"),
    ("nf", "long", None, "fields per node: BOX_FIELDS (a wet-point box) or 1 (the surface box)"),
    ("x_order", "long", None, "B-spline degree in x: 3 or 5 (x_order + 1 coefficients per point)"),
    ("n_t", "long", None, "time samples of the record (the run's kin_n_t)"),
    ("x0", "double", None, "first x node, m"),
    ("dx", "double", None, "x node spacing, m"),
    ("z_top", "double", None, "stretched depth z' of the first depth node (s = 0), m"),
    ("depth", "double", None, "z' span of the depth nodes, m: z' = z_top - depth (grade s + (1 - grade) s^2), s in [0, 1]"),
    ("grade", "double", None, "depth nodes' grading, (0, 1]: 1 uniform; the spacing at s = 0 is grade times the mean"),
    ("slot", "const long *", "nf", "nf: the kinematics field (TLP_KIN_*) each field of a node adds to, -1 none"),
    ("coef", "const float *", "(n_t + 5) * (nx + x_order - 1) * (1 if ns == 1 else ns + 2) * nf",
     "(n_t + 5) x (nx + x_order - 1) x (ns + 2, or 1) x nf coefficients, time slowest (row m + 2: time coefficient m, periodic)"),
    ("eta_coef", "const float *", "0 if ns == 1 else (n_t + 5) * (nx + x_order - 1)",
     "a wet-point box's free surface on its x nodes, (n_t + 5) x (nx + x_order - 1) (NULL in the surface box)"),
)
RUN_CONFIG = (
    ("p", "const double *", "NP", "parameters, TLP_NP"),
    ("n_comp", "long", None, "wave components"),
    ("comps", "const double *", "n_comp * NWAVE", "n_comp x TLP_NWAVE: amplitude m, omega rad/s, k 1/m, phase rad"),
    ("n_wind", "long", None, "turbulence samples (0: none)"),
    ("wind_dt", "double", None, "s between turbulence samples"),
    ("wind", "const double *", "n_wind", "u'(t) m/s at t = i wind_dt"),
    ("y0", "const double *", "6 + n_rad if n_out else 0",
     "initial state, 6 + n_rad: the body's 6, then the radiation states (a run; a handle for right-hand sides needs none)"),
    ("n_out", "long", None, "output rows"),
    ("dt_out", "double", None, "output step, s"),
    ("method", "int", None, "TLP_METHOD_*"),
    ("channels", "int", None, "1: every channel of every row; 0: the states only"),
    ("rtol", "double", None, "relative tolerance (dopri5)"),
    ("atol", "const double *", "6 + n_rad if n_out else 0", "absolute tolerance per state, 6 + n_rad (dopri5)"),
    ("h_max", "double", None, "largest step, s (dopri5)"),
    ("n_sub", "long", None, "RK4 steps per output step"),
    ("max_steps", "long", None, "step budget"),
    ("event_tol", "double", None, "slack events are located to this time, s"),
    ("kin_n_t", "long", None, "kinematics grid: time samples per record (0: the direct sum over the components)"),
    ("kin_dt", "double", None, "kinematics grid: s between time samples (the record n_t kin_dt repeats)"),
    ("eta_box", "const tlp_box *", "1 if kin_n_t else 0", "the free surface eta(x, t) (the surface box)"),
    ("n_boxes", "long", None, "wet-point boxes (at most MAX_BOXES)"),
    ("boxes", "const tlp_box *", "n_boxes", "n_boxes wet-point boxes (kinematics at stretched depths)"),
    ("point_box", "const long *", "NWET if kin_n_t else 0",
     "TLP_NWET: the box of each wet point (an index into boxes; non-decreasing, so each box's points are consecutive)"),
    ("hydro", "int", None, "1: the hull's potential-flow loads (the pf parameter's model); 0: none"),
    ("exc", "const double *", "n_comp * 6 if hydro else 0",
     "n_comp x 6: each component's excitation X per m of amplitude, (Re, Im) of surge, heave, pitch (N/m, N m/m; "
     "the force is Re(A X e^(i (phase - omega t))) at the reference point x = 0)"),
    ("exc_n_t", "long", None, "excitation history: samples per record (0: summed over the components)"),
    ("exc_dt", "double", None, "excitation history: s between samples (the record exc_n_t exc_dt repeats)"),
    ("exc_coef", "const double *", "(exc_n_t + 5) * 3 if exc_n_t else 0",
     "(exc_n_t + 5) x 3 quintic B-spline coefficients of the excitation in time (row m + 2: sample m, periodic)"),
    ("n_rad", "long", None, "radiation states (0 .. MAX_RAD)"),
    ("rad_a", "const double *", "n_rad * n_rad", "n_rad x n_rad: z' = rad_a z + rad_b q'"),
    ("rad_b", "const double *", "n_rad * 3", "n_rad x 3"),
    ("rad_c", "const double *", "3 * n_rad", "3 x n_rad: the radiation memory's load -rad_c z (N, N, N m)"),
    ("n_sens", "long", None, "design directions whose forward sensitivities dy/dp are integrated with the state "
     "(0 .. MAX_SENS; > 0 needs no potential flow)"),
    ("sens_p", "const double *", "n_sens * NP", "n_sens x TLP_NP: each direction's dp (the sea's parameters unmoved)"),
    ("sens_dcomp", "const double *", "n_comp * 2 if n_sens else 0",
     "n_comp x 2: each component's MacCamy-Fuchs factor along the column diameter, d (c_re, c_im) / dD (1/m; 0 without mcf)"),
    ("sens_y0", "const double *", "n_sens * 6 if n_out else 0", "n_sens x 6: each direction's d y0"),
    ("sens_atol", "const double *", "6 if n_sens * n_out > 0 else 0",
     "absolute tolerance per state of the sensitivities, 6 (dopri5; their relative one is rtol)"),
)
RUN_OUTPUT = (
    ("y", "double *", "run.n_out * 6", "n_out x 6 states"),
    ("chan", "double *", "run.n_out * NCHAN if run.channels else 0", "n_out x TLP_NCHAN channels (run.channels = 1)"),
    ("info", "double *", "NINFO", "TLP_NINFO"),
    ("sens", "double *", "run.n_out * run.n_sens * 6", "n_out x n_sens x 6: the sensitivities dy/dp at the rows"),
    ("events", "double *", "n_event_cap * NEVENT", "n_event_cap x TLP_NEVENT: the slack events, in time order"),
    ("n_event_cap", "long", None, "room for events"),
    ("stop", "const volatile int *", "0", "read at every step: nonzero stops the run there (status interrupted); NULL: never"),
    ("progress", "volatile double *", "0", "written at every accepted step: the time the run has reached, s; NULL: not written"),
)
STRUCTS = {"tlp_box": KIN_BOX, "tlp_run": RUN_CONFIG, "tlp_out": RUN_OUTPUT}

# The driver's exported functions (tlpgen/csrc/driver.c): (name, C return type, arguments
# (name, C type, size, meaning), meaning). Sizes as in the structs, over the scalar arguments.
# "void *" is a handle of tlp_open: the run's sea and tables set up once, reused by every call.
FUNCTIONS = (
    ("tlp_open", "int", (("run", "const tlp_run *", None, "the run (its arrays must outlive the handle)"),
                         ("handle", "void **", None, "receives the handle, NULL on failure")),
     "a persistent handle on a run for single right-hand sides (freed by tlp_close); returns the status"),
    ("tlp_close", "void", (("handle", "void *", None, "a handle of tlp_open, or NULL"),), "frees a handle"),
    ("tlp_rhs", "int", (("handle", "void *", None, "a handle of tlp_open"), ("t", "double", None, "time, s"),
                        ("n_state", "long", None, "the state's length, 6 + the run's n_rad (checked)"),
                        ("y", "const double *", "n_state", "the state"),
                        ("f", "double *", "n_state", "f(t, y) = (q', q'', z')"),
                        ("row", "double *", "NCHAN", "the channel row at (t, y)")),
     "one right-hand side and its channel row; returns the status"),
    ("tlp_rhs_many", "int", (("handle", "void *", None, "a handle of tlp_open"), ("n", "long", None, "evaluations"),
                             ("n_state", "long", None, "the state's length, 6 + the run's n_rad (checked)"),
                             ("t", "const double *", "n", "times, s"), ("y", "const double *", "n * n_state", "states"),
                             ("f", "double *", "n * n_state", "f(t_i, y_i)")),
     "n right-hand sides (finite differences, benchmarks); returns the status"),
    ("tlp_simulate", "int", (("run", "const tlp_run *", None, "the run"), ("out", "tlp_out *", None, "its outputs")),
     "a whole run (tlp_out's arrays receive it); returns the status"),
    ("tlp_tensions", "void", (("p", "const double *", "NP", "parameters, TLP_NP"), ("n", "long", None, "rows"),
                              ("y", "const double *", "n * 6", "states"),
                              ("tension", "double *", "n * NLEGS", "each leg's top tension, N"),
                              ("n_dir", "long", None, "directions (0: the tensions alone)"),
                              ("s", "const double *", "n * n_dir * 6", "the states' sensitivities along them"),
                              ("dp", "const double *", "n_dir * NP", "the directions' parameter tangents"),
                              ("d_tension", "double *", "n * NLEGS * n_dir", "the tensions' tangents T_q s + T_p dp, N")),
     "the legs' tensions at n states and their tangents along n_dir directions (statistics of runs)"),
)


def names(slots):
    """The names of a slot table, in order."""
    return [s[0] for s in slots]


def macro(prefix, name):
    """The C macro of a slot, e.g. TLP_CH_WAVE_FX."""
    return f"{prefix}_{name.upper()}"


def _slot(row):
    """A slot table's row as the manifest records it (the plot panel and the table flag optional)."""
    name, kind, unit, file_name, meaning, panel, table = (tuple(row) + (None, False))[:7]
    return dict(name=name, kind=kind, unit=unit, file_name=file_name, meaning=meaning, panel=panel, table=table)


def manifest_entry():
    """The contract as the manifest records it (tlpgen/contract.py reads it)."""
    slot = lambda rows: [_slot(r) for r in rows]
    arg = lambda rows: [dict(name=n, type=t, size=z, meaning=d) for n, t, z, d in rows]
    return {
        "state_slots": slot(STATE_SLOTS), "acc_slots": slot(ACC_SLOTS), "channel_slots": slot(CHANNEL_SLOTS),
        "output_slots": [r[0] for r in OUTPUT_SLOTS],
        "info_slots": [dict(name=n, meaning=d) for n, d in INFO_SLOTS],
        "status": [dict(code=i, name=n, message=m) for i, (n, m) in enumerate(STATUS)],
        "methods": {n: i for i, n in enumerate(METHODS)}, "n_legs": N_LEGS,
        "event_fields": [dict(name=n, meaning=d) for n, d in EVENT_FIELDS],
        "limits": [dict(name=n, value=v, meaning=d) for n, v, d in LIMITS],
        # lists: the manifest's keys are sorted, the layout function's order is this one
        "structs": [dict(name=s, fields=arg(fields)) for s, fields in STRUCTS.items()],
        "functions": [dict(name=n, returns=r, args=arg(args), meaning=d) for n, r, args, d in FUNCTIONS],
    }


def _c_decl(c_type, name):
    return f"{c_type}{'' if c_type.endswith('*') else ' '}{name}"


def header_lines():
    """#defines of the slots, statuses, methods and limits, the struct typedefs and the driver's
    prototypes, for tlp_model.h."""
    out = [f"#define TLP_NACC {len(ACC_SLOTS)}     /* accelerations and loads: TLP_ACC_* */",
           f"#define TLP_NCHAN {len(CHANNEL_SLOTS)}    /* channels of an output row: TLP_CH_* */",
           f"#define TLP_NINFO {len(INFO_SLOTS)}    /* a run's info vector: TLP_INFO_* */",
           f"#define TLP_NLEGS {N_LEGS}",
           f"#define TLP_NEVENT {len(EVENT_FIELDS)}   /* fields of a slack event: TLP_EV_* */",
           "#define TLP_CH_ACC 0    /* the channels start with the accelerations block (TLP_NACC) */",
           f"#define TLP_CH_OUTPUTS {len(ACC_SLOTS) + len(SEA_SLOTS) + len(HYDRO_SLOTS)}   /* the outputs piece's block (TLP_NOUTPUTS) */",
           f"#define TLP_CH_HYDRO {len(ACC_SLOTS) + len(SEA_SLOTS)}   /* the potential-flow loads' block (6) */",
           f"#define TLP_NOUTPUTS {len(OUTPUT_SLOTS)}"]
    for prefix, rows in (("TLP_ACC", ACC_SLOTS), ("TLP_CH", CHANNEL_SLOTS), ("TLP_INFO", INFO_SLOTS),
                         ("TLP_EV", EVENT_FIELDS)):
        out += [f"#define {macro(prefix, r[0])} {i}   /* {r[4] if len(r) > 2 else r[1]} */" for i, r in enumerate(rows)]
    out += [f"#define {macro('TLP_STATUS', n)} {i}   /* {m} */" for i, (n, m) in enumerate(STATUS)]
    out += [f"#define {macro('TLP_METHOD', n)} {i}" for i, n in enumerate(METHODS)]
    out += [f"#define {macro('TLP', n)} {v!r}   /* {d} */" for n, v, d in LIMITS]
    for struct, fields in STRUCTS.items():
        out += ["", "typedef struct {"]
        out += [f"    {_c_decl(t, n)};   /* {d}{f' [size {z}]' if z else ''} */" for n, t, z, d in fields]
        out += [f"}} {struct};"]
    out += ["", "/* The driver's exported functions (tlpgen/csrc/driver.c). */"]
    for name, ret, args, doc in FUNCTIONS:
        out.append(f"/* {name}: {doc} */")
        out.append(f"{ret} {name}({', '.join(_c_decl(t, n) for n, t, _, _ in args)});")
    return out


def layout_source():
    """C of ``long tlp_model_struct_layout(long *out)``: sizeof and offsetof of every struct field in
    manifest order, so the runtime can check its ctypes mirror against the compiled library."""
    lines = [f"long {PREFIX}_struct_layout(long *out)", "{", "    long k = 0;"]
    for struct, fields in STRUCTS.items():
        lines.append(f"    out[k++] = (long)sizeof({struct});")
        lines += [f"    out[k++] = (long)offsetof({struct}, {n});" for n, *_ in fields]
    return "\n".join(lines + ["    return k;", "}"])
