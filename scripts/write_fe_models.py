"""Write a known housing mesh as an Abaqus model, an ANSYS model and a STEP file (reference inputs).

The housing is a closed steel box 0.30 x 0.22 x 0.20 m with 8 mm walls, two bores of 55 mm and four
feet (the box of ``tests/test_flex_hcb_mixed.py``), meshed by the project (Netgen). The same mesh is
written in both FE formats, the ANSYS matrices in a shuffled equation order with the DOF mapping file
that undoes it, as a solver writes them; the STEP file is the box's OCC solid in mm.

Run: python3 scripts/write_fe_models.py --output DIR [--element-size 0.04] [--order 1]
     [--length-unit 0.001] [--seed 1]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from mbs_gearbox.flex.abaqus import write_abaqus
from mbs_gearbox.flex.ansys import write_ansys
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, Mount
from mbs_gearbox.flex.mesh import housing_shape, mesh_housing
from mbs_gearbox.flex.step import write_step


def reference_housing(element_size: float = 0.04, order: int = 1) -> HousingGeometry:
    """The reference box: bores 'a', 'b' on the -y wall, feet 'f0'..'f3' under the bottom."""
    lx, ly, lz, t = 0.30, 0.22, 0.20, 0.008
    bores = [
        Bore(lab, (x, -(ly / 2 - t / 2), 0.03), (0, -1.0, 0), 0.055, 0.085, 0.03)
        for x, lab in ((-0.0475, "a"), (0.0475, "b"))
    ]
    feet = [
        Mount(f"f{i}", (sx * 0.12, sy * 0.08, -lz / 2 - 0.01), "foot", 0.04)
        for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
    ]
    return HousingGeometry(
        (lx, ly, lz),
        t,
        Material(2.1e11, 0.3, 7850.0),
        tuple(bores),
        tuple(feet),
        max_element_size=element_size,
        mesh_order=order,
    )


def write_models(
    directory: Path, element_size: float = 0.04, order: int = 1, length_unit: float = 1e-3, seed: int = 1
) -> dict[str, dict[str, str]]:
    """Write ``abaqus/``, ``ansys/`` and ``housing.step`` into ``directory``; returns the paths by format."""
    geom = reference_housing(element_size, order)
    fe = mesh_housing(geom)
    sets = {k.upper(): v for k, v in fe.node_sets.items()}  # BORE_A, MOUNT_F0, ...
    order_eq = np.random.default_rng(seed).permutation(fe.n_nodes)
    files = {
        "abaqus": write_abaqus(fe, directory / "abaqus", length_unit=length_unit, node_sets=sets),
        "ansys": write_ansys(fe, directory / "ansys", length_unit=length_unit, node_sets=sets, equation_order=order_eq),
        "step": {"file": write_step(housing_shape(geom), directory / "housing.step")},
    }
    out = {k: {key: str(p) for key, p in v.items()} for k, v in files.items()}
    (directory / "files.json").write_text(json.dumps(out, indent=2))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", type=Path, required=True)
    ap.add_argument("--element-size", type=float, default=0.04)
    ap.add_argument("--order", type=int, default=1, choices=(1, 2))
    ap.add_argument("--length-unit", type=float, default=1e-3)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    out = write_models(a.output, a.element_size, a.order, a.length_unit, a.seed)
    for fmt, files in out.items():
        print(f"{fmt}: " + ", ".join(f"{k} = {v}" for k, v in files.items()))


if __name__ == "__main__":
    main()
