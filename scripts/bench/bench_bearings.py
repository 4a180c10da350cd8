"""Cost per step against the number of stiffness-map bearings (0 to 6), quick-start model, one run.

Variants of ``models/quickstart.toml`` in memory: the first n of its 4 bearing seats keep their
deep-groove stiffness-map law, the others become built-in linear connectors (``type = "linear"``:
Exudyn's ``RigidBodySpringDamper`` without user function) of similar stiffness; n = 5, 6 add map
bearings at a middle station of the input and the output shaft. n = 0 is the same topology with only
built-in bearing connectors, so ``ratio_to_builtin`` is the overhead of our bearing elements (goal:
<= 1.25), per housing kind. Usage::

    python3 scripts/bench/bench_bearings.py [--duration 0.005] [--flexible]
"""

from __future__ import annotations

import argparse
import copy

import _timedomain as T

LINEAR = dict(type="linear", radial_stiffness=2e8, axial_stiffness=1e8, tilt_stiffness=1e4)
#: extra seats on the thicker middle segments (40 / 45 mm): 6208- and 6209-like deep-groove geometry
MID = {
    "input": dict(
        bore=0.040, outer_diameter=0.080, width=0.018, pitch_diameter=0.060, element_diameter=0.0127, element_count=9
    ),
    "output": dict(
        bore=0.045, outer_diameter=0.085, width=0.019, pitch_diameter=0.065, element_diameter=0.0127, element_count=10
    ),
}


def variant(n_map: int) -> dict:
    d = T.model_data("quickstart")
    seats = d["bearings"]
    extra = []
    for shaft, name in (("input", "in_mid"), ("output", "out_mid")):
        b = copy.deepcopy(next(x for x in seats if x["shaft"] == shaft))
        b.update(name=name, axial_position=0.035, **MID[shaft])
        extra.append(b)
    for i, b in enumerate(seats):
        if i >= n_map:
            b.update(LINEAR)
    d["bearings"] = seats + extra[: max(0, n_map - 4)]
    return d


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.005)
    p.add_argument("--flexible", action="store_true", help="also the flexible housing")
    a = p.parse_args()
    res: dict = {"model": "quickstart variants", "timed_duration": a.duration, "runs": {}}
    for housing in ("rigid", "flexible") if a.flexible else ("rigid",):
        runs = res["runs"].setdefault(housing, {})
        for n in range(0, 7):
            r = T.timed_run(
                T.make_model(variant(n), f"bearings_{n}"), rigid_housing=housing == "rigid", duration=a.duration
            )
            runs[str(n)] = r
            base = runs["0"]["us_per_step"]
            r["ratio_to_builtin"] = r["us_per_step"] / base
            print(
                f"{housing:8s} {n} map bearings: {r['us_per_step']:8.0f} us/step ratio {r['ratio_to_builtin']:.2f} "
                f"{r['newton_iterations_per_step']:.2f} it/step {r['bearing_law_evaluations_per_step']:.1f} law "
                "evaluations/step",
                flush=True,
            )
        if "4" in runs:
            res[f"{housing}_marginal_us_per_map_bearing"] = (runs["4"]["us_per_step"] - runs["0"]["us_per_step"]) / 4
    T.write_result("bench_bearings", res)


if __name__ == "__main__":
    main()
