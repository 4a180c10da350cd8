"""Operating points and run-ups of a whole gearbox, recorded to MCAP (layout: ``docs/recording.md``).

:func:`run_operating_point` settles the gearbox at constant speed and load (unrecorded, until the RMS of
the mesh force changes by < 1 % between windows of a few mesh periods, at most the operating point's
``settle_time``) and then records ``duration`` seconds; :func:`run_runup` ramps the input speed and
records throughout. On a solver failure the recording keeps everything flushed so far and its ``run``
metadata says ``failed: <message>``; the :class:`SimulationFailure` is re-raised. SIGINT and SIGTERM stop
the run after the current step (``interrupted at t = ... s of ... s``, :mod:`.interruption`); every recorded
chunk leaves a restart state, from which ``resume`` continues (:mod:`.restart`).
"""

from __future__ import annotations

import io
import json
import math
import os
import signal
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from mbs_gearbox.bearings import pass_frequencies
from mbs_gearbox.mbs import Gearbox, build_gearbox
from mbs_gearbox.mbs.drive import SpeedProfile
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import bearing_geometry, derive, prepare
from mbs_gearbox.parts.housing import surface_arrays
from mbs_gearbox.record import Recorder, run_metadata
from mbs_gearbox.simulate import restart
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation, SimulationFailure
from mbs_gearbox.simulate.interruption import Interrupted, StopRequest, stop_after_step

#: settling windows are this many periods of the slowest mesh
SETTLE_MESH_PERIODS = 5
#: operating points start unloaded and ramp the load torque up within the settling phase, over this
#: fraction of settle_time but at most this many periods of the slowest mesh: the bearings then take
#: their static deflection quasi-statically. (A sudden full load on unloaded ball bearings, whose
#: stiffness is zero at zero load, threw the shafts of the tracked-vehicle model out of their seats.)
LOAD_RAMP_FRACTION = 0.5
#: settling time of a run-up (held at the start speed, load ramped) when the model gives none [s]
RUNUP_SETTLE_TIME = 0.02
LOAD_RAMP_MESH_PERIODS = 20
#: modified Newton: refresh the Jacobian after this many iterations. The bearings start unloaded (zero
#: stiffness inside their clearance); with 8 the first Jacobian was kept for the whole run (~5.3
#: iterations per step on the rigid-housing quick start), with 3 about 3.8 and 35 % less wall time. Since
#: the force bank brings its own Jacobian (~0.5 ms a refresh instead of ~0.2 s of numerical
#: differentiation with a flexible housing), the flexible housing takes the same value: quick-start
#: operating point 13600 against 14116 Newton iterations with 8, the same run time.
MAX_MODIFIED_NEWTON = 3


@dataclass
class RunResult:
    """Result of a recorded run; ``summary`` holds the solver statistics and key numbers."""

    output: Path
    kind: str
    summary: dict = field(default_factory=dict)

    def describe(self) -> str:
        s = self.summary
        parts = [
            f"wrote {self.output} ({self.kind}, {s.get('housing', '?')} housing): "
            f"{s.get('simulated_time', 0.0):.4g} s simulated ({s.get('recorded_time', 0.0):.4g} s recorded) "
            f"in {s.get('steps', 0)} steps of {s.get('step_size', 0.0):.3g} s, wall {s.get('wall_time', 0.0):.1f} s "
            f"({s.get('us_per_step', float('nan')):.0f} us/step, "
            f"{s.get('newton_iterations_per_step', float('nan')):.2f} Newton it./step)"
        ]
        for name, v in s.get("mesh_force", {}).items():
            parts.append(f"mesh {name}: mean {v['mean']:.1f} N, peak {v['max']:.1f} N")
        if "drive_torque_mean" in s:
            parts.append(f"mean drive torque {s['drive_torque_mean']:.2f} N m")
        if s.get("settled") is not None:
            parts.append("settled" if s["settled"] else "settle_time reached before the mesh force settled")
        parts.append(f"status {s.get('status', '?')}")
        parts.extend(s.get("notes", []))
        return "; ".join(parts) + "."


def gearbox_kinematics(model: GearboxModel, gb: Gearbox) -> dict:
    """The ``gearbox`` metadata record (docs/recording.md): ratios, mesh orders, bearing pass orders."""
    parts = gb.parts
    meshes = {
        p.name: {
            "driving_shaft": p.driving_shaft,
            "driven_shaft": p.driven_shaft,
            "z_driving": p.z_driving,
            "z_driven": p.z_driven,
            "order": parts.mesh_order(p.name),
        }
        for p in parts.pairs
    }
    bearings = {}
    for b in model.bearings:
        orders = {}
        if b.type != "linear":
            g = bearing_geometry(model, b)
            orders = pass_frequencies(g.Z, g.D, g.d_m, g.alpha0, 1.0)
        bearings[b.name] = {"shaft": b.shaft, "orders": orders}
    return {
        "input_shaft": model.drive.shaft,
        "shafts": {s: {"ratio": r} for s, r in parts.ratios.items()},
        "meshes": meshes,
        "bearings": bearings,
    }


