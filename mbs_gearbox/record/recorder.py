"""Streaming MCAP recorder for dense simulation signals.

Each signal group (a topic) gets a fixed-size block buffer; when it is full one
``SampleBlock`` message is written, so memory stays flat however long the run is. A
decimated preview topic per group (``/preview`` + topic, one message per sample with
named fields) lets Foxglove plot the run directly; it is low-pass filtered before the
decimation (:data:`PREVIEW_CUTOFF`), so that content above its rate is removed instead of
aliased into it.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from importlib import metadata as _pkg_metadata
from typing import IO

import numpy as np
from mcap.writer import CompressionType, Writer

from .restart import MEDIA_TYPE, restart_name
from .schema import (
    SAMPLE_BLOCK_NAME,
    SAMPLE_BLOCK_SCHEMA,
    VALUES_FIELD_NUMBER,
    SampleBlock,
    field_name,
    preview_message,
)
from .topics import PREVIEW_PREFIX, is_preview, preview

_COMPRESSION = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
#: Cut-off of the preview's anti-alias filter as a share of the preview rate (its Nyquist frequency is 0.5):
#: a 6th-order Butterworth low-pass, -60 dB an octave above the cut-off, where the preview rate folds back.
PREVIEW_CUTOFF = 0.2
PREVIEW_FILTER_ORDER = 6


def _varint(n: int) -> bytes:
    out = bytearray()
    while n > 0x7F:
        out.append((n & 0x7F) | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


def _packed_doubles(field_number: int, arr: np.ndarray) -> bytes:
    """Wire bytes of a packed ``repeated double`` field (empty array -> no bytes)."""
    if arr.size == 0:
        return b""
    data = np.ascontiguousarray(arr, dtype="<f8").tobytes()
    return _varint((field_number << 3) | 2) + _varint(len(data)) + data


def encode_block(times: np.ndarray, values: np.ndarray, channels: list[str]) -> bytes:
    """Serialize one ``SampleBlock``.

    The block stores ``t0`` and ``dt`` only when ``t0 + dt * arange(n)`` reproduces
    ``times`` bit for bit (so reading back is exact), otherwise the explicit times.

    Parameters
    ----------
    times : ndarray, shape (n,)
    values : ndarray, shape (n, n_channels)
    channels : list of str

    Returns
    -------
    bytes
        Identical to ``SampleBlock(...).SerializeToString()`` (fields in number order).
    """
    n = times.shape[0]
    t0 = float(times[0]) if n else 0.0
    dt = float((times[-1] - times[0]) / (n - 1)) if n > 1 else 0.0
    uniform = n > 1 and np.array_equal(t0 + dt * np.arange(n), times)
    head = SampleBlock(t0=t0, dt=dt if uniform else 0.0).SerializeToString()
    explicit = b"" if uniform or n <= 1 else _packed_doubles(3, times)
    tail = SampleBlock(n_channels=len(channels), channel_names=channels, n_samples=n).SerializeToString()
    return head + explicit + tail + _packed_doubles(VALUES_FIELD_NUMBER, values)


def _ns(t: float) -> int:
    if t < 0:
        raise ValueError(f"time t must be >= 0 s for MCAP log times, got {t}")
    return int(round(t * 1e9))


@dataclass
class _Group:
    topic: str
    channels: list[str]
    channel_id: int
    times: np.ndarray
    values: np.ndarray
    fill: int = 0
    preview_id: int | None = None
    preview_cls: type | None = None
    preview_fields: list[str] = field(default_factory=list)
    preview_step: float = 0.0
    preview_last_key: int = -1
    last_time: float = -np.inf
    preview_sos: np.ndarray | None = None
    preview_zi: np.ndarray | None = None


def run_metadata(
    model_hash: str, step_size: float, operating_point: dict[str, object], **extra: object
) -> dict[str, str]:
    """Run metadata record: model hash, step size, operating point and package versions.

    Parameters
    ----------
    model_hash : str
        Content hash of the model that produced the run.
    step_size : float
        Integrator step size [s].
    operating_point : dict
        Operating point (e.g. ``{"speed_rpm": 2000, "torque_Nm": 150}``), stored as JSON.
    **extra
        Further key/values, stored with ``str``.

    Returns
    -------
    dict of str to str
        MCAP metadata values are strings.

    Examples
    --------
    >>> md = run_metadata("abc123", 1e-5, {"speed_rpm": 2000})
    >>> md["step_size_s"], md["operating_point"]
    ('1e-05', '{"speed_rpm": 2000}')
    """
    md = {
        "model_hash": model_hash,
        "step_size_s": repr(float(step_size)),
        "operating_point": json.dumps(operating_point, sort_keys=True),
    }
    for pkg in ("mbs_gearbox", "exudyn", "numpy", "scipy", "mcap", "protobuf"):
        try:
            md[f"version.{pkg}"] = _pkg_metadata.version(pkg)
        except _pkg_metadata.PackageNotFoundError:
            md[f"version.{pkg}"] = "not installed"
    md.update({k: str(v) for k, v in extra.items()})
    return md


def open_output(path: str | os.PathLike) -> IO[bytes]:
    """Create or truncate ``path`` for writing, refusing a symbolic link (never written through) and a
    directory with a clear ``ValueError``."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0)
    if os.path.islink(path):
        raise ValueError(f"output {os.fspath(path)!r} is a symbolic link; refusing to write through it")
    if os.path.isdir(path):
        raise ValueError(f"output {os.fspath(path)!r} is a directory; give a file name (e.g. run.mcap)")
    try:
        fd = os.open(path, flags, 0o666)
    except OSError as exc:
        raise ValueError(f"cannot write output {os.fspath(path)!r}: {exc.strerror}") from exc
    return os.fdopen(fd, "wb")


