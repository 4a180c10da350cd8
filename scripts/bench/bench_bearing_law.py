"""Cost per call of the bearing law chain, before and after the fast path, side by side (microbenchmark).

A stiffness-map bearing of the quick-start model at its loaded static state: the map evaluation with
tangent stiffness (``StiffnessMap.evaluate``) against force + directional derivative
(``force_and_rate``), and the whole connector chain Exudyn calls (tilt rates, inner-ring adapter,
``MapLaw``) with the legacy law (K every call) against the current one, with a fresh state each call
(cache miss) and a repeated state (cache hit, as the sensors' ``ForceLocal``/``TorqueLocal`` reads).
Minimum over ``--repeat`` rounds of ``--number`` calls (CPU time). Usage::

    python3 scripts/bench/bench_bearing_law.py [--number 3000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import _timedomain as T
import numpy as np


def per_call(fn, args_list, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        for a in args_list:
            fn(*a)
        best = min(best, time.process_time() - t)
    return 1e6 * best / len(args_list)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--number", type=int, default=3000)
    p.add_argument("--repeat", type=int, default=5)
    a = p.parse_args()
    from mbs_gearbox.mbs.bearing_element import MapLaw, inner_ring_law, tilt_rates
    from mbs_gearbox.parts import derive, solve_statics, time_domain_map
    from mbs_gearbox.parts.bearings import map_mirror

    model = T.make_model(T.model_data("quickstart"))
    parts = derive(model, torque=model.load.torque)
    statics = solve_statics(parts, model.load.torque)
    b = model.bearings[0]
    law = MapLaw(time_domain_map(model, b, statics.bearings.get(b.name)), b.damping_factor, map_mirror(b))
    smap = law.law.stiffness_map
    beta = law.law.beta
    # a loaded state inside the map: 60 % of the map's radial half-range, small tilts
    rng = np.random.default_rng(0)
    n = a.number
    Q, V = T.loaded_bearing_states(smap, n, rng)
    maps_K = per_call(lambda q: smap.evaluate(q[:5]), [(q,) for q in Q], a.repeat)
    maps_rate = per_call(lambda q, v: smap.force_and_rate(q[:5], v[:5]), list(zip(Q, V)), a.repeat)

    def chain(maplaw):
        ring = inner_ring_law(maplaw)

        def uf(disp, rot, vel, angvel):
            rx_t, ry_t = tilt_rates(rot, angvel)
            return ring(disp, np.array([rot[0], rot[1], 0.0]), vel, np.array([rx_t, ry_t, 0.0]))

        return uf

    args = [(q[:3].copy(), q[3:].copy(), v[:3].copy(), v[3:].copy()) for q, v in zip(Q, V)]
    legacy = MapLaw(law.law.stiffness_map, b.damping_factor, map_mirror(b))
    legacy.__class__ = type("LegacyMapLaw", (MapLaw,), {"__call__": T.legacy_map_call})
    t_legacy = per_call(chain(legacy), args, a.repeat)
    t_miss = per_call(chain(law), args, a.repeat)
    same = [args[0]] * n
    t_hit = per_call(chain(law), same, a.repeat)
    outs = [(chain(legacy)(*x), chain(law)(*x)) for x in args[:200]]
    diff = max(float(np.abs(o1 - o2).max() / max(np.abs(o1).max(), 1e-30)) for o1, o2 in outs)
    res = {
        "bearing": b.name,
        "max_relative_difference_legacy_vs_current": diff,
        "beta": beta,
        "calls": n,
        "repeat": a.repeat,
        "us_per_call": {
            "map_evaluate_with_K": maps_K,
            "map_force_and_rate": maps_rate,
            "chain_legacy": t_legacy,
            "chain_current_cache_miss": t_miss,
            "chain_current_cache_hit": t_hit,
        },
        "ratios": {
            "map_K_over_rate": maps_K / maps_rate,
            "chain_legacy_over_current": t_legacy / t_miss,
            "chain_legacy_over_cache_hit": t_legacy / t_hit,
        },
    }
    for k, v in res["us_per_call"].items():
        print(f"{k:28s} {v:7.1f} us/call")
    for k, v in res["ratios"].items():
        print(f"{k:28s} {v:7.2f}")
    T.write_result("bench_bearing_law", res)


if __name__ == "__main__":
    main()
