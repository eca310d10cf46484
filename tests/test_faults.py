"""Faults: a damaged cached library, a build or a write killed halfway, processes sharing an empty
cache. Each time the next run succeeds and no file is left half-written."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import tlpgen.build as build
import tlpgen.errors

ROOT = Path(__file__).resolve().parent.parent


def _seeded_cache(tmp_path):
    """A private cache holding a copy of the good library and its digest."""
    good = build.library_path("sympy")
    cache = tmp_path / "cache"
    cache.mkdir()
    for f in (good, good.with_name(good.name + ".sha256")):
        shutil.copy(f, cache / f.name)
    return cache, cache / good.name


def _run(cache, *argv, timeout=600):
    env = {**os.environ, "TLPGEN_CACHE": str(cache)}
    return subprocess.run([sys.executable, "-m", "tlpgen", *argv], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("damage", ["truncate", "overwrite", "empty", "garbage", "no digest"])
def test_a_damaged_cached_library_is_rebuilt_not_loaded(tmp_path, monkeypatch, damage):
    """In-process, with the compiler replaced by a copy of the good library: the damaged file is
    never handed to the loader, the rebuild is announced, and the library then loads."""
    cache, lib = _seeded_cache(tmp_path)
    good_bytes = lib.read_bytes()
    if damage == "truncate":
        with open(lib, "r+b") as fh:
            fh.truncate(100000)
    elif damage == "overwrite":
        with open(lib, "r+b") as fh:
            fh.seek(5000)
            fh.write(b"\xde\xad\xbe\xef")
    elif damage == "empty":
        lib.write_bytes(b"")
    elif damage == "garbage":
        lib.write_bytes(os.urandom(4096))
    else:
        lib.with_name(lib.name + ".sha256").unlink()
    monkeypatch.setenv("TLPGEN_CACHE", str(cache))
    built = []

    def fake_compile(cc, vec_flags, vec_libs, sources, backend, target):
        built.append(target)
        target.write_bytes(good_bytes)
        target.with_name(target.name + ".sha256").write_text(build._digest(target) + "\n")
        return target
    monkeypatch.setattr(build, "_compile", fake_compile)
    assert not build.verified(lib)
    assert build.library_path("sympy") == lib and built == [lib]
    assert build.verified(lib)
    lib_obj = build.Library("sympy")          # loads, checks the hash and the struct layout
    assert lib_obj.path == lib


def test_a_truncated_library_end_to_end(tmp_path):
    """A real process on a truncated library: it says it rebuilds, and the run succeeds."""
    cache, lib = _seeded_cache(tmp_path)
    with open(lib, "r+b") as fh:
        fh.truncate(100000)
    proc = _run(cache, "sim", "--duration", "20", "--json")
    assert proc.returncode == 0, proc.stderr
    assert "does not match its digest" in proc.stderr and "Traceback" not in proc.stderr
    assert build.verified(lib)


# A build killed while the compiler runs: the process starts gcc as the build does, checks that
# it is running (poll() is None), writes a mark, then kills its whole process group, gcc included.
KILL_DURING_BUILD = r"""
import os, signal, subprocess, sys
import tlpgen.build as b
def run(cmd, **kw):
    gcc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=kw.get("cwd"))
    assert gcc.poll() is None
    open(sys.argv[1], "w").write(str(gcc.pid))
    os.killpg(0, signal.SIGKILL)
b.subprocess.run = run
b.library_path("sympy")
"""


def test_a_build_killed_halfway_leaves_a_cache_the_next_run_uses(tmp_path):
    cache, mark = tmp_path / "cache", tmp_path / "compiler_was_running"
    env = {**os.environ, "TLPGEN_CACHE": str(cache)}
    proc = subprocess.run([sys.executable, "-c", KILL_DURING_BUILD, str(mark)], cwd=ROOT, env=env,
                          capture_output=True, start_new_session=True, timeout=300)
    assert proc.returncode == -signal.SIGKILL and mark.exists()           # killed with the compiler running
    assert list(cache.glob("*.tmp.so"))                                    # its temporary is there...
    assert not [p for p in cache.glob("*.so") if not p.name.endswith(".tmp.so")]   # ...and nothing in place
    done = _run(cache, "sim", "--duration", "20", "--json")
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr


def test_four_processes_sharing_an_empty_cache(tmp_path):
    cache = tmp_path / "cache"
    env = {**os.environ, "TLPGEN_CACHE": str(cache)}
    procs = [subprocess.Popen([sys.executable, "-m", "tlpgen", "sim", "--duration", "20", "--json"], cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(4)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    assert all(json.loads(o[0])["status"] == "ok" for o in outs)
    libs = [p for p in cache.iterdir() if p.suffix == ".so"]
    assert len(libs) == 1 and build.verified(libs[0])
    assert not list(cache.glob("*.tmp*"))


# A write killed halfway: the first block of the .out reaches its temporary file, then the
# process kills itself (SIGKILL: no handler, no clean-up) before the second.
KILL_DURING_WRITE = r"""
import os, signal, sys
import tlpgen.writers as w
real = w._write_rows
def rows(fh, data, sep):
    fh.write(w.format_block(data[:w.BLOCK], sep))
    fh.flush()
    os.kill(os.getpid(), signal.SIGKILL)
