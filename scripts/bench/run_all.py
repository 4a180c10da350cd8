"""Run the time-domain benchmark suite (short simulated times, < 30 min) and write ``bench-results.json``.

Each benchmark runs in its own interpreter (so ``exudynCPPfast`` can be chosen per run and one crash
does not end the suite) and writes its own JSON next to ``bench-results.json``; this script gathers them
and evaluates the performance goals of issue 10. All per-step figures come from short timed windows
after a warm-up and are extrapolated linearly to long runs (the step cost is stationary once the
bearings are loaded). Timings on a shared machine are noisy: compare ratios measured in one run.
Usage::

    python3 scripts/bench/run_all.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import _timedomain as T

HERE = Path(__file__).resolve().parent

SUITE = [
    ("bench_bearing_law", ["--number", "3000", "--repeat", "5"]),
    ("bench_quickstart", ["--duration", "0.005", "--repeat", "2"]),
    ("bench_housing_modes", ["--duration", "0.002"]),
    ("bench_bearings", ["--duration", "0.004"]),
    ("bench_shafts", ["--duration", "0.004"]),
    ("bench_force_elements", ["--duration", "0.04", "--out", str(HERE / "bench_force_elements.json")]),
    ("bench_force_floor", ["--window", "0.02", "--repeat", "5"]),
    ("bench_newton_tolerance", ["--duration", "0.03"]),
    ("bench_mcap", ["--slice", "0.2"]),
    ("bench_memory", ["--duration", "0.1"]),
]
QUICK = {
    "bench_quickstart": ["--duration", "0.002", "--repeat", "1"],
    "bench_housing_modes": ["--duration", "0.001", "--modes", "50", "100", "--ffrf-modes", "50"],
    "bench_memory": ["--duration", "0.05"],
    "bench_force_elements": ["--duration", "0.01", "--out", str(HERE / "bench_force_elements.json")],
}


def _load(name: str) -> dict | None:
    p = HERE / f"{name}.json"
    return json.loads(p.read_text()) if p.exists() else None


def goals(r: dict) -> dict:
    """Issue-10 goals from the gathered results (None where a benchmark is missing)."""
    g: dict = {}
    q = r.get("bench_quickstart")
    b = r.get("bench_bearings")
    fe = r.get("bench_force_elements")
    if fe:
        runs = fe["runs"]
        # the generic per-element Python user-function elements of mbs/examples.py (linear laws), not the
        # production force bank, whose goals are the bench_force_floor lines below
        g["python_user_function_elements_over_builtin (example gear pair, linear laws)"] = runs["python"][
            "ratio_to_builtin"
        ]
        g["naive_python_over_python_user_function_elements (example gear pair, linear laws)"] = (
            runs["naive"]["us_per_step"] / runs["python"]["us_per_step"]
        )
    ff = r.get("bench_force_floor")
    if ff:
        for case, c in ff["cases"].items():
            g[f"force_elements_over_builtin ({case}, production laws; goal <= 1.25)"] = c["ours_over_builtin"]
            if "ours_over_builtin_per_residual" in c:
                g[f"force_elements_over_builtin per residual evaluation ({case})"] = c["ours_over_builtin_per_residual"]
            g[f"plain_python_over_ours ({case}, production laws; goal >= 5)"] = c["python_over_ours"]
            if "separate_over_bank" in c:
                g[f"one_item_per_element_over_force_bank ({case})"] = c["separate_over_bank"]
            if "ours_without_bank_over_builtin" in c:
                g[f"step_without_the_force_bank's_calls_over_builtin ({case}; wall)"] = c[
                    "ours_without_bank_over_builtin"
                ]
            if "bank_on_node_housing_over_builtin" in c:
                g[f"force_bank_on_the_floor's_node_housing_over_builtin ({case}; goal <= 1.25)"] = c[
                    "bank_on_node_housing_over_builtin"
                ]
    nt = r.get("bench_newton_tolerance")
    if nt:
        for name, c in nt["cases"].items():
            g[f"newton_{name}: iterations per step / worst force error of the fluctuation"] = [
                c["newton_iterations_per_step"],
                c["worst_error"],
            ]
    if b:
        for housing, runs in b["runs"].items():
            if "4" in runs:
                g[f"4_map_bearings_over_builtin_linear ({housing} housing; goal <= 1.25)"] = runs["4"][
                    "ratio_to_builtin"
                ]
    if q:
        for housing in ("rigid", "flexible"):
            if f"{housing}_ratios" in q:
                g[f"legacy_law_over_current ({housing} housing)"] = q[f"{housing}_ratios"]["legacy_over_current"]
                op = q[f"{housing}_operating_point"]
                g[f"quickstart_default_operating_point_wall_s ({housing} housing; goal < 180)"] = op[
                    "projected_wall_s_current"
                ]
    bl = r.get("bench_bearing_law")
    if bl:
        g["bearing_law_chain_legacy_over_current (per call)"] = bl["ratios"]["chain_legacy_over_current"]
    h = r.get("bench_housing_modes")
    if h:
        if "scaling" in h:
            g["housing_modes_fitted_exponent (flexible part = step - rigid-housing step; goal <= 1)"] = h["scaling"][
                "fitted_exponent_flexible_part"
            ]
            g["housing_modes_fitted_exponent (whole step; goal <= 1)"] = h["scaling"]["fitted_exponent_total"]
        g["two_stage_20s_runup_projected_min (goal < 45)"] = h["runup_projection"]["projected_wall_min"]
    sh = r.get("bench_shafts")
    if sh:
        for key in ("two_stage_flexible_shafts_linear", "two_stage_flexible_shafts_ffrf_step_5e-06"):
            run = sh["runs"].get(key)
            if run:
                g[f"{key}_20s_runup_projected_min (flexible housing and shafts; goal < 45)"] = run[
                    "runup_20s_projected_min"
                ]
        for key, why in sh.get("failures", {}).items():
            g[f"{key} (failed)"] = why
    m = r.get("bench_memory")
    if m:
        g["memory_flat (RSS growth projected over 20 s < 50 MB)"] = m["flat"]
    return g


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="shorter windows (smoke run, noisier)")
    p.add_argument("--only", nargs="*", help="run only these benchmarks (others are gathered from old JSON)")
    a = p.parse_args()
    wall0 = time.perf_counter()
    log = {}
    for name, args in SUITE:
        if a.only and name not in a.only:
            continue
        if a.quick and name in QUICK:
            args = QUICK[name]
        t = time.perf_counter()
        print(f"=== {name} {' '.join(args)}", flush=True)
        rc = subprocess.run([sys.executable, str(HERE / f"{name}.py"), *args], cwd=HERE).returncode
        log[name] = {"returncode": rc, "wall_s": time.perf_counter() - t}
    results = {name: _load(name) for name, _ in SUITE}
    out = {
        "machine": T.machine(),
        "suite_wall_s": time.perf_counter() - wall0,
        "runs": log,
        "goals": goals(results),
        "results": results,
        "note": "per-step costs from short windows after a warm-up, extrapolated linearly; shared 2-core "
        "machine, so absolute figures are noisy and ratios within one benchmark are the robust numbers",
    }
    (HERE / "bench-results.json").write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps(out["goals"], indent=1, default=float))
    print(f"wrote {HERE / 'bench-results.json'} in {out['suite_wall_s'] / 60:.1f} min")


if __name__ == "__main__":
    main()
