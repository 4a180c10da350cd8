"""Shared helpers of the time-domain benchmarks: model variants, timed windows, interleaving, cost split, JSON.

Costs are CPU time of the benchmark process (``time.process_time``; Exudyn runs single-threaded here),
which the other jobs on a shared machine disturb far less than wall time; wall time is reported too.
:func:`build` makes a variant's gearbox with a short load ramp (as the operating points do) and integrates an
untimed warm-up (ramp + a few mesh periods, so the bearings are loaded and Newton is in its steady regime);
:meth:`TimedSimulation.window` then times a window of simulated time. Variants built once can be timed
interleaved in one process (:func:`interleave`, A B A B …) and compared by the median and spread of their
repeats (:func:`spread`, :func:`ratio`); :func:`timed_run` is build + consecutive windows for one variant.
Figures are per step; longer runs are extrapolated from them (the step cost is stationary once loaded, see
``bench_memory.py``).
"""

from __future__ import annotations

import copy
import json
import math
import os
import platform
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from mbs_gearbox.mbs.sensors import NullSink

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
RESULTS = Path(__file__).resolve().parent


def model_data(name: str) -> dict:
    return tomllib.loads((MODELS / f"{name}.toml").read_text())


def make_model(data: dict, name: str = "bench"):
    from mbs_gearbox.model import from_dict

    return from_dict(copy.deepcopy(data), path=f"<{name}>")


def machine() -> dict:
    load = os.getloadavg()
    cpu = "?"
    try:
        cpu = next(ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import exudyn

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_1_5_15": [round(x, 2) for x in load],
        "python": platform.python_version(),
        "exudyn": exudyn.__version__,
        "exudyn_module": "exudynCPPfast"
        if (getattr(sys, "exudynFast", False) or os.environ.get("EXUDYN_MODULE") == "fast")
        else "exudynCPP",
    }


