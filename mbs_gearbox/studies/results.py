"""The key numbers of one recorded run, for the study index and the study figures.

Conventions (operating points, steady speed): the analysed record is the last ``duration``
seconds of the run (``run.operating_point.duration``; the whole record if absent), fluctuations
are the signals minus their mean, and tone amplitudes are peak amplitudes at mesh orders from
:func:`mbs_gearbox.analysis.harmonic_amplitudes` (Hann window; the exact line when the order
falls on one, else the window-response interpolation), at the mean input speed travelled by the
input-shaft angle. Run-ups: the RMS values over the whole ramp and, from order cuts
(:func:`mbs_gearbox.analysis.order_cuts`, angle-domain Hann blocks of ``RUNUP_BLOCK_REVOLUTIONS``
input revolutions with 50 % overlap, fewer when the ramp is short), the largest mesh-order
amplitude along the ramp and the input speed of its block.

Keys (``<p>`` a gear pair, ``<b>`` a bearing, ``k`` = 1, 2, 3 the mesh harmonic):

==============================  =====  =========================================================
``mesh.<p>.force.h<k>``         N      amplitude of the mesh force at k x mesh order
``mesh.<p>.dte.h1``             m      amplitude of the DTE at the mesh order
``mesh.<p>.force_rms``          N      RMS of the mesh-force fluctuation
``mesh.<p>.periods``            -      mesh periods in the analysed record: the harmonics are
                                       that many FFT lines apart, so below ~10 the amplitudes
                                       mix with neighbouring content (Hann main lobe +-2 lines)
``mesh.<p>.force.h1_max``       N      run-ups: largest amplitude of the mesh force at the mesh
                                       order along the ramp
``mesh.<p>.force.h1_max_rpm``   rpm    run-ups: input speed of the block where it occurs
``bearing.<b>.force.h1``        N      root-sum-square of the Fx, Fy, Fz amplitudes at the first
                                       pair's mesh order
``bearing.<b>.force_rms``       N      RMS of the magnitude of the force-vector fluctuation,
                                       ``sqrt(mean(|F - mean F|^2))`` over Fx, Fy, Fz
``bearing_force_rms_max``       N      the largest ``bearing.<b>.force_rms``
``erp.<p>.h1``                  W      ERP of the housing surface at the mesh order (flexible
                                       housing only; rho c of air, radiation efficiency 1)
``erp.<p>.h1_level``            dB     its sound power level re 1 pW
==============================  =====  =========================================================
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from ..analysis import erp, harmonic_amplitudes, order_cuts, power_level
from ..record import read_attachments, read_mcap, read_metadata

MESH_HARMONICS = (1, 2, 3)
RUNUP_BLOCK_REVOLUTIONS = 8
"""Input revolutions per order-cut block of a run-up (as ``report/``); halved until two blocks fit."""
_MAGIC = b"\x89MCAP0\r\n"


def unit_of(key: str) -> str:
    """SI unit of a key-result column (see the module table)."""
    if key.endswith("_level"):
        return "dB re 1 pW"
    if key.endswith(".periods"):
        return "-"
    if key.endswith("_rpm"):
        return "rpm"
    if key.startswith("erp."):
        return "W"
    if ".dte." in key:
        return "m"
    return "N"


def is_complete(path: str | Path) -> bool:
    """True if ``path`` is a finished MCAP (footer magic present) whose run status is ``completed``."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            f.seek(0, 2)
            if f.tell() < 2 * len(_MAGIC):
                return False
            f.seek(-len(_MAGIC), 2)
            if f.read() != _MAGIC:
                return False
        status = read_metadata(path).get("run", {}).get("status", "completed")
    except (OSError, ValueError):
        return False
    return status.startswith("completed")


def _fluct(x: np.ndarray) -> np.ndarray:
    return x - x.mean(axis=0)


def _tone(x: np.ndarray, t: np.ndarray, frequency: float) -> complex:
    """Complex peak amplitude of the tone at ``frequency`` [Hz] (Hann-weighted projection)."""
    w = np.hanning(t.size)
    return complex(2.0 * np.sum(w * _fluct(x) * np.exp(-2j * np.pi * frequency * t)) / np.sum(w))


