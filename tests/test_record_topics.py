"""The recording vocabulary (``mbs_gearbox.record.topics``) against the file format it names.

The reference is the layout recordings have always had (``docs/recording.md`` as first written, and
the channels ``frequency.harmonic`` writes): files recorded before the vocabulary existed must keep
parsing to the same kind, item, channels and units.
"""

from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.record import topics as T
from mbs_gearbox.record.docs import render

ROOT = Path(__file__).resolve().parents[1]

_FM = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
_VW = ("vx", "vy", "vz", "wx", "wy", "wz")
# topic, kind key, item, channels, units: the table of docs/recording.md as first committed (d031418)
LEGACY = [
    ("/shaft/input/speed", "shaft_speed", "input", ("angle", "speed"), ("rad", "rad/s")),
    ("/mesh/stage1/dte", "mesh_dte", "stage1", ("dte", "force", "position"), ("m", "N", "-")),
    ("/bearing/B3_front/force", "bearing_force", "B3_front", _FM, ("N",) * 3 + ("N m",) * 3),
    ("/mount/foot_1/force", "mount_force", "foot_1", ("Fx", "Fy", "Fz"), ("N",) * 3),
    ("/housing/frame_velocity", "housing_frame_velocity", None, _VW, ("m/s",) * 3 + ("rad/s",) * 3),
    ("/housing/point/top/velocity", "housing_point_velocity", "top", ("vx", "vy", "vz"), ("m/s",) * 3),
    ("/drive/torque", "drive_torque", None, ("torque",), ("N m",)),
]


def test_docs_are_generated_from_the_vocabulary() -> None:
    """Catches a topic, channel or unit changed in the vocabulary but not in ``docs/recording.md``."""
    doc = ROOT / "docs" / "recording.md"
    assert doc.read_text() == render(), "docs/recording.md is stale: run python -m mbs_gearbox.record.docs"


@pytest.mark.parametrize("topic, key, item, channels, units", LEGACY)
def test_recordings_of_the_documented_layout_parse(topic, key, item, channels, units) -> None:
    """A renamed topic, a reordered channel or a changed unit would make old recordings unreadable
    or misread (e.g. ``Mx`` read as ``Fz``); the name function must build the documented topic."""
    kind, got_item = T.parse(topic)
    assert (kind.key, got_item) == (key, item)
    assert kind.channel_names() == channels and kind.channel_units() == units
    assert kind.topic(item) == topic


def test_modal_topics_number_one_channel_per_mode() -> None:
    """``q0 ... q<m-1>`` dimensionless and ``qd0 ...`` in 1/s as documented; a wrong prefix or an
    off-by-one count would break the surface-velocity reconstruction of the reports."""
    assert T.parse("/housing/modal_coordinates")[0].channel_names(3) == ("q0", "q1", "q2")
    assert T.HOUSING_MODAL_COORDINATES.channel_units(2) == ("-", "-")
    assert T.parse("/housing/modal_velocities")[0].channel_names(2) == ("qd0", "qd1")
    assert T.HOUSING_MODAL_VELOCITIES.channel_units(2) == ("1/s", "1/s")


def test_harmonic_channels_are_the_ones_the_sweep_writes() -> None:
    """The sweep writes ``<line>``, ``upper`` for scalar amplitudes and ``<line>.F<a>`` then
    ``upper.F<a>`` for force vectors (``HarmonicResult.write_mcap``); ``/harmonic/frequency`` has no
    upper channel. A different order would pair amplitudes with the wrong line."""
    lines = ["mesh.h1", "mesh.h2"]
    assert T.HARMONIC_FREQUENCY.channel_names(lines) == ("mesh.h1", "mesh.h2")
    assert T.HARMONIC_ERP.channel_names(lines) == ("mesh.h1", "mesh.h2", "upper")
    assert T.HARMONIC_ERP_LEVEL.channel_units(lines) == ("dB re 1 pW",) * 3
    expected = tuple(f"{ln}.F{a}" for ln in lines + ["upper"] for a in "xyz")
    assert T.HARMONIC_BEARING_FORCE.channel_names(lines) == expected
    assert T.HARMONIC_MOUNT_FORCE.channel_names(lines) == expected
    assert T.parse("/harmonic/bearing/in_front/force_amplitude") == (T.HARMONIC_BEARING_FORCE, "in_front")
    assert T.parse("/harmonic/mesh/stage1/force_amplitude") == (T.HARMONIC_MESH_FORCE, "stage1")


