"""Time-parallel run-ups (mbs_gearbox.simulate.segments, mbs_gearbox.studies.segmented_runup).

The reference of the segmented run-up is the sequential one of the same model and ramp: a quasi-stationary
run-up forgets its start after the overlap, so the joined recording must carry the same order content, the same
shaft angles and the same file layout.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import mbs_gearbox
from mbs_gearbox.analysis.orders import order_cuts
from mbs_gearbox.model import load
from mbs_gearbox.record import Run, read_attachments, read_metadata
from mbs_gearbox.record import topics as T
from mbs_gearbox.record.reader import RecordedGroup
from mbs_gearbox.simulate.operating_point import RunupArgs, run_runup
from mbs_gearbox.simulate.segments import (
    ANGLE_SAMPLES,
    JOIN_SHARE,
    START_AMPLITUDE,
    SegmentPlan,
    _check_join,
    decay_overlap,
)
from mbs_gearbox.studies.segmented_runup import run_segmented_runup

#: the quick start's acceleration (1000 -> 3000 rpm in 0.5 s) over 0.2 s of ramp (two segments of 0.1 s, longer
#: than the 87 ms overlap), rigid housing (cheap)
RAMP = {"from_rpm": 1000.0, "to_rpm": 1800.0, "ramp_time": 0.2}
#: the quick start's whole run-up, for plans
QUICK_RAMP = RunupArgs(from_rpm=1000.0, to_rpm=3000.0, ramp_time=0.5, rigid_housing=True)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The sequential run-up and the same run-up in 2 segments on a local 2-worker cluster (segments kept)."""
    d = tmp_path_factory.mktemp("parallel_runup")
    model = load("models/quickstart.toml")
    seq = run_runup(model, output=d / "seq.mcap", rigid_housing=True, progress=False, **RAMP)
    par = run_segmented_runup(
        model, d / "par.mcap", 2, RunupArgs(rigid_housing=True, **RAMP), n_workers=2, keep_segments=True, progress=False
    )
    return model, seq, par


def _cuts(run: Run, topic: str, channel: int, orders: list[float]):
    g = run.group(topic)
    _, angle = run.input_angle(g.time)
    return order_cuts(g.time, g.values[:, channel], angle, orders, block_revolutions=1)


def test_segmented_order_cuts_match_sequential(runs):
    """Order cuts of the mesh order and its second harmonic of every bearing force channel of the joined run-up
    agree with the sequential run-up's within 0.5 dB over the recorded range, at the same speeds.

    Catches: a theta0 off by half a tooth or any mesh phase error (the second segment's mesh excitation would
    be shifted against the shafts' angle: order amplitudes change where excitations add), a time offset at the
    join (block speeds shift), an overlap too short (the second segment's start transient of the 450 Hz mode
    rings into the 2nd mesh harmonic), a wrong acceleration of a segment (speeds differ)."""
    model, seq, par = runs
    a, b = Run(seq.output), Run(par.run.output)
    k = a.require_kinematics()
    order = next(iter(k.meshes.values())).order
    topics = a.topics_of(T.BEARING_FORCE)
    assert topics and topics == b.topics_of(T.BEARING_FORCE)
    worst = 0.0
    for topic in topics:
        for c in range(3):
            ca, cb = _cuts(a, topic, c, [order, 2 * order]), _cuts(b, topic, c, [order, 2 * order])
            assert ca.amplitude.shape == cb.amplitude.shape
            np.testing.assert_allclose(cb.speed, ca.speed, rtol=1e-9)
            keep = ca.amplitude > 1e-6 * ca.amplitude.max()  # channels a symmetry leaves empty
            db = 20 * np.log10(cb.amplitude[keep] / ca.amplitude[keep])
            worst = max(worst, float(np.abs(db).max()))
    assert worst < 0.5, f"order cuts differ by up to {worst:.3f} dB"


def test_segmented_shaft_angles_continuous_and_joins_checked(runs):
    """Every shaft angle of the joined run-up equals the sequential one's at the same times (well below one
    sample of rotation), its samples lie on the sequential time grid, and the join is checked and continuous.

    Catches: theta0 not reaching the driven shafts (their angles would start at the static STE offset from 0), a
    ramp angle off by any part of a tooth, a time offset of one sample (an angle difference of omega dt), a
    join that drops or repeats samples, a join check that is missing or never run."""
    model, seq, par = runs
    a, b = Run(seq.output), Run(par.run.output)
    for topic in a.topics_of(T.SHAFT_SPEED):
        ga, gb = a.group(topic), b.group(topic)
        assert ga.time.shape == gb.time.shape
        np.testing.assert_allclose(gb.time, ga.time, rtol=0, atol=1e-9)
        omega = np.abs(ga.channel("speed")).max()
        step = float(read_metadata(seq.output)["run"]["step_size_s"])
        jump = np.abs(gb.channel("angle") - ga.channel("angle")).max()
        assert jump < ANGLE_SAMPLES * omega * step, f"{topic}: angles differ by {jump:.3g} rad"
    joins = json.loads(read_metadata(par.run.output)["run"]["joins"])
    assert len(joins) == 1 and joins[0]["continuous"], joins
    assert joins[0]["residual"] <= model.solver.settle_tolerance
    assert math.isclose(joins[0]["time"], par.plan.hold + par.plan.segments[1].begin)