w._write_rows = rows
from tlpgen.cli import main
main(sys.argv[1:])
"""


def test_a_write_killed_halfway_leaves_no_half_written_file(tmp_path):
    out = tmp_path / "out"
    args = ["sim", "--duration", "10800", "--out", str(out), "--no-plot", "--format", "out", "csv", "outb"]
    proc = subprocess.run([sys.executable, "-c", KILL_DURING_WRITE, *args], cwd=ROOT, capture_output=True, timeout=600)
    assert proc.returncode == -signal.SIGKILL
    partial = list(out.glob(".model1_lc2.out.*.tmp"))
    assert len(partial) == 1 and partial[0].stat().st_size > 0       # killed in the middle of writing the .out
    written = partial[0].stat().st_size
    assert not (out / "model1_lc2.out").exists()                      # and nothing half-written in place
    again = subprocess.run([sys.executable, "-m", "tlpgen", *args], cwd=ROOT, capture_output=True, text=True,
                           timeout=600)
    assert again.returncode == 0, again.stderr
    assert not list(out.glob(".*.tmp"))                 # the killed process's temporaries are gone
    from openfast_io.FAST_output_reader import FASTOutputFile
    assert FASTOutputFile(str(out / "model1_lc2.out")).data.shape[0] == 216001
    assert written < (out / "model1_lc2.out").stat().st_size / 2     # the kill did land mid-write


# -- Files that are not what they seem: every file the tool reads, given as each kind of thing
# that is not a regular file of sensible size, is refused at once with one line naming it (a
# reader that blocked on a FIFO or read /dev/zero would hang the test at its timeout).
def _not_a_file(path: Path, kind: str):
    """Make ``kind`` at ``path``."""
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "link to /dev/zero":
        path.symlink_to("/dev/zero")
    elif kind == "/dev/null":
        path.symlink_to("/dev/null")
    elif kind == "folder":
        path.mkdir()
    elif kind == "dangling link":
        path.symlink_to(path.parent / "nowhere")
    elif kind == "sparse 70 MiB":
        with open(path, "wb") as fh:
            fh.truncate(70 * 2 ** 20)
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 16)
    elif kind == "not UTF-8":
        path.write_bytes("omega S\n0.5 1\n\xe9t\xe9\n".encode("latin-1"))
    elif kind == "empty":
        path.write_bytes(b"")


NOT_FILES = ("fifo", "link to /dev/zero", "/dev/null", "folder", "dangling link", "sparse 70 MiB", "binary",
             "not UTF-8", "empty")
# what reads a file: (its file name, the command line with {f} for it)
READERS = {
    "platform": ("p.yaml", ["sim", "--model", "{f}", "--duration", "20"]),
    "sweep": ("s.yaml", ["sweep", "{f}", "--out", "{d}/sweep_out"]),
    "wind": ("w.csv", ["sim", "--wind-file", "{f}", "--duration", "20"]),
    "spectrum": ("spec.txt", ["sim", "--sea", "spectrum", "{f}", "--duration", "20"]),
    "elev": ("rec.Elev", ["sim", "--sea", "elev", "{f}", "--duration", "20"]),
    "sweep table": ("results.parquet", ["sweep-report", "{d}"]),
}


def test_every_reader_refuses_what_is_not_a_regular_file(tmp_path):
    from tests.attack import one_line, run_all
    cases = []
    for reader, (name, argv) in READERS.items():
        for i, kind in enumerate(NOT_FILES):
            d = tmp_path / f"{reader.replace(' ', '_')}_{i}"
            d.mkdir()
            _not_a_file(d / name, kind)
            cases.append(((reader, kind, name), [a.replace("{f}", str(d / name)).replace("{d}", str(d)) for a in argv]))
    results = run_all([argv for _, argv in cases], timeout=600)
    bad = [(what, code, err[-200:]) for (what, _), (code, err) in zip(cases, results)
           if code != 2 or not one_line(err) or what[2] not in err]
    assert not bad, "\n".join(map(str, bad))


@pytest.mark.parametrize("kind", ["fifo", "link to /dev/zero", "folder", "binary", "empty"])
def test_a_cached_library_that_is_not_a_library_is_rebuilt_or_refused(tmp_path, monkeypatch, kind):
    """The cached library's name taken by something else: never read as a library (a FIFO would
    hang, /dev/zero exhaust the memory); rebuilt in its place, or, for a folder that cannot be
    replaced, refused naming it."""
    cache, lib = _seeded_cache(tmp_path)
    good = lib.read_bytes()
    lib.unlink()
    _not_a_file(lib, kind)
    monkeypatch.setenv("TLPGEN_CACHE", str(cache))
    monkeypatch.setattr(build.subprocess, "run", lambda cmd, **kw: (Path(cmd[cmd.index("-o") + 1]).write_bytes(good),
                                                                     subprocess.CompletedProcess(cmd, 0, "", ""))[1])
    if kind == "folder":
        with pytest.raises(tlpgen.errors.BuildError, match="the library cannot be put in place"):
            build.library_path("sympy")
    else:
        assert build.library_path("sympy") == lib and build.verified(lib) and lib.is_file() and not lib.is_symlink()


# -- Writes: a link planted at any name a command writes is replaced, never written through; a
# folder of the tool's that is a link is refused; nothing outside --out changes.
def _plant(folder: Path, names, victim: Path):
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / name).symlink_to(victim)


WRITERS = {
    "sim": (["sim", "--duration", "150", "--sea", "jonswap", "--out", "{o}", "--format", "out", "outb", "csv"],
            ["model1_lc2_jonswap" + e for e in (".out", ".outb", ".csv", ".png", "_spectra.png", "_summary.json")]),
    "wind": (["wind", "--duration", "60", "--out", "{o}"], ["wind.csv", "wind.png"]),
    "rao": (["rao", "--linear-only", "--n", "3", "--out", "{o}"], ["rao_model1.csv", "rao_model1_dense.csv",
                                                                     "rao_model1.png"]),
    "sweep": (["sweep", "{s}", "--out", "{o}", "--force"], ["results.parquet", "results.csv", "sweep.json"]),
}


def test_a_link_planted_at_any_output_name_is_replaced_not_written_through(tmp_path):
    from tests.attack import run_all
    sweep_file = tmp_path / "one.yaml"
    sweep_file.write_text(json.dumps({"name": "one", "run": {"duration": 150, "dt": 0.1}, "list": [{"seed": 1}]}))
    victims, argvs = {}, []
    for command, (argv, names) in WRITERS.items():
        victim = tmp_path / f"victim_{command}"
        victim.write_text("precious")
        victims[command] = (victim, tmp_path / f"out_{command}", names)
        _plant(tmp_path / f"out_{command}", names, victim)
        argvs.append([a.replace("{o}", str(tmp_path / f"out_{command}")).replace("{s}", str(sweep_file)) for a in argv])
    results = run_all(argvs)
    for (command, (victim, out, names)), (code, err) in zip(victims.items(), results):
        assert code == 0, (command, err)
        assert victim.read_text() == "precious", command
        for name in names:
            assert (out / name).is_file() and not (out / name).is_symlink(), (command, name)


@pytest.mark.parametrize("folder", ["cases", "timeseries"])
@pytest.mark.parametrize("force", [False, True])
def test_a_sweep_folder_that_is_a_link_is_refused_and_nothing_is_deleted_through_it(tmp_path, folder, force):
    from tlpgen.cli import main
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "keep.json").write_text("{}")
    (elsewhere / "keep.out").write_text("x")
    out = tmp_path / "out"
    out.mkdir()
    (out / folder).symlink_to(elsewhere, target_is_directory=True)
    (out / "sweep.json").write_text(json.dumps({"hash": "another", "ids": []}))
    sweep_file = tmp_path / "one.yaml"
    sweep_file.write_text(json.dumps({"name": "one", "run": {"duration": 150, "dt": 0.1}, "list": [{"seed": 1}]}))
    assert main(["sweep", str(sweep_file), "--out", str(out)] + (["--force"] if force else [])) == 2
    assert sorted(p.name for p in elsewhere.iterdir()) == ["keep.json", "keep.out"]


def test_stale_temporaries_are_removed_and_links_among_them_are_not_followed(tmp_path):
    """What a killed writer left (a temporary of a dead process) goes at the next write; a live
    process's stays; a link at a temporary's name is neither followed nor its target removed."""
    from tlpgen.files import atomic_write
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    stale = tmp_path / f".a.csv.{dead}.0123abcd.tmp"
    stale.write_bytes(b"x" * 1000)
    live = tmp_path / f".a.csv.{os.getpid()}.89abcdef.tmp"
    live.write_bytes(b"mine")
    victim = tmp_path.parent / f"{tmp_path.name}_victim"
    victim.write_text("precious")
    link = tmp_path / f".a.csv.{dead}.deadbeef.tmp"
    link.symlink_to(victim)
    atomic_write(tmp_path / "a.csv", b"data")
    assert not stale.exists() and live.exists() and victim.read_text() == "precious"
    assert (tmp_path / "a.csv").read_bytes() == b"data"


# -- Interrupts: the process's stop flag ends every integration at its next step, and the caller
# never returns while C still works on its arrays, wherever the interrupt lands.
INTERRUPT_RACES = r"""
import os, signal, threading
import tlpgen.interrupt as interrupt
state = {}
def fn():                        # stands for the C integration: works until the stop flag is raised
    state["began"] = True
    os.kill(os.getpid(), signal.SIGINT) if state["where"] == "running" else None
    for _ in range(10 ** 8):
        if interrupt.STOP[0]:
            break
    state["ended"] = True
