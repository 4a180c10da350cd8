"""The closed-form rotor references against ROSS, and the reference rotors' model files against their definition.

Two independent references for the shaft/disk/bearing model: the textbook solutions of
``tests/rotor_closed_forms.py`` and ROSS 2.3.0 (``ross-rotordynamics``, Timoshenko beam finite elements),
whose numbers ``scripts/rotor_references.py`` wrote to ``tests/data/rotor_references.json`` (ROSS runs in
an environment of its own). Agreement of the two on the same rotor checks both: a wrong root, a wrong
sign of the gyroscopic term, a wrong support stiffness in series, or a ROSS model that is not what the
JSON says it is would show here.
"""

from __future__ import annotations

import doctest
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
import rotor_closed_forms as cf

DATA = Path(__file__).parent / "data"
REF = json.loads((DATA / "rotor_references.json").read_text())
CHECKS = REF["closed_form_checks"]
STEEL = CHECKS["uniform_beams"]["material"]
E, NU, RHO = STEEL["youngs_modulus"], STEEL["poisson_ratio"], STEEL["density"]
G = E / (2.0 * (1.0 + NU))


def test_references_are_from_ross_2_3_0():
    """The JSON states the ROSS version that made it; a regenerated file with another ROSS must be reviewed."""
    assert REF["ross_version"] == "2.3.0"


def test_closed_form_doctests():
    """The hand-checkable examples in the closed-form module hold (each would catch a wrong formula)."""
    result = doctest.testmod(cf)
    assert result.attempted >= 14 and result.failed == 0


@pytest.mark.parametrize("key", sorted(CHECKS["uniform_beams"]["cases"]))
def test_uniform_beam_first_three_bending_modes(key):
    """First three bending frequencies of a uniform shaft, recomputed from the closed forms, match ROSS (120
    Timoshenko or Euler-Bernoulli elements) within 0.05 %.

    Catches a wrong root of cos x cosh x = 1, a wrong Timoshenko frequency equation or boundary
    determinant (Timoshenko differs from Euler-Bernoulli by 0.1-1.6 % on the slender shaft, L/d = 30, and
    by 1.2-12 % on the stocky one, L/d = 10), and the wrong shear coefficient (Hutchinson's instead of
    Cowper's moves the stocky shaft's second and third modes by 0.14-0.28 %).
    """
    case = CHECKS["uniform_beams"]["cases"][key]
    A, second_moment = cf.circular_section(case["diameter"])
    L = case["length"]
    if case["theory"] == "timoshenko":
        kappa = cf.shear_coefficient_cowper(NU)
        assert case["shear_coefficient"] == pytest.approx(kappa, rel=1e-12)
        closed = cf.timoshenko_beam_frequencies(case["ends"], 3, L, E, G, kappa, RHO, A, second_moment)
    elif case["ends"] == "simply-supported":
        closed = [cf.euler_bernoulli_simply_supported(n, L, E, second_moment, RHO * A) for n in (1, 2, 3)]
    else:
        closed = [cf.euler_bernoulli_free_free(n, L, E, second_moment, RHO * A) for n in (1, 2, 3)]
    np.testing.assert_allclose(case["ross_hz"], closed, rtol=5e-4)


def test_timoshenko_closed_forms_agree():
    """The exact simply supported Timoshenko frequency equation and the transfer-matrix roots agree to 1e-9,
    and both lie below Euler-Bernoulli by 1/2 (k r)^2 (1 + E / (kappa G)) within 0.05 % (Timoshenko, Young &
    Weaver 1974, sect. 5.12) for the first mode of a stocky shaft.

    Catches a sign or factor error in either the quadratic frequency equation or the field matrix.
    """
    d, L = 0.05, 0.5
    A, second_moment = cf.circular_section(d)
    kappa = cf.shear_coefficient_cowper(NU)
    exact = [cf.timoshenko_simply_supported(n, L, E, G, kappa, RHO, A, second_moment) for n in (1, 2, 3)]
    roots = cf.timoshenko_beam_frequencies("simply-supported", 3, L, E, G, kappa, RHO, A, second_moment)
    np.testing.assert_allclose(roots, exact, rtol=1e-9)
    eb = cf.euler_bernoulli_simply_supported(1, L, E, second_moment, RHO * A)
    kr2 = (np.pi / L) ** 2 * second_moment / A
    assert exact[0] / eb == pytest.approx(1.0 - 0.5 * kr2 * (1.0 + E / (kappa * G)), abs=5e-4)


