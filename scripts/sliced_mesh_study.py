"""What the sliced mesh changes, side by side: one-point and sliced meshes, rigid and flexible housing.

For each model (default: the two-stage helical test gearbox and the tracked-vehicle transmission) and each of the
four variants, at the model's first operating point:

* the harmonic response at that speed (frequency domain): amplitude of every mesh's dynamic force and of every
  bearing force at the first mesh harmonic of each mesh, and the ERP of the housing (flexible housing);
* a time-domain run (steady start, ``--duration`` recorded): the same mesh-order amplitudes from the recorded
  signals (least-squares sine at the mesh frequency over the record), the dynamic misalignment and the face load
  factor K_Hbeta of the sliced meshes from the run summary.

Prints one table per model (markdown) and writes ``scripts/sliced_mesh_study.json``.

    python3 scripts/sliced_mesh_study.py [--models two_stage_helical tracked_vehicle_6th] [--duration 0.05]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _variant(model, slices: int):
    pairs = tuple(dataclasses.replace(p, slices=slices) for p in model.gear_pairs)
    return dataclasses.replace(model, gear_pairs=pairs)


def _line_amplitude(t: np.ndarray, x: np.ndarray, f: float) -> np.ndarray:
    """Peak amplitude of the sine at ``f`` [Hz] in each column of ``x`` (least squares with a mean)."""
    w = 2 * math.pi * f
    A = np.column_stack((np.cos(w * t), np.sin(w * t), np.ones_like(t)))
    c, *_ = np.linalg.lstsq(A, x, rcond=None)
    return np.hypot(c[0], c[1])


def _time_domain(model, rigid: bool, duration: float, out_dir: Path) -> dict:
    from mbs_gearbox.parts import derive
    from mbs_gearbox.record.run import Run
    from mbs_gearbox.simulate.operating_point import run_operating_point

    op = model.operating_points[0]
    path = out_dir / f"{model.meta.name}_{'rigid' if rigid else 'flex'}_{model.gear_pairs[0].slices}.mcap"
    r = run_operating_point(model, duration=duration, output=path, rigid_housing=rigid, progress=False)
    parts = derive(model)
    run = Run(r.output)
    res: dict = {"settled": r.summary["settle"]["settled"], "residual": r.summary["settle"]["residual"]}
    for p in parts.pairs:
        f = parts.mesh_frequency(p.name, op.speed_rpm)
        g = run.group(f"/mesh/{p.name}/dte")
        res[f"mesh {p.name} force @{p.name}.h1 [N]"] = float(_line_amplitude(g.time, g.values[:, 1:2], f)[0])
        for b in model.bearings:
            gb = run.group(f"/bearing/{b.name}/force")
            a = _line_amplitude(gb.time, gb.values[:, :3], f)
            res[f"bearing {b.name} |F| @{p.name}.h1 [N]"] = float(np.linalg.norm(a))
    for name, face in r.summary.get("face_load", {}).items():
        res[f"mesh {name} K_Hbeta"] = face.get("K_Hbeta")
        res[f"mesh {name} misalignment [um]"] = face.get("misalignment_mean_m", float("nan")) * 1e6
    return res


def _harmonic(model, rigid: bool) -> dict:
    from mbs_gearbox.frequency.harmonic import harmonic_sweep

    op = model.operating_points[0]
    h = harmonic_sweep(model, [op.speed_rpm], torque=op.torque, rigid_housing=rigid)
    res: dict = {}
    for p in model.gear_pairs:
        i = next(k for k, ln in enumerate(h.lines) if ln.split("+")[0] == f"{p.name}.h1" or f"{p.name}.h1" in ln)
        res[f"mesh {p.name} force @{p.name}.h1 [N]"] = float(h.mesh_force[p.name][i, 0])
        for b, F in h.bearing_force.items():
            res[f"bearing {b} |F| @{p.name}.h1 [N]"] = float(np.linalg.norm(F[i, 0]))
        if not rigid:
            res[f"ERP @{p.name}.h1 [dB re 1 pW]"] = float(10 * np.log10(max(h.erp[i, 0], 1e-30) / 1e-12))
    return res


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=["two_stage_helical", "tracked_vehicle_6th"])
    ap.add_argument("--duration", type=float, default=0.05, help="recorded seconds of each time-domain run")
    ap.add_argument("--no-time-domain", action="store_true")
    args = ap.parse_args(argv)
    from mbs_gearbox.model import load

    out: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.models:
            base = load(ROOT / "models" / f"{name}.toml")
            table: dict = {}
            for rigid in (True, False):
                for slices in (1, 0):
                    model = _variant(base, slices)
                    key = f"{'rigid' if rigid else 'flexible'} housing, {'one-point' if slices == 1 else 'sliced'}"
                    row = {f"harmonic: {k}": v for k, v in _harmonic(model, rigid).items()}
                    if not args.no_time_domain:
                        row.update(
                            {f"time: {k}": v for k, v in _time_domain(model, rigid, args.duration, Path(tmp)).items()}
                        )
                    table[key] = row
                    print(f"{name}: {key} done", flush=True)
            out[name] = table
            cols = list(table)
            print(f"\n### {name} (first operating point)\n")
            print("| quantity | " + " | ".join(cols) + " |")
            print("|---|" + "---|" * len(cols))
            for q in dict.fromkeys(k for row in table.values() for k in row):
                vals = [table[c].get(q) for c in cols]
                cells = [f"{v:.4g}" if isinstance(v, float) else str(v) for v in vals]
                print(f"| {q} | " + " | ".join(cells) + " |")
    (ROOT / "scripts" / "sliced_mesh_study.json").write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
