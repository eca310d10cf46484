"""A sweep's output folder: its state (the definition's hash and the case ids of the last run), a
file per finished case (``cases/<id>.json``, written whole, with a digest of its row, so that a
file changed by hand is run again, not trusted), its time series, and the tables assembled from
the cases (``results.parquet``, ``results.csv``). Its subfolders are its own (a link there is
refused: nothing is written or removed through one)."""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

from ..display import counted
from ..errors import InputError
from ..files import (atomic, atomic_write, output_dir, own_folder, read_bytes, read_text, remove_files, remove_named,
                     remove_stale)

STATE_FILE = "sweep.json"
TABLES = ("results.parquet", "results.csv")
STATE_LIMIT = 16 * 2 ** 20     # bytes of a state or case file: far above what the tool writes


def _digest(row: dict) -> str:
    return hashlib.sha256(json.dumps(row, sort_keys=True).encode()).hexdigest()


def prepare(out: Path, sweep: dict, force: bool = False):
    """The output folder, created and checked: a folder of another sweep (another definition)
    is refused unless ``force`` (which clears its cases); stale temporary files of a killed run
    are removed. Returns (the finished cases' rows by id, of this sweep's cases and with status
    ok: a failure is run again; the ids of the last run into this folder, or None)."""
    out = output_dir(out)
    own_folder(out / "cases", "the sweep's folder")
    own_folder(out / "timeseries", "the sweep's folder")
    state = out / STATE_FILE
    want, before = sweep["hash"], None
    if state.exists() or state.is_symlink():
        try:
            old = json.loads(read_text(state, "sweep state", STATE_LIMIT))
            have, before = old.get("hash"), old.get("ids")
        except (InputError, ValueError, AttributeError):
            have = None
        if have != want:
            if not force:
                what = f"another sweep (definition {have})" if have else "a sweep state it cannot read"
                raise InputError(f"--out {out}: holds {what}, this one's is {want}; use another folder, or --force "
                                 "to replace it")
            remove_files(out / "cases", ".json")
            remove_files(out / "timeseries", ".out")
            remove_named(out, TABLES)            # the other sweep's tables: stale until this one writes its own
            before = None
    # the criteria as the file gave them: design-check checks them again, as it would the file's
    content = {"hash": want, "name": sweep["name"], "cases": len(sweep["cases"]), "ids": sweep["ids"],
               "criteria_section": sweep.get("criteria_section")}
    atomic_write(state, json.dumps({**content, "sha256": _digest(content)}, indent=1).encode())
    from ..verdict.report import VERDICT_FILES
    remove_named(out, VERDICT_FILES)         # a verdict of the cases as they were is not this run's
    for folder in (out, out / "cases", out / "timeseries"):
        remove_stale(folder)
    done, changed_by_hand = {}, []
    for cid in dict.fromkeys(sweep["ids"]):
        f = out / "cases" / f"{cid}.json"
        if not (f.exists() or f.is_symlink()):
            continue
        try:
            stored = json.loads(read_text(f, "case file", STATE_LIMIT))
            row = stored["row"]
            ok = stored["sha256"] == _digest(row) and row.get("case") == cid
        except (InputError, ValueError, KeyError, TypeError, AttributeError):
            ok, row = False, None             # unreadable or foreign: run it again
        if not ok:
            changed_by_hand.append(cid)
        elif row.get("status") == "ok":
            done[cid] = row                   # a case that failed is run again
    if changed_by_hand:
        one = len(changed_by_hand) == 1
        print(f"tlpgen: warning: {counted(len(changed_by_hand), 'case file')} in {out / 'cases'} "
              f"{'does' if one else 'do'} not match what the sweep wrote "
              f"(changed by hand, or not its own: {', '.join(changed_by_hand[:3])}{' ...' if len(changed_by_hand) > 3 else ''}); "
              f"{'that case runs' if one else 'those cases run'} again", file=sys.stderr)
    return done, before


def save_case(out: Path, result: dict):
    """A finished case's row (and its .out, if it has one), each written whole."""
    row, detail = result["row"], result.get("detail")
    if result["out"] is not None:
        atomic_write(Path(out) / "timeseries" / f"{row['case']}.out", result["out"])
    atomic_write(Path(out) / "cases" / f"{row['case']}.json", json.dumps(
        {"row": row, "sha256": _digest(row), "detail": detail, "detail_sha256": _digest(detail)}).encode())


