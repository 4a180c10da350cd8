"""Study runner on a real Dask cluster: a scheduler and two worker processes started here.

The point functions below do real work (they call the torsional surrogate, which integrates an
ODE with scipy and writes an MCAP) and log every call to a file, so the tests can count what
ran where. The workers import this module by name (``PYTHONPATH`` includes ``tests/``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from mbs_gearbox.studies.results import is_complete
from mbs_gearbox.studies.runner import read_index, run_study
from mbs_gearbox.studies.spec import spec_from_args
from mbs_gearbox.studies.surrogate import surrogate_point

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quickstart.toml"
LOG_ENV = "MBS_STUDY_TEST_DIR"
FAIL_RPM = 1234.0  # the point function raises at this speed
KILL_RPM = 1500.0  # the point function kills its own worker process here, once
DURATION = 0.01  # s recorded per point: ~0.2 s of integration, enough for order amplitudes


def _log(name: str, text: str) -> None:
    path = Path(os.environ[LOG_ENV]) / name
    with open(path, "a") as f:  # one short line per write with O_APPEND: safe across processes
        f.write(text + "\n")


def _calls(log_dir: Path, name: str = "calls.txt") -> list[str]:
    p = log_dir / name
    return p.read_text().split() if p.exists() else []


def logging_prepare(model, rigid_housing):
    """Prepare task: leave a marker for this variant in the shared cache folder; fails for a mesh
    damping ratio of 0.1."""
    _log("prepare.txt", model.sha256[:12])
    if model.gear_pairs[0].damping_ratio == 0.1:
        raise RuntimeError("injected prepare failure")
    cache = Path(os.environ["MBS_GEARBOX_CACHE"])
    cache.mkdir(parents=True, exist_ok=True)
    (cache / f"{model.sha256}.prepared").write_text("warm")
    return {"cache": str(cache)}


def logging_point(model, point, output, **options):
    """Surrogate point that logs its call, needs its variant prepared, and fails at FAIL_RPM."""
    _log("calls.txt", point.id)
    if not (Path(os.environ["MBS_GEARBOX_CACHE"]) / f"{model.sha256}.prepared").exists():
        raise RuntimeError("variant not prepared before its point")
    if point.speed_rpm == FAIL_RPM:
        raise RuntimeError(f"injected failure at {FAIL_RPM} rpm")
    return surrogate_point(model, point, output, **options)


def killing_point(model, point, output, **options):
    """Kills its own worker process the first time it runs the point at KILL_RPM."""
    _log("calls.txt", point.id)
    marker = Path(os.environ[LOG_ENV]) / "killed_once"
    if point.speed_rpm == KILL_RPM and not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return surrogate_point(model, point, output, **options)


def always_killing_point(model, point, output, **options):
    """Kills its worker every time it runs the point at KILL_RPM (a point that crashes the process)."""
    _log("calls.txt", point.id)
    if point.speed_rpm == KILL_RPM:
        os.kill(os.getpid(), signal.SIGKILL)
    return surrogate_point(model, point, output, **options)


def slow_point(model, point, output, **options):
    """Logged surrogate point that takes at least 1 s (room to interrupt the study)."""
    _log("calls.txt", point.id)
    time.sleep(1.0)
    return surrogate_point(model, point, output, **options)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-threaded workers as separate processes; all stopped at the end."""
    base = tmp_path_factory.mktemp("dask")
    log_dir = base / "log"
    log_dir.mkdir()
    sched_file = base / "scheduler.json"
    env = {
        **os.environ,
        LOG_ENV: str(log_dir),
        "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    procs = [
        subprocess.Popen(
            [
                "dask",
                "scheduler",
                "--port",
                "0",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--scheduler-file",
                str(sched_file),
            ],
            env=env,
            cwd=base,
            stdout=subprocess.DEVNULL,
            stderr=open(base / "scheduler.log", "w"),
        )
    ]
    try:
        deadline = time.time() + 30
        while not sched_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        "dask",
                        "worker",
                        address,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--no-dashboard",
                        "--name",
                        f"w{i}",
                        "--local-directory",
                        str(base / f"w{i}"),
                    ],
                    env=env,
                    cwd=base,
                    stdout=subprocess.DEVNULL,
                    stderr=open(base / f"worker{i}.log", "w"),
                )
            )
        os.environ[LOG_ENV] = str(log_dir)
        yield {"address": address, "log": log_dir, "env": env}
    finally:
        os.environ.pop(LOG_ENV, None)
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.fixture()
def fresh_log(cluster):
    for f in cluster["log"].iterdir():
        f.unlink()
    return cluster["log"]