def _solver_settings(settings: IntegratorSettings, record_period: float | None) -> dict:
    d = {
        k: getattr(settings, k)
        for k in (
            "step",
            "spectral_radius",
            "chunk",
            "relative_tolerance",
            "absolute_tolerance",
            "modified_newton",
            "max_modified_newton_iterations",
            "max_iterations",
            "max_velocity",
        )
    }
    d.update(
        integrator="generalized-alpha (Exudyn MainSolverImplicitSecondOrder), fixed step", record_period=record_period
    )
    return d


def _npz_bytes(arrays: dict) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


class _Stats:
    """Running mean / max of the mesh forces and drive torque, fed from the recorder's append."""

    def __init__(self, rec: Recorder):
        self.rec = rec
        self.sum: dict[str, np.ndarray] = {}
        self.n: dict[str, int] = {}
        self.max: dict[str, np.ndarray] = {}
        self.t_first = None
        self.t_last = None

    def add_group(self, *a, **k):
        self.rec.add_group(*a, **k)

    def flush(self):
        self.rec.flush()

    def append(self, topic, t, v):
        self.rec.append(topic, t, v)
        if len(t):
            self.t_first = t[0] if self.t_first is None else self.t_first
            self.t_last = t[-1]
        if topic.startswith("/mesh/") or topic == "/drive/torque":
            v = np.asarray(v)
            self.sum[topic] = self.sum.get(topic, 0.0) + v.sum(0)
            self.n[topic] = self.n.get(topic, 0) + len(v)
            m = v.max(0)
            self.max[topic] = np.maximum(self.max.get(topic, m), m)

    def state(self) -> dict:
        """The running values, for a restart state (floats as JSON numbers, exactly)."""
        lists = {
            k: {t: np.asarray(x, float).tolist() for t, x in d.items()}
            for k, d in (("sum", self.sum), ("max", self.max))
        }
        first, last = (None if x is None else float(x) for x in (self.t_first, self.t_last))
        return {**lists, "n": dict(self.n), "t_first": first, "t_last": last}

    def restore(self, state: dict) -> None:
        self.sum = {t: np.asarray(x) for t, x in state["sum"].items()}
        self.max = {t: np.asarray(x) for t, x in state["max"].items()}
        self.n = {t: int(x) for t, x in state["n"].items()}
        self.t_first, self.t_last = state["t_first"], state["t_last"]


