"""Modal checks of one flexible part of a model: full FE model vs its reduced body.

``mbs-gearbox modes MODEL --part housing|SHAFT`` meshes the part exactly as the simulation does,
reduces it by Hurty–Craig–Bampton (from the on-disk cache when it is there) and compares the
natural frequencies of the full FE model and of the reduced body side by side, with the relative
error and the MAC matrix: mounted (mount interfaces clamped) for the housing, free–free for a shaft.
Each full FE mode is paired with the reduced mode of the largest MAC (an assignment, so that a pair of
close modes that swap order between the two models is still compared mode with mode). A convergence table
shows how the first frequencies move with the element size and the number of fixed-interface modes.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from .flex import build, checks, mesh
from .flex.geometry import ShaftGeometry
from .flex.reduced_body import ReducedBody
from .model import GearboxModel
from .parts.frame import model_frame
from .parts.housing import housing_source
from .parts.shaft import shaft_geometry


def pair_by_mac(mac: np.ndarray) -> np.ndarray:
    """For each row (full FE mode) the column (reduced mode) it is paired with: the one-to-one assignment of
    the largest total MAC (Hungarian method), ``-1`` for a row left without a partner.

    Examples
    --------
    A pair of modes swapped in order: the diagonal reads 0.03, the pairing 0.99 each.

    >>> mac = np.array([[0.03, 0.99, 0.0], [0.99, 0.03, 0.0], [0.0, 0.0, 0.97]])
    >>> pair_by_mac(mac).tolist()
    [1, 0, 2]
    """
    mac = np.asarray(mac, float)
    rows, cols = linear_sum_assignment(-mac)
    out = np.full(mac.shape[0], -1)
    out[rows] = cols
    return out


@dataclass
class PartModes:
    """Result of :func:`part_modes_report`; ``pairs[i]`` is the reduced mode paired with full mode ``i``
    (:func:`pair_by_mac`)."""

    part: str
    condition: str
    full_hz: np.ndarray
    reduced_hz: np.ndarray
    mac: np.ndarray
    n_modes: int
    n_nodes: int
    timings_s: dict[str, float]
    cutoff_hz: float
    convergence: list[dict] = field(default_factory=list)
    files: list[str] = field(default_factory=list)

    @property
    def pairs(self) -> np.ndarray:
        return pair_by_mac(self.mac)

    @property
    def paired_hz(self) -> np.ndarray:
        """Frequency of the reduced mode paired with each full mode (NaN without a partner)."""
        p = self.pairs
        return np.where(p >= 0, self.reduced_hz[np.maximum(p, 0)], np.nan)

    @property
    def paired_mac(self) -> np.ndarray:
        """MAC of each full mode with its paired reduced mode (0 without a partner)."""
        p = self.pairs
        return np.where(p >= 0, self.mac[np.arange(len(p)), np.maximum(p, 0)], 0.0)

    @property
    def relative_error(self) -> np.ndarray:
        """Of each full mode's paired reduced frequency."""
        return (self.paired_hz - self.full_hz) / self.full_hz

    def as_dict(self) -> dict:
        return {
            "part": self.part,
            "condition": self.condition,
            "reduced_coordinates": self.n_modes,
            "fe_nodes": self.n_nodes,
            "highest_fixed_interface_mode_Hz": self.cutoff_hz,
            "full_Hz": self.full_hz.tolist(),
            "reduced_Hz": self.reduced_hz.tolist(),
            "relative_error": self.relative_error.tolist(),
            "paired_reduced_mode": (self.pairs + 1).tolist(),
            "paired_reduced_Hz": self.paired_hz.tolist(),
            "paired_mac": self.paired_mac.tolist(),
            "mac_diagonal": np.diag(self.mac).tolist(),
            "mac": self.mac.tolist(),
            "timings_s": self.timings_s,
            "convergence": self.convergence,
            "files": self.files,
        }

    def describe(self) -> str:
        lines = [
            f"{self.part}: {self.condition} natural frequencies, full FE ({self.n_nodes} nodes) vs reduced "
            f"body ({self.n_modes} coordinates; highest fixed-interface mode {self.cutoff_hz:.0f} Hz)",
            "modes paired by MAC (the reduced mode of the largest MAC, one to one)",
            "mode   full [Hz]  paired reduced mode [Hz]  error [%]   MAC",
        ]
        for i, (a, j, r, e, c) in enumerate(
            zip(self.full_hz, self.pairs, self.paired_hz, 100 * self.relative_error, self.paired_mac)
        ):
            lines.append(f"{i + 1:4d} {a:11.2f} {j + 1:>8d} {r:16.2f} {e:10.4f} {c:6.4f}")
        n = min(len(self.mac), 12)
        lines += ["", f"MAC matrix (first {n} modes; rows full FE, columns reduced)"]
        lines += ["     " + "".join(f"{j + 1:6d}" for j in range(n))]
        for i in range(n):
            lines.append(f"{i + 1:4d} " + "".join(f"{self.mac[i, j]:6.2f}" for j in range(n)))
        if self.convergence:
            lines += [
                "",
                "convergence of the full FE frequencies with element size and of the reduced body with "
                "the number of modes [Hz]",
            ]
            for c in self.convergence:
                f = ", ".join(f"{x:.1f}" for x in c["frequencies_Hz"][:10])
                lines.append(f"  {c['label']:<36} {f}")
        lines += ["", "timings: " + ", ".join(f"{k} {v:.1f} s" for k, v in self.timings_s.items())]
        lines += [f"wrote {f}" for f in self.files]
        return "\n".join(lines)


