"""Computed order tracking, order spectra, order cuts, waterfalls and Campbell data.

Order tracking resamples a signal from the time grid onto a uniform grid of the shaft
angle (``samples_per_rev`` points per revolution), using cubic interpolation both for the
instant at which each grid angle is reached and for the signal value at that instant. In
the angle domain an order ``k`` (``x = a cos(k theta)``) is a fixed-"frequency" line at
``k`` cycles per revolution whatever the speed, so an FFT over whole revolutions puts it
exactly on a line.

Aliasing: content above order ``samples_per_rev / 2`` folds back; choose
``samples_per_rev`` above twice the highest order present (low-pass the signal first if
that is not possible).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .spectra import Spectrum, amplitude_spectrum, get_window, interpolate_peak

TWO_PI = 2.0 * np.pi


def angle_from_tacho(pulse_times: np.ndarray, pulses_per_rev: int, t: np.ndarray) -> np.ndarray:
    """Shaft angle [rad] at times ``t`` from tacho pulse times.

    Pulse ``j`` is taken at angle ``2 pi j / pulses_per_rev``; the angle between pulses is
    a cubic spline through them. ``t`` must lie within the first and last pulse.
    """
    pulse_times = np.asarray(pulse_times, dtype=float)
    if pulses_per_rev < 1:
        raise ValueError(f"pulses_per_rev must be >= 1, got {pulses_per_rev}")
    if pulse_times.size < 4 or np.any(np.diff(pulse_times) <= 0):
        raise ValueError("pulse_times must hold >= 4 strictly increasing times")
    t = np.asarray(t, dtype=float)
    if t.min() < pulse_times[0] or t.max() > pulse_times[-1]:
        raise ValueError("t must lie within [pulse_times[0], pulse_times[-1]]")
    angles = TWO_PI * np.arange(pulse_times.size) / pulses_per_rev
    return CubicSpline(pulse_times, angles)(t)


@dataclass(frozen=True)
class AngleSignal:
    """Signal resampled onto a uniform shaft-angle grid.

    Attributes
    ----------
    angle : ndarray, shape (n,)
        Angle grid [rad], spacing ``2 pi / samples_per_rev``.
    time : ndarray, shape (n,)
        Instants at which the grid angles were reached [s].
    values : ndarray, shape (n, ...)
    samples_per_rev : int
    """

    angle: np.ndarray
    time: np.ndarray
    values: np.ndarray
    samples_per_rev: int


def resample_to_angle(t: np.ndarray, x: np.ndarray, angle: np.ndarray, samples_per_rev: int = 256) -> AngleSignal:
    """Resample ``x(t)`` onto a uniform grid of the (strictly increasing) shaft angle.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s].
    x : ndarray, shape (n, ...)
    angle : ndarray, shape (n,)
        Shaft angle at ``t`` [rad], strictly increasing (use ``angle_from_tacho`` for
        tacho pulses).
    samples_per_rev : int

    Returns
    -------
    AngleSignal
        Grid from the first angle on, a whole number of grid steps.
    """
    t = np.asarray(t, dtype=float)
    angle = np.asarray(angle, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or angle.shape != t.shape or x.shape[0] != t.shape[0]:
        raise ValueError(f"t {t.shape}, angle {angle.shape} and x {x.shape} must share their first dimension")
    if np.any(np.diff(angle) <= 0):
        raise ValueError("angle must be strictly increasing (shaft turning one way)")
    if samples_per_rev < 4:
        raise ValueError(f"samples_per_rev must be >= 4, got {samples_per_rev}")
    step = TWO_PI / samples_per_rev
    grid = angle[0] + step * np.arange(int(np.floor((angle[-1] - angle[0]) / step)) + 1)
    t_grid = CubicSpline(angle, t)(grid)
    t_grid = np.clip(t_grid, t[0], t[-1])  # spline round-off at the ends
    return AngleSignal(grid, t_grid, CubicSpline(t, x, axis=0)(t_grid), samples_per_rev)


def order_spectrum(
    sig: AngleSignal, window: str | tuple = "hann", scaling: str = "peak", revolutions: int | None = None
) -> Spectrum:
    """Order spectrum over whole revolutions of an angle-domain signal.

    Parameters
    ----------
    sig : AngleSignal
    window : str or tuple
    scaling : {"peak", "rms"}
    revolutions : int, optional
        Number of whole revolutions to use from the start (default: all available).

    Returns
    -------
    Spectrum
        ``frequency`` holds orders [-] (resolution ``1 / revolutions``); ``enbw`` is in
        orders.
    """
    available = (sig.values.shape[0]) // sig.samples_per_rev
    revolutions = available if revolutions is None else int(revolutions)
    if not 1 <= revolutions <= available:
        raise ValueError(f"revolutions must be in 1..{available}, got {revolutions}")
    n = revolutions * sig.samples_per_rev
    return amplitude_spectrum(sig.values[:n], float(sig.samples_per_rev), window, scaling)


@dataclass(frozen=True)
class Waterfall:
    """Spectra of successive blocks of a run-up.

    Attributes
    ----------
    speed : ndarray, shape (n_blocks,)
        Mean shaft speed of each block [rad/s].
    time : ndarray, shape (n_blocks,)
        Block centre times [s].
    axis : ndarray, shape (n_lines,)
        Frequency [Hz] or order [-], see ``axis_name``.
    amplitude : ndarray, shape (n_blocks, n_lines)
        Peak or RMS amplitude (``scaling``).
    axis_name : str
        "frequency" or "order".
    scaling : str
    """

    speed: np.ndarray
    time: np.ndarray
    axis: np.ndarray
    amplitude: np.ndarray
    axis_name: str
    scaling: str

    @property
    def rpm(self) -> np.ndarray:
        """Block speeds in rev/min (display unit)."""
        return self.speed * 60.0 / TWO_PI


def _blocks(n: int, size: int, overlap: float) -> list[int]:
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    if size > n:
        raise ValueError(f"block of {size} samples longer than the signal ({n})")
    hop = max(1, int(round(size * (1.0 - overlap))))
    return list(range(0, n - size + 1, hop))


def _order_blocks(
    t: np.ndarray,
    x: np.ndarray,
    angle: np.ndarray,
    block_revolutions: int,
    samples_per_rev: int,
    overlap: float,
    window: str | tuple,
    scaling: str,
) -> tuple[list[float], list[tuple[float, float]], list[Spectrum]]:
    """Order spectra of successive angle-domain blocks of whole revolutions."""
    if block_revolutions < 1:
        raise ValueError(f"block_revolutions must be >= 1, got {block_revolutions}")
    sig = resample_to_angle(t, x, angle, samples_per_rev)
    size = block_revolutions * samples_per_rev
    starts = _blocks(sig.values.shape[0], size, overlap)
    spectra = [amplitude_spectrum(sig.values[s : s + size], float(samples_per_rev), window, scaling) for s in starts]
    tb = [(sig.time[s], sig.time[s + size - 1]) for s in starts]
    span = (size - 1) * TWO_PI / samples_per_rev
    return [span / (b - a) for a, b in tb], tb, spectra


def waterfall(
    t: np.ndarray,
    x: np.ndarray,
    angle: np.ndarray,
    axis: str = "order",
    block_revolutions: int = 8,
    block_duration: float | None = None,
    samples_per_rev: int = 256,
    overlap: float = 0.5,
    window: str | tuple = "hann",
    scaling: str = "peak",
) -> Waterfall:
    """Waterfall (spectrum vs speed) on an order or a frequency axis.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s] (uniform for ``axis="frequency"``).
    x : ndarray, shape (n,)
    angle : ndarray, shape (n,)
        Shaft angle [rad], strictly increasing.
    axis : {"order", "frequency"}
        "order": angle-domain blocks of ``block_revolutions`` whole revolutions
        (order resolution ``1 / block_revolutions``); "frequency": time blocks of
        ``block_duration`` seconds (resolution ``1 / block_duration``).
    block_revolutions : int
    block_duration : float, optional
        Needed for ``axis="frequency"``.
    samples_per_rev : int
    overlap : float
        Block overlap fraction.
    window : str or tuple
    scaling : {"peak", "rms"}
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    angle = np.asarray(angle, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"x must be 1-D, got shape {x.shape}")
    if axis == "order":
        speed, tb, spectra = _order_blocks(t, x, angle, block_revolutions, samples_per_rev, overlap, window, scaling)
    elif axis == "frequency":
        if block_duration is None or block_duration <= 0:
            raise ValueError("block_duration [s] > 0 is needed for axis='frequency'")
        fs = (t.size - 1) / (t[-1] - t[0])
        size = int(round(block_duration * fs))
        starts = _blocks(t.size, size, overlap)
        spectra = [amplitude_spectrum(x[s : s + size], fs, window, scaling) for s in starts]
        tb = [(t[s], t[s + size - 1]) for s in starts]
        speed = [(angle[s + size - 1] - angle[s]) / (t[s + size - 1] - t[s]) for s in starts]
    else:
        raise ValueError(f"axis must be 'order' or 'frequency', got {axis!r}")
    return Waterfall(
        np.array(speed),
        np.array([0.5 * (a + b) for a, b in tb]),
        spectra[0].frequency,
        np.array([np.abs(s.values) for s in spectra]),
        axis,
        scaling,
    )


