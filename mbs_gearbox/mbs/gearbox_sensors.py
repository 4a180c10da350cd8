"""What an assembled gearbox records: one sensor group per topic of ``docs/recording.md``.

Everything that is a function of the state (shafts, meshes, bank bearings, a linear housing and a modal
housing's mounts) is a state group, evaluated over the buffered samples when the sensor set drains;
connectors, an FFRF housing and the drive are read live.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from ..parts.frame import Frame
from ..record import topics as T
from .gearbox import Gearbox
from .housing import FlexHousing
from .sensors import SensorSet


class _Columns:
    """Global ODE2 indices of nodes, read once ``Assemble()`` has made them."""

    def __init__(self, mbs: exu.MainSystem):
        self.mbs = mbs
        self._ltg: dict[int, np.ndarray] = {}

    def __call__(self, node: int) -> np.ndarray:
        i = self._ltg.get(node)
        if i is None:
            i = self._ltg[node] = np.asarray(self.mbs.systemData.GetNodeLTGODE2(node), np.int64)
        return i


def _topic(kind: T.TopicKind, item: str | None = None, count: int | None = None) -> tuple:
    """``(topic, channel names, units)`` of a topic of the recording vocabulary."""
    return kind.topic(item), kind.channel_names(count), kind.channel_units(count)


def add_sensors(gb: Gearbox) -> None:
    """One sensor group per topic of the recording vocabulary (:mod:`mbs_gearbox.record.topics`,
    ``docs/recording.md``). Everything that is a function of the state (shafts, rotors, meshes, bank bearings,
    a linear housing and a modal housing's mounts) is a state group, evaluated over the buffered samples when
    the set drains; connectors, an FFRF housing and the drive are read live."""
    sensors, fr, mbs = gb.sensors, gb.frame, gb.mbs
    col = _Columns(mbs)

    def spin(n: int, i: int):
        return lambda t, q, v: np.column_stack((q[:, col(n)[i]], v[:, col(n)[i]]))

    for name, s in gb.shafts.items():
        sensors.add_state(*_topic(T.SHAFT_SPEED, name), spin(s.body.node, 5), T.SHAFT_SPEED.meaning)
    for name, rotor in gb.rotors.items():
        sensors.add_state(*_topic(T.ROTOR_SPEED, name), spin(rotor.node, 0), T.ROTOR_SPEED.meaning)
    for name, me in gb.meshes.items():
        sensors.add_state(
            *_topic(T.MESH_DTE, name),
            (
                lambda me_, a, b: (
                    lambda t, q, v: me_.evaluate_series(t, q[:, col(a)], v[:, col(a)], q[:, col(b)], v[:, col(b)])
                )
            )(me, me.gear1.node, me.gear2.node),
            T.MESH_DTE.meaning,
        )
        gb.load_probes[f"mesh {name}"] = (lambda me_: lambda m: abs(me_.evaluate(m, m.systemData.GetTime())[1]))(me)
        if me.n_slices > 1:
            _add_face_sensors(sensors, col, me)
    bank_loads: dict = {"q": None}

    def bank_bearing(i: int):
        def evaluate(t, q, v):
            if bank_loads["q"] is not q:  # all bank bearings at once, in gearbox axes
                L = gb.force_bank.loads_series(q, v)
                bank_loads.update(q=q, L=fr.to_gearbox(L.reshape(len(t), -1, 2, 3)).reshape(len(t), -1, 6))
            return bank_loads["L"][:, i]

        return evaluate

    for name, b in gb.bearings.items():
        args = _topic(T.BEARING_FORCE, name)
        if b.bank_index is not None:
            sensors.add_state(*args, bank_bearing(b.bank_index), T.BEARING_FORCE.meaning)
        else:
            sensors.add(*args, (lambda n: lambda m, t: gb.bearing_load(n))(name), T.BEARING_FORCE.meaning)
        gb.load_probes[f"bearing {name}"] = (lambda n: lambda m: float(np.linalg.norm(gb.bearing_load(n)[:3])))(name)
    h = gb.housing
    if h is not None:
        for name in h.mount_names():
            args = _topic(T.MOUNT_FORCE, name)
            if h.modal:
                f = (lambda n: lambda t, q, v: fr.to_gearbox(h.mount_force_series(mbs, n, q, v)))(name)
                sensors.add_state(*args, f, T.MOUNT_FORCE.meaning)
            else:
                sensors.add(
                    *args, (lambda n: lambda m, t: fr.to_gearbox(h.mount_force(m, n)))(name), T.MOUNT_FORCE.meaning
                )
        _add_housing_sensors(sensors, fr, mbs, h)
    if gb.drive is not None:
        d = gb.drive
        sensors.add(*_topic(T.DRIVE_TORQUE), lambda m, t: [d.torque(m, t)], T.DRIVE_TORQUE.meaning)


def _add_face_sensors(sensors: SensorSet, col: _Columns, me) -> None:
    """The load across the face of a sliced mesh: one evaluation of the law per drained block for both topics."""
    a, b = me.gear1.node, me.gear2.node
    last: dict = {"q": None}

    def face(t, q, v):
        if last["q"] is not q:
            last.update(q=q, out=me.face_series(t, q[:, col(a)], v[:, col(a)], q[:, col(b)], v[:, col(b)]))
        return last["out"]

    sensors.add_state(*_topic(T.MESH_FACE_LOAD, me.name), lambda t, q, v: face(t, q, v)[0], T.MESH_FACE_LOAD.meaning)
    sensors.add_state(
        *_topic(T.MESH_SLICE_LOAD, me.name, me.n_slices), lambda t, q, v: face(t, q, v)[1], T.MESH_SLICE_LOAD.meaning
    )


def _add_housing_sensors(sensors: SensorSet, fr: Frame, mbs: exu.MainSystem, h: FlexHousing) -> None:
    """Modal coordinates and rates, frame velocity and point velocities of the housing: state groups for
    a linear housing (its ``[u_f, φ_f, q]`` is a linear map of the system state), live for an FFRF body."""
    nm = h.body.n_modes
    groups = [
        (_topic(T.HOUSING_MODAL_COORDINATES, count=nm), lambda x, x_t: x[..., 6:], T.HOUSING_MODAL_COORDINATES),
        (_topic(T.HOUSING_MODAL_VELOCITIES, count=nm), lambda x, x_t: x_t[..., 6:], T.HOUSING_MODAL_VELOCITIES),
        (
            _topic(T.HOUSING_FRAME_VELOCITY),
            lambda x, x_t: np.concatenate((fr.to_gearbox(x_t[..., :3]), fr.to_gearbox(x_t[..., 3:6])), axis=-1),
            T.HOUSING_FRAME_VELOCITY,
        ),
    ]
    for args, of_state, kind in groups:
        if h.linear:
            sensors.add_state(*args, (lambda f: lambda t, q, v: f(*h.state_series(mbs, q, v)))(of_state), kind.meaning)
        else:
            sensors.add(*args, (lambda f: lambda m, t: f(*h.state(m, t)))(of_state), kind.meaning)
    for name in h.body.points:
        args = _topic(T.HOUSING_POINT_VELOCITY, name)
        if h.linear:
            f = (lambda k: lambda t, q, v: fr.to_gearbox(h.point_velocity_series(h.state_series(mbs, q, v)[1], k)))(
                name
            )
            sensors.add_state(*args, f, T.HOUSING_POINT_VELOCITY.meaning)
        else:
            f = (lambda k: lambda m, t: fr.to_gearbox(h.point_velocity(m, t, k)))(name)
            sensors.add(*args, f, T.HOUSING_POINT_VELOCITY.meaning)
