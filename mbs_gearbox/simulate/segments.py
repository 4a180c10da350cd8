"""A run-up in segments that run at the same time, joined into one recording.

A run-up at a moderate acceleration is quasi-stationary: what happened more than a few decay times of the
slowest-decaying mode ago no longer shows in the response. :func:`plan_segments` splits the speed ramp of a
run-up into ``n`` intervals of ramp time ``[tau_i, tau_{i+1}]`` (whole steps). Segment 0 is the run-up's own start
(steady start at the start speed, the hold that shows it steady, the ramp up to ``tau_1``). Segment ``i > 0``
starts steady (:func:`~.steady_state.steady_start`, through :func:`~.operating_point.run_runup`) at the speed of
the ramp at ``tau_i - overlap`` and ramps at once (no hold: its overlap is its settling, and its join is checked)
with the same acceleration up to ``tau_{i+1}``; its first ``overlap`` of ramp, where its start transient decays,
is not part of the joined result. Each segment simulates (segment 0 its hold and part, another its overlap and
part) :data:`JOIN_SHARE` of its part longer than the one before: a segment is joined as soon as it and those
before it are complete (:class:`SegmentJoin`), while later ones still run, and the last join is short.

A segment's shafts turn as the whole run-up's do: the input shaft's angle at the segment's ramp start is the
run-up's angle at that time (``ramp_angle`` of :func:`~.operating_point.run_runup`), so the mesh phase, the ripple
orders and an imbalance carry on.

**Overlap rule**: ``overlap = ln(A / tol) / (zeta omega)`` of the slowest-decaying elastic mode of the coupled
linear model at the start speed below ``solver.max_frequency`` (modes below :data:`RIGID_HZ` are rigid-body
modes and left out), ``tol = solver.settle_tolerance``, ``A =`` :data:`START_AMPLITUDE`: a start transient of that
mode up to ``A`` times the steady fluctuation has fallen to ``tol`` of the fluctuation when the segment's part of
the result begins. (With ``A = 1`` the quick start's join at 4000 rpm/s differed by 2.1 % in the 500 Hz band,
above its 1 % tolerance: the kink where a segment's ramp starts rings the 450 Hz mode at about twice the
steady level; with ``A = 10`` by 0.2 %, as the decay predicts.)

:class:`SegmentJoin` writes the joined recording through the :class:`~mbs_gearbox.record.Recorder`: the topics,
channel metadata, preview topics, attachments and metadata records of a sequential run-up, the global times and
the global operating point, the summary statistics of the joined samples. Each join is checked on the overlap,
which both neighbouring segments record (:class:`JoinCheck`): the shaft angles, and the band levels of every
bearing force and housing point velocity (:func:`~mbs_gearbox.analysis.stationarity.band_residual`) over the
last whole excitation periods before the join. The checks go into the ``run`` metadata (``segments``,
``overlap``, ``joins``), a jump above the tolerance as such.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from mbs_gearbox.frequency.modes import run_records
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import derive, prepare
from mbs_gearbox.record import Recorder, channel_metadata, read_attachments, read_mcap, read_metadata, recording_state
from mbs_gearbox.record import topics as T
from mbs_gearbox.simulate.operating_point import (
    LONGEST_WINDOW,
    RunningStats,
    RunResult,
    RunupArgs,
    run_runup,
    runup_operating_point,
    solver_metadata,
    start_phase,
)
from mbs_gearbox.simulate.steady_state import residual_channels, settle_window

#: modes below this natural frequency [Hz] are rigid-body (or controller) modes, not elastic ones
RIGID_HZ = 1.0
#: a segment's start transient (the steady start's remainder, the kink where its ramp starts) as a multiple of the
#: steady fluctuation in a band, that the overlap lets decay to the settling tolerance
START_AMPLITUDE = 10.0
#: the join of a segment's part as a share of the time its worker took to simulate it (the two-stage gearbox,
#: every step recorded: 2.8 s to read and write a recorded second, 46 s to simulate it on one of two busy cores,
#: ``scripts/bench/bench_parallel_runup.py``); each segment simulates this share of its part longer than the one
#: before, so that it finishes when the join of the earlier ones is done
JOIN_SHARE = 0.06
#: largest difference of a shaft angle between two segments on their overlap, in samples of its rotation
#: (|d theta| <= ANGLE_SAMPLES |omega| dt): a time offset of one sample shows as one
ANGLE_SAMPLES = 0.1


@dataclass(frozen=True)
class Overlap:
    """The overlap of a segmented run-up and the mode that sets it.

    Attributes
    ----------
    seconds : float
        ``ln(START_AMPLITUDE / tolerance) / (zeta omega)`` [s].
    mode : int
        Index of the mode among the coupled modes (sorted by frequency).
    frequency_hz, damping_ratio : float
    tolerance : float
    """

    seconds: float
    mode: int
    frequency_hz: float
    damping_ratio: float
    tolerance: float

    def describe(self) -> str:
        return (
            f"overlap {1e3 * self.seconds:.4g} ms = ln({START_AMPLITUDE:g}/{self.tolerance:g}) / (zeta omega) of mode "
            f"{self.mode + 1} ({self.frequency_hz:.1f} Hz, zeta {self.damping_ratio:.3g}), the slowest-decaying "
            "elastic mode"
            if self.mode >= 0
            else f"overlap {1e3 * self.seconds:.4g} ms (given)"
        )


def decay_overlap(frequency_hz: np.ndarray, damping_ratio: np.ndarray, tolerance: float, f_max: float) -> Overlap:
    """The overlap after which every elastic mode up to ``f_max`` [Hz] has decayed from :data:`START_AMPLITUDE` to
    ``tolerance``: ``ln(START_AMPLITUDE / tolerance) / min(zeta omega)`` over the modes in ``[RIGID_HZ, f_max]``.

    Raises
    ------
    ValueError
        No elastic mode in range, or one without damping (its start transient never decays).

    Examples
    --------
    A 2 % mode at 420 Hz decays with 1 / (zeta omega) = 19 ms; from 10 to 0.01 in ln(1000) = 6.9 of those:

    >>> o = decay_overlap(np.array([0.0, 420.0, 900.0]), np.array([0.0, 0.02, 0.01]), 0.01, 4000.0)
    >>> o.mode, round(o.seconds, 4)
    (1, 0.1309)
    """
    f, z = np.asarray(frequency_hz, float), np.asarray(damping_ratio, float)
    elastic = np.flatnonzero((f >= RIGID_HZ) & (f <= f_max))
    if not elastic.size:
        raise ValueError(f"no elastic mode between {RIGID_HZ} Hz and max_frequency {f_max} Hz to set the overlap")
    rate = z[elastic] * 2 * np.pi * f[elastic]
    k = int(elastic[np.argmin(rate)])
    if not z[k] > 0:
        raise ValueError(
            f"mode {k + 1} ({f[k]:.1f} Hz) has no damping (zeta {z[k]:g}): a segment's start transient never decays"
        )
    rate = z[k] * 2 * np.pi * f[k]
    return Overlap(float(math.log(START_AMPLITUDE / tolerance) / rate), k, float(f[k]), float(z[k]), tolerance)


def coupled_overlap(prepared, speed_rpm: float, tolerance: float, rigid_housing: bool) -> Overlap:
    """:func:`decay_overlap` of the coupled modes of the linear model at ``speed_rpm``."""
    from mbs_gearbox.frequency.linear_model import linear_model
    from mbs_gearbox.frequency.modes import gearbox_modes

    lm = linear_model(prepared.model, rigid_housing=rigid_housing, prepared=prepared)
    modes = gearbox_modes(lm, speed_rpm * math.pi / 30.0)
    return decay_overlap(modes.frequency_hz, modes.damping_ratio, tolerance, prepared.model.solver.max_frequency)


@dataclass(frozen=True)
class Segment:
    """One segment of a run-up; times are ramp times of the whole run-up [s] (0 = where its ramp starts).

    Attributes
    ----------
    index : int
    ramp_start : float
        Where the segment's own ramp starts (``begin - overlap``, 0 for segment 0).
    begin, end : float
        The interval of the ramp the segment gives the joined result.
    from_rpm, to_rpm : float
        Its speed at ``ramp_start`` and ``end``.
    ramp_angle : float or None
        The input shaft's angle at ``ramp_start`` (None for segment 0: the run-up's own start).
    """

    index: int
    ramp_start: float
    begin: float
    end: float
    from_rpm: float
    to_rpm: float
    ramp_angle: float | None

    @property
    def ramp_time(self) -> float:
        return self.end - self.ramp_start


@dataclass(frozen=True)
class SegmentPlan:
    """A run-up split into segments (:func:`plan_segments`).

    Attributes
    ----------
    op : dict
        The whole run-up's recorded operating point (with its ``hold`` [s]).
    step : float
        Time step [s].
    segments : tuple of Segment
    overlap : Overlap
    rigid_housing : bool
    growth : float
        Each segment's simulated time over the one before's, per part: ``1 + JOIN_SHARE`` (less for many segments).
    sample_period : float
        Of the recorded signals [s], a whole number of steps (the step when every step is recorded).
    """

    op: dict
    step: float
    segments: tuple[Segment, ...]
    overlap: Overlap
    rigid_housing: bool
    growth: float = 1.0
    sample_period: float = 0.0

    @property
    def hold(self) -> float:
        return float(self.op["hold"])

    def speed_rpm(self, tau: float) -> float:
        """Input speed [rpm] at ramp time ``tau`` (the run-up's start and end speed exactly at 0 and its end)."""
        a, b, T_ramp = self.op["from_rpm"], self.op["to_rpm"], self.op["time"]
        return b if tau >= T_ramp else a + (b - a) * (tau / T_ramp)

    def speed(self, tau: float) -> float:
        """Input speed [rad/s] at ramp time ``tau``."""
        return self.speed_rpm(tau) * math.pi / 30.0

    def angle(self, tau: float) -> float:
        """Input shaft angle [rad] at ramp time ``tau`` of a run-up that starts at angle 0 at t = 0."""
        w0 = self.op["from_rpm"] * math.pi / 30.0
        return w0 * (self.hold + tau) + 0.5 * (self.speed(tau) - w0) * tau

    def segment_paths(self, output: Path) -> list[Path]:
        """The segment files beside ``output``: ``<stem>.seg00.mcap``, ..."""
        output = Path(output)
        return [output.with_name(f"{output.stem}.seg{s.index:02d}{output.suffix}") for s in self.segments]


def plan_segments(
    model: GearboxModel, n: int, runup: RunupArgs, overlap: float | None = None
) -> tuple[SegmentPlan, object]:
    """Split the run-up ``runup`` into ``n`` segments.

    The boundaries lie on whole steps, and every segment starts on the run-up's sample grid (with
    ``solver.record_rate``, its sample period must be a whole number of steps). ``overlap`` [s]
    overrides the rule (module docstring). Returns the plan and the :class:`~mbs_gearbox.parts.PreparedGearbox`
    at the start speed (for :class:`SegmentJoin`).

    Raises
    ------
    ValueError
        ``n`` < 1; a model that records every n-th step only, has worm pairs, harmonic forces at fixed
        frequencies or no static state; segments shorter than the overlap.
    """
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"the number of segments must be an integer >= 1, got {n!r}")
    op = runup_operating_point(model, runup)
    rigid_housing = runup.rigid_housing
    step = float(runup.time_step if runup.time_step is not None else model.solver.step)
    period = step
    if model.solver.record_rate > 0 and 1.0 / model.solver.record_rate > step * (1 + 1e-9):
        period = 1.0 / model.solver.record_rate
        m = round(period / step)
        if abs(period / step - m) > 1e-6:
            raise ValueError(
                f"{model.path or 'model'}: solver.record_rate = {model.solver.record_rate:g} Hz samples every "
                f"{period / step:.4g} steps of {step:g} s; a segmented run-up needs a whole number of steps per "
                f"sample (record_rate = {1.0 / step:g} Hz / n, or 0 for every step), so that the samples of all "
                "segments lie on one time grid"
            )
        period = m * step
    fixed = [h.name for h in model.excitations.harmonic_force if h.frequencies]
    if fixed:
        raise ValueError(
            f"{model.path or 'model'}: harmonic forces {fixed} at fixed frequencies: their phase runs with each "
            "segment's own time, so a segmented run-up would restart it at every segment; run this model sequentially"
        )
    tol = model.solver.settle_tolerance if runup.settle_tolerance is None else runup.settle_tolerance
    parts = derive(model, torque=op["torque"])
    if any(p.geometry is None for p in parts.pairs):
        raise ValueError("a segmented run-up needs spur or helical gear pairs (the model has worm pairs)")
    prepared = prepare(model, op["torque"], op["from_rpm"], parts=parts, strict=False)
    if prepared.statics is None or op["from_rpm"] <= 0:
        raise ValueError("a segmented run-up needs a static state at a start speed > 0 to start each segment steady")
    T_ramp = float(op["time"])
    w0 = op["from_rpm"] * math.pi / 30.0
    if overlap is None:
        ov = coupled_overlap(prepared, op["from_rpm"], tol, rigid_housing)
    else:
        if not (math.isfinite(overlap) and overlap >= 0):
            raise ValueError(f"the overlap must be a finite number >= 0 s, got {overlap}")
        ov = Overlap(float(overlap), -1, float("nan"), float("nan"), tol)
    # segment 0 holds the start speed (its settling) and ramps its part, every other one ramps its overlap and its
    # part; each simulates JOIN_SHARE of its part longer than the one before, so that each is joined while the
    # next still runs (segment 0's hold depends on its ramp time, the settling window). Many segments would grow
    # the parts geometrically out of proportion: the growth is halved until segment 0 keeps at least half an
    # equal share and one overlap.
    hold, q = 0.0, 1.0 + JOIN_SHARE
    for _ in range(40):
        S = sum(q**k for k in range(n - 1))  # sum of the parts after the first, per part of segment 1
        part0 = (T_ramp - S * (hold - ov.seconds)) / (1.0 + S * q)
        if n > 1 and q > 1.0 and part0 < max(ov.seconds, 0.5 * T_ramp / n):
            q = 1.0 + 0.5 * (q - 1.0) if q - 1.0 > 1e-4 else 1.0
            continue
        b1 = step * round(min(T_ramp, max(0.0, part0)) / step)
        hold_b1 = start_phase(model, parts, w0, op["settle_time"], b1, step, True)[3]
        if hold_b1 == hold:
            break
        hold = hold_b1
    part1 = hold - ov.seconds + q * part0
    bounds = [0.0, b1] + [step * round((b1 + part1 * sum(q**k for k in range(i))) / step) for i in range(1, n - 1)]
    bounds = (bounds if n > 1 else [0.0]) + [T_ramp]
    op = dict(op, hold=hold)
    plan = SegmentPlan(op, step, (), ov, rigid_housing)
    segments = []
    for i in range(n):
        # a segment starts on the sample grid of the whole run-up (multiples of the sample period from its t = 0)
        start = 0.0 if i == 0 else period * math.floor((hold + bounds[i] - ov.seconds) / period + 1e-9) - hold
        start = step * round(start / step)
        if start < 0 or bounds[i + 1] <= bounds[i]:
            raise ValueError(
                f"{n} segments of a {T_ramp:.4g} s ramp leave segment {i} less ramp than the overlap "
                f"{ov.seconds:.4g} s before its part: use fewer segments or a longer ramp"
            )
        segments.append(
            Segment(
                i,
                start,
                bounds[i],
                bounds[i + 1],
                plan.speed_rpm(start),
                plan.speed_rpm(bounds[i + 1]),
                None if i == 0 else plan.angle(start),
            )
        )
    return SegmentPlan(op, step, tuple(segments), ov, rigid_housing, q, period), prepared