class Racing(threading.Thread):  # the interrupt lands while start() waits for the new thread
    def start(self):
        wait = self._started.wait
        self._started.wait = lambda *a: (os.kill(os.getpid(), signal.SIGINT), wait(*a))[1]
        super().start()
for where in ("running", "starting") * 100:
    state.clear(); state["where"] = where
    interrupt.threading.Thread = Racing if where == "starting" else threading.Thread
    try:
        interrupt.call(fn)
        raise SystemExit(f"{where}: no KeyboardInterrupt")
    except KeyboardInterrupt:
        pass
    if state.get("began") and not state.get("ended"):
        raise SystemExit(f"{where}: call() returned while fn was running")
    assert interrupt.STOP[0] == 0
print("ok")
"""


def test_an_interrupt_anywhere_leaves_no_integration_running():
    proc = subprocess.run([sys.executable, "-c", INTERRUPT_RACES], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_long_run_exits_130_and_writes_nothing_half(tmp_path, sig):
    """A run of 12 days of sea time, interrupted once its progress shows (the integration is under
    way): exit 130, one line, no temporary and no output file left."""
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tlpgen", "sim", "--duration", "1e6", "--dt", "0.2", "--channels",
                             "false", "--out", str(out)], cwd=ROOT, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            text=True)
    for line in proc.stderr:
        if line.startswith("[") or "integration ahead" in line:      # the run is integrating
            break
    proc.send_signal(sig)
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 130, err
    assert "Traceback" not in err and "interrupted" in err
    assert not list(out.iterdir())


KILL_DURING_WRITE_TERM = r"""
import os, signal, sys
import tlpgen.writers as w
def rows(fh, data, sep):
    fh.write(w.format_block(data[:w.BLOCK], sep))
    fh.flush()
    os.kill(os.getpid(), signal.SIGTERM)        # a SIGTERM in the middle of the .out
    fh.write(w.format_block(data[w.BLOCK:], sep))
