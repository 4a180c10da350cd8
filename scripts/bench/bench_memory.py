"""Peak memory of a long recorded run: RSS and Python heap sampled over simulated time (must stay flat).

Quick-start model (rigid housing by default), recorded to MCAP with every sensor every step (the
model's ``record_rate`` 0), through ``Simulation`` chunk by chunk; after every ``--every`` simulated
seconds the process RSS (psutil) and, with ``--tracemalloc``, the traced Python heap are sampled. Growth is the
least-squares slope over the second half of the run, expressed per simulated second and projected over
a 20 s run-up. Usage::

    python3 scripts/bench/bench_memory.py [--duration 0.2] [--every 0.01] [--flexible]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
import tracemalloc
from pathlib import Path

import _timedomain as T
import numpy as np
import psutil


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.2)
    p.add_argument("--every", type=float, default=0.01)
    p.add_argument("--flexible", action="store_true")
    p.add_argument(
        "--tracemalloc",
        action="store_true",
        help="also trace the Python heap (slows the Python callbacks several times)",
    )
    a = p.parse_args()
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import derive, prepare
    from mbs_gearbox.record import Recorder
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

    model = T.make_model(T.model_data("quickstart"))
    parts = derive(model, torque=model.load.torque)
    gb = build_gearbox(
        prepare(model, model.load.torque, model.drive.speed_rpm, parts=parts),
        rigid_housing=not a.flexible,
        profile=SpeedProfile(model.drive.speed_rpm * math.pi / 30),
        load_ramp=0.005,
    )
    proc = psutil.Process()
    if a.tracemalloc:
        tracemalloc.start()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.mcap"
        rec = Recorder().open(path, {"model_hash": model.sha256})
        from mbs_gearbox.simulate.operating_point import MAX_MODIFIED_NEWTON

        st = IntegratorSettings(
            step=model.solver.step,
            progress=False,
            relative_tolerance=model.solver.newton_tolerance,
            max_modified_newton_iterations=MAX_MODIFIED_NEWTON,
        )
        sim = Simulation(gb.mbs, st, gb.sensors, rec, gb.load_probes)
        wall = time.perf_counter()
        while sim.time < a.duration - 1e-12:
            sim.run(a.every)
            cur, peak = tracemalloc.get_traced_memory() if a.tracemalloc else (np.nan, np.nan)
            rows.append((sim.time, proc.memory_info().rss / 1e6, cur / 1e6, peak / 1e6))
        wall = time.perf_counter() - wall
        rec.close()
        size = path.stat().st_size
        sim.finalize()
    if a.tracemalloc:
        tracemalloc.stop()
    R = np.array(rows)
    half = R[len(R) // 2 :]
    slope_rss = float(np.polyfit(half[:, 0], half[:, 1], 1)[0]) if len(half) > 1 else float("nan")
    slope_py = float(np.polyfit(half[:, 0], half[:, 2], 1)[0]) if len(half) > 1 and a.tracemalloc else float("nan")
    res = {
        "model": "quickstart",
        "housing": "flexible" if a.flexible else "rigid",
        "duration": a.duration,
        "wall_s": wall,
        "file_bytes": size,
        "samples": [dict(zip(("t", "rss_MB", "py_heap_MB", "py_peak_MB"), r)) for r in rows],
        "rss_start_MB": float(R[0, 1]),
        "rss_end_MB": float(R[-1, 1]),
        "rss_peak_MB": float(R[:, 1].max()),
        "py_heap_peak_MB": float(np.nanmax(R[:, 3])) if a.tracemalloc else None,
        "rss_slope_MB_per_sim_s_second_half": slope_rss,
        "py_heap_slope_MB_per_sim_s_second_half": slope_py,
        "projected_rss_growth_MB_over_20s": slope_rss * 20.0,
        "flat": bool(abs(slope_rss * 20.0) < 50.0),
    }
    for k in (
        "rss_start_MB",
        "rss_end_MB",
        "rss_peak_MB",
        "py_heap_peak_MB",
        "rss_slope_MB_per_sim_s_second_half",
        "py_heap_slope_MB_per_sim_s_second_half",
        "projected_rss_growth_MB_over_20s",
        "flat",
    ):
        print(f"{k:42s} {res[k]}")
    T.write_result("bench_memory", res)


if __name__ == "__main__":
    main()