def run_segment(
    model: GearboxModel,
    plan: SegmentPlan,
    index: int,
    output: Path,
    time_step: float | None = None,
    settle_tolerance: float | None = None,
    progress: bool = False,
) -> RunResult:
    """Run segment ``index`` of ``plan`` into ``output``; a partial recording of it there (a lost worker's) is
    resumed."""
    s = plan.segments[index]
    output = Path(output)
    resume = output if output.is_file() and _resumable(output) else None
    return run_runup(
        model,
        from_rpm=s.from_rpm,
        to_rpm=s.to_rpm,
        ramp_time=s.ramp_time,
        torque=plan.op["torque"],
        output=output,
        rigid_housing=plan.rigid_housing,
        time_step=time_step,
        progress=progress,
        runup_name=plan.op["name"] or None,
        settle_time=plan.op["settle_time"],
        settle_tolerance=settle_tolerance,
        resume=resume,
        ramp_angle=s.ramp_angle,
        records=False,  # the joined file records the whole run-up's modes (runup_records)
        hold=None if index == 0 else 0.0,
    )


def runup_records(prepared, plan: SegmentPlan) -> dict[str, dict[str, str]]:
    """The metadata records of the whole run-up for the joined file (the modes over its speed range), by name."""
    return run_records(prepared, plan.op, rigid_housing=plan.rigid_housing)


