"""Sensors that store into chunk buffers which the integrator drains, so memory stays flat.

Exudyn's own ``storeInternal`` sensor storage cannot be cleared during a run (1.13.6: no API; toggling
``storeInternal`` does not clear it), so the sensors here are Exudyn sensor items with
``storeInternal=False, writeToFile=False`` read by ``mbs.GetSensorValues`` (or plain Python
samplers), sampled from the step hook of :mod:`mbs_gearbox.simulate.integrator` into numpy buffers.

A :class:`SensorSet` holds groups; a group becomes one topic of the :class:`Sink`. A group either
samples live (:class:`SensorGroup`: a Python sampler called at every sample time) or is a function of
the state (:class:`StateGroup`): the set then copies the system's ODE2 coordinates and velocities once
per sample time and evaluates all state groups together, vectorised over the buffered samples, when it
drains (one state copy of ~2 µs against 5-40 µs per live group and sample).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox.mbs.bearing_element import BearingElement
from mbs_gearbox.mbs.drive import Drive
from mbs_gearbox.mbs.mesh_element import MeshElement
from mbs_gearbox.mbs.nodes import RigidBody

OVT = exu.OutputVariableType
Sampler = Callable[[exu.MainSystem, float], np.ndarray]
"""``sampler(mbs, t) -> values`` of one group at the current (converged) state."""
StateSampler = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""``evaluate(t (n,), q (n, N), v (n, N)) -> values (n, channels)`` of one group from the system's ODE2
coordinates and velocities at n sample times."""


class Sink(Protocol):
    """Where sampled data goes (the MCAP ``Recorder`` satisfies it)."""

    def add_group(self, topic: str, channel_names: Sequence[str], units: Sequence[str], description: str) -> None: ...

    def append(self, topic: str, t: np.ndarray, values: np.ndarray) -> None: ...

    def flush(self) -> None: ...


class NullSink:
    """A :class:`Sink` that drops the samples (timing runs, and tests that read the state directly)."""

    def add_group(self, topic: str, channel_names: Sequence[str], units: Sequence[str], description: str) -> None:
        pass

    def append(self, topic: str, t: np.ndarray, values: np.ndarray) -> None:
        pass

    def flush(self) -> None:
        pass


@dataclass
class Topic:
    """A recorded topic: its channels and their units."""

    topic: str
    channel_names: tuple[str, ...]
    units: tuple[str, ...]
    description: str


