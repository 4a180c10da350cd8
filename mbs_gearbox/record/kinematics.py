"""The gearbox kinematics a run records for order analysis: metadata record ``gearbox`` (key ``json``).

Layout in ``docs/recording.md``: the input shaft, every shaft's speed ratio to it, every mesh's shafts,
tooth numbers and mesh order, every bearing's shaft and defect orders per revolution of that shaft.

Examples
--------
>>> kin = Kinematics.from_dict({
...     "input_shaft": "in",
...     "shafts": {"in": {"ratio": 1.0}, "out": {"ratio": 0.5}},
...     "meshes": {"m": {"driving_shaft": "in", "driven_shaft": "out", "z_driving": 20, "z_driven": 40,
...                      "order": 20.0}},
...     "bearings": {"B1": {"shaft": "out", "orders": {"BPFO": 3.0, "FTF": 0.4}}},
... })
>>> kin.meshes["m"].z_driven, kin.bearing_orders()
(40, {'B1 BPFO': 1.5, 'B1 FTF': 0.2})
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MeshInfo:
    """One gear pair: shafts, tooth numbers, mesh order (per input revolution) and, for a sliced mesh, the
    centres and widths of its slices across the face [m] (in the order of its ``slice_load`` channels)."""

    name: str
    driving_shaft: str
    driven_shaft: str
    z_driving: int
    z_driven: int
    order: float
    slice_centres: tuple[float, ...] = ()
    slice_widths: tuple[float, ...] = ()


@dataclass(frozen=True)
class BearingInfo:
    """One bearing: its shaft and defect orders per revolution of that shaft."""

    name: str
    shaft: str
    orders: dict[str, float]


@dataclass(frozen=True)
class Kinematics:
    """Gearbox kinematics of metadata record ``gearbox`` (key ``json``).

    Attributes
    ----------
    input_shaft : str
    shaft_ratios : dict of str to float
        Shaft speed / input speed.
    meshes : dict of str to MeshInfo
    bearings : dict of str to BearingInfo
    natural_frequencies_hz : tuple of float
        From key ``natural_frequencies_hz`` of record ``gearbox`` (empty if absent).
    """

    input_shaft: str
    shaft_ratios: dict[str, float]
    meshes: dict[str, MeshInfo]
    bearings: dict[str, BearingInfo]
    natural_frequencies_hz: tuple[float, ...] = ()

    @classmethod
    def from_dict(cls, d: dict, natural_frequencies_hz=()) -> "Kinematics":
        """Build from the parsed ``gearbox`` JSON."""
        try:
            meshes = {
                p: MeshInfo(
                    p,
                    m["driving_shaft"],
                    m["driven_shaft"],
                    int(m["z_driving"]),
                    int(m["z_driven"]),
                    float(m["order"]),
                    tuple(float(z) for z in m.get("slice_centres_m", ())),
                    tuple(float(b) for b in m.get("slice_widths_m", ())),
                )
                for p, m in d.get("meshes", {}).items()
            }
            bearings = {
                b: BearingInfo(b, v["shaft"], {k: float(o) for k, o in v.get("orders", {}).items()})
                for b, v in d.get("bearings", {}).items()
            }
            ratios = {s: float(v["ratio"]) for s, v in d.get("shafts", {}).items()}
            return cls(str(d["input_shaft"]), ratios, meshes, bearings, tuple(float(f) for f in natural_frequencies_hz))
        except (KeyError, TypeError) as exc:
            raise ValueError(
                f"gearbox metadata lacks or mistypes {exc}; expected the layout of docs/recording.md"
            ) from exc

    def bearing_orders(self) -> dict[str, float]:
        """Bearing defect orders converted to orders of the input shaft, e.g. ``"B1 BPFO"``."""
        out = {}
        for b in self.bearings.values():
            ratio = self.shaft_ratios.get(b.shaft, 1.0)
            for k, o in b.orders.items():
                if o > 0:
                    out[f"{b.name} {k}"] = o * ratio
        return out

    def mesh_orders(self, shaft: str) -> list[float]:
        """Distinct mesh orders per revolution of ``shaft``, sorted; empty if its ratio is unknown.

        >>> Kinematics("in", {"in": 1.0, "out": 0.5}, {"m": MeshInfo("m", "in", "out", 20, 40, 20.0)}, {}).mesh_orders(
        ...     "out")
        [40.0]
        """
        ratio = self.shaft_ratios.get(shaft)
        if ratio is None:
            return []
        return sorted({m.order / ratio for m in self.meshes.values()})
