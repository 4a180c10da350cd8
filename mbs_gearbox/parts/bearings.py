"""Bearings as their force laws need them: rolling-bearing geometry, bearing frames, static and
time-domain laws (no engine).

The bearing frame of a model bearing has z along its shaft's axis (reversed for a single angular-contact
or tapered bearing that carries thrust in the negative direction: the mirror image of a +z bearing).
Statics uses the quasi-static rolling-bearing model itself (:class:`BearingLaws`); the time domain
interpolates a stiffness map whose grid covers the static state (:func:`time_domain_map`).
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import bearings
from ..flex.cache import cache_key, cached_arrays
from ..model import Bearing, GearboxModel
from ..model.paths import read_referenced

_KINDS = {
    "deep_groove_ball": ("deep_groove_ball", False),
    "angular_contact_ball": ("angular_contact_ball", False),
    "angular_contact_pair": ("angular_contact_ball", True),
    "cylindrical_roller": ("cylindrical_roller", False),
    "tapered_roller": ("tapered_roller", False),
}


def bearing_geometry(model: GearboxModel, b: Bearing) -> bearings.BearingGeometry | None:
    """The rolling-bearing geometry of a model bearing (None for a 'linear' bearing).

    A pair's two rows sit half the pair width apart; a single angular-contact bearing whose
    ``thrust_direction`` is negative is the same geometry in a frame turned about x (the assembly
    turns the frame, see :func:`bearing_frame`).
    """
    if b.type == "linear":
        return None
    kind, pair = _KINDS[b.type]
    return bearings.BearingGeometry(
        kind=kind,
        Z=b.element_count,
        D=b.element_diameter,
        d_m=b.pitch_diameter,
        alpha0=b.contact_angle,
        f_i=b.inner_groove_curvature,
        f_o=b.outer_groove_curvature,
        clearance=b.clearance,
        preload=b.preload if pair else 0.0,
        arrangement=b.arrangement if pair else "single",
        roller_length=b.element_length,
        row_spacing=b.width / 2 if pair else 0.0,
    )


def bearing_frame(model: GearboxModel, b: Bearing) -> np.ndarray:
    """Rotation matrix whose columns are the bearing frame axes in gearbox coordinates.

    z is the shaft axis (reversed for a single bearing whose thrust direction is negative, by a
    half turn about x), x and y are perpendicular to it.
    """
    e = np.asarray(model.shaft(b.shaft).direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ex = helper - np.dot(helper, e) * e
    ex /= np.linalg.norm(ex)
    ey = np.cross(e, ex)
    R = np.column_stack((ex, ey, e))
    if mirrored(b):
        R = R @ np.diag([1.0, -1.0, -1.0])
    return R


@dataclass(frozen=True)
class BearingState:
    """Static state of one bearing.

    Attributes
    ----------
    force, moment : ndarray (3,)
        Load that the shaft puts on the outer ring (housing side), gearbox coordinates, about the
        bearing centre [N, N m].
    displacement : ndarray (6,)
        Inner ring relative to outer ring in the bearing frame (dx, dy, dz, rx, ry, 0) [m, rad].
    stiffness : ndarray (6, 6)
        Tangent stiffness in the bearing frame [N/m, N/rad, N m/rad].
    frame : ndarray (3, 3)
        Bearing frame axes (columns) in gearbox coordinates.
    """

    name: str
    force: np.ndarray
    moment: np.ndarray
    displacement: np.ndarray
    stiffness: np.ndarray
    frame: np.ndarray

    @property
    def axial_load(self) -> float:
        """Axial load along the bearing's z axis [N]."""
        return float(self.force @ self.frame[:, 2])

    @property
    def radial_load(self) -> float:
        """Magnitude of the radial load [N]."""
        return float(np.linalg.norm(self.force - self.axial_load * self.frame[:, 2]))

    @property
    def radial_stiffness(self) -> float:
        """Tangent stiffness along the radial load direction (mean of x and y when unloaded) [N/m]."""
        f_local = self.frame.T @ self.force
        n = f_local[:2]
        if np.linalg.norm(n) < 1e-9:
            return float(0.5 * (self.stiffness[0, 0] + self.stiffness[1, 1]))
        n = n / np.linalg.norm(n)
        return float(n @ self.stiffness[:2, :2] @ n)

    @property
    def axial_stiffness(self) -> float:
        return float(self.stiffness[2, 2])

    @property
    def tilt_stiffness(self) -> float:
        return float(0.5 * (self.stiffness[3, 3] + self.stiffness[4, 4]))


def mirrored(b: Bearing) -> bool:
    """True for a single angular-contact or tapered bearing that carries the shaft's thrust along -z: its law
    is the mirror image ``z -> -z`` of the +z bearing's (see :func:`bearing_frame`, :func:`map_mirror`)."""
    return b.thrust_direction == "negative" and b.type in ("angular_contact_ball", "tapered_roller")


