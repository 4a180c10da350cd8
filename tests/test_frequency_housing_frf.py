"""FRFs of the housing on its mounts (``frequency.housing_frf``), quick-start model.

References: static equilibrium of the free receiver and the recorded-point kinematics. At a line far
below the first mounted mode the housing moves quasi-statically, so the mount spring forces ``k H x``
must balance a unit bearing load: their resultant equals the applied force, and their moment about the
bearing centre equals the applied moment (Newton-Euler for the whole housing, independent of the mode
shapes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.frequency import linear_model
from mbs_gearbox.frequency.housing_frf import bearing_load_inputs, housing_bearings, housing_frf, housing_node_outputs
from mbs_gearbox.model import load

QUICKSTART = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"


@pytest.fixture(scope="module")
def lm():
    return linear_model(load(QUICKSTART))


def test_unit_bearing_loads_balance_the_mount_forces(lm):
    """Static limit (0.01 Hz): a unit force / moment on each bore is carried by the mounts, resultant
    and moment about the bearing centre both equal to the load (to 1e-6).

    Catches: a wrong sign or axis of the input map (``-B^T``, gearbox -> simulation axes), loads put on
    the wrong bore, moments mapped as forces, a missing mount in ``housing_mounted``."""
    A, labels = bearing_load_inputs(lm, components=("Fx", "Fy", "Fz", "Mx", "My", "Mz"))
    assert labels[:2] == [f"{housing_bearings(lm)[0]}.Fx", f"{housing_bearings(lm)[0]}.Fy"]
    ih = lm.blocks["housing"]
    R = lm.frame.rotation
    X = housing_frf(lm, np.array([0.01]), np.eye(len(ih)), A, quantity="displacement")[0].real
    body = lm.housing
    for i, name in enumerate(housing_bearings(lm)):
        c = np.asarray(body.interfaces[f"bore_{name}"].centre)
        for j in range(6):
            x = X[:, 6 * i + j]
            force, moment = np.zeros(3), np.zeros(3)
            for m in lm.mounts.values():
                f_m = -m.k * (m.H[:, ih] @ x)  # the spring's force on the housing (simulation axes)
                r = np.asarray(body.interfaces[f"mount_{m.name}"].centre) - c
                force += f_m
                moment += np.cross(r, f_m)
            applied = np.eye(6)[j]
            np.testing.assert_allclose(R.T @ force, -applied[:3], atol=1e-6)
            np.testing.assert_allclose(R.T @ moment, -applied[3:], atol=1e-6)


def test_node_outputs_are_the_point_arrays_and_velocity_is_i_omega_displacement(lm):
    """The node map of a measurement point equals the recorded-point arrays of ``surface_arrays``
    (frame part and mode rows; the same kinematics the sensors use), and velocity / acceleration FRFs
    are ``i w`` / ``-w^2`` times the receptance.

    Catches: the rotation term with the wrong sign (``+[r]x``), mode rows of the wrong node, a wrong
    power of ``i w``."""
    arr = lm.surface.arrays
    names = list(arr["point_names"])
    C = housing_node_outputs(lm, [lm.housing.points[n] for n in names])
    ref = np.vstack([np.hstack([arr["point_rigid"][k], arr["point_modes"][k]]) for k in range(len(names))])
    np.testing.assert_allclose(C, ref, atol=1e-12)
    A, _ = bearing_load_inputs(lm)
    f = np.array([150.0, 900.0])
    Hd = housing_frf(lm, f, C, A, "displacement")
    w = 2 * np.pi * f[:, None, None]
    np.testing.assert_allclose(housing_frf(lm, f, C, A, "velocity"), 1j * w * Hd, rtol=1e-12)
    np.testing.assert_allclose(housing_frf(lm, f, C, A, "acceleration"), -(w**2) * Hd, rtol=1e-12)
    with pytest.raises(ValueError, match="quantity must be one of"):
        housing_frf(lm, f, C, A, "jerk")
    with pytest.raises(ValueError, match="not seated in the flexible housing"):
        bearing_load_inputs(lm, bearings=["nope"])
