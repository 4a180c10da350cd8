"""Cost per call of the compiled map-bearing kernel (``map_kernel.housing_load``), measured inside numba.

A stiffness-map bearing of the quick-start model at loaded states (60 % of the map's radial half-range, small
tilts, random rates, as ``bench_bearing_law.py``), the connector state as ``force_bank._bearing`` hands it over.
The kernel is called from a compiled loop, so the figure is the kernel alone (no Python call):

- hot: ``--number`` states within 1e-6 of one loaded state, one after another (consecutive residuals evaluate
  the map at nearly the same point, so its coefficients stay in the caches);
- spread: ``--number`` loaded states scattered over the map (each call in other cells of the 2.5 MB map);
- cold: the hot states, and before each call the loop reads ``--stream`` MB of other memory (one load per cache
  line), as the solver, the interpreter and the other jobs on the machine do between two residuals; that loop
  timed alone is subtracted.

Median and quartiles over ``--repeat`` rounds per variant (CPU time). Usage::

    python3 scripts/bench/bench_map_kernel.py [--number 20000] [--repeat 15] [--stream 0.25 1]
"""

from __future__ import annotations

import argparse
import time

import _timedomain as T
import numpy as np
from numba import njit

from mbs_gearbox.bearings import map_kernel


@njit(cache=True)
def _stream(other: np.ndarray) -> float:
    s = 0.0
    for i in range(0, other.shape[0], 8):  # 8 doubles: one 64-byte line
        s += other[i]
    return s


@njit(cache=True)
def _loop(coef, box, mirror, beta, states, out, other, cold):
    s = 0.0
    for k in range(states.shape[0]):
        if cold:
            s += _stream(other)
        s += map_kernel.housing_load(coef, box, mirror, beta, states[k], out[k])
    return s


@njit(cache=True)
def _stream_only(n, other):
    s = 0.0
    for _ in range(n):
        s += _stream(other)
    return s


def _cpu(fn, *args) -> float:
    c = time.process_time()
    fn(*args)
    return time.process_time() - c


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--number", type=int, default=20000)
    p.add_argument("--repeat", type=int, default=15)
    p.add_argument("--stream", type=float, nargs="*", default=[0.25, 1.0], help="MB read between cold calls")
    a = p.parse_args()
    from mbs_gearbox.parts import derive, solve_statics
    from mbs_gearbox.parts.bearings import time_domain_map

    model = T.make_model(T.model_data("quickstart"))
    statics = solve_statics(derive(model, torque=model.load.torque), model.load.torque)
    b = model.bearings[0]
    smap = time_domain_map(model, b, statics.bearings.get(b.name))
    mirror, beta = np.ones(6), b.damping_factor
    rng = np.random.default_rng(0)
    n = a.number
    S = np.hstack(T.loaded_bearing_states(smap, n, rng))
    out = np.empty((n, 6))
    print(f"map {smap.coef.shape}: {smap.coef.nbytes / 1e6:.1f} MB of coefficients")
    near = S[:1] * (1 + 1e-6 * rng.standard_normal((n, 12)))
    for label, states in (("hot", near), ("spread", S)):
        args = (smap.coef, smap.box, mirror, beta, states, out, np.zeros(8), False)
        _loop(*args)
        t = [1e6 * _cpu(_loop, *args) / n for _ in range(a.repeat)]
        q1, med, q3 = np.percentile(t, [25, 50, 75])
        print(f"{label}: {med:.3f} us/call (IQR {q1:.3f}-{q3:.3f}), {a.repeat} rounds of {n}")
    m = max(n // 10, 1)  # the streaming makes a cold call ~100x longer
    for mb in a.stream:
        other = np.ones(int(mb * 2**20) // 8)
        cold = (smap.coef, smap.box, mirror, beta, near[:m], out[:m], other, True)
        _loop(*cold)
        _stream_only(1, other)
        t = []
        for _ in range(a.repeat):
            base = 0.5 * (_cpu(_stream_only, m, other) + _cpu(_stream_only, m, other))
            t.append(1e6 * (_cpu(_loop, *cold) - base) / m)
        q1, med, q3 = np.percentile(t, [25, 50, 75])
        print(f"cold ({mb:g} MB read between calls): {med:.3f} us/call (IQR {q1:.3f}-{q3:.3f})")


if __name__ == "__main__":
    main()
