"""The design verdict (tlpgen.verdict, tlpgen.sweeps.design and dlc): each piece on series and rows
with known answers (a sine's rainflow, a Gaussian process's largest peak, a threshold
exceedance, a Gumbel sample's 3-h maximum, the criteria's utilisations), DELs against pCrunch on
the same .out file, design variables and DLC tables, and `tlpgen design-check`'s exit codes on
real sweeps. The tendons' own dynamics (MoorDyn as an oracle of snap loads) are not modelled and
not tested here (MODEL.md section 3)."""
import json
import math

import numpy as np
import pytest
import yaml

import tlpgen
import tlpgen.sea
from tlpgen import InputError, Platform
from tlpgen.verdict import extremes, fatigue
from tlpgen.verdict.check import evaluate_group
from tlpgen.verdict.criteria import parse as criteria

# -- fatigue ---------------------------------------------------------------------------------

def test_a_sines_rainflow_and_del_are_its_cycles():
    """N cycles of a sine of amplitude a: N cycles of range 2a; the 1-Hz DEL is 2a (N/T)^(1/m)."""
    t = np.arange(0.0, 1000.0, 0.05)
    n, s = fatigue.range_counts(3e5 + 1e5 * np.sin(2 * np.pi * 0.1 * t))
    assert n.sum() == pytest.approx(100, abs=0.5) and s[np.argmax(n)] == pytest.approx(2e5, rel=1e-3)
    span = t[-1] - t[0]
    for m in fatigue.DEL_EXPONENTS:
        assert fatigue.damage_equivalent_load(n, s, span, m) == pytest.approx(2e5 * (n.sum() / span) ** (1 / m),
                                                                                 rel=1e-3)


def test_miner_damage_on_both_slopes_of_a_dnv_curve():
    """D = n / N(S), N(S) = 10^log_a S^-m on each slope of DNV-RP-C203's D curve (cathodic
    protection), the slopes meeting at 1e6 cycles."""
    c = fatigue.sn_curve({"curve": "D-seawater-cp", "area": 0.01})
    for stress, (m, log_a) in ((100.0, (3.0, 11.764)), (20.0, (5.0, 15.606))):       # MPa, above and below the knee
        n = np.array([1000.0])
        d = fatigue.miner_damage(n, np.array([stress * 1e6 * 0.01]), c)
        assert d == pytest.approx(1000.0 / (10 ** log_a * stress ** -m), rel=1e-12)
    knee = (10 ** 11.764 / 1e6) ** (1 / 3)                  # the stress at 1e6 cycles on the first slope
    assert 10 ** 15.606 * knee ** -5 == pytest.approx(1e6, rel=0.01)      # the table's slopes meet there


def test_dels_against_pcrunch_on_the_same_out_file(tmp_path):
    """pCrunch (WISDEM's post-processor) reads the .out tlpgen wrote and computes its DELs; ours of
    the same numbers agree within 1e-6 for Woehler exponents 3, 4, 5 and 10."""
    pcrunch = pytest.importorskip("pCrunch")
    import tlpgen
    from tlpgen.params import LoadCase
    from tlpgen.sea import Jonswap
    res = tlpgen.simulate(Platform.preset("mit_nrel_tlp"), LoadCase(wave_height=0.0, sea=Jonswap(hs=3.0, tp=8.0)),
                          duration=400.0, dt=0.1, layer="C")
    path = res.write(tmp_path / "case", ["out"])[0]
    out = pcrunch.read(str(path))
    channel = next(c for c in out.channels if c.startswith("FairTen"))      # a tether's top tension, N
    series, t = np.asarray(out[channel], float), np.asarray(out["Time"], float)
    span = t.max() - t.min()
    n, s = fatigue.range_counts(series)
    for m in fatigue.DEL_EXPONENTS:
        ref = pcrunch.FatigueParams(slope=m).compute_del(series, span)
        ref = ref[0] if isinstance(ref, tuple) else ref
        assert fatigue.damage_equivalent_load(n, s, span, m) == pytest.approx(ref, rel=1e-6)


def test_a_bad_sn_curve_is_one_line():
    for spec, msg in (({"area": 0.01}, "needs its parameters"), ({"curve": "X", "area": 1}, "must be one of"),
                      ({"m1": 3, "log_a1": 12}, "area"), ({"m1": 3, "log_a1": 12, "m2": 5, "area": 1}, "together"),
                      ({"m1": -3, "log_a1": 12, "area": 1}, "m1"), ("D-seawater-cp", "area")):
        with pytest.raises(InputError, match=msg):
            fatigue.sn_curve(spec)


# -- extremes -------------------------------------------------------------------------------