class Recorder:
    """Write signal groups to an MCAP file in blocks of samples.

    Parameters
    ----------
    block_size : int
        Samples per ``SampleBlock`` message (1..1_000_000; 1,000-10,000 is a good range).
    compression : {"none", "zstd", "lz4"}
        Chunk compression. float64 simulation data barely compresses, hence "none".
    chunk_size : int
        MCAP chunk size in bytes.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "run.mcap")
    >>> with Recorder(block_size=100).open(path, {"model_hash": "x"}) as rec:
    ...     rec.add_group("/shaft/in/speed", ["omega"], ["rad/s"], "input speed")
    ...     rec.append("/shaft/in/speed", np.arange(250) * 1e-3, np.ones((250, 1)))
    """

    def __init__(self, block_size: int = 5000, compression: str = "none", chunk_size: int = 4 * 1024 * 1024) -> None:
        if not 1 <= block_size <= 1_000_000:
            raise ValueError(f"block_size must be in 1..1_000_000, got {block_size}")
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {sorted(_COMPRESSION)}, got {compression!r}")
        self.block_size = block_size
        self._compression = _COMPRESSION[compression]
        self._chunk_size = chunk_size
        self._stream: IO[bytes] | None = None
        self._writer: Writer | None = None
        self._groups: dict[str, _Group] = {}
        self._block_schema = 0
        #: Bytes of block payload written so far (for throughput figures).
        self.payload_bytes = 0

    # -- file -----------------------------------------------------------------------
    def open(
        self,
        path: str | os.PathLike,
        metadata: dict[str, str] | None = None,
        attachments: dict[str, bytes] | None = None,
    ) -> "Recorder":
        """Create the file, write the run metadata record ``"run"`` and the attachments.

        Attachments go first so that they survive a run that is killed later.
        Returns ``self`` (for ``with Recorder().open(...) as rec``).
        """
        if self._writer is not None:
            raise ValueError("Recorder is already open; close() it first")
        self._stream = open_output(path)
        self._writer = Writer(self._stream, chunk_size=self._chunk_size, compression=self._compression)
        self._writer.start(profile="", library="mbs_gearbox.record")
        self._block_schema = self._writer.register_schema(SAMPLE_BLOCK_NAME, "protobuf", SAMPLE_BLOCK_SCHEMA)
        if metadata:
            self.add_metadata("run", metadata)
        for name, data in (attachments or {}).items():
            self.add_attachment(name, data)
        return self

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Write an MCAP metadata record (all values must be ``str``)."""
        bad = [k for k, v in data.items() if not isinstance(v, str)]
        if bad:
            raise ValueError(f"metadata values must be str; keys {bad} are not")
        self._require_open().add_metadata(name, dict(data))

    def add_attachment(self, name: str, data: bytes, media_type: str = "application/octet-stream") -> None:
        """Write an MCAP attachment (model file, solver settings, matrices)."""
        self._require_open().add_attachment(
            create_time=0, log_time=0, name=name, media_type=media_type, data=bytes(data)
        )

    def _require_open(self) -> Writer:
        if self._writer is None:
            raise ValueError("Recorder is not open; call open(path, ...) first")
        return self._writer

    # -- groups ---------------------------------------------------------------------
    def add_group(
        self,
        topic: str,
        channel_names: list[str],
        units: list[str],
        description: str = "",
        preview_rate: float | None = 200.0,
    ) -> None:
        """Register a signal group (one topic of ``SampleBlock`` messages).

        Parameters
        ----------
        topic : str
            E.g. ``"/bearing/B1/force"``, ``"/mesh/stage1/dte"``, ``"/shaft/in/speed"``,
            ``"/housing/modal_coordinates"``.
        channel_names, units : list of str
            One unit string per channel, stored in the channel metadata.
        description : str
        preview_rate : float or None
            Rate [Hz] of the preview topic ``/preview<topic>``; ``None`` for no preview.
            The preview keeps the first sample in each ``1/preview_rate`` interval of the
            signal low-pass filtered at ``PREVIEW_CUTOFF * preview_rate`` (causal, so it lags
            a little: it is for looking, not for analysis).
        """
        writer = self._require_open()
        if not topic.startswith("/") or is_preview(topic):
            raise ValueError(f"topic must start with '/' and not with '{PREVIEW_PREFIX}/', got {topic!r}")
        if topic in self._groups:
            raise ValueError(f"topic {topic!r} is already registered")
        if len(channel_names) == 0 or len(units) != len(channel_names):
            raise ValueError(
                f"units ({len(units)}) must match channel_names ({len(channel_names)}), at least one channel"
            )
        meta = {
            "description": description,
            "channel_names": json.dumps(list(channel_names)),
            "units": json.dumps(list(units)),
            "block_size": str(self.block_size),
        }
        meta.update({f"unit.{c}": u for c, u in zip(channel_names, units)})
        cid = writer.register_channel(topic, "protobuf", self._block_schema, meta)
        g = _Group(
            topic, list(channel_names), cid, np.empty(self.block_size), np.empty((self.block_size, len(channel_names)))
        )
        if preview_rate:
            if preview_rate <= 0:
                raise ValueError(f"preview_rate must be > 0 Hz or None, got {preview_rate}")
            cls, name, schema = preview_message(topic, g.channels)
            sid = writer.register_schema(name, "protobuf", schema)
            g.preview_id = writer.register_channel(
                preview(topic),
                "protobuf",
                sid,
                {**meta, "source_topic": topic, "preview_rate_hz": repr(preview_rate)},
            )
            g.preview_cls, g.preview_fields = cls, [field_name(c) for c in g.channels]
            g.preview_step = 1.0 / preview_rate
        self._groups[topic] = g

    def append(self, topic: str, t: float | np.ndarray, values: np.ndarray) -> None:
        """Append one sample (``t`` scalar, ``values`` shape (n_channels,)) or many
        (``t`` shape (n,), ``values`` shape (n, n_channels)); times in s, increasing."""
        g = self._groups.get(topic)
        if g is None:
            raise ValueError(f"topic {topic!r} not registered; call add_group first")
        if np.ndim(t) == 0:
            self._append_one(g, float(t), values)
            return
        times = np.asarray(t, dtype=float)
        vals = np.asarray(values, dtype=float)
        if times.ndim != 1 or vals.shape != (times.shape[0], len(g.channels)):
            raise ValueError(
                f"values must have shape ({times.shape[0]}, {len(g.channels)}) "
                f"for topic {topic!r}, got {np.shape(values)}"
            )
        if times.size and (times[0] < g.last_time or np.any(np.diff(times) < 0)):
            raise ValueError(f"times of topic {topic!r} must be non-decreasing")
        if times.size == 0:
            return
        if g.preview_id is not None:
            self._preview(g, times, self._lowpass(g, times, vals))
        g.last_time = times[-1]
        pos = 0
        while pos < times.shape[0]:
            k = min(self.block_size - g.fill, times.shape[0] - pos)
            g.times[g.fill : g.fill + k] = times[pos : pos + k]
            g.values[g.fill : g.fill + k] = vals[pos : pos + k]
            g.fill += k
            pos += k
            if g.fill == self.block_size:
                self._emit(g)

    def _append_one(self, g: _Group, t: float, values: np.ndarray) -> None:
        # Per-step path of a solver callback: no temporary arrays beyond `values`.
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape != (len(g.channels),):
            raise ValueError(f"values must have shape ({len(g.channels)},) for topic {g.topic!r}, got {v.shape}")
        if t < g.last_time:
            raise ValueError(f"times of topic {g.topic!r} must be non-decreasing")
        if g.preview_id is not None:
            # the filter state must see every sample; the message only the first of each interval
            p = self._lowpass(g, np.array([t]), v[None, :])[0]
            key = math.floor(t / g.preview_step)
            if key > g.preview_last_key:
                g.preview_last_key = key
                self._preview_message(g, t, p)
        g.last_time = t
        g.times[g.fill] = t
        g.values[g.fill] = v
        g.fill += 1
        if g.fill == self.block_size:
            self._emit(g)

    def _emit(self, g: _Group) -> None:
        if g.fill == 0:
            return
        data = encode_block(g.times[: g.fill], g.values[: g.fill], g.channels)
        ns = _ns(float(g.times[0]))
        self._require_open().add_message(g.channel_id, log_time=ns, data=data, publish_time=ns)
        self.payload_bytes += len(data)
        g.fill = 0

    @staticmethod
    def _lowpass(g: _Group, times: np.ndarray, vals: np.ndarray) -> np.ndarray:
        """The anti-alias filter of the preview, its state carried from one append to the next. The filter
        is designed for the sample rate of the first append that shows one (two samples, or one after an
        earlier sample); until then, and where the samples come slower than the cut-off needs, the values
        pass unfiltered."""
        if g.preview_sos is None:
            steps = np.diff(times) if times.size > 1 else times[:1] - g.last_time
            dt = float(np.median(steps)) if steps.size and np.all(np.isfinite(steps)) else 0.0
            cutoff = PREVIEW_CUTOFF / g.preview_step
            if dt <= 0 or cutoff >= 0.45 / dt:
                return vals
            from scipy import signal  # on use: importing scipy.signal costs ~1 s

            g.preview_sos = signal.butter(PREVIEW_FILTER_ORDER, cutoff, fs=1.0 / dt, output="sos")
            # start on the first value, as if the signal had stood there: no start-up transient
            g.preview_zi = signal.sosfilt_zi(g.preview_sos)[:, :, None] * vals[0][None, None, :]
        from scipy.signal import sosfilt

        out, g.preview_zi = sosfilt(g.preview_sos, vals, axis=0, zi=g.preview_zi)
        return out

    def _preview(self, g: _Group, times: np.ndarray, vals: np.ndarray) -> None:
        keys = np.floor(times / g.preview_step).astype(np.int64)
        first = np.empty(keys.shape, bool)
        first[0] = keys[0] > g.preview_last_key
        first[1:] = keys[1:] > keys[:-1]
        g.preview_last_key = int(keys[-1])
        for i in np.flatnonzero(first):
            self._preview_message(g, float(times[i]), vals[i])

    def _preview_message(self, g: _Group, t: float, v: np.ndarray) -> None:
        msg = g.preview_cls(t=t, **dict(zip(g.preview_fields, v.tolist())))
        ns = _ns(t)
        self._require_open().add_message(g.preview_id, log_time=ns, data=msg.SerializeToString(), publish_time=ns)

    # -- restart states and resumed runs ----------------------------------------------
    def add_restart(self, t: float, data: bytes) -> None:
        """Write a restart state (:func:`~.restart.encode_restart` bytes) as attachment
        :func:`~.restart.restart_name` right after every sample appended so far is on disk, and flush."""
        self.flush()
        ns = _ns(t)
        self._require_open().add_attachment(
            create_time=0, log_time=ns, name=restart_name(t), media_type=MEDIA_TYPE, data=bytes(data)
        )
        self.flush()

    def copy_message(self, topic: str, log_time: int, publish_time: int, data: bytes) -> None:
        """Write a message of another recording as it is, on this recording's channel of the same topic (a
        block topic or its preview): how a resumed run takes over the recorded part."""
        source = topic[len(PREVIEW_PREFIX) :] if topic.startswith(PREVIEW_PREFIX + "/") else topic
        g = self._groups.get(source)
        if g is None or (source != topic and g.preview_id is None):
            raise ValueError(f"topic {topic!r} is not registered in this recording")
        cid = g.channel_id if source == topic else g.preview_id
        self._require_open().add_message(cid, log_time=log_time, data=bytes(data), publish_time=publish_time)

    def group_state(self) -> dict[str, dict[str, float]]:
        """Per topic, what the next appended sample depends on besides the data (the last sample time, the
        preview's last decimation slot, its low-pass filter and the filter's state; JSON floats round-trip exactly); all
        partial blocks must have been written (after :meth:`flush`)."""
        if any(g.fill for g in self._groups.values()):
            raise ValueError("group_state needs every block written: call flush() first")
        return {
            t: {
                "last_time": g.last_time,
                "preview_last_key": g.preview_last_key,
                "preview_sos": None if g.preview_sos is None else g.preview_sos.tolist(),
                "preview_zi": None if g.preview_zi is None else g.preview_zi.tolist(),
            }
            for t, g in self._groups.items()
        }

    def restore_group_state(self, state: dict[str, dict[str, float]]) -> None:
        """Continue from :meth:`group_state` of the recording this one takes over."""
        missing = sorted(set(state) ^ set(self._groups))
        if missing:
            raise ValueError(f"the recorded groups differ from this recording's: {missing}")
        for topic, st in state.items():
            g = self._groups[topic]
            g.last_time, g.preview_last_key = float(st["last_time"]), int(st["preview_last_key"])
            sos, zi = st.get("preview_sos"), st.get("preview_zi")
            g.preview_sos = None if sos is None else np.asarray(sos, float)
            g.preview_zi = None if zi is None else np.asarray(zi, float)

    # -- durability -----------------------------------------------------------------
    def flush(self, fsync: bool = False) -> None:
        """Write the partial blocks of all groups and flush the MCAP writer and the file.

        After ``flush`` everything appended so far is readable by :func:`read_mcap` even
        if the process dies before :meth:`close`. ``fsync=True`` also survives an OS crash.
        """
        for g in self._groups.values():
            self._emit(g)
        self._require_open().flush()
        if fsync and self._stream is not None:
            os.fsync(self._stream.fileno())

    def close(self) -> None:
        """Write remaining blocks, the summary section and the footer; close the file."""
        if self._writer is None:
            return
        for g in self._groups.values():
            self._emit(g)
        self._writer.finish()
        self._stream.close()
        self._writer, self._stream = None, None

    def __enter__(self) -> "Recorder":
        self._require_open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
