"""Cost per step of the two-stage gearbox with the housing at 50, 100 and 200 modes (and rigid).

The housing is the linear Craig-Bampton superelement (``housing.formulation = 'linear'``, the default);
the same housing as Exudyn's FFRF body (``'ffrf'``) is timed side by side at some mode counts.

Model variants are made in memory from ``models/two_stage_helical.toml`` (``housing.modes``); the reduced
housings come from the on-disk cache (build time reported separately). Checks the goal "cost per step
at most linear in housing modes between 50 and 200" (ratio of the per-step cost increments against
the mode ratio) and projects the wall time of the model's 20 s run-up from the per-step cost at the
model's own mode count (interpolated linearly in modes). Usage::

    python3 scripts/bench/bench_housing_modes.py [--duration 0.002] [--modes 50 100 200]
"""

from __future__ import annotations

import argparse
import json

import _timedomain as T
import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.002)
    p.add_argument("--modes", type=int, nargs="+", default=[50, 100, 200])
    p.add_argument(
        "--ffrf-modes",
        type=int,
        nargs="*",
        default=[50, 200],
        help="also time these mode counts with formulation = 'ffrf'",
    )
    a = p.parse_args()
    base = T.model_data("two_stage_helical")
    res: dict = {"model": "two_stage_helical", "timed_duration": a.duration, "runs": {}}
    m0 = T.make_model(base)
    r = T.timed_run(m0, rigid_housing=True, duration=a.duration, timers=True)
    res["runs"]["rigid"] = r
    print(f"rigid          {r['us_per_step']:8.0f} us/step {r['newton_iterations_per_step']:.2f} it/step", flush=True)
    for n in a.modes:
        d = T.model_data("two_stage_helical")
        d["housing"]["modes"] = n
        r = T.timed_run(T.make_model(d), rigid_housing=False, duration=a.duration, timers=True)
        res["runs"][f"modes_{n}"] = r
        print(
            f"{n:4d} modes ({r['modes']:3d} total) {r['us_per_step']:8.0f} us/step "
            f"({r['us_per_step_production']:.0f} at production chunking, Jacobian {r['jacobian_ms']:.0f} ms) "
            f"{r['newton_iterations_per_step']:.2f} it/step build {r['build_time_s']:.1f} s "
            f"{r['jacobians_per_step']:.4f} Jac/step",
            flush=True,
        )
    # the same housing as Exudyn's floating-frame body (formulation = 'ffrf'), side by side
    for n in a.ffrf_modes:
        d = T.model_data("two_stage_helical")
        d["housing"]["modes"] = n
        d["housing"]["formulation"] = "ffrf"
        r = T.timed_run(T.make_model(d), rigid_housing=False, duration=a.duration, timers=True)
        res["runs"][f"ffrf_modes_{n}"] = r
        lin = res["runs"].get(f"modes_{n}")
        ratio = r["us_per_step_production"] / lin["us_per_step_production"] if lin else float("nan")
        res.setdefault("ffrf_over_linear", {})[str(n)] = ratio
        print(
            f"{n:4d} modes FFRF body {r['us_per_step_production']:8.0f} us/step at production chunking: "
            f"{ratio:.2f}x the superelement",
            flush=True,
        )
    modes = np.array([res["runs"][f"modes_{n}"]["modes"] for n in a.modes], float)
    # production chunking (one Jacobian per 0.01 s chunk), see _timedomain.timed_run
    cost = np.array([res["runs"][f"modes_{n}"]["us_per_step_production"] for n in a.modes])
    rigid = res["runs"]["rigid"]["us_per_step_production"]
    lin = {}
    if len(modes) >= 2:
        # linear or better: doubling the modes must not more than double the flexible part of the step cost
        for i in range(1, len(modes)):
            lin[f"{int(modes[i - 1])}->{int(modes[i])}"] = {
                "mode_ratio": modes[i] / modes[0],
                "flexible_cost_ratio": (cost[i] - rigid) / (cost[0] - rigid),
                "total_cost_ratio": cost[i] / cost[0],
            }
        exponent = float(np.polyfit(np.log(modes), np.log(cost - rigid), 1)[0])
        total = float(np.polyfit(np.log(modes), np.log(cost), 1)[0])
        res["scaling"] = {
            "pairs": lin,
            "fitted_exponent_flexible_part": exponent,
            "fitted_exponent_total": total,
            "at_most_linear": bool(exponent <= 1.0 + 0.1),
        }
    own = T.make_model(base)
    runup = own.runups[0]
    n_model = base["housing"]["modes"]
    from mbs_gearbox.parts.frame import model_frame
    from mbs_gearbox.parts.housing import reduced_housing

    n_total = reduced_housing(own, model_frame(own))[2].n_modes
    us = float(np.interp(n_total, modes, cost))
    steps = runup.time / own.solver.step
    res["runup_projection"] = {
        "ramp_time_s": runup.time,
        "step": own.solver.step,
        "steps": steps,
        "model_modes_setting": n_model,
        "model_total_modes": n_total,
        "us_per_step_interpolated": us,
        "projected_wall_min": steps * us * 1e-6 / 60,
        "note": "per-step cost from a short timed window at the model's drive speed, "
        "interpolated in modes; excludes recording (see bench_mcap)",
    }
    print(json.dumps({"scaling": res.get("scaling"), "runup": res["runup_projection"]}, indent=1, default=float))
    T.write_result("bench_housing_modes", res)


if __name__ == "__main__":
    main()
