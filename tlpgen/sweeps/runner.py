"""Running a sweep's cases through a ``concurrent.futures.Executor`` (a local thread pool by
default, a Dask cluster with the ``dask`` extra), one row of results per case, into its folder
(tlpgen.sweeps.store): a rerun skips exactly the finished cases whose inputs are unchanged."""
from __future__ import annotations

import contextlib
import json
import os
import time
from concurrent.futures import Executor, ThreadPoolExecutor, as_completed
from pathlib import Path

from .. import interrupt
from ..display import counted
from ..errors import InputError, check_integer
from ..files import safe_name
from . import store
from .spec import build_case, load, parse, record_key

DASK_TIMEOUT = 10.0   # s a Dask scheduler has to answer
# The statistics of a row (tlpgen.statistics.summary) and their columns' units
DOF_STATS = ("max", "min", "mean", "std", "significant", "harmonic")


def run_case(cid: str, case: dict, record: dict | None, settings, options, timeseries: bool = False,
             infeasible: str | None = None) -> dict:
    """Run one case, ``cid`` its id (a pure function of its definition, its platform's record and
    the settings: the same numbers on any worker). Returns {"row": the table row, "out": the .out
    text (bytes) or None, "detail": the verdict's cluster peaks or None}; a failure is a row with
    its status and message; an infeasible design (``record`` None, ``infeasible`` the reason) a
    row with status infeasible."""
    import dataclasses
    from ..kinematics import GridSpec
    from ..sim import simulate
    row = {"case": cid, "platform": str(case.get("platform"))}
    row.update(labels(case))
    t0 = time.perf_counter()
    if record is None:
        row.update(status="infeasible", message=infeasible, wall_time_s=0.0)
        return {"row": row, "out": None, "detail": None}
    try:
        platform, load_case = build_case(case, record)
        row.update(inputs(case, load_case))
        if "run_duration" in case:         # a window of statistics after the ramp (check_cases)
            settings = dataclasses.replace(settings, duration=case["run_duration"])
        # one FFT thread for a grid's set-up: the sweep runs its cases side by side
        res = simulate(platform, load_case, settings, options, grid=GridSpec(threads=1))
    except InputError as exc:
        row.update(status="error", message=str(exc), wall_time_s=time.perf_counter() - t0)
        return {"row": row, "out": None, "detail": None}
    row.update(status="ok" if res.ok else "failed", message=res.message, wall_time_s=time.perf_counter() - t0)
    t1 = time.perf_counter()
    stats, detail = statistics(res)
    row.update(stats, post_time_s=time.perf_counter() - t1)
    out = None
    if timeseries and len(res.t):
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            path = res.write(Path(tmp) / cid, ["out"])[0]
            out = path.read_bytes()
    return {"row": row, "out": out, "detail": detail}


def labels(case: dict) -> dict:
    """A case's design values (``design_<field>``) and DLC (dlc, dlc_kind, dlc_group,
    safety_factor, probability) as columns, and its statistics window (window_s)."""
    row = {f"design_{k}": v for k, v in (case.get("design") or {}).items()}
    if case.get("dlc"):
        d = case["dlc"]
        row.update(dlc=d["label"], dlc_kind=d["kind"], dlc_group=d["group"], safety_factor=d["safety_factor"],
                   probability=d["probability"])
    if "window" in case:
        row["window_s"] = case["window"]
    return row


def check_cases(sweep: dict) -> float:
    """Every case of a sweep checked as :func:`tlpgen.simulate` checks a run (tlpgen.sim.check_run:
    the output's memory, dt against the natural and the wave periods, the sea's steepness and
    band), before any case runs: one it would refuse is refused now, naming the case. Cases that
    differ only in their seeds or wind share one check. Returns the work of all the cases, s on
    one core, at least (tlpgen.budget: their right-hand sides at each sea's measured cost)."""
    from ..budget import rhs_cost
    from ..compiled import CompiledModel, Handle
    from ..params import Platform
    from ..kinematics import GRID_MIN_COMPONENTS
    from ..sim import check_run, default_ramp, largest_step, rhs_count, uses_grid
    from ..statistics import statistics_start
    import dataclasses
    models, checked, work = {}, {}, 0.0
    for i, case in enumerate(sweep["cases"]):
        where = f"{sweep['name']} case {i + 1}"
        rkey = record_key(case)
        if rkey in sweep["infeasible"]:
            continue
        try:
            if rkey not in models:
                platform = Platform.from_dict(sweep["records"][rkey], source=f"platform {rkey}")
                models[rkey] = CompiledModel(platform, None, sweep["options"], 0.0, sweep["settings"].backend)
            model = models[rkey]
            settings = sweep["settings"]
            if "window" in case:            # the run: the statistics start and the window after it
                ramp = default_ramp(model.natural_periods()) if settings.ramp is None else settings.ramp
                case["run_duration"] = statistics_start(ramp) + case["window"]
                settings = dataclasses.replace(settings, duration=case["run_duration"])
            _, load_case = build_case(case, sweep["records"][rkey], model.platform)
            sea = {k: v for k, v in (case.get("sea") or {}).items() if k != "WaveSeed"}
            key = json.dumps([rkey, sea, load_case.wave_height, load_case.wave_period, settings.duration],
                             sort_keys=True, default=str)
            if key not in checked:
                n, periods, (components, _, record) = check_run(model, load_case, settings)
                # a grid's right-hand side costs about what a few components summed directly do
                sample = components[:GRID_MIN_COMPONENTS] if uses_grid(settings.kinematics, components,
                                                                       record) else components
                cost = rhs_cost(Handle(model.lib, model.run_config(sample)))
                checked[key] = rhs_count(settings, n, largest_step(components, periods)) * cost
                ramp = default_ramp(periods) if settings.ramp is None else settings.ramp
                if not settings.duration > statistics_start(ramp):
                    raise InputError(f"duration = {settings.duration:g} s: the statistics of "
                                     f"{model.platform.name} start at {statistics_start(ramp):g} s (the later of "
                                     "100 s and the wave ramp), so the case would have none: a longer duration, or "
                                     "a shorter ramp")
            work += checked[key]
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
    return work