def test_failed_points_are_recorded_and_the_others_go_on(cluster, fresh_log, tmp_path, monkeypatch):
    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path / "cache"))
    spec = spec_from_args(
        MODEL,
        speeds=f"1000,{FAIL_RPM}",
        torques="100",
        vary=["gear_pairs[mesh].damping_ratio=0.05,0.1,-1"],
        output=tmp_path / "study",
        duration=DURATION,
    )
    res = run_study(
        spec,
        scheduler=cluster["address"],
        n_workers=2,
        point_function=logging_point,
        prepare_function=logging_prepare,
        progress=False,
    )
    by_id = {r["id"]: r for r in res.rows}
    assert len(res.rows) == 6
    for p in spec.points():
        r = by_id[p.id]
        damping = p.variation[0][1]
        if damping < 0:  # the loader's range check, with the key path, for every point of the variant
            assert r["status"] == "failed"
            assert "variant gear_pairs[mesh].damping_ratio = -1:" in r["error"]
            assert "gear_pairs[0].damping_ratio: must be >= 0" in r["error"]
        elif damping == 0.1:  # its prepare task failed: the points say so and do not run
            assert r["status"] == "failed" and "preparing the model variant failed" in r["error"]
            assert "injected prepare failure" in r["error"]
        elif p.speed_rpm == FAIL_RPM:
            assert r["status"] == "failed" and "injected failure" in r["error"]
            assert not (spec.output / r["mcap"]).exists()
        else:
            assert r["status"] == "ok", r["error"]
            assert is_complete(spec.output / r["mcap"])
            assert r["results"]["mesh.mesh.force.h1"] > 0
    # One prepare task per valid variant (2, run once each: a deterministic error is not retried),
    # none for the invalid one; only the 2 points of the prepared variant ran, once each.
    assert len(_calls(fresh_log, "prepare.txt")) == 2
    assert sorted(_calls(fresh_log)) == sorted(p.id for p in spec.points() if p.variation[0][1] == 0.05)
    # The index on disk says the same as the result, in CSV too (header + 6 rows).
    on_disk = read_index(spec.output)
    assert {i: r["status"] for i, r in on_disk.items()} == {i: r["status"] for i, r in by_id.items()}
    assert len((spec.output / "index.csv").read_text().strip().splitlines()) == 7
    assert not list(spec.output.glob(".*partial*"))


def test_a_lost_worker_is_replaced_and_its_point_rerun(cluster, fresh_log, tmp_path):
    spec = spec_from_args(
        MODEL, speeds=f"1000,{KILL_RPM},2000", torques="100", output=tmp_path / "study", duration=DURATION
    )
    res = run_study(spec, scheduler=cluster["address"], point_function=killing_point, progress=False)
    assert [r["status"] for r in res.rows] == ["ok"] * 3, [r["error"] for r in res.rows]
    killed_pid = int((fresh_log / "killed_once").read_text())
    calls = _calls(fresh_log)
    killed_id = next(p.id for p in spec.points() if p.speed_rpm == KILL_RPM)
    assert calls.count(killed_id) == 2  # the attempt that died and the re-run
    row = next(r for r in res.rows if r["id"] == killed_id)
    assert not row["worker"].endswith(f":{killed_pid}")
    assert is_complete(spec.output / row["mcap"])


def test_a_point_that_keeps_killing_workers_fails_alone(cluster, fresh_log, tmp_path):
    spec = spec_from_args(MODEL, speeds=f"1000,{KILL_RPM}", torques="100", output=tmp_path / "study", duration=DURATION)
    res = run_study(
        spec, scheduler=cluster["address"], n_workers=2, point_function=always_killing_point, retries=0, progress=False
    )
    by_speed = {r["parameters"]["speed_rpm"]: r for r in res.rows}
    assert by_speed[1000.0]["status"] == "ok", by_speed[1000.0]["error"]
    bad = by_speed[KILL_RPM]
    assert bad["status"] == "failed" and "KilledWorker" in bad["error"]
    # Dask's scheduler gives up after distributed.scheduler.allowed-failures (3) lost workers: 4 attempts
    assert _calls(fresh_log).count(bad["id"]) == 4
    assert read_index(spec.output)[bad["id"]]["status"] == "failed"


def test_resume_after_interruption_skips_completed_points(cluster, fresh_log, tmp_path, monkeypatch):
    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "study"
    args = dict(speeds="1000,1200,1400,1600,1800,2000", torques="100", output=str(out), duration=DURATION)
    script = textwrap.dedent(f"""
        from mbs_gearbox.studies.runner import run_study
        from mbs_gearbox.studies.spec import spec_from_args
        from test_studies_runner import slow_point
        run_study(spec_from_args({str(MODEL)!r}, **{args!r}), scheduler={cluster["address"]!r},
                  point_function=slow_point, progress=False)
    """)
    first = subprocess.Popen([sys.executable, "-c", script], env=cluster["env"], cwd=tmp_path)
    try:
        deadline = time.time() + 40
        done: dict = {}
        while time.time() < deadline and first.poll() is None:
            done = {i: r for i, r in read_index(out).items() if r["status"] == "ok"}
            if len(done) >= 2:
                break
            time.sleep(0.05)
        first.send_signal(signal.SIGKILL)  # the study's client dies mid-run
        first.wait(timeout=10)
    finally:
        if first.poll() is None:
            first.kill()
    assert 2 <= len(done) < 6, "the study must be interrupted part-way"
    mtimes = {i: (out / r["mcap"]).stat().st_mtime_ns for i, r in done.items()}
    calls_before = len(_calls(fresh_log))

    spec = spec_from_args(MODEL, **{**args, "output": out})
    res = run_study(
        spec,
        scheduler=cluster["address"],
        point_function=logging_point,
        prepare_function=logging_prepare,
        progress=False,
    )
    rerun = _calls(fresh_log)[calls_before:]
    assert set(res.skipped) >= set(done)
    assert not set(rerun) & set(done), "completed points must not run again"
    assert {i: (out / r["mcap"]).stat().st_mtime_ns for i, r in done.items()} == mtimes
    index = read_index(out)
    assert sorted(index) == sorted(p.id for p in spec.points())
    assert all(r["status"] == "ok" and is_complete(out / r["mcap"]) for r in index.values())
    assert set(rerun) | set(res.skipped) == set(index)
