"""Scaling of a study with the number of Dask workers: the same 8-point study on 1 and on 2 workers.

Runs ``run_study`` on a fresh ``LocalCluster`` (processes, 1 thread each) per worker count and prints
the wall times and the speed-up, end to end (cluster start included) and for the points alone (first
submission to last result). With the Exudyn simulator (quick-start model, rigid housing, short
duration) when it is importable, else with the torsional surrogate point function; the output says
which. Writes a JSON with the numbers. The CPU time of the points is printed next to their wall
time: on a machine shared with other jobs the difference is the time the workers waited for a core,
which caps the speed-up whatever the scheduling. For reference the script first measures the speed-up
the machine gives two plain processes (no Dask) at that moment.

    python3 scripts/bench/bench_study_scaling.py [--json out.json] [--duration 0.005] [--surrogate]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import multiprocessing
import os
import platform
import tempfile
import time
from pathlib import Path

from mbs_gearbox.studies.runner import run_study
from mbs_gearbox.studies.spec import spec_from_args
from mbs_gearbox.studies.surrogate import surrogate_point

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "quickstart.toml"


def _real_simulator_available() -> bool:
    try:
        from mbs_gearbox.simulate.operating_point import run_operating_point  # noqa: F401
    except ImportError:
        return False
    return True


def _one_point(real: bool, duration: float, output: str) -> float:
    """One simulation in this process (no Dask); returns its wall time [s]."""
    from mbs_gearbox.studies.runner import simulate_point
    from mbs_gearbox.studies.variation import variant_model

    model = variant_model(MODEL)
    point = spec_from_args(MODEL, speeds="2000", torques="100", output="-").points()[0]
    t0 = time.perf_counter()
    (simulate_point if real else surrogate_point)(
        model, point, Path(output), duration=duration, rigid_housing=True, time_step=None
    )
    return time.perf_counter() - t0


def _warm(_: int) -> int:
    import mbs_gearbox.simulate.operating_point  # noqa: F401  (imports paid before timing)

    time.sleep(1.0)  # keep this process busy so that the other one takes the other warm-up task
    return os.getpid()


def process_baseline(real: bool, duration: float, base: Path) -> dict[str, float]:
    """What the machine allows right now without Dask: 2 points in one process one after the other
    against 4 points on two processes at once (spawned, imports paid before timing)."""
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        list(pool.map(_warm, range(2)))
        t0 = time.perf_counter()
        for i in range(2):
            pool.submit(_one_point, real, duration, str(base / f"baseline_seq_{i}.mcap")).result()
        t_seq = time.perf_counter() - t0
        t0 = time.perf_counter()
        list(pool.map(_one_point, [real] * 4, [duration] * 4, [str(base / f"baseline_par_{i}.mcap") for i in range(4)]))
        t_par = time.perf_counter() - t0
    return {"two_points_one_process_s": t_seq, "four_points_two_processes_s": t_par, "speedup": 2.0 * t_seq / t_par}


def _by_worker(rows: list[dict]) -> dict[str, float]:
    out: dict[str, float] = {}
    for r in rows:
        out[r["worker"]] = out.get(r["worker"], 0.0) + r["cpu_time_s"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=None, help="where to write the results (default: in the study folder)")
    ap.add_argument("--duration", type=float, default=0.005, help="recorded time per point [s]")
    ap.add_argument("--surrogate", action="store_true", help="use the surrogate even if the simulator exists")
    args = ap.parse_args()

    real = _real_simulator_available() and not args.surrogate
    point_function = None if real else surrogate_point
    which = (
        "Exudyn simulator (simulate.operating_point), quickstart, rigid housing"
        if real
        else "surrogate point function (studies.surrogate: scipy torsional mesh ODE)"
    )
    base = Path(tempfile.mkdtemp(prefix="bench_study_"))
    os.environ.setdefault("MBS_GEARBOX_CACHE", str(base / "cache"))
    load_before = os.getloadavg()
    baseline = process_baseline(real, args.duration, base)
    runs = {}
    for n in (1, 2):
        spec = spec_from_args(
            MODEL,
            speeds="1500:3250:250",
            torques="100",
            output=base / f"workers_{n}",
            duration=args.duration,
            rigid_housing=True,
        )
        assert len(spec.points()) == 8
        t0 = time.perf_counter()
        res = run_study(spec, n_workers=n, point_function=point_function, progress=False)
        wall = time.perf_counter() - t0
        if res.failed:
            raise SystemExit(f"{len(res.failed)} points failed on {n} worker(s): {res.failed[0]['error']}")
        runs[n] = {
            "wall_s": wall,
            "points_s": res.timings["points_s"],
            "cluster_start_s": res.timings["cluster_start_s"],
            "sum_point_wall_s": sum(r["wall_time_s"] for r in res.rows),
            "sum_point_cpu_s": sum(r["cpu_time_s"] for r in res.rows),
            "cpu_s_by_worker": _by_worker(res.rows),
        }
    out = {
        "point_function": which,
        "points": 8,
        "duration_s": args.duration,
        "cores": os.cpu_count(),
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "python": platform.python_version(),
        "runs": runs,
        "process_baseline": baseline,
        "speedup_end_to_end": runs[1]["wall_s"] / runs[2]["wall_s"],
        "speedup_points": runs[1]["points_s"] / runs[2]["points_s"],
        # what the speed-up of the points would be if every worker had a core to itself: the CPU
        # work of the 1-worker run over the busiest worker's CPU work in the 2-worker run
        "speedup_bound_from_cpu": runs[1]["sum_point_cpu_s"] / max(runs[2]["cpu_s_by_worker"].values()),
    }
    print(f"point function: {which}")
    print(
        f"{'workers':>8} {'wall [s]':>10} {'points [s]':>11} {'cluster start [s]':>18} "
        f"{'sum point wall [s]':>19} {'sum point CPU [s]':>18}"
    )
    for n, r in runs.items():
        print(
            f"{n:>8} {r['wall_s']:>10.2f} {r['points_s']:>11.2f} {r['cluster_start_s']:>18.2f} "
            f"{r['sum_point_wall_s']:>19.2f} {r['sum_point_cpu_s']:>18.2f}"
        )
    print("(point CPU < point wall: the worker waited for a core, i.e. the machine was shared)")
    print(
        f"speed-up 1 -> 2 workers: {out['speedup_end_to_end']:.2f} end to end, {out['speedup_points']:.2f} "
        f"for the points (goal > 1.8); load average before/after {load_before[0]:.1f}/"
        f"{out['load_average_after'][0]:.1f} "
        f"on {os.cpu_count()} cores"
    )
    print(
        f"without Dask, same machine, same minute: 2 plain processes give a speed-up of "
        f"{baseline['speedup']:.2f} over 1 (2 points {baseline['two_points_one_process_s']:.2f} s in one process, "
        f"4 points {baseline['four_points_two_processes_s']:.2f} s on two)"
    )
    print(
        f"CPU per worker on 2 workers: {', '.join(f'{v:.1f} s' for v in runs[2]['cpu_s_by_worker'].values())}; "
        f"speed-up bound from CPU work (cores to themselves): {out['speedup_bound_from_cpu']:.2f}"
    )
    path = Path(args.json) if args.json else base / "bench_study_scaling.json"
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
