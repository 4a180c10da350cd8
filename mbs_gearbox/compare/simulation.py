"""The simulation side of a comparison: the mapped signals of a recorded run on a uniform time grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..measured.channels import ChannelMap, MapEntry
from ..record import Run
from ..record import topics as T

_DIRECTION_CHANNEL = {"Fx": "Fx", "Fy": "Fy", "Fz": "Fz", "x": "vx", "y": "vy", "z": "vz"}


@dataclass(frozen=True)
class SimulatedSignals:
    """Signals of a simulated run named by a channel map, on a uniform time grid.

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
    source : str
        The recording read (for messages).
    """

    time: np.ndarray
    sample_rate: float
    signals: dict[str, np.ndarray]
    quantities: dict[str, str]
    angle: np.ndarray
    shaft: str
    source: str = ""

    @property
    def speed(self) -> np.ndarray:
        """Shaft speed [rad/s]."""
        return np.gradient(self.angle, self.time)


def _check_items(run: Run, cmap: ChannelMap) -> None:
    bearings = run.items(T.BEARING_FORCE)
    points = run.items(T.HOUSING_POINT_VELOCITY)
    shafts = run.items(T.SHAFT_SPEED)
    for e in cmap.entries:
        have = bearings if e.kind == "bearing" else points
        if e.item not in have:
            raise ValueError(
                f"{cmap.source}: channel {e.channel!r} is mapped to {e.kind} "
                f"{e.item!r}, which the simulation {run.path} does not have; "
                f"{e.kind}s in the simulation: {', '.join(have) or 'none'}"
            )
    if cmap.tacho.shaft not in shafts:
        raise ValueError(
            f"{cmap.source}: tacho shaft {cmap.tacho.shaft!r} is not in the "
            f"simulation {run.path}; shafts: {', '.join(shafts) or 'none'}"
        )


def _topic(e: MapEntry) -> str:
    return T.bearing_force(e.item) if e.kind == "bearing" else T.housing_point_velocity(e.item)


def simulated_signals(run: Run, cmap: ChannelMap) -> SimulatedSignals:
    """The signals named by a channel map, read from a recorded run (only their topics and the tacho).

    Non-uniform sample times are interpolated (cubic) onto a uniform grid of the mean
    step. Raises ``ValueError`` naming the channel and listing what the run has when a
    mapped bearing, point or the tacho shaft does not exist.
    """
    _check_items(run, cmap)
    shaft_topic = T.shaft_speed(cmap.tacho.shaft)
    groups = run.read(sorted({_topic(e) for e in cmap.entries} | {shaft_topic}))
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
    angle = on_grid(t, sh.channel("angle"))
    return SimulatedSignals(grid, 1.0 / step, signals, quantities, angle, cmap.tacho.shaft, str(run.path))
