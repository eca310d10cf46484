"""Sweeps: executors agree, a killed sweep resumes to the same table, failures are recorded,
bad sweep files are refused before any run."""
import json
import signal
import subprocess
import sys

import pytest

from tlpgen.errors import InputError
import tlpgen.build
from tlpgen import Platform
from tlpgen.sweeps import load, parse, read_table, report, run_sweep, sweep

SIX = {"name": "six", "platforms": ["model1"], "run": {"duration": 150.0, "dt": 0.1},
       "grid": {"sea": [{"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0}, {"WaveMod": 1, "WaveHs": 3.0, "WaveTp": 9.0}],
                "wind_speed": [0.0, 11.4], "seed": [1]},
       "list": [{"sea": {"WaveMod": 2, "WaveHs": 3.0, "WaveTp": 9.0}, "heading": 30.0},
                {"sea": {"WaveMod": 1, "WaveHs": 1.0, "WaveTp": 7.0}, "wind_speed": 23.0}],
       "outputs": ["summary", "timeseries"]}


def _without_wall(rows):
    return [{k: v for k, v in r.items() if k not in ("wall_time_s", "post_time_s")} for r in rows]


def test_thread_pool_and_dask_give_the_same_table(tmp_path):
    import os
    threads = sweep(SIX, out=tmp_path / "threads", workers=2, progress=False)
    before = dict(os.environ)
    sweep(SIX, out=tmp_path / "dask", workers=2, dask="local", progress=False)
    # the local cluster's variables for its workers (MALLOC_TRIM_THRESHOLD_ ...) do not stay behind
    assert dict(os.environ) == before
    assert len(threads["rows"]) == 6 and all(r["status"] == "ok" for r in threads["rows"])
    assert _without_wall(read_table(tmp_path / "threads")) == _without_wall(read_table(tmp_path / "dask"))
    # one row per case, keyed by a stable id of its definition
    ids = [r["case"] for r in threads["rows"]]
    assert len(set(ids)) == 6 and ids == parse(SIX)["ids"]


def test_timeseries_are_read_by_openfast_io(tmp_path):
    from openfast_io.FAST_output_reader import FASTOutputFile
    res = sweep(SIX, out=tmp_path / "s", workers=2, progress=False)
    row = res["rows"][0]
    f = FASTOutputFile(str(tmp_path / "s" / "timeseries" / f"{row['case']}.out"))
    names = f.info["attribute_names"]
    assert names[:4] == ["Time", "PtfmSurge", "PtfmHeave", "PtfmPitch"]
    surge = f.data[:, names.index("PtfmSurge")]
    assert abs(surge[f.data[:, 0] >= row["t_cut_s"]].max() - row["surge_max_m"]) <= 1e-8 * abs(row["surge_max_m"]) + 1e-12


def test_a_failing_case_is_recorded_and_the_others_finish(tmp_path):
    """A case that runs away (a breaking wave, forced) fails at run time: recorded, the rest finish."""
    bad = dict(SIX, run={"duration": 150.0, "dt": 0.1, "force": True},
               list=[{"sea": {"WaveMod": 1, "WaveHs": 40.0, "WaveTp": 5.0}}], outputs=["summary"])
    res = run_sweep(parse(bad), tmp_path / "s", workers=2, progress=False)
    status = [r["status"] for r in res["rows"]]
    assert status.count("failed") == 1 and status.count("ok") == 4
    assert "runaway" in [r for r in res["rows"] if r["status"] == "failed"][0]["message"]


@pytest.mark.parametrize("case, words", [
    ({"sea": {"WaveMod": 1, "WaveHs": 40.0, "WaveTp": 5.0}}, "breaking limit"),
    ({"sea": {"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 1e5}}, "of its variance, where its components are"),
    ({"sea": {"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0, "WaveTMax": 1e12}}, "frequency bins"),
    ({"sea": {"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0, "WaveTMax": 1.0}}, "none of its frequency bins"),
    ({"sea": {"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0, "WaveTMax": 2.0}}, "too short to resolve the spectrum"),
    ({"sea": {"WaveMod": 1, "WaveHs": 0.01, "WaveTp": 0.8}}, "shortest wave period"),
])
def test_a_case_the_run_would_refuse_is_refused_before_any_case_runs(tmp_path, case, words):
    """Each case is checked as simulate checks a run (tlpgen.sim.check_run) before the first runs."""
    spec = dict(SIX, list=[case], outputs=["summary"])
    with pytest.raises(InputError, match=f"six case 5: .*{words}"):
        run_sweep(parse(spec), tmp_path / "s", workers=2, progress=False)
    assert not list(tmp_path.glob("s/cases/*.json"))


def _write(path, spec):
    path.write_text(json.dumps(spec))     # JSON is YAML
    return path


# A sweep killed by a signal after its second case is saved: the child sends it to itself from
# inside the store's save_case, so the kill lands at the same place every time.
KILL_AFTER_TWO = r"""
import os, sys
import tlpgen.sweeps.store as store
from tlpgen.cli import main
real, saved = store.save_case, []
def save_case(out, result):
    real(out, result)
    saved.append(result)
    if len(saved) == 2:
        os.kill(os.getpid(), int(sys.argv[1]))
store.save_case = save_case
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL])
def test_a_killed_sweep_resumes_to_the_same_table(tmp_path, sig):
    spec = dict(SIX, name="kill", run={"duration": 200.0, "dt": 0.1},
                grid={"sea": [{"WaveMod": 2, "WaveHs": h, "WaveTp": 8.0} for h in (1.0, 2.0, 3.0, 4.0)],
                      "seed": [1, 2]}, list=[], outputs=["summary", "timeseries"])
    path = _write(tmp_path / "kill.yaml", spec)
    whole = tmp_path / "whole"
    run_sweep(load(path), whole, workers=1, progress=False)
    out = tmp_path / "killed"
    proc = subprocess.run([sys.executable, "-c", KILL_AFTER_TWO, str(int(sig)), "sweep", str(path), "--out", str(out),
                           "--workers", "1"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == (-signal.SIGKILL if sig == signal.SIGKILL else 130), proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(list((out / "cases").glob("*.json"))) == 2
    res = run_sweep(load(path), out, workers=1, progress=False)
    assert res["skipped"] == 2 and res["ran"] == 6
    assert _without_wall(read_table(out)) == _without_wall(read_table(whole))
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]
    assert sorted(p.stem for p in (out / "timeseries").glob("*.out")) == sorted(r["case"] for r in res["rows"])


def test_report_plots_and_seed_extremes(tmp_path):
    spec = dict(SIX, grid={"sea": [{"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0}], "seed": [1, 2, 3, 4, 5]},
                list=[], outputs=["summary"], run={"duration": 150.0, "dt": 0.1})
    run_sweep(parse(spec), tmp_path / "s", workers=2, progress=False)
    files = report(tmp_path / "s")
    text = files[0].read_text()
    assert "Gumbel" in text and "| 5 | surge, max (m) |" in text
    assert tmp_path / "s" / "report_surge_max_m.png" in files and all(f.exists() for f in files)


@pytest.mark.parametrize("spec, message", [
    ({"grid": {"wind_speed": [0.0]}, "colour": "red"}, "unknown key 'colour'"),
    ({"grid": {"wind": [0.0]}}, "unknown key 'wind'"),
    ({"grid": {"wind_speed": []}}, "non-empty list"),
    ({"grid": {"wind_speed": "fast"}}, "non-empty list"),
    ({"grid": {"wind_speed": ["fast"]}}, "wind_speed = 'fast'"),
    ({}, "no cases"),
    ({"grid": {"sea": [{"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0, "WaveSeed": [1, 2, 3]}]}}, "WaveSeed"),
    ({"grid": {"sea": [{"WaveMod": 2, "WaveHs": -2.0, "WaveTp": 8.0}]}}, "WaveHs"),
    ({"grid": {"seed": [-1]}}, "seed = -1"),
    ({"grid": {"seed": [1]}, "run": {"duration": "long"}}, "run.duration"),
    ({"grid": {"seed": [1]}, "run": {"steps": 3}}, "unknown key 'steps'"),
    ({"grid": {"seed": [1]}, "outputs": ["pictures"]}, "outputs"),
])
def test_bad_sweep_files_are_refused(spec, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(")):
        parse(spec)


def test_another_sweeps_folder_is_refused_unless_forced(tmp_path):
    small = dict(SIX, grid={"sea": [{"WaveMod": 1, "WaveHs": 1.0, "WaveTp": 7.0}]}, list=[], outputs=["summary"])
    run_sweep(parse(small), tmp_path / "s", workers=1, progress=False)
    other = dict(small, grid={"sea": [{"WaveMod": 1, "WaveHs": 2.0, "WaveTp": 7.0}]})
    with pytest.raises(InputError, match="another sweep"):
        run_sweep(parse(other), tmp_path / "s", workers=1, progress=False)
    res = run_sweep(parse(other), tmp_path / "s", workers=1, force=True, progress=False)
    assert res["ran"] == 1 and len(read_table(tmp_path / "s")) == 1


def test_malformed_sweep_yaml_names_the_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("grid:\n  seed: [1, 2\n")
    with pytest.raises(InputError, match="malformed YAML at line"):
        load(path)


def _two_platform_sweep(tmp_path):
    Platform.preset("model1").to_yaml(tmp_path / "mine.yaml")
    spec = {"name": "edit", "platforms": ["mine.yaml", "model2"], "run": {"duration": 200.0, "dt": 0.1},
            "grid": {"platform": ["mine.yaml", "model2"], "sea": [{"WaveMod": 1, "WaveHs": 3.0, "WaveTp": 9.0},
                                                                  {"WaveMod": 1, "WaveHs": 5.0, "WaveTp": 9.0}]}}
    return _write(tmp_path / "edit.yaml", spec)


def test_an_edited_platform_file_reruns_exactly_its_cases(tmp_path):
    path = _two_platform_sweep(tmp_path)
    first = run_sweep(load(path), tmp_path / "s", workers=2, progress=False)
    assert first["ran"] == 4 and all(r["status"] == "ok" for r in first["rows"])
    text = (tmp_path / "mine.yaml").read_text()
    edited = text.replace("tether_ea: 1500000000.0", "tether_ea: 600000000.0").replace("cd: 0.6", "cd: 1.2")
    assert edited != text
    (tmp_path / "mine.yaml").write_text(edited)
    again = run_sweep(load(path), tmp_path / "s", workers=2, progress=False)
    assert (again["ran"], again["skipped"], again["changed"]) == (2, 2, 2)
    mine = [i for i, c in enumerate(load(path)["cases"]) if c["platform"].endswith("mine.yaml")]
    assert [i for i in range(4) if again["rows"][i]["case"] != first["rows"][i]["case"]] == mine
    fresh = run_sweep(load(path), tmp_path / "fresh", workers=2, progress=False)
    assert _without_wall(read_table(tmp_path / "s")) == _without_wall(read_table(tmp_path / "fresh"))
    assert again["rows"][mine[1]]["surge_max_m"] != first["rows"][mine[1]]["surge_max_m"]


def test_a_changed_model_reruns_every_case(tmp_path, monkeypatch):
    path = _two_platform_sweep(tmp_path)
    run_sweep(load(path), tmp_path / "s", workers=2, progress=False)
    assert run_sweep(load(path), tmp_path / "s", workers=2, progress=False)["ran"] == 0
    monkeypatch.setattr(tlpgen.build, "model_identity", lambda: "0" * 16)    # as if regenerated
    res = run_sweep(load(path), tmp_path / "s", workers=2, progress=False)
    assert (res["ran"], res["changed"]) == (4, 4)


@pytest.mark.parametrize("force", [False, True])
def test_a_failed_case_is_run_again(tmp_path, force):
    path = _two_platform_sweep(tmp_path)
    res = run_sweep(load(path), tmp_path / "s", workers=2, progress=False)
    row = dict(res["rows"][1], status="error", message="platform file missing (an earlier run)")
    (tmp_path / "s" / "cases" / f"{row['case']}.json").write_text(json.dumps(row))
    again = run_sweep(load(path), tmp_path / "s", workers=2, progress=False, force=force)
    assert again["ran"] == 1 and all(r["status"] == "ok" for r in again["rows"])


def test_a_missing_platform_file_is_refused_before_any_run(tmp_path):
    path = _two_platform_sweep(tmp_path)
    (tmp_path / "mine.yaml").unlink()
    with pytest.raises(InputError, match="mine.yaml: cannot be read"):
        load(path)
    assert not (tmp_path / "s").exists()


def test_duplicate_cases_are_refused():
    spec = dict(SIX, list=[{"sea": {"WaveMod": 1, "WaveHs": 3.0, "WaveTp": 9.0}, "wind_speed": 0.0, "seed": 1}])
    with pytest.raises(InputError, match="case 5 is the same case as case 3"):
        parse(spec)


def test_counts_are_said_in_the_singular_for_one():
    """A sweep of one case says '1 case' (not '1 cases'), of two '2 cases' (tlpgen.display.counted)."""
    from tlpgen import tables
    row = {"status": "ok", "case": "a", "wall_time_s": 1.0, "message": ""}
    for rows, said in (([row], "1 case: 1 run now"), ([row, dict(row, case="b")], "2 cases: 1 run now")):
        lines = tables.sweep({"rows": rows, "changed": 0, "ran": 1, "skipped": len(rows) - 1, "tables": []})
        assert lines[0].startswith(said), lines[0]


def test_the_status_line_of_a_one_case_sweep_says_it_in_the_singular(tmp_path, capsys):
    """The line a sweep prints before its cases (tlpgen.sweeps.runner): '1 case', '1 worker', a
    short integration as a fraction of a second (not '0 s'), and 'nothing to run' once it is done."""
    one = dict(SIX, list=[], outputs=["summary"],
               grid={"sea": [{"WaveMod": 1, "WaveHs": 1.0, "WaveTp": 8.0}], "wind_speed": [0.0], "seed": [1]})
    run_sweep(parse(one), tmp_path / "s", workers=1, progress=True)
    line = next(x for x in capsys.readouterr().err.splitlines() if x.startswith("tlpgen: sweep"))
    assert "1 case, 0 finished before, 1 to run on 1 worker: at least " in line, line
    assert " 0 s of integration" not in line, line
    run_sweep(parse(one), tmp_path / "s", workers=1, progress=True)
    line = next(x for x in capsys.readouterr().err.splitlines() if x.startswith("tlpgen: sweep"))
    assert line.endswith("1 case, 1 finished before, nothing to run"), line
