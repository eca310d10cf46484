"""`tlpgen optimize` (tlpgen.optimizer): the example converges to one design from different
starts, the optimum satisfies its active constraints and the first-order conditions, the
gradients it uses match central differences, its time-domain check runs, and every bad file is
one line with exit 2."""
import json
import os
import re
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import yaml

from tlpgen import InputError
from tlpgen.cli import main
from tlpgen.optimizer import check_gradients, load, optimize, parse
from tlpgen.optimizer.solve import evaluate
from tlpgen.params import Platform

EXAMPLE = Path(str(files("tlpgen.examples") / "optimize_model1.yaml"))


def _example():
    from tlpgen.yamlio import load_file
    return load_file(EXAMPLE, "optimisation file")       # YAML 1.2's numbers (0.75e9), as tlpgen reads them


def test_the_example_converges_to_one_design_from_three_starts():
    """The example (its tendons' mean - 3 sigma anchor tension in the design sea at least 1 MN):
    from three starts one design, where that constraint is active on the slackest leg and the
    tendon EA at its upper bound, and the first-order conditions hold there."""
    spec = load(EXAMPLE)
    runs = [optimize(spec, start=s, progress=None) for s in (None, [23.0, 3.5e9], [16.0, 0.9e9])]
    assert all(r["converged"] for r in runs)
    x = np.array([r["x"] for r in runs])
    assert np.max(np.abs(x - x[0]) / x[0]) < 1e-6
    best = runs[0]["at_optimum"]
    low = [m for name, m in zip(best["names"], best["margins"]) if name.startswith("tension_low_min")]
    assert min(low) == pytest.approx(0.0, abs=1e-6 * spec["constraints"]["tension_low_min"])
    upper = np.isclose(x[0], np.array(spec["bounds"])[:, 1], rtol=1e-9)
    assert list(upper) == [False, True]                          # EA at its bound, the diameter inside
    # first-order conditions: the objective's gradient is a non-negative combination of the active
    # constraints' and of the active bounds' (x <= upper: -e_j), per unit relative change of each variable
    active = np.abs(best["margins"] / best["scales"]) < 1e-6
    A = np.vstack([best["d_margins"][active], -np.eye(len(x[0]))[upper]]).T * x[0][:, None]
    lam, *_ = np.linalg.lstsq(A, best["d_objective"] * x[0], rcond=None)
    assert np.all(lam >= -1e-9 * np.abs(lam).max())
    assert np.linalg.norm(A @ lam - best["d_objective"] * x[0]) < 1e-6 * np.linalg.norm(best["d_objective"] * x[0])


def test_the_optimisers_gradients_match_central_differences():
    """The objective's and the margins' gradients (at rest and in the sea) at the start."""
    spec = load(EXAMPLE)
    x = np.array(spec["start"])
    e = evaluate(spec, x)
    for j in range(len(x)):
        h = 1e-4 * x[j]
        hi, lo = (evaluate(spec, x + s * h * np.eye(len(x))[j]) for s in (1, -1))
        assert e["d_objective"][j] == pytest.approx((hi["objective"] - lo["objective"]) / (2 * h), rel=1e-6)
        fd = (hi["margins"] - lo["margins"]) / (2 * h)
        # a derivative that is 0 (model 1's tension along EA: the balance sets it) against the
        # differences' rounding: 1e-9 of the limit per unit relative change is zero
        assert np.all(np.abs(e["d_margins"][:, j] - fd) <= 1e-5 * np.abs(fd) + 1e-9 * e["scales"] / abs(x[j]))