def _band(rng, n_t, dt, w0=1.0, width=0.6, n=300):
    t = np.arange(n_t) * dt
    w = w0 + width * (rng.random(n) - 0.5)
    return t, np.sum(np.cos(np.outer(t, w) + 2 * np.pi * rng.random(n)), axis=1) * math.sqrt(2.0 / n)


def test_the_rayleigh_mpm_is_where_the_maxima_of_a_gaussian_process_gather():
    """Of a Gaussian process (unit variance, frequencies 0.7 to 1.3 rad/s: its peaks nearly
    independent), the most probable maximum over N up-crossings is sqrt(2 ln N), below which a
    share (1 - 1/N)^N ~ e^-1 = 0.37 of the maxima fall: so over 150 realisations. (Narrower
    bands correlate successive peaks and the MPM is conservative: 0.54 below it at 0.85 to 1.15
    rad/s.)"""
    rng = np.random.default_rng(5)
    below, mpm = 0, []
    for _ in range(150):
        t, x = _band(rng, 20000, 0.25)
        m = extremes.rayleigh_mpm(x)
        mpm.append(m["value"])
        below += x.max() < m["value"]
    assert abs(below / 150 - math.exp(-1)) < 0.1
    n_cycles = 20000 * 0.25 / (2 * math.pi)
    assert np.median(mpm) == pytest.approx(math.sqrt(2 * math.log(n_cycles)), rel=0.05)


def test_pot_recovers_an_exponential_tails_return_level():
    """Cluster peaks over threshold from an exponential tail (GPD shape 0, scale b, rate lambda):
    the level exceeded once in T is u + b ln(lambda T); the POT estimate is within 10 %, its
    interval around it."""
    rng = np.random.default_rng(1)
    b, u, seeds, window = 0.5, 3.0, 5, 3600.0
    kept = []
    for _ in range(seeds):
        peaks = u + rng.exponential(b, 400)            # 400 exceedances per window
        kept.append({"threshold": u, "peaks": peaks.tolist()})
    res = extremes.over_seeds(np.array([max(k["peaks"]) for k in kept]), "pot", 1.0, kept, seeds * window)
    exact = u + b * math.log(400)
    assert res["method"] == "pot" and res["value"] == pytest.approx(exact, rel=0.1)
    assert res["ci"][0] < res["value"] < res["ci"][1]


def test_gumbel_converts_one_hour_to_three():
    """Gumbel maxima of 1 h (location mu, scale beta) over 40 seeds: the 3-h most probable
    maximum is mu + beta ln 3."""
    rng = np.random.default_rng(2)
    mu, beta = 10.0, 1.0
    sample = mu - beta * np.log(-np.log(rng.random(40)))
    res = extremes.over_seeds(sample, "gumbel", 3.0)
    assert res["value"] == pytest.approx(mu + beta * math.log(3.0), abs=0.5)
    assert res["ci"][0] < res["value"] < res["ci"][1]
    assert extremes.over_seeds(sample[:3], "gumbel")["method"] == "mean_of_maxima"   # too few seeds: said so


# -- criteria ---------------------------------------------------------------------------------

WEIGHT = 1.5e5      # N: a tendon's submerged weight w L_u (the top tension less the bottom one)


def _rows(t0=4e6, t_low=(1e6, 2e6), gamma=1.35, t_mean=4.2e6):
    """Rows of two seeds: pretension t0 (top), bottom-tension minima t_low, mean top tension t_mean."""
    rows = []
    for i, lo in enumerate(t_low):
        rows.append(dict(case=f"c{i}", safety_factor=gamma, pretension_N=t0, water_depth_m=200.0,
                         tension_low_raw_N=-lo, tension_low_mpm_N=-lo, tension_max_raw_N=6e6, tension_max_mpm_N=6e6,
                         tension_mean_N=t_mean, tendon_weight_N=WEIGHT, snap_max_N=None, slack_fraction=0.0,
                         slack_events_legs=0,
                         surge_abs_raw_m=5.0, surge_abs_mpm_m=5.0, pitch_abs_raw_rad=0.01, pitch_abs_mpm_rad=0.01,
                         nacelle_acc_raw_m_s2=1.0, nacelle_acc_mpm_m_s2=1.0, window_s=3600.0))
    return rows


