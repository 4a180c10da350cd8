"""Build, reduce and cache a representative housing and print the timings and the check.

Box 0.30 x 0.22 x 0.20 m, 8 mm steel walls, 4 bores of 55 mm on two shaft lines 95 mm apart,
4 feet, RBE2 interfaces, 42 static + 18 fixed-interface modes = 60 modes.
Run: python3 scripts/flex_timing.py [--cache DIR]
"""

import argparse
import tempfile
import time

from mbs_gearbox.flex.build import housing_interfaces
from mbs_gearbox.flex.cache import cache_key, cached_body
from mbs_gearbox.flex.checks import compare_frequencies, static_interface_check
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, MeasurementPoint, Mount
from mbs_gearbox.flex.mesh import mesh_housing
from mbs_gearbox.flex.reduced_body import build_reduced_body


def representative_housing(max_element_size: float | None = 0.012) -> HousingGeometry:
    lx, ly, lz, t = 0.30, 0.22, 0.20, 0.008
    bores = []
    for i, x in enumerate((-0.0475, 0.0475)):
        for side, label in ((-1, "a"), (1, "b")):
            bores.append(
                Bore(f"s{i}{label}", (x, side * (ly / 2 - t / 2), 0.03), (0, side * 1.0, 0), 0.055, 0.085, 0.03)
            )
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
        points=(MeasurementPoint("top", (0.0, 0.0, lz / 2)),),
        max_element_size=max_element_size,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cache", default=None, help="cache directory (default: a fresh temporary one)")
    ap.add_argument("--h", type=float, default=0.012, help="max element size, m")
    args = ap.parse_args()
    directory = args.cache or tempfile.mkdtemp(prefix="mbs_gearbox_cache_")
    geom = representative_housing(args.h)
    itfs = housing_interfaces(geom)
    t0 = time.perf_counter()
    model = mesh_housing(geom)
    t1 = time.perf_counter()
    body, _ = build_reduced_body(model, itfs, n_modes=18)
    t2 = time.perf_counter()
    key = cache_key(
        geometry=geom, element_size=geom.element_size, interfaces=itfs, n_modes=18, f_cutoff=None, marker_nodes=6
    )
    cached_body(key, lambda: body, directory)
    t3 = time.perf_counter()
    _, hit = cached_body(key, lambda: body, directory)
    t4 = time.perf_counter()
    feet = [m.face_name for m in geom.mounts]
    cmp = compare_frequencies(model, body, itfs, fixed=feet, n_compare=12)
    u_full, u_red = static_interface_check(model, body, itfs, "bore_s0a", feet, (0, 0, 1.0))
    t5 = time.perf_counter()
    print(
        f"nodes {model.n_nodes}, DOF {3 * model.n_nodes}, element size {geom.element_size * 1e3:.1f} mm, "
        f"modes {body.n_modes} ({body.n_static} static), kept nodes {len(body.node_ids)}"
    )
    print(
        f"mesh {t1 - t0:.1f} s | HCB + reduced body {t2 - t1:.1f} s | cache write {t3 - t2:.2f} s | "
        f"cache hit={hit} {t4 - t3:.3f} s | checks {t5 - t4:.1f} s | total {t5 - t0:.1f} s"
    )
    print(f"highest fixed-interface mode {body.fixed_interface_hz.max():.0f} Hz; mounted (feet clamped):")
    print(cmp.table())
    print(
        f"unit force z at bore_s0a: full {u_full[2]:.4e} m, reduced {u_red[2]:.4e} m, "
        f"rel. diff {abs(u_red[2] - u_full[2]) / abs(u_full[2]):.2e}"
    )


if __name__ == "__main__":
    main()
