"""Excitation loads at a marker (not only at the centre of mass): imbalance and harmonic forces.

``drive.add_imbalance`` puts the rotating force at the body's reference point; a real imbalance sits at
an axial station, and the moment of the force about the centre of mass loads the bearings unequally,
so these loads take the marker at the station.
"""

from __future__ import annotations

from typing import Callable, Sequence

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np


def add_station_imbalance(mbs: exu.MainSystem, marker: int, node: int, unbalance: float, phase: float = 0.0) -> int:
    """Rotating force ``m e w^2 [cos phi, sin phi, 0]`` fixed in the shaft frame, at ``marker``.

    ``node`` is the shaft's Rxyz node (its spin speed is coordinate 5); ``unbalance`` m e [kg m].
    """
    if unbalance < 0:
        raise ValueError(f"unbalance must be >= 0 kg m, got {unbalance}")
    c, s = np.cos(phase), np.sin(phase)

    def uf(mbs_, t, vec):
        w = float(mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t)[5])
        f = unbalance * w * w
        return [f * c, f * s, 0.0]

    return int(
        mbs.AddLoad(
            ei.LoadForceVector(markerNumber=marker, bodyFixed=True, loadVector=[0, 0, 0], loadVectorUserFunction=uf)
        )
    )


def harmonic_force(
    direction: Sequence[float],
    amplitudes: Sequence[float],
    phases: Sequence[float],
    argument: Callable[[float], np.ndarray],
) -> Callable[[float], np.ndarray]:
    """``t -> d sum_k A_k sin(arg_k(t) + phi_k)`` [N] with ``d`` the unit ``direction``."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    a = np.asarray(amplitudes, float)
    p = np.asarray(phases, float)
    return lambda t: d * float(a @ np.sin(argument(t) + p))


def add_harmonic_force(
    mbs: exu.MainSystem,
    marker: int,
    direction: Sequence[float],
    amplitudes: Sequence[float],
    phases: Sequence[float],
    argument: Callable[[float], np.ndarray],
) -> int:
    """Force ``d sum_k A_k sin(arg_k(t) + phi_k)`` (global direction ``d``) at ``marker``.

    ``argument(t)`` returns the phase angles ``arg_k(t)`` [rad]: ``2 pi f_k t`` for fixed frequencies,
    ``o_k theta_drive(t)`` for orders of the drive speed (follows a run-up).
    """
    force = harmonic_force(direction, amplitudes, phases, argument)

    def uf(mbs_, t, vec):
        return force(t).tolist()

    return int(
        mbs.AddLoad(
            ei.LoadForceVector(markerNumber=marker, bodyFixed=False, loadVector=[0, 0, 0], loadVectorUserFunction=uf)
        )
    )
