"""Operating points and run-ups of a whole gearbox, recorded to MCAP (layout: ``docs/recording.md``).

Both start on the periodic steady state at the (start) speed under full load
(:func:`~mbs_gearbox.simulate.steady_state.steady_start`). :func:`run_operating_point` then checks that state
on what it records: the band levels of every bearing force and housing point velocity over two consecutive
windows of whole excitation periods (:func:`~mbs_gearbox.simulate.steady_state.settle`); when their non-periodic
residual is below ``solver.settle_tolerance`` those windows are the start of the recording, else earlier
windows are dropped (at most ``settle_time``) and a run that never got there says so. It records ``duration``
seconds (at least the two windows). :func:`run_runup` shows its start steady the same way, unrecorded, then
ramps the input speed and records the ramp. Where no static state can be solved, the load is ramped in instead
and the run is marked as such. On a solver failure the recording keeps everything flushed so far and its
``run`` metadata says ``failed: <message>``; the :class:`SimulationFailure` is re-raised. SIGINT and SIGTERM stop
the run after the current step (``interrupted at t = ... s of ... s``, :mod:`.interruption`).

From the moment the recording starts (an operating point's steady windows handed to the recorder, a run-up's
start shown steady) every chunk leaves a restart state, from which ``resume`` continues (:mod:`.restart`). A
resumed run neither solves the steady start nor settles again: its state lies inside the recorded part, and the
steady start's and the settling's outcome come from the restart state. A run stopped before its recording
started has no restart state and starts over.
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
from mbs_gearbox.frequency.modes import run_records
from mbs_gearbox.gears.face_load import peak_line_load
from mbs_gearbox.mbs import Gearbox, build_gearbox
from mbs_gearbox.mbs.drive import SpeedProfile
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import bearing_geometry, derive, prepare
from mbs_gearbox.parts.housing import surface_arrays
from mbs_gearbox.record import Recorder, run_metadata
from mbs_gearbox.simulate import restart
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation, SimulationFailure
from mbs_gearbox.simulate.interruption import Interrupted, StopRequest, stop_after_step
from mbs_gearbox.simulate.steady_state import HoldingSink, Settling, settle, settle_window, steady_start

#: where no static state is found, the run starts unloaded and ramps the load torque up over this many periods of
#: the slowest mesh: the bearings then take their static deflection quasi-statically. (A sudden full load on
#: unloaded ball bearings, whose stiffness is zero at zero load, threw the shafts of the tracked-vehicle model
#: out of their seats.)
LOAD_RAMP_MESH_PERIODS = 20
#: settling time of a run-up when the model gives none [s]
RUNUP_SETTLE_TIME = 0.02
#: longest settling window [s]: a common period of the excitation beyond it is not waited for
LONGEST_WINDOW = 0.5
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
        at = f" {s['name']!r}" if s.get("name") else ""
        parts = [
            f"wrote {self.output} ({self.kind}{at} at {s.get('speed_rpm', float('nan')):.6g} rpm, "
            f"{s.get('torque', float('nan')):.6g} N m, {s.get('housing', '?')} housing): "
            f"{s.get('simulated_time', 0.0):.4g} s simulated ({s.get('recorded_time', 0.0):.4g} s recorded) "
            f"in {s.get('steps', 0)} steps of {s.get('step_size', 0.0):.3g} s, wall {s.get('wall_time', 0.0):.1f} s "
            f"({s.get('us_per_step', float('nan')):.0f} us/step, "
            f"{s.get('newton_iterations_per_step', float('nan')):.2f} Newton it./step)"
        ]
        for name, v in s.get("mesh_force", {}).items():
            parts.append(f"mesh {name}: mean {v['mean']:.1f} N, peak {v['max']:.1f} N")
        for name, v in s.get("face_load", {}).items():
            parts.append(
                f"mesh {name}: K_Hbeta {v.get('K_Hbeta', float('nan')):.3f} (instantaneous peak-to-mean up to "
                f"{v.get('peak_to_mean_max', float('nan')):.3f}), dynamic misalignment "
                f"{v.get('misalignment_mean_m', float('nan')) * 1e6:.2f} um over the face, load centre "
                f"{v.get('load_centre_mean_m', float('nan')) * 1e3:+.2f} mm"
            )
        if "drive_torque_mean" in s:
            parts.append(f"mean drive torque {s['drive_torque_mean']:.2f} N m")
        if s.get("steady_state"):
            parts.append(s["steady_state"])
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
            "slice_centres_m": gb.meshes[p.name].slice_positions()[0].tolist(),
            "slice_widths_m": gb.meshes[p.name].slice_positions()[1].tolist(),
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


#: the summary's entries the ``run`` metadata holds as ``solver.<key>`` (JSON)
SOLVER_KEYS = (
    "steps",
    "newton_iterations",
    "jacobian_updates",
    "wall_time",
    "simulated_time",
    "us_per_step",
    "newton_iterations_per_step",
    "recorded_time",
    "samples",
    "settle",
    "steady_start",
    "face_load",
)


def solver_metadata(summary: dict) -> dict[str, str]:
    """The ``solver.<key>`` entries of the ``run`` metadata record from a run's summary (:data:`SOLVER_KEYS`)."""
    return {f"solver.{k}": json.dumps(v) for k, v in summary.items() if k in SOLVER_KEYS}


