"""Cost per step of the default (quick-start) model and where it goes, all variants in one run.

Rigid and flexible housing; for each: the current code, the bearing law as it was before the fast path
(``legacy``: tangent stiffness every call, no cache), sensors off, the time inside the force bank's user
functions (cost split), bearing laws and mesh law replaced by linear stubs after the warm-up (these patch
the Python laws, so they run one item per element: their Newton iterations per step show what the
non-linear laws cost in iterations), full vs modified Newton and the Jacobian refresh limit, Exudyn's
solver timers and a cProfile of the Python side; ``exudynCPPfast`` in a subprocess
(``EXUDYN_MODULE=fast``, the module is chosen at import). Projects the wall time of the default
operating point (load ramp + settling + recording as ``run_operating_point`` does) from the per-step
cost. Usage::

    python3 scripts/bench/bench_quickstart.py [--duration 0.005] [--repeat 2]
"""

from __future__ import annotations

import argparse
import json

import _timedomain as T

QUICK_CODE = """
import sys, json; sys.path.insert(0, {bench!r})
import _timedomain as T
m = T.make_model(T.model_data('quickstart'))
print(json.dumps(T.timed_run(m, rigid_housing={rigid}, duration={dur})))
"""


def operating_point_steps(model) -> dict:
    """Steps of ``run_operating_point`` on the model's first operating point (upper bound: full settle)."""
    from mbs_gearbox.simulate.operating_point import LOAD_RAMP_FRACTION, LOAD_RAMP_MESH_PERIODS

    op = model.operating_points[0]
    h = model.solver.step
    return {
        "settle_time": op.settle_time,
        "duration": op.duration,
        "step": h,
        "steps_upper_bound": int(round((op.settle_time + op.duration) / h)),
        "load_ramp_note": f"ramp = min({LOAD_RAMP_FRACTION} settle_time, {LOAD_RAMP_MESH_PERIODS} mesh periods), "
        "inside settle_time",
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.005, help="timed simulated time per variant [s]")
    p.add_argument("--repeat", type=int, default=2, help="repeat the base variants (noise estimate)")
    a = p.parse_args()
    model = T.make_model(T.model_data("quickstart"))
    res: dict = {"model": "quickstart", "timed_duration": a.duration, "runs": {}}
    variants = [
        ("current", {}),
        ("legacy_law", {"law": "legacy"}),
        ("sensors_off", {"sensors": False}),
        ("sensors_off_bank_timed", {"sensors": False, "bank_timer": True}),
        ("record_20kHz", {"record_period": 5e-5}),  # 5 samples per period of max_frequency = 4 kHz
        ("bearing_stub", {"law": "stub"}),
        ("bearing_and_mesh_stub", {"law": "stub", "mesh_stub": True}),
        ("bearing_and_mesh_stub_sensors_off", {"law": "stub", "mesh_stub": True, "sensors": False}),
        ("full_newton", {"modified_newton": False, "_fraction": 0.2}),  # a Jacobian every iteration
        ("jacobian_every_step", {"jacobian_every_step": True}),
        ("max_modified_1", {"max_modified": 1}),
        ("max_modified_3", {"max_modified": 3}),
        ("max_modified_8", {"max_modified": 8}),
    ]
    for housing in ("rigid", "flexible"):
        rigid = housing == "rigid"
        runs = res["runs"].setdefault(housing, {})
        for rep in range(a.repeat):
            # all variants interleaved and repeated; the split uses the minimum over the repeats
            for name, kw in variants:
                key = name if rep == 0 else f"{name}#{rep + 1}"
                kw = dict(kw)
                dur = a.duration * kw.pop("_fraction", 1.0)
                r = T.timed_run(model, rigid_housing=rigid, duration=dur, timers=True, **kw)
                runs[key] = r
                print(
                    f"{housing:8s} {key:36s} {r['us_per_step']:8.0f} us/step  "
                    f"{r['newton_iterations_per_step']:.2f} it/step"
                    f"  {r['jacobians_per_step']:.4f} Jac/step",
                    flush=True,
                )
        r = T.timed_run(model, rigid_housing=rigid, duration=a.duration, profile=True)
        runs["current_profiled"] = r
        try:
            runs["exudyn_fast"] = T.in_subprocess(
                QUICK_CODE.format(bench=str(T.RESULTS), rigid=rigid, dur=a.duration), env={"EXUDYN_MODULE": "fast"}
            )
            runs["exudyn_default_subprocess"] = T.in_subprocess(
                QUICK_CODE.format(bench=str(T.RESULTS), rigid=rigid, dur=a.duration), env={"EXUDYN_MODULE": ""}
            )
        except Exception as exc:  # report, do not hide the other figures
            runs["exudyn_fast_error"] = str(exc)
        best = {name: min(runs[k]["us_per_step"] for k in runs if k.split("#")[0] == name) for name, _ in variants}
        c = best["current"]
        timed = min(
            (runs[k] for k in runs if k.split("#")[0] == "sensors_off_bank_timed"), key=lambda r: r["us_per_step"]
        )
        bank = timed["bank_forces_us_per_step"] + timed["bank_jacobian_us_per_step"]
        split = {
            "total_us_per_step": c,
            "sensors_and_step_hook (every step)": c - best["sensors_off"],
            "force_bank_user_functions (Python call, conversions, compiled forces and Jacobian)": bank,
            "rest (Exudyn: bodies, housing, constraint, its side of the user-function calls, linear solve)": best[
                "sensors_off"
            ]
            - bank,
            "newton_iterations_per_step": {
                k: runs[k]["newton_iterations_per_step"]
                for k in ("current", "bearing_stub", "bearing_and_mesh_stub_sensors_off")
            },
            "exudyn_timers_current": runs["current"]["exudyn_timer_us_per_step"],
            "note": "minimum CPU us/step over the repeats; the stubs run one item per element (see docstring)",
        }
        ratios = {
            "legacy_over_current": best["legacy_law"] / c,
            "sensors_off_over_current": best["sensors_off"] / c,
            "record_20kHz_over_current": best["record_20kHz"] / c,
            "full_over_modified_newton": best["full_newton"] / c,
            "jacobian_every_step_over_current": best["jacobian_every_step"] / c,
            "max_modified_1_over_current": best["max_modified_1"] / c,
        }
        res[f"{housing}_best_us_per_step"] = best
        if "exudyn_fast" in runs:
            ratios["exudyn_fast_over_default"] = (
                runs["exudyn_fast"]["us_per_step"] / runs["exudyn_default_subprocess"]["us_per_step"]
            )
        op = operating_point_steps(model)
        op["projected_wall_s_current"] = op["steps_upper_bound"] * runs["current"]["us_per_step_production"] * 1e-6
        op["projected_wall_s_legacy"] = op["steps_upper_bound"] * runs["legacy_law"]["us_per_step_production"] * 1e-6
        res[f"{housing}_split"] = split
        res[f"{housing}_ratios"] = ratios
        res[f"{housing}_operating_point"] = op
        print(json.dumps({"split": split, "ratios": ratios, "operating_point": op}, indent=1, default=float))
    T.write_result("bench_quickstart", res)


if __name__ == "__main__":
    main()