@dataclass(frozen=True)
class OrderCuts:
    """Order amplitudes vs speed.

    Attributes
    ----------
    orders : ndarray, shape (n_orders,)
    speed : ndarray, shape (n_blocks,)
        Mean speed of each block [rad/s].
    time : ndarray, shape (n_blocks,)
    amplitude : ndarray, shape (n_blocks, n_orders)
    scaling : str
    """

    orders: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    amplitude: np.ndarray
    scaling: str

    @property
    def rpm(self) -> np.ndarray:
        """Block speeds in rev/min (display unit)."""
        return self.speed * 60.0 / TWO_PI


def order_cuts(
    t: np.ndarray,
    x: np.ndarray,
    angle: np.ndarray,
    orders: np.ndarray,
    block_revolutions: int = 8,
    samples_per_rev: int = 256,
    overlap: float = 0.5,
    window: str | tuple = "hann",
    scaling: str = "peak",
) -> OrderCuts:
    """Order cuts over a run-up from short angle-domain blocks.

    Each block holds ``block_revolutions`` whole revolutions; an order with
    ``order * block_revolutions`` integer sits on a line and is read there, other orders
    are interpolated with the window's own response (:func:`interpolate_peak`).

    Parameters
    ----------
    t, x, angle : ndarray, shape (n,)
        Times [s], signal, shaft angle [rad] (strictly increasing).
    orders : array_like
    block_revolutions, samples_per_rev, overlap, window, scaling
        As in :func:`waterfall`.
    """
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    if np.any(orders <= 0) or np.any(orders >= samples_per_rev / 2):
        raise ValueError(f"orders must be in (0, samples_per_rev/2 = {samples_per_rev / 2})")
    t = np.asarray(t, dtype=float)
    if np.ndim(x) != 1:
        raise ValueError(f"x must be 1-D, got shape {np.shape(x)}")
    speed, tb, spectra = _order_blocks(
        t, np.asarray(x, dtype=float), angle, block_revolutions, samples_per_rev, overlap, window, scaling
    )
    lines = orders * block_revolutions
    size = block_revolutions * samples_per_rev
    amp = np.empty((len(spectra), orders.size))
    for j, k in enumerate(orders):
        if abs(lines[j] - round(lines[j])) < 1e-9:
            amp[:, j] = [abs(s.values[int(round(lines[j]))]) for s in spectra]
        else:
            amp[:, j] = [interpolate_peak(s, k, size)[0] for s in spectra]
    return OrderCuts(orders, np.array(speed), np.array([0.5 * (a + b) for a, b in tb]), amp, scaling)


