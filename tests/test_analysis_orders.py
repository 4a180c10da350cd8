"""Order tracking against signals whose order content is known in closed form.

A run-up with a linear speed ramp has the closed-form angle
theta(t) = w0 t + alpha t^2 / 2; x = a37 cos(37 theta) + a74 cos(74 theta) holds orders
37 and 74 with amplitudes a37, a74 whatever the speed.
"""

import numpy as np
import pytest

from mbs_gearbox.analysis import angle_from_tacho, campbell, order_cuts, order_spectrum, resample_to_angle, waterfall

RPM = 2 * np.pi / 60.0
FS = 50_000.0  # > 2 x order 74 at 3500 rpm (4.3 kHz) by a factor ~11, like a solver output
T_END = 10.0
W0, W1 = 1000 * RPM, 3500 * RPM
ALPHA = (W1 - W0) / T_END
T = np.arange(int(T_END * FS)) / FS
THETA = W0 * T + 0.5 * ALPHA * T**2


def test_run_up_order_cuts_within_one_percent():
    x = 1.0 * np.cos(37 * THETA) + 0.3 * np.cos(74 * THETA + 0.4)
    oc = order_cuts(T, x, THETA, [37, 74], block_revolutions=8, samples_per_rev=256)
    assert oc.rpm[0] < 1100 and oc.rpm[-1] > 3400  # the whole ramp is covered
    # 1 %: brief's tolerance; error sources are the cubic interpolation (~(w h)^4) and
    # the Hann leakage of the other order, both far smaller
    assert np.max(np.abs(oc.amplitude[:, 0] - 1.0)) < 1e-2
    assert np.max(np.abs(oc.amplitude[:, 1] - 0.3)) < 0.3e-2
    # linear ramp: mean speed over a block equals the speed at its mid time
    t_mid = oc.time
    assert oc.speed == pytest.approx(W0 + ALPHA * t_mid, rel=1e-3)


def test_run_up_order_cut_follows_speed_dependent_amplitude():
    w = W0 + ALPHA * T
    x = (w / W1) * np.cos(37 * THETA)  # amplitude grows with speed
    oc = order_cuts(T, x, THETA, [37], block_revolutions=8)
    # within a block the amplitude changes by <2 %; its block mean (read at the mean
    # speed) is exact to second order, so 1 % holds
    assert np.max(np.abs(oc.amplitude[:, 0] - oc.speed / W1)) < 1e-2


def test_run_up_order_between_lines_interpolated():
    # order 41.3 * 8 revolutions = 330.4 lines: read by window-aware interpolation
    x = 0.5 * np.cos(41.3 * THETA)
    oc = order_cuts(T, x, THETA, [41.3], block_revolutions=8)
    assert np.max(np.abs(oc.amplitude[:, 0] - 0.5)) < 0.5e-2  # 1 % as above


def test_tacho_pulses_give_the_same_order_cuts():
    x = 1.0 * np.cos(37 * THETA) + 0.3 * np.cos(74 * THETA)
    ppr = 60
    # closed-form pulse instants: theta(t_j) = 2 pi j / ppr
    j = np.arange(int(THETA[-1] / (2 * np.pi) * ppr) + 1)
    tj = (-W0 + np.sqrt(W0**2 + 2 * ALPHA * 2 * np.pi * j / ppr)) / ALPHA
    inside = T <= tj[-1]
    ang = angle_from_tacho(tj, ppr, T[inside])
    assert np.max(np.abs(ang - THETA[inside])) < 1e-6  # spline through pulses
    oc = order_cuts(T[inside], x[inside], ang, [37, 74], block_revolutions=8)
    assert np.max(np.abs(oc.amplitude - [1.0, 0.3])) < 1e-2


def test_order_spectrum_steady_speed():
    w = 1500 * RPM
    t = np.arange(int(2.0 * FS)) / FS
    th = w * t
    x = 0.5 * np.cos(3 * th) + 0.2 * np.cos(37 * th) + 0.1 * np.cos(37.25 * th)
    sig = resample_to_angle(t, x, th, samples_per_rev=128)
    s = order_spectrum(sig, window="hann", revolutions=40)
    assert s.resolution == pytest.approx(1 / 40)
    a = dict(zip(np.round(s.frequency, 6), s.amplitude))
    # orders on lines (k * 40 integer): exact amplitude for a line-centred Hann tone
    assert a[3.0] == pytest.approx(0.5, rel=1e-4)
    assert a[37.0] == pytest.approx(0.2, rel=1e-3)
    assert a[37.25] == pytest.approx(0.1, rel=1e-3)


def test_frequency_waterfall_steady_tone():
    t = np.arange(int(1.0 * FS)) / FS
    th = 1200 * RPM * t
    x = 0.7 * np.cos(2 * np.pi * 740.0 * t)
    wf = waterfall(t, x, th, axis="frequency", block_duration=0.1, overlap=0.5)
    assert wf.axis[1] - wf.axis[0] == pytest.approx(10.0)  # 1 / 0.1 s
    k = int(np.argmax(wf.amplitude[0]))
    assert wf.axis[k] == pytest.approx(740.0)
    assert wf.amplitude[:, k] == pytest.approx(0.7, rel=1e-3)
    assert wf.rpm == pytest.approx(1200.0, rel=1e-9)


def test_order_waterfall_axis_is_orders():
    x = np.cos(37 * THETA)
    wf = waterfall(T, x, THETA, axis="order", block_revolutions=4, samples_per_rev=128)
    assert wf.axis[1] == pytest.approx(0.25)
    assert np.all(wf.axis[np.argmax(wf.amplitude, axis=1)] == 37.0)


def test_campbell_crossings_closed_form():
    speed = np.linspace(500, 4000, 50) * RPM
    fn = np.array([800.0, 2500.0, 9000.0])
    c = campbell(speed, [37, 74], fn)
    assert c.order_lines[1] == pytest.approx(74 * speed / (2 * np.pi))
    # crossing where order * rpm / 60 = fn, i.e. rpm = 60 fn / order, if inside range
    expected = sorted((k, m, 60 * f / k) for k in (37, 74) for m, f in enumerate(fn) if 500 <= 60 * f / k <= 4000)
    got = sorted((k, m, w / RPM) for k, m, w, _ in c.crossings)
    assert len(got) == len(expected) == 3
    for (k, m, r), (k2, m2, r2) in zip(got, expected):
        assert (k, m) == (k2, m2) and r == pytest.approx(r2, rel=1e-9)


def test_bad_arguments():
    with pytest.raises(ValueError, match="increasing"):
        resample_to_angle(T[:10], T[:10], -T[:10])
    with pytest.raises(ValueError, match="orders"):
        order_cuts(T, T, THETA, [200], samples_per_rev=256)
