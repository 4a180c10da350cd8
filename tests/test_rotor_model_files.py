"""Rotordynamics through the model file: closed forms within 1 %, ROSS 2.3.0 within 2 %.

Every rotor here is a model file in ``tests/data/rotors/`` read by :func:`mbs_gearbox.model.load`, as a user
writes and reads one; its modes come from the public frequency-domain API
(:func:`~mbs_gearbox.frequency.linear_model.linear_model`, :func:`~mbs_gearbox.frequency.modes.gearbox_modes`,
:func:`~mbs_gearbox.frequency.modes.campbell_diagram`, and once the ``modes`` command of the command line).
The shafts are 3-D solids of quadratic tetrahedra reduced by Hurty-Craig-Bampton, so they follow
Timoshenko's beam theory (shear and rotary inertia), with the shear coefficient of Hutchinson (2001) that
fits a solid cylinder.

References
- the closed forms of ``tests/rotor_closed_forms.py`` (Euler-Bernoulli and exact Timoshenko beams, the
  Jeffcott rotor, the gyroscopic overhung disk), computed here from the definitions in
  ``tests/data/rotor_references.json``, which ``tests/test_rotor_closed_forms.py`` checks against ROSS;
- ROSS 2.3.0 (``ross-rotordynamics``, Timoshenko beam elements) for three multi-disk rotors on anisotropic
  bearings, whose numbers ``scripts/rotor_references.py`` wrote to the same JSON file (ROSS runs in an
  environment of its own).

Mode types (lateral / axial / torsional) and directions (x or y, forward or backward whirl) of the model's
modes come from their shapes (:func:`mode_labels`) and pair them with the references (:func:`pair_modes`).
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import rotor_closed_forms as cf
from scipy.optimize import linear_sum_assignment

from mbs_gearbox.frequency.linear_model import DOF_NAMES, LinearModel, linear_model
from mbs_gearbox.frequency.modes import Modes, campbell_diagram, gearbox_modes
from mbs_gearbox.model import load

DATA = Path(__file__).parent / "data"
ROTORS = DATA / "rotors"
REF = json.loads((DATA / "rotor_references.json").read_text())
CHECKS = REF["closed_form_checks"]
STEEL = CHECKS["uniform_beams"]["material"]
E, NU, RHO = STEEL["youngs_modulus"], STEEL["poisson_ratio"], STEEL["density"]
G = E / (2.0 * (1.0 + NU))
KAPPA = cf.shear_coefficient_hutchinson(NU)
RPM = np.pi / 30.0


@pytest.fixture(scope="module")
def rotors():
    """``rotors(name) -> (model, linear model)`` of ``tests/data/rotors/<name>.toml``, each built once."""
    built: dict[str, tuple] = {}

    def get(name: str):
        if name not in built:
            model = load(ROTORS / f"{name}.toml")
            built[name] = (model, linear_model(model))
        return built[name]

    return get


# --------------------------------------------------------------------------- mode types and pairing


@dataclass(frozen=True)
class ModeLabel:
    """What a mode is: its natural frequency [Hz], type ('lateral', 'axial' or 'torsional'), the share of its
    lateral motion along x (1: a straight-line mode along x, 0: along y) and its whirl ellipticity (+1
    circular forward, i.e. turning x -> y with the spin +z, -1 circular backward, 0 planar), both as ROSS's
    ``x_fraction`` and ``ellipticity`` in the JSON file's conventions."""

    frequency_hz: float
    kind: str
    x_fraction: float
    ellipticity: float


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def mode_labels(lm: LinearModel, shaft: str, modes: Modes, sections: int = 40) -> list[ModeLabel]:
    """Type and direction of each mode of a flexible shaft from its shape.

    The displacement of every kept (surface) node of the shaft's reduced body is ``u_f + phi_f x p + Psi q``
    (frame motion and modal coordinates of the shape); the nodes are cut into ``sections`` slices along the
    axis and each slice's rigid motion ``[u, phi]`` is fitted by least squares. The mode is lateral, axial or
    torsional as the largest of ``sum |ux|^2 + |uy|^2``, ``sum |uz|^2`` and ``sum (r phi_z)^2`` over the
    slices (``r`` the slice's root-mean-square radius): bending moves the sections sideways, axial modes
    along the axis, torsion turns them about it. ``x_fraction = sum |ux|^2 / sum (|ux|^2 + |uy|^2)`` and the
    amplitude-weighted ellipticity ``sum 2 Im(ux conj(uy)) / sum (|ux|^2 + |uy|^2)`` are ROSS's, over the
    slices instead of the beam nodes.
    """
    body = lm.shaft_bodies[shaft]
    p = body.positions
    column = {label: i for i, label in enumerate(lm.labels)}
    nodal = np.zeros((3 * len(p), lm.n))
    for j, dof in enumerate(DOF_NAMES):
        i = column.get(f"{shaft}.{dof}")  # the drive holds the spin: no phz
        if i is None:
            continue
        if j < 3:
            nodal[j::3, i] = 1.0
        else:
            nodal[:, i] = np.cross(np.eye(3)[j - 3], p).ravel()
    for m in range(body.n_modes):
        nodal[:, column[f"{shaft}.q{m}"]] = body.modes[:, m]
    u = (nodal @ modes.shapes).reshape(len(p), 3, -1)
    z = p[:, 2]
    edges = np.linspace(z.min(), z.max(), sections + 1)
    slice_of = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, sections - 1)
    motion = []
    for s in range(sections):
        nodes = np.flatnonzero(slice_of == s)
        centre = np.array([0.0, 0.0, z[nodes].mean()])
        fit = np.vstack([np.hstack([np.eye(3), -_skew(p[i] - centre)]) for i in nodes])
        rigid = np.linalg.lstsq(fit, u[nodes].reshape(3 * len(nodes), -1), rcond=None)[0]
        rigid[3:] *= np.sqrt(np.mean(np.sum(p[nodes, :2] ** 2, axis=1)))
        motion.append(rigid)
    ux, uy, uz, _, _, twist = np.moveaxis(np.array(motion), 1, 0)
    lateral = np.sum(np.abs(ux) ** 2 + np.abs(uy) ** 2, axis=0)
    kinds = np.array(["lateral", "axial", "torsional"])[
        np.argmax([lateral, np.sum(np.abs(uz) ** 2, axis=0), np.sum(np.abs(twist) ** 2, axis=0)], axis=0)
    ]
    x_fraction = np.sum(np.abs(ux) ** 2, axis=0) / lateral
    ellipticity = np.sum(2.0 * np.imag(ux * np.conj(uy)), axis=0) / lateral
    return [
        ModeLabel(float(f), str(k), float(x), float(e))
        for f, k, x, e in zip(modes.frequency_hz, kinds, x_fraction, ellipticity)
    ]


