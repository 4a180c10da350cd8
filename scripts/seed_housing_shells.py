"""Seed housings as two-part shells: free-free mode density of the box and of the split shell (issue 23).

For the tracked-vehicle gearbox (``models/tracked_vehicle_6th.toml`` and its shell variant
``models/tracked_vehicle_shell.toml``) and the two-stage gearbox (``models/two_stage_helical.toml`` and
``models/two_stage_shell.toml``) the housing is reduced as the simulation reduces it (from the on-disk cache
when it is there) and its free-free modes (every interface free, the six rigid modes dropped) are counted
between 391 and 849 Hz, the band of modes 2 to 20 of paper 004 Table 1 (19 measured modes, 17 of the
computed ones). Writes ``results.md`` and ``results.json``.

Run: ``python scripts/seed_housing_shells.py [--output DIR]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import seeds_common as sc  # noqa: E402
from seed_002_tracked_vehicle import PAPER_MODES_EXP, PAPER_MODES_FEM  # noqa: E402

BAND = (391.0, 849.0)
PAIRS = {
    "tracked vehicle (paper 004)": ("tracked_vehicle_6th", "tracked_vehicle_shell"),
    "two-stage (paper 001)": ("two_stage_helical", "two_stage_shell"),
}


def in_band(hz) -> int:
    hz = np.asarray(hz)
    return int(np.count_nonzero((hz >= BAND[0]) & (hz <= BAND[1])))


def main() -> None:
    args = sc.parse_args(__doc__.splitlines()[0], "results/housing_shells")
    from mbs_gearbox.model import load
    from mbs_gearbox.parts.frame import model_frame
    from mbs_gearbox.parts.housing import reduced_housing

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    res: dict = {
        "band_hz": BAND,
        "paper_004_in_band": {"experiment": in_band(PAPER_MODES_EXP), "fem": in_band(PAPER_MODES_FEM)},
    }
    rows = []
    for label, names in PAIRS.items():
        for name in names:
            model = load(sc.MODELS / f"{name}.toml")
            t0 = time.perf_counter()
            _, _, body, hit = reduced_housing(model, model_frame(model))
            wall = time.perf_counter() - t0
            ff = sc.free_free_modes(body, 60)
            res[name] = {
                "free_free_hz": ff,
                "in_band": in_band(ff),
                "reduced_coordinates": body.n_modes,
                "kept_nodes": len(body.positions),
                "mass_kg": body.total_mass,
                "highest_fixed_interface_mode_hz": float(np.max(body.fixed_interface_hz)),
                "wall_s": wall,
                "cache_hit": hit,
            }
            rows.append(
                [
                    label,
                    name,
                    model.housing.kind,
                    f"{body.total_mass:.1f}",
                    f"{ff[0]:.0f}",
                    str(in_band(ff)),
                    ", ".join(f"{f:.0f}" for f in ff[(ff >= BAND[0]) & (ff <= BAND[1])]),
                    f"{wall:.0f}" + (" (cache hit)" if hit else ""),
                ]
            )
            print(rows[-1], flush=True)
    lines = [
        "# Seed housings as two-part shells: free-free modes between 391 and 849 Hz",
        "",
        f"Paper 004 Table 1 has {res['paper_004_in_band']['experiment']} measured and "
        f"{res['paper_004_in_band']['fem']} computed housing modes in {BAND[0]:.0f}-{BAND[1]:.0f} Hz.",
        "",
        *sc.md_table(
            [
                "gearbox",
                "model",
                "housing",
                "mass [kg]",
                "first mode [Hz]",
                "modes in band",
                "in band [Hz]",
                "reduction wall [s]",
            ],
            rows,
        ),
    ]
    (out / "results.md").write_text("\n".join(lines) + "\n")
    sc.write_json(out / "results.json", res)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
