"""Kinematics and torque flow of the gear train: speed ratios, the road-load torque, static mesh forces.

No engine: the time domain, the frequency domain and ``info`` all take these from here.
"""

from __future__ import annotations

import math

import numpy as np

from .. import gears
from ..model import GearboxModel, GearPair

#: damping ratio of an engaged clutch's torsional coupling (time and frequency domain)
CLUTCH_DAMPING_RATIO = 0.02


def output_torque(
    model: GearboxModel, input_rpm: float, ratios: dict[str, float] | None = None, torque: float | None = None
) -> float:
    """Total load torque at the output at an input speed: ``T0 + c1 w + c2 w^2`` (road load) [N m].

    ``torque`` is T0 (default the model's ``load.torque``); ``w`` the output speed [rad/s].
    """
    ratios = ratios or shaft_speed_ratios(model)
    t0 = model.load.torque if torque is None else torque
    w = abs(ratios[model.load.shaft] * input_rpm * math.pi / 30.0)
    return t0 + model.load.linear_coefficient * w + model.load.quadratic_coefficient * w * w


def shaft_speed_ratios(model: GearboxModel) -> dict[str, float]:
    """Speed of every shaft relative to the input shaft (signed: an external mesh reverses; a worm
    pair's sign follows from its hand and axes, :func:`mbs_gearbox.gears.worm.worm_speed_sign`).

    Shafts that no engaged clutch or gear pair connects to the input get ``nan``.
    """
    ratio = {model.drive.shaft: 1.0}
    links: list[tuple[str, str, float]] = []
    for p in model.gear_pairs:
        g1, g2 = model.gear(p.driving), model.gear(p.driven)
        if p.kind == "worm":
            s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
            r = (
                g1.teeth
                / g2.teeth
                * gears.worm_speed_sign(
                    s1.direction, s2.direction, s1.point(g1.axial_position), s2.point(g2.axial_position), g1.hand
                )
            )
        else:
            r = -g1.teeth / g2.teeth
        links.append((g1.shaft, g2.shaft, r))
    for c in model.clutches:
        if c.engaged and c.shaft_b:
            links.append((c.shaft, c.shaft_b, 1.0))
    changed = True
    while changed:
        changed = False
        for a, b, r in links:
            if a in ratio and b not in ratio:
                ratio[b] = ratio[a] * r
                changed = True
            elif b in ratio and a not in ratio:
                ratio[a] = ratio[b] / r
                changed = True
    return {s.name: ratio.get(s.name, math.nan) for s in model.shafts}


def mesh_forces(model: GearboxModel, geometries: dict, output_torque: float) -> tuple[dict[str, float], float]:
    """Static mesh forces along the transverse line of action for an output torque (no losses).

    Each shaft other than the input takes its torque from the pair whose driven gear it carries and
    passes it on through the pairs it drives and its load: ``F_p r_b,driven = sum_q F_q r_b,driving,q
    + T_load``. Returns the forces by pair name and the input torque [N m].
    """
    pairs = list(model.gear_pairs)
    n = len(pairs)
    if n == 0:
        return {}, output_torque if model.load.shaft == model.drive.shaft else 0.0

    def rb(p: GearPair, which: str) -> float:
        geo = geometries.get(p.name)
        g = model.gear(p.driving if which == "driving" else p.driven)
        if geo is None:
            return g.reference_diameter / 2
        return geo.r_b1 if which == "driving" else geo.r_b2

    groups = _rigid_groups(model)
    A = np.zeros((n, n))
    b = np.zeros(n)
    for i, p in enumerate(pairs):
        driven_group = groups[model.gear(p.driven).shaft]
        A[i, i] = rb(p, "driven")
        for j, q in enumerate(pairs):
            if groups[model.gear(q.driving).shaft] == driven_group:
                A[i, j] -= rb(q, "driving")
        if groups[model.load.shaft] == driven_group:
            b[i] = output_torque
    try:
        F = np.linalg.solve(A, b)
    except np.linalg.LinAlgError as exc:
        raise ValueError(
            "the gear train's torque flow is statically indeterminate (several pairs drive one "
            "shaft); mesh forces cannot be derived from the load torque"
        ) from exc
    forces = {p.name: float(f) for p, f in zip(pairs, F)}
    input_group = groups[model.drive.shaft]
    t_in = sum(forces[p.name] * rb(p, "driving") for p in pairs if groups[model.gear(p.driving).shaft] == input_group)
    if groups[model.load.shaft] == input_group:
        t_in += output_torque
    return forces, float(t_in)


def _rigid_groups(model: GearboxModel) -> dict[str, str]:
    """Shafts joined by engaged clutches share one rotation; maps shaft -> group representative."""
    group = {s.name: s.name for s in model.shafts}

    def find(x: str) -> str:
        while group[x] != x:
            x = group[x]
        return x

    for c in model.clutches:
        if c.engaged and c.shaft_b:
            group[find(c.shaft_b)] = find(c.shaft)
    return {s: find(s) for s in group}


def driveline_inertia(model: GearboxModel, polar: dict[str, float], ratios: dict[str, float]) -> float:
    """Polar inertia of the whole driveline referred to the input shaft [kg m^2]: the motor rotor, every shaft
    (``polar``: its polar inertia, rotors rigidly on it included) times its speed ratio squared, and a coupled load
    machine."""
    j = sum(polar[s] * ratios[s] ** 2 for s in polar if math.isfinite(ratios[s]))
    if model.drive.kind == "motor" and model.drive.coupling_stiffness > 0.0:
        j += model.drive.motor_inertia
    if model.load.coupling_stiffness > 0.0:
        j += model.load.machine_inertia * ratios[model.load.shaft] ** 2
    return j


def pi_gains(bandwidth: float, inertia: float, kp: float = 0.0, ki: float = 0.0) -> tuple[float, float]:
    """PI speed-controller gains ``(kp, ki)`` [N m s/rad, N m/rad] for a crossover at ``bandwidth`` [Hz] on the
    inertia ``inertia`` [kg m^2]: ``kp = 2 pi f J``, ``ki = kp 2 pi f / 4`` (integral corner at a quarter of the
    crossover), each unless given (> 0).

    Examples
    --------
    >>> kp, ki = pi_gains(10.0, 0.5)
    >>> round(kp, 3), round(ki, 2)
    (31.416, 493.48)
    """
    w = 2.0 * math.pi * bandwidth
    kp = kp or w * inertia
    return kp, ki or kp * w / 4.0


def controller_gains(
    model: GearboxModel, polar: dict[str, float], ratios: dict[str, float]
) -> dict[str, tuple[float, float]]:
    """The PI gains ``(kp, ki)`` of the model's speed controllers: ``"drive"`` for a motor drive, ``"load"`` for a
    speed-controlled load machine (the machine's inertia, or the driveline's referred to the output shaft when the
    machine sits on it). ``polar``: each shaft's polar inertia [kg m^2]."""
    d, ld = model.drive, model.load
    j_line = driveline_inertia(model, polar, ratios)
    out = {}
    if d.kind == "motor":
        out["drive"] = pi_gains(d.controller_bandwidth, j_line, d.controller_kp, d.controller_ki)
    if ld.control == "speed":
        j = ld.machine_inertia if ld.coupling_stiffness > 0.0 else j_line / ratios[ld.shaft] ** 2
        out["load"] = pi_gains(ld.controller_bandwidth, j)
    return out
