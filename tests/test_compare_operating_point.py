"""Comparison at an operating point against closed-form steady-state responses.

"Simulation": 2000 rpm, bearing force of a single-DOF system (natural frequency 900 Hz,
zeta 0.03) under the mesh excitation ``100 N cos(21 theta) + 40 N cos(42 theta)`` in its
stationary closed form ``A |T(k Omega)| cos(k theta + arg T)``, plus a housing point
velocity. "Measurement": 2010 rpm (0.5 % faster, within the 2 % tolerance), another
sample rate, stiffness x 1.05^2, excitation -1.5 dB, the force sensor mounted reversed
(sign -1) with a 2 % sensitivity error (calibration 1.02), an accelerometer in g, the
speed from an rpm channel, noise. References are the closed-form amplitude ratios.
"""

import json

import numpy as np
import pytest

from mbs_gearbox.compare import compare_runs, write_report
from mbs_gearbox.measured import write_csv
from mbs_gearbox.measured.units import G_STANDARD
from mbs_gearbox.record import Recorder, run_metadata

ZETA, F0, SHIFT = 0.03, 900.0, 1.05
AMP = {21: 100.0, 42: 40.0}  # N
VEL = {21: 2e-3, 42: 1e-3}  # m/s, housing point velocity amplitudes (simulation)
GAIN_DB, GAIN_ACC_DB = -1.5, 1.0
RPM_SIM, RPM_MEAS = 2000.0, 2010.0
FS_SIM, FS_MEAS, DURATION = 20_000.0, 25_600.0, 2.0


def _T(f, f0):
    r = f / f0
    return (1 + 2j * ZETA * r) / (1 - r**2 + 2j * ZETA * r)


def _force(theta, omega, f0, gain=1.0):
    return 500.0 + gain * sum(
        a * np.abs(_T(k * omega / (2 * np.pi), f0)) * np.cos(k * theta + np.angle(_T(k * omega / (2 * np.pi), f0)))
        for k, a in AMP.items()
    )