def _npz_bytes(arrays: dict) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


class RunningStats:
    """Running mean / max of the mesh forces and drive torque, fed from the recorder's append (a sink in front
    of the :class:`~mbs_gearbox.record.Recorder`); :meth:`figures` makes the summary's numbers of them."""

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

    def figures(self) -> dict:
        """The summary's numbers of what was appended: mean drive torque, mean and peak mesh force, a sliced
        mesh's dynamic misalignment, load centre, instantaneous peak-to-mean and K_Hbeta of its mean distribution."""
        out: dict = {}
        for topic, s in self.sum.items():
            mean = s / self.n[topic]
            if topic == "/drive/torque":
                out["drive_torque_mean"] = float(mean[0])
            elif topic.endswith("/dte"):
                out.setdefault("mesh_force", {})[topic.split("/")[2]] = {
                    "mean": float(mean[1]),
                    "max": float(self.max[topic][1]),
                }
            elif topic.endswith("/face_load"):  # dynamic misalignment and load of a sliced mesh
                face = out.setdefault("face_load", {}).setdefault(topic.split("/")[2], {})
                face.update(
                    misalignment_mean_m=float(mean[0]),
                    load_centre_mean_m=float(mean[2]),
                    peak_to_mean_max=float(self.max[topic][3]),
                )
            elif topic.endswith("/slice_load"):  # K_Hbeta of the time-averaged distribution across the face
                face = out.setdefault("face_load", {}).setdefault(topic.split("/")[2], {})
                face["K_Hbeta"] = float(peak_line_load(mean) / max(float(np.mean(mean)), 1e-300))
        return out


