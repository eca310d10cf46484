"""The C boundary refuses what it cannot fill: every output array of every entry point must be
exactly of the C type, C-contiguous and long enough for the count that bounds it, or the call is
refused with one message naming it, before anything is written (derivation/contract.py gives
each pointer its size)."""
import ctypes

import numpy as np
import pytest

import tlpgen
from tlpgen.compiled import CompiledModel, Handle
from tlpgen.contract import Contract, ContractError, contract, manifest

MODEL = CompiledModel(tlpgen.Platform.preset("model1"), tlpgen.load_case(2))
SENTINEL = 123.25


def _bad_outputs(shape):
    """(what, array) of the three kinds of bad output array: the wrong dtype, not contiguous, too short."""
    n = int(np.prod(shape))
    return [("wrong dtype", np.full(shape, SENTINEL, np.float32)),
            ("not contiguous", np.full((n, 2), SENTINEL)[:, 0].reshape(shape) if len(shape) == 1
             else np.full(shape + (2,), SENTINEL)[..., 0]),
            ("too short", np.full(max(n - 1, 0), SENTINEL))]


def _simulate_arrays(n=11):
    c = contract()
    run = MODEL.run_config(y0=np.zeros(6), n_out=n, dt_out=0.1, method=0, channels=1, rtol=1e-6,
                           atol=np.full(6, 1e-8), h_max=0.5, n_sub=1, max_steps=100000)
    good = dict(y=np.full((n, 6), SENTINEL), chan=np.full((n, len(c.channels)), SENTINEL),
                info=np.full(len(c.info), SENTINEL), events=np.full((10, len(c.events)), SENTINEL), n_event_cap=10)
    return run, good


@pytest.mark.parametrize("field", ["y", "chan", "info", "events"])
def test_tlp_simulate_refuses_each_bad_output_array(field):
    c = contract()
    run, good = _simulate_arrays()
    for what, bad in _bad_outputs(good[field].shape):
        with pytest.raises(ContractError, match=rf"tlp_out\.{field}: (an output array must be|holds)") as err:
            c.struct("tlp_out", {"run": run}, fill=True, **{**good, field: bad})
        assert "\n" not in str(err.value), what
        assert np.all(np.asarray(bad) == SENTINEL), f"{what}: the refused array was written"
    out = c.struct("tlp_out", {"run": run}, fill=True, **good)          # the good arrays pass, and are filled
    assert MODEL.lib.driver["tlp_simulate"](run, out) == 0
    assert np.all(np.isfinite(good["y"])) and not np.any(good["y"] == SENTINEL)


def test_chan_may_be_absent_only_without_channels():
    c = contract()
    run, good = _simulate_arrays()
    with pytest.raises(ContractError, match="tlp_out.chan: must not be NULL"):
        c.struct("tlp_out", {"run": run}, fill=True, **{**good, "chan": None})
    run.channels = 0
    assert c.struct("tlp_out", {"run": run}, fill=True, **{**good, "chan": None}).chan is None


def test_tlp_rhs_refuses_each_bad_output_array():
    h = MODEL.handle()
    fn = MODEL.lib.driver["tlp_rhs"]
    y, f, row = np.zeros(6), np.full(6, SENTINEL), np.full(len(contract().channels), SENTINEL)
    for name, good in (("f", f), ("row", row)):
        for what, bad in _bad_outputs(good.shape):
            args = {"f": f, "row": row, name: bad}
            with pytest.raises(ContractError, match=rf"tlp_rhs: argument {name}"):
                fn(h._ptr, 1.0, 6, y, args["f"], args["row"])
            assert np.all(np.asarray(bad) == SENTINEL), f"{name}, {what}: the refused array was written"
    assert np.all(f == SENTINEL) and np.all(row == SENTINEL)
    with pytest.raises(ContractError, match="argument y: holds 5 values, needs 6"):
        fn(h._ptr, 1.0, 6, np.zeros(5), f, row)
    assert fn(h._ptr, 1.0, 7, np.zeros(7), np.zeros(7), row) == contract().status_codes["bad_run"]   # not its length
    assert fn(h._ptr, 1.0, 6, y, f, row) == 0 and not np.any(f == SENTINEL)


def test_tlp_rhs_many_refuses_each_bad_output_array():
    h = MODEL.handle()
    fn = MODEL.lib.driver["tlp_rhs_many"]
    t, y = np.linspace(0, 1, 4), np.zeros((4, 6))
    for what, bad in _bad_outputs((4, 6)):
        with pytest.raises(ContractError, match="tlp_rhs_many: argument f"):
            fn(h._ptr, 4, 6, t, y, bad)
        assert np.all(np.asarray(bad) == SENTINEL), what
    with pytest.raises(ContractError, match="argument t: holds 3 values, needs 4"):
        fn(h._ptr, 4, 6, t[:3], y, np.empty((4, 6)))
    with pytest.raises(ContractError, match="negative|holds"):
        fn(h._ptr, -1, 6, t, y, np.empty((4, 6)))