@dataclass(frozen=True)
class CampbellData:
    """Campbell diagram data.

    Attributes
    ----------
    speed : ndarray, shape (n_speeds,)
        Shaft speeds [rad/s].
    orders : ndarray, shape (n_orders,)
    order_lines : ndarray, shape (n_orders, n_speeds)
        Excitation frequencies ``order * speed / 2 pi`` [Hz].
    natural_frequencies : ndarray, shape (n_modes,) or (n_modes, n_speeds)
        [Hz]; a 2-D array gives speed-dependent frequencies.
    crossings : list of tuple
        ``(order, mode index, speed [rad/s], frequency [Hz])`` where an order line meets
        a natural frequency inside the speed range (linear interpolation between speeds).
    """

    speed: np.ndarray
    orders: np.ndarray
    order_lines: np.ndarray
    natural_frequencies: np.ndarray
    crossings: list[tuple[float, int, float, float]]


def campbell(speed: np.ndarray, orders: np.ndarray, natural_frequencies: np.ndarray) -> CampbellData:
    """Order lines and their crossings with natural frequencies.

    Examples
    --------
    >>> c = campbell(np.linspace(100.0, 400.0, 4), [37.0], [1500.0])
    >>> k, mode, w, f = c.crossings[0]
    >>> round(w * 37 / (2 * np.pi), 6)
    1500.0
    """
    speed = np.asarray(speed, dtype=float)
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    fn = np.asarray(natural_frequencies, dtype=float)
    if speed.ndim != 1 or speed.size < 2 or np.any(np.diff(speed) <= 0):
        raise ValueError("speed must be a strictly increasing 1-D array of >= 2 values")
    fn2 = np.broadcast_to(fn[:, None], (fn.size, speed.size)) if fn.ndim == 1 else fn
    if fn2.shape[1] != speed.size:
        raise ValueError(f"natural_frequencies must be (n_modes,) or (n_modes, {speed.size}), got {fn.shape}")
    lines = orders[:, None] * speed[None, :] / TWO_PI
    crossings = []
    for i, k in enumerate(orders):
        for m in range(fn2.shape[0]):
            d = lines[i] - fn2[m]
            # a crossing lies in [speed_j, speed_j+1) or exactly at the last speed
            hits = np.flatnonzero((d[:-1] == 0) | (d[:-1] * d[1:] < 0))
            for j in hits:
                s = d[j] / (d[j] - d[j + 1])
                w = speed[j] + s * (speed[j + 1] - speed[j])
                crossings.append((float(k), m, float(w), float(k * w / TWO_PI)))
            if d[-1] == 0:
                crossings.append((float(k), m, float(speed[-1]), float(fn2[m, -1])))
    return CampbellData(speed, orders, lines, fn, crossings)