def _resumable(path: Path) -> bool:
    st = recording_state(path)
    return not (st.complete and st.status == "completed")


def segment_state(path: Path, plan: SegmentPlan, index: int) -> str:
    """What ``path`` holds of segment ``index`` of ``plan``: ``"completed"`` (closed, status completed),
    ``"partial"`` (interrupted, failed or killed: a run resumes it), ``"other"`` (another run, or unreadable) or
    ``"missing"``."""
    path = Path(path)
    if not path.is_file():
        return "missing"
    try:
        st = recording_state(path)
        op = json.loads(read_metadata(path).get(T.RUN_RECORD, {}).get("operating_point", "{}"))
    except (ValueError, OSError):
        return "other"
    s = plan.segments[index]
    want = {"from_rpm": s.from_rpm, "to_rpm": s.to_rpm, "time": s.ramp_time, "torque": plan.op["torque"]}
    if not (all(op.get(k) == v for k, v in want.items()) and op.get("ramp_angle") == s.ramp_angle):
        return "other"
    return "completed" if st.complete and st.status == "completed" else "partial"


@dataclass(frozen=True)
class JoinCheck:
    """The comparison of two neighbouring segments on the last window of their overlap before a join.

    Attributes
    ----------
    join : int
        Between segments ``join - 1`` and ``join``.
    time : float
        Global time of the join [s].
    speed_rpm : float
    window : float
        Compared window before the join [s].
    whole_periods : bool
        The window spans whole periods of the excitation.
    residual : float
        Largest change of a band level of a bearing force or housing point velocity between the two segments,
        a share of the fluctuation RMS (:func:`~mbs_gearbox.analysis.stationarity.band_residual`).
    band_hz : float
        Centre of the band where it occurred.
    angle_jump_rad : float
        Largest difference of a shaft angle between the two segments on the window.
    angle_limit_rad : float
        :data:`ANGLE_SAMPLES` samples of that shaft's rotation.
    tolerance : float
    """

    join: int
    time: float
    speed_rpm: float
    window: float
    whole_periods: bool
    residual: float
    band_hz: float
    angle_jump_rad: float
    angle_limit_rad: float
    tolerance: float

    @property
    def continuous(self) -> bool:
        return self.residual <= self.tolerance and self.angle_jump_rad <= self.angle_limit_rad

    def describe(self) -> str:
        head = f"join {self.join} at t = {self.time:.6g} s ({self.speed_rpm:.6g} rpm)"
        levels = (
            f"band levels differ by {100 * self.residual:.2g} % of the fluctuation RMS ({self.band_hz:g} Hz band, "
            f"{1e3 * self.window:.4g} ms{'' if self.whole_periods else ', not whole periods'})"
        )
        angles = f"shaft angles differ by up to {self.angle_jump_rad:.3g} rad (limit {self.angle_limit_rad:.3g} rad)"
        if self.continuous:
            return f"{head}: continuous; {levels}; {angles}"
        return f"{head}: JUMP above the settling tolerance {100 * self.tolerance:g} %: {levels}; {angles}"


