"""End-to-end comparison of a synthetic run-up: "simulation" vs "measurement".

Neither run is made from the other's data. Both are the bearing force of a single-DOF
system per direction (mass on the bearing spring, ``m x'' + c x' + k x = F(t)``), driven by
the mesh excitation ``F = 100 N cos(21 theta) + 40 N cos(42 theta)`` of a run-up, and solved
as an ODE with ``scipy.signal.lsim``; the bearing force is ``c x' + k x``. The measurement
has 3 % higher natural frequencies (stiffness x 1.03^2, same damping ratio), 2 dB lower
excitation, another ramp (950 -> 3550 rpm in 21 s after 0.3 s at constant speed instead of
1000 -> 3500 rpm in 20 s, the run-up of Wegerer et al., ISMA 2018, sec. 6.2.1), noise, and
the crosstalk of the strain-gauge ring of Wegerer et al. eq. (1): the raw channels are
``u = K^-1 F`` so that the compensation must recover the forces. The tacho is a 21-tooth
gear (ibid.) seen by an inductive sensor, ``5 V sin(21 theta)``.

Closed-form references: for the force transmissibility
``T(r) = (1 + 2j zeta r) / (1 - r^2 + 2j zeta r)`` the peak magnitude depends on zeta only,
so the peak level difference of every order crossing a resonance is the excitation ratio
(-2 dB), and the resonance frequency ratio is sqrt(1.03^2) = 1.03.
"""

import json
import os

import numpy as np
import pytest
from scipy import signal

from mbs_gearbox.compare import compare_runs, frac, pearson, write_report
from mbs_gearbox.measured import EXAMPLE_RING_MATRIX, write_csv, write_uff
from mbs_gearbox.record import Recorder, run_metadata

FS = 10_000.0  # Hz; order 42 reaches 2450 Hz at 3500 rpm
ZETA = 0.03
F0 = {"Fx": 800.0, "Fy": 1500.0, "Fz": 2000.0}  # Hz, natural frequency per direction
AMP = {21: 100.0, 42: 40.0}  # N
SHIFT = 1.03
GAIN_DB = -2.0
NOISE_MV_V = 0.002  # mV/V on each raw channel (~2.7 N), white
# (direction, order) pairs whose order line crosses the resonance inside the run-up
RESONANT = [("Fx", 21), ("Fx", 42), ("Fy", 42), ("Fz", 42)]

MAP = """
[tacho]
channel = "tacho"
pulses_per_rev = 21
shaft = "input"

[channels.B1_Fx]
bearing = "B1"
direction = "Fx"
unit = "kN"

[channels.B1_Fy]
bearing = "B1"
direction = "Fy"
unit = "kN"

[channels.B1_Fz]
bearing = "B1"
direction = "Fz"
unit = "kN"
"""


def _ramp(rpm0, rpm1, duration, t_pre=0.0):
    t = np.arange(int(round((duration + t_pre) * FS)) + 1) / FS
    w0, w1 = rpm0 * np.pi / 30, rpm1 * np.pi / 30
    tt = np.clip(t - t_pre, 0.0, None)
    alpha = (w1 - w0) / duration
    return t, w0 * t + 0.5 * alpha * tt**2, w0 + alpha * tt


def _bearing_force(t, theta, f0, gain=1.0):
    wn = 2 * np.pi * f0
    sdof = signal.lti([2 * ZETA * wn, wn**2], [1, 2 * ZETA * wn, wn**2])  # m = 1
    u = gain * sum(a * np.cos(k * theta) for k, a in AMP.items())
    return signal.lsim(sdof, u, t)[1]


def _quasi_stationary(direction, order):
    """True when the order sweeps less than a quarter of the half-power bandwidth
    2 zeta f0 within one 8-revolution block at the (measured) resonance, so that the
    order cut follows the stationary |T| closely (block smoothing of the peak < ~0.1 dB)."""
    f_res = SHIFT * F0[direction]
    rev_per_s = f_res / order
    sweep = order * (2600 / 21 / 60) * 8 / rev_per_s  # Hz per block
    return sweep < 0.25 * 2 * ZETA * f_res


def _transmissibility(r):
    return np.abs((1 + 2j * ZETA * r) / (1 - r**2 + 2j * ZETA * r))