def test_the_criteria_utilisations_are_their_formulas():
    """On rows with known extremes: the minimum (bottom) tension's u = gamma (T_mean - T_min) /
    (T_mean - margin T0_b), bottom tensions (the top's less the tendon's weight), T_min the mean of
    the seed minima, its value T_mean - gamma (T_mean - T_min); the design tension gamma_mean
    T_mean + gamma_env (T_max - T_mean) over MBL / gamma_m, its interval through the same
    factors; the offset's share of the depth; slack none."""
    c = criteria({"tendon_min_tension": {"margin": 0.1}, "tendon_strength": {"mbl": 2e7, "material_factor": 1.2}})
    got = {e["criterion"]: e for e in evaluate_group(_rows(), {}, c)}
    mean_b, rest_b = 4.2e6 - WEIGHT, 4e6 - WEIGHT
    assert got["tendon_min_tension"]["utilisation"] == pytest.approx(1.35 * (mean_b - 1.5e6) / (mean_b - 0.1 * rest_b))
    assert got["tendon_min_tension"]["value"] == pytest.approx(mean_b - 1.35 * (mean_b - 1.5e6))
    assert got["tendon_min_tension"]["limit"] == pytest.approx(0.1 * rest_b)
    assert got["tendon_min_tension"]["passed"] is True
    lo, hi = got["tendon_min_tension"]["ci"]
    assert lo < got["tendon_min_tension"]["value"] < hi          # the interval is of the value judged
    strength = got["tendon_strength"]
    assert strength["utilisation"] == pytest.approx((4.2e6 + 1.35 * (6e6 - 4.2e6)) / (2e7 / 1.2))
    assert strength["all_methods"]["raw"] == pytest.approx(4.2e6 + 1.35 * (6e6 - 4.2e6))
    assert got["offset"]["value"] == pytest.approx(5.0 / 200.0) and got["slack"]["passed"] is True
    assert got["pitch"]["value"] == pytest.approx(math.degrees(0.01))
    # a slack tendon's bottom tension is 0: it fails with a margin of 0 and a factor of 1 (u = 1)
    slack = evaluate_group(_rows(t_low=(0.0, 0.0), gamma=1.0), {}, criteria({"tendon_min_tension": {"margin": 0}}))
    assert {e["criterion"]: e for e in slack}["tendon_min_tension"]["passed"] is False
    # one seed of two slack: the mean of the minima (1e6 N) would pass, the slack seed fails it
    one = evaluate_group(_rows(t_low=(0.0, 2e6), gamma=1.0), {}, criteria({"tendon_min_tension": {"margin": 0}}))
    one = {e["criterion"]: e for e in one}["tendon_min_tension"]
    assert one["utilisation"] < 1 and one["passed"] is False and "1 of 2 seeds went slack" in one["note"]
    from tlpgen.verdict.report import utilisation_text       # the one-line verdict says why u < 1 fails
    assert utilisation_text(one) == f"{one['utilisation']:.4g}, but 1 of 2 seeds went slack"
    # a duration asked of a method that falls back (Gumbel needs 5 seeds): not assessed, not 1 h taken for 3 h
    c3 = criteria({"extremes": {"method": "gumbel", "target_s": 10800}, "tendon_strength": {"mbl": 2e7}})
    strength = {e["criterion"]: e for e in evaluate_group(_rows(), {}, c3)}["tendon_strength"]
    assert strength["passed"] is None and "converts no duration" in strength["note"]


def test_a_slack_tendon_reads_a_bottom_tension_of_0_not_its_weight():
    """The MIT/NREL TLP with the strips' hydrodynamics in Hs 6 m goes slack: its top tension then
    holds the suspended tendon's weight (about w L_u), its bottom tension 0, which the minimum
    tension criterion reads."""
    from tlpgen.verdict.measures import measures, tendon_weight
    pl = Platform.preset("mit_nrel_tlp")
    res = tlpgen.simulate(pl, tlpgen.LoadCase(wave_height=0.0), sea=tlpgen.sea.Jonswap(hs=6.0, tp=10.0, seed=1),
                          duration=400.0, dt=0.05, layer="C", hydro="morison")
    row, _ = measures(res, 100.0)
    assert res.slack_episodes()                                 # it does go slack
    top = np.asarray(res.channel("tension_leg1"))[res.t >= 100.0]
    assert top.min() == pytest.approx(tendon_weight(pl), rel=0.01)     # the slack tendon's weight at the top
    assert row["tension_low_raw_N"] == 0.0 and row["tendon_weight_N"] == pytest.approx(tendon_weight(pl))


def test_unknown_criteria_and_parameters_are_refused():
    for section, msg in (({"tendon_strenght": {}}, "unknown criterion"), ({"slack": {"limt": 0}}, "unknown parameter"),
                         ({"offset": {"share_of_depth": 2}}, "share_of_depth"),
                         ({"extremes": {"method": "weibull"}}, "must be one of"),
                         ({"fatigue": {"sn_curve": {"m1": 3}}}, "needs its parameters"),
                         ({"nacelle_acceleration": {"limit": 0}}, "nacelle_acceleration.limit"),
                         ({"extremes": {"target_s": 10800}}, "converts no duration"),
                         ({"extremes": {"method": "raw", "target_s": 10800}}, "converts no duration"),
                         ({"slack": {"limit": 1e9}}, "slack.limit"), ({"extremes": False}, "cannot be turned off")):
        with pytest.raises(InputError, match=msg):
            criteria(section)


