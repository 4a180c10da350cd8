"""A model shaft as a solid with seats, and its reduced flexible body in simulation axes (no engine).

``flex`` meshes a shaft along +x from its start (:func:`shaft_geometry`: a seat per gear, bearing and
clutch on it). The simulation spins every shaft about its z axis, so the reduced body is re-expressed in
axes with the shaft along z (:func:`flex_to_sim_rotation`, :func:`reduced_shaft`).
"""

from __future__ import annotations

import numpy as np

from ..flex.build import reduce_shaft
from ..flex.geometry import Material, Seat, ShaftGeometry, ShaftSegment
from ..flex.reduced_body import ReducedBody
from ..model import GearboxModel
from .frame import Frame


def shaft_geometry(model: GearboxModel, name: str) -> ShaftGeometry:
    """Solid geometry of a model shaft (along +x from 0) with a seat per gear, disk and bearing on it: gears and
    disks over their hub length, bearings over their width. Seats are listed gears first, then disks and
    bearings: the first seat carries a flexible shaft's floating frame (and, for 'linear' shafts, its drive and
    load)."""
    s = model.shaft(name)
    mat = model.material(s.material)
    seats = []
    for g in model.gears_on(name):
        w = g.hub_length or g.face_width
        seats.append(Seat(g.name, max(g.axial_position - w / 2, 0.0), w))
    for d in model.disks_on(name):
        seats.append(Seat(d.name, max(d.axial_position - d.seat_width / 2, 0.0), d.seat_width))
    for b in model.bearings:
        if b.shaft == name:
            seats.append(Seat(b.name, max(b.axial_position - b.width / 2, 0.0), b.width))
    edges = np.concatenate([[0.0], np.cumsum([seg.length for seg in s.segments])])
    clipped = []
    for seat in seats:
        # a seat must lie on one cylinder: clip it to the segment that holds its centre
        c = seat.start + seat.width / 2
        i = int(np.clip(np.searchsorted(edges, c) - 1, 0, len(s.segments) - 1))
        lo, hi = max(seat.start, edges[i]), min(seat.start + seat.width, edges[i + 1])
        clipped.append(Seat(seat.name, lo, hi - lo))
    return ShaftGeometry(
        tuple(ShaftSegment(seg.length, seg.diameter, seg.bore) for seg in s.segments),
        Material(mat.youngs_modulus, mat.poisson_ratio, mat.density),
        tuple(clipped),
        max_element_size=s.element_size or None,
        f_max=model.solver.max_frequency,
        mesh_order=s.element_order,
    )


def seat_couplings(model: GearboxModel, name: str) -> dict[str, str]:
    """The coupling (RBE2/RBE3) of every gear and disk seat of shaft ``name`` (bearing seats: RBE2, the rings)."""
    out = {f"seat_{g.name}": g.seat_coupling for g in model.gears_on(name)}
    out.update({f"seat_{d.name}": d.seat_coupling for d in model.disks_on(name)})
    return out


def flex_to_sim_rotation(axis_sim: np.ndarray) -> np.ndarray:
    """Proper rotation C with C e_x = ``axis_sim`` (= +z or -z): flex (x, y, z) -> sim (±z, x, ±y)."""
    a = np.asarray(axis_sim, float)
    if not np.allclose(np.abs(a), [0.0, 0.0, 1.0], atol=1e-9):
        raise ValueError(f"axis_sim must be +z or -z (shaft axis in the simulation frame), got {a.tolist()}")
    s = 1.0 if a[2] > 0 else -1.0
    # cyclic x->z, y->x, z->y; for -z a half turn about x turns z -> -z and y -> -y
    return np.diag([1.0, s, s]) @ np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def reduced_shaft(
    model: GearboxModel, frame: Frame, name: str
) -> tuple[ShaftGeometry, ReducedBody, np.ndarray, np.ndarray, bool]:
    """Geometry (flex frame), reduced body in simulation axes (spin axis z, origin at the shaft start),
    the shaft start in the simulation frame, the rotation C (flex -> simulation axes) and whether the
    body came from the on-disk cache, for the flexible model shaft ``name``."""
    s = model.shaft(name)
    geom = shaft_geometry(model, name)
    body_flex, hit = reduce_shaft(geom, n_modes=s.modes, kind="RBE2", kinds=seat_couplings(model, name))
    missing = [n for n in geom.interface_names if n not in body_flex.interfaces]
    if missing:
        raise ValueError(f"shaft {name!r}: the reduction lost the interfaces {missing} (a seat without mesh nodes)")
    C = flex_to_sim_rotation(frame.to_sim(s.direction))
    return geom, body_flex.rotated(C), frame.to_sim(s.position), C, hit