def write_simulation(path, t, theta, w, forces, bearing="B1"):
    """A run recorded as docs/recording.md describes it."""
    gearbox = {
        "input_shaft": "input",
        "shafts": {"input": {"ratio": 1.0}, "output": {"ratio": 21 / 50}},
        "meshes": {
            "stage1": {
                "driving_shaft": "input",
                "driven_shaft": "output",
                "z_driving": 21,
                "z_driven": 50,
                "order": 21.0,
            }
        },
        "bearings": {},
    }
    md = run_metadata(
        "synthetic",
        1 / FS,
        {"kind": "runup", "from_rpm": 1000, "to_rpm": 3500, "time": 20.0, "torque": 0.0},
        status="completed",
    )
    with Recorder(block_size=5000).open(path, md) as rec:
        rec.add_metadata("gearbox", {"json": json.dumps(gearbox)})
        rec.add_group("/shaft/input/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/input/speed", t, np.column_stack([theta, w]))
        rec.add_group(
            f"/bearing/{bearing}/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N", "N", "N", "N m", "N m", "N m"]
        )
        z = np.zeros_like(t)
        rec.append(f"/bearing/{bearing}/force", t, np.column_stack([forces["Fx"], forces["Fy"], forces["Fz"], z, z, z]))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("runup")
    t, th, w = _ramp(1000, 3500, 20.0)
    write_simulation(d / "sim.mcap", t, th, w, {k: _bearing_force(t, th, f) for k, f in F0.items()})
    tm, thm, _ = _ramp(950, 3550, 21.0, t_pre=0.3)
    g = 10 ** (GAIN_DB / 20)
    force_kn = np.vstack([_bearing_force(tm, thm, F0[k] * SHIFT, g) for k in F0]) / 1e3
    raw = np.linalg.solve(EXAMPLE_RING_MATRIX, force_kn)  # u = K^-1 F
    raw += np.random.default_rng(7).normal(0.0, NOISE_MV_V, raw.shape)
    (d / "map.toml").write_text(MAP)
    (d / "ring.toml").write_text(
        '[groups.ring_B1]\ninputs = ["SG1", "SG2", "SG3"]\n'
        'outputs = ["B1_Fx", "B1_Fy", "B1_Fz"]\ninput_unit = "mV/V"\noutput_unit = "kN"\n'
        f"matrix = {EXAMPLE_RING_MATRIX.tolist()}\n"
    )
    return {"dir": d, "t": tm, "raw": raw, "tacho": 5.0 * np.sin(21 * thm)}


def _signals(runs, raw=None, tacho=None):
    raw = runs["raw"] if raw is None else raw
    tacho = runs["tacho"] if tacho is None else tacho
    return {"SG1": (raw[0], "mV/V"), "SG2": (raw[1], "mV/V"), "SG3": (raw[2], "mV/V"), "tacho": (tacho, "V")}


def _measured(runs, fmt, name="meas", **kw):
    path = runs["dir"] / f"{name}.{fmt}"
    if not path.exists():
        if fmt == "csv":
            write_csv(path, _signals(runs, **kw), sample_rate=FS, metadata={"test": "synthetic run-up"})
        else:
            write_uff(path, _signals(runs, **kw), FS, binary=True)
    return path


@pytest.fixture(scope="module", params=["csv", "uff"])
def result(request, runs):
    d = runs["dir"]
    res = compare_runs(d / "sim.mcap", _measured(runs, request.param), d / "map.toml", d / "ring.toml")
    return res, write_report(res, d / f"out_{request.param}")


def test_runup_recovers_resonance_shift(result):
    result, _ = result
    r_peak = np.linspace(0.95, 1.05, 100_001)[np.argmax(_transmissibility(np.linspace(0.95, 1.05, 100_001)))]
    for direction, order in RESONANT:
        peaks = result.order(f"bearing B1 {direction}", order).peaks
        assert len(peaks) >= 1, (direction, order)
        p = peaks[0]
        # sweep lag (df/dt)/(zeta w0) <= 0.05 %, parabolic sub-block interpolation on
        # ~5 Hz block spacing << 0.1 %: 0.3 % on the absolute frequency
        assert p.frequency_sim == pytest.approx(F0[direction] * r_peak, rel=3e-3)
        assert p.frequency_meas == pytest.approx(SHIFT * F0[direction] * r_peak, rel=3e-3)
        # the same biases act on both runs: the shift within 0.1 percentage points
        assert p.shift == pytest.approx(SHIFT - 1.0, abs=1e-3)