def pair_modes(ours: list[ModeLabel], references: list[ModeLabel]) -> list[tuple[ModeLabel, ModeLabel]]:
    """Pair each reference mode with one of ours of the same type: the assignment (Hungarian method) that
    minimises the sum of ``|f / f_ref - 1| + 0.05 (|dx_fraction| + |dellipticity| / 2)`` over the pairs.

    Frequency decides between distant modes; direction (x or y, forward or backward) between close ones,
    e.g. the two members of a bending pair 1 % apart on nearly isotropic supports. Returns
    ``(ours, reference)`` pairs in the order of the references.
    """
    cost = np.full((len(references), len(ours)), 1e6)
    for i, r in enumerate(references):
        for j, o in enumerate(ours):
            if o.kind == r.kind:
                cost[i, j] = abs(o.frequency_hz / r.frequency_hz - 1.0) + 0.05 * (
                    abs(o.x_fraction - r.x_fraction) + 0.5 * abs(o.ellipticity - r.ellipticity)
                )
    rows, cols = linear_sum_assignment(cost)
    assert np.all(cost[rows, cols] < 1e6), "a reference mode has no model mode of its type"
    return [(ours[j], references[i]) for i, j in sorted(zip(rows, cols))]


def labelled_modes(lm: LinearModel, speed_rpm: float, n: int) -> list[ModeLabel]:
    return mode_labels(lm, "shaft" if "shaft" in lm.shaft_bodies else "rotor", gearbox_modes(lm, speed_rpm * RPM, n))


def lateral(labels: list[ModeLabel], above_hz: float = 0.0) -> list[ModeLabel]:
    return [m for m in labels if m.kind == "lateral" and m.frequency_hz > above_hz]


