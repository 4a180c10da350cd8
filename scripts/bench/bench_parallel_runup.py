"""Time-parallel run-up: the two-stage gearbox's run-up sequentially and in 2 segments on 2 local Dask workers.

The model's run-up ramps 1000 -> 3500 rpm in 20 s (125 rpm/s). The benchmark runs a stated part of it, ``--ramp``
seconds from 1000 rpm at the same acceleration, both ways in one process, alternating the order over
``--repeats`` repeats, and prints the wall times and the speed-up (end to end: the parallel run includes its plan
with the coupled modes, the cluster start, the segments and the join) as median and spread.

**The machine's own ceiling**, measured first: the same short run (``--ceiling-ramp`` s) on one worker alone, then
two copies at once on the two workers, three rounds in turn. Two solver processes on this machine's two cores run
slower each than one alone (shared caches and memory bandwidth of the virtual machine); ``2 x rate alone / rate
of a pair`` (medians) is the most any two-process method gets here, and the segmented run-up's speed-up is printed
as a share of it. Each repeat gives the same ratio in place: the lone sequential solver's rate against the two
segments' (printed per repeat).

Per segment it prints the cost split (build + steady start, the hold, the overlap, the recorded part, the task) and
the join (its own time, mostly while later segments run, and what was left after the last segment). From the
measured costs it projects the wall time of the full 20 s run-up on 16 and 64 workers of the speed of one process
alone: the plan of :func:`~mbs_gearbox.simulate.segments.plan_segments` for that many segments (each its simulated
time), every segment's build, the all-in cost per simulated second of the lone sequential run, and the join of
each segment's part in order, as soon as it and those before it are complete; the overlap overhead (the overlap
every segment after the first simulates besides its part) is printed. On a machine shared with other jobs the
wall times are disturbed by them; the load average is in the output and the JSON.

    PYTHONPATH=. python3 scripts/bench/bench_parallel_runup.py [--ramp 3.0] [--repeats 5] [--ceiling-ramp 0.5]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _timedomain import ROOT, spread, table, write_result  # noqa: E402

from mbs_gearbox.model import load  # noqa: E402
from mbs_gearbox.simulate.operating_point import RunupArgs, run_runup  # noqa: E402
from mbs_gearbox.simulate.segments import plan_segments  # noqa: E402
from mbs_gearbox.studies.runner import dask_client, warm_caches  # noqa: E402
from mbs_gearbox.studies.segmented_runup import run_segmented_runup  # noqa: E402

MODEL = ROOT / "models" / "two_stage_helical.toml"


def _sequential(model, ramp: dict, out: Path, rigid: bool) -> dict:
    t0 = time.perf_counter()
    r = run_runup(model, output=out, rigid_housing=rigid, progress=False, **ramp)
    wall = time.perf_counter() - t0
    s = r.summary
    return {
        "wall_s": wall,
        "build_s": s["build_time"],
        "solver_wall_s": s["wall_time"],
        "simulated_s": s["simulated_time"],
        "steps": s["steps"],
    }


def _parallel(model, ramp: dict, out: Path, rigid: bool, workers: int) -> dict:
    t0 = time.perf_counter()
    r = run_segmented_runup(model, out, workers, RunupArgs(rigid_housing=rigid, **ramp), n_workers=workers)
    wall = time.perf_counter() - t0
    plan = r.plan
    segments = []
    for row in sorted(r.segments, key=lambda x: x["index"]):
        s = plan.segments[row["index"]]
        segments.append(
            {
                **row,
                "hold_s": row["hold_s"],
                "overlap_s": s.begin - s.ramp_start,
                "recorded_s": s.end - s.begin,
            }
        )
    return {
        "wall_s": wall,
        "timings": r.timings,
        "overlap_s": plan.overlap.seconds,
        "overlap": plan.overlap.describe(),
        "hold_s": plan.hold,
        "segments": segments,
        "joins": r.run.summary["notes"][1:],
        "recorded_s": r.run.summary["recorded_time"],
    }


def _solver_rate(model, ramp: dict, out: str, rigid: bool) -> float:
    """Solver wall time per simulated second [s/s] of a run-up (a worker task)."""
    s = run_runup(model, output=Path(out), rigid_housing=rigid, progress=False, records=False, **ramp).summary
    return s["wall_time"] / s["simulated_time"]


def _ceiling(model, ramp: dict, rigid: bool, tmp: Path, rounds: int) -> dict:
    """Solver rate of one run alone on a worker, then of two copies at once on two workers, ``rounds`` times in
    turn; the ceiling of a two-process speed-up is ``2 x alone / pair`` of the medians."""
    client, close = dask_client(None, 2)
    alone, pair = [], []
    try:
        for k in range(rounds):
            alone.append(client.submit(_solver_rate, model, ramp, str(tmp / "a.mcap"), rigid, pure=False).result())
            pair += client.gather(
                [client.submit(_solver_rate, model, ramp, str(tmp / f"p{i}.mcap"), rigid, pure=False) for i in (0, 1)]
            )
    finally:
        close()
    a, p = spread(alone), spread(pair)
    ceiling = 2 * a["median"] / p["median"]
    return {"alone_s_per_s": alone, "pair_s_per_s": pair, "ceiling": ceiling, "alone": a, "pair": p}


def _projection(model, seq: dict, par: dict, full: dict, workers: int) -> dict:
    """Wall time of the full run-up in ``workers`` segments on as many workers of the speed of one lone process,
    from the measured costs (module docstring)."""
    plan, _ = plan_segments(model, workers, RunupArgs(**full))
    segs = plan.segments
    simulated = [plan.hold + segs[0].end] + [s.ramp_time for s in segs[1:]]
    parts = [s.end - s.begin for s in segs]
    rate = (seq["wall_s"] - seq["build_s"]) / seq["simulated_s"]  # all-in wall per simulated s, one process
    build = max(s["build_time_s"] for s in par["segments"])
    join_rate = par["timings"]["join_s"] / par["recorded_s"]
    start = par["timings"]["plan_s"] + par["timings"].get("cluster_start_s", 0.0)
    joined = 0.0
    for k, (sim, part) in enumerate(zip(simulated, parts)):
        finished = start + build + rate * sim
        joined = max(finished, joined) + join_rate * (part + (plan.hold if k == 0 else 0.0))
    total_sim = sum(simulated)
    return {
        "workers": workers,
        "wall_s": joined,
        "longest_segment_s": build + rate * max(simulated),
        "join_after_last_s": joined - (start + build + rate * simulated[-1]),
        "plan_and_cluster_s": start,
        "simulated_s": total_sim,
        "overlap_overhead": total_sim / (plan.hold + full["ramp_time"]) - 1.0,
        "sequential_s": seq["build_s"] + rate * (plan.hold + full["ramp_time"]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ramp", type=float, default=3.0, help="seconds of the 125 rpm/s ramp to run (default 3)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ceiling-ramp", type=float, default=0.5, help="seconds of ramp of the ceiling runs")
    ap.add_argument("--rigid-housing", action="store_true")
    args = ap.parse_args()
    model = load(MODEL)
    ru = model.runups[0]
    alpha = (ru.to_rpm - ru.from_rpm) / ru.time
    ramp = {"from_rpm": ru.from_rpm, "to_rpm": ru.from_rpm + alpha * args.ramp, "ramp_time": args.ramp}
    full = {"from_rpm": ru.from_rpm, "to_rpm": ru.to_rpm, "ramp_time": ru.time}
    print(f"{MODEL.name}: {ru.from_rpm:g} -> {ramp['to_rpm']:g} rpm in {args.ramp:g} s ({alpha:g} rpm/s)")
    warm_caches(model, args.rigid_housing)  # the reduced housing in the cache: no run pays for it
    load1 = os.getloadavg()
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        short = {"from_rpm": ru.from_rpm, "to_rpm": ru.from_rpm + alpha * args.ceiling_ramp}
        ceiling = _ceiling(model, dict(short, ramp_time=args.ceiling_ramp), args.rigid_housing, Path(tmp), 3)
        a, p = ceiling["alone"], ceiling["pair"]
        print(
            f"machine ceiling: solver {a['median']:.1f} s/s alone ({a['min']:.1f}-{a['max']:.1f}), "
            f"{p['median']:.1f} s/s each of a pair ({p['min']:.1f}-{p['max']:.1f}), 3 rounds: "
            f"two processes give at most {ceiling['ceiling']:.2f}x here",
            flush=True,
        )
        for rep in range(args.repeats):
            order = ("sequential", "parallel") if rep % 2 == 0 else ("parallel", "sequential")
            got = {}
            for kind in order:
                out = Path(tmp) / f"{kind}{rep}.mcap"
                if kind == "sequential":
                    got[kind] = _sequential(model, ramp, out, args.rigid_housing)
                else:
                    got[kind] = _parallel(model, ramp, out, args.rigid_housing, 2)
                out.unlink(missing_ok=True)
                print(f"repeat {rep}: {kind} {got[kind]['wall_s']:.1f} s wall", flush=True)
            got["speedup"] = got["sequential"]["wall_s"] / got["parallel"]["wall_s"]
            # the same ceiling in this repeat: the segments' solver rate against the lone sequential run's
            seq_rate = got["sequential"]["solver_wall_s"] / got["sequential"]["simulated_s"]
            seg_rates = [g["solver_wall_s"] / g["simulated_time_s"] for g in got["parallel"]["segments"]]
            got["in_run_ceiling"] = 2 * seq_rate / (sum(seg_rates) / len(seg_rates))
            runs.append(got)
    table(
        [
            (
                i,
                f"{r['sequential']['wall_s']:.1f}",
                f"{r['parallel']['wall_s']:.1f}",
                f"{r['speedup']:.2f}",
                f"{r['in_run_ceiling']:.2f}",
            )
            for i, r in enumerate(runs)
        ],
        ("repeat", "sequential [s]", "2 segments [s]", "speed-up", "solver rate lone / each segment x 2"),
    )
    sp = spread([r["speedup"] for r in runs])
    inside = spread([r["in_run_ceiling"] for r in runs])
    print(
        f"speed-up on 2 workers: median {sp['median']:.2f} (quartiles {sp['q1']:.2f}-{sp['q3']:.2f}, "
        f"{len(runs)} repeats) = {sp['median'] / ceiling['ceiling']:.0%} of the machine's ceiling "
        f"{ceiling['ceiling']:.2f}x, {sp['median'] / inside['median']:.0%} of the {inside['median']:.2f}x the two "
        "segments' solvers ran at against the lone one (goal 1.8x)"
    )
    last = runs[-1]
    par = last["parallel"]
    print(par["overlap"])
    table(
        [
            (
                s["index"],
                f"{s['build_time_s']:.1f}",
                f"{s['hold_s']:.3f}",
                f"{s['overlap_s']:.3f}",
                f"{s['recorded_s']:.3f}",
                f"{s['solver_wall_s']:.1f}",
                f"{s['wall_time_s']:.1f}",
            )
            for s in par["segments"]
        ],
        (
            "segment",
            "build+steady [s]",
            "hold [s sim]",
            "overlap [s sim]",
            "recorded [s sim]",
            "solver [s]",
            "task [s]",
        ),
    )
    print("plan / cluster / segments / join:", {k: round(v, 1) for k, v in par["timings"].items()})
    for j in par["joins"]:
        print(j)
    proj = [_projection(model, last["sequential"], par, full, w) for w in (2, 16, 64)]
    table(
        [
            (
                p["workers"],
                f"{p['wall_s']:.1f}",
                f"{p['longest_segment_s']:.1f}",
                f"{p['join_after_last_s']:.1f}",
                f"{100 * p['overlap_overhead']:.0f} %",
                f"{p['sequential_s']:.0f}",
            )
            for p in proj
        ],
        (
            "workers",
            "projected wall [s]",
            "longest segment [s]",
            "join after the last [s]",
            "overlap overhead",
            "sequential [s]",
        ),
    )
    print(f"load average before the runs {load1}, after {os.getloadavg()}")
    write_result(
        "bench_parallel_runup",
        {
            "model": MODEL.name,
            "ramp": ramp,
            "rigid_housing": args.rigid_housing,
            "ceiling": ceiling,
            "runs": runs,
            "speedup": sp,
            "share_of_ceiling": sp["median"] / ceiling["ceiling"],
            "in_run_ceiling": inside,
            "projection_full_runup": proj,
            "load_average_before": load1,
            "load_average_after": os.getloadavg(),
        },
    )


if __name__ == "__main__":
    main()