w._write_rows = rows
from tlpgen.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_sigterm_while_writing_removes_the_temporary(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", KILL_DURING_WRITE_TERM, "sim", "--duration", "10800", "--out", str(out),
                           "--no-plot", "--format", "out"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 130, proc.stderr
    assert not list(out.glob(".*.tmp")) and not (out / "model1_lc2.out").exists()


# A BEM solve whose parent is SIGKILLed: the parent starts the solve's child as bem does, writes its
# pid, then kills itself (no handler runs). The child must not live on as an orphan.
KILL_DURING_SOLVE = r"""
import os, signal, subprocess, sys
import tlpgen
from tlpgen.hydro import bem
def run(cmd, **kw):
    child = subprocess.Popen(cmd, env=kw.get("env"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    open(sys.argv[1], "w").write(str(child.pid))
    os.kill(os.getpid(), signal.SIGKILL)
bem.subprocess.run = run
bem.solve(tlpgen.Platform.preset("mit_nrel_tlp"), "fine")
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal is Linux's")
def test_a_bem_solve_whose_parent_is_killed_ends_with_it(tmp_path):
    from tlpgen.hydro import bem
    if not bem.available():
        pytest.skip("the bem extra")
    mark = tmp_path / "child_pid"
    proc = subprocess.run([sys.executable, "-c", KILL_DURING_SOLVE, str(mark)], cwd=ROOT, capture_output=True,
                          timeout=120)
    assert proc.returncode == -signal.SIGKILL and mark.exists(), proc.stderr
    pid = int(mark.read_text())
    deadline = time.monotonic() + 60
    while Path(f"/proc/{pid}").exists() and _state(pid) != "Z" and time.monotonic() < deadline:
        time.sleep(0.05)
    orphan = Path(f"/proc/{pid}").exists() and _state(pid) not in ("Z", "")
    if orphan:
        os.kill(pid, signal.SIGKILL)
    assert not orphan, "the solve lives on without its parent"


def _state(pid):
    """A process's state letter from /proc (Z: a zombie, ended), or "" if it is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""