def run_cases(jobs: list, settings, options, timeseries: bool = False) -> list:
    """:func:`run_case` of each (id, case, platform record or None, the reason it is infeasible
    or None): one task of a sweep."""
    return [run_case(cid, c, record, settings, options, timeseries, why) for cid, c, record, why in jobs]


def cases_per_task(n: int, workers: int | None) -> int:
    """Cases per task for ``n`` cases on ``workers`` (None: not known, 1 case a task): about four
    tasks per worker, at most 8 cases, so that a cluster's cost per task (about 10 ms on a 2-core
    LocalCluster, make bench) is spread over several cases and the load stays balanced."""
    return max(1, min(8, n // (4 * workers))) if workers else 1


def inputs(case: dict, load_case) -> dict:
    """The case's inputs as flat columns, each the value the run used (a key the case leaves out
    gets the load case's default): wind_speed_m_s, turbulence_intensity, roughness_m,
    heading_deg, seed, and the sea's SeaState names (sea_WaveMod, sea_WaveHs_m, ...)."""
    row = {"wind_speed_m_s": load_case.wind_speed, "turbulence_intensity": load_case.turbulence_intensity,
           "roughness_m": load_case.roughness, "heading_deg": load_case.heading, "seed": load_case.seed}
    sea = dict(case.get("sea") or {"WaveMod": 1, "WaveHs": load_case.wave_height, "WaveTp": load_case.wave_period})
    for key, value in sea.items():
        name = f"sea_{key}" + {"WaveHs": "_m", "WaveTp": "_s", "WaveDir": "_deg"}.get(key, "")
        row[name] = json.dumps(value) if isinstance(value, (list, dict)) else value
    return row


def statistics(res):
    """(a result's figures for its row, the verdict's detail or None), each column named with its
    unit: per DOF max, min, mean, std, 4 sigma and the regular wave's harmonic (m, or rad for
    pitch); tensions (N), slack fraction and events, accelerations (m/s^2), the max and min of
    each channel the contract marks for the table, over the summary's statistics window; and the
    verdict's measures (tlpgen.verdict.measures: extremes raw and Rayleigh, snaps, the DELs and
    the rainflow cycles), none of which depends on the criteria (design-check applies them)."""
    from ..contract import contract
    from ..verdict.measures import measures
    s = res.summary()
    row = {"t_cut_s": s["t_cut_s"], "n_rhs": res.stats["n_rhs"]}
    units = contract().states.units
    for dof in ("surge", "heave", "pitch"):
        if dof in s:
            for key in DOF_STATS:
                row[f"{dof}_{key}_{units[dof]}"] = s[dof][key]
    detail = None
    if "tension" in s:
        ten = s["tension"]
        row.update(tension_max_N=ten["max"], tension_min_N=ten["min"], slack_fraction=ten["slack_fraction"],
                   slack_events_legs=ten["slack_events_legs"], slack_events_tethers=ten["slack_events_tethers"],
                   max_horizontal_acceleration_m_s2=s["max_horizontal_acceleration"],
                   max_horizontal_acceleration_nacelle_m_s2=s["max_horizontal_acceleration_nacelle"],
                   pretension_N=res.platform.derived.T0, water_depth_m=res.platform.site.water_depth)
        slots, sel = contract().channels, res.t >= s["t_cut_s"]
        for name in slots.in_table:         # the channels the contract puts in the table: max and min
            tag, x = slots.units[name].replace("/", "_").replace("^", "").replace(" ", "_"), res.channel(name)[sel]
            row.update({f"{name}_max_{tag}": float(x.max()), f"{name}_min_{tag}": float(x.min())})
        extra, detail = measures(res, s["t_cut_s"])
        row.update(extra)
    return row, detail


@contextlib.contextmanager
def dask_executor(address: str, workers: int):
    """(an Executor, the cluster's threads) on a Dask distributed scheduler at ``address``, or
    ``local``: a LocalCluster of ``workers`` single-threaded worker processes (the ``dask``
    extra); the client, and a local cluster, closed when the block ends. The process's
    environment is restored then: a LocalCluster writes its workers' variables into it
    (MALLOC_TRIM_THRESHOLD_=65536, OMP_NUM_THREADS=1 ...), which every process started later would
    inherit (a sweep started after one ran its cases' statistics 2.5 times slower: make bench)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InputError("--dask: needs the dask extra: pip install 'tlpgen[dask]'") from None
    before = dict(os.environ)
    cluster = None
    try:
        if address == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        try:
            client = Client(cluster if cluster is not None else address, timeout=DASK_TIMEOUT)
        except Exception as exc:       # a bad address: Dask raises OSError, TimeoutError or ValueError
            raise InputError(f"--dask {address}: no Dask scheduler answered there within {DASK_TIMEOUT:g} s "
                             f"({type(exc).__name__}: {str(exc).splitlines()[0][:100] if str(exc) else 'no answer'}); "
                             "give its tcp://HOST:PORT, or 'local'") from None
        try:
            yield client.get_executor(), sum(client.nthreads().values()) or None
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()
        os.environ.clear()
        os.environ.update(before)


def run_sweep(sweep: dict, out, executor: Executor | None = None, workers: int | None = None, force: bool = False,
              progress: bool = True) -> dict:
    """Run a sweep (tlpgen.sweeps.load's) into the folder ``out``: the cases not already finished
    there with these inputs (a case that failed is run again), through ``executor`` (None: a
    thread pool of ``workers``, default the CPUs; given, its ``workers`` sets how many cases go in
    one task, :func:`cases_per_task`). Returns dict(rows (in the sweep's order), ran, skipped,
    changed (the cases whose id differs from the last run's at the same place: an input, a file,
    a setting or the model changed), table paths)."""
    from ..progress import Progress
    out = Path(out)
    work = check_cases(sweep)
    done, before = store.prepare(out, sweep, force)
    timeseries, ids = "timeseries" in sweep["outputs"], sweep["ids"]
    todo = [(cid, c, sweep["records"].get(record_key(c)), sweep["infeasible"].get(record_key(c)))
            for cid, c in zip(ids, sweep["cases"]) if cid not in done]
    changed = sum(1 for i, cid in enumerate(ids) if before and i < len(before) and before[i] != cid)
    own = executor is None
    if own:
        workers = workers or os.cpu_count() or 1
        executor = ThreadPoolExecutor(max_workers=workers)
    k = cases_per_task(len(todo), workers)
    if progress:
        import sys
        from ..budget import duration_text
        used = min(workers, len(todo)) if workers else None      # a case runs on one worker
        left = work * len(todo) / max(len(ids), 1) / (used or 1)
        print(f"tlpgen: sweep {sweep['name']}: {counted(len(ids), 'case')}, {len(ids) - len(todo)} finished before, "
              + (f"{len(todo)} to run on {counted(used, 'worker') if workers else 'the cluster'}: at least "
                 f"{duration_text(left)} of integration" if todo else "nothing to run"), file=sys.stderr, flush=True)
    bar = Progress(len(ids), "cases", done=len(ids) - len(todo), quiet=not progress)
    try:
        with interrupt.stopping():       # Ctrl-C: the running cases stop at their next step
            futures = [executor.submit(run_cases, todo[i:i + k], sweep["settings"], sweep["options"], timeseries)
                       for i in range(0, len(todo), k)]
            for fut in as_completed(futures):
                for result in fut.result():
                    store.save_case(out, result)
                    row = result["row"]
                    done[row["case"]] = row
                    bar.step(f"{row['case']} {row['status']} {row['wall_time_s']:.2f} s")
    finally:
        bar.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
        interrupt.stopping.done()
    rows = [done[cid] for cid in ids]
    return dict(rows=rows, ran=len(todo), skipped=len(ids) - len(todo), changed=changed,
                tables=store.write_tables(rows, out))


def sweep(definition, out=None, workers: int | None = None, dask: str | None = None, force: bool = False,
          progress: bool = True) -> dict:
    """Run a sweep from Python: ``definition`` a sweep file's path or its mapping; ``out`` the
    folder (None: out/sweeps/<name>); ``dask``: a scheduler's address or "local". See
    :func:`run_sweep` for what it returns."""
    if workers is not None:
        workers = check_integer("workers", workers, 1, 1024, "or None: the CPUs")
    spec = load(definition) if isinstance(definition, (str, Path)) else parse(definition)
    from ..files import output_dir
    out = output_dir(out) if out is not None else Path("out") / "sweeps" / safe_name(spec["name"])
    if dask is not None and not str(dask).strip():
        raise InputError("--dask '': give a scheduler's address (tcp://HOST:PORT) or 'local'")
    if dask is not None:
        with dask_executor(dask, workers or os.cpu_count() or 1) as (executor, slots):
            return run_sweep(spec, out, executor, slots, force=force, progress=progress)
    return run_sweep(spec, out, workers=workers, force=force, progress=progress)
