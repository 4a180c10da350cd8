"""Report quantities of a run, computed with :mod:`mbs_gearbox.analysis`.

Conventions (the "documented window" of the report):

* Spectra are single FFTs over the whole analysed record of the fluctuation (mean
  removed), Hann window (``WINDOW``), peak-amplitude scaling: a tone ``A cos(2 pi f t)``
  on a line reads ``A``. Tone amplitudes at shaft orders come from
  :func:`analysis.harmonic_amplitudes` (exact line when the order falls on one, else the
  window-response interpolation).
* ERP per line: :func:`analysis.surface.erp` of the face normal-velocity spectrum
  ``V_n = face_rigid @ V_frame + face_modes @ QD`` (peak amplitudes, sigma = 1). A Hann
  window spreads one tone over ``ENBW = 1.5`` lines, so powers (ERP total, ERP of one tone)
  are sums of line ERPs divided by ``ENBW`` in lines; one tone is the sum over
  ``TONE_HALF_WIDTH`` lines either side of its frequency (order).
* Run-ups: rpm-step order tracking (:func:`analysis.orders.rpm_step_blocks`): time blocks centred every
  ``RPM_STEP`` rpm (closer where the run gives fewer than ``MIN_POINTS``), each as long as the ramp allows
  (at most ``MAX_REVOLUTIONS`` revolutions and 2 % of its speed); orders are per input-shaft revolution and
  read at the block's mean speed. A bearing order is shown only where it rises ``NOISE_MARGIN_DB`` above
  the median line of its block.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis import Spectrum, Waterfall, amplitude_spectrum, erp, erp_density, harmonic_amplitudes
from ..analysis.orders import MIN_ORDER_LINES, OrderCuts, RpmBlocks, block_spectra, rpm_step_blocks, track_orders
from ..record import Run

WINDOW = "hann"
TONE_HALF_WIDTH = 2
#: rpm-step order tracking of run-ups: nominal step [rpm], least points per cut, longest block [rev]
RPM_STEP = 25.0
MIN_POINTS = 50
MAX_REVOLUTIONS = 8.0
#: a bearing order is shown where it rises this far above the median line of a block [dB]
NOISE_MARGIN_DB = 20.0
MESH_MULTIPLES = (1, 2, 3)
#: Upper end of the displayed frequency range, as a multiple of the highest mesh
#: frequency (shows the 3rd harmonic with margin).
F_MAX_FACTOR = 3.5
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Harmonic:
    """A mesh harmonic: ``multiple`` x the mesh order of gear pair ``mesh``."""

    mesh: str
    multiple: int
    order: float

    @property
    def label(self) -> str:
        return f"{self.mesh} {self.multiple}x"


def mesh_harmonics(run: Run, multiples: tuple[int, ...] = MESH_MULTIPLES) -> list[Harmonic]:
    """Mesh harmonics of all gear pairs in input-shaft orders (empty without kinematics)."""
    if run.kinematics is None:
        return []
    return [Harmonic(m.name, k, k * m.order) for m in run.kinematics.meshes.values() for k in multiples]


def max_speed(run: Run) -> float:
    """Largest input speed of the record [rad/s]."""
    t, ang = run.input_angle()
    if run.is_runup:
        g = run.group(run.input_topic)
        return float(np.max(g.channel("speed")))
    return float((ang[-1] - ang[0]) / (t[-1] - t[0]))


def resolved_fmax(run: Run) -> float:
    """The solver's resolved maximum frequency [Hz] as the run recorded it (record ``modes``), else inf."""
    m = run.modes
    return m.fmax_hz if m is not None and m.fmax_hz > 0 else float("inf")


def useful_fmax(run: Run, fs: float) -> float:
    """Upper displayed frequency [Hz]: ``F_MAX_FACTOR`` x the highest mesh frequency, at most Nyquist
    and the solver's resolved maximum (Nyquist when there are no meshes)."""
    h = mesh_harmonics(run, (1,))
    top = min(fs / 2, resolved_fmax(run))
    if not h:
        return float(top)
    f = F_MAX_FACTOR * max(x.order for x in h) * max_speed(run) / _TWO_PI
    return float(min(f, top))


def harmonic_marks(run: Run, speed: float, f_max: float) -> list[tuple[str, float]]:
    """``(label, frequency [Hz])`` of every mesh harmonic up to ``f_max`` at input speed ``speed`` [rad/s]."""
    out = []
    for m in run.kinematics.meshes.values() if run.kinematics is not None else ():
        f1 = m.order * speed / _TWO_PI
        out += [(f"{m.name} {k}x", k * f1) for k in range(1, int(f_max / f1) + 1)] if f1 > 0 else []
    return out