# --------------------------------------------------------------------------- uniform shafts

BEAMS = {
    f"beam_{size}_{ends.replace('-', '_')}": (size, ends)
    for size in ("slender", "stocky")
    for ends in ("simply-supported", "free-free")
}


def _beam_case(size: str, ends: str, theory: str) -> dict:
    return CHECKS["uniform_beams"]["cases"][f"{size}_{ends.replace('-', '_')}_{theory}"]


def _beam_references(size: str, ends: str) -> tuple[np.ndarray, np.ndarray]:
    """First three bending frequencies [Hz]: exact Timoshenko (Hutchinson's kappa) and Euler-Bernoulli."""
    case = _beam_case(size, ends, "timoshenko")
    A, second_moment = cf.circular_section(case["diameter"])
    L = case["length"]
    timoshenko = cf.timoshenko_beam_frequencies(ends, 3, L, E, G, KAPPA, RHO, A, second_moment)
    if ends == "simply-supported":
        eb = [cf.euler_bernoulli_simply_supported(n, L, E, second_moment, RHO * A) for n in (1, 2, 3)]
    else:
        eb = [cf.euler_bernoulli_free_free(n, L, E, second_moment, RHO * A) for n in (1, 2, 3)]
    return timoshenko, np.asarray(eb)


def _bending_pairs(lm: LinearModel, first_hz: float) -> np.ndarray:
    """(3, 2): the first three bending pairs of a shaft whose first bending mode is near ``first_hz``: the
    lateral modes above half of it (a free-free shaft's rigid-body modes on its suspension lie far below)."""
    modes = lateral(labelled_modes(lm, 0.0, 20), above_hz=first_hz / 2)[:6]
    return np.array([m.frequency_hz for m in modes]).reshape(3, 2)


@pytest.mark.parametrize("name", sorted(BEAMS))
def test_beam_model_file_states_the_reference_beam(name):
    """The beam model files hold the shaft of their JSON case (length, diameter, steel) with a support at
    each end face. Catches a model file edited away from the reference it is checked against."""
    size, ends = BEAMS[name]
    case = _beam_case(size, ends, "timoshenko")
    model = tomllib.loads((ROTORS / f"{name}.toml").read_text())
    (shaft,) = model["shafts"]
    assert shaft["segments"] == [{"length": case["length"], "diameter": case["diameter"]}]
    assert shaft.get("material", "steel") == "steel" and "materials" not in model
    assert sorted(b["axial_position"] for b in model["bearings"]) == [0.0, case["length"]]
    for b in model["bearings"]:
        assert b["tilt_stiffness"] == 0.0
        assert b["radial_stiffness"] == (1e12 if ends == "simply-supported" else 10.0)


@pytest.mark.parametrize("name", sorted(BEAMS))
def test_uniform_shaft_first_three_bending_modes_vs_timoshenko(name, rotors):
    """First three bending pairs (both planes) of a uniform shaft within 1 % of the exact Timoshenko beam
    (transfer-matrix roots, Hutchinson's shear coefficient): slender (L/d = 30) and stocky (L/d = 10),
    simply supported and free-free.

    Measured: slender -0.00..+0.18 %, stocky -0.17..+0.33 % (the stocky free-free third mode highest).
    Catches an Euler-Bernoulli-like solid (no shear or rotary inertia: the stocky shaft 1.2-13 % high),
    linear tetrahedra (13-17 % stiff), a torsion-bending coupling at the seats (it pulled one plane's second
    mode of the pinned stocky shaft 3.4 % low), supports that are not at the ends (a pin 2.5 mm inside
    the end raises the stocky shaft's first mode by 2 %), and too few fixed-interface modes.
    """
    size, ends = BEAMS[name]
    _, lm = rotors(name)
    timoshenko, _ = _beam_references(size, ends)
    pairs = _bending_pairs(lm, timoshenko[0])
    np.testing.assert_allclose(pairs, np.repeat(timoshenko[:, None], 2, axis=1), rtol=0.01)


