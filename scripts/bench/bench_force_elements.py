"""Cost per step of the force elements: built-in linear vs Python user functions vs a naive version.

Same topology for all (2 rigid gear shafts, 1 mesh, 4 bearings to a rigid housing), same step, same
drive and load, one run each, side by side. Usage::

    python3 scripts/bench/bench_force_elements.py [--duration 0.1] [--step 2e-5] [--out bench.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import exudyn as exu
import numpy as np

from mbs_gearbox.mbs.drive import SpeedProfile, add_load_torque, add_speed_drive
from mbs_gearbox.mbs.examples import SpurPairGeometry, gear_pair_example
from mbs_gearbox.mbs.sensors import NullSink, SensorSet, add_bearing_sensor, add_mesh_sensor, add_shaft_sensor
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

K_MESH, C_MESH = 2e8, 2000.0
K_BRG = np.array([1e8, 1e8, 1e8, 1e4, 1e4, 0.0])
D_BRG = np.array([1e3, 1e3, 1e3, 0.0, 0.0, 0.0])


def fast_laws():
    Kt, Kr, Dt, Dr = K_BRG[:3], K_BRG[3:], D_BRG[:3], D_BRG[3:]

    def mesh(t, d, tau, d_t, tau_t, th):
        return K_MESH * d + C_MESH * d_t, 0.0

    def bearing(d, r, v, w):
        return np.concatenate((Kt * d + Dt * v, Kr * r + Dr * w))

    return mesh, bearing


def naive_bearing(d, r, v, w):
    """Straightforward version: full 6x6 matrices rebuilt from lists on every call."""
    K = np.diag(list(K_BRG))
    D = np.diag(list(D_BRG))
    x = np.array(list(d) + list(r))
    xd = np.array(list(v) + list(w))
    return list(np.dot(K, x) + np.dot(D, xd))


def build(variant: str):
    mesh_law, bearing_law = fast_laws()
    if variant == "builtin":
        m = gear_pair_example((K_MESH, C_MESH), (K_BRG, D_BRG), mesh_variant="builtin")
    elif variant == "python":
        m = gear_pair_example(mesh_law, bearing_law)
    elif variant == "naive":
        g = SpurPairGeometry()

        def full_law(t, q1, q1_t, q2, q2_t):
            """Naive mesh: full 12-coordinate law rebuilding the line-of-action geometry every call."""
            d1, d2 = g.loa_vectors()
            F = K_MESH * float(np.dot(d1, q1) - np.dot(d2, q2)) + C_MESH * float(np.dot(d1, q1_t) - np.dot(d2, q2_t))
            return -F * d1, F * d2

        m = gear_pair_example(full_law, naive_bearing, g, mesh_variant="full")
    else:
        raise ValueError(variant)
    add_speed_drive(m.mbs, m.gear1, SpeedProfile(200.0))
    add_load_torque(m.mbs, m.gear2, 50.0)
    return m


def run(variant: str, duration: float, step: float, sensors: bool) -> dict:
    m = build(variant)
    bank = SensorSet(sample_period=None)
    if sensors:
        add_shaft_sensor(bank, m.mbs, {"g1": m.gear1, "g2": m.gear2})
        for b in m.bearings:
            add_bearing_sensor(bank, m.mbs, b)
        if not isinstance(m.mesh, int):
            add_mesh_sensor(bank, m.mesh)
    m.mbs.Assemble()
    sim = Simulation(m.mbs, IntegratorSettings(step=step, chunk=0.01, progress=False), bank, NullSink())
    wall, cpu = time.perf_counter(), time.process_time()
    sim.run(duration)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    s = sim.finalize()
    s["us_per_step_incl_python_loop"] = 1e6 * wall / s["steps"]
    # CPU time of this single-threaded process: far less disturbed by other jobs than wall time
    s["wall_us_per_step"] = s["us_per_step"]
    s["us_per_step"] = 1e6 * cpu / s["steps"]
    s["speed2_end"] = float(m.mbs.GetNodeOutput(m.gear2.node, exu.OutputVariableType.Coordinates_t)[5])
    return s


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.1)
    p.add_argument("--step", type=float, default=2e-5)
    p.add_argument("--out", default="bench_force_elements.json")
    a = p.parse_args()
    res = {
        "exudyn": exu.__version__,
        "python": platform.python_version(),
        "step": a.step,
        "duration": a.duration,
        "topology": "2 rigid shafts, 1 mesh, 4 bearings, rigid housing",
        "runs": {},
    }
    for sensors in (False, True):
        for v in ("builtin", "python", "naive"):
            key = f"{v}{'+sensors_every_step' if sensors else ''}"
            res["runs"][key] = run(v, a.duration, a.step, sensors)
    base = res["runs"]["builtin"]["us_per_step"]
    print(f"{'variant':32s} {'us/step':>9s} {'ratio':>7s} {'Newton/step':>12s} {'Jac':>5s}")
    for k, r in res["runs"].items():
        r["ratio_to_builtin"] = r["us_per_step"] / base
        print(
            f"{k:32s} {r['us_per_step']:9.1f} {r['ratio_to_builtin']:7.2f} "
            f"{r['newton_iterations_per_step']:12.3f} {r['jacobian_updates']:5d}"
        )
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