def _check_join(
    join: int, t_join: float, prev: dict, nxt: dict, window: float, whole: bool, speed: float, plan: SegmentPlan, f_max
) -> JoinCheck:
    """Compare the samples of two segments (global times) on ``[t_join - window, t_join)``."""
    from mbs_gearbox.analysis.stationarity import band_residual

    step = plan.step

    def on_window(g):
        k = np.rint(g.time / step).astype(np.int64)
        keep = (k >= round((t_join - window) / step)) & (k < round(t_join / step))
        return k[keep], g.values[keep]

    def pair(topic):
        (ka, va), (kb, vb) = on_window(prev[topic]), on_window(nxt[topic])
        common, ia, ib = np.intersect1d(ka, kb, return_indices=True)
        return va[ia], vb[ib]

    jump, limit = 0.0, float("inf")
    for topic in prev:
        if (T.SHAFT_SPEED.item_of(topic) is None and T.ROTOR_SPEED.item_of(topic) is None) or topic not in nxt:
            continue
        a, b = pair(topic)
        if len(a):
            d = float(np.abs(a[:, 0] - b[:, 0]).max())
            lim = ANGLE_SAMPLES * float(np.abs(a[:, 1]).mean()) * step
            if d / lim > jump / limit:
                jump, limit = d, lim
    A, B = [], []
    for topic, cols in residual_channels([t for t in prev if t in nxt]):
        a, b = pair(topic)
        A.append(a[:, cols])
        B.append(b[:, cols])
    n = min(len(x) for x in A + B) if A else 0
    if n >= 16:
        fs = 1.0 / max(step, plan.sample_period)
        r, band = band_residual(np.hstack([x[:n] for x in A]), np.hstack([x[:n] for x in B]), fs, min(f_max, 0.45 * fs))
    else:
        r, band = float("inf"), float("nan")
    tol = plan.overlap.tolerance
    return JoinCheck(join, t_join, speed * 30 / math.pi, window, whole, float(r), float(band), jump, limit, tol)