# -- design variables ------------------------------------------------------------------------

def test_a_designs_pretension_is_ballasted_to_balance():
    """A design that sets the pretension: the hull's mass balances buoyancy, weight and the new
    pretension (F_b / g - n T0 / g - the turbine), the tendon length follows, the platform is in
    equilibrium at rest; an impossible one is infeasible with the reason."""
    from tlpgen.sweeps import design
    from tlpgen.sweeps.spec import platform_record
    for name in ("model1", "mit_nrel_tlp"):
        base = Platform.preset(name)
        p, why = design.apply(platform_record(base), {"pretension": 3.0e6})
        assert why is None and p.derived.T0 == pytest.approx(3.0e6)
        dv = p.derived
        assert p.mass == pytest.approx(dv.buoyancy / p.site.g - p.n_tethers * 3.0e6 / p.site.g - p.turbine.mass)
        assert abs(dv.buoyancy - dv.M * p.site.g - p.n_tethers * dv.T0) < 1e-6 * dv.buoyancy
    p, why = design.apply(platform_record(Platform.preset("model1")), {"pretension": 5e7})
    assert p is None and "pretension" in why
    p, why = design.apply(platform_record(Platform.preset("model1")), {"turbine.hub_height": 10.0})
    assert p is None and "hub_height" in why


def _sweep(tmp_path, body, name="s.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(body))
    return path


def test_design_values_change_the_case_ids_and_infeasible_designs_are_rows(tmp_path):
    from tlpgen.sweeps import load
    body = {"name": "d", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}, "window": 60}],
            "design": {"grid": {"pretension": [3.0e6, 3.5e6, 5e7]}}}
    spec = load(_sweep(tmp_path, body))
    assert len(spec["ids"]) == len(set(spec["ids"])) == 3
    assert len(spec["infeasible"]) == 1
    body["design"]["grid"]["pretension"][0] = 3.1e6
    again = load(_sweep(tmp_path, body))
    assert again["ids"][0] != spec["ids"][0] and again["ids"][1:] == spec["ids"][1:]


# -- DLC tables ----------------------------------------------------------------------------

TABLE = {"source": "test", "I_ref": 0.14,
         "bins": [{"wind_speed": 8.0, "Hs": 1.0, "Tp": 7.0, "Hs_severe": 5.0, "Tp_severe": 10.0, "probability": 0.6},
                  {"wind_speed": 14.0, "Hs": 2.0, "Tp": 8.0, "Hs_severe": 6.0, "Tp_severe": 11.0, "probability": 0.4}],
         "extreme": {"wind_speed": 40.0, "Hs": 8.0, "Tp": 12.0}}


def test_dlcs_from_a_metocean_table(tmp_path):
    """DLC 1.2 at each bin (NTM: TI = I_ref (0.75 V + 5.6) / V, PSF 1.0), 1.6 at the severe sea
    (PSF 1.35), 6.1 at the 50-year conditions (TI 0.11), each with its seeds and window."""
    from tlpgen.sweeps.dlc import expand
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(TABLE))
    cases = expand({"metocean": "m.yaml", "window": 600, "cases": [{"dlc": "1.2", "seeds": 3}, {"dlc": "1.6"},
                                                                     {"dlc": "6.1", "seeds": 2, "window": 1200}]},
                   "dlc", tmp_path)
    assert len(cases) == 2 * 3 + 2 + 2
    c = cases[0]
    assert c["turbulence_intensity"] == pytest.approx(0.14 * (0.75 * 8 + 5.6) / 8) and c["dlc"]["safety_factor"] == 1.0
    assert [x["seed"] for x in cases[:3]] == [1, 2, 3] and c["window"] == 600
    sev = [x for x in cases if x["dlc"]["label"] == "1.6"]
    assert sev[1]["sea"]["WaveHs"] == 6.0 and sev[1]["dlc"]["safety_factor"] == 1.35
    ext = [x for x in cases if x["dlc"]["label"] == "6.1"]
    assert ext[0]["wind_speed"] == 40.0 and ext[0]["turbulence_intensity"] == 0.11 and ext[0]["window"] == 1200


