"""Newton iterations per step against accuracy: what the engine floor's single iteration would cost.

The built-in linear connectors converge in one Newton iteration per step; our non-linear, position-
dependent laws (mesh stiffness over the mesh cycle, Hertzian bearings) need about two with the
Jacobian kept for a chunk. This benchmark runs the quick-start operating point (rigid housing) with
looser Newton tolerances and measures, against a tight reference run, the error of every recorded
bearing-force and mesh channel as RMS(difference) / RMS(fluctuation about its mean). Usage::

    python3 scripts/bench/bench_newton_tolerance.py [--duration 0.03]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import _timedomain as T
import numpy as np

# (name, solver.newton_tolerance = newton.relativeTolerance, newton.absoluteTolerance [N]): a tight
# reference, the model default, looser ones (None: the default)
CASES = (
    ("reference", 1e-8, 1e-7),
    ("production", None, None),
    ("absolute_1e-2", None, 1e-2),
    ("absolute_1", None, 1.0),
    ("relative_1e-4", 1e-4, None),
    ("relative_1e-3", 1e-3, None),
    ("relative_1e-2", 1e-2, None),
)


def _run(rel: float | None, abs_: float | None, duration: float, out: Path) -> tuple[dict, float]:
    import mbs_gearbox.simulate.operating_point as op
    from mbs_gearbox.simulate.integrator import IntegratorSettings

    data = T.model_data("quickstart")
    if rel is not None:
        data.setdefault("solver", {})["newton_tolerance"] = rel
    model = T.make_model(data)
    saved = op.IntegratorSettings
    if abs_ is not None:  # not a model key (a force floor of 1e-6 N is far below any signal)
        op.IntegratorSettings = lambda **k: IntegratorSettings(**{**k, "absolute_tolerance": abs_})
    try:
        cpu = time.process_time()
        r = op.run_operating_point(model, duration=duration, output=out, rigid_housing=True, progress=False)
        return r.summary, time.process_time() - cpu
    finally:
        op.IntegratorSettings = saved


def _errors(ref, run) -> dict:
    """Worst RMS(diff)/RMS(fluctuation) per topic over bearing-force and mesh channels."""
    from mbs_gearbox.record import topics

    worst = {}
    for topic in ref.topics_of(topics.BEARING_FORCE) + ref.topics_of(topics.MESH_DTE):
        a, b = np.asarray(ref.group(topic).values), np.asarray(run.group(topic).values)
        n = min(len(a), len(b))
        a, b = a[:n], b[:n]
        fluct = np.sqrt(((a - a.mean(axis=0)) ** 2).mean(axis=0))
        keep = fluct > 1e-6 * np.abs(a).max(axis=0)  # skip channels that do not fluctuate
        if keep.any():
            e = np.sqrt(((a - b) ** 2).mean(axis=0))[keep] / fluct[keep]
            worst[topic] = float(e.max())
    return worst


def main() -> None:
    from mbs_gearbox.record import Run

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.03, help="recorded time [s] after settling")
    a = p.parse_args()
    res: dict = {"model": "quickstart (rigid housing)", "recorded_duration": a.duration, "cases": {}}
    with tempfile.TemporaryDirectory() as tmp:
        data = {}
        for name, rel, abs_ in CASES:
            path = Path(tmp) / f"{name}.mcap"
            summary, cpu = _run(rel, abs_, a.duration, path)
            data[name] = Run(path)
            res["cases"][name] = {
                "relative_tolerance": rel,
                "absolute_tolerance": abs_,
                "newton_iterations_per_step": summary["newton_iterations_per_step"],
                "us_per_step": summary["us_per_step"],
                "cpu_s": cpu,
            }
        for name, c in res["cases"].items():
            err = _errors(data["reference"], data[name])
            c["worst_error_by_topic"] = err
            c["worst_error"] = max(err.values()) if err else 0.0
            print(
                f"{name:16s} Newton it./step {c['newton_iterations_per_step']:.2f}  {c['us_per_step']:6.0f} us/step  "
                f"worst force error {100 * c['worst_error']:.3g} % of the fluctuation RMS",
                flush=True,
            )
    T.write_result("bench_newton_tolerance", res)


if __name__ == "__main__":
    main()
