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
* Run-ups: order cuts over angle-domain blocks of ``BLOCK_REVOLUTIONS`` input revolutions
  (50 % overlap) with :func:`analysis.order_cuts`; orders are per input-shaft revolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis import (
    Spectrum,
    Waterfall,
    amplitude_spectrum,
    erp,
    erp_density,
    harmonic_amplitudes,
    order_cuts,
    resample_to_angle,
    waterfall,
)
from ..analysis.orders import OrderCuts
from ..record import Run

WINDOW = "hann"
TONE_HALF_WIDTH = 2
BLOCK_REVOLUTIONS = 8
BLOCK_OVERLAP = 0.5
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


def useful_fmax(run: Run, fs: float) -> float:
    """Upper displayed frequency [Hz]: ``F_MAX_FACTOR`` x the highest mesh frequency,
    at most Nyquist (Nyquist when there are no meshes)."""
    h = mesh_harmonics(run, (1,))
    if not h:
        return fs / 2
    f = F_MAX_FACTOR * max(x.order for x in h) * max_speed(run) / _TWO_PI
    return float(min(f, fs / 2))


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
def samples_per_rev(orders: list[float]) -> int:
    """Angle-grid density: a power of two >= 256 and >= 4 x the highest order."""
    top = max([1.0, *orders])
    return int(max(256, 2 ** int(np.ceil(np.log2(4.0 * top)))))


def tracked_orders(run: Run, bearing: str | None = None) -> dict[str, float]:
    """Orders tracked in run-ups (input-shaft orders): mesh 1x/2x/3x and the defect
    orders of ``bearing``. Orders below ``2 / BLOCK_REVOLUTIONS`` (closer than two lines
    to DC, e.g. a cage order) are left out: a block cannot separate them from the mean."""
    out = {h.label: h.order for h in mesh_harmonics(run)}
    if run.kinematics is not None and bearing is not None:
        out.update({k: o for k, o in run.kinematics.bearing_orders().items() if k.startswith(f"{bearing} ")})
    return {k: o for k, o in out.items() if o >= 2.0 / BLOCK_REVOLUTIONS}


def force_order_cuts(run: Run, topic: str, channels: tuple[str, ...], orders: dict[str, float]) -> dict[str, OrderCuts]:
    """Order cuts of the fluctuation (mean removed) of channels of one group vs speed."""
    g = run.group(topic)
    _, ang = run.input_angle(g.time)
    spr = samples_per_rev(list(orders.values()))
    out = {}
    for c in channels:
        x = g.channel(c)
        out[c] = order_cuts(
            g.time,
            x - x.mean(),
            ang,
            np.array(list(orders.values())),
            BLOCK_REVOLUTIONS,
            spr,
            BLOCK_OVERLAP,
            WINDOW,
            "peak",
        )
    return out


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
        [W]
    """

    labels: tuple[str, ...]
    orders: np.ndarray
    speed: np.ndarray
    erp: np.ndarray

    @property
    def rpm(self) -> np.ndarray:
        return self.speed * 60.0 / _TWO_PI


def _surface_blocks(run: Run, orders: np.ndarray):
    """Angle-domain blocks of the surface inputs: yields (speed [rad/s], block Spectrum).

    The inputs ``[frame_velocity, qd]`` are resampled onto the input angle and cut into
    blocks of ``BLOCK_REVOLUTIONS`` revolutions; the complex spectra keep the phases, so
    that the faces' velocities add correctly.
    """
    t, z = run.surface_velocity_inputs()
    _, ang = run.input_angle(t)
    spr = samples_per_rev(list(orders))
    sig = resample_to_angle(t, z, ang, spr)
    size = BLOCK_REVOLUTIONS * spr
    hop = int(round(size * (1.0 - BLOCK_OVERLAP)))
    for s in range(0, sig.values.shape[0] - size + 1, hop):
        speed = (size - 1) * _TWO_PI / spr / (sig.time[s + size - 1] - sig.time[s])
        yield speed, fluctuation_spectrum(sig.values[s : s + size], float(spr))


def erp_order_cuts(run: Run, harmonics: list[Harmonic]) -> ErpOrderCuts | None:
    """ERP of the tone at each mesh-harmonic order per block over a run-up (``None`` for
    a rigid housing)."""
    if run.surface_velocity_inputs() is None or not harmonics:
        return None
    orders = np.array([h.order for h in harmonics])
    psi, areas = run.surface.face_matrix, run.surface.areas
    speeds, rows = [], []
    for speed, spec in _surface_blocks(run, orders):
        speeds.append(speed)
        rows.append(
            [
                erp(spec.values[_tone_lines(spec.frequency, spec.resolution, k)] @ psi.T, areas, "peak").sum()
                / spec.enbw_lines
                for k in orders
            ]
        )
    return ErpOrderCuts(
        tuple(h.label for h in harmonics), orders, np.array(speeds), np.array(rows).reshape(len(speeds), orders.size)
    )


def erp_density_at_speed(run: Run, orders: list[float], speed: float) -> tuple[np.ndarray, float]:
    """ERP density per face [W/m^2] of the tones at ``orders`` in the run-up block whose
    mean speed is nearest ``speed`` [rad/s]; returns the density and that block's speed."""
    orders_a = np.asarray(orders, dtype=float)
    speed_b, spec = np.inf, None
    for w, sp in _surface_blocks(run, orders_a):  # keep only the nearest block in memory
        if abs(w - speed) < abs(speed_b - speed):
            speed_b, spec = w, sp
    psi = run.surface.face_matrix
    dens = np.zeros(psi.shape[0])
    for k in orders_a:
        lines = _tone_lines(spec.frequency, spec.resolution, k)
        dens += erp_density(spec.values[lines] @ psi.T, "peak").sum(axis=0) / spec.enbw_lines
    return dens, float(speed_b)


def waterfall_block_duration(run: Run) -> float:
    """Block length of frequency waterfalls [s]: a tenth of the run, at most 0.2 s."""
    return float(min(0.2, run.duration / 10.0))


def force_waterfall(run: Run, topic: str, channel: str) -> Waterfall:
    """Frequency waterfall (peak amplitude vs block speed) of one channel."""
    g = run.group(topic)
    _, ang = run.input_angle(g.time)
    x = g.channel(channel)
    return waterfall(
        g.time,
        x - x.mean(),
        ang,
        "frequency",
        block_duration=waterfall_block_duration(run),
        overlap=BLOCK_OVERLAP,
        window=WINDOW,
        scaling="peak",
    )
