"""Restart states in a recording: one attachment ``restart/<time in ns>`` per completed chunk of a run.

A restart state is a set of named float arrays and a JSON ``info`` dict, stored as a NumPy ``.npz`` archive
(media type :data:`MEDIA_TYPE`); what the arrays and the info hold is the simulation's business
(:mod:`mbs_gearbox.simulate.restart`). The recorder writes the attachment right after the chunk's sample blocks
are on disk, so in file order every restart state comes after all the samples up to its time: the messages
before the last restart state are a complete recording up to that time. Attachments do not appear among the
messages a standard reader iterates, and :func:`~.reader.read_attachments` leaves them out unless asked.

Examples
--------
>>> import numpy as np
>>> s = RestartState(0.25, {"q": np.arange(3.0)}, {"clock": 0.2500125})
>>> back = decode_restart(encode_restart(s))
>>> back.time, back.arrays["q"].tolist(), back.info
(0.25, [0.0, 1.0, 2.0], {'clock': 0.2500125})
>>> restart_name(0.25), is_restart_name(restart_name(0.25))
('restart/00000000000250000000', True)
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field

import numpy as np

from .topics import RESTART_ATTACHMENT_PREFIX

#: Media type of a restart-state attachment.
MEDIA_TYPE = "application/x-npz"


@dataclass(frozen=True)
class RestartState:
    """A state a run can continue from.

    Attributes
    ----------
    time : float
        Simulated time of the state [s].
    arrays : dict of str -> ndarray
        Float arrays, stored bit for bit.
    info : dict
        JSON-serialisable values (floats round-trip exactly).
    """

    time: float
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict = field(default_factory=dict)


def restart_name(t: float) -> str:
    """Attachment name of the restart state at time ``t`` [s] (sorts by time)."""
    return f"{RESTART_ATTACHMENT_PREFIX}{int(round(t * 1e9)):020d}"


def is_restart_name(name: str) -> bool:
    return name.startswith(RESTART_ATTACHMENT_PREFIX)


def encode_restart(state: RestartState) -> bytes:
    """The attachment bytes of ``state``."""
    buf = io.BytesIO()
    arrays = {f"a_{k}": np.asarray(v) for k, v in state.arrays.items()}
    np.savez(buf, time=np.float64(state.time), info=np.array(json.dumps(state.info)), **arrays)
    return buf.getvalue()


def decode_restart(data: bytes) -> RestartState:
    """Inverse of :func:`encode_restart`; ``ValueError`` for bytes that are not a restart state."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k[2:]: z[k] for k in z.files if k.startswith("a_")}
            return RestartState(float(z["time"]), arrays, json.loads(str(z["info"])))
    except Exception as exc:  # zip, npz and JSON errors alike: the bytes are not a restart state
        raise ValueError(f"not a restart state ({type(exc).__name__})") from exc
