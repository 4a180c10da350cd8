"""Input drive, output load, engine torque ripple and rotor imbalance on rigid Rxyz shafts.

All torques act about the spin axis (global z, see :mod:`mbs_gearbox.mbs.nodes`).

Drive modes
-----------
``"constraint"``: ``CoordinateConstraint`` on the spin coordinate with an ``offsetUserFunction``
θ(t) = θ0 + ω0 t + ½ α t² (tracked exactly; an index-3 constraint, so use a spectral radius < 1).
``"pd"``: a stiff PD speed controller as a ``CoordinateSpringDamper`` between ground and the spin
coordinate whose user function returns ``kp (θ − θ_ref(t)) + kd (θ_t − ω_ref(t))``; implicit (in the
Newton Jacobian) and an ODE, so it allows engine ripple to reach the shaft.
In both modes the reaction torque (the torque the drive puts into the shaft) is the connector's
``Force`` output with the sign flipped, see :meth:`Drive.torque`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
from numba import njit

from mbs_gearbox.mbs.nodes import RigidBody


@dataclass(frozen=True)
class SpeedProfile:
    """θ(t) = θ0 + ω0 t + ½ α τ² with ω(t) = ω0 + α τ, τ = max(t - hold, 0) [rad, rad/s, rad/s²].

    ``hold`` [s] keeps the start speed before the ramp begins (the settling phase of a run-up, as a
    test rig holds the start speed while the load comes on).
    """

    omega0: float
    alpha: float = 0.0
    theta0: float = 0.0
    hold: float = 0.0

    def angle(self, t: float) -> float:
        """θ(t) [rad]; ``t`` a float (the solver's user functions: no numpy call, ~1 µs less each) or an array."""
        if isinstance(t, float):
            tau = t - self.hold if t > self.hold else 0.0
        else:
            tau = np.maximum(t - self.hold, 0.0)
        return self.theta0 + self.omega0 * t + 0.5 * self.alpha * tau * tau

    def speed(self, t: float) -> float:
        """ω(t) [rad/s]; ``t`` a float or an array."""
        if isinstance(t, float):
            return self.omega0 + self.alpha * (t - self.hold if t > self.hold else 0.0)
        return self.omega0 + self.alpha * np.maximum(t - self.hold, 0.0)


@dataclass(frozen=True)
class Drive:
    """Handles of an input drive; ``object_number`` is the constraint or spring-damper."""

    mode: str
    object_number: int
    shaft: RigidBody
    profile: SpeedProfile
    kp: float = 0.0
    kd: float = 0.0

    def torque(self, mbs: exu.MainSystem, t: float) -> float:
        """Torque the drive applies to the shaft about +z [N m] at the current state and time t.

        The PD torque is recomputed from the state at ``t`` rather than read from the connector's
        ``Force`` output: in the solver's pre-step hook Exudyn already holds the step's end time
        while the state is the start of the step, and the output would mix the two.
        """
        if self.mode == "pd":
            q = mbs.GetNodeOutput(self.shaft.node, exu.OutputVariableType.Coordinates)[5]
            q_t = mbs.GetNodeOutput(self.shaft.node, exu.OutputVariableType.Coordinates_t)[5]
            return -(self.kp * (q - self.profile.angle(t)) + self.kd * (q_t - self.profile.speed(t)))
        # Lagrange multiplier λ (a state) acts as −λ on the spin coordinate
        return -float(np.ravel(mbs.GetObjectOutput(self.object_number, exu.OutputVariableType.Force))[0])


def _ground_coordinate_marker(mbs: exu.MainSystem) -> int:
    n = mbs.AddNode(ei.NodePointGround(visualization=ei.VNodePointGround(show=False)))
    return int(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)))


