"""Readers (and writers) of measured runs: CSV, UFF 58/58b (pyuff) and MCAP.

All readers convert every channel to SI with the table of :mod:`.units`; a unit that is not
in the table is an error naming the file, the channel and the unit.

CSV format (``docs/measured-data.md``)::

    # sample_rate_hz: 10000          <- or a first column "time_s"
    # test: run-up 1000-3500 rpm     <- any "# key: value" line is metadata
    B1_Fx [kN],B1_Fy [kN],tacho [V]
    0.0123,-0.4410,4.98
    ...

UFF: one dataset 58 (or 58b, binary) per channel, function type 1 (time response); the
channel name is ID line 1, the unit is the ordinate axis units label (record 9 field 6).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .channels import Channel, MeasuredRun
from .units import canonical_unit

_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*\[(?P<unit>[^\]]*)\]\s*$")


def _timing(t: np.ndarray, rtol: float = 1e-3) -> dict[str, object]:
    """``sample_rate``/``t0`` when ``t`` is uniform to ``rtol`` of the step (printed time
    columns carry round-off), else the explicit times."""
    if t.size > 2:
        d = np.diff(t)
        step = (t[-1] - t[0]) / (t.size - 1)
        if step > 0 and np.max(np.abs(d - step)) <= rtol * step + 1e-15:
            return {"sample_rate": 1.0 / step, "t0": float(t[0])}
    return {"time_s": np.asarray(t, dtype=float)}


def read_csv(path: str | os.PathLike) -> MeasuredRun:
    """Read a measured run from CSV (format in the module docstring).

    Missing values may be written ``nan`` or left empty; they are kept as NaN and flagged
    by conditioning.
    """
    path = str(path)
    meta: dict[str, str] = {}
    header: list[str] | None = None
    n_skip = 0
    with open(path, encoding="utf-8") as f:
        for line in f:
            n_skip += 1
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                key, sep, value = s[1:].partition(":")
                if sep:
                    meta[key.strip()] = value.strip()
                continue
            header = [h.strip() for h in s.split(",")]
            break
    if header is None:
        raise ValueError(f"{path}: no header line with channel names")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=n_skip, ndmin=2)
    except ValueError:
        data = np.genfromtxt(path, delimiter=",", skip_header=n_skip, ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {len(header)} header columns but {data.shape[1]} data columns")
    cols = list(range(len(header)))
    if header[0] == "time_s":
        timing = _timing(data[:, 0])
        cols = cols[1:]
        if "sample_rate_hz" in meta:
            raise ValueError(f"{path}: give either a 'time_s' column or '# sample_rate_hz', not both")
    elif "sample_rate_hz" in meta:
        try:
            fs = float(meta["sample_rate_hz"])
        except ValueError:
            raise ValueError(f"{path}: '# sample_rate_hz: {meta['sample_rate_hz']}' is not a number") from None
        timing = {"sample_rate": fs, "t0": float(meta.get("t0_s", 0.0))}
    else:
        raise ValueError(
            f"{path}: no time base; add a first column 'time_s' or a header line '# sample_rate_hz: <rate>'"
        )
    channels = {}
    for j in cols:
        m = _HEADER.match(header[j])
        if m is None:
            raise ValueError(f"{path}: column {j + 1} header {header[j]!r} must be 'name [unit]', e.g. 'B1_Fx [kN]'")
        name = m["name"]
        if name in channels:
            raise ValueError(f"{path}: channel {name!r} appears twice")
        channels[name] = Channel.from_file_unit(name, data[:, j], m["unit"], path, **timing)
    return MeasuredRun(channels, path, meta)


def write_csv(
    path: str | os.PathLike,
    signals: dict[str, tuple[np.ndarray, str]],
    sample_rate: float | None = None,
    time: np.ndarray | None = None,
    metadata: dict[str, str] | None = None,
) -> None:
    """Write channels (values in the given file units) in the CSV format of :func:`read_csv`.

    Parameters
    ----------
    signals : dict of str to (ndarray, str)
        Channel name -> (values, unit).
    sample_rate, time
        Exactly one: a uniform rate [Hz] (``# sample_rate_hz``) or a ``time_s`` column.
    metadata : dict, optional
        Written as ``# key: value`` lines.
    """
    if (sample_rate is None) == (time is None):
        raise ValueError("give exactly one of sample_rate and time")
    names = list(signals)
    cols = [np.asarray(signals[k][0], dtype=float) for k in names]
    head = [f"{k} [{signals[k][1]}]" for k in names]
    lines = [f"# {k}: {v}" for k, v in (metadata or {}).items()]
    if time is not None:
        cols.insert(0, np.asarray(time, dtype=float))
        head.insert(0, "time_s")
    else:
        lines.append(f"# sample_rate_hz: {sample_rate!r}")
    fmt = (["%.15g"] if time is not None else []) + ["%.10g"] * len(names)
    np.savetxt(
        path, np.column_stack(cols), delimiter=",", fmt=fmt, header="\n".join(lines + [",".join(head)]), comments=""
    )
    # np.savetxt prefixes nothing with comments="", so the '# ' lines are written verbatim


def read_uff(path: str | os.PathLike) -> MeasuredRun:
    """Read time-response datasets 58/58b of a UFF file (one channel per dataset)."""
    import pyuff

    path = str(path)
    sets = pyuff.UFF(path).read_sets()
    sets = [sets] if isinstance(sets, dict) else list(sets)
    channels: dict[str, Channel] = {}
    for i, s in enumerate(sets):
        if s.get("type") != 58:
            continue
        name = str(s.get("id1", "")).strip()
        if not name or name.upper() == "NONE":
            name = f"{str(s.get('rsp_ent_name', 'NONE')).strip()}:{s.get('rsp_node')}:{s.get('rsp_dir')}"
        if s.get("func_type") != 1:
            raise ValueError(
                f"{path}: dataset {i} ({name!r}) has function type {s.get('func_type')}, only 1 (time response) is read"
            )
        unit = str(s.get("ordinate_axis_units_lab", "")).strip()
        if not unit or unit.upper() == "NONE":
            raise ValueError(
                f"{path}: dataset {i} ({name!r}) has no ordinate units label (record 9 field 6); the unit is required"
            )
        x_unit = str(s.get("abscissa_axis_units_lab", "s")).strip() or "s"
        if canonical_unit(x_unit) != "s" and x_unit.upper() != "NONE":
            raise ValueError(f"{path}: dataset {i} ({name!r}) abscissa unit {x_unit!r}; a time axis in s is needed")
        if name in channels:
            raise ValueError(f"{path}: channel {name!r} appears twice")
        data = np.real(np.asarray(s["data"]))
        channels[name] = Channel.from_file_unit(name, data, unit, path, **_timing(np.asarray(s["x"], dtype=float)))
    if not channels:
        raise ValueError(f"{path}: no dataset 58 (time response) found")
    return MeasuredRun(channels, path, {})


def write_uff(
    path: str | os.PathLike,
    signals: dict[str, tuple[np.ndarray, str]],
    sample_rate: float,
    binary: bool = True,
    t0: float = 0.0,
) -> None:
    """Write channels as UFF 58 (``binary=False``) or 58b datasets, one per channel.

    The file must not exist yet (pyuff's ``mode='overwrite'`` wrote broken binary files;
    ``mode='add'`` on a new file works, ENGINE-NOTES).
    """
    import pyuff

    if os.path.exists(path):
        raise ValueError(f"{path} exists; write_uff writes new files only")
    uff = pyuff.UFF(str(path))
    for node, (name, (values, unit)) in enumerate(signals.items(), start=1):
        values = np.asarray(values, dtype=float)
        x = t0 + np.arange(values.size) / sample_rate
        uff.write_sets(
            pyuff.prepare_58(
                binary=int(binary),
                func_type=1,
                id1=name,
                rsp_ent_name=name[:10] or "NONE",
                rsp_node=node,
                rsp_dir=0,
                ref_node=0,
                ref_dir=0,
                ref_ent_name="NONE",
                data=values,
                x=x,
                abscissa_spacing=1,
                abscissa_spec_data_type=17,
                abscissa_axis_units_lab="s",
                ordinate_spec_data_type=1,
                ordinate_axis_units_lab=unit,
                orddenom_spec_data_type=0,
                z_axis_spec_data_type=0,
            ),
            mode="add",
        )


def read_mcap_run(path: str | os.PathLike) -> MeasuredRun:
    """Read a run recorded by mbs_gearbox (``docs/recording.md``) as a measured run.

    Channels are named ``<topic>/<channel>`` (e.g. ``/bearing/B1/force/Fx``,
    ``/shaft/input/speed/speed``); only bearing forces, housing point velocities and shaft
    speeds are read (the quantities a test measures).
    """
    from ..record import Run
    from ..record import topics as T

    # recorded topic kinds that carry measurable quantities, and the channels read from them
    measurable = (
        (T.BEARING_FORCE, ("Fx", "Fy", "Fz")),
        (T.HOUSING_POINT_VELOCITY, ("vx", "vy", "vz")),
        (T.SHAFT_SPEED, ("speed",)),
    )
    run = Run(path)
    path = str(path)
    wanted = {topic: names for kind, names in measurable for topic in run.topics_of(kind)}
    channels = {}
    for topic, g in run.read(sorted(wanted)).items():
        timing = _timing(g.time, rtol=1e-6)  # simulation times: accumulated steps
        for c, u in zip(g.channels, g.units):
            if c in wanted[topic]:
                name = f"{topic}/{c}"
                channels[name] = Channel.from_file_unit(name, g.channel(c), u, path, **timing)
    if not channels:
        raise ValueError(f"{path}: no bearing force, housing point or shaft speed topics")
    meta = {f"{rec}.{k}": v for rec, d in run.records.items() for k, v in d.items()}
    return MeasuredRun(channels, path, meta)


def load_measured(path: str | os.PathLike) -> MeasuredRun:
    """Read a measured run, choosing the reader by suffix (.csv, .uff/.unv, .mcap)."""
    suffix = Path(path).suffix.lower()
    readers = {".csv": read_csv, ".uff": read_uff, ".unv": read_uff, ".mcap": read_mcap_run}
    if suffix not in readers:
        raise ValueError(f"{path}: unknown measured-data suffix {suffix!r}; allowed: {', '.join(readers)}")
    return readers[suffix](path)