def test_tlp_tensions_refuses_each_bad_output_array():
    fn, n_legs = MODEL.lib.driver["tlp_tensions"], contract().n_legs
    y, s, dp = np.zeros((3, 6)), np.zeros((3, 2, 6)), np.zeros((2, len(MODEL.p)))
    for what, bad in _bad_outputs((3, n_legs)):
        with pytest.raises(ContractError, match="tlp_tensions: argument tension"):
            fn(MODEL.p, 3, y, bad, 2, s, dp, np.empty((3, n_legs, 2)))
        assert np.all(np.asarray(bad) == SENTINEL), what
    for what, bad in _bad_outputs((3, n_legs, 2)):
        with pytest.raises(ContractError, match="tlp_tensions: argument d_tension"):
            fn(MODEL.p, 3, y, np.empty((3, n_legs)), 2, s, dp, bad)
        assert np.all(np.asarray(bad) == SENTINEL), what
    with pytest.raises(ContractError, match="argument s: holds 30 values, needs 36"):
        fn(MODEL.p, 3, y, np.empty((3, n_legs)), 2, s[:, :, :5], dp, np.empty((3, n_legs, 2)))
    with pytest.raises(ContractError, match="negative"):
        fn(MODEL.p, 3, y, np.empty((3, n_legs)), -1, s, dp, np.empty((3, n_legs, 2)))


def test_a_struct_of_another_contract_instance_is_refused_with_its_name():
    other = Contract(manifest()["contract"], contract().constants)     # what a race used to make
    run = other.struct("tlp_run", **_run_values())
    with pytest.raises(ContractError, match="argument run must be a tlp_run struct of this process's contract"):
        MODEL.lib.driver["tlp_open"](run, ctypes.c_void_p())


@pytest.mark.parametrize("field, value, words", [
    ("p", np.zeros(5), "tlp_run.p: holds 5 values, needs"),
    ("comps", np.zeros(3), "tlp_run.comps: holds 3 values, needs 6"),
    ("wind", None, "tlp_run.wind: must not be NULL"),
    ("y0", np.zeros(2), "tlp_run.y0: holds 2 values, needs 6"),
    ("atol", "tight", "tlp_run.atol: must be an array of double"),
])
def test_run_struct_inputs_are_checked_against_their_sizes(field, value, words):
    with pytest.raises(ContractError, match=words):
        contract().struct("tlp_run", **{**_run_values(), field: value})


def _run_values():
    run = MODEL.run_config()
    values = {f: getattr(run, f) for f, t, _ in contract().struct_fields["tlp_run"] if "*" not in t}
    return {**values, "p": MODEL.p, "comps": np.zeros(6), "wind": np.zeros(1), "y0": np.zeros(6), "atol": np.ones(6),
            "eta_box": None, "boxes": None, "point_box": None, "n_comp": 1, "n_wind": 1, "n_out": 1, "exc": None,
            "exc_coef": None, "rad_a": None, "rad_b": None, "rad_c": None, "sens_p": None, "sens_dcomp": None,
            "sens_y0": None, "sens_atol": None}


def test_a_negative_count_is_refused_before_the_call():
    with pytest.raises(ContractError, match="negative"):
        contract().struct("tlp_run", **{**_run_values(), "n_comp": -2})


def test_box_coefficients_are_checked_against_the_record():
    c = contract()
    n_t, nx, ns, nf = 8, 5, 4, c.limits["BOX_FIELDS"]
    slot = np.zeros(nf, dtype=np.dtype(ctypes.c_long))
    need = (n_t + 5) * (nx + 5 - 1) * (ns + 2) * nf
    box = dict(nx=nx, ns=ns, nf=nf, x_order=5, n_t=n_t, x0=0.0, dx=1.0, z_top=0.0, depth=10.0, grade=1.0, slot=slot,
               coef=np.zeros(need, np.float32), eta_coef=np.zeros((n_t + 5) * (nx + 4), np.float32))
    c.struct("tlp_box", **box)
    with pytest.raises(ContractError, match=f"tlp_box.coef: holds {need - 1} values, needs {need}"):
        c.struct("tlp_box", **{**box, "coef": np.zeros(need - 1, np.float32)})
    with pytest.raises(ContractError, match="tlp_box.slot: holds 3 values"):
        c.struct("tlp_box", **{**box, "slot": slot[:3]})


def test_handle_rhs_refuses_a_state_of_the_wrong_shape():
    with pytest.raises(ValueError, match="state y must be 6 numbers"):
        MODEL.rhs(0.0, np.zeros(5))


def test_a_handle_gives_what_a_fresh_one_gives():
    """The persistent handle keeps the sea's constants between calls: the same numbers as a
    handle opened for the one call."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        y, t = rng.normal(size=6) * [1, 0.1, 0.01, 0.5, 0.05, 0.005], rng.uniform(0, 100)
        again = Handle(MODEL.lib, MODEL.run_config()).rhs(t, y)
        kept = MODEL.rhs(t, y)
        assert np.array_equal(kept[0], again[0]) and np.array_equal(kept[1], again[1])