def add_speed_drive(
    mbs: exu.MainSystem,
    shaft: RigidBody,
    profile: SpeedProfile,
    mode: Literal["constraint", "pd"] = "constraint",
    kp: float = 0.0,
    kd: float = 0.0,
    name: str = "drive",
) -> Drive:
    """Drive the spin coordinate of ``shaft`` along ``profile``.

    Parameters
    ----------
    mode : {"constraint", "pd"}
    kp, kd : float
        PD gains [N m/rad, N m s/rad] (mode ``"pd"`` only; both > 0).
    """
    mg = _ground_coordinate_marker(mbs)
    if mode == "constraint":
        obj = mbs.AddObject(
            ei.CoordinateConstraint(
                name=name,
                markerNumbers=[mg, shaft.spin_marker],
                offsetUserFunction=lambda mbs_, t, item, off: profile.angle(t),
                offsetUserFunction_t=lambda mbs_, t, item, off: profile.speed(t),
                visualization=ei.VCoordinateConstraint(show=False),
            )
        )
    elif mode == "pd":
        if not (kp > 0 and kd > 0):
            raise ValueError(f"kp and kd must be > 0 for mode 'pd', got kp={kp}, kd={kd}")

        def uf(mbs_, t, item, u, u_t, k, d, off):
            return kp * (u - profile.angle(t)) + kd * (u_t - profile.speed(t))

        obj = mbs.AddObject(
            ei.CoordinateSpringDamper(
                name=name,
                markerNumbers=[mg, shaft.spin_marker],
                stiffness=0.0,
                damping=0.0,
                springForceUserFunction=uf,
                visualization=ei.VCoordinateSpringDamper(show=False),
            )
        )
    else:
        raise ValueError(f"mode must be 'constraint' or 'pd', got {mode!r}")
    return Drive(mode, int(obj), shaft, profile, float(kp), float(kd))


@dataclass(frozen=True)
class Rotor:
    """A rotor with one spin coordinate (``Node1D`` + ``ObjectRotationalMass1D``): a motor's or a load machine's."""

    node: int
    body: int
    spin_marker: int
    inertia: float


def add_rotor(
    mbs: exu.MainSystem, inertia: float, spin_speed: float = 0.0, name: str = "rotor", angle: float = 0.0
) -> Rotor:
    """A rotor of polar inertia ``inertia`` [kg m^2] spinning at ``spin_speed`` [rad/s] from the angle ``angle``
    [rad]."""
    if not inertia > 0:
        raise ValueError(f"{name}: the rotor inertia must be > 0 kg m^2, got {inertia}")
    node = mbs.AddNode(
        ei.Node1D(
            name=f"{name}node",
            referenceCoordinates=[0.0],
            initialCoordinates=[float(angle)],
            initialVelocities=[float(spin_speed)],
        )
    )
    body = mbs.AddObject(
        ei.ObjectRotationalMass1D(
            name=name,
            inertia=float(inertia),
            nodeNumber=node,
            visualization=ei.VObjectRotationalMass1D(show=False),
        )
    )
    marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    return Rotor(int(node), int(body), int(marker), float(inertia))


def add_coupling(mbs: exu.MainSystem, marker_a: int, marker_b: int, stiffness: float, damping: float, name: str) -> int:
    """A torsional coupling (``CoordinateSpringDamper``) between two spin coordinates [N m/rad, N m s/rad]."""
    return int(
        mbs.AddObject(
            ei.CoordinateSpringDamper(
                name=name,
                markerNumbers=[marker_a, marker_b],
                stiffness=float(stiffness),
                damping=float(damping),
                visualization=ei.VCoordinateSpringDamper(show=False),
            )
        )
    )