@pytest.mark.parametrize("ends", ["simply-supported", "free-free"])
def test_slender_shaft_vs_euler_bernoulli(ends, rotors):
    """The slender shaft (L/d = 30) within 1 % of Euler-Bernoulli in the modes where Euler-Bernoulli itself is
    within 1 % of the exact Timoshenko beam (the first two of both supports).

    The third modes lie below Euler-Bernoulli by the shear and rotary-inertia correction of a shaft 30
    diameters long: Timoshenko's theory puts them 1.2 % (pinned) and 1.6 % (free) lower, the model -1.13 %
    and -1.40 %; they are checked against Timoshenko (1 %) in the test above. Measured on the first two:
    pinned -0.13 %, -0.51 %, free -0.28 %, -0.70 %. Catches a wrong flexural rigidity E I or mass per
    length (both enter Euler-Bernoulli alone).
    """
    name = f"beam_slender_{ends.replace('-', '_')}"
    _, lm = rotors(name)
    timoshenko, eb = _beam_references("slender", ends)
    holds = np.abs(timoshenko / eb - 1.0) < 0.01
    assert holds.tolist() == [True, True, False]
    pairs = _bending_pairs(lm, timoshenko[0])
    np.testing.assert_allclose(pairs[holds], np.repeat(eb[holds, None], 2, axis=1), rtol=0.01)


@pytest.mark.parametrize("size", ["slender", "stocky"])
def test_free_free_suspension_is_soft_enough(size, rotors, tmp_path):
    """The 10 N/m springs that hold the free-free shafts raise the first bending mode by less than 0.01 %.

    First-order perturbation: springs ``k`` at both ends add ``k phi(end)^2`` each to the modal stiffness
    of a mode of modal mass ``m <phi^2>``; the free-free end amplitude is twice the root-mean-square one
    (Blevins 1979), so ``df / f = 4 k / (m omega^2)``. The model file with the springs 1000 times stiffer
    (written like the user's, the same reduced body) must show that shift within 10 % (5.2e-3 slender,
    1.6e-4 stocky); the file's own springs then shift it by 1e-3 of that. Catches springs that act
    elsewhere than at the ends or a suspension that reaches the bending modes.
    """
    name = f"beam_{size}_free_free"
    model, lm = rotors(name)
    text = (ROTORS / f"{name}.toml").read_text()
    assert text.count("radial_stiffness = 10.0") == 2
    stiff_file = tmp_path / f"{name}_stiff.toml"
    stiff_file.write_text(text.replace("radial_stiffness = 10.0", "radial_stiffness = 10000.0"))
    stiff = linear_model(load(stiff_file))
    first = _beam_references(size, "free-free")[0][0]
    f_soft = _bending_pairs(lm, first)[0].mean()
    f_stiff = _bending_pairs(stiff, first)[0].mean()
    case = _beam_case(size, "free-free", "timoshenko")
    mass = RHO * cf.circular_section(case["diameter"])[0] * case["length"]
    predicted = 4.0 * (1e4 - 10.0) / (mass * (2.0 * np.pi * f_soft) ** 2)
    assert f_stiff / f_soft - 1.0 == pytest.approx(predicted, rel=0.1)
    assert 4.0 * 10.0 / (mass * (2.0 * np.pi * f_soft) ** 2) < 1e-4


# --------------------------------------------------------------------------- Jeffcott rotor

JEFFCOTT = {"jeffcott_rigid_bearings": "rigid", "jeffcott_flexible_bearings": "anisotropic"}


def _jeffcott_reference(kind: str, kappa_g_area: float) -> tuple[float, float]:
    """Closed-form x and y frequencies [Hz] of the JSON's Jeffcott rotor on ``kind`` bearings."""
    j = CHECKS["jeffcott"]
    case = j["cases"][f"{kind}_timoshenko_0_rpm"]
    second_moment = cf.circular_section(j["shaft_diameter"])[1]
    ks = cf.midspan_shaft_stiffness(j["span"], E, second_moment, kappa_g_area)

    def bearing(k: float) -> float:
        return np.inf if k >= 1e12 else k

    return cf.jeffcott_frequencies(j["disk"]["mass"], ks, bearing(case["bearing_kx"]), bearing(case["bearing_ky"]))