def test_every_topic_belongs_to_exactly_one_kind() -> None:
    """Two patterns matching the same topic (e.g. a point topic read as a modal one) would make
    :func:`parse` depend on the order of the kinds."""
    for kind in T.KINDS.values():
        topic = kind.topic("x_1") if kind.item else kind.topic()
        assert [k.key for k in T.KINDS.values() if k.item_of(topic) is not None] == [kind.key]


def test_previews_and_foreign_topics_are_not_kinds() -> None:
    """A reader must skip the decimated copies and must not invent a kind for a foreign topic."""
    assert T.preview("/bearing/B1/force") == "/preview/bearing/B1/force"
    assert T.is_preview("/preview/bearing/B1/force") and not T.is_preview("/previewer/x")
    assert T.parse("/preview/bearing/B1/force") is None
    assert T.parse("/bearing/B1/force/extra") is None and T.parse("/bearing//force") is None
    assert T.items(["/preview/bearing/B9/force", "/bearing/B2/force", "/bearing/B1/force"], T.BEARING_FORCE) == [
        "B1",
        "B2",
    ]


def test_bad_names_and_counts_are_refused() -> None:
    """Each error names what was wrong instead of writing a topic no reader finds."""
    with pytest.raises(ValueError, match="without '/'"):
        T.bearing_force("a/b")
    with pytest.raises(ValueError, match="non-empty"):
        T.shaft_speed("")
    with pytest.raises(ValueError, match="single topic"):
        T.DRIVE_TORQUE.topic("x")
    with pytest.raises(ValueError, match="number of modes"):
        T.HOUSING_MODAL_COORDINATES.channel_names()
    with pytest.raises(ValueError, match="excitation lines"):
        T.HARMONIC_ERP.channel_names(3)
    with pytest.raises(ValueError, match="fixed channels"):
        T.BEARING_FORCE.channel_names(2)
    with pytest.raises(ValueError, match="single topic"):
        T.items(["/drive/torque"], T.DRIVE_TORQUE)


@pytest.mark.slow
def test_a_simulated_run_records_the_vocabulary(tmp_path) -> None:
    """The simulator's writer (``mbs/``) against the vocabulary: every recorded topic of a short
    rigid-housing run parses, with the kind's channels and units in the kind's order, and every shaft,
    pair and bearing of the model has its topic. Catches a sensor group added or changed with
    hand-written names."""
    from mbs_gearbox.model import load
    from mbs_gearbox.record import read_mcap
    from mbs_gearbox.simulate.operating_point import run_operating_point

    model = load(ROOT / "models" / "quickstart.toml")
    r = run_operating_point(model, duration=0.002, output=tmp_path / "r.mcap", rigid_housing=True, progress=False)
    groups = {t: g for t, g in read_mcap(r.output).items() if not T.is_preview(t)}
    for topic, g in groups.items():
        kind, _ = T.parse(topic)
        count = len(g.channels) if kind.layout == "numbered" else None
        assert (g.channels, g.units) == (kind.channel_names(count), kind.channel_units(count)), topic
        assert np.all(np.isfinite(g.values)), topic
    assert T.items(list(groups), T.SHAFT_SPEED) == sorted(s.name for s in model.shafts)
    assert T.items(list(groups), T.MESH_DTE) == sorted(p.name for p in model.gear_pairs)
    assert T.items(list(groups), T.BEARING_FORCE) == sorted(b.name for b in model.bearings)
    assert T.DRIVE_TORQUE.topic() in groups