def key_results(path: str | Path) -> dict[str, float]:
    """Key results of one MCAP (keys and units in the module docstring).

    Raises
    ------
    ValueError
        The file lacks the ``gearbox`` metadata or the input-shaft topic.
    """
    path = Path(path)
    meta = read_metadata(path)
    if "gearbox" not in meta:
        raise ValueError(f"{path.name}: no 'gearbox' metadata record (docs/recording.md)")
    kin = json.loads(meta["gearbox"]["json"])
    op = json.loads(meta.get("run", {}).get("operating_point", "{}"))
    steady = op.get("kind", "operating_point") == "operating_point"
    groups = {k: g for k, g in read_mcap(path).items() if not k.startswith("/preview/")}
    tacho = groups.get(f"/shaft/{kin['input_shaft']}/speed")
    if tacho is None:
        raise ValueError(f"{path.name}: no topic /shaft/{kin['input_shaft']}/speed")
    duration = op.get("duration") if steady else None

    def window(topic: str) -> tuple[np.ndarray, np.ndarray]:
        # The last `duration` seconds as whole samples: n = duration * fs, so that a record of an
        # integer number of revolutions puts the mesh orders on exact FFT lines.
        g = groups[topic]
        if not duration or g.time.size < 2:
            return g.time, g.values
        fs = (g.time.size - 1) / (g.time[-1] - g.time[0])
        n = min(g.time.size, max(2, int(round(duration * fs))))
        return g.time[-n:], g.values[-n:]

    t, v = window(tacho.topic)
    angle = v[:, tacho.channels.index("angle")]
    speed = float((angle[-1] - angle[0]) / (t[-1] - t[0]))
    out: dict[str, float] = {}
    meshes = kin.get("meshes", {})
    first_order = next(iter(meshes.values()))["order"] if meshes else None
    for pair, info in meshes.items():
        topic = f"/mesh/{pair}/dte"
        if topic not in groups:
            continue
        t, v = window(topic)
        ch = groups[topic].channels
        force, dte = v[:, ch.index("force")], v[:, ch.index("dte")]
        out[f"mesh.{pair}.force_rms"] = float(np.sqrt(np.mean(_fluct(force) ** 2)))
        if steady:
            fs = (t.size - 1) / (t[-1] - t[0])
            out[f"mesh.{pair}.periods"] = float(info["order"] * speed / (2.0 * np.pi) * t.size / fs)
            amps = harmonic_amplitudes(_fluct(force), fs, speed, [k * info["order"] for k in MESH_HARMONICS])
            out.update({f"mesh.{pair}.force.h{k}": float(a) for k, a in zip(MESH_HARMONICS, amps)})
            out[f"mesh.{pair}.dte.h1"] = float(harmonic_amplitudes(_fluct(dte), fs, speed, [info["order"]])[0])
        else:
            out.update(_runup_peak(pair, info["order"], t, force, tacho))
    rms = []
    for topic in sorted(k for k in groups if k.startswith("/bearing/") and k.endswith("/force")):
        name = topic[len("/bearing/") : -len("/force")]
        t, v = window(topic)
        f = _fluct(v[:, :3])
        out[f"bearing.{name}.force_rms"] = float(np.sqrt(np.mean(np.sum(f**2, axis=1))))
        rms.append(out[f"bearing.{name}.force_rms"])
        if steady and first_order is not None:
            fs = (t.size - 1) / (t[-1] - t[0])
            # a component without fluctuation (e.g. no axial load) has no tone to look for
            a = [
                harmonic_amplitudes(f[:, j], fs, speed, [first_order])[0] if np.ptp(f[:, j]) > 0 else 0.0
                for j in range(3)
            ]
            out[f"bearing.{name}.force.h1"] = float(np.sqrt(np.sum(np.square(a))))
    if rms:
        out["bearing_force_rms_max"] = float(max(rms))
    if steady and "/housing/modal_velocities" in groups:
        out.update(_erp_at_mesh_orders(path, window, groups, speed, meshes))
    return out


def _runup_peak(pair: str, order: float, t: np.ndarray, force: np.ndarray, tacho) -> dict[str, float]:
    """Largest mesh-order amplitude of the mesh force along a ramp and the speed of its block."""
    angle = np.interp(t, tacho.time, tacho.channel("angle"))
    revolutions = (angle[-1] - angle[0]) / (2.0 * np.pi)
    blocks = RUNUP_BLOCK_REVOLUTIONS
    while blocks > 1 and 2 * blocks > revolutions:
        blocks //= 2
    if 2 * blocks > revolutions:
        return {}  # not even two one-revolution blocks: no order cut
    spr = int(max(256, 2 ** np.ceil(np.log2(4.0 * order))))
    cuts = order_cuts(t, force - force.mean(), angle, [order], block_revolutions=blocks, samples_per_rev=spr)
    k = int(np.argmax(cuts.amplitude[:, 0]))
    return {
        f"mesh.{pair}.force.h1_max": float(cuts.amplitude[k, 0]),
        f"mesh.{pair}.force.h1_max_rpm": float(cuts.rpm[k]),
    }


def _erp_at_mesh_orders(path: Path, window, groups: dict, speed: float, meshes: dict) -> dict[str, float]:
    att = read_attachments(path)
    if "housing_surface.npz" not in att:
        return {}
    with np.load(io.BytesIO(att["housing_surface.npz"]), allow_pickle=False) as s:
        face_modes, face_rigid, areas = s["face_modes"], s["face_rigid"], s["areas"]
    t, qd = window("/housing/modal_velocities")
    fv = groups.get("/housing/frame_velocity")
    frame = (
        np.zeros((t.size, 6))
        if fv is None
        else np.column_stack([np.interp(t, fv.time, fv.values[:, j]) for j in range(6)])
    )
    out = {}
    for pair, info in meshes.items():
        f = info["order"] * speed / (2.0 * np.pi)
        v_frame = np.array([_tone(frame[:, j], t, f) for j in range(6)])
        v_modal = np.array([_tone(qd[:, j], t, f) for j in range(qd.shape[1])])
        vn = face_rigid @ v_frame + face_modes @ v_modal
        p = float(erp(vn, areas, scaling="peak"))
        out[f"erp.{pair}.h1"] = p
        out[f"erp.{pair}.h1_level"] = float(power_level(p))
    return out