# -- rpm-step order tracking -------------------------------------------------------------
#: Largest relative speed change across one block of :func:`rpm_step_blocks`: half the half-power width
#: ``2 zeta`` of a resonance with ``zeta = 2 %`` damping, so that a block does not flatten such a peak.
MAX_SPEED_CHANGE = 0.02
#: Lines between DC and the lowest order a block must resolve (a Hann main lobe is 2 lines wide each side).
MIN_ORDER_LINES = 2.0


@dataclass(frozen=True)
class RpmBlocks:
    """Time blocks of a run-up, one per rpm step (as test software's rpm-step order tracking).

    Attributes
    ----------
    start, stop : ndarray of int, shape (n_blocks,)
        Sample index range ``[start, stop)`` of each block.
    speed : ndarray, shape (n_blocks,)
        Mean speed of each block (angle travelled / its duration) [rad/s].
    time : ndarray, shape (n_blocks,)
        Block centre times [s].
    rpm_step : float
        Spacing of the block centres [rpm].
    speed_change : ndarray, shape (n_blocks,)
        Relative speed change across each block [-].
    resolution : ndarray, shape (n_blocks,)
        Order resolution ``1 / revolutions`` of each block [-].
    warnings : tuple of str
        Why the blocks fall short of the stated resolution (empty when they do not).
    """

    start: np.ndarray
    stop: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    rpm_step: float
    speed_change: np.ndarray
    resolution: np.ndarray
    warnings: tuple[str, ...] = ()

    @property
    def rpm(self) -> np.ndarray:
        """Block speeds in rev/min."""
        return self.speed * 60.0 / TWO_PI

    def __len__(self) -> int:
        return int(self.start.size)


