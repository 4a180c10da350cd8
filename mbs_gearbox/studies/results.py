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

from pathlib import Path

import numpy as np

from ..analysis import erp, harmonic_amplitudes, order_cuts, power_level
from ..record import RecordedGroup, Run
from ..record import topics as T

MESH_HARMONICS = (1, 2, 3)
RUNUP_BLOCK_REVOLUTIONS = 8
"""Input revolutions per order-cut block of a run-up (as ``report/``); halved until two blocks fit."""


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
    try:
        return Run(path).is_complete
    except (OSError, ValueError):
        return False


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
    run = Run(path)
    name = run.path.name
    kin = run.metadata.get(T.GEARBOX_RECORD, {}).get(T.GEARBOX_KEY)
    if kin is None:
        raise ValueError(f"{name}: no '{T.GEARBOX_RECORD}' metadata record (docs/recording.md)")
    op = run.operating_point
    steady = op.get("kind", "operating_point") == "operating_point"
    tacho_topic = T.shaft_speed(kin["input_shaft"])
    if not run.has(tacho_topic):
        raise ValueError(f"{name}: no topic {tacho_topic}")
    meshes = kin.get("meshes", {})
    surface_topics = [T.HOUSING_MODAL_VELOCITIES.topic(), T.HOUSING_FRAME_VELOCITY.topic()]
    wanted = [tacho_topic, *(T.mesh_dte(p) for p in meshes), *run.topics_of(T.BEARING_FORCE)]
    groups = run.read([t for t in wanted + surface_topics if run.has(t)])
    tacho = groups[tacho_topic]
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
    first_order = next(iter(meshes.values()))["order"] if meshes else None
    for pair, info in meshes.items():
        topic = T.mesh_dte(pair)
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
    for bearing in run.items(T.BEARING_FORCE):
        t, v = window(T.bearing_force(bearing))
        f = _fluct(v[:, :3])
        out[f"bearing.{bearing}.force_rms"] = float(np.sqrt(np.mean(np.sum(f**2, axis=1))))
        rms.append(out[f"bearing.{bearing}.force_rms"])
        if steady and first_order is not None:
            fs = (t.size - 1) / (t[-1] - t[0])
            # a component without fluctuation (e.g. no axial load) has no tone to look for
            a = [
                harmonic_amplitudes(f[:, j], fs, speed, [first_order])[0] if np.ptp(f[:, j]) > 0 else 0.0
                for j in range(3)
            ]
            out[f"bearing.{bearing}.force.h1"] = float(np.sqrt(np.sum(np.square(a))))
    if rms:
        out["bearing_force_rms_max"] = float(max(rms))
    if steady and surface_topics[0] in groups:
        out.update(_erp_at_mesh_orders(run, window, groups, speed, meshes))
    return out


def _runup_peak(pair: str, order: float, t: np.ndarray, force: np.ndarray, tacho: RecordedGroup) -> dict[str, float]:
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


def _erp_at_mesh_orders(run: Run, window, groups: dict, speed: float, meshes: dict) -> dict[str, float]:
    s = run.surface
    if s is None:
        return {}
    face_modes, face_rigid, areas = s.face_modes, s.face_rigid, s.areas
    t, qd = window(T.HOUSING_MODAL_VELOCITIES.topic())
    fv = groups.get(T.HOUSING_FRAME_VELOCITY.topic())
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
