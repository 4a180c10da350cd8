"""How long an operating point takes to become steady: from rest with the load ramped in (the earlier start)
against the steady start (static equilibrium plus the linear steady-state response), side by side.

For each model, both starts are simulated for ``--span`` seconds with every sensor recorded; the non-periodic
residual (``analysis.stationarity.band_residual``: largest band-level change of any bearing force or point
velocity between two consecutive windows of whole excitation periods, relative to its fluctuation RMS) is
computed for each pair of consecutive windows, and the settling time is the start of the first pair whose
residual is below 1 %. The wall and CPU time of a whole default operating point follow: the earlier rule
(load ramp, then settling until the mesh-force RMS changes by < 1 % between windows of five mesh periods, at
most ``settle_time``, then the recorded ``duration``) against ``run_operating_point`` now, interleaved A B A B
with ``--repeat`` repeats; median and spread are printed, and a ratio inside the spread is "not resolved".

    python3 scripts/bench/bench_settling.py [--span 0.3] [--repeat 5] [--models quickstart two_stage_helical]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


class Memory:
    """A sink that keeps every sample."""

    def __init__(self):
        self.d: dict[str, list] = {}

    def add_group(self, *args):
        pass

    def append(self, topic, t, v):
        self.d.setdefault(topic, []).append((np.asarray(t), np.atleast_2d(v)))

    def flush(self):
        pass

    def signals(self) -> tuple[np.ndarray, np.ndarray]:
        from mbs_gearbox.simulate.steady_state import residual_channels

        chans = residual_channels(list(self.d))
        t = np.concatenate([a for a, _ in self.d[chans[0][0]]])
        x = np.hstack([np.vstack([b for _, b in self.d[k]])[: len(t), c] for k, c in chans])
        return t, x


def _build(model, steady: bool, ramp: float):
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.simulate.steady_state import steady_start

    op = model.operating_points[0]
    gb = build_gearbox(
        prepare(model, op.torque, op.speed_rpm), profile=SpeedProfile(op.speed_rpm * math.pi / 30), load_ramp=ramp
    )
    if steady:
        steady_start(gb, model.solver.step, model.solver.max_frequency)
    return gb


def settling_time(model, steady: bool, span: float) -> dict:
    """Simulated time until two consecutive windows are steady to 1 %, and the residual of every pair."""
    from mbs_gearbox.analysis.stationarity import band_residual
    from mbs_gearbox.parts import derive
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
    from mbs_gearbox.simulate.operating_point import LOAD_RAMP_MESH_PERIODS, MAX_MODIFIED_NEWTON
    from mbs_gearbox.simulate.steady_state import settle_window

    op = model.operating_points[0]
    parts = derive(model, torque=op.torque)
    speed = op.speed_rpm * math.pi / 30
    f_max = model.solver.max_frequency
    window, _ = settle_window(model, parts, speed, f_max, 0.5)
    f_mesh = min(parts.mesh_frequency(p.name, op.speed_rpm) for p in parts.pairs)
    ramp = 0.0 if steady else min(0.5 * op.settle_time, LOAD_RAMP_MESH_PERIODS / f_mesh)
    gb = _build(model, steady, ramp)
    sink = Memory()
    st = IntegratorSettings(
        step=model.solver.step,
        progress=False,
        relative_tolerance=model.solver.newton_tolerance,
        max_modified_newton_iterations=MAX_MODIFIED_NEWTON,
    )
    sim = Simulation(gb.mbs, st, gb.sensors, sink, gb.load_probes)
    sim.run(span)
    t, x = sink.signals()
    fs = 1.0 / float(np.median(np.diff(t)))
    n = int(round(window * fs))
    pairs = []
    k = int(round(ramp * fs))
    while k + 2 * n <= len(t):
        r, band = band_residual(x[k : k + n], x[k + n : k + 2 * n], fs, f_max)
        pairs.append({"start_s": float(t[k]), "residual": r, "band_Hz": band})
        k += n
    steady_from = next((p["start_s"] for p in pairs if p["residual"] <= 0.01), None)
    return {"window_s": window, "load_ramp_s": ramp, "pairs": pairs, "steady_from_s": steady_from}


def legacy_operating_point(model, out: Path) -> float:
    """The earlier default run: load ramp, mesh-force RMS settling, ``duration`` recorded (into memory)."""
    from mbs_gearbox.parts import derive
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
    from mbs_gearbox.simulate.operating_point import LOAD_RAMP_MESH_PERIODS, MAX_MODIFIED_NEWTON

    op = model.operating_points[0]
    parts = derive(model, torque=op.torque)
    f_mesh = min(parts.mesh_frequency(p.name, op.speed_rpm) for p in parts.pairs)
    ramp = min(0.5 * op.settle_time, LOAD_RAMP_MESH_PERIODS / f_mesh)
    gb = _build(model, False, ramp)
    st = IntegratorSettings(
        step=model.solver.step,
        progress=False,
        relative_tolerance=model.solver.newton_tolerance,
        max_modified_newton_iterations=MAX_MODIFIED_NEWTON,
    )
    sim = Simulation(gb.mbs, st, gb.sensors, Memory(), gb.load_probes)
    window = min(max(5 / f_mesh, 10 * model.solver.step), op.settle_time)
    first = next(iter(gb.meshes.values()))
    sim.settle(lambda m: 0.0, ramp, rel_tol=1.0, max_time=ramp)
    sim.settle(lambda m: first.evaluate(m, m.systemData.GetTime())[1], window, rel_tol=0.01, max_time=op.settle_time)
    sim.run(op.duration)
    sim.finalize()
    return sim.time


def new_operating_point(model, out: Path) -> float:
    from mbs_gearbox.simulate.operating_point import run_operating_point

    r = run_operating_point(model, output=out, progress=False)
    return r.summary["simulated_time"]


def _timed(fn, *args) -> tuple[float, float, float]:
    w, c = time.perf_counter(), time.process_time()
    sim = fn(*args)
    return time.perf_counter() - w, time.process_time() - c, sim


def main() -> None:
    from mbs_gearbox.model import load

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--span", type=float, default=0.3, help="simulated time of the settling comparison [s]")
    p.add_argument("--repeat", type=int, default=5, help="interleaved repeats of the whole operating point")
    p.add_argument("--models", nargs="+", default=["quickstart", "two_stage_helical"])
    a = p.parse_args()
    out: dict = {}
    for name in a.models:
        model = load(ROOT / "models" / f"{name}.toml")
        res = {"from_rest": settling_time(model, False, a.span), "steady_start": settling_time(model, True, a.span)}
        rest, new = res["from_rest"]["steady_from_s"], res["steady_start"]["steady_from_s"]
        print(f"{name}: windows of {1e3 * res['steady_start']['window_s']:.4g} ms")
        for k in ("from_rest", "steady_start"):
            rs = ", ".join(f"{100 * q['residual']:.2g}" for q in res[k]["pairs"])
            print(f"  {k:13s} residual per window pair [%]: {rs}; steady (1 %) from {res[k]['steady_from_s']} s")
        if rest is not None and new is not None:
            # a steady start's first steady pair is part of its recording: its settling is at most one window
            w = res["steady_start"]["window_s"]
            res["settling_ratio"] = rest / max(new, w)
            print(
                f"  steady from {rest:.4g} s (from rest) and {new:.4g} s (steady start): settling "
                f"{res['settling_ratio']:.1f}x shorter (the steady start counted as at least one window, {w:.4g} s)"
            )
        else:
            print(f"  steady from {rest} s (from rest; None: not within {a.span} s) and {new} s (steady start)")
        times: dict[str, list] = {"earlier_rule": [], "now": []}
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(a.repeat):
                for key, fn in (("earlier_rule", legacy_operating_point), ("now", new_operating_point)):
                    times[key].append(_timed(fn, model, Path(tmp) / f"{key}{i}.mcap"))
        summary = {}
        for key, runs in times.items():
            wall = [r[0] for r in runs]
            cpu = [r[1] for r in runs]
            summary[key] = {
                "simulated_s": runs[0][2],
                "wall_median_s": statistics.median(wall),
                "wall_spread_s": max(wall) - min(wall),
                "cpu_median_s": statistics.median(cpu),
                "cpu_spread_s": max(cpu) - min(cpu),
            }
        ratio = summary["earlier_rule"]["cpu_median_s"] / summary["now"]["cpu_median_s"]
        noise = max(summary[k]["cpu_spread_s"] / summary[k]["cpu_median_s"] for k in summary)
        summary["cpu_ratio_earlier_over_now"] = ratio
        summary["noise"] = noise
        res["whole_operating_point"] = summary
        verdict = "not resolved" if abs(ratio - 1.0) < noise else ("now faster" if ratio > 1 else "now slower")
        for key in ("earlier_rule", "now"):
            s = summary[key]
            print(
                f"  default operating point, {key:12s}: {s['simulated_s']:.4g} s simulated, CPU "
                f"{s['cpu_median_s']:.2f} s (spread {s['cpu_spread_s']:.2f}), wall {s['wall_median_s']:.2f} s"
            )
        print(f"  CPU earlier / now = {ratio:.2f} (noise {noise:.2f}): {verdict}")
        out[name] = res
    (HERE / "bench_settling.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
