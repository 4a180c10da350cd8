"""MCAP write and read throughput at the data volume of the two-stage model's 20 s run-up.

The topic layout is the one ``build_gearbox`` records (docs/recording.md) for the two-stage model with
its flexible housing: shafts, meshes, bearings, mounts, housing modal coordinates and velocities, frame
velocity, housing points, drive torque. The full run-up at the model's sampling (``record_rate`` 0 =
every step) would be several GB; a slice of ``--slice`` seconds is written in the chunks the integrator
uses (0.01 s simulated per drain) and read back, and the throughput is extrapolated to the full volume.
Usage::

    python3 scripts/bench/bench_mcap.py [--slice 0.2] [--modes N]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import _timedomain as T
import numpy as np


def topic_layout(model, n_modes: int) -> dict[str, int]:
    from mbs_gearbox.record import topics as RT

    t = {RT.shaft_speed(s.name): 2 for s in model.shafts}
    t.update({RT.mesh_dte(p.name): 3 for p in model.gear_pairs})
    t.update({RT.bearing_force(b.name): 6 for b in model.bearings})
    t.update({RT.mount_force(m.name): 3 for m in model.housing.mounts})
    t.update({k.topic(): n_modes for k in (RT.HOUSING_MODAL_COORDINATES, RT.HOUSING_MODAL_VELOCITIES)})
    t[RT.HOUSING_FRAME_VELOCITY.topic()] = 6
    t.update({RT.housing_point_velocity(p.name): 3 for p in model.housing.points})
    t[RT.DRIVE_TORQUE.topic()] = 1
    return t


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--slice", type=float, default=0.2, help="simulated seconds written and read [s]")
    p.add_argument("--modes", type=int, default=None, help="total housing modes (default: the cached model's)")
    a = p.parse_args()
    from mbs_gearbox.record import Recorder, read_mcap

    model = T.make_model(T.model_data("two_stage_helical"))
    n_modes = a.modes
    if n_modes is None:
        from mbs_gearbox.parts.frame import model_frame
        from mbs_gearbox.parts.housing import reduced_housing

        n_modes = reduced_housing(model, model_frame(model))[2].n_modes
    layout = topic_layout(model, n_modes)
    h = model.solver.step
    rate = model.solver.record_rate or 1.0 / h
    runup = model.runups[0].time
    n_slice = int(round(a.slice * rate))
    chunk = int(round(0.01 * rate))
    channels = sum(layout.values())
    rng = np.random.default_rng(0)
    data = {k: rng.standard_normal((chunk, n)) for k, n in layout.items()}
    with tempfile.TemporaryDirectory(dir=os.environ.get("TMPDIR")) as tmp:
        path = Path(tmp) / "slice.mcap"
        w = time.perf_counter()
        rec = Recorder().open(path, {"model_hash": "bench"})
        for k, n in layout.items():
            rec.add_group(k, [f"c{i}" for i in range(n)], ["-"] * n, "benchmark")
        for c0 in range(0, n_slice, chunk):
            t = (c0 + np.arange(chunk)) / rate
            for k in layout:
                rec.append(k, t, data[k])
            rec.flush()
        rec.close()
        t_write = time.perf_counter() - w
        size = path.stat().st_size
        w = time.perf_counter()
        back = read_mcap(path)
        t_read = time.perf_counter() - w
        n_read = int(sum(g.values.size for g in back.values()))
    payload = n_slice * (channels + 1) * 8  # values + time stamps, float64
    full = payload * runup / a.slice
    res = {
        "model": "two_stage_helical",
        "housing_modes_total": n_modes,
        "channels": channels,
        "topics": len(layout),
        "sample_rate_hz": rate,
        "slice_s": a.slice,
        "slice_samples": n_slice,
        "file_bytes_slice": size,
        "write_s": t_write,
        "read_s": t_read,
        "write_MB_per_s": payload / t_write / 1e6,
        "read_MB_per_s": payload / t_read / 1e6,
        "runup_s": runup,
        "runup_payload_GB": full / 1e9,
        "runup_projected_write_s": t_write * runup / a.slice,
        "runup_projected_read_s": t_read * runup / a.slice,
        "values_read_back": n_read,
        "note": "projection linear in the data volume (block-wise writer, one chunk per 0.01 s simulated)",
    }
    for k in (
        "channels",
        "sample_rate_hz",
        "write_MB_per_s",
        "read_MB_per_s",
        "runup_payload_GB",
        "runup_projected_write_s",
        "runup_projected_read_s",
    ):
        print(f"{k:28s} {res[k]:.4g}")
    T.write_result("bench_mcap", res)


if __name__ == "__main__":
    main()