def start_phase(
    model: GearboxModel, parts, speed: float, settle_time: float, record_time: float, step: float, steady: bool
) -> tuple[float, bool, float, float]:
    """How a run starts at the input speed ``speed`` [rad/s]: the settling window [s] and whether it spans whole
    excitation periods (:func:`~.steady_state.settle_window`), the load ramp [s] (0 with a static state,
    ``steady``) and a run-up's hold at the start speed [s] (a whole number of steps of ``step``: the kink of the
    speed profile then falls on a step), for a run recording ``record_time`` [s] after ``settle_time`` [s]."""
    f_max = model.solver.max_frequency
    window, whole = settle_window(model, parts, speed, f_max, max(LONGEST_WINDOW, record_time / 2))
    ramp = 0.0
    if not steady and parts.pairs:
        f_mesh = min(parts.mesh_frequency(p.name, speed * 30 / math.pi) for p in parts.pairs)
        ramp = min(0.5 * max(settle_time, 2 * window), LOAD_RAMP_MESH_PERIODS / f_mesh if f_mesh > 0 else 1.0)
    # a run-up holds the start speed while the start is shown steady (and the load ramps in, where it does)
    hold = max(settle_time, 2 * window, 2 * ramp)
    return window, whole, ramp, step * math.ceil(hold / step - 1e-9)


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
    settle_tolerance: float | None = None,
    resume: Path | None = None,
    ramp_angle: float | None = None,
    records: bool = True,
    hold: float | None = None,
) -> RunResult:
    wall0 = time.perf_counter()
    tol = model.solver.settle_tolerance if settle_tolerance is None else settle_tolerance
    if not 0.0 < tol <= 1.0:
        raise ValueError(f"the settle tolerance must be in (0, 1] (a share of the fluctuation RMS), got {tol}")
    speed = abs(profile.speed(0.0))
    f_max = model.solver.max_frequency
    step = float(time_step if time_step is not None else model.solver.step)
    housing = "flexible" if model.housing.flexible and not rigid_housing else "rigid"
    parts = derive(model, torque=torque)
    prepared = prepare(model, torque, speed * 30 / math.pi, parts=parts, strict=False)
    steady = prepared.statics is not None and speed > 0.0
    window, whole, ramp, held = start_phase(model, parts, speed, settle_time, record_time, step, steady)
    checked = hold is None  # a given hold starts the ramp unchecked (a segment, whose overlap is its settling)
    if hold is not None and not (math.isfinite(hold) and hold >= 0 and steady):
        raise ValueError(f"a given hold must be a finite number >= 0 s and needs a static start, got {hold}")
    hold = held if hold is None else step * round(hold / step)
    if kind == "run-up":
        theta0 = profile.theta0 if ramp_angle is None else ramp_angle - profile.omega0 * hold
        profile = replace(profile, hold=hold, theta0=theta0)
        op = dict(op, hold=profile.hold)
    run = {
        "model_hash": model.sha256,
        "operating_point": op,
        "step_size": step,
        "housing": housing,
        "settling": {"settle_time": settle_time, "tolerance": tol},
    }
    resumed = restart.resume_from(resume, run) if resume is not None else None  # before the build: fail fast
    gb = build_gearbox(prepared, rigid_housing=rigid_housing, profile=profile, load_ramp=ramp)
    summary: dict = {
        "housing": housing,
        "step_size": step,
        "speed_rpm": speed * 30 / math.pi,
        "torque": torque,
        "name": op.get("name", ""),
        "notes": gb.notes,
    }
    start_notes: list[str] = []  # what the steady start says (a resumed run's come with its restart state)
    if not steady:
        gb.notes.append(f"no static state: the load is ramped in over {ramp:.3g} s from rest")
    elif resumed is None:  # (a resumed run starts from its restart state instead)
        try:
            start = steady_start(gb, step, f_max)
        except (ValueError, np.linalg.LinAlgError) as exc:
            start_notes.append(f"{exc}: the run starts from the kinematic state under full load")
        else:
            start_notes.extend(start.notes)
            summary["steady_start"] = {
                "static_residual_N": start.static_residual,
                "newton_iterations": start.newton_iterations,
                "harmonic_lines": len(start.frequencies),
                "fit_share": start.fit_share,
            }
    gb.notes.extend(start_notes)
    summary["build_time"] = time.perf_counter() - wall0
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
    for name, record in (run_records(prepared, op, rigid_housing=gb.housing is None) if records else {}).items():
        rec.add_metadata(name, record)
    sink = RunningStats(rec)
    holding = HoldingSink(sink)
    status = "completed"
    sim = None
    settled: Settling | None = None
    took_over = resumed is None  # the new file holds at least what the one resumed from holds
    # until the recording starts, the latest end of the run
    t_end = profile.hold + record_time if kind == "run-up" else ramp + settle_time + max(2 * window, record_time)
    try:
        checkpoint = restart.checkpoint_writer(rec, sink, run)
        if resumed is None:
            sim = Simulation(gb.mbs, settings, gb.sensors, holding, gb.load_probes)
            if ramp > 0:  # the load ramp is not part of the steady-state check
                sim.run(ramp, desc="load ramp")
                holding.drop_before(sim.time)
            if checked:
                longest = settle_time if kind == "operating point" else max(0.0, profile.hold - sim.time - 2 * window)
                settled = settle(sim, holding, window, tol, longest, f_max, whole)
                summary["settle"] = {
                    "settled": settled.settled,
                    "residual": settled.residual,
                    "band_Hz": settled.band_hz,
                    "window_s": settled.window,
                    "whole_periods": settled.whole_periods,
                    "discarded_s": settled.discarded,
                    "tolerance": tol,
                }
                summary["steady_state"] = settled.describe()
            else:
                summary["steady_state"] = (
                    f"not checked: the ramp starts {profile.hold:.4g} s after the steady start (a given hold)"
                )
            t_rec0 = None
            run.update({k: summary[k] for k in ("steady_start", "settle", "steady_state") if k in summary})
            with stop_after_step(sim.stop):  # writing: a signal stops the run after the next step
                if kind == "operating point":
                    t_rec0 = sim.time - min(2 * window, record_time)
                    holding.drop_before(t_rec0 - 0.5 * step)
                    holding.release()  # the steady windows (their last record_time) start the recording
                else:
                    holding.discard()  # recorded from here: the rest of the hold, then the ramp
                run.update(start_notes=start_notes, t_record_start=t_rec0)
                # restart states from the start of the recording on (one while settling would need the held
                # samples): the first one here, at the end of the settling's last chunk
                sim.on_chunk = checkpoint
                checkpoint(sim)
        else:
            holding.discard()  # nothing is held: the state lies inside the recorded part
            sim = Simulation(
                gb.mbs, settings, gb.sensors, holding, gb.load_probes, start=resumed.state, on_chunk=checkpoint
            )
            with stop_after_step(sim.stop):
                phase = restart.take_over(resumed, rec, sink)
            took_over = True
            run.update(phase)
            summary.update({k: v for k, v in phase.items() if k in ("steady_start", "settle", "steady_state")})
            gb.notes.extend(phase.get("start_notes", []))
            t_rec0 = phase.get("t_record_start")
        if t_rec0 is None:  # a run-up before its ramp: the rest of the hold at the start speed
            if profile.hold - sim.time > 0.5 * step:
                sim.run(profile.hold - sim.time, desc="hold")
            t_rec0 = sim.time
            run["t_record_start"] = t_rec0
        t_end = t_rec0 + record_time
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
        if holding.holding:  # a failure or a stop while settling: keep what was sampled
            with stop_after_step(StopRequest()):  # (a signal now must not cut a message in half)
                holding.release()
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
        summary.update(sink.figures())
        md = dict(base_md)
        md.update(status=status, **solver_metadata(summary))
        if "steady_state" in summary:
            md["steady_state"] = summary["steady_state"]
        with stop_after_step(StopRequest()):  # a signal now must not cut off the file's summary and footer
            rec.add_metadata("run", md)
            rec.close()
        if written != output:  # resumed from the output file itself: the new file takes its place
            if took_over:
                os.replace(written, output)
            else:  # stopped before the recorded part was copied: the file resumed from stays
                written.unlink(missing_ok=True)
        summary["total_wall_time"] = time.perf_counter() - wall0
    return RunResult(output, kind, summary)


