"""Harmonic sweep vs time domain: wall time of a 200-speed sweep of the two-stage model, and the cost per
speed of the time-domain alternative (a short Exudyn run's us/step x the steps one operating point needs).

Usage::

    python3 scripts/bench/bench_harmonic.py [--model models/two_stage_helical.toml] [--speeds 200]
        [--from-rpm 500 --to-rpm 5000] [--td-time 0.003] [--rigid-housing] [--out bench_harmonic.json]

The time-domain operating point needs ``(settle_time + duration) / step`` steps (the model's first
operating point: settling window and recorded duration); the short run measures us/step including
the settling phase's Newton iterations. BLAS is limited to one thread (set before numpy is imported):
the sweep's many small solves ran 27x slower with threaded BLAS on a loaded 2-core machine.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from mbs_gearbox.frequency import harmonic_sweep  # noqa: E402
from mbs_gearbox.model import load  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="models/two_stage_helical.toml")
    ap.add_argument("--speeds", type=int, default=200)
    ap.add_argument("--from-rpm", type=float, default=500.0)
    ap.add_argument("--to-rpm", type=float, default=5000.0)
    ap.add_argument("--td-time", type=float, default=0.003, help="simulated time of the short time-domain run [s]")
    ap.add_argument("--rigid-housing", action="store_true")
    ap.add_argument("--out", default="bench_harmonic.json")
    a = ap.parse_args()

    model = load(a.model)
    rpm = np.linspace(a.from_rpm, a.to_rpm, a.speeds)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = harmonic_sweep(model, rpm, rigid_housing=a.rigid_housing, output=Path(tmp) / "h.mcap")
        wall_h = time.perf_counter() - t0

        from mbs_gearbox.simulate.operating_point import run_operating_point

        op = model.operating_points[0] if model.operating_points else None
        settle = op.settle_time if op else 0.05
        duration = op.duration if op else 0.1
        step = model.solver.step
        steps_per_op = (settle + duration) / step
        short = dataclasses.replace(model, operating_points=(dataclasses.replace(op, settle_time=0.0),) if op else ())
        td = run_operating_point(
            short,
            speed_rpm=float(np.median(rpm)),
            duration=a.td_time,
            output=Path(tmp) / "td.mcap",
            rigid_housing=a.rigid_housing,
            progress=False,
        )
    us = td.summary["us_per_step"]
    td_per_speed = us * 1e-6 * steps_per_op
    out = {
        "model": a.model,
        "housing": "rigid" if a.rigid_housing else model.housing.kind,
        "speeds": a.speeds,
        "lines": res.lines,
        "harmonic_wall_s": wall_h,
        "harmonic_per_speed_s": wall_h / a.speeds,
        "harmonic_timing": res.timing,
        "time_domain_us_per_step": us,
        "time_domain_step_s": step,
        "time_domain_steps_per_operating_point": steps_per_op,
        "time_domain_per_speed_s": td_per_speed,
        "time_domain_sweep_s": td_per_speed * a.speeds,
        "ratio_time_domain_to_harmonic": td_per_speed * a.speeds / wall_h,
        "time_domain_short_run": {
            k: td.summary.get(k) for k in ("steps", "wall_time", "newton_iterations_per_step", "build_time")
        },
        "machine": platform.platform(),
        "python": platform.python_version(),
    }
    print(
        f"harmonic sweep: {a.speeds} speeds x {len(res.lines)} lines in {wall_h:.2f} s "
        f"({1e3 * wall_h / a.speeds:.1f} ms per speed)"
    )
    print(
        f"time domain:    {us:.0f} us/step x {steps_per_op:.0f} steps per operating point = "
        f"{td_per_speed:.1f} s per speed, {td_per_speed * a.speeds / 3600:.2f} h for the sweep"
    )
    print(f"ratio time domain / harmonic: {out['ratio_time_domain_to_harmonic']:.0f}")
    Path(a.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