@pytest.mark.parametrize("change, msg", [
    (lambda t: t["bins"][0].pop("probability"), "missing 'probability'"),
    (lambda t: t["bins"][0].update(probability=0.7), "sum to 1.1"),
    (lambda t: t["bins"][0].update(colour=1), "unknown key 'colour'"),
    (lambda t: t.pop("extreme"), "needs the table's extreme"),
    (lambda t: t["bins"][1].update(wind_speed=8.0), "same wind speed"),
])
def test_bad_metocean_tables_are_one_line_and_exit_2(tmp_path, capsys, change, msg):
    from tlpgen.cli import main
    table = json.loads(json.dumps(TABLE))
    change(table)
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(table))
    path = _sweep(tmp_path, {"name": "x", "platforms": ["model1"],
                             "dlc": {"metocean": "m.yaml", "cases": [{"dlc": "1.2"}, {"dlc": "6.1"}]}})
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0] and "Traceback" not in err[0]


@pytest.mark.parametrize("section, msg", [
    ({"design": {"grid": {"diamter": [18.0]}}}, "unknown platform field 'diamter'"),
    ({"design": {"grid": {"diameter": ["big"]}}}, "must be a number"),
    ({"criteria": {"fatigue": {"sn_curve": {"area": 0.01}}}}, "needs its parameters"),
    ({"dlc": {"metocean": "m.yaml", "cases": [{"dlc": "9.9"}]}}, "must be one of 1.2, 1.6, 6.1"),
    ({"list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}, "window": 5}]}, "window"),
    ({"design": {"grid": {"tether_ea": [float("nan")]}}}, "tether_ea = nan: must be finite"),
    ({"design": {"grid": {"tether_ea": [-1e9]}}}, "tether_ea = -1e+09 N: must be > 0"),
    ({"design": {"list": [{"pretension": 0.0}]}}, "pretension = 0 N"),
    ({"design": {"grid": {"n_tethers": [6.5]}}}, "n_tethers = 6.5: must be an integer"),
])
def test_bad_design_and_dlc_files_are_one_line_and_exit_2(tmp_path, capsys, section, msg):
    from tlpgen.cli import main
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(TABLE))
    body = {"name": "x", "platforms": ["model1"], "list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}}]}
    body.update(section)
    assert main(["sweep", str(_sweep(tmp_path, body)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0]


# -- design-check on real sweeps ---------------------------------------------------------------

def test_design_check_passes_a_taut_design_and_fails_a_slack_one(tmp_path, capsys):
    """model 1 (layer C) in a gentle sea passes; the same with a low pretension in a storm goes
    slack and fails (exit 4), the report naming the criterion; --json is the verdict as JSON."""
    from tlpgen.cli import main
    gentle = {"name": "g", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
              "list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}, "seed": s, "window": 120} for s in (1, 2)],
              "criteria": {"tendon_strength": False, "fatigue": False}}   # no MBL, no DLC 1.2: left out
    assert main(["sweep", str(_sweep(tmp_path, gentle, "g.yaml")), "--out", str(tmp_path / "g"), "--workers", "1"]) == 0
    assert main(["design-check", str(tmp_path / "g")]) == 0
    assert "PASS" in (tmp_path / "g" / "DESIGN_CHECK.md").read_text()
    storm = {**gentle, "name": "s", "design": {"list": [{"pretension": 1.5e6}]},
             "list": [{"sea": {"WaveMod": 2, "WaveHs": 8.0, "WaveTp": 10.0}, "seed": s, "window": 120} for s in (1, 2)]}
    assert main(["sweep", str(_sweep(tmp_path, storm, "s.yaml")), "--out", str(tmp_path / "s"), "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["design-check", str(tmp_path / "s"), "--json"]) == 4
    verdict = json.loads(capsys.readouterr().out)
    assert verdict["passed"] is False
    entries = {e["criterion"]: e for e in verdict["designs"][0]["dlcs"]["sweep"]["worst"].values()}
    assert entries["slack"]["passed"] is False and entries["tendon_min_tension"]["passed"] is False
    assert "FAIL" in (tmp_path / "s" / "DESIGN_CHECK.md").read_text()
    assert (tmp_path / "s" / "design_check_utilisation.png").stat().st_size > 1000
    # the command's figures are drawn by a second process (a new interpreter: no threads, so it
    # forks): the same bytes as drawn in this one
    import subprocess
    import sys
    from tlpgen.verdict import check, report
    done = subprocess.run([sys.executable, "-m", "tlpgen", "design-check", str(tmp_path / "s")], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 4, done.stderr
    drawn = {p.name: p.read_bytes() for p in (tmp_path / "s").glob("design_check_*.png")}
    files = report.write(check.check(tmp_path / "s"), tmp_path / "s")
    assert drawn and {p.name: p.read_bytes() for p in files if p.suffix == ".png"} == drawn


def test_the_figure_process_answers_in_order_raises_what_was_raised_and_says_when_it_died():
    """tlpgen.files.FigureProcess, in a new interpreter (a fork needs no other threads running,
    which this test process may have): values in the order submitted, from another process; the
    function's own exception raised here; a process that dies is a RuntimeError, not a hang; with
    a thread running (a fork would not copy it) the functions run here."""
    import subprocess
    import sys
    script = """
import os, threading
from tlpgen import InputError
from tlpgen.files import FigureProcess
from tests.figure_jobs import die, pid_and, refuse
with FigureProcess() as drawing:
    for x in (1, 2, 3):
        drawing.submit(pid_and, x)
    answers = drawing.results()
assert [x for _, x in answers] == [1, 2, 3] and os.getpid() not in {pid for pid, _ in answers}, answers
for fn, kind, text in ((refuse, InputError, "figure: 7"), (die, RuntimeError, "exit code 3")):
    with FigureProcess() as drawing:
        drawing.submit(fn, 7)
        try:
            drawing.results()
            raise SystemExit("no exception")
        except kind as exc:
            assert text in str(exc), exc
stop = threading.Event()
worker = threading.Thread(target=stop.wait)
worker.start()
with FigureProcess() as drawing:
    drawing.submit(pid_and, 5)
    assert drawing.results() == [(os.getpid(), 5)]
stop.set()
worker.join()
print("ok")
"""
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=root)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


def test_design_check_of_a_folder_without_a_sweep_is_one_line(tmp_path, capsys):
    from tlpgen.cli import main
    assert main(["design-check", str(tmp_path)]) == 2
    assert "sweep.json" in capsys.readouterr().err


def _gentle(tmp_path, name="g", criteria=None, **case):
    """A sweep of model 1 in a gentle sea (2 seeds of 120 s, layer C) run into tmp_path / name."""
    from tlpgen.cli import main
    body = {"name": name, "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}, "seed": s, "window": 120, **case}
                     for s in (1, 2)]}
    if criteria is not None:
        body["criteria"] = criteria
    path = _sweep(tmp_path, body, f"{name}.yaml")
    assert main(["sweep", str(path), "--out", str(tmp_path / name), "--workers", "1"]) == 0
    return path


def test_a_criterion_not_assessed_makes_the_verdict_incomplete_not_a_pass(tmp_path, capsys):
    """Default criteria give no MBL: strength cannot be judged, so a design that passes the rest is
    INCOMPLETE (exit 4, the console naming what is missing), never PASS."""
    from tlpgen.cli import main
    _gentle(tmp_path)
    capsys.readouterr()
    assert main(["design-check", str(tmp_path / "g")]) == 4
    out = capsys.readouterr().out
    assert "INCOMPLETE" in out and "not assessed: tendon_strength" in out and "mbl" in out


def test_design_check_reads_the_case_files_not_a_stale_or_edited_table(tmp_path, capsys):
    """The verdict is built from the case files of the sweep's ids, each against its digest: a
    results table with rows cut, or left by another sweep, changes nothing; a case file missing or
    damaged is one line and exit 2, naming it; a sweep --force into another sweep's folder
    removes its tables before running."""
    import shutil
    import pyarrow.parquet as pq
    from tlpgen.cli import main
    path = _gentle(tmp_path, criteria={"tendon_strength": False, "fatigue": False})
    out = tmp_path / "g"
    capsys.readouterr()
    assert main(["design-check", str(out), "--json"]) == 0
    want = json.loads(capsys.readouterr().out)
    table = pq.read_table(out / "results.parquet")
    pq.write_table(table.slice(0, 1), out / "results.parquet")          # a row cut from the table
    assert main(["design-check", str(out), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["cases"] == want["cases"] == 2 and got["designs"] == want["designs"]
    case = sorted((out / "cases").glob("*.json"))[0]
    text = case.read_text()
    case.write_text(text[:200])                                          # a damaged case file
    assert main(["design-check", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and case.stem in err[0] and "damaged" in err[0]
    case.unlink()                                                        # a missing one
    assert main(["design-check", str(out)]) == 2
    assert "no case file" in capsys.readouterr().err
    shutil.copy(out / "results.parquet", tmp_path / "old.parquet")
    body = yaml.safe_load(path.read_text())
    body["name"] = "other"
    body["list"][0]["window"] = 150
    other = _sweep(tmp_path, body, "other.yaml")
    from tlpgen.sweeps import store
    from tlpgen.sweeps.spec import load
    assert not (out / "DESIGN_CHECK.md").exists()                       # a refused check leaves no old verdict
    (out / "DESIGN_CHECK.md").write_text("old verdict")
    store.prepare(out, load(other), force=True)                          # as `sweep --force` does before any run
    assert not (out / "results.parquet").exists() and not (out / "results.csv").exists()
    assert not (out / "DESIGN_CHECK.md").exists() and not (out / "design_check.json").exists()
    state = json.loads((out / "sweep.json").read_text())
    state["ids"] = state["ids"][:1]                                      # a state edited by hand
    (out / "sweep.json").write_text(json.dumps(state))
    assert main(["design-check", str(out)]) == 2
    assert "sweep.json: does not match what the sweep wrote" in capsys.readouterr().err


def test_cases_that_differ_in_more_than_their_seeds_are_not_pooled(tmp_path, capsys):
    """Seeds of one condition form a group; two turbulence intensities (or windows) are two groups."""
    from tlpgen.cli import main
    from tlpgen.verdict.check import check
    body = {"name": "ti", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "criteria": {"tendon_strength": False, "fatigue": False},
            "grid": {"sea": [{"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}], "wind_speed": [11.0],
                     "turbulence_intensity": [0.05, 0.2], "window": [120, 150], "seed": [1, 2]}}
    assert main(["sweep", str(_sweep(tmp_path, body, "ti.yaml")), "--out", str(tmp_path / "ti"), "--workers", "2"]) == 0
    from tlpgen.verdict import report
    verdict = check(tmp_path / "ti")
    groups = verdict["designs"][0]["dlcs"]["sweep"]["groups"]
    assert len(groups) == 4 and all(g["seeds"] == 2 for g in groups)
    written = report.write(verdict, tmp_path / "ti")       # one wind speed: no plot against it (and no crash)
    assert (tmp_path / "ti" / "design_check_utilisation.png") in written
    assert (tmp_path / "ti" / "design_check_tension.png") not in written


def test_the_rayleigh_method_converts_the_duration():
    """Rayleigh's MPM over 3 windows is mean + sigma sqrt(2 ln 3N), larger than over one."""
    from tlpgen.verdict.check import characteristic
    rows = [dict(case="a", x_raw_N=10.0, x_mpm_N=9.0, window_s=3600.0)]
    details = {"a": {"mpm": {"x": {"mean": 5.0, "sigma": 1.0, "crossings": 400}}}}
    one = characteristic(rows, details, "x", "N", {"method": "rayleigh", "target_s": None})
    three = characteristic(rows, details, "x", "N", {"method": "rayleigh", "target_s": 10800.0})
    assert one["value"] == pytest.approx(5.0 + math.sqrt(2 * math.log(400)))
    assert three["value"] == pytest.approx(5.0 + math.sqrt(2 * math.log(1200)))


def test_a_fatigue_dlc_is_judged_by_fatigue_and_slack_and_part_of_its_bins_passes_nothing(tmp_path, capsys):
    """DLC 1.2 over one of the table's two bins (60 % of the operating time), run twice (two
    windows: the bin counts once): its groups carry slack alone, no ultimate criterion (PSF 1.0),
    which are then not assessed; fatigue over part of the bins is not assessed either, so the
    verdict is INCOMPLETE, not PASS (exit 4)."""
    from tlpgen.cli import main
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(TABLE))
    body = {"name": "f", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "dlc": {"metocean": "m.yaml", "window": 120, "cases": [{"dlc": "1.2", "seeds": 1, "wind_speeds": [8.0]},
                                                                   {"dlc": "1.2", "seeds": 1, "wind_speeds": [8.0],
                                                                    "window": 150}]},
            "criteria": {"tendon_strength": False,
                         "fatigue": {"sn_curve": {"curve": "D-seawater-cp", "area": 1.0}}}}   # a thick tendon: low stress
    assert main(["sweep", str(_sweep(tmp_path, body, "f.yaml")), "--out", str(tmp_path / "f"), "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["design-check", str(tmp_path / "f"), "--json"]) == 4
    v = json.loads(capsys.readouterr().out)
    d = v["designs"][0]
    assert list(d["dlcs"]["1.2"]["worst"]) == ["slack"] and len(d["dlcs"]["1.2"]["groups"]) == 2
    assert d["fatigue"]["passed"] is None and "60 %" in d["fatigue"]["note"] and d["fatigue"]["covered"] == 0.6
    assert any(item.startswith("tendon_min_tension (no ultimate case") for item in d["not_assessed"])
    assert d["verdict"] == v["verdict"] == "INCOMPLETE"


@pytest.mark.parametrize("section, msg", [({"slack": {"limit": "lots"}}, "criteria.slack.limit"),
                                           ({"pitch": {"limit_deg": -1}}, "criteria.pitch.limit_deg"),
                                           ({"fatigue": {"sn_curve": {"area": 0.1}}}, "criteria.fatigue.sn_curve"),
                                           ("all", "criteria: must be a mapping")])
def test_criteria_in_the_sweep_state_are_checked_again_when_judged(tmp_path, capsys, section, msg):
    """design-check parses the sweep state's criteria as the sweep file's: one edited there (its
    digest recomputed, so that it reads as the sweep's own) is one line and exit 2, not a crash."""
    from tlpgen.cli import main
    from tlpgen.sweeps.store import _digest
    _gentle(tmp_path)
    path = tmp_path / "g" / "sweep.json"
    state = json.loads(path.read_text())
    state["criteria_section"] = section
    content = {k: v for k, v in state.items() if k != "sha256"}
    path.write_text(json.dumps({**content, "sha256": _digest(content)}))
    capsys.readouterr()
    assert main(["design-check", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "sweep.json" in err and len(err.splitlines()) == 1


def test_a_new_sn_curve_needs_no_new_run(tmp_path, capsys):
    """The runs keep their rainflow cycles; design-check applies the criteria's S-N curve of the
    day: a 10x smaller tendon area, given after the sweep ran, reruns no case and raises the
    lifetime damage (stress 10x: at least 10^3 on the curve's lower slope m = 3 ... 5)."""
    from tlpgen.cli import main
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(TABLE))
    body = {"name": "sn", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "dlc": {"metocean": "m.yaml", "window": 120, "cases": [{"dlc": "1.2", "seeds": 1}]},
            "criteria": {"fatigue": {"sn_curve": {"curve": "D-seawater-cp", "area": 0.5}}}}
    damage = []
    for area in (0.5, 0.05):
        body["criteria"]["fatigue"]["sn_curve"]["area"] = area
        assert main(["sweep", str(_sweep(tmp_path, body, "sn.yaml")), "--out", str(tmp_path / "sn"),
                     "--workers", "1"]) == 0
        out = capsys.readouterr().out
        main(["design-check", str(tmp_path / "sn"), "--json"])
        damage.append(json.loads(capsys.readouterr().out)["designs"][0]["fatigue"]["damage"])
    assert "0 run now" in out and damage[1] >= 1e3 * damage[0] > 0


def test_design_check_of_a_list_whose_designs_set_different_fields(tmp_path, capsys):
    """A design list may set different fields, and values that differ in the 6th digit: each is a
    design of its own, and the designs map draws those that set its fields (a review's crash)."""
    from tlpgen.cli import main
    body = {"name": "m", "platforms": ["model1"], "run": {"dt": 0.1, "layer": "C"},
            "list": [{"sea": {"WaveMod": 2, "WaveHs": 1.0, "WaveTp": 8.0}, "window": 60}],
            "design": {"list": [{"pretension": 5.0e6}, {"pretension": 5.00001e6}, {"tether_ea": 2.0e9}]},
            "criteria": {"tendon_strength": False, "fatigue": False}}
    assert main(["sweep", str(_sweep(tmp_path, body)), "--out", str(tmp_path / "m"), "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["design-check", str(tmp_path / "m"), "--json"]) in (0, 4)
    assert len(json.loads(capsys.readouterr().out)["designs"]) == 3
    assert (tmp_path / "m" / "DESIGN_CHECK.md").is_file()      # no design sets both fields: no map, no crash
    # the sweep's report plots against the design variables, and pools no seeds across designs
    assert main(["sweep-report", str(tmp_path / "m")]) == 0
    text = (tmp_path / "m" / "REPORT.md").read_text()
    assert "swept: pretension, tether_ea" in text


def test_dlc_wind_speeds_that_are_not_numbers_are_bad_input():
    from tlpgen.sweeps.dlc import _bins
    with pytest.raises(InputError, match=r"cases\[0\]\.wind_speeds: \[11\.0\] is not a number"):
        _bins({"bins": [{"wind_speed": 11.0}]}, [[11.0]], "dlc.cases[0]")


def test_a_first_seed_whose_last_seed_is_past_the_range_is_refused_naming_it(tmp_path):
    from tlpgen.sweeps.dlc import expand
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(TABLE))
    with pytest.raises(InputError, match=r"first_seed = 4294967295: with 3 seeds the last would be 4294967297"):
        expand({"metocean": "m.yaml", "cases": [{"dlc": "1.2", "seeds": 3, "first_seed": 2 ** 32 - 1}]}, "dlc", tmp_path)


def test_the_design_checks_lines_say_one_case_in_the_singular():
    """tlpgen.tables.design_check: '(1 case)' and '1 case did not finish', '2 cases' for two."""
    from tlpgen import tables
    for n, said in ((1, "1 case"), (2, "2 cases")):
        design = {"design": "d", "passed": False, "verdict": "fail", "governing": None,
                  "problems": ["p"] * n, "not_assessed": []}
        lines = tables.design_check({"sweep": "s", "cases": n, "verdict": "fail", "designs": [design]})
        assert lines[0].startswith(f"design check of s ({said}): fail, 0 of 1 designs pass"), lines[0]
        assert lines[1] == f"  d: fail: no criterion assessed; {said} did not finish", lines[1]