def fluctuation_spectrum(values: np.ndarray, fs: float) -> Spectrum:
    """Peak-amplitude spectrum of ``values - mean`` (Hann) along axis 0."""
    x = np.asarray(values, dtype=float)
    return amplitude_spectrum(x - x.mean(axis=0), fs, WINDOW, "peak")


def order_amplitudes(values: np.ndarray, fs: float, speed: float, orders: np.ndarray) -> np.ndarray:
    """Peak amplitudes (n_orders, n_channels) at shaft orders of a steady record."""
    x = np.asarray(values, dtype=float)
    x = x - x.mean(axis=0)
    return np.column_stack([_channel_order_amplitudes(x[:, j], fs, speed, orders) for j in range(x.shape[1])])


def _channel_order_amplitudes(x: np.ndarray, fs: float, speed: float, orders: np.ndarray) -> np.ndarray:
    try:
        with np.errstate(invalid="ignore", divide="ignore"):
            return harmonic_amplitudes(x, fs, speed, orders, WINDOW, "peak")
    except ValueError:
        # The interpolation divides neighbouring lines; a channel without any content at
        # an order (exactly zero lines) makes it fail. Such an order has amplitude 0.
        out = np.zeros(len(orders))
        for i, k in enumerate(orders):
            try:
                with np.errstate(invalid="ignore", divide="ignore"):
                    out[i] = harmonic_amplitudes(x, fs, speed, [k], WINDOW, "peak")[0]
            except ValueError:
                out[i] = 0.0
        return out


def _tone_lines(frequency: np.ndarray, resolution: float, f: float) -> np.ndarray:
    k = int(round(f / resolution))
    lo, hi = max(k - TONE_HALF_WIDTH, 1), min(k + TONE_HALF_WIDTH + 1, frequency.size)
    return np.arange(lo, hi)


@dataclass(frozen=True)
class SurfaceSpectrum:
    """Spectrum of ``[frame_velocity, qd]`` and the map to face normal velocities.

    Attributes
    ----------
    frequency : ndarray, shape (n_lines,)
        [Hz], cut at the useful maximum.
    z : ndarray, shape (n_lines, 6 + m)
        Complex peak amplitudes of frame velocity and modal velocities.
    face_matrix : ndarray, shape (n_faces, 6 + m)
    areas : ndarray, shape (n_faces,)
    resolution, enbw_lines : float
    """

    frequency: np.ndarray
    z: np.ndarray
    face_matrix: np.ndarray
    areas: np.ndarray
    resolution: float
    enbw_lines: float

    def normal_velocity(self, lines: np.ndarray) -> np.ndarray:
        """Face normal-velocity peak amplitudes (len(lines), n_faces) [m/s]."""
        return self.z[lines] @ self.face_matrix.T


def surface_spectrum(run: Run, f_max: float | None = None) -> SurfaceSpectrum | None:
    """Spectrum of the surface velocity inputs (``None`` for a rigid housing)."""
    inputs = run.surface_velocity_inputs()
    if inputs is None:
        return None
    t, z = inputs
    fs = (t.size - 1) / (t[-1] - t[0])
    spec = fluctuation_spectrum(z, fs)
    keep = spec.frequency <= (f_max if f_max is not None else fs / 2)
    return SurfaceSpectrum(
        spec.frequency[keep],
        spec.values[keep],
        run.surface.face_matrix,
        run.surface.areas,
        spec.resolution,
        spec.enbw_lines,
    )


@dataclass(frozen=True)
class ErpSpectrum:
    """ERP per spectral line [W] (peak amplitudes, sigma = 1, Hann window).

    Attributes
    ----------
    frequency : ndarray
    erp : ndarray
        ERP of each line [W]; a tone's power is spread over ``enbw_lines`` lines.
    enbw_lines : float
    """

    frequency: np.ndarray
    erp: np.ndarray
    enbw_lines: float

    @property
    def resolution(self) -> float:
        return float(self.frequency[1] - self.frequency[0])

    @property
    def total(self) -> float:
        """Total ERP over all lines above DC [W]."""
        return float(self.erp[1:].sum() / self.enbw_lines)

    def tone(self, frequency: float) -> float:
        """ERP of the tone at ``frequency`` [W] (lines within ``TONE_HALF_WIDTH``)."""
        if not 0 < frequency < self.frequency[-1]:
            return float("nan")
        idx = _tone_lines(self.frequency, self.resolution, frequency)
        return float(self.erp[idx].sum() / self.enbw_lines)