def add_speed_controller(
    mbs: exu.MainSystem,
    spin_marker: int,
    kp: float,
    ki: float,
    ratio: float,
    profile: SpeedProfile,
    feed: float = 0.0,
    name: str = "controller",
) -> int:
    """The PI speed controller of the force bank (``force_bank.CONTROLLER``) as a ``CoordinateSpringDamper`` with
    a Python user function, for a system without the bank: torque ``feed + ki (θ_ref - θ) + kp (ω_ref - ω)``."""

    def uf(mbs_, t, item, u, u_t, k, d, off):
        # the connector's force acts as -F on marker 1
        return -(feed + ki * (ratio * profile.angle(t) - u) + kp * (ratio * profile.speed(t) - u_t))

    return int(
        mbs.AddObject(
            ei.CoordinateSpringDamper(
                name=name,
                markerNumbers=[_ground_coordinate_marker(mbs), spin_marker],
                stiffness=0.0,
                damping=0.0,
                springForceUserFunction=uf,
                visualization=ei.VCoordinateSpringDamper(show=False),
            )
        )
    )


@dataclass(frozen=True)
class Motor:
    """A motor drive: a PI speed controller (``kp`` on the speed error [N m s/rad], ``ki`` on its integral, the
    angle error [N m/rad], ``feed`` the integral's start value [N m]) acting on a rotor joined to the input shaft
    by a torsional coupling, or on the input shaft itself (``rotor`` None). The controller is an element of the
    force bank."""

    shaft: RigidBody
    profile: SpeedProfile
    kp: float
    ki: float
    rotor: Rotor | None = None
    stiffness: float = 0.0
    damping: float = 0.0
    mode: str = "motor"
    feed: float = 0.0

    def torque(self, mbs: exu.MainSystem, t: float) -> float:
        """Torque the drive puts into the input shaft about +z [N m]: the coupling's, or the controller's."""
        ovt = exu.OutputVariableType
        s = self.shaft.node
        q, v = mbs.GetNodeOutput(s, ovt.Coordinates)[5], mbs.GetNodeOutput(s, ovt.Coordinates_t)[5]
        if self.rotor is not None:
            qr = float(np.ravel(mbs.GetNodeOutput(self.rotor.node, ovt.Coordinates))[0])
            vr = float(np.ravel(mbs.GetNodeOutput(self.rotor.node, ovt.Coordinates_t))[0])
            return self.stiffness * (qr - q) + self.damping * (vr - v)
        return self.feed + self.ki * (self.profile.angle(t) - q) + self.kp * (self.profile.speed(t) - v)


@dataclass(frozen=True)
class RoadLoad:
    """Resisting torque magnitude T(ω) = T0 + k1 |ω| + k2 ω² [N m], opposing the rotation."""

    T0: float
    k1: float = 0.0
    k2: float = 0.0

    def torque(self, omega: float) -> float:
        """Torque about +z acting on the shaft [N m] (negative for ω > 0)."""
        return ramped_road_torque(self.T0, self.k1, self.k2, 0.0, 0.0, float(omega))


@njit(cache=True)
def ramped_road_torque(T0: float, k1: float, k2: float, ramp: float, t: float, omega: float) -> float:
    """:meth:`RoadLoad.torque` times the smooth step ``3 x^2 - 2 x^3``, x = t / ramp (ramp 0: no ramp) [N m].

    Compiled, so that the force bank's kernel and the Python load paths share it.
    """
    x = min(max(t / ramp, 0.0), 1.0) if ramp > 0 else 1.0
    sign = 1.0 if omega > 0 else (-1.0 if omega < 0 else 0.0)
    return -x * x * (3.0 - 2.0 * x) * sign * (T0 + k1 * abs(omega) + k2 * omega * omega)


def _spin_speed(mbs: exu.MainSystem, node: int) -> float:
    return float(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t)[5])


def _spin_angle(mbs: exu.MainSystem, node: int) -> float:
    return float(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates)[5])


def add_load_torque(mbs: exu.MainSystem, shaft: RigidBody, torque: float) -> int:
    """A constant torque about the body z axis of ``shaft`` [N m] (``LoadTorqueVector`` in the body frame); a
    speed-dependent road load is :func:`add_road_load`."""
    return int(
        mbs.AddLoad(
            ei.LoadTorqueVector(markerNumber=shaft.marker, bodyFixed=True, loadVector=[0.0, 0.0, float(torque)])
        )
    )