def map_mirror(b: Bearing) -> np.ndarray:
    """Sign vector (6) that turns a +z bearing's map state and load into those of ``b`` (ones if not
    :func:`mirrored`): polar vectors flip z, axial vectors (rotations, moments) flip x and y."""
    return np.array([1.0, 1.0, -1.0, -1.0, -1.0, 1.0]) if mirrored(b) else np.ones(6)


class BearingLaws:
    """Static force laws of a model's bearings: the quasi-static rolling-bearing model itself,
    averaged over the cage positions of one ball pass (exact, no map range), or the 6x6 matrix of
    a 'linear' bearing at its shaft's speed (``speeds_rpm``: shaft name -> speed). Built once and reused."""

    def __init__(self, model: GearboxModel, n_cage: int = 4, speeds_rpm: dict[str, float] | None = None):
        self.model = model
        self.n_cage = n_cage
        self.speeds = speeds_rpm or {}
        self._laws: dict[str, object] = {}

    def law(self, b: Bearing):
        if b.name not in self._laws:
            if b.type == "linear":
                self._laws[b.name] = linear_coefficients(b, self.speeds.get(b.shaft))[0]
            elif b.stiffness_map:
                self._laws[b.name] = bearings.BearingForceLaw(imported_map(self.model, b))
            else:
                self._laws[b.name] = bearings.RollingBearing(bearing_geometry(self.model, b))
        return self._laws[b.name]

    def evaluate(self, b: Bearing, disp6: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force on the inner ring (6,) and tangent stiffness K = -dF/dq (6, 6), bearing frame."""
        law = self.law(b)
        F, K = np.zeros(6), np.zeros((6, 6))
        if isinstance(law, np.ndarray):
            return -law @ disp6, law
        if isinstance(law, bearings.BearingForceLaw):
            F, K, _, _ = law.force_and_jacobians(disp6, np.zeros(6))
            return F, K
        Z = law.geometry.Z
        for k in range(self.n_cage):
            f5, k5 = law.forces_and_stiffness(disp6[:5], 2 * np.pi / Z * k / self.n_cage)
            F[:5] += f5 / self.n_cage
            K[:5, :5] += k5 / self.n_cage
        return F, K


#: minimum half-range of a time-domain stiffness map, radial and axial, as a multiple of the element
#: diameter. The map default (2.5e-3 D) is ~45 um for the 20 mm balls of the tracked-vehicle model,
#: whose bearings deflect more under 10-20 kN; outside the map the force is extrapolated linearly per
#: axis, which is not conservative, and that run blew up. On the quick-start model 2.5e-3 -> 7.5e-3
#: changed the mean radial bearing forces by < 0.3 % and the mesh line by 0.8 % (coarser grid).
MAP_RANGE = 7.5e-3


def time_domain_map(model: GearboxModel, b: Bearing, state: BearingState | None = None) -> bearings.StiffnessMap:
    """Stiffness map of a rolling bearing whose grid covers the way from the unloaded state to the
    static state and a dynamic margin around it.

    Radial half-range: the static radial displacement plus ``MAP_RANGE`` element diameters; axial range:
    from 0 to the static axial displacement, widened by the same margin plus half the axial play of a
    ball bearing with clearance (without it a deep-groove bearing's shaft drifts along its play);
    tilt half-range: the map default or twice the static tilt, whichever is larger.
    """
    if b.stiffness_map:
        return imported_map(model, b)
    g = bearing_geometry(model, b)
    margin = MAP_RANGE * g.D
    d = np.zeros(6) if state is None else state.displacement
    u_max = float(np.hypot(d[0], d[1])) + margin
    axial = margin + 0.5 * bearings.axial_play(g)
    uz = (min(0.0, d[2]) - axial, max(0.0, d[2]) + axial)
    t_max = max(u_max / (0.5 * g.d_m), 2.0 * float(np.hypot(d[3], d[4])))
    return generated_map(g, u_max, uz, t_max)


@functools.cache
def _map_source() -> str:
    """SHA-256 of the source of the quasi-static bearing model, so that a cached map follows an edit of it."""
    root = Path(bearings.__file__).parent
    h = hashlib.sha256()
    for name in ("geometry.py", "hertz.py", "rolling.py", "stiffness_map.py"):
        h.update((root / name).read_bytes())
    return h.hexdigest()


def generated_map(
    g: bearings.BearingGeometry, u_max: float, uz_range: tuple[float, float], t_max: float
) -> bearings.StiffnessMap:
    """:meth:`~mbs_gearbox.bearings.StiffnessMap.from_bearing` over the given box, from the on-disk cache of
    :mod:`mbs_gearbox.flex.cache` when the same bearing and box were tabulated before (a map of a two-stage
    gearbox's bearing takes about 1.5 s to tabulate, and every run, segment and test builds its maps); the key
    holds the geometry, the box and the source of the bearing model."""
    key = cache_key(
        what="bearing stiffness map", geometry=g, u_max=u_max, uz_range=uz_range, t_max=t_max, source=_map_source()
    )

    def build() -> dict[str, np.ndarray]:
        m = bearings.StiffnessMap.from_bearing(g, u_max=u_max, uz_range=uz_range, t_max=t_max)
        return {
            "lower": m.lower,
            "upper": m.upper,
            "values": m.values,
            "provenance": np.array(json.dumps(m.provenance)),
        }

    a, _ = cached_arrays(key, build)
    return bearings.StiffnessMap(a["lower"], a["upper"], a["values"], json.loads(str(a["provenance"])))


#: coefficients of a speed table and their place in the 6x6 matrices (row, column)
TABLE_ENTRIES = {"kxx": (0, 0), "kxy": (0, 1), "kyx": (1, 0), "kyy": (1, 1)}
DAMPING_ENTRIES = {"cxx": (0, 0), "cxy": (0, 1), "cyx": (1, 0), "cyy": (1, 1)}


def linear_coefficients(b: Bearing, speed_rpm: float | None = None, key: str = "") -> tuple[np.ndarray, np.ndarray]:
    """6x6 stiffness ``K`` and damping ``C`` of a 'linear' bearing in its frame (dx, dy, dz, rx, ry, rz) at the
    shaft speed ``speed_rpm`` (only needed with a speed table); the load on the housing is ``K x + C x'``.

    ``C`` is the given damping plus ``damping_factor K``. Entries of a speed table are interpolated linearly in
    speed; a speed outside the table is a ValueError naming ``key`` (the bearing's key path).

    Examples
    --------
    >>> from mbs_gearbox.model.gearbox import Bearing, BearingCoefficients
    >>> b = Bearing(name="j", shaft="s", axial_position=0.0, type="linear", bore=0.02, outer_diameter=0.03,
    ...             width=0.01, radial_stiffness=1e8, kxy=2e7, kyx=-2e7, damping_factor=0.0,
    ...             coefficients=BearingCoefficients(speed_rpm=(1000.0, 3000.0), kyy=(1e8, 3e8)))
    >>> K, C = linear_coefficients(b, 2000.0)
    >>> K[:2, :2].tolist()
    [[100000000.0, 20000000.0], [-20000000.0, 200000000.0]]
    """
    if b.stiffness_matrix:
        K = np.asarray(b.stiffness_matrix, float).reshape(6, 6).copy()
    else:
        K = np.zeros((6, 6))
        K[0, 0], K[1, 1] = b.kxx or b.radial_stiffness, b.kyy or b.radial_stiffness
        K[0, 1], K[1, 0] = b.kxy, b.kyx
        K[2, 2] = b.axial_stiffness
        K[3, 3] = K[4, 4] = b.tilt_stiffness
    if b.damping_matrix:
        C = np.asarray(b.damping_matrix, float).reshape(6, 6).copy()
    else:
        C = np.zeros((6, 6))
        C[0, 0], C[0, 1], C[1, 0], C[1, 1] = b.cxx, b.cxy, b.cyx, b.cyy
        C[2, 2] = b.axial_damping
        C[3, 3] = C[4, 4] = b.tilt_damping
    table = b.coefficients
    if table.speed_rpm:
        speeds = np.asarray(table.speed_rpm, float)
        if speed_rpm is None or not speeds[0] - 1e-9 <= abs(speed_rpm) <= speeds[-1] + 1e-9:
            raise ValueError(
                f"{key or b.name}.coefficients.speed_rpm: the table covers {speeds[0]:g} to {speeds[-1]:g} rpm, "
                f"the shaft turns at {abs(speed_rpm) if speed_rpm is not None else 'an unknown speed'} rpm"
            )
        for name, (i, j) in TABLE_ENTRIES.items():
            if getattr(table, name):
                K[i, j] = np.interp(abs(speed_rpm), speeds, getattr(table, name))
        for name, (i, j) in DAMPING_ENTRIES.items():
            if getattr(table, name):
                C[i, j] = np.interp(abs(speed_rpm), speeds, getattr(table, name))
    return K, C + b.damping_factor * K


def imported_map(model: GearboxModel, b: Bearing) -> bearings.StiffnessMap:
    """The stiffness map file named by a bearing, relative to the model file (path rule:
    :mod:`mbs_gearbox.model.paths`)."""

    def read(path: Path) -> bearings.StiffnessMap:
        return bearings.load_npz(path) if path.suffix == ".npz" else bearings.load_csv(path)

    key = f"bearings[{[c.name for c in model.bearings].index(b.name)}].stiffness_map"
    return read_referenced(model, key, b.stiffness_map, read, "a stiffness map (CSV or NPZ, docs/model-format.md)")