MAP = """
[speed]
channel = "n_in"
shaft = "input"

[channels.F_ring]
bearing = "B2"
direction = "Fx"
sign = -1
calibration = 1.02
unit = "N"

[channels.acc_P1]
point = "P1"
direction = "z"
unit = "g"

[compare]
orders = [21, 42]
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("op")
    w = RPM_SIM * np.pi / 30
    t = np.arange(int(DURATION * FS_SIM)) / FS_SIM
    th = w * t
    md = run_metadata(
        "synthetic",
        1 / FS_SIM,
        {"kind": "operating_point", "speed_rpm": RPM_SIM, "torque": 100.0, "duration": DURATION},
    )
    with Recorder().open(d / "sim.mcap", md) as rec:
        rec.add_group("/shaft/input/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/input/speed", t, np.column_stack([th, np.full_like(t, w)]))
        z = np.zeros_like(t)
        for b, f in (("B1", z), ("B2", _force(th, w, F0))):
            rec.add_group(
                f"/bearing/{b}/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N", "N", "N", "N m", "N m", "N m"]
            )
            rec.append(f"/bearing/{b}/force", t, np.column_stack([f, z, z, z, z, z]))
        rec.add_group("/housing/point/P1/velocity", ["vx", "vy", "vz"], ["m/s"] * 3)
        vz = sum(v * np.cos(k * th) for k, v in VEL.items())
        rec.append("/housing/point/P1/velocity", t, np.column_stack([z, z, vz]))

    wm = RPM_MEAS * np.pi / 30
    tm = 0.01 + np.arange(int(1.5 * DURATION * FS_MEAS)) / FS_MEAS
    thm = wm * tm
    rng = np.random.default_rng(3)
    f_true = _force(thm, wm, SHIFT * F0, 10 ** (GAIN_DB / 20)) + 20.0
    f_file = -f_true / 1.02 + rng.normal(0, 0.5, tm.size)
    acc = 10 ** (GAIN_ACC_DB / 20) * sum(-v * k * wm * np.sin(k * thm) for k, v in VEL.items())
    write_csv(
        d / "meas.csv",
        {
            "F_ring": (f_file, "N"),
            "acc_P1": (acc / G_STANDARD + rng.normal(0, 1e-3, tm.size), "g"),
            "n_in": (np.full(tm.size, RPM_MEAS), "rpm"),
        },
        time=tm,
    )
    (d / "map.toml").write_text(MAP)
    return d


def test_operating_point_levels(files):
    res = compare_runs(files / "sim.mcap", files / "meas.csv", files / "map.toml")
    write_report(res, files / "out")
    assert res.mode == "operating_point" and res.warnings == []
    ws, wm = RPM_SIM * np.pi / 30, RPM_MEAS * np.pi / 30
    for k in (21, 42):
        expect = 20 * np.log10(
            10 ** (GAIN_DB / 20) * abs(_T(k * wm / (2 * np.pi), SHIFT * F0)) / abs(_T(k * ws / (2 * np.pi), F0))
        )
        o = res.order("bearing B2 Fx", k)
        # order lines over whole revolutions, noise 0.5 N vs >= 40 N tones: 0.05 dB
        assert o.diff_db == pytest.approx(expect, abs=0.05)
        assert o.level_sim_db == pytest.approx(20 * np.log10(AMP[k] * abs(_T(k * ws / (2 * np.pi), F0))), abs=0.05)
        # acceleration = k Omega x velocity amplitude; the simulated velocity is
        # differentiated numerically (error (w h)^4 / 30 < 0.13 %): 0.05 dB
        a = res.order("point P1 z", k)
        assert a.diff_db == pytest.approx(GAIN_ACC_DB + 20 * np.log10(wm / ws), abs=0.05)
        assert a.level_sim_db == pytest.approx(20 * np.log10(VEL[k] * k * ws / 1e-6), abs=0.05)


def test_operating_point_tone_shift_and_bands(files):
    res = compare_runs(files / "sim.mcap", files / "meas.csv", files / "map.toml")
    written = write_report(res, files / "out2", figures=False)
    s = res.signal("bearing B2 Fx")
    freqs = sorted(p.frequency_sim for p in s.spectral_peaks)
    ws = RPM_SIM / 60
    assert freqs[:2] == pytest.approx([21 * ws, 42 * ws], rel=1e-4)
    for p in s.spectral_peaks:
        # every tone moves with the speed ratio; sub-line interpolation on 0.5 Hz lines
        assert p.shift == pytest.approx(RPM_MEAS / RPM_SIM - 1.0, abs=1e-4)
    # 630 Hz band holds only the order-21 tone (700 / 703.5 Hz, edge 707.9 Hz)
    j = s.band_nominal_hz.index(630.0)
    o21 = res.order("bearing B2 Fx", 21)
    assert s.band_diff_db[j] == pytest.approx(o21.diff_db, abs=0.2)
    data = json.load(open(written["comparison.json"]))
    assert data["mode"] == "operating_point"


def test_operating_points_must_match(files):
    (files / "map_fast.toml").write_text(MAP)
    tm = np.arange(20_000) / FS_MEAS
    write_csv(
        files / "fast.csv",
        {
            "F_ring": (np.cos(700 * tm), "N"),
            "acc_P1": (np.sin(tm * 900), "g"),
            "n_in": (np.full(tm.size, 2100.0), "rpm"),
        },
        time=tm,
    )
    with pytest.raises(ValueError, match=r"operating points differ.*2000\.0 rpm.*2100\.0"):
        compare_runs(files / "sim.mcap", files / "fast.csv", files / "map_fast.toml")


def test_mcap_recording_as_measurement_is_identical(files):
    """A run compared with itself through the MCAP importer: zero differences."""
    (files / "map_self.toml").write_text("""
[speed]
channel = "/shaft/input/speed/speed"
shaft = "input"

[channels."/bearing/B2/force/Fx"]
bearing = "B2"
direction = "Fx"
unit = "N"

[compare]
orders = [21, 42]
""")
    res = compare_runs(files / "sim.mcap", files / "sim.mcap", files / "map_self.toml")
    for k in (21, 42):
        # the measured angle is the integrated speed, the simulated one the recorded
        # angle; both exact here, so only round-off remains
        assert res.order("bearing B2 Fx", k).diff_db == pytest.approx(0.0, abs=1e-6)
    assert all(abs(p.shift) < 1e-9 for p in res.signal("bearing B2 Fx").spectral_peaks)