def test_resume_refuses_log_lines_and_files_tlpgen_did_not_write(tmp_path):
    """--resume's log (tlpgen.optimizer.log.read): a line whose numbers are strings, booleans or
    infinite, with a key of its own, or nested too deep for the JSON reader is refused naming it;
    a folder in the log's place is not a log; a link in its place is replaced, not written through; a new log refuses a folder or a FIFO there."""
    from tlpgen.optimizer.log import LOG, Log, read
    spec = load(EXAMPLE)
    good = dict(iteration=0, objective=1.0, worst_margin=0.5, x=[float(v) for v in spec["start"]])
    Log(tmp_path, spec, [good])
    assert read(tmp_path, spec) == [good]
    head = (tmp_path / LOG).read_text().splitlines()[0]
    later = json.dumps({**good, "iteration": 1})
    for line in [json.dumps({**good, "worst_margin": float("inf")}), json.dumps({**good, "objective": True}),
                 json.dumps({**good, "x": [str(v) for v in good["x"]]}), json.dumps({**good, "iteration": False}),
                 json.dumps({**good, "note": 1}), "[" * 100000 + "]" * 100000, json.dumps([good])]:
        (tmp_path / LOG).write_text("\n".join([head, line, later]) + "\n")
        with pytest.raises(InputError, match="line 2 is not an iteration tlpgen wrote"):
            read(tmp_path, spec)
    (tmp_path / "folder" / LOG).mkdir(parents=True)
    with pytest.raises(InputError, match="is not a file tlpgen wrote"):
        read(tmp_path / "folder", spec)
    (tmp_path / "precious.txt").write_text("kept")
    (tmp_path / "linked").mkdir()
    (tmp_path / "linked" / LOG).symlink_to(tmp_path / "precious.txt")
    with pytest.raises(InputError, match="is not a file tlpgen wrote"):
        read(tmp_path / "linked", spec)
    Log(tmp_path / "linked", spec, [good])
    assert (tmp_path / "precious.txt").read_text() == "kept" and read(tmp_path / "linked", spec) == [good]
    (tmp_path / "piped").mkdir()
    os.mkfifo(tmp_path / "piped" / LOG)
    for folder in (tmp_path / "folder", tmp_path / "piped"):          # refused, not written (a FIFO would block)
        with pytest.raises(InputError, match="where this file goes; tlpgen does not write over it"):
            Log(folder, spec)


def test_an_interrupted_optimisation_resumes_from_its_log(tmp_path, capsys):
    """Each iteration is logged as it ends; --resume goes on from the last one logged (the history
    kept, numbered on) to the design a run from the start reaches; a log cut short in its last
    line loses that line; no log, or another optimisation's, is one line and exit 2."""
    from tlpgen.optimizer.log import LOG, Log
    spec = load(EXAMPLE)
    fresh = optimize(spec, progress=None)
    assert fresh["resumed_at"] is None

    def stop_at_2(line):
        if "iteration   2" in line:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        optimize(spec, progress=stop_at_2, log=Log(tmp_path, spec))
    logged = [json.loads(line) for line in (tmp_path / LOG).read_text().splitlines()[1:]]
    assert [r["iteration"] for r in logged] == [0, 1, 2]
    with open(tmp_path / LOG, "a") as fh:
        fh.write('{"iteration": 3, "x": [19.')            # killed while writing
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path), "--no-check", "--resume"]) == 0
    assert "resumed from iteration 2" in capsys.readouterr().out
    report = json.loads((tmp_path / "optimize.json").read_text())
    assert report["history"][:3] == logged and report["history"][3]["iteration"] == 3 and report["resumed_at"] == 2
    assert report["start"]["values"] == dict(zip(spec["fields"], spec["start"]))       # the log's first, the file's
    x = np.array(list(report["optimum"]["values"].values()))
    assert np.max(np.abs(x - fresh["x"]) / fresh["x"]) < 1e-6
    data = {**_example(), "variables": {"diameter": [16.0, 23.0], "tether_ea": [0.75e9, 4.0e9]}}
    (tmp_path / "other.yaml").write_text(yaml.safe_dump({**data, "check": str(EXAMPLE.parent / data["check"])}))
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    lines = (tmp_path / LOG).read_text().splitlines()
    (damaged / LOG).write_text("\n".join([lines[0], lines[1], '{"x": [20.0, 2e9]}', *lines[3:]]) + "\n")
    for folder, path, message in ((tmp_path, tmp_path / "other.yaml", "the log of another optimisation"),
                                  (tmp_path / "none", EXAMPLE, "does not exist: no optimisation ran into"),
                                  (damaged, EXAMPLE, f"line 3 is not an iteration tlpgen wrote")):
        assert main(["optimize", str(path), "--out", str(folder), "--no-check", "--resume"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err


def test_a_finished_optimisation_logs_each_iterate_once_and_resumes_to_no_new_one(tmp_path, capsys):
    """SLSQP calls back twice at its last iterate: the log and the history hold it once; resuming
    the finished run adds no iteration; a log whose objective was edited is refused (its first
    and last designs are evaluated again on resuming)."""
    from tlpgen.optimizer.log import LOG
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path), "--no-check"]) == 0
    rows = [json.loads(line) for line in (tmp_path / LOG).read_text().splitlines()[1:]]
    assert all(a["x"] != b["x"] for a, b in zip(rows, rows[1:])), rows
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path), "--no-check", "--resume"]) == 0
    again = [json.loads(line) for line in (tmp_path / LOG).read_text().splitlines()[1:]]
    assert again == rows
    lines = (tmp_path / LOG).read_text().splitlines()
    last = {**json.loads(lines[-1]), "objective": -1e308}
    (tmp_path / LOG).write_text("\n".join(lines[:-1] + [json.dumps(last)]) + "\n")
    capsys.readouterr()
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path), "--no-check", "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "says objective -1e+308 where its design's is" in err[0], err