def add_road_load(mbs: exu.MainSystem, target: "RigidBody | Rotor", road: RoadLoad, ramp: float = 0.0) -> int:
    """The road load ``road`` ramped in over ``ramp`` [s] (:func:`ramped_road_torque`; 0: no ramp) on a shaft (a
    body-fixed ``LoadTorqueVector``) or a rotor (a ``LoadCoordinate``): the path without the force bank.

    The speed is read from the state when the load is evaluated; loads are not part of the Newton Jacobian
    (Exudyn default), which is harmless while k1, k2 are small against the mesh stiffness.
    """
    node = target.node
    if isinstance(target, Rotor):

        def uf_rotor(mbs_, t, load):
            w = float(np.ravel(mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t))[0])
            return ramped_road_torque(road.T0, road.k1, road.k2, ramp, t, w)

        return int(mbs.AddLoad(ei.LoadCoordinate(markerNumber=target.spin_marker, load=0.0, loadUserFunction=uf_rotor)))

    def uf(mbs_, t, vec):
        return [0.0, 0.0, ramped_road_torque(road.T0, road.k1, road.k2, ramp, t, _spin_speed(mbs_, node))]

    return int(
        mbs.AddLoad(
            ei.LoadTorqueVector(
                markerNumber=target.marker, bodyFixed=True, loadVector=[0, 0, 0], loadVectorUserFunction=uf
            )
        )
    )


def add_torque_ripple(
    mbs: exu.MainSystem,
    target: "RigidBody | Rotor",
    orders: Sequence[float],
    amplitudes: Sequence[float],
    phases: Sequence[float] | None = None,
) -> int:
    """Engine or motor ripple T(θ) = Σ A_k sin(o_k θ + φ_k) [N m] on a shaft (about its body +z) or a rotor, θ
    their spin angle.

    A kinematic (``"constraint"``) drive on the same shaft absorbs it in its reaction torque.
    """
    o = np.asarray(orders, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    p = np.zeros_like(o) if phases is None else np.asarray(phases, dtype=float)
    if not (o.shape == a.shape == p.shape):
        raise ValueError("orders, amplitudes and phases must have the same length")
    node = target.node
    if isinstance(target, Rotor):

        def uf_rotor(mbs_, t, load):
            theta = float(np.ravel(mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates))[0])
            return float(a @ np.sin(o * theta + p))

        return int(mbs.AddLoad(ei.LoadCoordinate(markerNumber=target.spin_marker, load=0.0, loadUserFunction=uf_rotor)))

    def uf(mbs_, t, vec):
        return [0.0, 0.0, float(a @ np.sin(o * _spin_angle(mbs_, node) + p))]

    return int(
        mbs.AddLoad(
            ei.LoadTorqueVector(
                markerNumber=target.marker, bodyFixed=True, loadVector=[0, 0, 0], loadVectorUserFunction=uf
            )
        )
    )


def add_imbalance(mbs: exu.MainSystem, shaft: RigidBody, unbalance: float, phase: float = 0.0) -> int:
    """Rotating imbalance force m·e·ω² [N] (``unbalance`` = m·e [kg m]) fixed in the shaft frame.

    Body-frame force ``m e ω² [cos φ, sin φ, 0]`` at the centre of mass (the tangential m e α term of a
    run-up is neglected: α ≪ ω² for gearbox run-ups).
    """
    if unbalance < 0:
        raise ValueError(f"unbalance must be >= 0 kg m, got {unbalance}")
    c, s = np.cos(phase), np.sin(phase)

    def uf(mbs_, t, vec):
        f = unbalance * _spin_speed(mbs_, shaft.node) ** 2
        return [f * c, f * s, 0.0]

    return int(
        mbs.AddLoad(
            ei.LoadForceVector(
                markerNumber=shaft.marker, bodyFixed=True, loadVector=[0, 0, 0], loadVectorUserFunction=uf
            )
        )
    )