def named(items, name: str | None, what: str):
    """The entry of ``items`` (operating points or run-ups) called ``name``, the first when ``name`` is None,
    None when there are none; a ValueError naming the choices for an unknown name."""
    if name is None:
        return items[0] if items else None
    for it in items:
        if it.name == name:
            return it
    raise ValueError(f"no {what} named {name!r}; the model's: {', '.join(repr(i.name) for i in items) or 'none'}")


def run_operating_point(
    model: GearboxModel,
    speed_rpm: float | None = None,
    torque: float | None = None,
    duration: float | None = None,
    output: Path = Path("run.mcap"),
    rigid_housing: bool = False,
    time_step: float | None = None,
    progress: bool = True,
    op_name: str | None = None,
    settle_time: float | None = None,
    settle_tolerance: float | None = None,
    resume: Path | None = None,
) -> RunResult:
    """Start one steady operating point on its steady state, show it steady and record it.

    Parameters
    ----------
    model : GearboxModel
    speed_rpm, torque, duration : float, optional
        Input speed [rpm], output torque [N m], recorded duration [s]; None = the operating point's (or the
        model's drive speed / load torque and 0.1 s).
    output : Path
        MCAP file to write.
    rigid_housing : bool
        Bearings to ground even if the model has a flexible housing.
    time_step : float, optional
        Fixed step [s]; None = ``model.solver.step``.
    progress : bool
        tqdm bar on stderr.
    op_name : str, optional
        The model's operating point to run (default: its first).
    settle_time : float, optional
        Longest unrecorded settling [s] (default: the operating point's).
    settle_tolerance : float, optional
        Largest non-periodic residual of the recorded steady state (default ``solver.settle_tolerance``).
    resume : Path, optional
        An interrupted or killed recording of this run (same model and options) to continue (:mod:`.restart`).
    """
    op = named(model.operating_points, op_name, "operating point")
    speed_rpm = speed_rpm if speed_rpm is not None else (op.speed_rpm if op else model.drive.speed_rpm)
    torque = torque if torque is not None else (op.torque if op else model.load.torque)
    duration = duration if duration is not None else (op.duration if op else 0.1)
    settle = settle_time if settle_time is not None else (op.settle_time if op else 0.05)
    if not (math.isfinite(speed_rpm) and speed_rpm > 0):
        raise ValueError(f"the speed must be a finite number > 0 rpm, got {speed_rpm}")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"the recorded duration must be a finite number > 0 s, got {duration}")
    if not (math.isfinite(torque) and torque >= 0):
        raise ValueError(f"the torque must be a finite number >= 0 N m, got {torque}")
    if not (math.isfinite(settle) and settle >= 0):
        raise ValueError(f"the settle time must be a finite number >= 0 s, got {settle}")
    profile = SpeedProfile(speed_rpm * math.pi / 30.0)
    opd = {
        "kind": "operating_point",
        "name": op.name if op else "",
        "speed_rpm": speed_rpm,
        "torque": torque,
        "duration": duration,
    }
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
        settle_tolerance,
        resume,
    )