def erp_spectrum(ss: SurfaceSpectrum, chunk: int = 256) -> ErpSpectrum:
    """ERP per line; the face velocities are formed ``chunk`` lines at a time so that
    memory stays at ``chunk x n_faces`` complex numbers."""
    out = np.empty(ss.frequency.size)
    for s in range(0, ss.frequency.size, chunk):
        lines = np.arange(s, min(s + chunk, ss.frequency.size))
        out[lines] = erp(ss.normal_velocity(lines), ss.areas, "peak")
    return ErpSpectrum(ss.frequency, out, ss.enbw_lines)


def erp_density_of_tones(ss: SurfaceSpectrum, frequencies: list[float]) -> np.ndarray:
    """ERP density per face [W/m^2] summed over the tones at ``frequencies``.

    With several mesh harmonics this is the power analogue of the "upper effective
    estimate" of seed paper 000 (Fig. 4); with one it is that harmonic (Fig. 5, 6).
    """
    dens = np.zeros(ss.areas.size)
    for f in frequencies:
        if 0 < f < ss.frequency[-1]:
            lines = _tone_lines(ss.frequency, ss.resolution, f)
            dens += erp_density(ss.normal_velocity(lines), "peak").sum(axis=0) / ss.enbw_lines
    return dens


# -- run-ups ---------------------------------------------------------------------------
def lowest_mesh_order(run: Run) -> float:
    """The lowest mesh order of the input shaft (1 without meshes): what order cuts must resolve."""
    h = mesh_harmonics(run, (1,))
    return min((x.order for x in h), default=1.0)


def runup_blocks(run: Run, t: np.ndarray) -> RpmBlocks:
    """rpm-step blocks (``RPM_STEP``, at least ``MIN_POINTS``) of a run-up on the time grid ``t``."""
    _, ang = run.input_angle(t)
    return rpm_step_blocks(t, ang, lowest_mesh_order(run), RPM_STEP, MIN_POINTS, MAX_REVOLUTIONS)


def tracked_orders(run: Run, bearing: str | None = None) -> dict[str, float]:
    """Orders tracked in run-ups (input-shaft orders): mesh 1x/2x/3x and the defect orders of ``bearing``."""
    out = {h.label: h.order for h in mesh_harmonics(run)}
    if run.kinematics is not None and bearing is not None:
        out.update({k: o for k, o in run.kinematics.bearing_orders().items() if k.startswith(f"{bearing} ")})
    return out


@dataclass(frozen=True)
class ChannelCuts:
    """Order cuts of one channel and the noise floor of its blocks.

    Attributes
    ----------
    cuts : OrderCuts
        Orders in the order of the labels they were asked for; NaN where a block cannot resolve one.
    noise : ndarray, shape (n_blocks,)
        Median line amplitude of each block up to the shown maximum frequency: the floor an order must
        rise above to be shown.
    """

    cuts: OrderCuts
    noise: np.ndarray

    def shown(self) -> np.ndarray:
        """Per order: True where it rises ``NOISE_MARGIN_DB`` above the noise floor in some block."""
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = self.cuts.amplitude / self.noise[:, None]
        return np.nanmax(np.where(np.isfinite(ratio), ratio, 0.0), axis=0, initial=0.0) >= 10 ** (NOISE_MARGIN_DB / 20)


def force_order_cuts(
    run: Run, topic: str, channels: tuple[str, ...], orders: dict[str, float], f_max: float | None = None
) -> dict[str, ChannelCuts]:
    """Order cuts of the fluctuation (mean removed) of channels of one group vs speed (rpm-step tracking)."""
    g = run.group(topic)
    _, ang = run.input_angle(g.time)
    blocks = runup_blocks(run, g.time)
    fs = g.sample_rate
    out = {}
    for c in channels:
        x = g.channel(c)
        x = x - x.mean()
        cuts = track_orders(g.time, x, ang, blocks, np.array(list(orders.values())), WINDOW, "peak")
        noise = np.array([_median_line(sp, f_max) for sp in block_spectra(x, blocks, fs, WINDOW, "peak")])
        out[c] = ChannelCuts(cuts, noise)
    return out