def read_cases(out, ids) -> tuple:
    """The cases ``ids`` of a sweep folder from their case files, each checked against its digests:
    (rows in the order of ids, details by id (the verdict's cluster peaks, Rayleigh terms, span),
    problems: one line per case whose file is missing, unreadable, foreign or changed by hand)."""
    rows, details, problems = [], {}, []
    for cid in dict.fromkeys(ids):
        f = Path(out) / "cases" / f"{cid}.json"
        if not (f.exists() or f.is_symlink()):
            problems.append(f"case {cid}: no case file (the sweep has not run it)")
            continue
        try:
            stored = json.loads(read_text(f, "case file", STATE_LIMIT))
            row, detail = stored["row"], stored.get("detail")
            ok = stored["sha256"] == _digest(row) and row.get("case") == cid and (
                detail is None or stored.get("detail_sha256") == _digest(detail))
        except (InputError, ValueError, KeyError, TypeError, AttributeError):
            ok = False
        if not ok:
            problems.append(f"case {cid}: its case file is damaged or not the sweep's own")
            continue
        rows.append(row)
        if detail is not None:
            details[cid] = detail
    return rows, details, problems


def read_state(out) -> dict:
    """A sweep folder's state (sweep.json: its definition's hash, name, case ids, criteria)."""
    path = Path(out) / STATE_FILE
    if Path(out).exists() and not Path(out).is_dir():
        raise InputError(f"{out}: is a file, not a sweep's folder")
    if not (path.exists() or path.is_symlink()):
        raise InputError(f"{out}: no {STATE_FILE} (run `tlpgen sweep` into it first)")
    try:
        state = json.loads(read_text(path, "sweep state", STATE_LIMIT))
    except ValueError:
        raise InputError(f"sweep state {path}: is not one tlpgen wrote") from None
    if not isinstance(state, dict) or not isinstance(state.get("ids"), list):
        raise InputError(f"sweep state {path}: is not one tlpgen wrote")
    content = {k: v for k, v in state.items() if k != "sha256"}
    if state.get("sha256") != _digest(content) or len(state["ids"]) != state.get("cases"):
        raise InputError(f"sweep state {path}: does not match what the sweep wrote (changed by hand, or written by an "
                         "older tlpgen): run `tlpgen sweep` with its file into this folder again (it reruns no finished "
                         "case)")
    return state


def write_tables(rows, out: Path):
    """results.parquet (pyarrow) and results.csv, one row per case in the sweep's order."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq
    columns = list(dict.fromkeys(k for r in rows for k in r))
    data = {k: [r.get(k) for r in rows] for k in columns}
    table = pa.table({k: _column(v) for k, v in data.items()})
    paths = [out / name for name in TABLES]
    for path, write in zip(paths, (pq.write_table, pacsv.write_csv)):
        with atomic(path) as fh:
            write(table, fh)
    return paths


TABLE_LIMIT = 2 ** 30     # bytes of a results.parquet read back


def _column(values):
    """A table column of a row key's values; values no single Arrow type holds (an integer past 64
    bits, numbers beside text) become their JSON text, so that the table is always written."""
    import pyarrow as pa
    if all(v is None for v in values):
        return pa.nulls(len(values))
    try:
        return pa.array(values, from_pandas=True)
    except (pa.ArrowException, OverflowError, TypeError, ValueError):
        return pa.array([None if v is None else v if isinstance(v, str) else json.dumps(v) for v in values])


def read_table(out) -> list:
    """The rows of a sweep's results.parquet (dicts); a missing, foreign or damaged table is
    refused naming it."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    path = Path(out) / "results.parquet"
    if not (path.exists() or path.is_symlink()):
        raise InputError(f"{out}: no results.parquet (run `tlpgen sweep` into it first)")
    try:
        rows = pq.read_table(pa.BufferReader(read_bytes(path, "sweep table", TABLE_LIMIT))).to_pylist()
    except (pa.ArrowException, OSError) as exc:
        raise InputError(f"sweep table {path}: is not a table tlpgen wrote ({str(exc).splitlines()[0][:120]})") from None
    if rows and not all(isinstance(r.get("case"), str) and isinstance(r.get("status"), str) for r in rows):
        raise InputError(f"sweep table {path}: is not a sweep's table (no case and status columns)")
    return rows
