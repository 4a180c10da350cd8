"""Render ``docs/recording.md`` (what a recording holds) from the vocabulary of :mod:`.topics`."""

from __future__ import annotations

from . import topics as T

_INTRO = """# What a run records (MCAP layout)

Every simulation writes one MCAP file with `mbs_gearbox.record.Recorder`. Signals are protobuf
`mbs_gearbox.record.SampleBlock` messages (many samples per message), one topic per signal group,
read back with `mbs_gearbox.record.Run(path)` (metadata, topics by kind, `run.group(topic)` as numpy
arrays `.time`, `.values`, `.channels`, `.units`, attachments) or file-level with
`mbs_gearbox.record.read_mcap(path)`. Any standard MCAP reader with the protobuf decoder reads them too.
Each topic also has a decimated preview topic `{preview}<topic>` (one message per sample with
named fields) that Foxglove plots directly.

The topic tables of this page are generated from the recording vocabulary
`mbs_gearbox.record.topics` (`python -m mbs_gearbox.record.docs`), which the writers and the
readers use for every topic name, so they list exactly what is written and read.

## Topics

"""

_RECORDS = """
Shaft names, pair names, bearing names, mount names and point names are those of the model file.

## Metadata records

- `{run}`: `model_hash` (SHA-256 of the model file), `step_size_s`, `operating_point` (JSON:
  `{{"kind": "operating_point", "speed_rpm", "torque", "duration"}}` or
  `{{"kind": "runup", "from_rpm", "to_rpm", "time", "torque"}}`), package versions, `status`, solver
  statistics (steps, Newton iterations, Jacobian updates, wall time), and `resumed_from` for a resumed run.
  A run-up segment (`runup --segments`) has `ramp_angle` (input shaft angle where its ramp starts [rad]) in its
  `operating_point`; the joined run-up has the whole run-up's, and `segments` (JSON list: per segment its speeds,
  global ramp start and joined interval [s], steps, wall time), `overlap` (JSON: the rule, `seconds`, the `mode`
  that sets it with `frequency_hz`, `damping_ratio`, `tolerance`) and `joins` (JSON list: per join its `time`
  [s], `speed_rpm`, compared `window` [s], band-level `residual` and `band_hz`, `angle_jump_rad` against
  `angle_limit_rad`, `tolerance`, `continuous`) and `segmented_wall_time_s` (of the whole segmented run).
  `status` is `running` while the run records (a file left so by a killed process is partial, see below),
  then `completed`, `failed: <message>` or `interrupted at t = <time> s of <end> s` (SIGINT or SIGTERM);
  `recover` writes `recovered (process ended at t = <last sample> s)` and keeps the old one under
  `status_before_recovery`. The file holds two `{run}` records, at the start and at the end; readers take the
  last.
- `{gearbox}`: JSON under the key `{key}` describing the kinematics needed for order analysis:
  `{kinematics}`.
- `{modes}` (runs, run-ups and harmonic sweeps): JSON under the key `{modes_key}`, the coupled natural
  frequencies of the gearbox linearised at its static state, at the operating speed or at speeds over the
  range: `{modes_layout}`; mode types `torsional`, `lateral`, `axial`, `housing panel`, `housing rigid`,
  `shaft elastic`; whirl `forward`, `backward` or `""`. Read with `Run(path).modes`.
- `{ste}` (runs and run-ups): JSON under the key `{ste_key}`, per gear pair the table the mesh force law
  interpolates at its static force: `{{pair: {{"position": mesh position [0, 1), "ste_m", "stiffness_N_per_m",
  "static_force_N"}}}}`. Read with `Run(path).mesh_ste`.

## Attachments

- `{model}`: the model file as loaded.
- `{solver}`: the solver settings used.
- `{surface}` (flexible housing only): `nodes` (n, 3) m, `faces` (n_f, 3) node indices,
  `normals` (n_f, 3) outward unit normals, `areas` (n_f,) m², `face_modes` (n_f, m) normal
  displacement of each face per unit modal coordinate, `face_rigid` (n_f, 6) normal velocity of each
  face per unit frame velocity `[vx, vy, vz, wx, wy, wz]`, so that the surface normal velocity is
  `v_n = face_rigid @ frame_velocity + face_modes @ qd` (small rotations); `point_names` (n_p,),
  `point_modes` (n_p, 3, m) and `point_rigid` (n_p, 3, 6) for the named points likewise.
- `{restart}<time in ns, 20 digits>` (media type `application/x-npz`), one per recorded chunk: the state a
  resumed run continues from (`mbs_gearbox.record.restart`; arrays `a_ode2`, `a_ode2_t`, `a_ode2_tt`,
  `a_a_algorithmic`, `a_ae`, `a_ode1`, `a_data`, the time, and an `info` JSON with the run's model hash,
  operating point, step size, housing and settling options, the start of the recorded part, the steady start's
  and the settling's outcome, the sensor clock, the solver statistics, the recorder's per-topic state and the
  summary's running statistics). It is written right after the chunk's samples are on disk, so the messages
  before it in file order are the whole recording up to its time. `read_attachments` leaves these out unless
  called with `restart_states=True`.

## Partial recordings, recovery, resume

A run flushes its samples and writes a restart state after every recorded chunk (`{solver}`: `chunk`),
from the moment its recording starts: an operating point's two steady windows handed to the recorder, a
run-up's start shown steady (the first restart state lies there). Stopped by SIGINT or SIGTERM, it completes
the current time step, writes what it sampled, closes the file (summary and footer) and sets
`status = "interrupted at t = ... s of ... s"`. A killed process (SIGKILL, a crash) leaves the file without
summary and footer: the standard reader's `make_reader(f).iter_messages()` refuses it,
`mbs_gearbox.record.read_mcap` reads it front to back up to the last complete record, and
`mbs-gearbox recover FILE.mcap` rewrites that readable part as a complete, indexed file. Either way only the
chunk that was being computed is lost (a process killed after a chunk's samples are flushed but
before its restart state is written keeps that chunk's samples; a resume redoes the chunk from the restart
state before it). `report` and `compare` warn on such files (`report` at the top of
`summary.md`, under `warning` in `summary.json` and in every figure title).

`mbs-gearbox run ... --resume FILE.mcap` (or `runup`) with the model and options of the stopped run checks
them against the file's last restart state (an error names what differs), builds the system as before,
copies the file's messages up to that state and continues; it neither solves the steady start nor settles
again (the state lies inside the recorded part). The result is the recording an uninterrupted run would have
written, message for message. A run stopped before its recording started (while it settles; what it sampled
then is kept, but without a restart state) starts over.

## Harmonic sweep

`mbs-gearbox harmonic` writes the steady-state response over a speed range in the same format. The
log time of every message is the **input speed in rpm read as seconds** (1 s = 1 rpm). Amplitudes are
peak amplitudes; a channel `<line>` holds one excitation line, `{upper}` the upper effective estimate
over all lines. Metadata `{run}` (`operating_point` of kind `harmonic_sweep`), `{harmonic}`
(`speed_axis`, `lines`, `orders`, `amplitudes`) and `{modes}`; attachments `{model}` and, with a flexible housing,
`{surface}`.

"""


