"""Reliability: interrupted sweeps resume to the same bits, runs are reproducible and recorded,
numerical failures are refused cleanly, and input is data only, with outputs kept inside --out."""

from __future__ import annotations

import ast
import dataclasses
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import tomli_w
import xarray as xr

import epicycle
from epicycle import SimulationError, SolverOptions, simulate
from epicycle.simulation import slowest_decay_time
from epicycle.assembly import assemble
from epicycle.errors import EpicycleError, OptionsError
from epicycle.model import ModelError, loads, to_dict
from epicycle.presets import preset

SRC = Path(epicycle.__file__).parent
SWEEP = ["sweep", "--preset", "simple-planetary", "--grid", "speed_rpm=1500:2500:500", "--grid", "floating.all=1,0.6",
         "--record", "200", "--chunk", "1", "--json"]
N_CHUNKS = 6
ENV = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")


def epicycle_cmd(*argv: object) -> list[str]:
    return [sys.executable, "-m", "epicycle", *map(str, argv)]


def run_epicycle(*argv: object, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(epicycle_cmd(*argv), capture_output=True, text=True, timeout=timeout, env=ENV, check=False)


def temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp")) if folder.exists() else []


def open_nc(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def one_line_refusal(r) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert r.stdout == ""
    assert r.stderr.startswith("epicycle: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert "Traceback" not in r.stderr
    return r.stderr


# -- interrupted sweeps ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def reference_sweep(tmp_path_factory) -> tuple[Path, xr.Dataset]:
    """An uninterrupted run of the sweep (one worker)."""
    out = tmp_path_factory.mktemp("reference") / "sweep"
    r = run_epicycle(*SWEEP, "--workers", 1, "--out", out)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["chunks"] == N_CHUNKS
    return out, open_nc(out / "sweep.nc")


def _kill_after_first_chunk(out: Path, workers: int, delay: float) -> tuple[int, list[str]]:
    """Start the sweep, SIGKILL it (its whole process group: the workers too) ``delay`` seconds
    after the first chunk file appears; returns (exit status, chunk files present)."""
    proc = subprocess.Popen(epicycle_cmd(*SWEEP, "--workers", workers, "--out", out), env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list((out / "chunks").glob("chunk_*.nc")):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no chunk after 120 s"
            time.sleep(0.002)
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
        proc.stderr.close()
    return proc.returncode, sorted(p.name for p in (out / "chunks").glob("chunk_*.nc"))


@pytest.mark.slow
@pytest.mark.parametrize("seed, workers", [(1, 1), (2, 1), (3, 2)])
def test_killed_sweep_resumes_to_the_uninterrupted_dataset(tmp_path, reference_sweep, seed, workers):
    rng = random.Random(seed)
    delay = rng.uniform(0.0, 0.5 / workers)
    for attempt in range(4):  # a slow kill may land after the end: try again, sooner
        out = tmp_path / f"sweep{attempt}"
        status, done = _kill_after_first_chunk(out, workers, delay)
        if status == -signal.SIGKILL and not (out / "sweep.nc").exists():
            break
        delay /= 4
    else:
        pytest.fail("the sweep always finished before the kill")
    assert 1 <= len(done) <= N_CHUNKS, done
    left = temporaries(out / "chunks")  # only a kill inside a chunk write leaves one
    assert all(name.startswith(".chunk_") for name in left), left

    r = run_epicycle(*SWEEP, "--workers", workers, "--resume", "--out", out)
    assert r.returncode == 0, r.stderr
    xr.testing.assert_identical(open_nc(out / "sweep.nc"), reference_sweep[1])
    assert temporaries(out / "chunks") == [] and temporaries(out) == []
    assert len(list((out / "chunks").glob("chunk_*.nc"))) == N_CHUNKS


LIVE_WRITER = (
    "import sys\n"
    "from epicycle.files import atomic_path\n"
    "with atomic_path(sys.argv[1]) as tmp:\n"
    "    open(tmp, 'wb').write(b'partial')\n"
    "    print('ready', flush=True)\n"
    "    sys.stdin.readline()\n"
    "    raise SystemExit(1)\n"  # gives up: no rename, its temporary is removed
)


def _self_killing_write(target: Path, payload: bytes) -> None:
    """A process that dies by SIGKILL half-way through an atomic write of ``target``."""
    code = (
        "import os, signal, sys\n"
        "from epicycle.files import atomic_path\n"
        "with atomic_path(sys.argv[1]) as tmp:\n"
        "    open(tmp, 'wb').write(bytes.fromhex(sys.argv[2]))\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    r = subprocess.run([sys.executable, "-c", code, str(target), payload.hex()], env=ENV, check=False)
    assert r.returncode == -signal.SIGKILL


@pytest.mark.slow
def test_leftovers_of_a_killed_write_are_ignored_and_then_removed(tmp_path, reference_sweep):
    """The state of a sweep killed while writing chunk 3 and, for good measure, sweep.nc: chunks
    0-2 done, half-written temporaries beside chunk 3 and sweep.nc. The resume ignores them, writes
    the same dataset and removes them; a temporary of a writer that still runs is left alone."""
    out = tmp_path / "sweep"
    shutil.copytree(reference_sweep[0], out)
    for name in ("sweep.nc", "sweep_maps.png", *(f"chunks/chunk_{i:05d}.nc" for i in range(3, N_CHUNKS))):
        (out / name).unlink()
    half = (reference_sweep[0] / "chunks" / "chunk_00003.nc").read_bytes()[:2000]
    _self_killing_write(out / "chunks" / "chunk_00003.nc", half)
    _self_killing_write(out / "sweep.nc", b"\x89HDF\r\n\x1a\n")
    live = subprocess.Popen(  # a writer of chunk 4 that is still running
        [sys.executable, "-c", LIVE_WRITER, str(out / "chunks" / "chunk_00004.nc")],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=ENV)
    try:
        assert live.stdout.readline() == "ready\n"
        stale = temporaries(out / "chunks")
        assert len(stale) == 2 and len(temporaries(out)) == 1
        r = run_epicycle(*SWEEP, "--workers", 1, "--resume", "--out", out)
        assert r.returncode == 0, r.stderr
        xr.testing.assert_identical(open_nc(out / "sweep.nc"), reference_sweep[1])
        kept = temporaries(out / "chunks")
        assert len(kept) == 1 and f"-{live.pid}-" in kept[0]  # the live writer's is left alone
        assert temporaries(out) == []
    finally:
        live.communicate("\n", timeout=30)  # it gives up: its temporary goes, chunk 4 stays
    assert temporaries(out / "chunks") == []
    xr.testing.assert_identical(open_nc(out / "chunks" / "chunk_00004.nc"),
                                open_nc(reference_sweep[0] / "chunks" / "chunk_00004.nc"))


def test_a_truncated_chunk_is_refused_not_overwritten(tmp_path, reference_sweep):
    out = tmp_path / "sweep"
    shutil.copytree(reference_sweep[0], out)
    bad = out / "chunks" / "chunk_00002.nc"
    bad.write_bytes(bad.read_bytes()[:500])  # not a write epicycle makes (those are atomic)
    r = run_epicycle(*SWEEP, "--workers", 1, "--resume", "--out", out)
    assert str(bad) in one_line_refusal(r)
    assert len(bad.read_bytes()) == 500


# -- reproducible, recorded results ----------------------------------------------------------------------
OPTIONS = SolverOptions(settle_periods=2, record_periods=4)


def assert_bit_identical(a: xr.Dataset, b: xr.Dataset) -> None:
    assert set(a.data_vars) == set(b.data_vars) and set(a.coords) == set(b.coords)
    for name in [*a.data_vars, *a.coords]:
        assert a[name].dtype == b[name].dtype, name
        assert np.array_equal(a[name].values, b[name].values), name


@pytest.mark.parametrize("name, floating", [("simple-planetary", {}), ("ravigneaux-paper", {"all": 0.6})])
def test_simulate_twice_is_bit_identical(name, floating):
    gs = preset(name).with_floating(floating) if floating else preset(name)
    options = dataclasses.replace(OPTIONS, settle_periods=1, record_periods=1) if name == "ravigneaux-paper" else OPTIONS
    a, b = simulate(gs, options=options).dataset, simulate(gs, options=options).dataset
    assert_bit_identical(a, b)
    assert a.attrs == b.attrs


@pytest.mark.slow
def test_result_file_records_version_model_and_solver_and_matches_another_process(tmp_path):
    out = tmp_path / "simulate"
    r = run_epicycle("simulate", "--preset", "simple-planetary", "--settle", 2, "--record", 4, "--no-figures",
                     "--json", "--out", out)
    assert r.returncode == 0, r.stderr
    ds = open_nc(out / "response.nc")
    assert ds.attrs["epicycle_version"] == epicycle.__version__
    gs = preset("simple-planetary")
    assert loads(ds.attrs["model_toml"]) == gs
    solver = json.loads(ds.attrs["solver"])
    cli_options = dataclasses.replace(OPTIONS, samples_per_mesh_period=64)  # simulate's --samples default
    assert solver == dataclasses.asdict(cli_options)
    assert SolverOptions(**solver) == cli_options
    # the same run in this process gives the same bits as the other process wrote
    assert_bit_identical(ds, simulate(gs, options=cli_options).dataset)
    # and nothing undefined reached the file
    for name, var in ds.data_vars.items():
        assert np.all(np.isfinite(var.values)), name
    def no_constants(c: str) -> None:
        pytest.fail(f"a JSON attribute holds {c}")

    for key in ("solver", "motion"):
        json.loads(ds.attrs[key], parse_constant=no_constants)


def test_simulate_without_lyapunov_on_a_short_record(tmp_path):
    """40 points are too few for the 0-1 test, and after a settle of 2 mesh periods (half the
    slowest decay time) the strobe points still drift, so no period is found: with --no-lyapunov
    no test can tell, and the exponent is not turned back on (issue 20: it was, silently): the
    motion is undetermined, never chaotic or quasi-periodic, and says why."""
    out = tmp_path / "out"
    r = run_epicycle("simulate", "--preset", "simple-planetary", "--settle", 2, "--record", 40, "--no-figures",
                     "--no-lyapunov", "--json", "--out", out)
    assert r.returncode == 0, r.stderr
    mc = json.loads(r.stdout)["motion"]
    rate = 1.0 / slowest_decay_time(assemble(preset("simple-planetary")))
    assert mc["zero_one"] is None and mc["period"] is None and mc["class"] == "undetermined"
    assert mc["lyapunov_per_s"] is None and mc["reason"]
    assert rate > 0


# -- numerical failure -----------------------------------------------------------------------------------
def test_too_coarse_a_step_is_refused_naming_the_highest_frequency():
    gs = preset("simple-planetary")
    f_max = assemble(gs).omega_max / (2 * math.pi)
    with pytest.raises(OptionsError) as exc:
        simulate(gs, options=SolverOptions(steps_per_mesh_period=16, settle_periods=1, record_periods=1))
    msg = str(exc.value)
    assert msg.startswith("solver.steps_per_mesh_period = 16: too few for the highest natural frequency")
    assert f"{f_max:.0f} Hz" in msg


def test_too_coarse_a_step_is_refused_by_the_cli(tmp_path):
    out = tmp_path / "out"
    r = run_epicycle("simulate", "--preset", "simple-planetary", "--steps", 16, "--no-figures", "--out", out)
    assert "too few for the highest natural frequency" in one_line_refusal(r)
    assert not out.exists()


DIVERGING = [
    # a floating carrier on two planets is unstable at speed (the rotating-frame terms): it grows
    # until the 1 cm limit on a translation stops the run
    ("unstable floating carrier", ["--set", "planets=2", "--floating", "c=0", "--settle", 0, "--record", 400],
     r"the run diverged at t = (?P<t>[0-9.e+-]+) s: displacement of c\.[xy] is"),
    # a torque far beyond the design load: the static deflection alone is beyond the limit
    ("huge torque", ["--set", "operating.torques.s=1e7", "--settle", 1, "--record", 2],
     r"the run diverged at t = (?P<t>[0-9.e+-]+) s: displacement of p\d\.[xy] is"),
    # a light load and a large transmission error: deflections 100 times backlash + compression
    ("outside the model's range", ["--set", "operating.torques.s=1e-3", "--set", "meshes.*.backlash=0.0",
                                   "--set", "meshes.sp*.te_amplitude=50e-6", "--settle", 1, "--record", 2],
     r"mesh sp\d deflects [0-9.e+-]+ mm at t = (?P<t>[0-9.e+-]+) s, over 100 times"),
]


@pytest.mark.parametrize("case, argv, pattern", DIVERGING, ids=[c[0] for c in DIVERGING])
def test_divergence_is_reported_with_time_and_member_and_nothing_is_written(tmp_path, case, argv, pattern):
    out = tmp_path / "out"
    r = run_epicycle("simulate", "--preset", "simple-planetary", *argv, "--out", out)
    msg = one_line_refusal(r)
    m = re.search(pattern, msg)
    assert m, msg
    assert 0.0 < float(m.group("t")) < 1.0
    assert not out.exists()


def test_divergence_is_a_simulation_error_in_the_api():
    gs = preset("simple-planetary", planets=2).with_floating({"c": 0.0})
    with pytest.raises(SimulationError, match=r"diverged at t = [0-9.e+-]+ s: displacement of c\.[xy]"):
        simulate(gs, options=SolverOptions(settle_periods=0, record_periods=400))
    # with the default settle length the undamped growth is found before any step is taken
    with pytest.raises(SimulationError, match="undamped or unstable mode"):
        simulate(gs)


# -- safety ---------------------------------------------------------------------------------------------
def _injection(sentinel: Path) -> str:
    return f"__import__('os').system('touch {sentinel}')"


def _model_file(tmp_path: Path, edit) -> Path:
    d = to_dict(preset("simple-planetary"))
    edit(d)
    path = tmp_path / "model.toml"
    path.write_text(tomli_w.dumps(d), encoding="utf-8")
    return path


@pytest.mark.parametrize("where", ["bodies.s.mass", "gears.s.teeth", "meshes.sp1.stiffness", "supports.s.floating",
                                   "operating.speed_rpm", "operating.torques.s", "options.gyroscopic"])
def test_code_in_a_number_is_refused_as_a_wrong_type(tmp_path, cli, where):
    sentinel = tmp_path / "pwned"

    def edit(d):
        *head, last = where.split(".")
        node = d
        for k in head:
            node = node[k]
        node[last] = _injection(sentinel)

    r = cli("static", _model_file(tmp_path, edit))
    assert r.rc == 2 and r.out == ""
    assert r.err.startswith(f"epicycle: error: {where} = ") and r.err.count("\n") == 1
    assert re.search(r"must be (a number|a whole number|true or false)\n$", r.err), r.err
    assert not sentinel.exists()


def test_code_in_a_text_field_stays_text(tmp_path, cli):
    sentinel = tmp_path / "pwned"
    text = _injection(sentinel)

    def edit(d):
        d["name"] = text
        d["description"] = text

    r = cli("show", _model_file(tmp_path, edit), "--json")
    assert r.rc == 0, r.err
    assert json.loads(r.out)["name"] == text
    assert not sentinel.exists()


@pytest.mark.parametrize("argv", [
    ["static", "--set", "bodies.s.mass={code}"],
    ["static", "--set", "planets={code}"],
    ["static", "--floating", "all={code}"],
    ["sweep", "--grid", "speed_rpm=1000", "--grid", "meshes.*.backlash={code}", "--out", "{out}"],
    ["sweep", "--grid", "speed_rpm=1000", "--grid", "{code}=1,2", "--out", "{out}"],
])
def test_code_on_the_command_line_is_refused(tmp_path, cli, argv):
    sentinel, out = tmp_path / "pwned", tmp_path / "out"
    argv = [a.format(code=_injection(sentinel), out=out) for a in argv]
    r = cli(*argv, "--preset", "simple-planetary")
    assert r.rc == 2 and r.out == "" and r.err.count("\n") == 1, r.err
    assert not sentinel.exists() and not out.exists()


BAD_NAMES = ["../x", "../../x", "/tmp/x", "x/../../y", "..", "x\\..\\y", "a b"]


@pytest.mark.parametrize("table", ["meshes", "bodies", "gears"])
@pytest.mark.parametrize("bad", BAD_NAMES)
def test_names_that_could_leave_the_output_folder_are_refused(tmp_path, cli, table, bad):
    first = {"meshes": "sp1", "bodies": "p1", "gears": "p1"}[table]

    def edit(d):
        d[table] = {(bad if k == first else k): v for k, v in d[table].items()}

    work = tmp_path / "work"
    work.mkdir()
    out = work / "out"
    r = cli("simulate", _model_file(tmp_path, edit), "--out", out, "--record", 1, "--settle", 1)
    assert r.rc == 2 and r.out == "" and r.err.count("\n") == 1, r.err
    shown = bad.replace("\\", "\\\\")
    assert r.err.startswith(f"epicycle: error: {table}.{bad}.name = '{shown}': must be a name"), r.err
    assert not out.exists() and list(work.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml", "work"]


def test_mesh_kind_must_be_a_name_too(tmp_path, cli):
    r = cli("static", _model_file(tmp_path, lambda d: d["meshes"]["sp1"].update(kind="../x")))
    assert r.rc == 2 and r.err.startswith("epicycle: error: meshes.sp1.kind = '../x': must be a name")


def test_sweep_with_an_unknown_mesh_is_refused_before_writing(tmp_path):
    out = tmp_path / "out"
    r = run_epicycle("sweep", "--preset", "simple-planetary", "--grid", "speed_rpm=1500:2500:500", "--record", 12,
                     "--chunk", 1, "--workers", 1, "--mesh", "../x", "--out", out)
    one_line_refusal(r)
    assert not out.exists()


def test_configuration_is_never_evaluated():
    """No eval / exec / compile / pickle / marshal / shelve / yaml, no shell=True in the package:
    a model, an override or a grid value is only ever parsed as TOML data. The one exception is the
    description of the equations of motion (kernel/equations.py) and its generated kernels
    (kernel/generated.py, compiled in memory when no cache directory can be written): text made from
    the package's own source (its force law, the RK4 tableau's weights), never from any input."""
    own_source = {("equations.py", "eval"), ("equations.py", "exec"), ("equations.py", "compile"),
                  ("generated.py", "exec"), ("generated.py", "compile")}  # the generated kernels, uncached
    bad_calls = {"eval", "exec", "compile", "__import__"}
    bad_modules = {"pickle", "marshal", "shelve", "yaml", "dill", "cloudpickle"}
    found = []
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in bad_calls
                    and (path.name, node.func.id) not in own_source):
                found.append(f"{path.name}:{node.lineno} {node.func.id}()")
            if isinstance(node, ast.Call):
                for kw in node.keywords:
                    if kw.arg == "shell" and not (isinstance(kw.value, ast.Constant) and kw.value.value is False):
                        found.append(f"{path.name}:{node.lineno} shell=")
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            found += [f"{path.name}:{node.lineno} import {n}" for n in names if n.split(".")[0] in bad_modules]
    assert found == []


def test_every_refusal_is_an_epicycle_error_subclass():
    assert issubclass(ModelError, EpicycleError) and issubclass(SimulationError, EpicycleError)
