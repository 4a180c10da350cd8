"""Time-parallel run-up: the two-stage gearbox's run-up sequentially and in 2 segments on 2 local Dask workers.

The model's run-up ramps 1000 -> 3500 rpm in 20 s (125 rpm/s). The benchmark runs a stated part of it, ``--ramp``
seconds from 1000 rpm at the same acceleration, both ways in one process, alternating the order over
``--repeats`` repeats, and prints the wall times and the speed-up (end to end: the parallel run includes its plan
with the coupled modes, the cluster start, the segments and the join). Per segment it prints the cost split
(build + steady start, the hold at its start speed, the overlap, the recorded part) and from the measured costs
it projects the wall time of the full 20 s run-up on 16 and 64 workers of the same speed, with the overlap
overhead (the hold and overlap every segment after the first simulates besides its part). On a machine shared
with other jobs the wall times are disturbed by them; the load average is in the JSON.

    PYTHONPATH=. python3 scripts/bench/bench_parallel_runup.py [--ramp 2.0] [--repeats 2] [--rigid-housing]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _timedomain import ROOT, table, write_result  # noqa: E402

from mbs_gearbox.model import load  # noqa: E402
from mbs_gearbox.simulate.operating_point import run_runup  # noqa: E402
from mbs_gearbox.studies.runner import warm_caches  # noqa: E402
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
    r = run_segmented_runup(model, out, workers, n_workers=workers, rigid_housing=rigid, progress=True, **ramp)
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


def _projection(seq: dict, par: dict, full_ramp: float, workers: int) -> dict:
    """Wall time of the full run-up on ``workers`` workers (as many segments) from the measured costs."""
    segs = par["segments"]
    rate = sum(s["solver_wall_s"] for s in segs) / sum(s["simulated_time_s"] for s in segs)  # wall per simulated s
    fixed = max(s["build_time_s"] for s in segs)
    hold, overlap = par["hold_s"], par["overlap_s"]
    part = full_ramp / workers
    segment = fixed + rate * (hold + overlap + part)
    join_rate = par["timings"]["join_s"] / par["recorded_s"]
    overhead = par["timings"]["plan_s"] + par["timings"].get("cluster_start_s", 0.0)
    total = overhead + segment + join_rate * (hold + full_ramp)
    simulated = hold + full_ramp + (workers - 1) * (hold + overlap)
    return {
        "workers": workers,
        "wall_s": total,
        "segment_s": segment,
        "join_s": join_rate * (hold + full_ramp),
        "plan_and_cluster_s": overhead,
        "simulated_s": simulated,
        "overlap_overhead": simulated / (hold + full_ramp) - 1.0,
        "sequential_s": seq["build_s"] + seq["solver_wall_s"] / seq["simulated_s"] * (hold + full_ramp),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ramp", type=float, default=2.0, help="seconds of the 125 rpm/s ramp to run (default 2)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--rigid-housing", action="store_true")
    args = ap.parse_args()
    model = load(MODEL)
    ru = model.runups[0]
    alpha = (ru.to_rpm - ru.from_rpm) / ru.time
    ramp = {"from_rpm": ru.from_rpm, "to_rpm": ru.from_rpm + alpha * args.ramp, "ramp_time": args.ramp}
    print(f"{MODEL.name}: {ru.from_rpm:g} -> {ramp['to_rpm']:g} rpm in {args.ramp:g} s ({alpha:g} rpm/s)")
    warm_caches(model, args.rigid_housing)  # the reduced housing in the cache: no run pays for it
    load1 = os.getloadavg()
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(args.repeats):
            order = ("sequential", "parallel") if rep % 2 == 0 else ("parallel", "sequential")
            got = {}
            for kind in order:
                out = Path(tmp) / f"{kind}{rep}.mcap"
                if kind == "sequential":
                    got[kind] = _sequential(model, ramp, out, args.rigid_housing)
                else:
                    got[kind] = _parallel(model, ramp, out, args.rigid_housing, 2)
                print(f"repeat {rep}: {kind} {got[kind]['wall_s']:.1f} s wall", flush=True)
            got["speedup"] = got["sequential"]["wall_s"] / got["parallel"]["wall_s"]
            runs.append(got)
    last = runs[-1]
    table(
        [
            (i, f"{r['sequential']['wall_s']:.1f}", f"{r['parallel']['wall_s']:.1f}", f"{r['speedup']:.2f}")
            for i, r in enumerate(runs)
        ],
        ("repeat", "sequential [s]", "2 segments [s]", "speed-up"),
    )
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
    print("plan / cluster / join:", {k: round(v, 1) for k, v in par["timings"].items()})
    proj = [_projection(last["sequential"], par, ru.time, w) for w in (2, 16, 64)]
    table(
        [
            (
                p["workers"],
                f"{p['wall_s']:.1f}",
                f"{p['segment_s']:.1f}",
                f"{p['join_s']:.1f}",
                f"{100 * p['overlap_overhead']:.0f} %",
                f"{p['sequential_s']:.0f}",
            )
            for p in proj
        ],
        ("workers", "projected wall [s]", "segment [s]", "join [s]", "overlap overhead", "sequential [s]"),
    )
    print(f"load average before the runs {load1}, after {os.getloadavg()}")
    write_result(
        "bench_parallel_runup",
        {
            "model": MODEL.name,
            "ramp": ramp,
            "rigid_housing": args.rigid_housing,
            "runs": runs,
            "mean_speedup": sum(r["speedup"] for r in runs) / len(runs),
            "projection_full_runup": proj,
            "load_average_before": load1,
        },
    )


if __name__ == "__main__":
    main()
