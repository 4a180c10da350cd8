"""A one-degree-of-freedom torsional gear-mesh model as a cheap stand-in point function.

It lets the study machinery (scheduling, recording, indexing, resuming, figures) run for real
in tests and benchmarks without the Exudyn simulator: it integrates the classical single-mesh
torsional model with :func:`scipy.integrate.solve_ivp` and writes an MCAP laid out as
``docs/recording.md`` prescribes. It is not the gearbox simulator and is not used by
:func:`~mbs_gearbox.studies.runner.run_study` unless asked for.

Model (first gear pair of the model only, rigid shafts, rigid housing; Kahraman & Singh,
"Non-linear dynamics of a spur gear pair", J. Sound Vib. 142(1), 1990, eq. 1 without backlash):
the dynamic transmission error ``x = r_b1 theta_1 + r_b2 theta_2`` along the transverse line of
action obeys ``m_e x'' + c x' + k(s) (x - e(s)) = F`` with the equivalent mass
``m_e = J1 J2 / (J1 r_b2^2 + J2 r_b1^2)``, the mesh stiffness ``k(s)`` and static transmission
error ``e(s)`` over the mesh-cycle position ``s`` from the pair's STE table at the static load
``F = T_out / r_b2``, and ``c = 2 zeta sqrt(k_mean m_e)`` with the pair's ``damping_ratio``.
The mesh force is shared by the bearings of each shaft by the lever rule along the shaft.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..model import GearboxModel
from ..record import Recorder, run_metadata
from ..record import topics as T
from .spec import StudyPoint

SETTLE_TIME = 0.02
"""Time integrated before recording starts [s] (the free vibration of the start decays)."""


@dataclass(frozen=True)
class SurrogateResult:
    """What the surrogate returns: the MCAP written and a few numbers."""

    output: Path
    summary: dict[str, Any] = field(default_factory=dict)

    def describe(self) -> str:
        return f"surrogate run -> {self.output} ({json.dumps(self.summary)})"


def _lever(shaft_bearings: list, station: float) -> dict[str, float]:
    """Share of a force at ``station`` carried by each bearing (two outer ones, lever rule)."""
    if len(shaft_bearings) == 1:
        return {shaft_bearings[0].name: 1.0}
    a, b = min(shaft_bearings, key=lambda x: x.axial_position), max(shaft_bearings, key=lambda x: x.axial_position)
    wb = (station - a.axial_position) / (b.axial_position - a.axial_position)
    return {a.name: 1.0 - wb, b.name: wb}


def surrogate_point(
    model: GearboxModel,
    point: StudyPoint,
    output: Path,
    *,
    duration: float | None = None,
    rigid_housing: bool = True,
    time_step: float | None = None,
) -> SurrogateResult:
    """Integrate the torsional mesh model at one study point and write ``output`` (MCAP).

    Same calling convention as :func:`mbs_gearbox.studies.runner.simulate_point`.
    ``time_step`` [s] sets the sampling interval of the record (default: 1/16 of the mesh period,
    at least 10 kHz). ``rigid_housing`` is accepted and ignored (the surrogate has no housing).
    """
    from ..parts import derive, mesh_forces

    parts = derive(model, torque=point.torque)
    pp = parts.pairs[0]
    z1 = pp.z_driving
    ratio_1 = abs(parts.ratios[pp.driving_shaft])
    j1, j2 = parts.mass[pp.driving_shaft].polar, parts.mass[pp.driven_shaft].polar
    rb1, rb2 = pp.r_b_driving, pp.r_b_driven
    m_e = j1 * j2 / (j1 * rb2**2 + j2 * rb1**2)
    f_static = mesh_forces(model, {q.name: q.geometry for q in parts.pairs}, point.torque)[0][pp.name]
    load = float(np.clip(f_static, pp.table.load[0], pp.table.load[-1]))
    pos_tab = np.append(pp.table.position, 1.0)
    k_tab = np.append(pp.table.stiffness_at_load(load), pp.table.stiffness_at_load(load)[0])
    e_tab = np.append(pp.table.ste_at_load(load), pp.table.ste_at_load(load)[0])
    k_mean = float(np.mean(k_tab[:-1]))
    c = 2.0 * pp.pair.damping_ratio * math.sqrt(k_mean * m_e)

    if point.kind == "runup":
        r = point.runup
        w0, w1, t_end = (r.from_rpm * math.pi / 30.0, r.to_rpm * math.pi / 30.0, r.ramp_time)
        settle = 0.0
    else:
        op = model.operating_points[0] if model.operating_points else None
        w0 = w1 = point.speed_rpm * math.pi / 30.0
        settle = SETTLE_TIME
        t_end = settle + (duration or (op.duration if op else 0.1))
    alpha = (w1 - w0) / t_end if point.kind == "runup" else 0.0

    def angle(t: np.ndarray | float) -> np.ndarray | float:
        return w0 * t + 0.5 * alpha * t * t

    def mesh_position(t: np.ndarray | float) -> np.ndarray | float:
        return np.mod(z1 * ratio_1 * angle(t) / (2.0 * math.pi), 1.0)

    def rhs(t: float, y: np.ndarray) -> list[float]:
        s = mesh_position(t)
        k, e = np.interp(s, pos_tab, k_tab), np.interp(s, pos_tab, e_tab)
        return [y[1], (f_static - k * (y[0] - e) - c * y[1]) / m_e]

    f_mesh_max = z1 * ratio_1 * max(w0, w1) / (2.0 * math.pi)
    dt = time_step or min(1.0 / 10_000.0, 1.0 / (16.0 * f_mesh_max))
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    sol = solve_ivp(rhs, (0.0, t[-1]), [f_static / k_mean, 0.0], t_eval=t, rtol=1e-7, atol=[1e-12, 1e-8], max_step=dt)
    if not sol.success:
        raise RuntimeError(f"surrogate integration failed: {sol.message}")
    keep = t >= settle - 1e-12
    t, x, v = t[keep], sol.y[0][keep], sol.y[1][keep]
    s = mesh_position(t)
    force = np.interp(s, pos_tab, k_tab) * (x - np.interp(s, pos_tab, e_tab)) + c * v

    g1, g2 = model.gear(pp.pair.driving), model.gear(pp.pair.driven)
    alpha_t = math.atan(
        math.tan(math.radians(g1.normal_pressure_angle_deg)) / math.cos(math.radians(g1.helix_angle_deg))
    )
    direction = np.array([math.sin(alpha_t), math.cos(alpha_t), math.tan(math.radians(g1.helix_angle_deg))])
    shares: dict[str, tuple[float, float]] = {}
    for gear, sign in ((g1, 1.0), (g2, -1.0)):
        for name, w in _lever([b for b in model.bearings if b.shaft == gear.shaft], gear.axial_position).items():
            shares[name] = (sign, w)

    speed_of = {pp.driving_shaft: ratio_1, pp.driven_shaft: abs(parts.ratios[pp.driven_shaft])}
    md = run_metadata(
        model.sha256,
        dt,
        point_metadata(point, t_end - settle),
        status="completed",
        model="surrogate: torsional single-mesh model (mbs_gearbox.studies.surrogate)",
    )
    gearbox = {
        "input_shaft": model.drive.shaft,
        "shafts": {k: {"ratio": val} for k, val in parts.ratios.items()},
        "meshes": {
            pp.name: {
                "driving_shaft": pp.driving_shaft,
                "driven_shaft": pp.driven_shaft,
                "z_driving": pp.z_driving,
                "z_driven": pp.z_driven,
                "order": parts.mesh_order(pp.name),
            }
        },
        "bearings": {b.name: {"shaft": b.shaft, "orders": {}} for b in model.bearings},
    }
    output = Path(output)
    with Recorder(block_size=5000).open(output, attachments={T.MODEL_ATTACHMENT: model.text.encode()}) as rec:

        def group(kind: T.TopicKind, item: str | None, values: np.ndarray) -> None:
            topic = kind.topic(item)
            rec.add_group(topic, list(kind.channel_names()), list(kind.channel_units()), kind.meaning)
            rec.append(topic, t, values)

        for name, ratio in speed_of.items():
            group(T.SHAFT_SPEED, name, np.column_stack([ratio * angle(t), ratio * (w0 + alpha * t)]))
        group(T.MESH_DTE, pp.name, np.column_stack([x, force, s]))
        for name, (sign, w) in shares.items():
            f = sign * w * force[:, None] * direction[None, :]
            group(T.BEARING_FORCE, name, np.hstack([f, np.zeros_like(f)]))
        group(T.DRIVE_TORQUE, None, (force * rb1)[:, None])
        rec.add_metadata(T.GEARBOX_RECORD, {T.GEARBOX_KEY: json.dumps(gearbox)})
        rec.add_metadata(T.RUN_RECORD, md)
    return SurrogateResult(
        output, {"samples": int(t.size), "mesh_force_mean_N": float(force.mean()), "rhs_evaluations": int(sol.nfev)}
    )


def point_metadata(point: StudyPoint, duration: float | None) -> dict[str, Any]:
    """The ``operating_point`` JSON of ``docs/recording.md`` for a study point."""
    if point.kind == "runup":
        r = point.runup
        return {
            "kind": "runup",
            "from_rpm": r.from_rpm,
            "to_rpm": r.to_rpm,
            "time": r.ramp_time,
            "torque": point.torque,
        }
    return {"kind": "operating_point", "speed_rpm": point.speed_rpm, "torque": point.torque, "duration": duration}