def part_modes_report(
    model: GearboxModel, part: str, output_dir: Path | None = None, n_compare: int = 20, convergence: bool = False
) -> PartModes:
    """Full FE vs reduced natural frequencies and MAC of the housing (any flexible kind) or a shaft of ``model``.

    Parameters
    ----------
    model : GearboxModel
    part : str
        ``"housing"`` or the name of a shaft.
    output_dir : Path, optional
        Where to write the mode-shape PNG (drawn on the radiating surface: the outer skin).
    n_compare : int
        Number of modes compared.
    convergence : bool
        Also mesh at 1.5x and 0.75x the element size and reduce with half and double the modes (an imported
        FE housing keeps its mesh: only the number of modes varies).
    """
    timings: dict[str, float] = {}
    names = [s.name for s in model.shafts]
    if part != "housing" and part not in names:
        raise ValueError(f"--part {part!r}: no such part; choose 'housing' or a shaft: {', '.join(names)}")
    if part == "housing":
        h = model.housing
        if not h.flexible:
            raise ValueError(f"housing.kind is {h.kind!r}: a rigid housing has no modes to check")
        src = housing_source(model, model_frame(model))
        n_modes = None if h.cutoff_frequency > 0 else h.modes
        f_cut = h.cutoff_frequency or None
        fixed = [i.name for i in src.interfaces if i.name.startswith("mount_")]
        condition = "mounted (mount interfaces clamped)"
    else:
        src = ShaftSource(shaft_geometry(model, part))
        n_modes, f_cut, fixed = model.shaft(part).modes, None, []
        condition = "free-free"
    result, body, cmp = _part_modes(src, part, condition, n_modes, f_cut, fixed, n_compare, convergence, timings)
    if output_dir is not None:
        from .report.mode_shapes import plot_mode_shapes

        output_dir.mkdir(parents=True, exist_ok=True)
        png = plot_mode_shapes(
            body,
            output_dir / f"{part}_mode_shapes.png",
            n_modes=6,
            title=f"{model.meta.name}: {part} reduced-body modes",
            shapes=cmp.reduced_shapes,
            frequencies=cmp.reduced_hz,
            condition=result.condition,
        )
        result.files.append(str(png))
        (output_dir / f"{part}_modes.json").write_text(json.dumps(result.as_dict(), indent=2))
        result.files.append(str(output_dir / f"{part}_modes.json"))
    return result


