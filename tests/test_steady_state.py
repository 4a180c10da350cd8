"""Operating points start on their periodic steady state and record only what is steady.

The check is independent of the project's own residual measure: the recorded bearing forces and point
velocities are cut into two halves, each half's one-third-octave band levels (IEC 61260-1 base-10 edges
``1000 * 10^(0.1 x) * 10^(+-0.05)``) are formed here with a plain FFT, and the largest change of any band up
to the solver's maximum frequency, relative to the signal's fluctuation RMS, must be below 1 %. A start-up
transient fails it: the same gearbox started from rest with its load ramped in (the way runs started before)
rings in its 420 Hz housing mode: 93 % in the 50 ms after 20 ms of settling (checked below; measured 0.16 % on
the steady start of the quick start, 0.08 % on the two-stage gearbox).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import load
from mbs_gearbox.record import Run
from mbs_gearbox.simulate.operating_point import run_operating_point

MODELS = Path(__file__).resolve().parents[1] / "models"


def _bands(f_lo: float, f_hi: float) -> list[tuple[float, float]]:
    x = np.arange(-40, 20)
    centre = 1000.0 * 10.0 ** (0.1 * x)
    keep = (centre >= f_lo) & (centre <= f_hi)
    return [(c * 10**-0.05, c * 10**0.05) for c in centre[keep]]


def _half_to_half(t: np.ndarray, x: np.ndarray, f_max: float) -> float:
    """Largest band-level change between the two halves relative to the fluctuation RMS (Hann window)."""
    n = len(t) // 2
    fs = 1.0 / np.median(np.diff(t))
    bands = _bands(4.0 * fs / n, f_max)
    w = np.hanning(n)

    def levels(y: np.ndarray) -> np.ndarray:
        Y = np.fft.rfft((y - y.mean(axis=0)) * w[:, None], axis=0)
        f = np.fft.rfftfreq(n, 1.0 / fs)
        p = np.abs(Y) ** 2 / (np.sum(w**2) * n / 2)  # mean square per line (Parseval with the window's power)
        return np.sqrt(np.array([p[(f >= lo) & (f < hi)].sum(axis=0) for lo, hi in bands]))

    a, b = levels(x[:n]), levels(x[n : 2 * n])
    rms = x[: 2 * n].std(axis=0)
    return float(np.max(np.abs(b - a) / rms))


def _signals(path: Path) -> tuple[np.ndarray, np.ndarray]:
    run = Run(path)
    topics = [t for t in run.topics if t.startswith("/bearing/") or t.startswith("/housing/point/")]
    groups = run.read(topics)
    t = groups[topics[0]].time
    return t, np.hstack([groups[k].values[: len(t), :3] for k in topics])


def test_quickstart_default_operating_point_is_steady(tmp_path):
    """The README's main command: the default operating point of the quick start (2000 rpm, flexible housing,
    50 ms recorded) is steady to 1 % in every band, 350-500 Hz (its 420 Hz housing mode) included."""
    model = load(MODELS / "quickstart.toml")
    r = run_operating_point(model, output=tmp_path / "op.mcap", progress=False)
    assert r.summary["settle"]["settled"] and r.summary["settle"]["residual"] < 0.01
    t, x = _signals(r.output)
    residual = _half_to_half(t, x, model.solver.max_frequency)
    print(f"quick start: half-to-half residual {100 * residual:.3f} %")
    assert residual < 0.01


def test_a_start_from_rest_fails_the_same_check(tmp_path):
    """The check can fail: the quick start started from rest with the load ramped in over 10 ms, recorded from
    20 ms to 70 ms (the previous default: 20 ms of settling), rings far above 1 % (measured 93 %)."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
    from mbs_gearbox.simulate.steady_state import HoldingSink

    class Memory:
        def __init__(self):
            self.d = {}

        def add_group(self, *a):
            pass

        def append(self, topic, t, v):
            self.d.setdefault(topic, []).append((np.asarray(t), np.atleast_2d(v)))

        def flush(self):
            pass

    model = load(MODELS / "quickstart.toml")
    gb = build_gearbox(prepare(model, 100.0, 2000.0), profile=SpeedProfile(2000 * math.pi / 30), load_ramp=0.01)
    mem = Memory()
    hold = HoldingSink(mem)
    sim = Simulation(gb.mbs, IntegratorSettings(step=model.solver.step, progress=False), gb.sensors, hold)
    sim.run(0.02)
    hold.discard()
    sim.run(0.05)
    topics = [k for k in mem.d if k.startswith("/bearing/") or k.startswith("/housing/point/")]
    t = np.concatenate([a for a, _ in mem.d[topics[0]]])
    x = np.hstack([np.vstack([b for _, b in mem.d[k]])[: len(t), :3] for k in topics])
    residual = _half_to_half(t, x, model.solver.max_frequency)
    print(f"quick start from rest: half-to-half residual {100 * residual:.1f} %")
    assert residual > 0.1


@pytest.mark.slow
def test_two_stage_default_operating_point_is_steady(tmp_path):
    """The two-stage gearbox at its default operating point (800 rpm, 60 N m, flexible housing): its two meshes
    repeat together once per countershaft turn (115 ms), so the record is two such turns and each half one;
    every band up to 5 kHz is steady to 1 %."""
    model = load(MODELS / "two_stage_helical.toml")
    period = 60.0 / (800.0 * 28 / 43)
    r = run_operating_point(model, duration=2 * period, output=tmp_path / "op.mcap", progress=False)
    assert r.summary["settle"]["settled"]
    t, x = _signals(r.output)
    residual = _half_to_half(t, x, model.solver.max_frequency)
    print(f"two-stage: half-to-half residual {100 * residual:.3f} %")
    assert residual < 0.01
