"""Independent rotordynamics references from ROSS: writes tests/data/rotor_references.json and the rotors' model files.

ROSS (``ross-rotordynamics``, Timoshenko beam elements with rotary inertia and gyroscopic terms, Genta &
Friswell formulations) computes, for three multi-disk rotors on anisotropic bearings, the natural
frequencies at rest and over a speed range (a Campbell diagram), with whirl direction and logarithmic
decrement; and, for the closed-form cases of ``tests/rotor_closed_forms.py`` (uniform beams, the Jeffcott
rotor, the overhung disk), the same quantities from a fine ROSS model, so the two references are checked
against each other. The same rotor definitions are written as model files ``tests/data/rotors/<name>.toml``.

ROSS does not install into the project's environment without moving its packages (it pins protobuf
5.x), so this script runs in an environment of its own and imports nothing of ``mbs_gearbox``::

    python3 -m venv /work/venv-ross
    /work/venv-ross/bin/pip install ross-rotordynamics==2.3.0 "plotly<6"   # ROSS 2.3.0 fails with plotly 7
    /work/venv-ross/bin/python scripts/rotor_references.py                  # ~10 min on 2 cores

Conventions: shaft along +z from z = 0, spin +Omega about +z; a forward whirl turns from x towards y. A
bearing acts on the shaft with ``F = -[[kxx, kxy], [kyx, kyy]] u - [[cxx, cxy], [cyx, cyy]] u'`` (ROSS's
``BearingElement``), in the gearbox frame for a shaft along z.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import rotor_closed_forms as cf  # noqa: E402  (numpy/scipy only, shared with the tests)

warnings.filterwarnings("ignore")  # ROSS's import warns about optional REFPROP; extrapolation is checked below
import ross as rs  # noqa: E402

OUT_JSON = ROOT / "tests" / "data" / "rotor_references.json"
OUT_TOML = ROOT / "tests" / "data" / "rotors"

STEEL = {"name": "steel", "youngs_modulus": 210e9, "poisson_ratio": 0.3, "density": 7850.0}
SPEEDS_RPM = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0]
F_MAX_HZ = 3000.0  # modes reported up to this undamped frequency (and at least MIN_LATERAL lateral ones)
MIN_LATERAL = 8
ELEMENT_LENGTHS = [0.04, 0.02, 0.01, 0.005]  # refinement levels of the ROSS shaft mesh [m]
CONVERGED = 5e-4  # largest relative change of the first 6 frequencies between two levels
SEAT_STIFFENING = 1e3  # E and G factor of the 'rigid_seats' variant (same density)
RPM = 2.0 * np.pi / 60.0
# Seat length of every disk on the shaft, shorter than the disks are thick: a rigid (RBE2) seat stiffens the
# shaft over its length, which a beam with point inertias does not (the 'rigid_seats' variant measures it).
HUB_LENGTH = 0.01


# --------------------------------------------------------------------------- rotor definitions


def disk_from_geometry(name, axial_position, outer_diameter, bore, thickness, density=STEEL["density"]):
    m, jp, jd = cf.disk_inertias(outer_diameter, bore, thickness, density)
    return {
        "name": name,
        "axial_position": axial_position,
        "mass": m,
        "polar_inertia": jp,
        "diametral_inertia": jd,
        "hub_length": HUB_LENGTH,
        "geometry": {"outer_diameter": outer_diameter, "bore": bore, "thickness": thickness, "density": density},
    }


def bearing(name, axial_position, width, bore, **coefficients):
    b = {"name": name, "axial_position": axial_position, "width": width, "bore": bore}
    b.update({k: 0.0 for k in ("kxy", "kyx", "cxx", "cxy", "cyx", "cyy")})
    b.update(coefficients)
    b.setdefault("tilt_stiffness", 0.0)
    return b


def rotor_two_disk_orthotropic():
    """Uniform 50 mm shaft, two disks between two bearings with kyy = 3 kxx, no cross-coupling, no damping."""
    return {
        "description": (
            "Uniform steel shaft 0.8 m x 50 mm, two disks between two narrow bearings whose support is three "
            "times stiffer along y than along x (kxx = 2e7, kyy = 6e7 N/m), no cross-coupling, no damping: "
            "the lateral modes split into x and y modes at rest, gyroscopics turn them into elliptic "
            "forward/backward whirls at speed."
        ),
        "segments": [{"length": 0.8, "outer_diameter": 0.05, "inner_diameter": 0.0}],
        "disks": [
            disk_from_geometry("disk_1", 0.30, 0.24, 0.05, 0.025),
            disk_from_geometry("disk_2", 0.52, 0.20, 0.05, 0.020),
        ],
        "bearings": [
            bearing("brg_1", 0.04, 0.01, 0.05, kxx=2e7, kyy=6e7, axial_stiffness=5e7),
            bearing("brg_2", 0.76, 0.01, 0.05, kxx=2e7, kyy=6e7, axial_stiffness=5e7),
        ],
    }


def rotor_stepped_three_disk_cross_coupled():
    """Stepped shaft 40/50/65/50/40 mm, three disks (one overhung), cross-coupled and damped bearings."""
    return {
        "description": (
            "Stepped steel shaft 0.85 m (40/50/65/50/40 mm), an overhung disk at the free end outboard of "
            "bearing 1 and two disks between the bearings; bearings with direct stiffness kxx != kyy, "
            "skew-symmetric cross-coupled stiffness (kxy = -kyx > 0, as a fluid-film bearing turning "
            "x -> y) and symmetric damping, different at the two bearings."
        ),
        "segments": [
            {"length": 0.10, "outer_diameter": 0.040, "inner_diameter": 0.0},
            {"length": 0.08, "outer_diameter": 0.050, "inner_diameter": 0.0},
            {"length": 0.55, "outer_diameter": 0.065, "inner_diameter": 0.0},
            {"length": 0.07, "outer_diameter": 0.050, "inner_diameter": 0.0},
            {"length": 0.05, "outer_diameter": 0.040, "inner_diameter": 0.0},
        ],
        "disks": [
            disk_from_geometry("overhung", 0.045, 0.22, 0.040, 0.020),
            disk_from_geometry("disk_2", 0.35, 0.28, 0.065, 0.030),
            disk_from_geometry("disk_3", 0.58, 0.20, 0.065, 0.025),
        ],
        "bearings": [
            bearing(
                "brg_1",
                0.14,
                0.012,
                0.05,
                kxx=4e7,
                kyy=6e7,
                kxy=3e6,
                kyx=-3e6,
                cxx=6e3,
                cyy=8e3,
                cxy=5e2,
                cyx=5e2,
                axial_stiffness=1e8,
            ),
            bearing(
                "brg_2",
                0.765,
                0.012,
                0.05,
                kxx=5e7,
                kyy=8e7,
                kxy=4e6,
                kyx=-4e6,
                cxx=7e3,
                cyy=9e3,
                cxy=6e2,
                cyx=6e2,
                axial_stiffness=0.0,
            ),
        ],
    }


def rotor_speed_dependent_bearings():
    """Shaft 0.6 m (40/50/40 mm), two disks, bearing coefficients tabulated over speed."""
    speed = SPEEDS_RPM
    s = np.asarray(speed) / 1000.0
    table_1 = {
        "speed_rpm": list(speed),
        "kxx": list(1.2e7 * (1.0 + 0.25 * s + 0.02 * s**2)),
        "kyy": list(2.0e7 * (1.0 + 0.15 * s + 0.02 * s**2)),
        "kxy": list(0.3e6 * s),
        "kyx": list(-0.3e6 * s),
        "cxx": list(5.0e3 / (1.0 + 0.05 * s)),
        "cyy": list(6.0e3 / (1.0 + 0.05 * s)),
        "cxy": [0.0] * len(speed),
        "cyx": [0.0] * len(speed),
    }
    table_2 = {k: (v if k == "speed_rpm" else [0.8 * x for x in v]) for k, v in table_1.items()}
    b1 = bearing("brg_1", 0.025, 0.01, 0.04, axial_stiffness=5e7)
    b2 = bearing("brg_2", 0.575, 0.01, 0.04, axial_stiffness=0.0)
    for b, table in ((b1, table_1), (b2, table_2)):
        for k in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"):
            b.pop(k, None)
        b["coefficients"] = {k: [float(f"{x:.6g}") + 0.0 for x in v] for k, v in table.items()}  # no -0.0
    d2 = disk_from_geometry("disk_2", 0.42, 0.16, 0.05, 0.030)
    return {
        "description": (
            "Steel shaft 0.6 m (40 mm journals, 50 mm body), two disks between two bearings whose "
            "coefficients are tabulated over speed (0-6000 rpm, a synthetic table in the range of a small "
            "plain journal bearing: direct stiffness rising with speed, kxy = -kyx growing linearly, direct "
            "damping falling); bearing 2 is 0.8 x bearing 1. disk_1 is given by its geometry in the model "
            "file, disk_2 by mass and inertias. The references are at the table speeds only."
        ),
        "segments": [
            {"length": 0.05, "outer_diameter": 0.040, "inner_diameter": 0.0},
            {"length": 0.50, "outer_diameter": 0.050, "inner_diameter": 0.0},
            {"length": 0.05, "outer_diameter": 0.040, "inner_diameter": 0.0},
        ],
        "disks": [disk_from_geometry("disk_1", 0.20, 0.20, 0.05, 0.020), {**d2, "geometry_in_model_file": False}],
        "bearings": [b1, b2],
    }


ROTORS = {
    "two_disk_orthotropic": rotor_two_disk_orthotropic,
    "stepped_three_disk_cross_coupled": rotor_stepped_three_disk_cross_coupled,
    "speed_dependent_bearings": rotor_speed_dependent_bearings,
}


# --------------------------------------------------------------------------- ROSS models


def ross_material(name, E=STEEL["youngs_modulus"], nu=STEEL["poisson_ratio"], rho=STEEL["density"]):
    return rs.Material(name=name, rho=rho, E=E, Poisson=nu)


def segment_starts(segments):
    return np.concatenate(([0.0], np.cumsum([s["length"] for s in segments])))


def seat_spans(definition):
    """(start, end) of every bearing seat (width) and disk hub (hub_length)."""
    spans = [
        (b["axial_position"] - b["width"] / 2, b["axial_position"] + b["width"] / 2) for b in definition["bearings"]
    ]
    spans += [
        (d["axial_position"] - d["hub_length"] / 2, d["axial_position"] + d["hub_length"] / 2)
        for d in definition["disks"]
    ]
    return spans


def node_positions(definition, max_length):
    """Nodes at every segment end, seat end and station, each interval split into elements <= max_length."""
    starts = segment_starts(definition["segments"])
    stations = list(starts)
    for a, b in seat_spans(definition):
        stations += [a, b]
    stations += [d["axial_position"] for d in definition["disks"]]
    stations += [b["axial_position"] for b in definition["bearings"]]
    stations = np.unique(np.round(stations, 12))
    nodes = [stations[0]]
    for a, b in zip(stations[:-1], stations[1:]):
        n = max(1, math.ceil((b - a) / max_length - 1e-9))
        nodes += list(a + (b - a) * np.arange(1, n + 1) / n)
    return np.asarray(nodes)


def bearing_coefficients(b, speed_rad):
    """Coefficients of one bearing at one speed (table lookup: references exist at the table speeds only)."""
    keys = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
    if "coefficients" not in b:
        return {k: b[k] for k in keys}
    table = b["coefficients"]
    i = int(np.argmin(np.abs(np.asarray(table["speed_rpm"]) * RPM - speed_rad)))
    if abs(table["speed_rpm"][i] * RPM - speed_rad) > 1e-9:
        raise ValueError(f"bearing {b['name']}: speed {speed_rad / RPM} rpm is not a table speed")
    return {k: table[k][i] for k in keys}


def build_ross_rotor(definition, max_length, variant="reference", speed_rad=0.0):
    """ROSS rotor of a definition; variants change one modelling choice at a time (see VARIANTS)."""
    nodes = node_positions(definition, max_length)
    starts = segment_starts(definition["segments"])
    steel = ross_material("steel_ref")
    stiff = ross_material("steel_seat", E=STEEL["youngs_modulus"] * SEAT_STIFFENING)
    spans = seat_spans(definition)
    kappa_h = cf.shear_coefficient_hutchinson(STEEL["poisson_ratio"])
    shaft = []
    for a, b in zip(nodes[:-1], nodes[1:]):
        mid = 0.5 * (a + b)
        seg = definition["segments"][min(int(np.searchsorted(starts, mid)) - 1, len(definition["segments"]) - 1)]
        in_seat = any(s0 - 1e-12 <= a and b <= s1 + 1e-12 for s0, s1 in spans)
        el = rs.ShaftElement(
            L=b - a,
            idl=seg["inner_diameter"],
            odl=seg["outer_diameter"],
            material=stiff if (variant.startswith("rigid_seats") and in_seat) else steel,
            shear_effects=True,
            rotary_inertia=True,
            gyroscopic=not variant.endswith("no_shaft_gyroscopics"),
        )
        if variant == "hutchinson_shear":
            # same element, shear term phi = 12 E I / (kappa G A L^2) with Hutchinson's kappa for the solid section
            el.phi = 12 * el.material.E * el.Ie / (el.material.G_s * kappa_h * el.A * el.L**2)
            el.kappa = kappa_h
        shaft.append(el)

    def node_of(z):
        i = int(np.argmin(np.abs(nodes - z)))
        assert abs(nodes[i] - z) < 1e-9, (z, nodes[i])
        return i

    disks = [
        rs.DiskElement(n=node_of(d["axial_position"]), m=d["mass"], Id=d["diametral_inertia"], Ip=d["polar_inertia"])
        for d in definition["disks"]
    ]
    bearings = []
    for b in definition["bearings"]:
        c = bearing_coefficients(b, speed_rad)
        if variant == "undamped":
            c.update(cxx=0.0, cxy=0.0, cyx=0.0, cyy=0.0)
        bearings.append(
            rs.BearingElement(
                n=node_of(b["axial_position"]),
                kxx=c["kxx"],
                kxy=c["kxy"],
                kyx=c["kyx"],
                kyy=c["kyy"],
                cxx=c["cxx"],
                cxy=c["cxy"],
                cyx=c["cyx"],
                cyy=c["cyy"],
                kzz=b["axial_stiffness"],
            )
        )
    return rs.Rotor(shaft, disks, bearings), nodes


def mode_table(rotor, speed_rad, count=40):
    """The ``count`` lowest modes of a ROSS rotor at one speed (dense eigensolver), sorted by |lambda|.

    ROSS's sparse (ARPACK) path split the degenerate pairs of a free-free beam by 0.1 %: dense only.
    """
    modal = rotor.run_modal(speed=speed_rad, num_modes=2 * count, sparse=False)
    nd = rotor.number_dof
    out = []
    for i in range(len(modal.wn)):
        v = modal.evectors[: rotor.ndof, i]
        ux, uy = v[0::nd], v[1::nd]
        w = np.abs(ux) ** 2 + np.abs(uy) ** 2
        # signed ellipticity per node: +1 circular forward (x -> y, the spin sense), -1 backward, 0 planar
        ell = 2.0 * np.imag(ux * np.conj(uy)) / np.maximum(w, 1e-300)
        significant = w > 1e-4 * w.max() if w.max() > 0 else np.zeros_like(w, bool)
        mean_ell = float(np.sum(w * ell) / np.sum(w)) if w.sum() > 0 else 0.0
        if abs(mean_ell) < 0.02 and np.all(np.abs(ell[significant]) < 0.05):
            whirl = "planar"
        elif np.all(ell[significant] > 0):
            whirl = "forward"
        elif np.all(ell[significant] < 0):
            whirl = "backward"
        else:
            whirl = "mixed"
        shape = modal.shapes[i]
        out.append(
            {
                "wn_hz": float(modal.wn[i] / (2 * np.pi)),
                "wd_hz": float(modal.wd[i] / (2 * np.pi)),
                "damping_ratio": float(modal.damping_ratio[i]),
                "log_dec": float(modal.log_dec[i]),
                "type": shape.mode_type.lower(),
                "whirl": whirl if shape.mode_type == "Lateral" else "none",
                "whirl_ross": (shape.whirl or "none").lower() if shape.mode_type == "Lateral" else "none",
                "ellipticity": mean_ell,
                "x_fraction": float(np.sum(np.abs(ux) ** 2) / np.sum(w)) if w.sum() > 0 else float("nan"),
            }
        )
    out.sort(key=lambda m: m["wn_hz"])
    return out


def select(modes):
    lateral = [m for m in modes if m["type"] == "lateral"]
    limit = max(F_MAX_HZ, lateral[min(MIN_LATERAL, len(lateral)) - 1]["wn_hz"] if lateral else 0.0)
    picked = [m for m in modes if m["wn_hz"] <= limit * (1 + 1e-9)]
    if len(picked) >= len(modes) - 2:
        raise RuntimeError("mode count too small for the frequency range: raise 'count'")
    return picked


def first_frequencies(rotor, speed_rad, n=6):
    modes = mode_table(rotor, speed_rad, count=n + 6)
    return [m["wn_hz"] for m in modes[:n]]


def convergence(definition, top_speed):
    """Refine the ROSS mesh until the first 6 frequencies (at rest and at top speed) change < CONVERGED."""
    levels = []
    for h in ELEMENT_LENGTHS:
        row = {"max_element_length": h}
        for label, w in (("0_rpm", 0.0), (f"{top_speed:.0f}_rpm", top_speed * RPM)):
            rotor, nodes = build_ross_rotor(definition, h, speed_rad=w)
            row["elements"] = len(nodes) - 1
            row[label] = first_frequencies(rotor, w)
        levels.append(row)
        print(f"  h = {h}: {row['elements']} elements, {np.round(row['0_rpm'], 3)}", flush=True)
    chosen = None
    for prev, cur in zip(levels[:-1], levels[1:]):
        change = max(
            float(np.max(np.abs(np.asarray(cur[k]) / np.asarray(prev[k]) - 1.0))) for k in cur if k.endswith("_rpm")
        )
        cur["max_relative_change_from_previous"] = change
        if chosen is None and change < CONVERGED:
            chosen = cur["max_element_length"]
    if chosen is None:
        raise RuntimeError("ROSS mesh not converged at the finest level")
    return chosen, levels


VARIANTS = {
    "reference": "Timoshenko elements (Cowper shear coefficient, ROSS default), rotary inertia and gyroscopic "
    "terms of shaft and disks, bearing damping; disks and bearings act at one node (the seat centre).",
    "undamped": "reference with all bearing damping set to zero (the conservative, gyroscopic system).",
    "no_shaft_gyroscopics": "reference without the gyroscopic terms of the shaft's own polar inertia (disks "
    "keep theirs): what a fixed-frame Craig-Bampton shaft ('linear' formulation) omits.",
    "rigid_seats": f"reference with the shaft stiffened x{SEAT_STIFFENING:g} (E and G, same density) over every "
    "bearing seat (width) and disk hub (hub_length): a beam picture of a rigid (RBE2) seat coupling.",
    "rigid_seats_no_shaft_gyroscopics": "rigid_seats and no_shaft_gyroscopics together: the beam picture of a "
    "'linear' (fixed-frame Craig-Bampton) shaft with RBE2 seats.",
    "hutchinson_shear": "reference with Hutchinson's shear coefficient 6(1+nu)^2/(7+12nu+4nu^2) = "
    f"{cf.shear_coefficient_hutchinson(STEEL['poisson_ratio']):.4f} instead of Cowper's "
    f"{cf.shear_coefficient_cowper(STEEL['poisson_ratio']):.4f}, the value closest to the exact elastodynamic "
    "solutions of a solid cylinder.",
}


def has_damping(definition):
    for b in definition["bearings"]:
        src = b.get("coefficients", b)
        if any(np.any(np.asarray(src[k]) != 0.0) for k in ("cxx", "cxy", "cyx", "cyy")):
            return True
    return False


def rotor_references(name, definition):
    print(f"{name}:", flush=True)
    h, levels = convergence(definition, SPEEDS_RPM[-1])
    variants = {}
    for variant, text in VARIANTS.items():
        if variant == "undamped" and not has_damping(definition):
            continue
        campbell = []
        for rpm in SPEEDS_RPM:
            if variant.endswith("no_shaft_gyroscopics") and rpm == 0.0:
                continue  # identical to the reference at rest
            rotor, _ = build_ross_rotor(definition, h, variant, rpm * RPM)
            campbell.append({"speed_rpm": rpm, "modes": select(mode_table(rotor, rpm * RPM))})
        variants[variant] = {"description": text, "campbell": campbell}
        print(f"  {variant}: {[round(m['wn_hz'], 2) for m in campbell[0]['modes'][:8]]}", flush=True)
    rotor, nodes = build_ross_rotor(definition, h)
    return {
        "description": definition["description"],
        "definition": {
            "material": {**STEEL, "shear_modulus": STEEL["youngs_modulus"] / (2 * (1 + STEEL["poisson_ratio"]))},
            **{k: v for k, v in definition.items() if k != "description"},
        },
        "ross_model": {
            "max_element_length": h,
            "elements": len(nodes) - 1,
            "node_positions": [float(z) for z in nodes],
            "shaft_mass": float(sum(el.m for el in rotor.shaft_elements)),
            "total_mass": float(rotor.m),
            "convergence": {"criterion": CONVERGED, "levels": levels},
        },
        "speeds_rpm": SPEEDS_RPM,
        "variants": variants,
    }


# --------------------------------------------------------------------------- closed-form cross-checks


def distinct(values, rel=1e-6):
    out = []
    for v in sorted(values):
        if not out or v > out[-1] * (1 + rel):
            out.append(v)
    return out


def beam_checks():
    """Uniform shafts, simply supported and free-free, Euler-Bernoulli and Timoshenko: ROSS vs closed forms."""
    E, nu, rho = STEEL["youngs_modulus"], STEEL["poisson_ratio"], STEEL["density"]
    G = E / (2 * (1 + nu))
    kappa = cf.shear_coefficient_cowper(nu)
    mat = ross_material("steel_beam")
    cases = {}
    for label, length, d in (("slender", 1.2, 0.04), ("stocky", 0.5, 0.05)):
        A, second_moment = cf.circular_section(d)
        n_el = 120
        for theory in ("euler_bernoulli", "timoshenko"):
            timo = theory == "timoshenko"
            shaft = [
                rs.ShaftElement(L=length / n_el, idl=0.0, odl=d, material=mat, shear_effects=timo, rotary_inertia=timo)
                for _ in range(n_el)
            ]
            for ends in ("simply-supported", "free-free"):
                if ends == "simply-supported":
                    brg = [rs.BearingElement(n=0, kxx=1e13, cxx=0.0), rs.BearingElement(n=n_el, kxx=1e13, cxx=0.0)]
                else:
                    brg = []
                rotor = rs.Rotor(shaft, [], brg)
                modes = mode_table(rotor, 0.0, count=16)
                ross = distinct([m["wn_hz"] for m in modes if m["type"] == "lateral" and m["wn_hz"] > 1.0])[:3]
                if timo:
                    closed = cf.timoshenko_beam_frequencies(ends, 3, length, E, G, kappa, rho, A, second_moment)
                elif ends == "simply-supported":
                    closed = [
                        cf.euler_bernoulli_simply_supported(n, length, E, second_moment, rho * A) for n in range(1, 4)
                    ]
                else:
                    closed = [cf.euler_bernoulli_free_free(n, length, E, second_moment, rho * A) for n in (1, 2, 3)]
                key = f"{label}_{ends.replace('-', '_')}_{theory}"
                cases[key] = {
                    "length": length,
                    "diameter": d,
                    "ends": ends,
                    "theory": theory,
                    "shear_coefficient": kappa if timo else None,
                    "ross_elements": n_el,
                    "ross_hz": ross,
                    "closed_form_hz": [float(x) for x in closed],
                    "relative_difference": [float(r / c - 1) for r, c in zip(ross, closed)],
                }
                print(f"  {key}: {np.round(ross, 3)} vs {np.round(closed, 3)}", flush=True)
    return {
        "description": (
            "Uniform solid steel shafts: ROSS with 120 elements (shear and rotary inertia off for "
            "Euler-Bernoulli, on with Cowper's kappa for Timoshenko; simply supported = two radial springs "
            "of 1e13 N/m at the ends, no tilt stiffness) against rotor_closed_forms (Euler-Bernoulli roots, "
            "exact Timoshenko transfer-matrix roots)."
        ),
        "material": STEEL,
        "cases": cases,
    }


def light_material():
    return ross_material("light_steel", rho=1.0)


def jeffcott_checks():
    """Disk at midspan of a light shaft on rigid, isotropic and anisotropic bearings: ROSS vs Jeffcott."""
    E, nu = STEEL["youngs_modulus"], STEEL["poisson_ratio"]
    G = E / (2 * (1 + nu))
    span, d, n_el = 0.6, 0.03, 60
    A, second_moment = cf.circular_section(d)
    m, jp, jd = cf.disk_inertias(0.25, d, 0.03, STEEL["density"])
    cases = {}
    for bearings_label, kx, ky in (("rigid", 1e12, 1e12), ("isotropic", 2e6, 2e6), ("anisotropic", 1e6, 4e6)):
        for theory in ("euler_bernoulli", "timoshenko"):
            timo = theory == "timoshenko"
            shaft = [
                rs.ShaftElement(
                    L=span / n_el, idl=0.0, odl=d, material=light_material(), shear_effects=timo, rotary_inertia=timo
                )
                for _ in range(n_el)
            ]
            disk = [rs.DiskElement(n=n_el // 2, m=m, Id=jd, Ip=jp)]
            brg = [rs.BearingElement(n=i, kxx=kx, kyy=ky, cxx=0.0) for i in (0, n_el)]
            rotor = rs.Rotor(shaft, disk, brg)
            kga = cf.shear_coefficient_cowper(nu) * G * A if timo else np.inf
            ks = cf.midspan_shaft_stiffness(span, E, second_moment, kga)
            fx, fy = cf.jeffcott_frequencies(m, ks, kx if kx < 1e12 else np.inf, ky if ky < 1e12 else np.inf)
            for rpm in (0.0, 3000.0):
                modes = [mm for mm in mode_table(rotor, rpm * RPM, count=10) if mm["type"] == "lateral"]
                # the two translation modes of the disk are the lowest lateral pair; x is the one moving along x
                x_mode = max(modes[:2], key=lambda mm: mm["x_fraction"])
                y_mode = min(modes[:2], key=lambda mm: mm["x_fraction"])
                key = f"{bearings_label}_{theory}_{rpm:.0f}_rpm"
                cases[key] = {
                    "bearing_kx": kx,
                    "bearing_ky": ky,
                    "theory": theory,
                    "speed_rpm": rpm,
                    "ross_hz": [x_mode["wn_hz"], y_mode["wn_hz"]],
                    "ross_x_fraction": [x_mode["x_fraction"], y_mode["x_fraction"]],
                    "closed_form_hz": [fx, fy],
                    "relative_difference": [x_mode["wn_hz"] / fx - 1, y_mode["wn_hz"] / fy - 1],
                }
                print(f"  jeffcott {key}: {[x_mode['wn_hz'], y_mode['wn_hz']]} vs {[fx, fy]}", flush=True)
    return {
        "description": (
            "Jeffcott rotor: a rigid disk at midspan of a simply supported shaft whose density is 1 kg/m^3 "
            "(shaft mass 4e-4 kg against the disk's); the two bearings at the shaft ends are radial springs "
            "(1e12 N/m = rigid). Closed form: rotor_closed_forms.jeffcott_frequencies with "
            "midspan_shaft_stiffness (shear deflection included for Timoshenko, kappa Cowper). Frequencies "
            "[along x, along y] at rest and at 3000 rpm (a midspan disk does not tilt: no gyroscopic effect)."
        ),
        "span": span,
        "shaft_diameter": d,
        "shaft_material": {**STEEL, "density": 1.0},
        "disk": {"mass": m, "polar_inertia": jp, "diametral_inertia": jd, "outer_diameter": 0.25, "thickness": 0.03},
        "cases": cases,
    }


def overhung_checks():
    """Disk at the free end of a light shaft overhanging two supports: ROSS vs the gyroscopic 2-DOF model."""
    E = STEEL["youngs_modulus"]
    span, overhang, d = 0.4, 0.15, 0.03
    n_span, n_over = 40, 15
    A, second_moment = cf.circular_section(d)
    m, jp, jd = cf.disk_inertias(0.30, d, 0.02, STEEL["density"])
    speeds = [0.0, 2000.0, 4000.0, 6000.0, 8000.0, 10000.0]
    cases = {}
    for label, kb in (("pinned", None), ("flexible_bearings", 5e6)):
        shaft = [
            rs.ShaftElement(
                L=length, idl=0.0, odl=d, material=light_material(), shear_effects=False, rotary_inertia=False
            )
            for length in [span / n_span] * n_span + [overhang / n_over] * n_over
        ]
        disk = [rs.DiskElement(n=n_span + n_over, m=m, Id=jd, Ip=jp)]
        k = 1e12 if kb is None else kb
        brg = [rs.BearingElement(n=0, kxx=k, cxx=0.0), rs.BearingElement(n=n_span, kxx=k, cxx=0.0)]
        rotor = rs.Rotor(shaft, disk, brg)
        K = cf.overhang_tip_stiffness(span, overhang, E, second_moment, *((np.inf, np.inf) if kb is None else (kb, kb)))
        rows = []
        for rpm in speeds:
            modes = [mm for mm in mode_table(rotor, rpm * RPM, count=10) if mm["type"] == "lateral"][:4]
            fwd_c, bwd_c = cf.overhung_disk_whirl(m, jd, jp, K, rpm * RPM)
            if rpm == 0.0:
                ross_f = ross_b = distinct([mm["wn_hz"] for mm in modes])[:2]
            else:
                ross_f = sorted(mm["wn_hz"] for mm in modes if mm["whirl"] == "forward")
                ross_b = sorted(mm["wn_hz"] for mm in modes if mm["whirl"] == "backward")
            rows.append(
                {
                    "speed_rpm": rpm,
                    "ross_forward_hz": ross_f,
                    "ross_backward_hz": ross_b,
                    "closed_form_forward_hz": [float(x) for x in fwd_c],
                    "closed_form_backward_hz": [float(x) for x in bwd_c],
                }
            )
            print(
                f"  overhung {label} {rpm}: F {np.round(ross_f, 3)} vs {np.round(fwd_c, 3)}; "
                f"B {np.round(ross_b, 3)} vs {np.round(bwd_c, 3)}",
                flush=True,
            )
        cases[label] = {"bearing_stiffness": kb, "tip_stiffness": K.tolist(), "campbell": rows}
    return {
        "description": (
            "Overhung disk: a rigid disk at the free end of a massless (1 kg/m^3) Euler-Bernoulli shaft that "
            "overhangs two supports (z = 0 and z = span; radial springs, no tilt stiffness; 'pinned' = 1e12 "
            "N/m). Closed form: rotor_closed_forms.overhung_disk_whirl with overhang_tip_stiffness. At rest the "
            "forward and backward lists are the same two frequencies; at speed ROSS's modes are sorted by the "
            "sense of their orbit (forward = x -> y, the sense of the spin +z)."
        ),
        "span": span,
        "overhang": overhang,
        "shaft_diameter": d,
        "shaft_material": {**STEEL, "density": 1.0},
        "disk": {"mass": m, "polar_inertia": jp, "diametral_inertia": jd, "outer_diameter": 0.30, "thickness": 0.02},
        "cases": cases,
    }


# --------------------------------------------------------------------------- model files


def fmt(x):
    return repr(float(x)) if not isinstance(x, str) else json.dumps(x)


def flist(xs):
    return "[" + ", ".join(fmt(x) for x in xs) + "]"


def model_file(name, definition, element_size=0.01):
    starts = segment_starts(definition["segments"])

    def diameter_at(z):
        i = min(int(np.searchsorted(starts, z, side="right")) - 1, len(definition["segments"]) - 1)
        return definition["segments"][i]["outer_diameter"]

    lines = [
        f"# {name}: a reference rotor of tests/data/rotor_references.json (written by scripts/rotor_references.py;",
        "# edit the script, not this file). One flexible shaft along z from the origin, no gears, no housing.",
        "",
        "[meta]",
        f"name = {fmt(name)}",
        f"description = {fmt(definition['description'])}",
        'source = "Rotor chosen for the ROSS cross-check; reference numbers from ROSS (see the JSON file)."',
        "",
        "[[shafts]]",
        'name = "rotor"',
        "position = [0.0, 0.0, 0.0]",
        "direction = [0.0, 0.0, 1.0]",
        'material = "steel"',
        "flexible = true",
        'formulation = "linear"',
        "element_order = 2",
        f"element_size = {fmt(element_size)}",
        "modes = 20",
        "modal_damping = 0.0",
        "segments = [",
    ]
    for s in definition["segments"]:
        bore = f", bore = {fmt(s['inner_diameter'])}" if s["inner_diameter"] else ""
        lines.append(f"  {{ length = {fmt(s['length'])}, diameter = {fmt(s['outer_diameter'])}{bore} }},")
    lines.append("]")
    for d in definition["disks"]:
        lines += ["", "[[disks]]", f"name = {fmt(d['name'])}", 'shaft = "rotor"']
        lines.append(f"axial_position = {fmt(d['axial_position'])}")
        geometry = d["geometry"]
        if name == "speed_dependent_bearings" and d.get("geometry_in_model_file", True):
            assert abs(geometry["bore"] - diameter_at(d["axial_position"])) < 1e-12
            lines += [
                f"outer_diameter = {fmt(geometry['outer_diameter'])}",
                f"thickness = {fmt(geometry['thickness'])}",
                'material = "steel"   # bore = the shaft diameter at the seat',
            ]
        else:
            lines += [
                f"mass = {fmt(d['mass'])}",
                f"polar_inertia = {fmt(d['polar_inertia'])}",
                f"diametral_inertia = {fmt(d['diametral_inertia'])}",
            ]
        lines.append(f"hub_length = {fmt(d['hub_length'])}")
    for b in definition["bearings"]:
        bore = diameter_at(b["axial_position"])
        assert abs(bore - b["bore"]) < 1e-12
        lines += [
            "",
            "[[bearings]]",
            f"name = {fmt(b['name'])}",
            'shaft = "rotor"',
            f"axial_position = {fmt(b['axial_position'])}",
            'type = "linear"',
            f"bore = {fmt(bore)}",
            f"outer_diameter = {fmt(round(1.8 * bore, 4))}",
            f"width = {fmt(b['width'])}",
        ]
        if "coefficients" not in b:
            lines += [
                f"kxx = {fmt(b['kxx'])}",
                f"kxy = {fmt(b['kxy'])}",
                f"kyx = {fmt(b['kyx'])}",
                f"kyy = {fmt(b['kyy'])}",
                f"cxx = {fmt(b['cxx'])}",
                f"cxy = {fmt(b['cxy'])}",
                f"cyx = {fmt(b['cyx'])}",
                f"cyy = {fmt(b['cyy'])}",
            ]
        lines += [f"axial_stiffness = {fmt(b['axial_stiffness'])}", f"tilt_stiffness = {fmt(b['tilt_stiffness'])}"]
        if "coefficients" in b:
            lines += ["", "[bearings.coefficients]"]
            lines += [f"{k} = {flist(v)}" for k, v in b["coefficients"].items()]
    lines += [
        "",
        "[drive]",
        'shaft = "rotor"',
        f"speed_rpm = {fmt(SPEEDS_RPM[-1])}",
        "",
        "[load]",
        'shaft = "rotor"',
        "torque = 0.0",
        "",
    ]
    return "\n".join(lines)


def main():
    print("closed-form checks:", flush=True)
    checks = {"uniform_beams": beam_checks(), "jeffcott": jeffcott_checks(), "overhung_disk": overhung_checks()}
    rotors = {name: rotor_references(name, make()) for name, make in ROTORS.items()}
    data = {
        "about": (
            "Independent rotordynamics references computed with ROSS (ross-rotordynamics) by "
            "scripts/rotor_references.py. SI units; frequencies in Hz; speeds in rpm."
        ),
        "ross_version": rs.__version__,
        "conventions": {
            "axes": "shaft along +z from z = 0; x, y = gearbox x, y",
            "spin": "+Omega about +z (x towards y); speed_rpm > 0",
            "whirl": (
                "'forward' = every significantly moving node's orbit turns x -> y (with the spin), "
                "'backward' = all against it, 'planar' = straight-line orbits (|ellipticity| < 0.05), "
                "'mixed' otherwise. ellipticity = amplitude-weighted mean of 2 Im(ux conj(uy)) / "
                "(|ux|^2 + |uy|^2): +1 circular forward, -1 circular backward. whirl_ross = ROSS's own label."
            ),
            "bearing": "force on the shaft F = -K u - C u', K = [[kxx, kxy], [kyx, kyy]], C likewise",
            "frequencies": (
                "wn_hz = |lambda| / 2 pi, wd_hz = Im(lambda) / 2 pi of the eigenvalue lambda of the full "
                "(damped, gyroscopic) system; damping_ratio = -Re(lambda) / |lambda|; log_dec = 2 pi zeta / "
                "sqrt(1 - zeta^2). The 'undamped' variant gives the frequencies without bearing damping."
            ),
            "mode_type": (
                "'lateral', 'axial' or 'torsional' by ROSS's classification of the eigenvector. Torsion is "
                "free-free in ROSS (no torsional support): its modes are listed but are not comparable to a "
                "model whose drive holds the spin."
            ),
            "modes_listed": f"all modes up to max({F_MAX_HZ:g} Hz, the {MIN_LATERAL}th lateral mode), by wn",
        },
        "rotors": rotors,
        "closed_form_checks": checks,
    }
    OUT_JSON.parent.mkdir(parents=True, exist_ok=True)
    OUT_JSON.write_text(json.dumps(data, indent=1) + "\n")
    OUT_TOML.mkdir(parents=True, exist_ok=True)
    for name, make in ROTORS.items():
        (OUT_TOML / f"{name}.toml").write_text(model_file(name, make()))
    print(f"wrote {OUT_JSON} and {len(ROTORS)} model files in {OUT_TOML}")


if __name__ == "__main__":
    main()
