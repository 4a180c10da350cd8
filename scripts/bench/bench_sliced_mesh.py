"""The step cost of the sliced mesh: the two-stage gearbox's default operating point with 1, 5 and 11 slices per
mesh, side by side in one process.

Each variant is built once (flexible housing, steady start), then timed over windows of ``--window`` seconds
simulated (default 20 ms = 2000 steps), interleaved 1, 5, 11, 1, 5, 11, ... for ``--repeat`` rounds, CPU time of
this process per step; the median and the spread (max - min) of each variant and the ratio to one slice are
printed, and a ratio whose difference from 1 is inside the noise (the sum of both relative interquartile ranges,
``_timedomain.ratio``) is "not resolved". Goal of issue 22: 11 slices at most 1.3 x one slice (the slices are
one loop inside the compiled kernel).

    python3 scripts/bench/bench_sliced_mesh.py [--window 0.02] [--repeat 5] [--slices 1 5 11]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import _timedomain as T

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


def _simulation(slices: int):
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.mbs.sensors import NullSink
    from mbs_gearbox.model import load
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
    from mbs_gearbox.simulate.steady_state import steady_start

    model = load(ROOT / "models" / "two_stage_helical.toml")
    model = dataclasses.replace(
        model, gear_pairs=tuple(dataclasses.replace(p, slices=slices) for p in model.gear_pairs)
    )
    op = model.operating_points[0]
    gb = build_gearbox(prepare(model, op.torque, op.speed_rpm), profile=SpeedProfile(op.speed_rpm * math.pi / 30))
    steady_start(gb, model.solver.step, model.solver.max_frequency)
    settings = IntegratorSettings(step=model.solver.step, progress=False)
    return Simulation(gb.mbs, settings, gb.sensors, NullSink(), gb.load_probes), model.solver.step


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", type=float, default=0.02, help="simulated seconds per timed window")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--slices", type=int, nargs="+", default=[1, 5, 11])
    args = ap.parse_args(argv)
    sims = {n: _simulation(n) for n in args.slices}
    for sim, _ in sims.values():  # compile and warm every variant before timing
        sim.run(0.002)

    def window(sim, step: float) -> float:
        c0 = time.process_time()
        sim.run(args.window)
        return (time.process_time() - c0) / (args.window / step) * 1e6

    per_step = T.interleave({n: (lambda s=s: window(*s)) for n, s in sims.items()}, args.repeat)
    base = per_step[args.slices[0]]
    out = {"window_s": args.window, "repeat": args.repeat, "us_per_step": per_step}
    print(f"two_stage_helical, 800 rpm 60 N m, flexible housing: CPU per step over windows of {args.window * 1e3:g} ms")
    for n, xs in per_step.items():
        s, r = T.spread(xs), T.ratio(xs, base)
        print(f"  {n:3d} slices: {s['median']:8.1f} us/step (spread {s['max'] - s['min']:6.1f}); "
              f"/ 1 slice = {T.ratio_text(r)}")  # fmt: skip
        out[f"ratio_{n}"] = r["ratio"]
    (HERE / "bench_sliced_mesh.json").write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