@pytest.mark.parametrize("name", sorted(JEFFCOTT))
def test_jeffcott_model_file_states_the_reference(name):
    """The Jeffcott model files hold the JSON's rotor: span, diameter, a massless (1 kg/m^3) steel, the disk's
    mass and inertias at midspan and the bearing stiffnesses. Catches an edited file."""
    j = CHECKS["jeffcott"]
    case = j["cases"][f"{JEFFCOTT[name]}_timoshenko_0_rpm"]
    model = tomllib.loads((ROTORS / f"{name}.toml").read_text())
    (shaft,) = model["shafts"]
    assert shaft["segments"] == [{"length": j["span"], "diameter": j["shaft_diameter"]}]
    material = model["materials"][shaft["material"]]
    assert material == {"youngs_modulus": E, "poisson_ratio": NU, "density": j["shaft_material"]["density"]}
    (disk,) = model["disks"]
    assert disk["axial_position"] == j["span"] / 2
    for key in ("mass", "polar_inertia", "diametral_inertia"):
        assert disk[key] == j["disk"][key]
    for b in model["bearings"]:
        assert (b["kxx"], b["kyy"]) == (case["bearing_kx"], case["bearing_ky"])
        assert b["tilt_stiffness"] == 0.0


@pytest.mark.parametrize("speed_rpm", [0.0, 3000.0])
@pytest.mark.parametrize("name", sorted(JEFFCOTT))
def test_jeffcott_rotor(name, speed_rpm, rotors):
    """Jeffcott rotor on rigid and on anisotropic flexible bearings, at rest and at 3000 rpm: the first mode
    along x and the first along y within 1 % of ``sqrt(k / m) / 2 pi``, ``k`` the massless shaft's midspan
    stiffness (with its shear deflection, L/d = 20: 0.27 %) in series with the two bearings in parallel;
    the Euler-Bernoulli shaft stiffness is within 1 % as well. The midspan disk does not tilt, so the speed
    does not move them.

    Measured: rigid +0.03 / +0.02 %, anisotropic +0.01 / +0.01 % (Timoshenko). Catches bearings in parallel
    with the shaft instead of in series (a factor 2-2.6 on the flexible case), x and y swapped (1.25), one
    bearing acting instead of two, a disk seat that stiffens the shaft (a rigid 10 mm hub: +2.2 %), and a
    gyroscopic term that moves a non-tilting mode.
    """
    _, lm = rotors(name)
    fx, fy = _jeffcott_reference(
        JEFFCOTT[name], KAPPA * G * cf.circular_section(CHECKS["jeffcott"]["shaft_diameter"])[0]
    )
    fx_eb, fy_eb = _jeffcott_reference(JEFFCOTT[name], np.inf)
    first = lateral(labelled_modes(lm, speed_rpm, 6))[:2]
    along_x = max(first, key=lambda m: m.x_fraction)
    along_y = min(first, key=lambda m: m.x_fraction)
    if JEFFCOTT[name] == "anisotropic":
        assert along_x.x_fraction > 0.99 and along_y.x_fraction < 0.01
    assert along_x.frequency_hz == pytest.approx(fx, rel=0.01)
    assert along_y.frequency_hz == pytest.approx(fy, rel=0.01)
    assert along_x.frequency_hz == pytest.approx(fx_eb, rel=0.01)
    assert along_y.frequency_hz == pytest.approx(fy_eb, rel=0.01)


