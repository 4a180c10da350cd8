"""The same operating point with the flexible and the rigid housing, side by side.

Prints mean and peak mesh force per pair and mean and RMS fluctuation of every bearing force
(magnitude of the force vector), and writes both MCAPs.
Run: python3 scripts/flex_vs_rigid.py [--model models/two_stage_helical.toml] [--speed 2000] [--torque 120]
         [--duration 0.05] [--out DIR]
(default: the quick-start model at its first operating point).
"""

import argparse
from pathlib import Path

import numpy as np

from mbs_gearbox.model import load
from mbs_gearbox.record import Run
from mbs_gearbox.record import topics as T
from mbs_gearbox.simulate.operating_point import run_operating_point


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=str(Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"))
    ap.add_argument("--duration", type=float, default=None, help="recorded time [s] (default: the model's)")
    ap.add_argument("--speed", type=float, default=None, help="input speed [rpm] (default: the model's)")
    ap.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the model's)")
    ap.add_argument("--out", default="flex_vs_rigid", help="output directory")
    args = ap.parse_args()
    model = load(args.model)
    out = Path(args.out)
    data, res = {}, {}
    for label, rigid in (("flexible", False), ("rigid", True)):
        r = run_operating_point(
            model,
            speed_rpm=args.speed,
            torque=args.torque,
            duration=args.duration,
            output=out / f"{label}.mcap",
            rigid_housing=rigid,
            progress=False,
        )
        print(r.describe())
        res[label], data[label] = r, Run(r.output)
    print(f"\n{'quantity':42s} {'flexible':>12s} {'rigid':>12s} {'flex/rigid':>10s}")
    for p in model.gear_pairs:
        f = {k: d.group(T.mesh_dte(p.name)).channel("force") for k, d in data.items()}
        for what, fn in (("mean", np.mean), ("peak", np.max)):
            a, b = fn(f["flexible"]), fn(f["rigid"])
            print(f"{'mesh ' + p.name + ' force ' + what + ' [N]':42s} {a:12.1f} {b:12.1f} {a / b:10.3f}")
    for b in model.bearings:
        v = {k: np.linalg.norm(d.group(T.bearing_force(b.name)).values[:, :3], axis=1) for k, d in data.items()}
        m = {k: x.mean() for k, x in v.items()}
        s = {k: np.sqrt(np.mean((x - x.mean()) ** 2)) for k, x in v.items()}
        print(
            f"{'bearing ' + b.name + ' |F| mean [N]':42s} {m['flexible']:12.1f} {m['rigid']:12.1f} "
            f"{m['flexible'] / m['rigid']:10.3f}"
        )
        print(
            f"{'bearing ' + b.name + ' |F| RMS fluctuation [N]':42s} {s['flexible']:12.2f} {s['rigid']:12.2f} "
            f"{s['flexible'] / s['rigid']:10.3f}"
        )
    for k, r in res.items():
        print(
            f"{k}: {r.summary['us_per_step']:.0f} us/step, {r.summary['newton_iterations_per_step']:.2f} Newton "
            f"it./step, wall {r.summary['total_wall_time']:.1f} s"
        )


if __name__ == "__main__":
    main()
