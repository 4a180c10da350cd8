"""The coupled natural frequencies a result records (metadata record ``modes``, key ``json``).

A run, a run-up or a harmonic sweep records the coupled modes of the linearised gearbox at its speed, or at
speeds over its range, with their mode types and whirl, so that a report can draw them in its Campbell
diagram. Layout in ``docs/recording.md``; written by :func:`mbs_gearbox.frequency.modes.modes_record`.

Examples
--------
>>> m = RecordedModes((1000.0, 2000.0), 4000.0, ((500.0, 900.0), (510.0,)), (("axial", "lateral"), ("axial",)),
...                   (("", "forward"), ("",)), ((0.02, 0.03), (0.02,)))
>>> RecordedModes.from_record(m.to_record()).frequency_matrix().tolist()
[[500.0, 510.0], [900.0, nan]]
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from . import topics as T


@dataclass(frozen=True)
class RecordedModes:
    """Coupled modes at one or several input speeds, sorted by frequency at each.

    Attributes
    ----------
    speeds_rpm : tuple of float
    fmax_hz : float
        The solver's resolved maximum frequency: the modes listed are those at or below it.
    frequency_hz, types, whirl, damping_ratio : tuple of tuples
        Per speed, per mode: natural frequency [Hz], mode type, whirl (``"forward"``, ``"backward"`` or
        ``""``) and damping ratio [-].
    note : str
        Why no modes were recorded (empty when they were).
    """

    speeds_rpm: tuple[float, ...]
    fmax_hz: float
    frequency_hz: tuple[tuple[float, ...], ...]
    types: tuple[tuple[str, ...], ...]
    whirl: tuple[tuple[str, ...], ...]
    damping_ratio: tuple[tuple[float, ...], ...]
    note: str = ""

    def to_record(self) -> dict[str, str]:
        """The metadata record (MCAP metadata values are strings)."""
        d = {
            "speeds_rpm": list(self.speeds_rpm),
            "fmax_hz": self.fmax_hz,
            "modes": [
                {"frequency_hz": list(f), "type": list(t), "whirl": list(w), "damping_ratio": list(z)}
                for f, t, w, z in zip(self.frequency_hz, self.types, self.whirl, self.damping_ratio)
            ],
            "note": self.note,
        }
        return {T.MODES_KEY: json.dumps(d)}

    @classmethod
    def from_record(cls, record: dict[str, object]) -> "RecordedModes":
        """Parse the record (its ``json`` value as a string or already parsed)."""
        raw = record.get(T.MODES_KEY)
        d = json.loads(raw) if isinstance(raw, str) else raw
        try:
            modes = d["modes"]
            return cls(
                tuple(float(s) for s in d["speeds_rpm"]),
                float(d["fmax_hz"]),
                tuple(tuple(float(f) for f in m["frequency_hz"]) for m in modes),
                tuple(tuple(str(x) for x in m["type"]) for m in modes),
                tuple(tuple(str(x) for x in m["whirl"]) for m in modes),
                tuple(tuple(float(x) for x in m["damping_ratio"]) for m in modes),
                str(d.get("note", "")),
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(
                f"metadata record '{T.MODES_RECORD}' lacks or mistypes {exc}; expected the layout of docs/recording.md"
            ) from exc

    def frequency_matrix(self) -> np.ndarray:
        """Frequencies (n_modes, n_speeds) [Hz], the i-th lowest at each speed; NaN where a speed has fewer."""
        n = max((len(f) for f in self.frequency_hz), default=0)
        out = np.full((n, len(self.speeds_rpm)), np.nan)
        for j, f in enumerate(self.frequency_hz):
            out[: len(f), j] = f
        return out