def test_jeffcott_rotor_through_the_command_line(capsys):
    """``python -m mbs_gearbox.cli modes tests/data/rotors/jeffcott_rigid_bearings.toml --json``, as a user runs
    it: its first two whole-gearbox frequencies are the Jeffcott pair, within 1 % of the closed form.
    Catches a command that reads another speed, system or file than the one given."""
    from mbs_gearbox.cli import main

    assert main(["modes", str(ROTORS / "jeffcott_rigid_bearings.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speed_rpm"] == 3000.0
    fx, _ = _jeffcott_reference("rigid", KAPPA * G * cf.circular_section(CHECKS["jeffcott"]["shaft_diameter"])[0])
    np.testing.assert_allclose(out["whole_gearbox"]["frequency_hz"][:2], [fx, fx], rtol=0.01)


# --------------------------------------------------------------------------- overhung disk

OVERHUNG = {"overhung_disk_pinned": "pinned", "overhung_disk_flexible_bearings": "flexible_bearings"}


def _overhung_tip_stiffness(case: str, kappa_g_area: float | None) -> np.ndarray:
    o = CHECKS["overhung_disk"]
    A, second_moment = cf.circular_section(o["shaft_diameter"])
    kb = o["cases"][case]["bearing_stiffness"]
    supports = (np.inf, np.inf) if kb is None else (kb, kb)
    if kappa_g_area is None:
        return cf.overhang_tip_stiffness(o["span"], o["overhang"], E, second_moment, *supports)
    return cf.overhang_tip_stiffness_timoshenko(o["span"], o["overhang"], E, G, KAPPA, A, second_moment, *supports)


@pytest.mark.parametrize("name", sorted(OVERHUNG))
def test_overhung_model_file_states_the_reference(name):
    """The overhung-disk model files hold the JSON's rotor: supports at 0 and the span, the disk at span +
    overhang, its mass and inertias, a massless steel, the support stiffness. Catches an edited file."""
    o = CHECKS["overhung_disk"]
    kb = o["cases"][OVERHUNG[name]]["bearing_stiffness"]
    model = tomllib.loads((ROTORS / f"{name}.toml").read_text())
    (shaft,) = model["shafts"]
    (segment,) = shaft["segments"]
    (disk,) = model["disks"]
    assert segment["diameter"] == o["shaft_diameter"]
    assert model["materials"][shaft["material"]]["density"] == o["shaft_material"]["density"]
    assert disk["axial_position"] == pytest.approx(o["span"] + o["overhang"], abs=1e-12)
    assert segment["length"] == pytest.approx(disk["axial_position"] + disk["hub_length"] / 2, abs=1e-12)
    for key in ("mass", "polar_inertia", "diametral_inertia"):
        assert disk[key] == o["disk"][key]
    assert sorted(b["axial_position"] for b in model["bearings"]) == [0.0, o["span"]]
    for b in model["bearings"]:
        assert b["radial_stiffness"] == (1e12 if kb is None else kb) and b["tilt_stiffness"] == 0.0


@pytest.mark.parametrize("name", sorted(OVERHUNG))
def test_overhung_disk_forward_and_backward_whirl(name, rotors):
    """Overhung disk on pinned and on flexible supports, 0 to 10000 rpm: the two forward and the two
    backward whirl frequencies (sense from the mode shapes: forward turns x -> y with the spin) within 1 %
    of the gyroscopic two-degree-of-freedom model of the disk on the massless Timoshenko overhang.

    The split is large (the tilt pair 2.1x on pins, 3.5x on springs at 10000 rpm). Measured: pinned
    -0.15..+0.43 %, flexible supports -0.13..+0.38 % (the lower pair highest); Euler-Bernoulli's overhang
    (L/d = 5) is 0.3-1.4 % stiffer. Catches a missing gyroscopic moment of the disk (no split), one of the
    wrong sign or spin sense (forward and backward swapped), the disk's polar and diametral inertia swapped,
    a wrong overhang flexibility, and a rigid bearing seat at the near support (5 mm wide: +1.1 % on the lower pair).
    """
    _, lm = rotors(name)
    o = CHECKS["overhung_disk"]
    disk = o["disk"]
    K = _overhung_tip_stiffness(OVERHUNG[name], KAPPA)
    for row in o["cases"][OVERHUNG[name]]["campbell"]:
        speed = row["speed_rpm"]
        fwd, bwd = cf.overhung_disk_whirl(
            disk["mass"], disk["diametral_inertia"], disk["polar_inertia"], K, speed * RPM
        )
        modes = lateral(labelled_modes(lm, speed, 8))[:4]
        if speed == 0.0:
            np.testing.assert_allclose([m.frequency_hz for m in modes], np.repeat(fwd, 2), rtol=0.01)
            continue
        assert all(abs(m.ellipticity) > 0.95 for m in modes)  # circular whirl on isotropic supports
        forward = [m.frequency_hz for m in modes if m.ellipticity > 0]
        backward = [m.frequency_hz for m in modes if m.ellipticity < 0]
        np.testing.assert_allclose(forward, fwd, rtol=0.01, err_msg=f"forward at {speed:g} rpm")
        np.testing.assert_allclose(backward, bwd, rtol=0.01, err_msg=f"backward at {speed:g} rpm")


# --------------------------------------------------------------------------- ROSS rotors

ROSS_ROTORS = sorted(REF["rotors"])
#: the ROSS variant with the model's physics: rigid seats over every bearing width and disk hub (the model's
#: RBE2 seats) and no gyroscopic moments of the shaft's own mass (the 'linear' shaft formulation)
MATCHING_VARIANT = "rigid_seats_no_shaft_gyroscopics"
#: the same with the disks and bearings attached at one node (no seat stiffening)
POINT_VARIANT = "no_shaft_gyroscopics"
#: the modes compared with MATCHING_VARIANT alone: the first four lateral pairs, whose half-wavelengths are
#: long against the 10-12 mm seats
SEAT_INSENSITIVE_LATERAL = 8
#: ROSS's lateral modes whose orbits are this elliptic or more whirl clearly one way
CLEAR_WHIRL = 0.3


def _ross_modes(name: str, speed_rpm: float, variant: str = MATCHING_VARIANT) -> list[ModeLabel]:
    """ROSS's lateral and axial modes of a rotor at one of its Campbell speeds (its torsion is free-free,
    unlike the model's, whose drive holds the spin). At rest the shaft's gyroscopic moments vanish, so the
    variants without them list no 0 rpm row: their rest is the variant with them."""
    if speed_rpm == 0.0:
        variant = {MATCHING_VARIANT: "rigid_seats", POINT_VARIANT: "reference"}.get(variant, variant)
    (row,) = [r for r in REF["rotors"][name]["variants"][variant]["campbell"] if r["speed_rpm"] == speed_rpm]
    return [
        ModeLabel(m["wn_hz"], m["type"], m["x_fraction"], m["ellipticity"])
        for m in row["modes"]
        if m["type"] != "torsional"
    ]


@dataclass(frozen=True)
class RossCheck:
    """One of ROSS's modes paired with the model's: ``rigid`` and ``point`` are ROSS's frequencies [Hz] with
    rigid and with point seats; ``strict`` says whether the mode is one of the seat-insensitive ones."""

    ours: ModeLabel
    ross: ModeLabel
    point_hz: float
    strict: bool

    @property
    def deviation(self) -> float:
        """Relative deviation from ROSS's rigid-seat frequency."""
        return self.ours.frequency_hz / self.ross.frequency_hz - 1.0

    @property
    def band_deviation(self) -> float:
        """Relative distance from the band between ROSS's rigid- and point-seat frequencies (0 inside)."""
        low, high = sorted((self.ross.frequency_hz, self.point_hz))
        f = self.ours.frequency_hz
        return f / high - 1.0 if f > high else (f / low - 1.0 if f < low else 0.0)


def _checked_against_ross(name: str, lm: LinearModel, speed_rpm: float) -> list[RossCheck]:
    """The model's modes at ``speed_rpm`` paired with ROSS's rigid-seat modes (:func:`pair_modes`), each with
    its point-seat counterpart (paired the same way)."""
    rigid = _ross_modes(name, speed_rpm)
    point = dict((id(r), p) for p, r in pair_modes(_ross_modes(name, speed_rpm, POINT_VARIANT), rigid))
    lateral_rank = {id(r): i for i, r in enumerate(m for m in rigid if m.kind == "lateral")}
    strict = {id(r) for r in rigid if r.kind == "axial" and r.frequency_hz < 1000.0} | {
        i for i, rank in lateral_rank.items() if rank < SEAT_INSENSITIVE_LATERAL
    }
    pairs = pair_modes(labelled_modes(lm, speed_rpm, len(rigid) + 12), rigid)
    return [RossCheck(o, r, point[id(r)].frequency_hz, id(r) in strict) for o, r in pairs]


def _assert_within_ross(checks: list[RossCheck], speed_rpm: float) -> None:
    table = {
        f"{c.ross.frequency_hz:.1f}": (round(100 * c.deviation, 2), round(100 * c.band_deviation, 2)) for c in checks
    }
    assert all(abs(c.deviation) < 0.02 for c in checks if c.strict), (speed_rpm, table)
    assert all(abs(c.band_deviation) < 0.02 for c in checks), (speed_rpm, table)


@pytest.mark.parametrize("name", ROSS_ROTORS)
def test_ross_rotor_at_rest(name, rotors):
    """The three ROSS rotors at rest (two disks on orthotropic bearings; a stepped shaft with an overhung and
    two inner disks on cross-coupled, damped bearings; two disks on speed-dependent bearings), against ROSS
    2.3.0, each of ROSS's modes paired with the model's of the same type and direction: the first four
    lateral pairs and the axial modes below 1000 Hz within 2 % of ROSS's rigid-seat picture, every lateral
    and axial mode ROSS lists (up to 3000 Hz, 13-18 modes) within 2 % of the band between its rigid- and
    point-seat pictures, and the straight-line modes in the same plane.

    The model's disks and bearings sit on RBE2 (rigid) seats over the hub length and bearing width.
    ROSS's ``rigid_seats_no_shaft_gyroscopics`` variant makes the beam 1000 times stiffer there (and drops
    the gyroscopics of the shaft's mass, which the model's 'linear' shafts omit: 0.08 % at most); its
    ``no_shaft_gyroscopics`` and ``reference`` variants attach disks and bearings at one node. A rigid ring
    on the surface of a 3-D shaft stiffens it less than a beam made rigid over the ring's length (the core
    under a 10 mm ring on a 65 mm shaft is not held), and the more so the shorter the mode's half-wavelength:
    measured at rest, the first four lateral pairs are -1.6..+0.7 % from the rigid-seat picture and
    0.5-2.2 % above the point one (the first axial mode within 0.1 % of both); the higher modes (1050-2900 Hz)
    lie 0.9-3.9 % below the rigid-seat picture and 0.4-4.2 % above the point one, all inside the band but for
    0.71 % above it (the speed-dependent rotor's 413 Hz mode, a strict one). Catches a wrong bearing
    orientation (x and y swapped), cross-coupled terms of the wrong sign, missing disk inertias, and the seat
    torsion-bending coupling of uneven marker weights.
    """
    assert REF["ross_version"] == "2.3.0"
    _, lm = rotors(name)
    checks = _checked_against_ross(name, lm, 0.0)
    _assert_within_ross(checks, 0.0)
    for c in checks:
        if c.ross.kind == "lateral" and abs(c.ross.x_fraction - 0.5) > 0.45:
            assert abs(c.ours.x_fraction - c.ross.x_fraction) < 0.1, (c.ours, c.ross)


@pytest.mark.parametrize("name", ROSS_ROTORS)
def test_ross_campbell_diagram(name, rotors):
    """The Campbell diagram of each ROSS rotor, 1000 to 6000 rpm in 1000 rpm steps (the speed-dependent
    bearings' table speeds: ROSS interpolates its tables by cubic splines, the model linearly, so only
    there do both see the same coefficients): ROSS 2.3.0's modes within 2 % as in
    :func:`test_ross_rotor_at_rest` at every speed, each clearly whirling mode (ROSS's |ellipticity| > 0.3)
    turning the same way, and the lines of :func:`campbell_diagram` through the paired frequencies.

    The speed moves modes by up to -2.5..+5 % (gyroscopics) on the disk rotors and by +30..+100 % (the
    bearing tables) on the third. Measured over 1000-6000 rpm: the strictly compared modes -1.85..+0.96 %
    from the rigid-seat picture, the others -3.9..-0.9 %, at most 0.96 % outside the band. Catches a
    gyroscopic term of the wrong sign or missing (the whirl senses reversed, the split absent), bearing
    tables read at the wrong speed or not at all, and a spin sense opposite to ROSS's.
    """
    _, lm = rotors(name)
    speeds = [r["speed_rpm"] for r in REF["rotors"][name]["variants"][MATCHING_VARIANT]["campbell"]]
    assert speeds == [1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0]
    lines = campbell_diagram(lm, np.array(speeds), n=40).natural_frequencies
    for column, speed in enumerate(speeds):
        checks = _checked_against_ross(name, lm, speed)
        _assert_within_ross(checks, speed)
        for c in checks:
            if c.ross.kind == "lateral" and abs(c.ross.ellipticity) > CLEAR_WHIRL:
                assert np.sign(c.ours.ellipticity) == np.sign(c.ross.ellipticity), (speed, c)
            f = c.ours.frequency_hz
            assert np.min(np.abs(lines[:, column] - f)) < 1e-9 * f