def rpm_step_blocks(
    t: np.ndarray,
    angle: np.ndarray,
    lowest_order: float,
    rpm_step: float = 25.0,
    min_points: int = 50,
    max_revolutions: float = 8.0,
    max_speed_change: float = MAX_SPEED_CHANGE,
) -> RpmBlocks:
    """Blocks of a run-up centred at regular speed steps, their length adapted to the ramp.

    The block centres lie ``rpm_step`` apart, or closer so that the run gives at least ``min_points``.
    Each block lasts as long as the ramp allows: at most ``max_revolutions`` revolutions and at most a
    relative speed change of ``max_speed_change`` across it. The stated resolution is that the block
    resolves ``lowest_order`` ``MIN_ORDER_LINES`` lines from DC (``revolutions >= 2 / lowest_order``);
    blocks that cannot are kept, and :attr:`RpmBlocks.warnings` says where and why.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Uniform sample times [s].
    angle : ndarray, shape (n,)
        Shaft angle [rad] (a run-up or run-down: the speed is monotonic).
    lowest_order : float
        The lowest order the blocks must resolve (e.g. the lowest mesh order).
    rpm_step : float
        Nominal speed step between block centres [rpm].
    min_points : int
        Least number of blocks over the run.
    max_revolutions : float
        Longest block [revolutions]: the order resolution wanted where the ramp allows it.
    max_speed_change : float
        Largest relative speed change across a block.

    Examples
    --------
    >>> t = np.arange(0, 1.0, 1e-4)
    >>> w0, a = 1000 * TWO_PI / 60, 2000 * TWO_PI / 60  # 1000 -> 3000 rpm in 1 s
    >>> b = rpm_step_blocks(t, w0 * t + a * t**2 / 2, lowest_order=28.0)
    >>> len(b) >= 50, bool(np.all(b.speed_change < 0.021)), b.warnings
    (True, True, ())
    """
    t = np.asarray(t, dtype=float)
    angle = np.asarray(angle, dtype=float)
    if t.ndim != 1 or angle.shape != t.shape or t.size < 8:
        raise ValueError(f"t {t.shape} and angle {angle.shape} must be 1-D of the same length >= 8")
    if rpm_step <= 0 or min_points < 1 or max_revolutions <= 0 or not 0 < max_speed_change < 1 or lowest_order <= 0:
        raise ValueError(
            "rpm_step, min_points, max_revolutions and lowest_order must be > 0 and max_speed_change in (0, 1), got "
            f"{rpm_step}, {min_points}, {max_revolutions}, {lowest_order}, {max_speed_change}"
        )
    dt = (t[-1] - t[0]) / (t.size - 1)
    speed = np.gradient(angle, t)
    if np.any(speed <= 0):
        raise ValueError("the shaft must turn one way with speed > 0 throughout")
    rpm = speed * 60.0 / TWO_PI
    rising = rpm[-1] >= rpm[0]
    mono = np.maximum.accumulate(rpm) if rising else np.minimum.accumulate(rpm)
    ramp = abs(rpm[-1] - rpm[0]) / (t[-1] - t[0])  # [rpm/s]

    def length(n_rpm: np.ndarray) -> np.ndarray:
        """Block duration [s] at speed ``n_rpm``: revolutions and speed-change limits."""
        by_rev = max_revolutions * 60.0 / n_rpm
        by_ramp = max_speed_change * n_rpm / ramp if ramp > 0 else np.inf
        return np.minimum(by_rev, by_ramp)

    # the centres whose whole block fits inside the record
    t_of = (lambda n: np.interp(n, mono, t)) if rising else (lambda n: np.interp(-n, -mono, t))
    lo, hi = (rpm[0], rpm[-1]) if rising else (rpm[-1], rpm[0])
    grid = np.linspace(lo, hi, 2001)
    tc = t_of(grid)
    half = 0.5 * length(grid)
    inside = (tc - half >= t[0]) & (tc + half <= t[-1])
    warnings: list[str] = []
    if not inside.any():
        warnings.append(
            f"the record ({t[-1] - t[0]:.3g} s) is shorter than one block of the stated resolution "
            f"({2 * half.min():.3g} s): no order cut"
        )
        e = np.zeros(0)
        return RpmBlocks(e.astype(int), e.astype(int), e, e, float(rpm_step), e, e, tuple(warnings))
    n0, n1 = grid[inside][0], grid[inside][-1]
    span = n1 - n0
    step = min(rpm_step, span / max(min_points - 1, 1)) if span > 0 else rpm_step
    centres = n0 + step * np.arange(int(np.floor(span / step + 1e-9)) + 1) if span > 0 else np.array([n0])
    if not rising:
        centres = centres[::-1]
    tcs = t_of(centres)
    halves = 0.5 * length(centres)
    start = np.clip(np.round((tcs - halves - t[0]) / dt).astype(int), 0, t.size - 2)
    stop = np.clip(np.round((tcs + halves - t[0]) / dt).astype(int) + 1, start + 2, t.size)
    dur = t[stop - 1] - t[start]
    revs = (angle[stop - 1] - angle[start]) / TWO_PI
    w = revs * TWO_PI / dur
    change = np.abs(speed[stop - 1] - speed[start]) / w
    resolution = 1.0 / revs
    short = revs * lowest_order < MIN_ORDER_LINES
    if short.any():
        where = centres[short]
        warnings.append(
            f"the ramp ({ramp:.4g} rpm/s) is too fast for the stated resolution: between {where.min():.0f} and "
            f"{where.max():.0f} rpm a block spanning at most {100 * max_speed_change:g} % of the speed holds "
            f"{revs[short].min():.3g} revolutions, fewer than {MIN_ORDER_LINES:g} / order {lowest_order:g} "
            f"(order {lowest_order:g} lies {revs[short].min() * lowest_order:.2g} lines from DC)"
        )
    return RpmBlocks(start, stop, w, 0.5 * (t[start] + t[stop - 1]), float(step), change, resolution, tuple(warnings))