@dataclass(frozen=True)
class ShaftSource:
    """A flexible shaft as :func:`_part_modes` sees a part (the interface of
    :class:`~mbs_gearbox.parts.housing.HousingSource`)."""

    geometry: ShaftGeometry
    remeshable = True

    @property
    def interfaces(self) -> list:
        return build.shaft_interfaces(self.geometry)

    @property
    def element_size(self) -> float:
        return self.geometry.element_size

    def load(self) -> mesh.FEModel:
        return mesh.mesh_shaft(self.geometry)

    def reduce(
        self, n_modes: int | None, f_cutoff: float | None, model: mesh.FEModel | None = None
    ) -> tuple[ReducedBody, bool]:
        return build.reduce_shaft(self.geometry, n_modes=n_modes, f_cutoff=f_cutoff, model=model)

    def resized(self, factor: float) -> "ShaftSource":
        return replace(self, geometry=replace(self.geometry, max_element_size=self.geometry.element_size * factor))


def _part_modes(
    src, part: str, condition: str, n_modes, f_cut, fixed: list[str], n_compare: int, convergence: bool, timings
) -> tuple[PartModes, ReducedBody, checks.FrequencyComparison]:
    """Mesh or read (as the simulation does), reduce and compare a part: a HousingSource or a ShaftSource."""
    t0 = time.perf_counter()
    fe = src.load()
    timings["mesh" if src.remeshable else "import"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    body, hit = src.reduce(n_modes, f_cut, fe)
    timings["reduce (cache hit)" if hit else "reduce"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    n_compare = min(n_compare, _comparable(body, fixed))
    cmp = checks.compare_frequencies(fe, body, src.interfaces, fixed=fixed, n_compare=n_compare)
    timings["compare"] = time.perf_counter() - t0
    result = PartModes(
        part,
        condition,
        cmp.full_hz,
        cmp.reduced_hz,
        cmp.mac,
        body.n_modes,
        fe.fem.NumberOfNodes(),
        timings,
        float(np.max(body.fixed_interface_hz)) if len(body.fixed_interface_hz) else 0.0,
    )
    if convergence:
        result.convergence = _convergence(src, fe, n_modes, f_cut, fixed, n_modes or len(body.fixed_interface_hz))
    return result, body, cmp


def _comparable(body: ReducedBody, fixed: list[str]) -> int:
    """Elastic modes of the reduced body with ``fixed`` clamped (none: free-free, six rigid modes)."""
    return body.n_modes - (6 * len(fixed) if fixed else 6)


def _convergence(src, fe, n_modes, f_cut, fixed: list[str], base: int) -> list[dict]:
    """Full FE frequencies at 1.5, 1 and 0.75 x the element size (not for a file's mesh), and the reduced
    body's with half, the same and double the ``base`` fixed-interface modes."""
    rows = []
    if src.remeshable:
        for factor in (1.5, 1.0, 0.75):
            s = src.resized(factor)
            fe_s = s.load()
            body, _ = s.reduce(n_modes, f_cut, fe_s)
            c = checks.compare_frequencies(
                fe_s, body, s.interfaces, fixed=fixed, n_compare=min(20, _comparable(body, fixed))
            )
            rows.append(
                {
                    "label": f"full FE, element {s.element_size * 1e3:.1f} mm ({fe_s.fem.NumberOfNodes()} nodes)",
                    "frequencies_Hz": c.full_hz.tolist(),
                }
            )
    for m in sorted({max(2, base // 2), base, 2 * base}):
        body, _ = src.reduce(m, None, fe)
        c = checks.compare_frequencies(
            fe, body, src.interfaces, fixed=fixed, n_compare=min(20, _comparable(body, fixed))
        )
        rows.append({"label": f"reduced, {m} fixed-interface modes", "frequencies_Hz": c.reduced_hz.tolist()})
    return rows