def _median_line(spec: Spectrum, f_max: float | None) -> float:
    keep = (spec.frequency > 0) & (spec.frequency <= (f_max or spec.frequency[-1]))
    return float(np.median(np.abs(spec.values[keep]))) if keep.any() else float("nan")


@dataclass(frozen=True)
class ErpOrderCuts:
    """ERP of mesh harmonics vs input speed.

    Attributes
    ----------
    labels : tuple of str
    orders : ndarray, shape (n_orders,)
    speed : ndarray, shape (n_blocks,)
        Mean input speed of each block [rad/s].
    erp : ndarray, shape (n_blocks, n_orders)
        [W]; NaN where a block cannot resolve the order.
    """

    labels: tuple[str, ...]
    orders: np.ndarray
    speed: np.ndarray
    erp: np.ndarray

    @property
    def rpm(self) -> np.ndarray:
        return self.speed * 60.0 / _TWO_PI


def _surface_blocks(run: Run):
    """rpm-step blocks of the surface inputs: yields (speed [rad/s], block Spectrum of ``[frame_velocity,
    qd]``); the complex spectra keep the phases, so that the faces' velocities add correctly."""
    t, z = run.surface_velocity_inputs()
    blocks = runup_blocks(run, t)
    fs = (t.size - 1) / (t[-1] - t[0])
    for i, (a, b) in enumerate(zip(blocks.start, blocks.stop)):
        yield float(blocks.speed[i]), fluctuation_spectrum(z[a:b], fs)


def _tone_erp(spec: Spectrum, psi: np.ndarray, areas: np.ndarray, f: float) -> float:
    if f / spec.resolution < MIN_ORDER_LINES or f >= spec.frequency[-2]:
        return float("nan")
    lines = _tone_lines(spec.frequency, spec.resolution, f)
    return float(erp(spec.values[lines] @ psi.T, areas, "peak").sum() / spec.enbw_lines)


def erp_order_cuts(run: Run, harmonics: list[Harmonic]) -> ErpOrderCuts | None:
    """ERP of the tone at each mesh-harmonic order per block over a run-up (``None`` for a rigid housing)."""
    if run.surface_velocity_inputs() is None or not harmonics:
        return None
    orders = np.array([h.order for h in harmonics])
    psi, areas = run.surface.face_matrix, run.surface.areas
    speeds, rows = [], []
    for speed, spec in _surface_blocks(run):
        speeds.append(speed)
        rows.append([_tone_erp(spec, psi, areas, k * speed / _TWO_PI) for k in orders])
    return ErpOrderCuts(
        tuple(h.label for h in harmonics), orders, np.array(speeds), np.array(rows).reshape(len(speeds), orders.size)
    )


def erp_density_at_speed(run: Run, orders: list[float], speed: float) -> tuple[np.ndarray, float]:
    """ERP density per face [W/m^2] of the tones at ``orders`` in the run-up block whose mean speed is
    nearest ``speed`` [rad/s]; returns the density and that block's speed."""
    speed_b, spec = np.inf, None
    for w, sp in _surface_blocks(run):  # keep only the nearest block in memory
        if abs(w - speed) < abs(speed_b - speed):
            speed_b, spec = w, sp
    psi = run.surface.face_matrix
    dens = np.zeros(psi.shape[0])
    for k in orders:
        f = k * speed_b / _TWO_PI
        if f / spec.resolution >= MIN_ORDER_LINES and f < spec.frequency[-2]:
            lines = _tone_lines(spec.frequency, spec.resolution, f)
            dens += erp_density(spec.values[lines] @ psi.T, "peak").sum(axis=0) / spec.enbw_lines
    return dens, float(speed_b)


def force_waterfall(run: Run, topic: str, channel: str, f_max: float) -> Waterfall:
    """Frequency waterfall (peak amplitude vs block speed) of one channel, from the rpm-step blocks; each
    block's spectrum is interpolated onto the finest line grid up to ``f_max``."""
    g = run.group(topic)
    blocks = runup_blocks(run, g.time)
    x = g.channel(channel)
    spectra = block_spectra(x - x.mean(), blocks, g.sample_rate, WINDOW, "peak")
    if not spectra:
        return Waterfall(blocks.speed, blocks.time, np.zeros(0), np.zeros((0, 0)), "frequency", "peak")
    df = min(s.resolution for s in spectra)
    axis = np.arange(0.0, f_max + 0.5 * df, df)
    amp = np.array([np.interp(axis, s.frequency, np.abs(s.values)) for s in spectra])
    return Waterfall(blocks.speed, blocks.time, axis, amp, "frequency", "peak")