@dataclass(frozen=True)
class RunupArgs:
    """A run-up as asked for, shared by :func:`run_runup`, :func:`runup_operating_point` and the segmented
    run-up (:mod:`mbs_gearbox.simulate.segments`); None takes the model's run-up ``runup_name`` (default its
    first), the model's solver settings or the load torque.

    Attributes
    ----------
    from_rpm, to_rpm : float, optional
        Input speed at the start and at the end of the ramp [rpm].
    ramp_time : float, optional
        Duration of the ramp [s].
    torque : float, optional
        Output torque [N m].
    runup_name : str, optional
        The model's run-up to take the others from.
    settle_time : float, optional
        Longest settling at the start speed [s].
    settle_tolerance : float, optional
        Largest non-periodic residual of the steady start (default ``solver.settle_tolerance``).
    rigid_housing : bool
        Bearings to ground even if the model has a flexible housing.
    time_step : float, optional
        Fixed step [s] (default ``solver.step``).

    Examples
    --------
    >>> RunupArgs(from_rpm=1000.0, to_rpm=2000.0, ramp_time=0.5).rigid_housing
    False
    """

    from_rpm: float | None = None
    to_rpm: float | None = None
    ramp_time: float | None = None
    torque: float | None = None
    runup_name: str | None = None
    settle_time: float | None = None
    settle_tolerance: float | None = None
    rigid_housing: bool = False
    time_step: float | None = None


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
    runup_name: str | None = None,
    settle_time: float | None = None,
    settle_tolerance: float | None = None,
    resume: Path | None = None,
    ramp_angle: float | None = None,
    records: bool = True,
    hold: float | None = None,
) -> RunResult:
    """Ramp the input speed linearly from ``from_rpm`` to ``to_rpm`` over ``ramp_time`` [s], recording all of it,
    after showing the start steady at ``from_rpm``.

    None = the run-up's (``runup_name``, default the model's first). ``resume``: as for
    :func:`run_operating_point`. ``ramp_angle`` [rad]: the input shaft's angle where the ramp starts (None: the
    angle the shaft reaches from 0 at t = 0 over the hold), so that a segment of a longer run-up
    (:mod:`mbs_gearbox.studies.segmented_runup`) turns its shafts as the whole run-up does; it is part of the
    recorded operating point. ``records`` False leaves out the coupled modes and the mesh tables
    (``frequency.modes.run_records``, the costliest part of a short run's set-up): a segment's joined file takes
    the whole run-up's. ``hold`` [s]: how long the start speed is held before the ramp (None: as long as showing
    the start steady takes, :func:`start_phase`); a given hold is not checked for steadiness (a segment after
    the first, whose overlap lets its start decay and whose join is checked).
    """
    opd = runup_operating_point(model, RunupArgs(from_rpm, to_rpm, ramp_time, torque, runup_name, settle_time))
    if ramp_angle is not None:
        if not math.isfinite(ramp_angle):
            raise ValueError(f"the ramp start angle must be a finite number of rad, got {ramp_angle}")
        opd["ramp_angle"] = ramp_angle
    w0, w1 = opd["from_rpm"] * math.pi / 30.0, opd["to_rpm"] * math.pi / 30.0
    profile = SpeedProfile(w0, alpha=(w1 - w0) / opd["time"])
    return _run(
        model,
        output,
        "run-up",
        opd,
        profile,
        opd["torque"],
        rigid_housing,
        time_step,
        progress,
        opd["time"],
        opd["settle_time"],
        settle_tolerance,
        resume,
        ramp_angle,
        records,
        hold,
    )