def test_joined_file_reads_like_sequential(runs):
    """The joined file has the sequential file's topics (block and preview), channels, units, metadata records
    and attachments, the whole run-up's operating point and status, and record.Run reads it as a run-up.

    Catches: a join written by hand that forgets the previews or a record, the segment's operating point
    left in the joined file, a missing status or overlap record."""
    _, seq, par = runs
    a, b = Run(seq.output), Run(par.run.output)
    assert a.topics == b.topics
    for topic in a.topics:
        ia, ib = a.topic_info(topic), b.topic_info(topic)
        assert (ia.channels, ia.units, ia.description) == (ib.channels, ib.units, ib.description)
    assert b.is_runup and b.status == "completed" and b.is_complete
    assert b.operating_point == a.operating_point
    assert set(read_metadata(seq.output)) == set(read_metadata(par.run.output))
    assert set(read_attachments(seq.output)) == set(read_attachments(par.run.output))
    assert b.modes is not None and b.modes.speeds_rpm == a.modes.speeds_rpm
    assert json.loads(read_metadata(par.run.output)["run"]["overlap"])["seconds"] == par.plan.overlap.seconds


def test_resume_reruns_only_the_missing_segment(runs, tmp_path):
    """With resume, a deleted segment file is run again and the completed one is kept as it is (its file is not
    rewritten); the join then matches the first one.

    Catches: resume that reruns every segment, or none (then the join would fail on the missing file), and a
    completed-segment test that accepts a segment of another plan."""
    model, _, par = runs
    paths = par.plan.segment_paths(par.run.output)
    kept = paths[0].stat().st_mtime_ns
    paths[1].unlink()
    again = mbs_gearbox.runup(  # through the public API, as a user resumes
        model,
        RAMP["from_rpm"],
        RAMP["to_rpm"],
        RAMP["ramp_time"],
        output=par.run.output,
        rigid_housing=True,
        segments=2,
        workers=1,
        resume=True,
        keep_segments=True,
    )
    assert paths[0].stat().st_mtime_ns == kept and paths[1].is_file()
    md = read_metadata(again.output)["run"]
    assert [s["index"] for s in json.loads(md["segments"])] == [0, 1]
    assert json.loads(md["joins"])[0]["continuous"]


def test_overlap_rule():
    """ln(A/tol) / (zeta omega) of the slowest-decaying elastic mode: the rigid-body mode (0 Hz) and modes above
    max_frequency are left out, an undamped elastic mode is an error.

    Catches: the overlap from the lowest mode instead of the slowest-decaying one (900 Hz at 0.2 % decays slower
    than 420 Hz at 2 %), a rigid-body mode taken as elastic (infinite overlap)."""
    f, z = np.array([0.0, 420.0, 900.0, 9000.0]), np.array([0.0, 0.02, 0.002, 1e-4])
    o = decay_overlap(f, z, 0.01, 4000.0)
    assert o.mode == 2
    assert math.isclose(o.seconds, math.log(START_AMPLITUDE / 0.01) / (0.002 * 2 * math.pi * 900.0))
    with pytest.raises(ValueError, match="no damping"):
        decay_overlap(np.array([420.0]), np.array([0.0]), 0.01, 4000.0)


def test_join_check_reports_a_time_offset():
    """The join check flags two segments whose samples are offset by one sample (shaft angle of the second one
    a sample of rotation ahead), and passes the same signal without the offset.

    Catches: a join check that compares nothing or only band levels (a one-sample offset leaves band levels
    unchanged)."""
    step, w = 1e-5, 600.0
    t = np.arange(4000) * step
    plan = SegmentPlan({"hold": 0.0, "from_rpm": 1.0, "to_rpm": 1.0, "time": 1.0}, step, (), None, True)
    plan = replace(plan, overlap=decay_overlap(np.array([400.0]), np.array([0.05]), 0.01, 1e3))

    def groups(lag: int):
        x = np.sin(2 * np.pi * 500 * (t + lag * step))[:, None] * np.ones((1, 3))
        return {
            "/shaft/in/speed": RecordedGroup(
                "/shaft/in/speed",
                t,
                np.c_[w * (t + lag * step), np.full_like(t, w)],
                ("angle", "speed"),
                ("rad", "rad/s"),
                "",
            ),
            "/bearing/b/force": RecordedGroup("/bearing/b/force", t, x, ("x", "y", "z"), ("N",) * 3, ""),
        }

    same = _check_join(1, t[-1] + step, groups(0), groups(0), 0.02, True, w, plan, 1e4)
    shifted = _check_join(1, t[-1] + step, groups(0), groups(1), 0.02, True, w, plan, 1e4)
    assert same.continuous and same.angle_jump_rad == 0.0
    assert not shifted.continuous and "JUMP" in shifted.describe()
    assert math.isclose(shifted.angle_jump_rad, w * step, rel_tol=1e-6)