def _run(
    model: GearboxModel,
    output: Path,
    kind: str,
    op: dict,
    profile: SpeedProfile,
    torque: float,
    rigid_housing: bool,
    time_step: float | None,
    progress: bool,
    record_time: float,
    settle_time: float,
    resume: Path | None = None,
) -> RunResult:
    wall0 = time.perf_counter()
    step = float(time_step if time_step is not None else model.solver.step)
    housing = "flexible" if model.housing.flexible and not rigid_housing else "rigid"
    run = {"model_hash": model.sha256, "operating_point": op, "step_size": step, "housing": housing}
    resumed = restart.resume_from(resume, run) if resume is not None else None  # before the build: fail fast
    parts = derive(model, torque=torque)
    ramp = 0.0
    f_mesh = 0.0
    if settle_time > 0 and parts.pairs:
        f_mesh = min(parts.mesh_frequency(p.name, abs(profile.speed(0.0)) * 30 / math.pi) for p in parts.pairs)
        ramp = LOAD_RAMP_FRACTION * settle_time
        if f_mesh > 0:
            ramp = min(ramp, LOAD_RAMP_MESH_PERIODS / f_mesh)
    if kind == "run-up" and settle_time > 0:
        profile = replace(profile, hold=settle_time)  # hold the start speed while the load comes on
    prepared = prepare(model, torque, abs(profile.omega0) * 30 / math.pi, parts=parts, strict=False)
    gb = build_gearbox(prepared, rigid_housing=rigid_housing, profile=profile, load_ramp=ramp)
    rho = model.solver.spectral_radius
    if gb.has_constraints and rho >= 1.0:
        rho = 0.9  # the index-3 speed constraint needs numerical damping
    settings = IntegratorSettings(
        step=step,
        spectral_radius=rho,
        progress=progress,
        relative_tolerance=model.solver.newton_tolerance,
        max_modified_newton_iterations=MAX_MODIFIED_NEWTON,
    )
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    written = restart.writable_beside(output, resume)
    attachments = {
        "model.toml": (model.text or "").encode(),
        "solver_settings.json": json.dumps(_solver_settings(settings, gb.sensors.sample_period), indent=1).encode(),
    }
    if gb.housing is not None:
        attachments["housing_surface.npz"] = _npz_bytes(surface_arrays(gb.housing.part, gb.frame))
    if resumed is not None:
        gb.notes.append(resumed.note)
    elif resume is not None:
        gb.notes.append(f"{resume.name} holds no restart state (stopped before recording): run from t = 0")
    extra = {"resumed_from": resumed.note} if resumed is not None else {}
    base_md = run_metadata(model.sha256, step, op, status="running", housing=housing, **extra)
    rec = Recorder().open(written, base_md, attachments)
    rec.add_metadata("gearbox", {"json": json.dumps(gearbox_kinematics(model, gb))})
    sink = _Stats(rec)
    summary: dict = {
        "housing": housing,
        "step_size": step,
        "build_time": time.perf_counter() - wall0,
        "notes": gb.notes,
    }
    status = "completed"
    sim = None
    phase: dict = {}  # of a resumed run: the recorded part's start and the settling outcome
    t_end = settle_time + record_time  # until the recording starts, its latest end
    try:
        start = resumed.state if resumed is not None else None
        checkpoint = restart.checkpoint_writer(rec, sink, run)
        sim = Simulation(gb.mbs, settings, gb.sensors, sink, gb.load_probes, start=start, on_chunk=checkpoint)
        if resumed is not None:
            phase = restart.take_over(resumed, rec, sink)
            summary.update(phase)
            settle_time = 0.0  # the state is past the settling
        if kind == "run-up" and settle_time > 0:
            # unrecorded: the load ramp and the rest of the hold at the start speed, then the ramp
            sim.settle(lambda m: 0.0, settle_time, rel_tol=1.0, max_time=settle_time)
            summary["load_ramp"] = ramp
        elif settle_time > 0 and gb.meshes:
            window = max(SETTLE_MESH_PERIODS / f_mesh, 10 * step) if f_mesh > 0 else settle_time
            window = min(window, settle_time)
            first = next(iter(gb.meshes.values()))
            if ramp > 0:  # the load ramp is part of the settling phase, not of the convergence check
                sim.settle(lambda m: 0.0, ramp, rel_tol=1.0, max_time=ramp)
            summary["load_ramp"] = ramp
            summary["settled"] = sim.settle(
                lambda m: first.evaluate(m, m.systemData.GetTime())[1], window, rel_tol=0.01, max_time=settle_time
            )
        t_rec0 = phase.get("t_record_start", sim.time)
        t_end = t_rec0 + record_time
        run.update(t_record_start=t_rec0, **{k: summary[k] for k in ("settled", "load_ramp") if k in summary})
        if t_end - sim.time > 0.5 * step:  # (a resumed run killed while closing has nothing left to do)
            sim.run(t_end - sim.time)
        summary["recorded_time"] = sim.time - t_rec0
    except SimulationFailure as exc:
        n = sim.summary.steps if sim is not None else 0
        err = SimulationFailure(f"{exc} (after {n} steps of the run)", exc.time, exc.step, exc.element)
        status = f"failed: {err}"
        raise err from exc
    except KeyboardInterrupt as exc:  # Interrupted by SIGINT/SIGTERM, or a Ctrl+C without handler (library use)
        status = f"interrupted at t = {sim.time if sim is not None else 0.0:.6g} s of {t_end:.6g} s"
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
        raise Interrupted(signum, f"{signal.Signals(signum).name}: run {status}") from exc
    finally:
        if sim is not None:
            stats = sim.finalize()
            summary.update(stats)
        summary["status"] = status
        for b in gb.bearings.values():
            law = b.law
            if getattr(law, "calls", 0) and law.outside:
                gb.notes.append(
                    f"bearing {b.name}: {100.0 * law.outside / law.calls:.1f} % of the force evaluations "
                    "lay outside its stiffness map (linear extrapolation)"
                )
        for topic, s in sink.sum.items():
            mean = s / sink.n[topic]
            if topic == "/drive/torque":
                summary["drive_torque_mean"] = float(mean[0])
            else:
                summary.setdefault("mesh_force", {})[topic.split("/")[2]] = {
                    "mean": float(mean[1]),
                    "max": float(sink.max[topic][1]),
                }
        md = dict(base_md)
        md.update(
            status=status,
            **{
                f"solver.{k}": json.dumps(v)
                for k, v in summary.items()
                if k
                in (
                    "steps",
                    "newton_iterations",
                    "jacobian_updates",
                    "wall_time",
                    "simulated_time",
                    "us_per_step",
                    "newton_iterations_per_step",
                    "settled",
                    "recorded_time",
                    "samples",
                )
            },
        )
        with stop_after_step(StopRequest()):  # a signal now must not cut off the file's summary and footer
            rec.add_metadata("run", md)
            rec.close()
        if written != output:  # resumed from the output file itself: the joined file takes its place
            if phase:
                os.replace(written, output)
            else:  # stopped before the recorded part was copied: the file resumed from stays
                written.unlink(missing_ok=True)
        summary["total_wall_time"] = time.perf_counter() - wall0
    return RunResult(output, kind, summary)