def runup_operating_point(model: GearboxModel, args: RunupArgs) -> dict:
    """The recorded ``operating_point`` of a run-up (without its ``hold``): ``args`` with None taken from the
    model's run-up ``args.runup_name`` (default its first), checked."""
    from_rpm, to_rpm, ramp_time, torque = args.from_rpm, args.to_rpm, args.ramp_time, args.torque
    ru = named(model.runups, args.runup_name, "run-up")
    if ru is None and None in (from_rpm, to_rpm, ramp_time):
        raise ValueError("the model has no [[runups]]: give from_rpm, to_rpm and ramp_time")
    from_rpm = from_rpm if from_rpm is not None else ru.from_rpm
    to_rpm = to_rpm if to_rpm is not None else ru.to_rpm
    ramp_time = ramp_time if ramp_time is not None else ru.time
    torque = torque if torque is not None else (ru.torque if ru else model.load.torque)
    for what, x in (("start speed", from_rpm), ("end speed", to_rpm)):
        if not (math.isfinite(x) and x >= 0):
            raise ValueError(f"the run-up {what} must be a finite number >= 0 rpm, got {x}")
    if not (math.isfinite(ramp_time) and ramp_time > 0):
        raise ValueError(f"the ramp time must be a finite number > 0 s, got {ramp_time}")
    if not (math.isfinite(torque) and torque >= 0):
        raise ValueError(f"the torque must be a finite number >= 0 N m, got {torque}")
    settle = args.settle_time if args.settle_time is not None else (ru.settle_time if ru else RUNUP_SETTLE_TIME)
    return {
        "kind": "runup",
        "name": ru.name if ru else "",
        "from_rpm": from_rpm,
        "to_rpm": to_rpm,
        "time": ramp_time,
        "torque": torque,
        "settle_time": settle,
    }