def loaded_bearing_states(smap, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` relative displacements (n, 6) and velocities (n, 6) of a loaded bearing inside its map ``smap``: 60 %
    of the radial half-range (1 % scatter), a little cross-radial motion and small tilts.

    >>> class M:
    ...     upper = np.array([1e-5, 1e-5, 1e-3, 1e-3])
    >>> Q, V = loaded_bearing_states(M, 3, np.random.default_rng(0))
    >>> Q.shape, V.shape, bool(np.all(np.abs(Q[:, 0] / 6e-6 - 1) < 0.05))
    ((3, 6), (3, 6), True)
    """
    Q = np.zeros((n, 6))
    Q[:, 0] = 0.6 * smap.upper[0] * (1 + 0.01 * rng.standard_normal(n))
    Q[:, 1] = 0.1 * smap.upper[0] * rng.standard_normal(n)
    Q[:, 3:5] = 0.05 * smap.upper[2] * rng.standard_normal((n, 2))
    return Q, 1e-3 * rng.standard_normal((n, 6))


def legacy_map_call(self, q, v):
    """The bearing law as it was before the fast path (tangent stiffness every call, no cache)."""
    S = self.mirror
    if S is not None:
        q, v = S * q, S * v
    F, _, _, out = self.law.force_and_jacobians(q, v)
    self.counts += (1, bool(out))
    return S * F if S is not None else F


class TimedSimulation:
    """A benchmark simulation built by :func:`build` and warmed up; :meth:`window` times it further.

    Every variant's patches of module globals are undone when :func:`build` returns (they act on the build, or
    on the instances it made), so several of these can live in one process and be timed interleaved
    (:func:`interleave`).
    """

    def __init__(self, gb, sim, *, step: float, build_time: float, modified_newton: bool, jacobian_every_step: bool):
        self.gb, self.sim, self.step, self.build_time = gb, sim, step, build_time
        self.modified_newton, self.jacobian_every_step = modified_newton, jacobian_every_step
        self.bank_time: dict[str, float] | None = None  # seconds inside the bank's user functions

    def window(self, duration: float, *, profile: bool = False, timers: bool = False) -> dict:
        """Advance by ``duration`` seconds of simulated time; per-step cost (CPU and wall µs), Newton iterations,
        Jacobian updates and residual evaluations (count; Exudyn's ODE2RHS time per residual, wall and CPU) of that
        window."""
        import cProfile

        from mbs_gearbox.simulate.integrator import IntegratorSettings

        gb, sim, h = self.gb, self.sim, self.step
        timer = sim._solver.timer
        t0 = {k: getattr(timer, k) for k in _TIMER_KEYS}
        b0 = dict(self.bank_time or {})
        s0 = dict(sim.summary.as_dict())
        calls0 = sum(getattr(b.law, "calls", 0) for b in gb.bearings.values())
        pr = cProfile.Profile() if profile else None
        wall, cpu = time.perf_counter(), time.process_time()
        if pr:
            pr.enable()
        sim.run(duration)
        if pr:
            pr.disable()
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        s1 = sim.summary.as_dict()
        n = s1["steps"] - s0["steps"]
        newton = (s1["newton_iterations"] - s0["newton_iterations"]) / n
        out = {
            "housing": "flexible" if gb.housing is not None else "rigid",
            "modes": gb.housing.body.n_modes if gb.housing is not None else 0,
            "step": h,
            "duration": duration,
            "steps": n,
            "build_time_s": self.build_time,
            # CPU time of this (single-threaded) process: robust against the other jobs on the machine
            "us_per_step": 1e6 * cpu / n,
            "wall_us_per_step": 1e6 * wall / n,
            "sim_s_per_cpu_s": duration / cpu,
            "sim_s_per_wall_s": duration / wall,
            "newton_iterations_per_step": newton,
            # one residual before the Newton loop, one per iteration (Newton's own count, not the user functions')
            "residuals_per_step": newton + 1.0,
            "jacobian_updates": s1["jacobian_updates"] - s0["jacobian_updates"],
            "jacobians_per_step": (s1["jacobian_updates"] - s0["jacobian_updates"]) / n,
            "bearing_law_evaluations_per_step": (sum(getattr(b.law, "calls", 0) for b in gb.bearings.values()) - calls0)
            / n,
            "map_bearings": sum(1 for b in gb.bearings.values() if b.law is not None),
            "sensor_groups": len(gb.sensors.groups),
            "record_period": gb.sensors.sample_period,
            "ode2_coordinates": len(gb.mbs.systemData.GetODE2Coordinates()),
        }
        if self.bank_time is not None:  # time inside the force bank's user functions (Python side: call, kernels)
            out["bank_clock"] = self.bank_time["clock"]
            out["bank_forces_us_per_step"] = 1e6 * (self.bank_time["forces"] - b0["forces"]) / n
            out["bank_jacobian_us_per_step"] = 1e6 * (self.bank_time["jacobian"] - b0["jacobian"]) / n
        # Exudyn's own solver timers (CSolverTimer, on by default): ODE2RHS includes the Python connector and
        # mesh user functions, 'python' the step hook (sensors), totalJacobian the numerical differentiation
        tm = {k: 1e6 * (getattr(timer, k) - t0[k]) / n for k in _TIMER_KEYS}
        # Exudyn's timers run on wall time: their ODE2RHS share of the window's wall time, applied to its CPU time,
        # is the residuals' CPU cost (another job's preemption falls on every part of the step alike)
        out["rhs_wall_us_per_residual"] = tm["ODE2RHS"] / out["residuals_per_step"]
        out["rhs_us_per_residual"] = out["rhs_wall_us_per_residual"] * cpu / wall
        if timers:
            out["exudyn_timer_us_per_step"] = tm
        # SolveSteps refreshes the Jacobian at every chunk start, so a short window holds one Jacobian per
        # window while a production run has one per chunk (IntegratorSettings.chunk): report both parts and
        # the per-step cost at the production chunking
        jac = out["jacobian_updates"]
        # a Jacobian update = its computation + the factorization of the system matrix
        jac_window = tm["totalJacobian"] + tm["factorization"]
        jac_us = jac_window * n / jac if jac else 0.0
        per_chunk = max(1, int(round(IntegratorSettings.chunk / h)))
        out["jacobian_ms"] = 1e-3 * jac_us
        out["us_per_step_without_jacobians"] = out["us_per_step"] - jac_window
        out["us_per_step_production"] = out["us_per_step_without_jacobians"] + (
            jac_us / per_chunk if self.modified_newton and not self.jacobian_every_step else jac_window
        )
        if pr:
            out["profile"] = _profile_split(pr, n)
        return out

    def close(self) -> None:
        self.sim.finalize()


_TIMER_KEYS = (
    "factorization",
    "newtonIncrement",
    "integrationFormula",
    "ODE2RHS",
    "AERHS",
    "totalJacobian",
    "massMatrix",
    "reactionForces",
    "postNewton",
    "python",
    "overhead",
)


def build(
    model,
    *,
    rigid_housing: bool,
    warmup: float | None = None,
    sensors: bool = True,
    law: str = "fast",
    mesh_stub: bool = False,
    modified_newton: bool = True,
    max_modified: int | None = None,
    step: float | None = None,
    speed_rpm: float | None = None,
    record_period: float | None = None,
    jacobian_every_step: bool = False,
    fuse: bool = True,
    modal_housing: bool = True,
    bank_timer: bool = False,
    bank_clock: str = "cpu",
) -> TimedSimulation:
    """Build the gearbox with a short load ramp, integrate the untimed warm-up and set the variant's Newton
    settings; the returned simulation is ready for :meth:`TimedSimulation.window`.

    law : 'fast' (current), 'legacy' (full tangent stiffness per call, no cache), 'stub' (each map law
    replaced after the warm-up by its linearisation at the warm-up end state: same dynamics to first
    order, negligible evaluation cost, so the difference to 'fast' is the map evaluation itself) or
    'builtin' (the engine's floor: every map bearing built as Exudyn's linear ``RigidBodySpringDamper``
    with the map's tangent stiffness at the static state, every mesh as a linear ``ObjectGenericODE2``
    ``k d dᵀ`` with the table's mean stiffness; no user functions, same topology and step).
    mesh_stub : replace the tabulated mesh law by a linear spring-damper of the same mean stiffness.
    fuse : law 'fast' only: all map bearings and meshes in one Exudyn item (``mbs/force_bank.py``, the
    production path) or one item per element. The other laws patch the per-element builders.
    modal_housing : with the bank, the linear housing in mounted eigen-coordinates (production) or on
    interface nodes (what the per-element and built-in variants need).
    bank_timer : also time the force bank's user functions (adds two clock reads per call).
    bank_clock : their clock, 'cpu' (``time.process_time``, a system call: about 1 µs a read measured here, which
    the bank's figure then partly includes) or 'wall' (``time.perf_counter``, tens of ns: the bank's share of a
    window's wall time).

    The variants patch module globals only while the gearbox is built (the builders, and the methods the
    built items bind); what acts at run time ('legacy', 'stub', ``mesh_stub``) is set on the law instances of
    this gearbox, so variants built one after another in one process do not see each other's patches.
    """
    from mbs_gearbox.mbs import assembly
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.mbs.force_bank import ForceBank
    from mbs_gearbox.parts import derive, prepare
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
    from mbs_gearbox.simulate.operating_point import MAX_MODIFIED_NEWTON

    saved_state = assembly.MapLaw.housing_load
    saved_builders = (assembly.add_state_bearing, assembly.add_loa_mesh)
    saved_bank = (ForceBank._uf, ForceBank._jac)
    if bank_clock not in ("cpu", "wall"):
        raise ValueError(f"bank_clock must be 'cpu' or 'wall', got {bank_clock!r}")
    clock = time.process_time if bank_clock == "cpu" else time.perf_counter
    bank_time = {"clock": bank_clock, "forces": 0.0, "jacobian": 0.0}
    if law in ("legacy", "stub"):
        # these variants route the element through the Python law (the built element binds this method)
        assembly.MapLaw.housing_load = _python_housing_load
    if bank_timer:  # the bank's item binds these at build
        ForceBank._uf = _timed(saved_bank[0], bank_time, "forces", clock)
        ForceBank._jac = _timed(saved_bank[1], bank_time, "jacobian", clock)
    if law == "builtin":
        assembly.add_state_bearing = lambda mbs, mh, ms, load, name="bearing", **kw: _builtin_bearing(
            mbs, mh, ms, load.__self__, name=name
        )
        assembly.add_loa_mesh = _builtin_mesh
    try:
        t_build = time.perf_counter()
        torque = model.load.torque
        rpm = speed_rpm or model.drive.speed_rpm
        parts = derive(model, torque=torque)
        f_mesh = min(parts.mesh_frequency(p.name, rpm) for p in parts.pairs)
        ramp = 10.0 / f_mesh
        gb = assembly.build_gearbox(
            prepare(model, torque, rpm, parts=parts),
            rigid_housing=rigid_housing,
            profile=SpeedProfile(rpm * math.pi / 30.0),
            load_ramp=ramp,
            record_period=record_period,
            fuse_elements=fuse and law == "fast",
            modal_housing=modal_housing,
        )
        t_build = time.perf_counter() - t_build
    finally:
        assembly.MapLaw.housing_load = saved_state
        ForceBank._uf, ForceBank._jac = saved_bank
        assembly.add_state_bearing, assembly.add_loa_mesh = saved_builders
    if law == "legacy":
        for b in gb.bearings.values():
            if isinstance(b.law, assembly.MapLaw):
                _set_call(b.law, legacy_map_call)
    h = float(step or model.solver.step)
    st = IntegratorSettings(
        step=h,
        spectral_radius=0.9,
        progress=False,
        relative_tolerance=model.solver.newton_tolerance,
        max_modified_newton_iterations=MAX_MODIFIED_NEWTON,
    )
    if not sensors:
        gb.sensors.groups.clear()
    sim = Simulation(gb.mbs, st, gb.sensors, NullSink(), gb.load_probes)
    sim.run(warmup if warmup is not None else ramp + 5.0 / f_mesh)
    # the warm-up always runs with the production Newton settings; the variant applies to the timed part
    # (the solver keeps its own copy of the Newton settings from InitializeSolver: set that one)
    newton = sim._solver.newton
    newton.useModifiedNewton = modified_newton
    newton.modifiedNewtonJacUpdatePerStep = jacobian_every_step
    if max_modified:
        newton.maxModifiedNewtonIterations = max_modified
    if law == "stub":
        for b in gb.bearings.values():
            if b.law is not None:
                _linearise(b.law)
    if mesh_stub:
        for m in gb.meshes.values():
            _set_call(m.law, _linear_mesh_call)
    out = TimedSimulation(
        gb, sim, step=h, build_time=t_build, modified_newton=modified_newton, jacobian_every_step=jacobian_every_step
    )
    if bank_timer:
        out.bank_time = bank_time
    return out


def timed_run(model, *, duration: float, windows: int = 1, profile: bool = False, timers: bool = False, **kw) -> dict:
    """Build (:func:`build`, keywords ``kw``), warm up and time ``windows`` consecutive windows of ``duration``;
    the window with the least production cost per step, with the costs of all windows."""
    run = build(model, **kw)
    try:
        runs = [run.window(duration, profile=profile, timers=timers) for _ in range(max(1, windows))]
    finally:
        run.close()
    # other jobs on the machine only ever add time
    out = min(runs, key=lambda r: r["us_per_step_production"])
    out["windows"] = len(runs)
    out["us_per_step_production_all_windows"] = [r["us_per_step_production"] for r in runs]
    return out


def interleave(windows: dict, repeat: int) -> dict[str, list]:
    """Call every ``windows[name]()`` once per round, in order, for ``repeat`` rounds (A B C A B C …), so that
    a slower or faster phase of a shared machine falls on every variant alike; the results per name."""
    out: dict[str, list] = {k: [] for k in windows}
    for _ in range(repeat):
        for k, w in windows.items():
            out[k].append(w())
    return out


def spread(xs) -> dict:
    """Median, minimum, maximum, quartiles and relative spread ``(q3 - q1) / median`` (the interquartile range:
    one window that another job preempted more moves it less than the full range) of repeated figures.

    >>> s = spread([10.0, 12.0, 11.0, 10.5, 30.0])
    >>> s["median"], s["min"], s["max"], s["q1"], s["q3"], round(s["relative_spread"], 3)
    (11.0, 10.0, 30.0, 10.5, 12.0, 0.136)
    """
    xs = [float(x) for x in xs]
    q1, med, q3 = (float(x) for x in np.percentile(xs, [25, 50, 75]))
    return {"median": med, "min": min(xs), "max": max(xs), "q1": q1, "q3": q3, "relative_spread": (q3 - q1) / med}


def ratio(a, b) -> dict:
    """Ratio of the medians of repeated figures ``a`` and ``b`` with its noise, the sum of both relative spreads
    (:func:`spread`); 'not resolved' when the ratio is closer to 1 than its noise.

    >>> r = ratio([12.0, 12.5, 11.5, 12.2, 11.8], [10.0, 10.2, 9.8, 10.1, 9.9])
    >>> round(r["ratio"], 3), round(r["noise"], 3), r["resolved"]
    (1.2, 0.053, True)
    >>> ratio([10.5, 11.0, 9.5, 10.0, 12.0], [10.0, 10.4, 9.6, 10.2, 9.8])["resolved"]
    False
    """
    sa, sb = spread(a), spread(b)
    r = sa["median"] / sb["median"]
    noise = sa["relative_spread"] + sb["relative_spread"]
    return {"ratio": r, "noise": noise, "resolved": abs(r - 1.0) > noise}


def ratio_text(r: dict) -> str:
    """``1.07 ± 0.05`` and, inside the noise, ``(not resolved)``."""
    return f"{r['ratio']:.2f} ± {r['noise']:.2f}" + ("" if r["resolved"] else " (not resolved)")


def _set_call(law, call) -> None:
    """Give this one law instance ``call`` as its ``__call__`` (a subclass of its own): a patch that no other
    gearbox in the process sees."""
    law.__class__ = type(f"Bench{type(law).__name__}", (type(law),), {"__call__": call})


def _timed(method, acc: dict, key: str, clock):
    """``method`` that adds its time on ``clock`` to ``acc[key]``."""

    def timed(self, *args):
        t = clock()
        try:
            return method(self, *args)
        finally:
            acc[key] += clock() - t

    return timed


def _python_housing_load(self, state):
    """The element's state law through the Python chain (``tilt_rates`` + ``MapLaw.__call__``)."""
    from mbs_gearbox.mbs.bearing_element import tilt_rates

    rx_t, ry_t = tilt_rates(state[3:6], state[9:12])
    q = np.array([state[0], state[1], state[2], state[3], state[4], 0.0])
    v = np.array([state[6], state[7], state[8], rx_t, ry_t, 0.0])
    return (-np.asarray(self(q, v))).tolist()


def _builtin_bearing(mbs, marker_housing, marker_shaft, maplaw, axis_rotation=None, name="bearing"):
    """Built-in linear bearing with the map's tangent stiffness at its static state (floor variant)."""
    from mbs_gearbox.mbs.bearing_element import add_linear_bearing

    # the map is sized around the static state (statics.time_domain_map): linearise at its centre
    # (its grid: radial and axial displacement, two tilts): radial along x, isotropic stiffness
    m = maplaw.law.stiffness_map
    mid = 0.5 * (np.asarray(m.lower, float) + np.asarray(m.upper, float))
    q0 = np.array([mid[0], 0.0, mid[1], 0.0, 0.0, 0.0])
    _, K, C, _ = maplaw.law.force_and_jacobians(q0, np.zeros(6))
    k = np.abs(np.diag(K))
    k[:2] = k[:2].mean()
    k[3:5] = k[3:5].mean()
    K = np.diag(k)
    K[5, 5] = 0.0
    D = np.diag(np.abs(np.diag(C)))
    D[3:, 3:] = 0.0  # no tilt/spin damping on the built-in damper (it acts on omega)
    return add_linear_bearing(mbs, marker_housing, marker_shaft, K, D, axis_rotation, name=name)


def _builtin_mesh(mbs, gear1, gear2, d1, d2, law, name="mesh", **tilt):
    """Linear mesh ``k d dᵀ`` with the secant stiffness of ``law`` at 1 kN (floor variant); the
    observer evaluates the same linear law (sensors stay in place). The tilt vectors ``tilt`` (``dz1``,
    ``dz2``) are left out: the floor's cost is that of a dense 12 x 12 matrix whatever it holds."""
    import exudyn.itemInterface as ei

    from mbs_gearbox.mbs.mesh_element import MeshElement

    delta = 1e-6
    while law(0.0, delta, 0.0, 0.0, 0.0, 0.0)[0] < 1e3 and delta < 1e-3:
        delta *= 1.2
    k = law(0.0, delta, 0.0, 0.0, 0.0, 0.0)[0] / delta
    c = 1e-5 * k
    D = np.concatenate((-np.asarray(d1), np.asarray(d2)))
    obj = int(
        mbs.AddObject(
            ei.ObjectGenericODE2(
                nodeNumbers=[gear1.node, gear2.node],
                massMatrix=np.zeros((12, 12)),
                stiffnessMatrix=k * np.outer(D, D),
                dampingMatrix=c * np.outer(D, D),
                visualization=ei.VObjectGenericODE2(show=False),
            )
        )
    )

    def observe(t, q1, q1_t, q2, q2_t):
        dl = d1 @ q1 - d2 @ q2
        return dl, k * dl + c * (d1 @ q1_t - d2 @ q2_t)

    return MeshElement(name, obj, gear1, gear2, observe)


def _linearise(maplaw) -> None:
    """Freeze a MapLaw to F(q0) - K (q - q0) - beta K v at its last evaluated state (benchmark stub)."""
    q0 = np.frombuffer(maplaw._key[0]) if maplaw._key else np.zeros(6)
    S = maplaw.mirror
    F0, K, C, _ = maplaw.law.force_and_jacobians(S * q0, np.zeros(6))
    F0, K, C = S * F0, S[:, None] * K * S[None, :], S[:, None] * C * S[None, :]

    def stub(q, v):
        maplaw.counts[0] += 1
        return F0 - K @ (q - q0) - C @ v

    _set_call(maplaw, lambda self, q, v: stub(q, v))


def _linear_mesh_call(self, t, delta, tau, delta_t, tau_t, theta1):
    """Linear mesh stub: secant stiffness at the last table load, no backlash logic, no transmission
    error, no tilting moment (benchmark only)."""
    f = self.fast
    k = getattr(self, "_k_stub", None)
    if k is None:
        L, row = f.loads, f.rows[0]
        k = self._k_stub = (L[-1] - L[0]) / (row[-1] - row[0])
    return k * delta + 2.0 * f.zeta * math.sqrt(k * f.m_eq) * delta_t, 0.0


def _profile_split(pr, steps: int) -> dict:
    """Own time of the Python side per step, grouped by module [us/step]."""
    import pstats

    st = pstats.Stats(pr)
    groups: dict[str, float] = {}
    for (fname, _, func), (_, _, tt, _, _) in st.stats.items():
        if "stiffness_map" in fname or "force_law" in fname:
            g = "bearing map + law"
        elif "bearing_element" in fname or ("assembly" in fname and func == "__call__"):
            g = "bearing wrappers"
        elif "mesh_element" in fname or "assembly" in fname:
            g = "mesh law + wrappers"
        elif "sensors" in fname or "integrator" in fname:
            g = "sensors + step hook"
        elif "SolveSteps" in func:
            g = "Exudyn C++ (SolveSteps own time)"
        elif (
            "GetObjectOutput" in func
            or "GetNodeOutput" in func
            or "GetMarkerOutput" in func
            or "GetSensorValues" in func
            or "GetODE2Coordinates" in func
        ):
            g = "Exudyn output calls (sensors)"
        else:
            g = "other Python (numpy, builtins)"
        groups[g] = groups.get(g, 0.0) + tt
    return {k: 1e6 * v / steps for k, v in sorted(groups.items(), key=lambda kv: -kv[1])}


def in_subprocess(code: str, env: dict | None = None, timeout: float = 1800) -> dict:
    """Run ``code`` (which prints one JSON line last) in a fresh interpreter; returns that JSON."""
    e = dict(os.environ)
    e.update(env or {})
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, cwd=ROOT, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"subprocess failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def write_result(name: str, data: dict) -> Path:
    RESULTS.mkdir(parents=True, exist_ok=True)
    data = {"benchmark": name, "date": time.strftime("%Y-%m-%d %H:%M:%S"), "machine": machine(), **data}
    p = RESULTS / f"{name}.json"
    p.write_text(json.dumps(data, indent=1, default=float))
    print(f"wrote {p}")
    return p


def table(rows: list[tuple], header: tuple) -> None:
    w = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    for r in (header, *rows):
        print("  ".join(str(x).rjust(n) for x, n in zip(r, w)))
