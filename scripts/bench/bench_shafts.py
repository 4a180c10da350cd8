"""Cost per step with rigid against flexible shafts, both shaft formulations, side by side in one run.

Quick start (rigid housing): every shaft rigid, flexible as Exudyn's spinning FFRF body
(``shafts.formulation = 'ffrf'``) and flexible as the fixed-frame superelement (``'linear'``).
Two-stage gearbox with its flexible housing: input shaft and countershaft flexible in both formulations
(the output shaft stays rigid: it carries the pilot bearing's outer ring), at the model's 10 µs step
(``'ffrf'`` there needs 5 µs for Newton to converge: both are timed, a failure is recorded), and the
20 s run-up projected from the per-step cost. Usage::

    python3 scripts/bench/bench_shafts.py [--duration 0.004]
"""

from __future__ import annotations

import argparse

import _timedomain as T


def _flexible(name: str, formulation: str, skip: tuple[str, ...] = ()) -> dict:
    d = T.model_data(name)
    for s in d["shafts"]:
        if s["name"] not in skip:
            s.update(flexible=True, formulation=formulation)
    return d


def _timed(res: dict, key: str, data: dict, **kw) -> dict | None:
    try:
        r = T.timed_run(T.make_model(data, key), **kw)
    except Exception as exc:  # a Newton failure is a result of this benchmark, not a crash
        res["failures"][key] = str(exc).splitlines()[0][:300]
        print(f"{key:40s} failed: {res['failures'][key]}", flush=True)
        return None
    res["runs"][key] = r
    print(
        f"{key:40s} {r['us_per_step_production']:8.0f} us/step {r['newton_iterations_per_step']:.2f} it/step "
        f"step {r['step']:g} s",
        flush=True,
    )
    return r


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.004)
    a = p.parse_args()
    res: dict = {"timed_duration": a.duration, "runs": {}, "failures": {}}
    rigid = _timed(res, "quickstart_rigid_shafts", T.model_data("quickstart"), rigid_housing=True, duration=a.duration)
    for f in ("ffrf", "linear"):
        r = _timed(
            res, f"quickstart_flexible_shafts_{f}", _flexible("quickstart", f), rigid_housing=True, duration=a.duration
        )
        if r and rigid:
            res[f"quickstart_{f}_over_rigid"] = r["us_per_step_production"] / rigid["us_per_step_production"]
    two = "two_stage_helical"
    base = _timed(res, "two_stage_rigid_shafts", T.model_data(two), rigid_housing=False, duration=a.duration / 2)
    for f, step in (("linear", None), ("ffrf", None), ("ffrf", 5e-6)):
        key = f"two_stage_flexible_shafts_{f}" + (f"_step_{step:g}" if step else "")
        r = _timed(
            res, key, _flexible(two, f, skip=("output",)), rigid_housing=False, duration=a.duration / 2, step=step
        )
        if r:
            steps = T.make_model(T.model_data(two)).runups[0].time / r["step"]
            r["runup_20s_projected_min"] = steps * r["us_per_step_production"] * 1e-6 / 60
            print(f"{'':40s} 20 s run-up projected {r['runup_20s_projected_min']:.0f} min", flush=True)
    if base:
        steps = T.make_model(T.model_data(two)).runups[0].time / base["step"]
        base["runup_20s_projected_min"] = steps * base["us_per_step_production"] * 1e-6 / 60
    T.write_result("bench_shafts", res)


if __name__ == "__main__":
    main()
