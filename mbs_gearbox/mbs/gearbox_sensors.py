"""What an assembled gearbox records: one sensor group per topic of ``docs/recording.md``.

Everything that is a function of the state (shafts, meshes, bank bearings, a linear housing and a modal
housing's mounts) is a state group, evaluated over the buffered samples when the sensor set drains;
connectors, an FFRF housing and the drive are read live.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from ..parts.frame import Frame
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


def add_sensors(gb: Gearbox) -> None:
    """One sensor group per topic of ``docs/recording.md``. Everything that is a function of the state
    (shafts, meshes, bank bearings, a linear housing and a modal housing's mounts) is a state group,
    evaluated over the buffered samples when the set drains; connectors and the drive are read live."""
    sensors, fr, mbs = gb.sensors, gb.frame, gb.mbs
    col = _Columns(mbs)
    for name, s in gb.shafts.items():
        sensors.add_state(
            f"/shaft/{name}/speed",
            ["angle", "speed"],
            ["rad", "rad/s"],
            (lambda n: lambda t, q, v: np.column_stack((q[:, col(n)[5]], v[:, col(n)[5]])))(s.body.node),
            f"spin angle and speed of shaft {name} about the common shaft axis",
        )
    for name, me in gb.meshes.items():
        sensors.add_state(
            f"/mesh/{name}/dte",
            ["dte", "force", "position"],
            ["m", "N", "-"],
            (
                lambda me_, a, b: (
                    lambda t, q, v: me_.evaluate_series(t, q[:, col(a)], v[:, col(a)], q[:, col(b)], v[:, col(b)])
                )
            )(me, me.gear1.node, me.gear2.node),
            f"gear mesh {name}: compression along the transverse line of action, force, mesh position",
        )
        gb.load_probes[f"mesh {name}"] = (lambda me_: lambda m: abs(me_.evaluate(m, m.systemData.GetTime())[1]))(me)
    bank_loads: dict = {"q": None}

    def bank_bearing(i: int):
        def evaluate(t, q, v):
            if bank_loads["q"] is not q:  # all bank bearings at once, in gearbox axes
                L = gb.force_bank.loads_series(q, v)
                bank_loads.update(q=q, L=fr.to_gearbox(L.reshape(len(t), -1, 2, 3)).reshape(len(t), -1, 6))
            return bank_loads["L"][:, i]

        return evaluate

    for name, b in gb.bearings.items():
        args = (f"/bearing/{name}/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N"] * 3 + ["N m"] * 3)
        what = f"force and moment of the shaft on the outer ring of bearing {name}, gearbox coordinates"
        if b.bank_index is not None:
            sensors.add_state(*args, bank_bearing(b.bank_index), what)
        else:
            sensors.add(*args, (lambda n: lambda m, t: gb.bearing_load(n))(name), what)
        gb.load_probes[f"bearing {name}"] = (lambda n: lambda m: float(np.linalg.norm(gb.bearing_load(n)[:3])))(name)
    h = gb.housing
    if h is not None:
        for name in h.mount_names():
            args = (f"/mount/{name}/force", ["Fx", "Fy", "Fz"], ["N"] * 3)
            what = f"force of the housing on the ground at mount {name}, gearbox coordinates"
            if h.modal:
                sensors.add_state(
                    *args, (lambda n: lambda t, q, v: fr.to_gearbox(h.mount_force_series(mbs, n, q, v)))(name), what
                )
            else:
                sensors.add(*args, (lambda n: lambda m, t: fr.to_gearbox(h.mount_force(m, n)))(name), what)
        _add_housing_sensors(sensors, fr, mbs, h)
    if gb.drive is not None:
        d = gb.drive
        sensors.add(
            "/drive/torque",
            ["torque"],
            ["N m"],
            lambda m, t: [d.torque(m, t)],
            f"torque of the input drive on shaft {gb.model.drive.shaft} ({d.mode})",
        )


def _add_housing_sensors(sensors: SensorSet, fr: Frame, mbs: exu.MainSystem, h: FlexHousing) -> None:
    """Modal coordinates and rates, frame velocity and point velocities of the housing: state groups for
    a linear housing (its ``[u_f, φ_f, q]`` is a linear map of the system state), live for an FFRF body."""
    nm = h.body.n_modes
    groups = [
        (
            "/housing/modal_coordinates",
            [f"q{i}" for i in range(nm)],
            ["-"] * nm,
            lambda x, x_t: x[..., 6:],
            "modal coordinates of the reduced housing",
        ),
        (
            "/housing/modal_velocities",
            [f"qd{i}" for i in range(nm)],
            ["1/s"] * nm,
            lambda x, x_t: x_t[..., 6:],
            "modal velocities of the reduced housing",
        ),
        (
            "/housing/frame_velocity",
            ["vx", "vy", "vz", "wx", "wy", "wz"],
            ["m/s"] * 3 + ["rad/s"] * 3,
            lambda x, x_t: np.concatenate((fr.to_gearbox(x_t[..., :3]), fr.to_gearbox(x_t[..., 3:6])), axis=-1),
            "velocity and angular velocity of the housing floating frame, gearbox coordinates",
        ),
    ]
    for topic, names, units, of_state, what in groups:
        if h.linear:
            sensors.add_state(
                topic, names, units, (lambda f: lambda t, q, v: f(*h.state_series(mbs, q, v)))(of_state), what
            )
        else:
            sensors.add(topic, names, units, (lambda f: lambda m, t: f(*h.state(m, t)))(of_state), what)
    for name in h.body.points:
        args = (f"/housing/point/{name}/velocity", ["vx", "vy", "vz"], ["m/s"] * 3)
        what = f"velocity of housing point {name}, gearbox coordinates"
        if h.linear:
            sensors.add_state(
                *args,
                (lambda k: lambda t, q, v: fr.to_gearbox(h.point_velocity_series(h.state_series(mbs, q, v)[1], k)))(
                    name
                ),
                what,
            )
        else:
            sensors.add(*args, (lambda k: lambda m, t: fr.to_gearbox(h.point_velocity(m, t, k)))(name), what)
