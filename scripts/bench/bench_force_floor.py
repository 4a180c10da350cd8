"""Force elements against the engine's floor and a plain-Python version, in the production models.

For the two-stage gearbox (flexible housing at the model's modes) and the quick-start gearbox (rigid and
flexible housing), the same topology and step with (a) our bearings and meshes (compiled laws, all in one
Exudyn item with one user-function call per residual, ``mbs/force_bank.py``, and with it the linear housing
in mounted eigen-coordinates), (a') the bank on the housing with interface nodes (the floor's housing
coordinates: the force elements alone), (a'') one Exudyn item and call per element (the previous
production path), (b) Exudyn's built-in linear connectors (``law='builtin'`` of ``_timedomain.timed_run``),
(c) the straightforward per-connector Python version of the same map laws (``law='legacy'``: the map
evaluated in Python with its full tangent stiffness at every call, per-call adapters, no cache), sensors
off in all so only the force elements differ. Each run times three consecutive windows and keeps the
cheapest (other jobs on a shared machine only add time). Usage::

    python3 scripts/bench/bench_force_floor.py [--duration 0.002]
"""

from __future__ import annotations

import argparse

import _timedomain as T

CASES = (("two_stage_helical", False), ("quickstart", False), ("quickstart", True))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.002)
    p.add_argument("--windows", type=int, default=3, help="timed windows per run; the cheapest counts")
    a = p.parse_args()
    res: dict = {"timed_duration": a.duration, "windows": a.windows, "cases": {}}
    for name, rigid in CASES:
        key = f"{name}_{'rigid' if rigid else 'flexible'}"
        runs = {}
        for run, law, fuse, modal in (
            ("fast", "fast", True, True),
            ("bank_node_housing", "fast", True, False),
            ("separate", "fast", False, False),
            ("builtin", "builtin", True, False),
            ("legacy", "legacy", True, False),
        ):
            if rigid and run == "bank_node_housing":
                continue
            runs[run] = T.timed_run(
                T.make_model(T.model_data(name)),
                rigid_housing=rigid,
                duration=a.duration,
                sensors=False,
                law=law,
                timers=True,
                fuse=fuse,
                modal_housing=modal,
                windows=a.windows,
            )
        us = {k: r["us_per_step_production"] for k, r in runs.items()}
        ratio = us["fast"] / us["builtin"]
        naive = us["legacy"] / us["fast"]
        # one residual evaluation (Exudyn's ODE2RHS timer over initial residual + Newton iterations): what
        # the force elements cost per evaluation, apart from how many evaluations their laws need
        rhs = {
            k: r["exudyn_timer_us_per_step"]["ODE2RHS"] / (r["newton_iterations_per_step"] + 1) for k, r in runs.items()
        }
        res["cases"][key] = {
            "runs": runs,
            "ours_over_builtin": ratio,
            "python_over_ours": naive,
            "separate_over_bank": us["separate"] / us["fast"],
            "rhs_us_per_residual": rhs,
            "ours_over_builtin_per_residual": rhs["fast"] / rhs["builtin"],
        }
        if "bank_node_housing" in us:  # the force elements alone, on the floor's housing coordinates
            res["cases"][key]["bank_on_node_housing_over_builtin"] = us["bank_node_housing"] / us["builtin"]
        extra = f", bank on the node housing {us['bank_node_housing']:6.0f}" if "bank_node_housing" in us else ""
        print(
            f"{key:32s} ours {us['fast']:6.0f} us/step (one item per element: {us['separate']:6.0f}{extra})  built-in "
            f"{us['builtin']:6.0f} us/step  ratio {ratio:.2f}  "
            f"(Newton/step {runs['fast']['newton_iterations_per_step']:.2f} vs "
            f"{runs['builtin']['newton_iterations_per_step']:.2f}); plain Python "
            f"{us['legacy']:6.0f} us/step = {naive:.2f}x ours; per residual {rhs['fast']:.0f} vs "
            f"{rhs['builtin']:.0f} us = {rhs['fast'] / rhs['builtin']:.2f}",
            flush=True,
        )
    T.write_result("bench_force_floor", res)


if __name__ == "__main__":
    main()