@dataclass
class SensorGroup(Topic):
    """A topic sampled live by ``sampler``; samples buffer until :meth:`drain`."""

    sampler: Sampler
    _t: list = field(default_factory=list)
    _v: list = field(default_factory=list)

    def sample(self, mbs: exu.MainSystem, t: float) -> None:
        self._t.append(t)
        self._v.append(np.array(self.sampler(mbs, t), dtype=float))

    def drain(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(t (n,), values (n, channels))`` sampled since the last drain and clear."""
        t = np.array(self._t, dtype=float)
        v = np.array(self._v, dtype=float).reshape(len(self._t), len(self.channel_names))
        self._t.clear()
        self._v.clear()
        return t, v


@dataclass
class StateGroup(Topic):
    """A topic computed from the buffered system state by ``evaluate`` (:data:`StateSampler`)."""

    evaluate: StateSampler


class SensorSet:
    """Groups of sensors sampled together every ``sample_period`` seconds of simulated time.

    Parameters
    ----------
    sample_period : float or None
        Sampling period [s]; None samples every step.
    """

    def __init__(self, sample_period: float | None = None):
        if sample_period is not None and not sample_period > 0:
            raise ValueError(f"sample_period must be > 0 s or None, got {sample_period}")
        self.sample_period = sample_period
        self.groups: dict[str, SensorGroup | StateGroup] = {}
        self._next = -np.inf
        self._state: tuple[list, list, list] = ([], [], [])  # t, q, v at the sample times

    def _put(self, group: SensorGroup | StateGroup):
        if group.topic in self.groups:
            raise ValueError(f"sensor topic {group.topic!r} exists already")
        if len(group.channel_names) != len(group.units):
            raise ValueError("channel_names and units must have the same length")
        self.groups[group.topic] = group
        return group

    def add(
        self, topic: str, channel_names: Sequence[str], units: Sequence[str], sampler: Sampler, description: str = ""
    ) -> SensorGroup:
        """A live group: ``sampler(mbs, t)`` at every sample time."""
        return self._put(SensorGroup(topic, tuple(channel_names), tuple(units), description, sampler))

    def add_state(
        self,
        topic: str,
        channel_names: Sequence[str],
        units: Sequence[str],
        evaluate: StateSampler,
        description: str = "",
    ) -> StateGroup:
        """A group computed from the system state: ``evaluate(t, q, v)`` over the samples of a drain."""
        return self._put(StateGroup(topic, tuple(channel_names), tuple(units), description, evaluate))

    @property
    def buffered(self) -> int:
        """Samples held for the next drain (live groups and the state buffer)."""
        return max([len(self._state[0])] + [len(g._t) for g in self.groups.values() if isinstance(g, SensorGroup)])

    @property
    def clock(self) -> float:
        """Time of the next sample [s] (-inf: the next call of :meth:`maybe_sample` samples). A run continued from
        a saved state sets it back to the saved value, so that it samples at the same times.

        Examples
        --------
        >>> s = SensorSet(sample_period=1e-3)
        >>> s.clock
        -inf
        >>> s.clock = 0.25
        >>> s.clock
        0.25
        """
        return self._next

    @clock.setter
    def clock(self, t: float) -> None:
        self._next = float(t)

    def reset_clock(self) -> None:
        """Forget the last sample time (after a settling phase that was not recorded)."""
        self._next = -np.inf
        for g in self.groups.values():
            if isinstance(g, SensorGroup):
                g.drain()
        for buf in self._state:
            buf.clear()

    def maybe_sample(self, mbs: exu.MainSystem, t: float, h: float, velocities: np.ndarray | None = None) -> None:
        """Sample all groups if ``t`` reached the next sample time (tolerance h/2 for round-off); ``velocities``:
        the system's ODE2 velocities at ``t`` if the caller holds them already. With a
        ``sample_period`` the samples lie on the multiples of it (the step nearest each), also after
        :meth:`reset_clock`: two runs of one time grid sample at the same times wherever they start recording
        (the segments of a run-up, :mod:`mbs_gearbox.simulate.segments`)."""
        if t < self._next - 0.5 * h:
            return
        p = self.sample_period
        if p is not None and self._next == -np.inf:
            self._next = p * math.ceil((t - 0.5 * h) / p - 1e-9)
            if t < self._next - 0.5 * h:
                return
        state = False
        for g in self.groups.values():
            if isinstance(g, SensorGroup):
                g.sample(mbs, t)
            else:
                state = True
        if state:
            sd = mbs.systemData
            self._state[0].append(t)
            self._state[1].append(np.asarray(sd.GetODE2Coordinates()))
            self._state[2].append(np.asarray(sd.GetODE2Coordinates_t() if velocities is None else velocities))
        self._next = p * (math.floor((t + 0.5 * h) / p) + 1) if p is not None else t + h

    def register(self, sink: Sink) -> None:
        for g in self.groups.values():
            sink.add_group(g.topic, g.channel_names, g.units, g.description)

    def drain_to(self, sink: Sink) -> int:
        """Push buffered samples of all groups to ``sink``; returns the number of samples moved."""
        n = 0
        ts, qs, vs = self._state
        t_state = np.array(ts, dtype=float)
        if len(t_state):
            q, v = np.vstack(qs), np.vstack(vs)
            for buf in self._state:
                buf.clear()
        for g in self.groups.values():
            if isinstance(g, SensorGroup):
                t, values = g.drain()
            elif len(t_state):
                t = t_state
                values = np.asarray(g.evaluate(t, q, v), dtype=float).reshape(len(t), len(g.channel_names))
            else:
                continue
            if len(t):
                sink.append(g.topic, t, values)
                n += len(t)
        return n


def _exudyn_sampler(mbs: exu.MainSystem, items: Sequence[int]) -> Sampler:
    def sample(mbs_, t):
        return np.concatenate([np.ravel(mbs_.GetSensorValues(s)) for s in items])

    return sample


def _quiet(**kw) -> dict:
    return dict(writeToFile=False, storeInternal=False, **kw)


def add_bearing_sensor(
    sensors: SensorSet, mbs: exu.MainSystem, bearing: BearingElement, topic: str | None = None
) -> SensorGroup:
    """Bearing load on the housing in the bearing frame J0: Fx, Fy, Fz [N], Mx, My, Mz [N m]."""
    s = [
        mbs.AddSensor(ei.SensorObject(objectNumber=bearing.object_number, outputVariableType=v, **_quiet()))
        for v in (OVT.ForceLocal, OVT.TorqueLocal)
    ]
    return sensors.add(
        topic or f"bearing/{bearing.name}",
        ["Fx", "Fy", "Fz", "Mx", "My", "Mz"],
        ["N"] * 3 + ["N m"] * 3,
        _exudyn_sampler(mbs, s),
        f"load of bearing {bearing.name} on the housing, bearing frame",
    )


def add_mesh_sensor(sensors: SensorSet, mesh: MeshElement, topic: str | None = None) -> SensorGroup:
    """Mesh DTE (deflection along the line of action) [m] and normal force [N]."""
    return sensors.add(
        topic or f"mesh/{mesh.name}",
        ["dte", "normal_force"],
        ["m", "N"],
        lambda mbs, t: mesh.state(mbs, t).copy(),
        f"gear mesh {mesh.name}: deflection along the line of action and normal force",
    )


def add_shaft_sensor(
    sensors: SensorSet, mbs: exu.MainSystem, shafts: dict[str, RigidBody], topic: str = "shafts"
) -> SensorGroup:
    """Tacho: spin angle [rad] (unwrapped spin coordinate) and speed [rad/s] of each shaft."""
    names, units, items = [], [], []
    for key, b in shafts.items():
        items.append(mbs.AddSensor(ei.SensorNode(nodeNumber=b.node, outputVariableType=OVT.Coordinates, **_quiet())))
        items.append(mbs.AddSensor(ei.SensorNode(nodeNumber=b.node, outputVariableType=OVT.Coordinates_t, **_quiet())))
        names += [f"{key}.angle", f"{key}.speed"]
        units += ["rad", "rad/s"]

    def sample(mbs_, t):
        return np.array([mbs_.GetSensorValues(s)[5] for s in items])

    return sensors.add(topic, names, units, sample, "spin angle and speed of the shafts")


def add_drive_sensor(sensors: SensorSet, drive: Drive, topic: str = "drive") -> SensorGroup:
    """Torque the drive puts into its shaft [N m] (reaction torque of the speed constraint/controller)."""
    return sensors.add(
        topic, ["torque"], ["N m"], lambda mbs, t: [drive.torque(mbs, t)], f"input drive torque ({drive.mode})"
    )


def add_point_sensor(
    sensors: SensorSet,
    mbs: exu.MainSystem,
    body_number: int,
    local_position: Sequence[float],
    topic: str,
    quantities: Sequence[str] = ("Displacement", "Velocity", "Acceleration"),
) -> SensorGroup:
    """Global displacement/velocity/acceleration [m, m/s, m/s²] of a body point (``SensorBody``)."""
    unit = {"Displacement": "m", "Velocity": "m/s", "Acceleration": "m/s^2"}
    for q in quantities:
        if q not in unit:
            raise ValueError(f"quantities must be from {tuple(unit)}, got {q!r}")
    s = [
        mbs.AddSensor(
            ei.SensorBody(
                bodyNumber=body_number,
                localPosition=list(map(float, local_position)),
                outputVariableType=getattr(OVT, q),
                **_quiet(),
            )
        )
        for q in quantities
    ]
    names = [f"{q.lower()}.{c}" for q in quantities for c in "xyz"]
    return sensors.add(
        topic,
        names,
        [unit[q] for q in quantities for _ in "xyz"],
        _exudyn_sampler(mbs, s),
        f"point {tuple(local_position)} of body {body_number}, global axes",
    )


def add_modal_sensor(
    sensors: SensorSet, mbs: exu.MainSystem, generic_node: int, n_modes: int, topic: str, velocities: bool = True
) -> SensorGroup:
    """Modal coordinates (or their rates) of an FFRF body's ``NodeGenericODE2`` (``SensorNode``).

    Nodal velocities follow afterwards as mode matrix × q_t (cheaper than one sensor per node).
    """
    v = OVT.Coordinates_t if velocities else OVT.Coordinates
    s = mbs.AddSensor(ei.SensorNode(nodeNumber=generic_node, outputVariableType=v, **_quiet()))
    unit = "1/s" if velocities else "1"
    return sensors.add(
        topic,
        [f"q{i}" for i in range(n_modes)],
        [unit] * n_modes,
        _exudyn_sampler(mbs, [s]),
        "modal coordinate " + ("rates" if velocities else "values"),
    )


def mesh_load_probe(mesh: MeshElement) -> Callable[[exu.MainSystem], float]:
    """|normal force| [N] of a mesh at the current state, for failure reports."""
    return lambda mbs: abs(float(mesh.state(mbs, mbs.systemData.GetTime())[1]))


def bearing_load_probe(bearing: BearingElement) -> Callable[[exu.MainSystem], float]:
    """|bearing force| [N] at the current state, for failure reports."""
    return lambda mbs: float(np.linalg.norm(mbs.GetObjectOutput(bearing.object_number, OVT.ForceLocal)))