# one line in the page, as the JSON it describes
_KINEMATICS = (
    '{"input_shaft": name, "shafts": {name: {"ratio": speed/input speed}}, '
    '"meshes": {pair: {"driving_shaft", "driven_shaft", "z_driving", "z_driven", '
    '"order": mesh order of the input shaft}}, '
    '"bearings": {name: {"shaft", "orders": {"BPFO", "BPFI", "BSF", "FTF"} per revolution of its shaft}}}'
)


_MODES = (
    '{"speeds_rpm": [...], "fmax_hz": the solver\'s max_frequency (modes at or below it), '
    '"modes": [{"frequency_hz", "type", "whirl", "damping_ratio"} per speed], "note": why none were recorded}'
)


def _item(kind: T.TopicKind) -> str:
    return kind.pattern.format(f"<{kind.item}>") if kind.item else kind.pattern


def _channels(kind: T.TopicKind) -> str:
    if kind.layout == "fixed":
        return ", ".join(f"`{c}`" for c in kind.channels)
    if kind.layout == "numbered":
        return f"`{kind.channels[0]}0` ..."
    lines = ["<line>"] + ([T.UPPER] if kind.layout == "lines+upper" else [])
    return ", ".join(f"`{ln}.{c}`" if c else f"`{ln}`" for ln in lines for c in kind.channels)


def _units(kind: T.TopicKind) -> str:
    return kind.units[0] if len(set(kind.units)) == 1 else ", ".join(kind.units)


def table(kinds: tuple[T.TopicKind, ...]) -> str:
    """Markdown table of topic kinds: topic, channels, units, meaning."""
    out = ["| topic | channels | units | meaning |", "|---|---|---|---|"]
    for k in kinds:
        meaning = f"{k.meaning} ({k.condition})" if k.condition else k.meaning
        out.append(f"| `{_item(k)}` | {_channels(k)} | {_units(k)} | {meaning} |")
    return "\n".join(out) + "\n"


def render() -> str:
    """The Markdown page ``docs/recording.md``."""
    names = dict(
        run=T.RUN_RECORD,
        gearbox=T.GEARBOX_RECORD,
        key=T.GEARBOX_KEY,
        harmonic=T.HARMONIC_RECORD,
        model=T.MODEL_ATTACHMENT,
        solver=T.SOLVER_SETTINGS_ATTACHMENT,
        surface=T.HOUSING_SURFACE_ATTACHMENT,
        restart=T.RESTART_ATTACHMENT_PREFIX,
        upper=T.UPPER,
        kinematics=_KINEMATICS,
        modes=T.MODES_RECORD,
        modes_key=T.MODES_KEY,
        modes_layout=_MODES,
        ste=T.MESH_STE_RECORD,
        ste_key=T.MESH_STE_KEY,
    )
    return (
        _INTRO.format(preview=T.PREVIEW_PREFIX)
        + table(T.RUN_TOPICS)
        + _RECORDS.format(**names)
        + table(T.HARMONIC_TOPICS)
    )


if __name__ == "__main__":
    print(render(), end="")