@pytest.mark.parametrize("key", sorted(CHECKS["jeffcott"]["cases"]))
def test_jeffcott_rotor(key):
    """Jeffcott rotor (disk at midspan of a light shaft) on rigid, isotropic and anisotropic bearings, at rest
    and at 3000 rpm: closed form within 0.05 % of ROSS, along x and along y.

    Catches bearings added in parallel instead of in series with the shaft (a factor 2-2.6 on the
    flexible cases), one bearing instead of two (-13 to -18 %), x and y swapped in the anisotropic case
    (factor 1.25), and the shear deflection left out of the Timoshenko shaft stiffness (0.27 % for this
    shaft, L/d = 20).
    """
    j = CHECKS["jeffcott"]
    case = j["cases"][key]
    A, second_moment = cf.circular_section(j["shaft_diameter"])
    kga = cf.shear_coefficient_cowper(NU) * G * A if case["theory"] == "timoshenko" else np.inf
    ks = cf.midspan_shaft_stiffness(j["span"], E, second_moment, kga)
    rigid = 1e12  # the JSON's rigid bearings

    def kb(k):
        return np.inf if k >= rigid else k

    closed = cf.jeffcott_frequencies(j["disk"]["mass"], ks, kb(case["bearing_kx"]), kb(case["bearing_ky"]))
    np.testing.assert_allclose(case["ross_hz"], closed, rtol=5e-4)
    if case["bearing_kx"] != case["bearing_ky"]:
        # the mode along x is the one ROSS moves along x: the pair is not matched by frequency alone
        assert case["ross_x_fraction"][0] > 0.99 and case["ross_x_fraction"][1] < 0.01


@pytest.mark.parametrize("label", sorted(CHECKS["overhung_disk"]["cases"]))
def test_overhung_disk_gyroscopic_split(label):
    """Overhung disk on a light shaft over two supports: the forward and backward whirl frequencies of the
    gyroscopic 2-DOF model, recomputed from the closed form, match ROSS within 0.05 % from 0 to 10000 rpm.

    Catches a gyroscopic term of the wrong sign (forward and backward swapped: the tilt pair splits by a
    factor 2.1 on pinned and 3.5 on flexible supports at 10000 rpm), a missing one (no split), ROSS
    spinning the other way than +z (its modes that turn x -> y would be the backward ones), and a wrong
    overhang flexibility.
    """
    o = CHECKS["overhung_disk"]
    case = o["cases"][label]
    A, second_moment = cf.circular_section(o["shaft_diameter"])
    kb = case["bearing_stiffness"]
    supports = (np.inf, np.inf) if kb is None else (kb, kb)
    K = cf.overhang_tip_stiffness(o["span"], o["overhang"], E, second_moment, *supports)
    disk = o["disk"]
    split_seen = 0.0
    for row in case["campbell"]:
        w = row["speed_rpm"] * 2.0 * np.pi / 60.0
        fwd, bwd = cf.overhung_disk_whirl(disk["mass"], disk["diametral_inertia"], disk["polar_inertia"], K, w)
        np.testing.assert_allclose(row["ross_forward_hz"], fwd, rtol=5e-4)
        np.testing.assert_allclose(row["ross_backward_hz"], bwd, rtol=5e-4)
        split_seen = max(split_seen, fwd[1] / bwd[1])
    assert split_seen > 1.5  # the check is sensitive to the gyroscopic term at all


def _toml(name):
    return tomllib.loads((DATA / "rotors" / f"{name}.toml").read_text())


@pytest.mark.parametrize("name", sorted(REF["rotors"]))
def test_model_file_matches_reference_definition(name):
    """The model file of each reference rotor states the rotor the ROSS numbers are for: segments, disks
    (mass and inertias, or a geometry that gives them), bearing stations, widths and coefficients.

    Catches a model file edited by hand (or a script change) that no longer matches the JSON.
    """
    definition = REF["rotors"][name]["definition"]
    model = _toml(name)
    (shaft,) = model["shafts"]
    assert shaft["position"] == [0.0, 0.0, 0.0] and shaft["direction"] == [0.0, 0.0, 1.0]
    assert [(s["length"], s["diameter"], s.get("bore", 0.0)) for s in shaft["segments"]] == [
        (s["length"], s["outer_diameter"], s["inner_diameter"]) for s in definition["segments"]
    ]
    assert len(model["disks"]) == len(definition["disks"])
    for disk, ref in zip(model["disks"], definition["disks"]):
        assert (disk["name"], disk["axial_position"], disk["hub_length"]) == (
            ref["name"],
            ref["axial_position"],
            ref["hub_length"],
        )
        if "mass" in disk:
            got = (disk["mass"], disk["polar_inertia"], disk["diametral_inertia"])
        else:
            g = ref["geometry"]
            assert disk["material"] == "steel" and g["density"] == 7850.0
            got = cf.disk_inertias(disk["outer_diameter"], g["bore"], disk["thickness"], 7850.0)
        np.testing.assert_allclose(got, (ref["mass"], ref["polar_inertia"], ref["diametral_inertia"]), rtol=1e-12)
    keys = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
    for brg, ref in zip(model["bearings"], definition["bearings"], strict=True):
        assert brg["type"] == "linear"
        assert (brg["name"], brg["axial_position"], brg["width"]) == (ref["name"], ref["axial_position"], ref["width"])
        assert (brg["axial_stiffness"], brg["tilt_stiffness"]) == (ref["axial_stiffness"], ref["tilt_stiffness"])
        if "coefficients" in ref:
            assert brg["coefficients"] == ref["coefficients"]
        else:
            assert [brg[k] for k in keys] == [ref[k] for k in keys]