def _shift(path: Path, plan: SegmentPlan, index: int) -> float:
    """Global minus local time of a segment's samples [s] (whole steps)."""
    op = json.loads(read_metadata(path)[T.RUN_RECORD]["operating_point"])
    s = plan.segments[index]
    return plan.step * round((plan.hold + s.ramp_start - float(op["hold"])) / plan.step)


class SegmentJoin:
    """The joined recording of a segmented run-up, written as its segments come in (in order): the join of
    segment ``k`` runs while later segments are still simulated.

    Opening takes the layout (topics, channel metadata, attachments, records) from segment 0's completed file;
    ``records`` replace or add metadata records of it by name (the ``modes`` over the whole run-up's speed range
    and the ``mesh_ste``, which the segments leave out). :meth:`add` appends the next segment's part and checks its
    join (:class:`JoinCheck`); :meth:`close` writes the ``run`` metadata and returns the joined run's result (its
    notes hold the overlap rule and every join's check). A join closed before its last segment is recorded as
    failed, with everything added so far.
    """

    def __init__(
        self,
        plan: SegmentPlan,
        paths: list[Path],
        output: Path,
        prepared,
        records: dict[str, dict[str, str]] | None = None,
    ):
        self.wall = 0.0
        wall0 = time.perf_counter()
        self.plan, self.paths, self.prepared = plan, [Path(p) for p in paths], prepared
        self.output = Path(output)
        layout = channel_metadata(self.paths[0])
        self.blocks = [t for t, m in layout.items() if "source_topic" not in m]
        previews = {m["source_topic"]: float(m["preview_rate_hz"]) for m in layout.values() if "source_topic" in m}
        meta0 = read_metadata(self.paths[0])
        self.run0 = run0 = meta0[T.RUN_RECORD]
        base = {
            k: v for k, v in run0.items() if not k.startswith("solver.") and k not in ("steady_state", "resumed_from")
        }
        base.update(operating_point=json.dumps(plan.op, sort_keys=True), status="running")
        self.base = base
        block_size = int(layout[self.blocks[0]]["block_size"])
        self.rec = Recorder(block_size=block_size).open(self.output, base, read_attachments(self.paths[0]))
        records = records or {}
        for name, record in meta0.items():
            if name != T.RUN_RECORD:
                self.rec.add_metadata(name, records.get(name, record))
        for name, record in records.items():
            if name not in meta0:
                self.rec.add_metadata(name, record)
        self.sink = RunningStats(self.rec)
        for topic in self.blocks:
            m = layout[topic]
            self.sink.add_group(
                topic,
                json.loads(m["channel_names"]),
                json.loads(m["units"]),
                m.get("description", ""),
                preview_rate=previews.get(topic),
            )
        self.checks: list[JoinCheck] = []
        self.segments_md: list[dict] = []
        self.totals = {"steps": 0, "newton_iterations": 0, "jacobian_updates": 0, "wall_time": 0.0}
        self.simulated, self.samples = 0.0, 0
        self.t_first: float | None = None
        self.t_last: float | None = None
        self.tail: dict | None = None
        self.next = 0
        self.closed = False
        self.wall += time.perf_counter() - wall0

    def add(self, index: int) -> JoinCheck | None:
        """Append segment ``index`` (the next one, its file completed); returns the check of its join (None for
        segment 0)."""
        if index != self.next:
            raise ValueError(f"segments join in order: the next is segment {self.next}, not {index}")
        wall0 = time.perf_counter()
        plan, model = self.plan, self.prepared.model
        f_max = model.solver.max_frequency
        s, path = plan.segments[index], self.paths[index]
        n = len(plan.segments)
        shift = _shift(path, plan, s.index)
        if s.index == 0 and shift != 0.0:
            raise ValueError(f"{path.name}: segment 0 holds its start speed {shift:+.6g} s longer than planned")
        data = {t: replace(g, time=g.time + shift) for t, g in read_mcap(path, topics=self.blocks).items()}
        md = read_metadata(path)[T.RUN_RECORD]
        solver = {k: json.loads(md[f"solver.{k}"]) for k in (*self.totals, "simulated_time") if f"solver.{k}" in md}
        t_begin = plan.hold + s.begin
        check = None
        if s.index > 0:
            w = _join_window(model, self.prepared.parts, plan, s.begin, f_max)
            check = _check_join(s.index, t_begin, self.tail, data, *w, plan.speed(s.begin), plan, f_max)
            self.checks.append(check)
        lo = -math.inf if s.index == 0 else t_begin - 0.5 * plan.step
        hi = math.inf if s.index == n - 1 else plan.hold + s.end - 0.5 * plan.step
        for topic in self.blocks:
            g = data.get(topic)
            if g is None:
                continue
            keep = (g.time >= lo) & (g.time < hi)
            self.sink.append(topic, g.time[keep], g.values[keep])
            if topic == self.blocks[0] and keep.any():
                self.samples += int(keep.sum())
                self.t_first = g.time[keep][0] if self.t_first is None else self.t_first
                self.t_last = g.time[keep][-1]
        if s.index < n - 1:  # what the next join compares: the window before it
            w_next = _join_window(model, self.prepared.parts, plan, plan.segments[s.index + 1].begin, f_max)[0]
            t_next = plan.hold + s.end
            self.tail = {}
            for topic, g in data.items():
                keep = (g.time >= t_next - w_next - plan.step) & (g.time < t_next)
                self.tail[topic] = replace(g, time=g.time[keep], values=g.values[keep])
        for k in self.totals:
            self.totals[k] += solver.get(k, 0)
        self.simulated += solver.get("simulated_time", 0.0)
        self.segments_md.append(
            {
                "index": s.index,
                "file": path.name,
                "from_rpm": s.from_rpm,
                "to_rpm": s.to_rpm,
                "ramp_start_s": plan.hold + s.ramp_start,
                "joined_from_s": t_begin if s.index else None,
                "joined_to_s": plan.hold + s.end,
                "steps": solver.get("steps", 0),
                "wall_time_s": solver.get("wall_time", 0.0),
            }
        )
        self.next += 1
        self.wall += time.perf_counter() - wall0
        return check

    def close(self, wall_time: float | None = None, status: str | None = None) -> RunResult:
        """Write the ``run`` metadata (``status`` default: completed after the last segment, else failed) and
        close the file; ``wall_time`` [s] of the whole segmented run is recorded."""
        wall0 = time.perf_counter()
        plan, run0 = self.plan, self.run0
        if status is None:
            status = "completed" if self.next == len(plan.segments) else "failed: the join did not finish"
        summary: dict = dict(self.totals)
        summary.update(
            simulated_time=self.simulated,
            recorded_time=float(self.t_last - self.t_first) if self.t_last is not None else 0.0,
            samples=self.samples,
            us_per_step=1e6 * self.totals["wall_time"] / max(self.totals["steps"], 1),
            newton_iterations_per_step=self.totals["newton_iterations"] / max(self.totals["steps"], 1),
        )
        for k in ("settle", "steady_start"):
            if f"solver.{k}" in run0:
                summary[k] = json.loads(run0[f"solver.{k}"])
        summary.update(self.sink.figures())
        md = dict(self.base, status=status, **solver_metadata(summary))
        if "steady_state" in run0:
            md["steady_state"] = run0["steady_state"]
        md.update(
            segments=json.dumps(self.segments_md),
            overlap=json.dumps({"rule": f"ln({START_AMPLITUDE:g}/tol) / (zeta omega)", **asdict(plan.overlap)}),
            joins=json.dumps([dict(asdict(c), continuous=c.continuous) for c in self.checks]),
        )
        if wall_time is not None:
            md["segmented_wall_time_s"] = repr(float(wall_time))
        self.rec.add_metadata(T.RUN_RECORD, md)
        self.rec.close()
        self.closed = True
        self.wall += time.perf_counter() - wall0
        summary.update(
            name=plan.op["name"],
            speed_rpm=plan.op["from_rpm"],
            torque=plan.op["torque"],
            housing=run0.get("housing", "?"),
            step_size=plan.step,
            status=status,
            steady_state=run0.get("steady_state", ""),
            notes=[plan.overlap.describe()] + [c.describe() for c in self.checks],
            joins=self.checks,
            join_wall_time=self.wall,
        )
        return RunResult(self.output, "run-up", summary)


def _join_window(model, parts, plan: SegmentPlan, tau: float, f_max: float) -> tuple[float, bool]:
    """The compared window before the join at ramp time ``tau``: whole periods of the excitation at its speed
    (:func:`~.steady_state.settle_window`), at most the overlap (where both segments record the ramp)."""
    window, whole = settle_window(model, parts, plan.speed(tau), f_max, LONGEST_WINDOW)
    if window > plan.overlap.seconds:
        return plan.overlap.seconds, False
    return window, whole
