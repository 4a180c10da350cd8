"""The simulation side of a comparison: signals of a recorded run (``docs/recording.md``)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np
from mcap.reader import make_reader

from ..measured.channels import ChannelMap, MapEntry
from ..record import read_mcap, read_metadata

_DIRECTION_CHANNEL = {"Fx": "Fx", "Fy": "Fy", "Fz": "Fz", "x": "vx", "y": "vy", "z": "vz"}


def _topics(path: str) -> list[str]:
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    if summary is None:
        return sorted(read_mcap(path))
    return sorted(c.topic for c in summary.channels.values())


def _names(topics: list[str], prefix: str, suffix: str) -> list[str]:
    return sorted(t[len(prefix) : -len(suffix)] for t in topics if t.startswith(prefix) and t.endswith(suffix))


@dataclass(frozen=True)
class SimulationRun:
    """Signals of a simulated run needed for a comparison, on a uniform time grid.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Uniform sample times [s].
    sample_rate : float
        [Hz].
    signals : dict of str to ndarray
        By map label (``"bearing B1 Fx"``, ``"point P1 z"``): bearing force [N] (force the
        shaft exerts on the outer ring, gearbox axes) or housing point velocity [m/s].
    quantities : dict of str to str
        "force" or "velocity".
    angle : ndarray, shape (n,)
        Angle of the compared shaft [rad].
    shaft : str
    operating_point : dict
        The run's ``operating_point`` metadata (``kind`` "operating_point" or "runup").
    gearbox : dict
        The ``gearbox`` metadata record (kinematics), empty if absent.
    source : str
    """

    time: np.ndarray
    sample_rate: float
    signals: dict[str, np.ndarray]
    quantities: dict[str, str]
    angle: np.ndarray
    shaft: str
    operating_point: dict
    gearbox: dict
    source: str

    @property
    def speed(self) -> np.ndarray:
        """Shaft speed [rad/s]."""
        return np.gradient(self.angle, self.time)

    def mesh_orders(self) -> list[float]:
        """Mesh orders of every gear pair, per revolution of :attr:`shaft`."""
        shafts = self.gearbox.get("shafts", {})
        ratio = shafts.get(self.shaft, {}).get("ratio")
        if ratio is None:
            return []
        return sorted({float(m["order"]) / float(ratio) for m in self.gearbox.get("meshes", {}).values()})


def _check_items(path: str, cmap: ChannelMap, topics: list[str]) -> None:
    bearings = _names(topics, "/bearing/", "/force")
    points = _names(topics, "/housing/point/", "/velocity")
    shafts = _names(topics, "/shaft/", "/speed")
    for e in cmap.entries:
        have = bearings if e.kind == "bearing" else points
        if e.item not in have:
            raise ValueError(
                f"{cmap.source}: channel {e.channel!r} is mapped to {e.kind} "
                f"{e.item!r}, which the simulation {path} does not have; "
                f"{e.kind}s in the simulation: {', '.join(have) or 'none'}"
            )
    if cmap.tacho.shaft not in shafts:
        raise ValueError(
            f"{cmap.source}: tacho shaft {cmap.tacho.shaft!r} is not in the "
            f"simulation {path}; shafts: {', '.join(shafts) or 'none'}"
        )


def _topic(e: MapEntry) -> str:
    return f"/bearing/{e.item}/force" if e.kind == "bearing" else f"/housing/point/{e.item}/velocity"


def read_simulation(path: str | os.PathLike, cmap: ChannelMap) -> SimulationRun:
    """Read the signals named by a channel map from a simulation MCAP.

    Non-uniform sample times are interpolated (cubic) onto a uniform grid of the mean
    step. Raises ``ValueError`` naming the channel and listing what the run has when a
    mapped bearing, point or the tacho shaft does not exist.
    """
    path = str(path)
    topics = _topics(path)
    _check_items(path, cmap, topics)
    shaft_topic = f"/shaft/{cmap.tacho.shaft}/speed"
    wanted = sorted({_topic(e) for e in cmap.entries} | {shaft_topic})
    groups = read_mcap(path, topics=wanted)
    meta = read_metadata(path)
    sh = groups[shaft_topic]
    t = sh.time
    step = (t[-1] - t[0]) / (t.size - 1)
    uniform = np.max(np.abs(np.diff(t) - step)) <= 1e-6 * step
    grid = t if uniform else t[0] + step * np.arange(t.size)

    def on_grid(tt: np.ndarray, x: np.ndarray) -> np.ndarray:
        if tt.shape == grid.shape and np.array_equal(tt, grid):
            return x
        from scipy.interpolate import CubicSpline

        return CubicSpline(tt, x)(np.clip(grid, tt[0], tt[-1]))

    signals, quantities = {}, {}
    for e in cmap.entries:
        g = groups[_topic(e)]
        signals[e.label] = on_grid(g.time, g.channel(_DIRECTION_CHANNEL[e.direction]))
        quantities[e.label] = "force" if e.kind == "bearing" else "velocity"
    run = meta.get("run", {})
    op = json.loads(run.get("operating_point", "{}"))
    gearbox = json.loads(meta.get("gearbox", {}).get("json", "{}"))
    return SimulationRun(
        grid, 1.0 / step, signals, quantities, on_grid(t, sh.channel("angle")), cmap.tacho.shaft, op, gearbox, path
    )