def test_optimize_cli_writes_its_report_and_runs_the_check(tmp_path, capsys):
    assert main(["optimize", str(EXAMPLE), "--out", str(tmp_path / "o")]) == 0
    text = capsys.readouterr().out
    assert "converged" in text and "Time-domain check" in text and "PASS" in text
    report = json.loads((tmp_path / "o" / "optimize.json").read_text())
    assert report["converged"] and report["check"]["passed"]
    assert (tmp_path / "o" / "check" / "DESIGN_CHECK.md").is_file()
    assert (tmp_path / "o" / "convergence.png").stat().st_size > 1000
    # the check ran the optimum: its design values are the report's
    rows = [json.loads(p.read_text()) for p in (tmp_path / "o" / "check" / "cases").glob("*.json")]
    assert rows and all(abs(r["row"]["design_diameter"] - report["optimum"]["values"]["diameter"]) < 1e-4 * 20
                        for r in rows)


def test_check_gradients_prints_one_line_per_path(tmp_path, capsys):
    """The example's three lines (at rest, frequency domain under 1e-6, the time domain's under
    1e-4: its run in a sea the start's tendons stay taut in, the design sea's height halved); and
    without a design sea the two of the sea say why they are not available."""
    assert main(["optimize", str(EXAMPLE), "--check-gradients"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("gradient check (at rest: equilibrium, tensions, natural periods): max relative error")
    assert float(lines[0].split("error ")[1].split()[0]) < 1e-6
    assert lines[1].startswith("gradient check (frequency domain")
    assert float(lines[1].split("error ")[1].split()[0]) < 1e-6
    assert lines[2].startswith("gradient check (time domain")
    assert float(lines[2].split("error ")[1].split()[0]) < 1e-4 and "slack events" in lines[2], lines[2]
    data = {k: v for k, v in _example().items() if k not in ("check", "sea")}
    data["constraints"] = {"tension_min": 7.0e6}
    (tmp_path / "rest.yaml").write_text(yaml.safe_dump(data))
    assert main(["optimize", str(tmp_path / "rest.yaml"), "--check-gradients"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert float(lines[0].split("error ")[1].split()[0]) < 1e-6
    assert "gradient check (frequency domain): not available (no design sea state" in lines[1]
    assert "gradient check (time domain): not available (no design sea state" in lines[2]


SEA = {"WaveMod": 2, "WaveHs": 6.6, "WaveTp": 9.5}


def test_a_log_does_not_resume_another_sea(tmp_path):
    """A log of the example resumes it (a cut-off the spectral answer reads is part of its sea) and
    refuses the same file with another sea."""
    from tlpgen.optimizer.log import Log, read
    spec = load(EXAMPLE)
    history = optimize(spec, progress=None)["history"]
    Log(tmp_path, spec, history[:2])
    assert len(read(tmp_path, load(EXAMPLE))) == 2
    data = {**_example(), "check": str(EXAMPLE.parent / "optimize_model1_check.yaml")}
    data["sea"] = {**data["sea"], "WvHiCOff": 1.5}
    (tmp_path / "sea.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="the log of another optimisation"):
        read(tmp_path, load(tmp_path / "sea.yaml"))


@pytest.mark.parametrize("change, message", [
    ({"sea": None, "constraints": {"tension_low_min": 1e5}}, "tension_low_min is of the sea: give the design sea state"),
    ({"sea": {"WaveMod": 1, "WaveHs": 6.6, "WaveTp": 9.5}}, "sea: regular wave .* has no spectrum"),
    ({"sea": {**SEA, "WaveDir": 30}}, "sea.WaveDir = 30 deg: the spectral answer is of waves along"),
    ({"sea": {**SEA, "WaveHs": -1}}, r"bad.yaml.sea: .*WaveHs.* = -1 m: must be > 0"),
    ({"sea": "jonswap"}, "sea: must be a mapping"),
    ({"objective": "pitch_sigma", "sea": None, "constraints": {"tension_min": 1e6}}, "pitch_sigma is of the sea"),
])
def test_bad_seas_of_an_optimisation_are_one_line(tmp_path, capsys, change, message):
    data = {**{k: v for k, v in _example().items() if k != "check"}, "sea": SEA}
    for k, v in change.items():
        if v is None:
            data.pop(k, None)
        else:
            data[k] = v
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["optimize", str(path), "--no-check"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]
    import re
    assert re.search(message, err[0]), err[0]


@pytest.mark.parametrize("change, message", [
    ({"unknown": 1}, "unknown key 'unknown'"),
    ({"variables": {"diameter": [24.0, 16.0]}}, r"variables.diameter: the upper bound 16 must be > the lower bound 24"),
    ({"variables": {"diameter": [16.0, 1e300]}}, r"variables.diameter\[1\] = 1e\+300 m: must be > 0 and <= 1000 m"),
    ({"variables": {"diameter": [-5.0, 24.0]}}, r"variables.diameter\[0\] = -5 m: must be > 0"),
    ({"variables": {"diameter": [14.0, 24.0]}}, "the corner diameter=14 of the bounds is no platform .*buoyancy"),
    ({"constraints": {"heave_period_min": 2.5, "heave_period_max": 1.5}}, "heave_period_min = 2.5 s must be < "),
    ({"variables": {"diameter": [14.0]}}, "must be \\[lower, upper\\]"),
    ({"variables": {"diameter": ["a", 20]}}, r"variables.diameter\[0\]"),
    ({"variables": {"turbine.hub_height": [80, 100]}}, "not a field a gradient is taken along"),
    ({"variables": {}}, "variables: must be a mapping"),
    ({"variables": {"pretension": [3e6, 7e6]}}, "pretension is null"),
    ({"start": {"diameter": 99.0}}, "start.diameter"),
    ({"start": {"draft": 40.0}}, "start: unknown key 'draft'"),
    ({"objective": "cost"}, "objective: unknown key 'cost'"),
    ({"objective": {"displacement": -1.0}}, "objective.displacement"),
    ({"objective": []}, "objective: must be one of"),
    ({"constraints": {"tension_min": -5}}, "constraints.tension_min"),
    ({"constraints": {"offset_max": 3}}, "constraints: unknown key 'offset_max'"),
    ({"hydro": "potential"}, "hydro = 'potential'"),
    ({"platform": "model9"}, "bad.yaml.platform: platform preset 'model9'"),
    ({"platform": ["model1"]}, r"bad.yaml.platform = \['model1'\]: must be a preset's name or a platform file"),
    ({"check": "missing.yaml"}, "check: .*missing.yaml is not a file"),
    ({"check": 3}, "check = 3"),
    ({"objective": {"displacement": 1e308}}, "objective.displacement = 1e\\+308: must be from 1e-06 to 1e\\+12"),
    ({"constraints": {"tension_min": 5e-324}}, "constraints.tension_min = 5e-324 N: must be from 1e-06 to 1e\\+12 N"),
    ({"constraints": {"pitch_period_max": 1e300}}, "constraints.pitch_period_max = 1e\\+300 s: must be from 1e-06"),
    ({"constraints": []}, "constraints: must be a mapping"),
    ({"start": 0}, "start: must be a mapping"),
    ({"variables": {"diametre": [16, 24]}}, "bad.yaml.variables: 'diametre' is not a field"),
])
def test_bad_optimisation_files_are_one_line_and_exit_2(tmp_path, capsys, change, message):
    data = {**_example(), **change}
    if "check" not in change:
        data["check"] = str(EXAMPLE.parent / "optimize_model1_check.yaml")
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["optimize", str(path), "--out", str(tmp_path / "o"), "--no-check"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]
    import re
    assert re.search(message, err[0]), err[0]


@pytest.mark.parametrize("change, message", [
    ({"design": {"list": [{"diameter": 20.0}]}}, "leave its design section out"),
    ({"platforms": ["model2"]}, r"platforms = \['model2'\]: the check sweep runs the optimisation's platform"),
    ({"run": {"dt": 0.1, "layer": "B"}}, "run.layer = B: the check judges layer C"),
    ({"run": {"dt": -1.0, "layer": "C"}}, "dt"),
])
def test_a_check_sweep_is_checked_before_the_optimisation_runs(tmp_path, change, message):
    from tlpgen.yamlio import load_file
    sweep = {**load_file(EXAMPLE.parent / "optimize_model1_check.yaml", "sweep file"), **change}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(sweep))
    with pytest.raises(InputError, match=message):
        parse({**_example(), "check": str(tmp_path / "c.yaml")}, base=EXAMPLE.parent)


def test_a_platform_file_relative_to_the_optimisation_file_reaches_the_check(tmp_path, monkeypatch):
    from tlpgen import Platform
    from tlpgen.optimizer.verify import check_sweep
    from tlpgen.yamlio import load_file
    sub = tmp_path / "sub" / "checks"
    sub.mkdir(parents=True)
    Platform.preset("model1").replace(name="mine").to_yaml(tmp_path / "sub" / "mine.yaml")
    sweep = {k: v for k, v in load_file(EXAMPLE.parent / "optimize_model1_check.yaml", "sweep file").items()
             if k != "platforms"}
    (sub / "c.yaml").write_text(yaml.safe_dump(sweep))
    data = {**_example(), "platform": "mine.yaml", "check": "checks/c.yaml"}
    (tmp_path / "sub" / "o.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)
    spec = load("sub/o.yaml")
    assert spec["platform"].name == "mine"
    assert check_sweep(spec, spec["start"])["cases"]


def test_an_infeasible_problem_says_so_and_does_not_converge(tmp_path, capsys):
    data = {**_example(), "constraints": {"tension_min": 1e12}}
    data["check"] = str(EXAMPLE.parent / "optimize_model1_check.yaml")
    (tmp_path / "i.yaml").write_text(yaml.safe_dump(data))
    assert main(["optimize", str(tmp_path / "i.yaml"), "--out", str(tmp_path / "o")]) == 1
    out = capsys.readouterr().out
    assert "infeasible within the bounds: tension_min (leg 1) misses its limit" in out
    assert "not judged in the time domain: the optimisation did not converge" in out


def test_tendons_as_built_so_short_they_would_pull_the_hull_under_are_no_platform():
    from tlpgen import Platform
    with pytest.raises(InputError, match="tendon_length = 100 m: .* stretched by 52.1 %"):
        Platform.preset("mit_nrel_tlp").replace(tendon_length=100.0)


def test_the_openmdao_component_declares_the_exact_partials(tmp_path, monkeypatch):
    """The OpenMDAO component's partials are the exact gradients, and OpenMDAO's own central
    differences of its outputs agree with them."""
    monkeypatch.chdir(tmp_path)          # OpenMDAO writes its <problem>_out folder where it runs
    import openmdao.api as om
    from tlpgen import Platform
    from tlpgen.gradients import at_rest
    from tlpgen.optimizer.component import AtRest
    pl = Platform.preset("mit_nrel_tlp")
    fields = ["diameter", "tether_ea", "tendon_length"]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("tlp", AtRest(platform=pl, fields=fields), promotes=["*"])
    prob.setup(force_alloc_complex=False)
    prob.set_val("diameter", 18.5)
    prob.run_model()
    ref = at_rest(pl.replace(diameter=18.5), fields)
    assert prob.get_val("period_pitch")[0] == pytest.approx(ref["periods"]["pitch"], rel=1e-12)
    assert prob.get_val("heave")[0] == pytest.approx(ref["equilibrium"][1], rel=1e-12, abs=1e-15)
    totals = prob.compute_totals(["period_pitch", "tension"], fields)
    for j, f in enumerate(fields):
        assert totals["period_pitch", f][0, 0] == pytest.approx(ref["d_periods"]["pitch"][j], rel=1e-12)
        assert np.allclose(totals["tension", f][:, 0], ref["d_tension"][:, j], rtol=1e-12, atol=0)
    # units: a diameter given in feet reaches the model in metres
    feet = om.Problem(reports=False)
    feet.model.add_subsystem("ivc", om.IndepVarComp("D", 60.0, units="ft"))
    feet.model.add_subsystem("tlp", AtRest(platform=pl, fields="diameter"))
    feet.model.connect("ivc.D", "tlp.diameter")
    feet.setup()
    feet.run_model()
    assert feet.get_val("tlp.period_pitch")[0] == pytest.approx(at_rest(pl.replace(diameter=60 * 0.3048))["periods"]["pitch"],
                                                               rel=1e-9)
    # a design no platform can have is an AnalysisError, which drivers back off from
    feet.set_val("ivc.D", 1.0, units="m")
    with pytest.raises(om.AnalysisError, match="platform"):
        feet.run_model()
    data = prob.check_partials(method="fd", form="central", step=1e-5, step_calc="rel_legacy", out_stream=None)
    for (of, wrt), d in data["tlp"].items():
        calc, fd = np.asarray(d["J_fwd"]), np.asarray(d["J_fd"])
        # surge and pitch at rest are 0 by symmetry: their derivatives are rounding noise (1e-9 m
        # per unit relative change is zero, tlpgen.gradients.NEGLIGIBLE_POSITION's kind)
        floor = 1e-9 / abs(prob.get_val(wrt)[0]) if of in ("surge", "pitch") else 0.0
        assert np.abs(calc - fd).max() <= 1e-4 * np.abs(fd).max() + floor, (of, wrt)


def test_forward_differences_reach_the_same_design_with_many_more_evaluations(tmp_path):
    """The example's problem at rest (a pretension of 7 MN in place of the sea's constraint, which
    makes each evaluation a spectral answer: make bench times the example itself)."""
    data = {k: v for k, v in _example().items() if k not in ("check", "sea")}
    data["constraints"] = {"tension_min": 7.0e6, "pitch_period_max": 3.9}
    (tmp_path / "rest.yaml").write_text(yaml.safe_dump(data))
    spec = load(tmp_path / "rest.yaml")
    exact, fd = (optimize(spec, progress=None, gradients=g) for g in ("exact", "differences"))
    assert fd["converged"] and np.max(np.abs(fd["x"] - exact["x"]) / exact["x"]) < 1e-6
    assert fd["model_evaluations"] > 5 * exact["model_evaluations"]
    with pytest.raises(InputError, match="gradients = 'cs'"):
        optimize(spec, gradients="cs")


def test_a_check_sweep_may_name_the_optimisations_platform_file(tmp_path):
    from tlpgen import Platform
    from tlpgen.optimizer.verify import check_sweep
    from tlpgen.yamlio import load_file
    (tmp_path / "checks").mkdir()
    Platform.preset("model1").replace(name="mine").to_yaml(tmp_path / "mine.yaml")
    sweep = {**load_file(EXAMPLE.parent / "optimize_model1_check.yaml", "sweep file"), "platforms": ["../mine.yaml"]}
    (tmp_path / "checks" / "c.yaml").write_text(yaml.safe_dump(sweep))
    (tmp_path / "o.yaml").write_text(yaml.safe_dump({**_example(), "platform": "mine.yaml", "check": "checks/c.yaml"}))
    spec = load(tmp_path / "o.yaml")
    assert check_sweep(spec, spec["start"])["cases"]


def test_the_optimum_is_written_before_its_check_runs(tmp_path, capsys):
    """A check refused at the optimum (its dt too long for the resized platform's heave period)
    leaves the optimisation's report."""
    from tlpgen.yamlio import load_file
    sweep = load_file(EXAMPLE.parent / "optimize_model1_check.yaml", "sweep file")
    sweep["run"] = {**sweep["run"], "dt": 0.18, "hydro": "morison"}     # the start's heave period 1.89 s allows it
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(sweep))
    (tmp_path / "o.yaml").write_text(yaml.safe_dump({**_example(), "check": "c.yaml"}))
    assert main(["optimize", str(tmp_path / "o.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "must be <= a tenth of the shortest natural period" in capsys.readouterr().err
    text = (tmp_path / "o" / "OPTIMIZE.md").read_text()
    assert "18.8442" in text and "its check was refused or did not finish" in text


def test_the_check_refines_its_differences_where_the_quantities_bend_sharply(tmp_path, capsys):
    """Model 1 at 1.178e7 kg (its tendons near slack at rest, 16.8 kN each): the surge period bends
    so sharply in the mass that Richardson's differences at 1e-3 miss d T / d mass by 0.3, where
    at 1e-4 they agree with the exact gradient; the check says which step it compared with."""
    data = {"platform": "model1", "hydro": "mcf", "objective": "displacement", "start": {"mass": 1.178e7},
            "variables": {"mass": [1.0e7, 1.179e7], "diameter": [18.0, 19.0]}}
    (tmp_path / "slack.yaml").write_text(yaml.safe_dump(data))
    assert main(["optimize", str(tmp_path / "slack.yaml"), "--check-gradients"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert float(line.split("error ")[1].split()[0]) < 1e-6, line
    assert "(differences at relative steps from 0.001 down to 1e-05, per derivative the closest)" in line, line


def test_a_check_whose_differences_never_converge_says_not_checked_and_one_off_converged_ones_fails():
    """The check's verdict on its own reference, derivative by derivative: differences that agree
    at two successive steps are a derivative, and a gradient off from them FAILS; differences that
    never agree (rounding: each step's estimate moves by more than the tolerance) are none for a
    gradient within their scatter, which is NOT CHECKED rather than failed, but a gradient far
    outside their scatter FAILS; a gradient that is no number fails whatever its references, and
    references that are no numbers check nothing."""
    import math
    from tlpgen.optimizer.solve import GRADIENT_TOL, MIN_STEP, against_differences
    entries = lambda exact, ref: np.array([abs(exact["d_x"] - ref["d_x"]) / abs(ref["d_x"]), abs(exact["d_y"] - ref["d_y"])])
    exact = {"d_x": 1.0, "d_y": 2.0}
    converged = lambda h: {"d_x": 1.1 + h ** 2, "d_y": 2.0}      # within 1e-6 of each other from h = 1e-4 on
    err, note, referenced = against_differences(exact, converged, entries, 1e-3)
    assert referenced and err > GRADIENT_TOL and note == "differences at relative steps from 0.001 down to 1e-06, per " \
                                                         "derivative the closest"
    rounding = lambda h: {"d_x": 1.0 + MIN_STEP / h * (-1) ** round(math.log10(h)), "d_y": 2.0}   # noise 1e-6 / h
    err, note, referenced = against_differences(exact, rounding, entries, 1e-3)
    assert not referenced and err == pytest.approx(1e-3 / (1 - 1e-3))
    assert note == ("no reference for 1 of 2 derivatives: their differences at relative steps from 0.001 down to 1e-06 "
                    "never agree within 1e-06 (the worst derivative 1.00e-03 off the closest, its differences 1.09e-02 "
                    "apart), and the gradient is within 10 times their spread of them: rounding (or a kink)"), note
    assert against_differences({**exact, "d_x": 3.0}, rounding, entries, 1e-3)[2]               # far outside: wrong
    err, _, referenced = against_differences({**exact, "d_y": 2.1}, rounding, entries, 1e-3)      # converged y is off
    assert referenced and err == pytest.approx(0.1)                      # the error of the derivative it fails on
    # every derivative agrees with one reference or another: it passes, whichever step each one's is
    mixed = lambda h: {"d_x": 1.0 if h == 1e-3 else 1.2, "d_y": 2.0 if h == 1e-4 else 2.5}
    assert against_differences(exact, mixed, entries, 1e-3)[::2] == (0.0, True)
    err, note, referenced = against_differences({**exact, "d_x": math.nan}, rounding, entries, 1e-3)
    assert referenced and math.isnan(err) and note == "the gradient is no number in 1 of 2 derivatives"
    err, note, referenced = against_differences(exact, lambda h: {"d_x": math.nan, "d_y": 2.0}, entries, 1e-3)
    assert not referenced and "are no numbers" in note
    assert against_differences(exact, lambda h: {"d_x": 1.0 + 1e-9, "d_y": 2.0}, entries, 1e-3)[1:] == ("", True)


def test_the_check_of_a_stiff_tendon_with_its_pretension_given_is_not_checked_at_rest(tmp_path, capsys, monkeypatch):
    """Model 1 with its rest tension given as the pretension and a tendon EA of 1e11 N: the surge
    period barely moves along EA (5e-5 of itself per unit relative change) and the tensions not at
    all, and their differences at 1e-3 to 1e-6 never agree (rounding; seen for 5 of the 10
    derivatives): the check says NOT CHECKED (exit 1), not FAILS; the surge period's gradient doubled there FAILS (it is outside its references' scatter),
    and the heave period's off by 1e-5 FAILS (its differences agree); at 1.5e9 N it passes (seen 2e-8)."""
    import dataclasses
    import tlpgen.optimizer.solve as solve
    from tlpgen.gradients import at_rest
    model1 = Platform.preset("model1")
    pretension = float(at_rest(model1)["tension"][0])

    def check(ea, period=None, factor=1.0):
        dataclasses.replace(model1, pretension=pretension, tether_ea=ea, name="given").to_yaml(tmp_path / "given.yaml")
        data = {"platform": str(tmp_path / "given.yaml"), "objective": "displacement",
                "variables": {"tether_ea": [ea / 2, 2 * ea]}, "constraints": {"tension_min": 1e5}}
        (tmp_path / "stiff.yaml").write_text(yaml.safe_dump(data))

        def altered(*args, **kw):
            out = at_rest(*args, **kw)
            if period:
                out["d_periods"][period] = out["d_periods"][period] * factor
            return out
        monkeypatch.setattr(solve, "at_rest", altered)
        code = main(["optimize", str(tmp_path / "stiff.yaml"), "--check-gradients"])
        return code, capsys.readouterr().out.splitlines()[0]
    code, line = check(1.5e9)
    assert code == 0 and "NOT CHECKED" not in line and "FAILS" not in line, line
    code, line = check(1e11)
    assert code == 1 and re.search(r": NOT CHECKED \(no reference for \d of 10 derivatives", line), line
    assert "FAILS" not in line
    for period, factor in (("surge", 2.0), ("heave", 1 + 1e-5)):
        code, line = check(1e11, period, factor)
        assert code == 1 and ": FAILS (more than 1e-06)" in line, (period, line)


def test_a_variable_at_zero_is_weighed_by_its_range_beside_another(tmp_path, capsys, monkeypatch):
    """Model 1's tendon weight at 0 or 10 of [0, 1000] N/m beside the diameter (18 m): weighed by
    one unit, or by its value, a quantity's change along the weight was a millionth of its change
    along the diameter and wrong derivatives passed (helper-28: sign-flipped at 0; helper-29: 5 %
    off at 10); weighed by the bounds' 1000 N/m they FAIL, and the true gradients pass."""
    import tlpgen.optimizer.solve as solve
    from tlpgen.gradients import design_scales
    from tlpgen.gradients import design_steps
    assert list(design_scales([0.0, 10.0, 18.0], [(0.0, 1000.0), (0.0, 1000.0), (16.0, 24.0)])) == [1000.0, 1000.0, 24.0]
    # steps: of the range only within a unit of 0; bounds far wider than a value do not step it past itself
    assert list(design_steps([0.0, 10.0, 1.5e9], [(0.0, 1000.0), (0.0, 1000.0), (1e8, 1e16)])) == [1000.0, 10.0, 1.5e9]
    data = {"platform": "model1", "hydro": "mcf", "objective": "displacement",
            "variables": {"tendon_weight": [0.0, 1000.0], "diameter": [16.0, 24.0]}}
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(data))
    real = solve.at_rest
    for start, factor, verdict in ((0.0, 1.0, 0), (0.0, -1.0, 1), (10.0, 1.0, 0), (10.0, 1.05, 1)):
        data["start"] = {"tendon_weight": start}
        (tmp_path / "w.yaml").write_text(yaml.safe_dump(data))

        def altered(*args, **kw):
            out = real(*args, **kw)
            if args[1:] and len(args[1]):
                out["d_periods"]["pitch"] = np.array(out["d_periods"]["pitch"], float) * [factor, 1.0]
            return out
        monkeypatch.setattr(solve, "at_rest", altered)
        assert main(["optimize", str(tmp_path / "w.yaml"), "--check-gradients"]) == verdict
        line = capsys.readouterr().out.splitlines()[0]
        assert ("FAILS" in line) == (verdict == 1) and "NOT CHECKED" not in line, line
    monkeypatch.setattr(solve, "at_rest", real)
    data["variables"] = {"tendon_weight": [0.0, 1000.0], "tether_ea": [0.75e9, 4e9]}    # two of them: a true gradient
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(data))
    assert main(["optimize", str(tmp_path / "w.yaml"), "--check-gradients"]) == 0, capsys.readouterr().out


@pytest.mark.parametrize("field, value", [("tether_ea", 1.0e16), ("mass", 1.1793e7)])
def test_differences_at_the_upper_end_of_a_fields_range_step_below_it(field, value, tmp_path, capsys):
    """A field within a step of the top of its range (tendon EA at its bound 1e16 N, a mass at the
    buoyancy's limit) is differenced backwards, not refused as a platform the user never gave:
    of a quadratic exactly (the one-sided Richardson's error is of order h^2 from the third
    derivative); and the optimiser's check at the buoyancy's limit passes."""
    import dataclasses
    from tlpgen.gradients import richardson
    platform = dataclasses.replace(Platform.preset("model1"), **{field: value})
    d = richardson(platform, (field,), lambda p: {"v": (getattr(p, field) / value) ** 2}, 1e-3)["v"]
    assert abs(d[0] - 2 / value) <= 1e-9 * 2 / value, d
    if field == "mass":
        data = {"platform": "model1", "hydro": "mcf", "objective": "displacement", "start": {field: value},
                "variables": {field: [1.0e7, value]}}
        (tmp_path / "top.yaml").write_text(yaml.safe_dump(data))
        assert main(["optimize", str(tmp_path / "top.yaml"), "--check-gradients"]) == 0, capsys.readouterr().out


def test_a_gradient_that_is_no_number_fails_the_check_wherever_it_is():
    """NaN in any row of any quantity makes the error NaN (Python's max keeps a NaN only when it
    comes first), so no check passes it."""
    import math
    from tlpgen.gradients import at_rest, finite_differences, relative_error
    platform = Platform.preset("model1")
    exact, fd = at_rest(platform, ("diameter",)), finite_differences(platform, ("diameter",))
    assert relative_error(exact, fd) < 1e-6
    for spoil in (lambda g: g["d_equilibrium"].__setitem__(0, math.nan), lambda g: g["d_tension"].__setitem__(2, math.nan),
                  lambda g: g["d_periods"]["heave"].__setitem__(slice(None), math.nan)):
        bad = {**exact, "d_equilibrium": exact["d_equilibrium"].copy(), "d_tension": exact["d_tension"].copy(),
               "d_periods": {k: np.array(v, float) for k, v in exact["d_periods"].items()}}
        spoil(bad)
        assert math.isnan(relative_error(bad, fd))