def block_spectra(x: np.ndarray, blocks: RpmBlocks, fs: float, window: str | tuple = "hann", scaling: str = "peak"):
    """Amplitude spectrum of each block (a list of :class:`Spectrum`, their resolutions differ)."""
    x = np.asarray(x, dtype=float)
    return [amplitude_spectrum(x[a:b], fs, window, scaling) for a, b in zip(blocks.start, blocks.stop)]


def track_orders(
    t: np.ndarray,
    x: np.ndarray,
    angle: np.ndarray,
    blocks: RpmBlocks,
    orders: np.ndarray,
    window: str | tuple = "hann",
    scaling: str = "peak",
) -> OrderCuts:
    """Order cuts of ``x`` over the blocks of :func:`rpm_step_blocks`.

    Each block is resampled onto a uniform grid of the shaft angle (as many samples as it has in time), so
    that an order is a tone of fixed "frequency" whatever the speed change across the block; the order ``k``
    is read at exactly ``k`` cycles per revolution, a single-line DFT of the windowed block
    ``2 |sum(w x e^{-i k phi})| / sum(w)`` (``phi`` the angle from the block start), which has no scalloping
    loss between lines. Where a block cannot resolve an order (fewer than ``MIN_ORDER_LINES`` lines from DC,
    or above the angle-domain Nyquist order) its amplitude is NaN.

    Parameters
    ----------
    t, x, angle : ndarray, shape (n,)
        Uniform times [s], the signal (fluctuation) and the shaft angle [rad] of the blocks.
    blocks : RpmBlocks
    orders : array_like
    window, scaling
        As in :func:`~mbs_gearbox.analysis.spectra.amplitude_spectrum`.

    Examples
    --------
    >>> fs = 10_000.0
    >>> t = np.arange(0, 1.0, 1 / fs)
    >>> w0, a = 1000 * TWO_PI / 60, 2000 * TWO_PI / 60
    >>> ang = w0 * t + a * t**2 / 2
    >>> cuts = track_orders(t, 3.0 * np.cos(28 * ang), ang, rpm_step_blocks(t, ang, 28.0), [28.0])
    >>> bool(np.allclose(cuts.amplitude[:, 0], 3.0, rtol=2e-3))
    True
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    angle = np.asarray(angle, dtype=float)
    if x.ndim != 1 or x.shape != t.shape or angle.shape != t.shape:
        raise ValueError(f"t {t.shape}, x {x.shape} and angle {angle.shape} must be 1-D of the same length")
    if scaling not in ("peak", "rms"):
        raise ValueError(f"scaling must be 'peak' or 'rms', got {scaling!r}")
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    amp = np.full((len(blocks), orders.size), np.nan)
    gain = 1.0 if scaling == "peak" else 1.0 / np.sqrt(2.0)
    for i, (a, b) in enumerate(zip(blocks.start, blocks.stop)):
        n = b - a
        ang = angle[a:b]
        grid = np.linspace(ang[0], ang[-1], n)
        x_a = CubicSpline(t[a:b], x[a:b])(np.clip(CubicSpline(ang, t[a:b])(grid), t[a], t[b - 1]))
        revs = (ang[-1] - ang[0]) / TWO_PI
        ok = (orders * revs >= MIN_ORDER_LINES) & (orders < 0.45 * (n - 1) / revs)
        if not ok.any():
            continue
        w = get_window(window, n)
        phase = np.outer(orders[ok], grid - grid[0])
        amp[i, ok] = gain * 2.0 * np.abs(np.exp(-1j * phase) @ (w * x_a)) / np.sum(w)
    return OrderCuts(orders, blocks.speed, blocks.time, amp, scaling)