def test_runup_recovers_level_difference(result):
    result, _ = result
    peak_t = 20 * np.log10(_transmissibility(np.linspace(0.9, 1.1, 200_001)).max())
    for direction, order in RESONANT:
        o = result.order(f"bearing B1 {direction}", order)
        # block smoothing differs between the runs only by the 1 % different sweep rates
        # and the 3 % wider bandwidth, noise is >30 dB below the peaks: 0.3 dB
        assert o.diff_db == pytest.approx(GAIN_DB, abs=0.3)
        # absolute level where the cut is quasi-stationary; lsim holds the input linear between samples, which
        # scales a tone by
        # the first-order-hold response sinc^2(f/fs) (0.18 dB at 800 Hz, 0.7 dB at
        # 1.5 kHz), included in the reference: 0.3 dB
        if _quasi_stationary(direction, order):
            foh = 20 * np.log10(np.sinc(SHIFT * F0[direction] / FS) ** 2)
            assert o.level_meas_db == pytest.approx(20 * np.log10(AMP[order]) + peak_t + GAIN_DB + foh, abs=0.3)


def test_runup_order_cut_correlation_matches_closed_form(result):
    result, _ = result
    lo, hi = result.speed_range_rpm
    rpm = np.linspace(lo, hi, 400)
    for direction, order in RESONANT:
        f = order * rpm / 60
        a_sim = _transmissibility(f / F0[direction])
        a_meas = 10 ** (GAIN_DB / 20) * _transmissibility(f / (SHIFT * F0[direction]))
        o = result.order(f"bearing B1 {direction}", order)
        assert o.pearson_db > 0.95
        if not _quasi_stationary(direction, order):
            continue  # block smoothing widens the peaks: no stationary reference
        # quasi-stationary closed form vs order-tracked cuts: 0.02 on coefficients in
        # [0, 1]
        assert o.frac == pytest.approx(frac(a_sim, a_meas), abs=0.02)
        assert o.pearson_db == pytest.approx(pearson(20 * np.log10(a_sim), 20 * np.log10(a_meas)), abs=0.02)


def test_runup_report_files(result):
    _, files = result
    out = os.path.dirname(files["comparison.json"])
    data = json.load(open(files["comparison.json"]))
    assert data["mode"] == "runup" and data["warnings"] == []
    assert data["orders"] == [21.0, 42.0]  # mesh order of the gearbox record + harmonic
    assert {s["label"] for s in data["signals"]} == {"bearing B1 Fx", "bearing B1 Fy", "bearing B1 Fz"}
    md = open(files["comparison.md"]).read()
    assert "## Warnings" in md and "bearing B1 Fx" in md
    for name in ("order_cuts_bearing_B1_Fx.png", "waterfall_bearing_B1_Fx.png", "bands_bearing_B1_Fx.png"):
        assert os.path.getsize(os.path.join(out, name)) > 10_000


def test_bad_data_flagged_in_report(runs):
    """Tacho dropout, NaNs and a clipped raw channel are warnings in the report; the
    bridged tacho keeps the resonance shift right."""
    raw = runs["raw"].copy()
    t = runs["t"]
    tacho = runs["tacho"].copy()
    drop = (t > 10.0) & (t < 10.02)  # ~20 teeth at 2200 rpm missing
    tacho[drop] = -5.0
    nan_at = (t > 5.0) & (t < 5.001)
    raw[1, nan_at] = np.nan
    clip = 0.9 * raw[2].max()
    raw[2] = np.minimum(raw[2], clip)
    path = _measured(runs, "csv", "bad", raw=raw, tacho=tacho)
    d = runs["dir"]
    with pytest.raises(ValueError, match=r"NaN.*SG2|SG2.*NaN"):
        compare_runs(d / "sim.mcap", path, d / "map.toml", d / "ring.toml")
    res = compare_runs(d / "sim.mcap", path, d / "map.toml", d / "ring.toml", fill_nan="interpolate")
    files = write_report(res, d / "out_bad", figures=False)
    text = " | ".join(res.warnings)
    assert "missing pulses" in text and "10.0" in text
    assert "NaN" in text and "SG2" in text and "5.000" in text
    assert "clipped" in text and "SG3" in text
    md = open(files["comparison.md"]).read()
    assert md.count("- **") == 3
    p = res.order("bearing B1 Fx", 21).peaks[0]
    assert p.shift == pytest.approx(SHIFT - 1.0, abs=1e-3)


def test_channel_mapped_to_missing_bearing(runs):
    d = runs["dir"]
    (d / "map_bad.toml").write_text(MAP.replace('bearing = "B1"\ndirection = "Fy"', 'bearing = "B7"\ndirection = "Fy"'))
    with pytest.raises(ValueError, match=r"B1_Fy.*'B7'.*bearings in the simulation: B1"):
        compare_runs(d / "sim.mcap", _measured(runs, "csv"), d / "map_bad.toml", d / "ring.toml")
