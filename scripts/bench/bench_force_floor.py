"""Force elements against the engine's floor and a plain-Python version, in the production models.

For the two-stage gearbox (flexible housing at the model's modes) and the quick-start gearbox (flexible and
rigid housing), the same topology and step with (a) our bearings and meshes (compiled laws, all in one
Exudyn item with one user-function call per residual, ``mbs/force_bank.py``, and with it the linear housing
in mounted eigen-coordinates), (a') the bank on the housing with interface nodes (the floor's housing
coordinates: the force elements alone), (a'') one Exudyn item and call per element, (b) Exudyn's built-in
linear connectors (``law='builtin'`` of ``_timedomain.build``), (c) the straightforward per-connector Python
version of the same map laws (``law='legacy'``: the map evaluated in Python with its full tangent stiffness at
every call, per-call adapters, no cache), sensors off in all so only the force elements differ. A copy of (a)
with the bank's two user functions timed on the wall clock (``bank_clock='wall'``) splits ours into the bank's
share (its Python side: argument conversion, dispatch, compiled kernels; per residual, as it costs inside the
simulation with the caches the solver leaves) and the rest of the step, whose ratio to the floor's wall time is
what a bank at no cost would reach (Newton iterations, Exudyn's call of the user function).

Method: every variant of a model is built and warmed up once, then all are timed interleaved in this one
process (a a' a'' b c a a' a'' b c …, the timed copy after a) over ``--repeat`` windows of ``--window`` simulated
seconds each. The figure is the **CPU time of this process** per step (Exudyn runs single-threaded here; other
jobs on the shared machine disturb it far less than wall time), with the Jacobian updates counted at the production
chunking (``_timedomain.TimedSimulation.window``). Per variant the median, the range (min–max) and the
interquartile range of the repeats; every ratio is the ratio of medians next to its noise, the sum of both
variants' relative interquartile ranges (``_timedomain.ratio``), and is printed "not resolved" when it is
closer to 1 than that. The residual's cost is Exudyn's ODE2RHS timer (wall time) scaled to CPU time by the
window's CPU / wall ratio. The load average is printed at the start and at the end. The variants' patches act
on the build or on their own law instances only, so all six interleave safely. Usage::

    python3 scripts/bench/bench_force_floor.py [--window 0.02] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os

import _timedomain as T

CASES = (("two_stage_helical", False), ("quickstart", False), ("quickstart", True))
# name: law, fuse, modal housing, the bank's user functions timed on the wall clock
VARIANTS = {
    "fast": ("fast", True, True, False),
    "bank_timed": ("fast", True, True, True),
    "bank_node_housing": ("fast", True, False, False),
    "separate": ("fast", False, False, False),
    "builtin": ("builtin", True, False, False),
    "legacy": ("legacy", True, False, False),
}
LABEL = {
    "fast": "ours (bank, modal housing)",
    "bank_timed": "ours, the bank timed",
    "bank_node_housing": "bank on the node housing",
    "separate": "one item per element",
    "builtin": "built-in (floor)",
    "legacy": "plain Python",
}


def run_case(name: str, rigid: bool, window: float, repeat: int) -> dict:
    """Build every variant of one model, time them interleaved; figures, spreads and ratios."""
    sims = {
        k: T.build(
            T.make_model(T.model_data(name)),
            rigid_housing=rigid,
            sensors=False,
            law=law,
            fuse=fuse,
            modal_housing=modal,
            bank_timer=timed,
            bank_clock="wall",
        )
        for k, (law, fuse, modal, timed) in VARIANTS.items()
        if not (rigid and k == "bank_node_housing")  # no housing nodes to put the bank on
    }
    try:
        runs = T.interleave({k: (lambda s=s: s.window(window)) for k, s in sims.items()}, repeat)
    finally:
        for s in sims.values():
            s.close()

    def figures(key: str) -> dict:
        return {k: [r[key] for r in rs] for k, rs in runs.items()}

    us, rhs = figures("us_per_step_production"), figures("rhs_us_per_residual")
    wall, newton = figures("wall_us_per_step"), figures("newton_iterations_per_step")
    ratios = {
        "ours_over_builtin": T.ratio(us["fast"], us["builtin"]),
        "ours_over_builtin_per_residual": T.ratio(rhs["fast"], rhs["builtin"]),
        "python_over_ours": T.ratio(us["legacy"], us["fast"]),
        "separate_over_bank": T.ratio(us["separate"], us["fast"]),
    }
    if "bank_node_housing" in us:  # the force elements alone, on the floor's housing coordinates
        ratios["bank_on_node_housing_over_builtin"] = T.ratio(us["bank_node_housing"], us["builtin"])
    # wall time inside the bank's user functions (Python side: argument conversion, dispatch, kernels) per window:
    # what the step costs without them, against the floor, and the bank's cost per residual in the simulation
    timed = runs["bank_timed"]
    bank = [r["bank_forces_us_per_step"] + r["bank_jacobian_us_per_step"] for r in timed]
    without = [r["wall_us_per_step"] - b for r, b in zip(timed, bank)]
    ratios["ours_without_bank_over_builtin"] = T.ratio(without, wall["builtin"])
    bank_split = {
        "bank_us_per_step": T.spread(bank),
        "bank_us_per_residual": T.spread([r["bank_forces_us_per_step"] / r["residuals_per_step"] for r in timed]),
        "without_bank_us_per_step": T.spread(without),
    }
    return {
        "us_per_step": {k: T.spread(x) for k, x in us.items()},
        "wall_us_per_step": {k: T.spread(x) for k, x in wall.items()},
        "rhs_us_per_residual": {k: T.spread(x) for k, x in rhs.items()},
        "newton_iterations_per_step": {k: T.spread(x)["median"] for k, x in newton.items()},
        "bank_wall": bank_split,
        "ratios": ratios,
        # the plain figures, as the suite summary (run_all.py) reads them
        **{k: r["ratio"] for k, r in ratios.items()},
        "windows": runs,
    }


def report(key: str, c: dict) -> None:
    print(f"{key}: CPU us/step, median [min-max] (IQR / median) of the repeats; Newton it./step; CPU us per residual")
    for k, s in c["us_per_step"].items():
        r = c["rhs_us_per_residual"][k]
        print(
            f"  {LABEL[k]:28s} {s['median']:7.0f} [{s['min']:.0f}-{s['max']:.0f}] (IQR {s['relative_spread']:5.1%})"
            f"  Newton {c['newton_iterations_per_step'][k]:.2f}  residual {r['median']:5.1f} us"
        )
    b = c["bank_wall"]
    print(
        f"  bank's user functions (wall)    {b['bank_us_per_step']['median']:7.0f} us/step, "
        f"{b['bank_us_per_residual']['median']:5.1f} us per residual; the step without them "
        f"{b['without_bank_us_per_step']['median']:.0f} us (wall)"
    )
    text = {
        "ours_over_builtin": "ours / floor",
        "ours_without_bank_over_builtin": "ours without the bank / floor",
        "ours_over_builtin_per_residual": "ours / floor per residual",
        "bank_on_node_housing_over_builtin": "bank on the node housing / floor",
        "separate_over_bank": "one item per element / ours",
        "python_over_ours": "plain Python / ours",
    }
    for k, label in text.items():
        if k in c["ratios"]:
            print(f"  {label:34s} {T.ratio_text(c['ratios'][k])}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--window", type=float, default=0.02, help="simulated seconds per timed window (>= 0.02)")
    p.add_argument("--repeat", type=int, default=5, help="interleaved windows per variant (>= 5)")
    p.add_argument("--cases", nargs="+", help="only these cases (e.g. quickstart_rigid)")
    a = p.parse_args()
    load0 = os.getloadavg()
    print(f"load average at start {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}", flush=True)
    res: dict = {"window_s": a.window, "repeat": a.repeat, "load_average_start": list(load0), "cases": {}}
    for name, rigid in CASES:
        key = f"{name}_{'rigid' if rigid else 'flexible'}"
        if a.cases and key not in a.cases:
            continue
        res["cases"][key] = run_case(name, rigid, a.window, a.repeat)
        report(key, res["cases"][key])
    load1 = os.getloadavg()
    print(f"load average at end {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    res["load_average_end"] = list(load1)
    T.write_result("bench_force_floor", res)


if __name__ == "__main__":
    main()