def test_plan_segments_boundaries_and_angles():
    """The segments tile the ramp on whole steps, each starts one overlap (rounded down to a step) before its
    part at the ramp's speed there, and its ramp angle is the sequential run-up's drive angle at that time
    (``SpeedProfile.angle`` of the sequential profile, an independent formula); more segments than the overlap
    allows is an error naming the fix; each segment simulates JOIN_SHARE of its part longer than the one before.

    Catches: a ramp angle that forgets the hold (off by omega0 H), boundaries off the step grid (samples of two
    segments on different grids), a segment that starts after its part begins (no overlap), gaps between parts,
    an equal split of the ramp (the segments after the first would simulate one overlap longer and all wait for the
    whole join at the end)."""
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.simulate.segments import plan_segments

    model = load("models/quickstart.toml")
    plan, _ = plan_segments(model, 3, QUICK_RAMP)
    w0, alpha = 1000.0 * math.pi / 30, 2000.0 * math.pi / 30 / 0.5
    sequential = SpeedProfile(w0, alpha, hold=plan.hold)
    segs = plan.segments
    assert segs[0].begin == 0.0 and segs[-1].end == 0.5 and segs[0].ramp_angle is None
    for a, b in zip(segs, segs[1:]):
        assert a.end == b.begin
    for s in segs[1:]:
        for x in (s.begin, s.end, s.ramp_start):
            assert abs(x / plan.step - round(x / plan.step)) < 1e-6
        assert 0.0 <= s.begin - s.ramp_start - plan.overlap.seconds < plan.step + 1e-12
        assert math.isclose(s.from_rpm * math.pi / 30, sequential.speed(plan.hold + s.ramp_start), rel_tol=1e-12)
        assert math.isclose(s.ramp_angle, sequential.angle(plan.hold + s.ramp_start), rel_tol=1e-12)
    # segment 0 simulates its hold and part, another its overlap and part (no hold), each JOIN_SHARE of its part
    # longer than the one before (it finishes when the join of the one before is done)
    simulated = [plan.hold + segs[0].end] + [s.ramp_time for s in segs[1:]]
    assert plan.growth == 1 + JOIN_SHARE
    for a, b, s in zip(simulated, simulated[1:], segs):
        assert abs(b - a - JOIN_SHARE * (s.end - s.begin)) < 2 * plan.step + 1e-12, simulated
    # many segments: the growth is halved until the first keeps half an equal share; parts still tile the ramp
    many, _ = plan_segments(model, 5, QUICK_RAMP)
    assert 1.0 <= many.growth < 1 + JOIN_SHARE and many.segments[0].end >= 0.5 * 0.5 / 5 - many.step
    assert all(a.end == b.begin for a, b in zip(many.segments, many.segments[1:]))
    with pytest.raises(ValueError, match="less ramp than the overlap"):
        plan_segments(model, 8, QUICK_RAMP)


def test_segmented_runup_with_a_record_rate(tmp_path):
    """With ``solver.record_rate`` at every 2nd step, the joined run-up samples at exactly the sequential run-up's
    times (one grid of multiples of the sample period, though segment 1 starts recording without settling), its
    mesh-order cuts agree within 0.5 dB and its join is continuous; a rate that is no whole number of steps per
    sample is refused naming the key.

    Catches: segments whose sensor clocks start at their own first step (samples offset by a fraction of the
    period: the join would hold samples between the sequential ones), a join check that takes the step for the
    sample period (band levels at twice the frequency), a segment start off the sample grid."""
    from mbs_gearbox.simulate.segments import plan_segments

    model = load("models/quickstart.toml")
    rate = 0.5 / model.solver.step
    decimated = replace(model, solver=replace(model.solver, record_rate=rate))
    seq = run_runup(decimated, output=tmp_path / "seq.mcap", rigid_housing=True, progress=False, **RAMP)
    par = run_segmented_runup(
        decimated, tmp_path / "par.mcap", 2, RunupArgs(rigid_housing=True, **RAMP), n_workers=2, progress=False
    )
    a, b = Run(seq.output), Run(par.run.output)
    topic = a.topics_of(T.BEARING_FORCE)[0]
    ta, tb = a.group(topic).time, b.group(topic).time
    assert np.allclose(np.diff(ta), 1 / rate) and len(ta) == len(tb)
    np.testing.assert_allclose(tb, ta, rtol=0, atol=1e-3 * model.solver.step)
    order = next(iter(a.require_kinematics().meshes.values())).order
    ca, cb = _cuts(a, topic, 0, [order]), _cuts(b, topic, 0, [order])
    assert float(np.abs(20 * np.log10(cb.amplitude / ca.amplitude)).max()) < 0.5
    assert all(j.continuous for j in par.run.summary["joins"])
    odd = replace(model, solver=replace(model.solver, record_rate=0.3 / model.solver.step))
    with pytest.raises(ValueError, match="record_rate"):
        plan_segments(odd, 2, RunupArgs(rigid_housing=True, **RAMP))
