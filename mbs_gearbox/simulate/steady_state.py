"""Start an operating point on its periodic solution instead of from rest.

A gearbox started from rest, or with its load ramped in, rings: its lightly damped housing and bearing modes
(2 % damping at 420 Hz decays with a time constant of 19 ms) carry a start-up transient that is tens of
times the steady gear-whine response. :func:`steady_start` sets the initial state of an assembled gearbox to

1. the **static equilibrium under the full load** at the start speed, solved on the time-domain model itself
   (its stiffness maps, mesh laws, housing): the shafts are placed at the quasi-static solution of
   :func:`mbs_gearbox.parts.solve_statics`, each driven shaft is turned so that its mesh carries the static
   force at the start position, and Newton's method on Exudyn's own residual and tangent (in the null space
   of the constraints) removes what is left;
2. plus the **linear steady-state response** to the periodic excitation: the residual is sampled along the
   rigid rotation at the start speed (which holds every mesh's STE and stiffness variation, transmission-error
   series, eccentricities, imbalance, torque ripple and harmonic forces), fitted by least squares at the
   excitation frequencies of the model (mesh harmonics, their shaft-order sidebands, shaft orders, fixed
   frequencies), and answered by the system linearised at the static state (Exudyn's ``M``, ``K``, ``D`` with
   the gyroscopic terms of the spinning shafts) at each frequency; its displacements and velocities are added.

What remains is the difference between the non-linear, parametrically excited model and its linearisation;
it decays, and :func:`mbs_gearbox.simulate.operating_point` measures it on the recorded signals before it
records (:func:`mbs_gearbox.analysis.stationarity.band_residual`). On the quick start (flexible housing) the
350–500 Hz band of a bearing force, which starts at 81 N from a load ramp, starts at 0.005 N, below 1 % of
the force's 0.84 N fluctuation RMS from the first window on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from ..mbs import Gearbox

#: largest static residual force accepted [N] (relative to the largest static mesh force, see steady_start)
STATIC_TOLERANCE = 1e-9
#: the same where Newton stops reducing it [N] (relative): a position-dependent load the stiffness lacks, an order
#: ripple T(theta) on a rotor whose speed loop is softer than the ripple's slope, leaves Newton stalling there
STALLED_TOLERANCE = 1e-6
#: lines per period of the highest fitted frequency when the residual is sampled
SAMPLES_PER_PERIOD = 4
#: positions along the rigid rotation whose tangent stiffness is averaged for the harmonic response
TANGENT_SAMPLES = 12


@dataclass
class SteadyStart:
    """What :func:`steady_start` did.

    Attributes
    ----------
    static_residual : float
        Largest remaining static force residual [N] on the unconstrained coordinates.
    newton_iterations : int
    frequencies : ndarray
        Excitation frequencies whose linear response was added [Hz] (empty: static start only).
    fit_share : float
        Share of the sampled excitation's RMS that the fitted lines reproduce (1 = all of it).
    notes : list of str
    """

    static_residual: float
    newton_iterations: int
    frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fit_share: float = float("nan")
    notes: list[str] = field(default_factory=list)


class _Residual:
    """Exudyn's ODE2 residual and linearisation of an assembled system at a chosen state."""

    def __init__(self, gb: Gearbox, step: float):
        self.mbs = gb.mbs
        self.sd = gb.mbs.systemData
        self.ss = exu.SimulationSettings()
        self.ss.timeIntegration.endTime = step
        self.ss.timeIntegration.numberOfSteps = 1
        self.ss.solution.file.write = False
        self.ss.timeIntegration.verboseMode = 0
        self.solver = exu.MainSolverImplicitSecondOrder()
        if not self.solver.InitializeSolver(self.mbs, self.ss):
            raise RuntimeError(f"steady start: solver initialisation failed ({self.solver.GetErrorString()})")
        self.n = len(self.sd.GetODE2Coordinates())

    def set_state(self, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> None:
        for cfg in (exu.ConfigurationType.Current, exu.ConfigurationType.Initial):
            self.sd.SetODE2Coordinates(q.tolist(), configuration=cfg)
            self.sd.SetODE2Coordinates_t(v.tolist(), configuration=cfg)
        self.sd.SetTime(t)

    def __call__(self, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> np.ndarray:
        """ODE2 right-hand side (forces minus quadratic velocity terms) at ``(q, v, t)``."""
        self.sd.SetODE2Coordinates(q.tolist())
        self.sd.SetODE2Coordinates_t(v.tolist())
        self.sd.SetTime(t)
        self.solver.ComputeODE2RHS(self.mbs)
        return np.asarray(self.solver.GetSystemResidual())[: self.n].copy()

    def linearised(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``M, K, D`` in the null space of the constraints at ``(q, v)`` and the null-space basis ``N``
        (rows; ``q = Nᵀ z``). ``K = -∂f/∂q``, ``D = -∂f/∂v``."""
        self.set_state(q, v)
        out = self.mbs.ComputeLinearizedSystem(
            self.ss, projectIntoConstraintNullspace=True, returnConstraintNullspace=True
        )
        M, K, D = (np.asarray(a, float) for a in out[:3])
        N = np.asarray(out[-1], float) if len(out) > 3 and np.size(out[-1]) else np.eye(self.n)
        if N.shape[0] != M.shape[0]:
            N = np.eye(self.n)
        return M, K, D, N


def _cols(gb: Gearbox, node: int) -> np.ndarray:
    return np.asarray(gb.mbs.systemData.GetNodeLTGODE2(node), np.int64)


def _rigid_nodes(gb: Gearbox, name: str) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """The nodes of shaft ``name`` that move with it as a rigid body: ``(node, reference point (sim frame),
    rotation map)``, the map turning a small global rotation into the node's rotation coordinates."""
    from ..mbs.worm import WORM_ROTATION_MAP

    sh = gb.shafts[name]
    if sh.flex is None:
        return [(sh.body.node, sh.centre, WORM_ROTATION_MAP.T if sh.worm else np.eye(3))]
    handle, origin = sh.flex.handle, sh.flex.origin
    if hasattr(handle, "nodes"):  # 'linear': one Rxyz node per seat
        return [
            (n, origin + np.asarray(sh.flex.body.interfaces[k].centre, float), np.eye(3))
            for k, n in handle.nodes.items()
        ]
    out = [(sh.body.node, origin, np.eye(3))]  # 'ffrf': the frame node and the gear bodies on their seats
    out += [(g.node, np.asarray(sh.flex.gear_centres[k], float), np.eye(3)) for k, g in sh.flex.gears.items()]
    return out


def _spin_nodes(gb: Gearbox, name: str) -> list[int]:
    return [n for n, _, _ in _rigid_nodes(gb, name)]


def _place_shafts(gb: Gearbox, q: np.ndarray) -> None:
    """Move every shaft by its quasi-static displacement (translation and tilt; the spin stays)."""
    statics = gb.statics
    R = gb.frame.rotation
    for name, sh in gb.shafts.items():
        x = statics.shafts[name]
        u, phi = R @ x[:3], R @ x[3:]
        centre = gb.frame.to_sim(gb.parts.mass[name].centre)
        for node, ref, rot in _rigid_nodes(gb, name):
            i = _cols(gb, node)
            q[i[:3]] = u + np.cross(phi, ref - centre)
            ang = rot @ phi
            q[i[3:5]] = ang[:2]


def _compress_meshes(gb: Gearbox, q: np.ndarray) -> None:
    """Turn each driven shaft (in the order of the gear train from the input) so that its mesh carries the
    static mesh force at the start position: the compression is the law's inverse at that force."""
    model = gb.model
    done = {model.drive.shaft}
    links = [(c.shaft, c.shaft_b) for c in model.clutches if c.engaged and c.shaft_b]
    for _ in range(len(gb.shafts) + 1):
        for me in gb.meshes.values():
            a, b = me.part.driving_shaft, me.part.driven_shaft
            if a in done and b not in done:
                i1, i2 = _cols(gb, me.gear1.node), _cols(gb, me.gear2.node)
                d0 = _compression(me, q[i1[5]], me.static_force)
                target = (me.d1 @ q[i1] - me.d2[:5] @ q[i2[:5]] - d0) / me.d2[5]
                turn = target - q[i2[5]]
                for n in _spin_nodes(gb, b):
                    q[_cols(gb, n)[5]] += turn
                done.add(b)
        for a, b in links:
            for x, y in ((a, b), (b, a)):
                if x in done and y not in done:
                    turn = q[_cols(gb, gb.shafts[x].body.node)[5]] - q[_cols(gb, gb.shafts[y].body.node)[5]]
                    for n in _spin_nodes(gb, y):
                        q[_cols(gb, n)[5]] += turn
                    done.add(y)


def _compression(mesh, theta1: float, force: float) -> float:
    """The compression at which ``mesh``'s aligned law gives ``force`` at the driving angle ``theta1`` (bisection:
    the law rises monotonically with compression beyond the backlash; the Newton solve then finds the tilt)."""
    if force <= 0.0:
        return 0.0
    lo, hi = 0.0, 1e-5
    while mesh.law(0.0, hi, 0.0, 0.0, 0.0, theta1)[0] < force:
        lo, hi = hi, 2.0 * hi
        if hi > 1e-2:
            raise ValueError(f"mesh {mesh.name!r}: no compression below 10 mm carries the static force {force:.4g} N")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mesh.law(0.0, mid, 0.0, 0.0, 0.0, theta1)[0] < force:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def excitation_frequencies(model, parts, speed: float, f_max: float) -> np.ndarray:
    """The model's periodic excitation frequencies at the input speed ``speed`` [rad/s] up to ``f_max`` [Hz]:
    mesh harmonics (STE, stiffness, transmission-error series), their first shaft-order sidebands where a gear is
    eccentric, the shaft orders of eccentricity and imbalance, torque-ripple orders and harmonic forces.

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> from mbs_gearbox.parts import derive
    >>> m = load("models/quickstart.toml")
    >>> np.round(excitation_frequencies(m, derive(m), 2000 * np.pi / 30, 3000.0), 1).tolist()  # 28 x 33.3 Hz
    [933.3, 1866.7, 2800.0]
    """
    rev = {s: abs(r) * speed / (2 * np.pi) for s, r in parts.ratios.items()}
    freqs: list[float] = []
    ecc_shafts = {model.gear(e.gear).shaft for e in model.excitations.eccentricity}
    for p in parts.pairs:
        fm = parts.mesh_frequency(p.name, speed * 30 / np.pi)
        side = [rev[s] for s in (p.driving_shaft, p.driven_shaft) if s in ecc_shafts]
        h = 1
        while h * fm <= f_max:
            freqs.append(h * fm)
            for fs in side:
                freqs += [h * fm - fs, h * fm + fs]
            h += 1
    freqs += [rev[s] for s in ecc_shafts]
    freqs += [rev[i.shaft] for i in model.excitations.imbalance]
    for r in model.excitations.torque_ripple:
        freqs += [o * rev[r.shaft] for o in r.orders]
    for hf in model.excitations.harmonic_force:
        freqs += [o * rev[model.drive.shaft] for o in hf.orders] + list(hf.frequencies)
    f = np.unique(np.round([x for x in freqs if 0.0 < x <= f_max], 9))
    # lines closer than a part in 1e6 are one line
    return f[np.concatenate(([True], np.diff(f) > 1e-6 * f[1:]))] if f.size else f


def common_period(freqs: np.ndarray, f_ref: float, max_denominator: int = 100_000) -> float | None:
    """The shortest time in which every line of ``freqs`` [Hz] completes whole cycles [s], when each is a
    rational multiple of ``f_ref`` (a gear train's lines are: tooth ratios times shaft speeds); None otherwise.

    Examples
    --------
    Two meshes at 43 and 33 teeth of a countershaft turning at 8.68 Hz repeat after one countershaft turn:

    >>> round(common_period(np.array([43 * 8.68, 33 * 8.68]), 13.333), 4)
    0.1152
    """
    from fractions import Fraction

    if not freqs.size or not f_ref > 0:
        return None
    fr = [Fraction(float(f) / f_ref).limit_denominator(max_denominator) for f in freqs]
    if any(abs(float(x) - f / f_ref) > 1e-9 * f / f_ref for x, f in zip(fr, freqs)):
        return None
    den = math.lcm(*(x.denominator for x in fr))
    g = math.gcd(*(x.numerator * (den // x.denominator) for x in fr))
    return den / (g * f_ref)


def settle_window(model, parts, speed: float, f_max: float, longest: float) -> tuple[float, bool]:
    """Length of the windows whose band levels :func:`settle` compares [s], and whether they span whole periods
    of the excitation: the shortest whole multiple of :func:`common_period` that holds five periods of the slowest
    line and at least 10 ms; when that period is longer than ``longest`` [s] (or the lines are not rational), five
    periods of the slowest line, and the comparison then includes the modulation of the steady signal."""
    freqs = excitation_frequencies(model, parts, speed, f_max)
    if not freqs.size:
        return 0.01, True
    shortest = max(5.0 / freqs[0], 0.01)
    period = common_period(freqs, speed / (2 * np.pi))
    if period is None or period > longest:
        return shortest, False
    return period * math.ceil(shortest / period - 1e-9), True


def _fit(samples: np.ndarray, t: np.ndarray, freqs: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares mean ``f0`` and complex amplitudes ``F_j`` (f ≈ f0 + Σ Re(F_j e^{i ω_j t})) of every column
    of ``samples`` and the share of the fluctuation RMS they reproduce."""
    w = 2 * np.pi * freqs
    A = np.hstack([np.ones((len(t), 1)), np.cos(np.outer(t, w)), np.sin(np.outer(t, w))])
    coef, *_ = np.linalg.lstsq(A, samples, rcond=None)
    k = len(freqs)
    F = coef[1 : 1 + k] - 1j * coef[1 + k :]
    fluct = samples - samples.mean(axis=0)
    err = samples - A @ coef
    total = float(np.sqrt(np.mean(fluct**2)))
    share = 1.0 - float(np.sqrt(np.mean(err**2))) / total if total > 0 else 1.0
    return coef[0], F, share


def steady_start(gb: Gearbox, step: float, f_max: float, harmonic: bool = True) -> SteadyStart:
    """Set the initial state of ``gb`` to its static equilibrium under full load plus the linear steady-state
    response to its periodic excitation (see the module docstring).

    Parameters
    ----------
    gb : Gearbox
        Assembled with the full load from t = 0 (``load_ramp = 0``) and a speed profile held at its start
        speed long enough to sample the excitation (operating points; run-ups with a hold).
    step : float
        Time step of the run [s].
    f_max : float
        Highest excitation frequency whose response is added [Hz] (the solver's resolved maximum).
    harmonic : bool
        False: the static equilibrium only.

    Returns
    -------
    SteadyStart

    Raises
    ------
    ValueError
        No static equilibrium (Newton does not converge in 20 iterations).
    """
    if gb.statics is None:
        raise ValueError("steady start: the gearbox has no static solution to start from")
    res = _Residual(gb, step)
    sd = gb.mbs.systemData
    q0 = np.asarray(sd.GetODE2Coordinates(exu.ConfigurationType.Initial), float).copy()
    v = np.asarray(sd.GetODE2Coordinates_t(exu.ConfigurationType.Initial), float).copy()
    try:
        return _steady_start(gb, res, q0.copy(), v, f_max, harmonic)
    except (ValueError, np.linalg.LinAlgError):
        res.set_state(q0, v)  # leave the assembled initial state as it was
        raise
    finally:
        res.solver.FinalizeSolver(gb.mbs, res.ss)


def _steady_start(gb: Gearbox, res: _Residual, q: np.ndarray, v: np.ndarray, f_max: float, harmonic: bool):
    _place_shafts(gb, q)
    _compress_meshes(gb, q)
    scale = max([abs(m.static_force) for m in gb.meshes.values()] + [1.0])
    it, r_max = 0, float("inf")
    best = (float("inf"), q)
    for it in range(1, 21):
        M, K, D, N = res.linearised(q, v)
        rz = N @ res(q, v)
        r_max = float(np.abs(rz).max()) if rz.size else 0.0
        if r_max <= STATIC_TOLERANCE * scale:
            break
        if r_max >= best[0] and best[0] <= STALLED_TOLERANCE * scale:
            r_max, q = best  # the step no longer reduces the residual: keep the best state
            M, K, D, N = res.linearised(q, v)  # the harmonic response below is linearised at it
            break
        best = min(best, (r_max, q), key=lambda b: b[0])
        q = q + N.T @ np.linalg.solve(K, rz)
    else:
        raise ValueError(f"steady start: no static equilibrium (largest residual {r_max:.3g} N after 20 iterations)")
    out = SteadyStart(r_max, it)
    dq, dv = np.zeros_like(q), np.zeros_like(v)
    speed = float(gb.profile.speed(0.0))
    if harmonic and speed != 0.0:
        freqs = excitation_frequencies(gb.model, gb.parts, abs(speed), f_max)
        if freqs.size:
            # the sampled span resolves the closest pair of lines twice over and holds two periods of the slowest
            spacing = np.diff(freqs).min() if freqs.size > 1 else freqs[0]
            span = max(2.0 / spacing, 2.0 / freqs[0])
            hold = gb.profile.hold if gb.profile.alpha != 0.0 else span
            if span > hold + 1e-12:
                out.notes.append(
                    f"steady start: the excitation needs {span:.3g} s at constant speed to be sampled, the hold "
                    f"at the start speed is {hold:.3g} s: static start only"
                )
            else:
                n = int(math.ceil(span * SAMPLES_PER_PERIOD * freqs[-1])) + 1
                t = np.linspace(0.0, span, n)
                samples = np.array([res(q + v * tk, v, tk) for tk in t])
                f0, F, share = _fit(samples, t, freqs)
                K, D = _mean_tangent(res, q, v, t)
                # the static state holds the start position's load; the mean over the excitation is what the
                # steady motion oscillates about (a sliced mesh's moment at the start position is far from its mean)
                dq += N.T @ np.linalg.solve(K, N @ f0)
                A = M.astype(complex)
                for fj, Fj in zip(freqs, F):
                    w = 2 * np.pi * fj
                    X = N.T @ np.linalg.solve(K - w * w * A + 1j * w * D, N @ Fj)
                    dq += X.real
                    dv += (1j * w * X).real
                out.frequencies, out.fit_share = freqs, share
    res.set_state(q + dq, v + dv)
    return out


def _mean_tangent(res: _Residual, q: np.ndarray, v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping averaged along the rigid rotation over the sampled span: the meshes' stiffness, and a
    sliced mesh's tilt stiffness and coupling, vary over the mesh cycle; their mean, not their value at the start
    position, answers the excitation lines."""
    ts = t[0] + (t[-1] - t[0]) * (np.arange(TANGENT_SAMPLES) + 0.5) / TANGENT_SAMPLES
    pairs = [res.linearised(q + v * tk, v)[1:3] for tk in ts]
    return sum(k for k, _ in pairs) / len(pairs), sum(d for _, d in pairs) / len(pairs)


class HoldingSink:
    """A sink that holds the samples of a settling phase until the phase shows them steady.

    While ``holding``, :meth:`append` keeps the samples; :meth:`release` hands the held ones to ``target`` (they
    become part of the recording), :meth:`discard` drops them; afterwards samples pass straight through.
    """

    def __init__(self, target):
        self.target = target
        self.holding = True
        self._held: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}

    def add_group(self, topic, channel_names, units, description) -> None:
        self.target.add_group(topic, channel_names, units, description)

    def append(self, topic: str, t: np.ndarray, values: np.ndarray) -> None:
        if self.holding:
            self._held.setdefault(topic, []).append((np.asarray(t, float), np.atleast_2d(np.asarray(values, float))))
        else:
            self.target.append(topic, t, values)

    def flush(self) -> None:
        if not self.holding:
            self.target.flush()

    def samples(self, topic: str) -> tuple[np.ndarray, np.ndarray]:
        """The held times and values of ``topic``."""
        parts = self._held.get(topic, [])
        if not parts:
            return np.zeros(0), np.zeros((0, 0))
        return np.concatenate([t for t, _ in parts]), np.vstack([v for _, v in parts])

    def drop_before(self, t0: float) -> None:
        """Forget the held samples before ``t0``."""
        for topic in list(self._held):
            t, v = self.samples(topic)
            keep = t >= t0
            self._held[topic] = [(t[keep], v[keep])] if keep.any() else []

    def release(self) -> None:
        """Hand everything held to the target and pass samples through from now on."""
        for topic, parts in self._held.items():
            for t, v in parts:
                if len(t):
                    self.target.append(topic, t, v)
        self._held.clear()
        self.holding = False
        self.target.flush()

    def discard(self) -> None:
        """Drop everything held and pass samples through from now on."""
        self._held.clear()
        self.holding = False


@dataclass
class Settling:
    """How a settling phase ended.

    Attributes
    ----------
    settled : bool
        The residual fell below the tolerance.
    residual : float
        Non-periodic residual between the last two windows (:func:`~mbs_gearbox.analysis.stationarity.band_residual`).
    band_hz : float
        Centre of the band where it occurred [Hz].
    window : float
        Window length [s].
    whole_periods : bool
        The windows span whole periods of the excitation (else the residual includes the steady modulation).
    discarded : float
        Simulated time dropped before the two steady windows [s].
    """

    settled: bool
    residual: float
    band_hz: float
    window: float
    whole_periods: bool
    discarded: float

    def describe(self) -> str:
        if self.settled:
            return (
                f"steady: non-periodic residual {100 * self.residual:.2g} % of the fluctuation RMS "
                f"({self.band_hz:g} Hz band, windows of {1e3 * self.window:.4g} ms)"
            )
        return (
            f"NOT steady: non-periodic residual {100 * self.residual:.2g} % of the fluctuation RMS "
            f"({self.band_hz:g} Hz band) after {self.discarded + 2 * self.window:.4g} s of settling"
        )


def residual_channels(topics) -> list[tuple[str, slice]]:
    """The recorded channels whose band levels show a steady state: every bearing force and housing point
    velocity (a mesh force where a gearbox has neither)."""
    out = [(t, slice(0, 3)) for t in topics if t.startswith("/bearing/") or t.startswith("/housing/point/")]
    return out or [(t, slice(1, 2)) for t in topics if t.startswith("/mesh/")]


def settle(
    sim, hold: HoldingSink, window: float, tolerance: float, longest: float, f_max: float, whole_periods: bool = True
) -> Settling:
    """Run windows of ``window`` [s] until two consecutive ones show every :func:`residual_channels` signal
    steady (band residual <= ``tolerance``), or until more than ``longest`` [s] would be dropped. The samples of
    the last two windows stay held in ``hold`` (the caller releases or discards them)."""
    from ..analysis.stationarity import band_residual

    channels = residual_channels(sim.sensors.groups)
    t0 = sim.time
    sim.run(2 * window, desc="settle")
    discarded = 0.0
    while True:
        now = sim.time
        a, b = [], []
        for topic, cols in channels:
            t, v = hold.samples(topic)
            a.append(v[(t >= now - 2 * window) & (t < now - window), cols])
            b.append(v[(t >= now - window) & (t < now), cols])
        n = min(min(len(x) for x in a), min(len(x) for x in b)) if channels else 0
        if n < 16:
            return Settling(True, 0.0, float("nan"), window, whole_periods, discarded)
        A, B = np.hstack([x[:n] for x in a]), np.hstack([x[:n] for x in b])
        t_a, _ = hold.samples(channels[0][0])
        fs = 1.0 / float(np.median(np.diff(t_a)))
        r, band = band_residual(A, B, fs, f_max)
        if r <= tolerance or discarded + window > longest + 1e-12:
            return Settling(r <= tolerance, r, band, window, whole_periods, now - t0 - 2 * window)
        hold.drop_before(now - window)
        discarded += window
        sim.run(window, desc="settle")