def _default_op(model: GearboxModel):
    return model.operating_points[0] if model.operating_points else None


def run_operating_point(
    model: GearboxModel,
    speed_rpm: float | None = None,
    torque: float | None = None,
    duration: float | None = None,
    output: Path = Path("run.mcap"),
    rigid_housing: bool = False,
    time_step: float | None = None,
    progress: bool = True,
    resume: Path | None = None,
) -> RunResult:
    """Settle and record one steady operating point.

    Parameters
    ----------
    model : GearboxModel
    speed_rpm, torque, duration : float, optional
        Input speed [rpm], output torque [N m], recorded duration [s]; None = the model's first
        operating point (or its drive speed / load torque and 0.1 s).
    output : Path
        MCAP file to write.
    rigid_housing : bool
        Bearings to ground even if the model has a flexible housing.
    time_step : float, optional
        Fixed step [s]; None = ``model.solver.step``.
    progress : bool
        tqdm bar on stderr.
    resume : Path, optional
        An interrupted or killed recording of this run to continue (:mod:`.restart`).
    """
    op = _default_op(model)
    speed_rpm = speed_rpm if speed_rpm is not None else (op.speed_rpm if op else model.drive.speed_rpm)
    torque = torque if torque is not None else (op.torque if op else model.load.torque)
    duration = duration if duration is not None else (op.duration if op else 0.1)
    settle = op.settle_time if op else 0.05
    if not (speed_rpm > 0 and duration > 0 and torque >= 0):
        raise ValueError(
            f"need speed_rpm > 0, duration > 0 s and torque >= 0 N m, got {speed_rpm}, {duration}, {torque}"
        )
    profile = SpeedProfile(speed_rpm * math.pi / 30.0)
    opd = {"kind": "operating_point", "speed_rpm": speed_rpm, "torque": torque, "duration": duration}
    return _run(
        model,
        output,
        "operating point",
        opd,
        profile,
        torque,
        rigid_housing,
        time_step,
        progress,
        duration,
        settle,
        resume,
    )


def run_runup(
    model: GearboxModel,
    from_rpm: float | None = None,
    to_rpm: float | None = None,
    ramp_time: float | None = None,
    torque: float | None = None,
    output: Path = Path("runup.mcap"),
    rigid_housing: bool = False,
    time_step: float | None = None,
    progress: bool = True,
    resume: Path | None = None,
) -> RunResult:
    """Ramp the input speed linearly from ``from_rpm`` to ``to_rpm`` over ``ramp_time`` [s], recording all of it.

    None = the model's first run-up (``runups[0]``). ``resume``: as for :func:`run_operating_point`.
    """
    ru = model.runups[0] if model.runups else None
    if ru is None and None in (from_rpm, to_rpm, ramp_time):
        raise ValueError("the model has no [[runups]]: give from_rpm, to_rpm and ramp_time")
    from_rpm = from_rpm if from_rpm is not None else ru.from_rpm
    to_rpm = to_rpm if to_rpm is not None else ru.to_rpm
    ramp_time = ramp_time if ramp_time is not None else ru.time
    torque = torque if torque is not None else (ru.torque if ru else model.load.torque)
    if not ramp_time > 0:
        raise ValueError(f"ramp_time must be > 0 s, got {ramp_time}")
    w0, w1 = from_rpm * math.pi / 30.0, to_rpm * math.pi / 30.0
    profile = SpeedProfile(w0, alpha=(w1 - w0) / ramp_time)
    settle = ru.settle_time if ru is not None else RUNUP_SETTLE_TIME
    opd = {
        "kind": "runup",
        "from_rpm": from_rpm,
        "to_rpm": to_rpm,
        "time": ramp_time,
        "torque": torque,
        "settle_time": settle,
    }
    return _run(
        model, output, "run-up", opd, profile, torque, rigid_housing, time_step, progress, ramp_time, settle, resume
    )
