"""The gearbox linearised about its static state: ``M q'' + (D + Omega G1) q' + K q = f`` (seed paper 000).

Coordinates (all in the simulation frame of :mod:`mbs_gearbox.parts.frame`, shafts along z, the same
frame and reference points as the Exudyn assembly of :mod:`mbs_gearbox.mbs.assembly`):

* 6 per rigid shaft ``[ux, uy, uz, phi_x, phi_y, phi_z]``: translation of the centre of mass and small
  rotation; ``phi_z`` is the spin perturbation. A kinematic drive holds the input shaft's spin (a
  constraint), so that coordinate is removed; a motor drive adds its rotor (``motor.phz``) on its
  coupling, and its PI speed controller as a torsional spring ``ki`` and damper ``kp`` to ground (on the
  rotor, or on the input spin when the rotor sits on the shaft); a load machine adds ``load_machine.phz``
  on its coupling (and its speed loop). The load torque adds nothing to ``K``. The torsional chain is
  closed by the mesh stiffnesses (and engaged clutches).
* 6 + m per flexible shaft: the 6 coordinates of its floating frame (translation of the shaft start,
  small rotation; ``phi_z`` the spin perturbation, as the Exudyn frame node) followed by its m reduced
  HCB coordinates, the reduced body in simulation axes as :mod:`mbs_gearbox.mbs.flex_shaft` builds it.
  Mass: the FFRF mass matrix at rest plus each gear as a rigid disc moving with its seat marker (the
  time domain's rigid seat joint eliminated); stiffness the reduced one, the shaft's modal damping.
  Bearings and meshes act through the seat markers (:func:`marker_motion_map`).
* for a flexible housing: the 6 rigid-body coordinates of its floating frame (translation of the box
  centre, small rotation) followed by the reduced HCB coordinates of the :class:`~mbs_gearbox.flex.
  reduced_body.ReducedBody`. Its mass matrix is the FFRF mass matrix at rest (frame/mode coupling from
  the stored inertia integrals), the stiffness the reduced one; a bearing seat or mount moves with the
  motion of its interface marker (:func:`marker_motion_map`, the linear form of Exudyn's
  ``MarkerSuperElementRigid``); mounts are springs to ground on the translation.

Force laws, linearised at the static state of :func:`mbs_gearbox.parts.solve_statics`:

* bearings: the 6x6 tangent stiffness from statics (bearing frame -> simulation frame; the quasi-static
  rolling-bearing model itself, while the time domain integrates its stiffness map), ``B_B = beta_B K_B``
  with ``beta_B`` the bearing's ``damping_factor`` (paper 000, eq. (6) ff.);
* meshes: ``k`` = mean tangent mesh stiffness of the STE table at the static mesh force,
  ``b = 2 zeta sqrt(k m_eq)``, ``K_G = k D D^T`` with ``D = [d_1; -d_2]`` (paper 000, eq. (4));
* gyroscopic terms of each shaft: ``G = -J_p Omega_s [e]_x`` on its rotations (``Omega_s`` = ratio x
  input speed, ``e`` = z), stored per unit input speed as ``G1``; on a flexible shaft: the shaft body's
  polar inertia on its frame rotations and each gear's on its seat rotation (so the gears' gyroscopic
  moments follow the elastic seat slopes). Neglected on flexible shafts: the gyroscopic coupling of the
  shaft body's own elastic deformation (the modal Coriolis terms 2 Psi^T M [Omega]_x Psi) and all
  terms in Omega^2 (centrifugal softening / stiffening), which the time-domain FFRF body contains;
  both grow with speed and are zero in the eigenvalues at rest;
* housing modal damping per mode (the model's ``housing.modal_damping``) as in the time domain;
* engaged clutches: torsional springs between the spin coordinates with the time domain's damping
  ratio ``parts.drivetrain.CLUTCH_DAMPING_RATIO``.

Example
-------
>>> from mbs_gearbox.model import load
>>> lm = linear_model(load("models/quickstart.toml"), rigid_housing=True)   # doctest: +SKIP
>>> lm.n, lm.labels[:2]                                                      # doctest: +SKIP
(11, ['input.ux', 'input.uy'])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import gears
from ..flex.checks import reduced_system
from ..flex.reduced_body import ReducedBody
from ..flex.superelement import interface_motion_map as marker_motion_map
from ..model import Bearing, GearboxModel
from ..parts import GearboxParts, PreparedGearbox, bearing_frame, mesh_tilt_vectors, mesh_vectors, prepare
from ..parts.bearings import linear_coefficients
from ..parts.drivetrain import CLUTCH_DAMPING_RATIO, controller_gains
from ..parts.frame import Frame
from ..parts.housing import housing_part, surface_arrays
from ..parts.mass import disk_properties, gear_disc
from ..parts.shaft import reduced_shaft
from ..parts.statics import StaticSolution

Z_AXIS = np.array([0.0, 0.0, 1.0])
DOF_NAMES = ("ux", "uy", "uz", "phx", "phy", "phz")


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b = a x b``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def point_map(r: np.ndarray) -> np.ndarray:
    """6x6 map from a rigid body's ``[u, phi]`` (at its reference point) to ``[u, phi]`` of the point at
    offset ``r`` (small rotations: ``u_p = u + phi x r``)."""
    T = np.eye(6)
    T[:3, 3:] = -skew(np.asarray(r, float))
    return T


def rigid_body_mass(mass: float, inertia: np.ndarray) -> np.ndarray:
    """6x6 mass matrix of a rigid body about its centre of mass."""
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[3:, 3:] = inertia
    return M


def gyroscopic_block(polar: float, axis: np.ndarray = Z_AXIS) -> np.ndarray:
    """6x6 gyroscopic matrix per unit spin speed: ``G phi' = J_p (phi' x e)``.

    From ``dH/dt`` of ``H = J phi' + J_p Omega e(phi)`` with ``e(phi) = e + phi x e``: the linearised
    Euler equations of a spinning symmetric rotor, ``J_d phi_x'' + J_p Omega phi_y' = M_x``,
    ``J_d phi_y'' - J_p Omega phi_x' = M_y`` (Friswell et al., Dynamics of Rotating Machines, 2010,
    ch. 3).
    """
    G = np.zeros((6, 6))
    G[3:, 3:] = -polar * skew(np.asarray(axis, float))
    return G


@dataclass(frozen=True)
class BearingLink:
    """A linearised bearing: relative motion ``B q`` (inner minus outer ring, simulation frame, at the
    bearing centre), stiffness ``K`` and damping ``C`` (6x6, simulation frame), ``to_gearbox`` (3x3)
    turning simulation vectors into gearbox coordinates. Load on the outer ring = ``(K + i w C) B q``. A bearing
    with a speed table (``table``) has ``K`` and ``C`` at the model's linearisation speed; :meth:`at_speed` gives
    them at another (``rotation``: bearing frame -> simulation frame, ``ratio``: its shaft's speed per input)."""

    name: str
    B: np.ndarray
    K: np.ndarray
    C: np.ndarray
    outer: str
    to_gearbox: np.ndarray
    table: Bearing | None = None
    rotation: np.ndarray | None = None
    ratio: float = 1.0

    def at_speed(self, speed_rpm: float) -> tuple[np.ndarray, np.ndarray]:
        """``K, C`` at the input speed ``speed_rpm`` (simulation frame): a speed table's, else the constant ones."""
        if self.table is None:
            return self.K, self.C
        Kl, Cl = linear_coefficients(self.table, self.ratio * speed_rpm, f"bearing {self.name!r}")
        return self.rotation @ Kl @ self.rotation.T, self.rotation @ Cl @ self.rotation.T


@dataclass(frozen=True)
class MeshLink:
    """A linearised mesh: compression ``delta = D @ q`` along the transverse line of action at the face centre,
    stiffness ``k``, damping ``c``, static force, mesh order relative to the input shaft; a sliced mesh adds the
    relative tilt ``tau = Dz @ q`` (the slice at ``z`` is compressed by ``delta + z tau``) and the moments
    ``k1 = sum k_g z_g``, ``k2 = sum k_g z_g^2`` of its slice stiffnesses: the mesh stiffness is
    ``k D D^T + k1 (D Dz^T + Dz D^T) + k2 Dz Dz^T`` (damping likewise, ``c / k`` times it), and the load on the
    gears is the normal force ``k delta + k1 tau`` and the tilting moment ``k1 delta + k2 tau``."""

    name: str
    D: np.ndarray
    k: float
    c: float
    m_eq: float
    static_force: float
    order: float
    Dz: np.ndarray | None = None
    k1: float = 0.0
    k2: float = 0.0

    def matrix(self) -> np.ndarray:
        """Stiffness matrix of the mesh per unit ``k`` (damping: times ``c``)."""
        out = np.outer(self.D, self.D)
        if self.Dz is not None:
            out = (
                out
                + (
                    self.k1 * (np.outer(self.D, self.Dz) + np.outer(self.Dz, self.D))
                    + self.k2 * np.outer(self.Dz, self.Dz)
                )
                / self.k
            )
        return out


@dataclass(frozen=True)
class MountLink:
    """A mount spring: translation ``H q`` of the mount interface (3 x n), stiffness / damping (3,)."""

    name: str
    H: np.ndarray
    k: np.ndarray
    c: np.ndarray


@dataclass(frozen=True)
class HousingSurface:
    """Radiating surface of the housing: face normal displacement ``S @ q`` (faces x n), areas [m^2],
    plus the arrays of ``parts.housing.surface_arrays`` (gearbox coordinates) for plots."""

    S: np.ndarray
    areas: np.ndarray
    arrays: dict


@dataclass
class LinearModel:
    """Linearised gearbox; see the module docstring for the coordinates.

    Attributes
    ----------
    M, D, K, G1 : ndarray (n, n)
        Mass, damping (bearings, meshes, housing, mounts), stiffness, gyroscopic matrix per unit input
        speed [rad/s] (skew); the damped system at input speed ``Omega`` has ``D + Omega G1``.
    labels : list of str
        Name of each coordinate (``"<shaft>.ux"``, ``"housing.frame.ux"``, ``"housing.q3"``).
    blocks : dict
        Subsystem name -> index array of its coordinates (shafts, and ``"housing"``).
    driveline : ndarray (n, n)
        The part of ``K`` from the driveline elements: the drive's and the load's couplings, engaged clutches
        and the speed loops' angle gains (zeros if there are none).
    """

    prepared: PreparedGearbox
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    G1: np.ndarray
    labels: list[str]
    blocks: dict[str, np.ndarray]
    bearings: dict[str, BearingLink]
    meshes: dict[str, MeshLink]
    mounts: dict[str, MountLink] = field(default_factory=dict)
    housing: ReducedBody | None = None
    surface: HousingSurface | None = None
    shaft_maps: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    seat_maps: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = field(default_factory=dict)
    shaft_bodies: dict[str, ReducedBody] = field(default_factory=dict)
    housing_centre: np.ndarray | None = None  # origin of the housing body frame in the simulation frame
    driveline: np.ndarray | None = None

    @property
    def model(self) -> GearboxModel:
        return self.prepared.model

    @property
    def parts(self) -> GearboxParts:
        return self.prepared.parts

    @property
    def statics(self) -> StaticSolution:
        return self.prepared.statics

    @property
    def frame(self) -> Frame:
        return self.prepared.frame

    @property
    def n(self) -> int:
        return self.M.shape[0]

    def damping(self, speed: float) -> np.ndarray:
        """``D + Omega G1`` at the input speed ``speed`` [rad/s] (speed-dependent bearings at the model's speed;
        :meth:`at_speed` has them at any)."""
        return self.D + speed * self.G1

    @property
    def speed_rpm(self) -> float:
        """Input speed [rpm] of the static state and of the bearing coefficients in ``K`` and ``D``."""
        return self.prepared.speed

    def at_speed(self, speed_rpm: float) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness and damping (gyroscopic terms included) at the input speed ``speed_rpm``: ``K``, ``D`` with
        every speed-dependent bearing's coefficients taken at that speed."""
        K, D = self.K.copy(), self.damping(speed_rpm * math.pi / 30)
        for b in self.bearings.values():
            if b.table is not None:
                K1, C1 = b.at_speed(speed_rpm)
                K += b.B.T @ (K1 - b.K) @ b.B
                D += b.B.T @ (C1 - b.C) @ b.B
        return K, D

    def shaft_point(self, shaft: str, point_sim: np.ndarray) -> np.ndarray:
        """(6, n): ``[u, phi]`` of a point of a shaft (simulation frame) from the coordinates.

        On a flexible shaft the point moves rigidly with the nearest seat (gear or bearing) marker."""
        seats = self.seat_maps.get(shaft)
        if seats:
            p = np.asarray(point_sim, float)
            centre, A = min(seats.values(), key=lambda ca: float(np.linalg.norm(ca[0] - p)))
            return point_map(p - centre) @ A
        P, centre = self.shaft_maps[shaft]
        return point_map(np.asarray(point_sim) - centre) @ P

    def housing_mounted(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``M, D, K`` of the housing alone on its mounts (no bearings), housing coordinates."""
        if self.housing is None:
            raise ValueError("the model has no flexible housing (or rigid_housing=True)")
        i = self.blocks["housing"]
        K = np.zeros((len(i), len(i)))
        D = np.zeros_like(K)
        mass, stiff, _ = reduced_system(self.housing)
        K += stiff
        D[6:, 6:] = self.housing.damping_matrix(self.model.housing.modal_damping, damping_basis(self.model))
        for m in self.mounts.values():
            H = m.H[:, i]
            K += H.T @ np.diag(m.k) @ H
            D += H.T @ np.diag(m.c) @ H
        return mass, D, K


def spin_axis(model: GearboxModel, frame: Frame, shaft: str) -> np.ndarray:
    """Spin axis of a shaft in the simulation frame: z, or for the worm shafts of a worm gearbox the
    shaft direction turned into the frame (+-y; worm frames put every shaft along y or z)."""
    if frame.worm_axis is None:
        return Z_AXIS
    e = np.asarray(model.shaft(shaft).direction, float)
    return frame.to_sim(e / np.linalg.norm(e))


def damping_basis(model: GearboxModel) -> str:
    """The housing's modal-damping basis of the time domain: component modes for the linear
    superelement, free modes for the FFRF body (``ReducedBody.damping_matrix``)."""
    return "component" if model.housing.formulation == "linear" else "free"


def linear_model(
    model: GearboxModel,
    torque: float | None = None,
    rigid_housing: bool = False,
    prepared: PreparedGearbox | None = None,
) -> LinearModel:
    """Assemble the linearised gearbox at the static state under the output torque.

    Parameters
    ----------
    model : GearboxModel
    torque : float, optional
        Output torque [N m]; default the model's load torque.
    rigid_housing : bool
        Bearings seated in the housing go to ground even if the housing is flexible.
    prepared : PreparedGearbox, optional
        Reuse a :func:`~mbs_gearbox.parts.prepare` result (must match ``torque``).

    Raises
    ------
    ValueError
        Crossed shafts without a worm pair, a shaft not connected to the input.
    NotImplementedError
        An imported FE housing; on a flexible shaft: clutch packs, a pilot bearing's outer ring.
    """
    flexible = {s.name for s in model.shafts if s.flexible}
    for c in model.clutches:
        if c.shaft in flexible and c.pack_mass > 0:
            raise NotImplementedError(
                f"clutches: clutch {c.name!r} has a pack mass on flexible shaft {c.shaft!r}; not supported yet"
            )
    prepared = prepared or prepare(model, torque)
    parts, statics, frame = prepared.parts, prepared.statics, prepared.frame
    R = frame.rotation
    for name, r in parts.ratios.items():
        if not np.isfinite(r):
            raise ValueError(f"shafts: shaft {name!r} is not connected to the input by gears or engaged clutches")

    # --- full coordinate vector: 6 per shaft, then the housing --------------------------------
    labels: list[str] = []
    centres, index = {}, {}
    shaft_bodies: dict[str, ReducedBody] = {}
    for s in model.shafts:
        nm = 0
        if s.name in flexible:
            _, sb, origin, _, _ = reduced_shaft(model, frame, s.name)
            shaft_bodies[s.name], nm = sb, sb.n_modes
            centres[s.name] = origin
        else:
            centres[s.name] = frame.to_sim(parts.mass[s.name].centre)
        index[s.name] = np.arange(len(labels), len(labels) + 6 + nm)
        labels += [f"{s.name}.{d}" for d in DOF_NAMES] + [f"{s.name}.q{i}" for i in range(nm)]
    body = surf = None
    if model.housing.flexible and not rigid_housing:
        housing = housing_part(model, frame)
        body = housing.body
        nh = 6 + body.n_modes
        index["housing"] = np.arange(len(labels), len(labels) + nh)
        labels += [f"housing.frame.{d}" for d in DOF_NAMES] + [f"housing.q{i}" for i in range(body.n_modes)]
    # the drive's motor rotor and the load machine, where couplings join them to their shafts
    rotors = (
        {"motor": model.drive.motor_inertia} if model.drive.kind == "motor" and model.drive.coupling_stiffness else {}
    )
    if model.load.coupling_stiffness > 0.0:
        rotors["load_machine"] = model.load.machine_inertia
    for name in rotors:
        index[name] = np.array([len(labels)])
        labels.append(f"{name}.phz")
    n = len(labels)
    M, D, K, G1 = (np.zeros((n, n)) for _ in range(4))

    def sel(name: str) -> np.ndarray:
        P = np.zeros((len(index[name]), n))
        P[np.arange(len(index[name])), index[name]] = 1.0
        return P

    shaft_P = {s.name: sel(s.name)[:6] for s in model.shafts}
    seat_maps: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for s in model.shafts:
        mp = parts.mass[s.name]
        i = index[s.name]
        if s.name not in flexible:
            M[np.ix_(i, i)] = rigid_body_mass(mp.mass, R @ mp.inertia @ R.T)
            G1[np.ix_(i, i)] = parts.ratios[s.name] * gyroscopic_block(mp.polar, spin_axis(model, frame, s.name))
            continue
        sb = shaft_bodies[s.name]
        mass_s, stiff_s, _ = reduced_system(sb)
        M[np.ix_(i, i)] = mass_s
        K[np.ix_(i, i)] = stiff_s
        # the damping basis of the time domain (shafts.formulation)
        basis = "component" if s.formulation == "linear" else "free"
        D[np.ix_(i[6:], i[6:])] = sb.damping_matrix(s.modal_damping, basis)
        # frame origin on the spin axis: inertiaLocal[2, 2] is the shaft body's polar inertia
        G1[np.ix_(i, i)] = parts.ratios[s.name] * np.pad(
            gyroscopic_block(sb.ffrf["inertiaLocal"][2, 2]), ((0, sb.n_modes), (0, sb.n_modes))
        )
        P = sel(s.name)
        seat_maps[s.name] = {
            k[len("seat_") :]: (centres[s.name] + sb.interfaces[k].centre, marker_motion_map(sb, k) @ P)
            for k in sb.interfaces
        }
        seated = [(g.name, g.axial_position, *gear_disc(model, g)) for g in model.gears_on(s.name)]
        seated += [(d.name, d.axial_position, *disk_properties(model, d)) for d in model.disks_on(s.name)]
        for part, at, m_g, polar, transverse in seated:
            c_seat, A = seat_maps[s.name][part]
            T = point_map(frame.to_sim(model.shaft(s.name).point(at)) - c_seat) @ A
            M += T.T @ rigid_body_mass(m_g, np.diag([transverse, transverse, polar])) @ T
            G1 += parts.ratios[s.name] * (T.T @ gyroscopic_block(polar) @ T)

    def station(shaft: str, item: str, point: np.ndarray) -> np.ndarray:
        """(6, n) motion of ``point`` of ``shaft``: rigid-body map, or the seat of ``item`` if flexible."""
        if shaft not in flexible:
            return point_map(point - centres[shaft]) @ shaft_P[shaft]
        c_seat, A = seat_maps[shaft][item]
        return point_map(point - c_seat) @ A

    itf_map = {}
    if body is not None:
        mass_h, stiff_h, _ = reduced_system(body)
        i = index["housing"]
        M[np.ix_(i, i)] = mass_h
        K[np.ix_(i, i)] = stiff_h
        Dh = np.zeros_like(mass_h)
        Dh[6:, 6:] = body.damping_matrix(model.housing.modal_damping, damping_basis(model))
        D[np.ix_(i, i)] = Dh
        Ph = sel("housing")
        itf_map = {k: marker_motion_map(body, k) @ Ph for k in body.interfaces}
        arrays = surface_arrays(housing, frame)
        rigid_sim = arrays["face_rigid"] @ np.kron(np.eye(2), R.T)
        S = np.hstack((rigid_sim, arrays["face_modes"])) @ Ph
        surf = HousingSurface(S, np.asarray(arrays["areas"], float), arrays)

    # --- bearings -----------------------------------------------------------------------------
    links: dict[str, BearingLink] = {}
    for ib, b in enumerate(model.bearings):
        st = statics.bearings[b.name]
        Rs = R @ bearing_frame(model, b)
        Rb = np.kron(np.eye(2), Rs)
        if b.type == "linear":
            Kl, Cl = linear_coefficients(b, abs(parts.ratios[b.shaft]) * prepared.speed, f"bearings[{ib}]")
            Kb, Cb = Rb @ Kl @ Rb.T, Rb @ Cl @ Rb.T
        else:
            Kb = Rb @ st.stiffness @ Rb.T
            Cb = b.damping_factor * Kb
        p = frame.to_sim(model.shaft(b.shaft).point(b.axial_position))
        Bq = station(b.shaft, b.name, p)
        if b.outer_shaft:
            if b.outer_shaft in flexible:
                raise NotImplementedError(
                    f"bearings: bearing {b.name!r} has its outer ring on flexible shaft "
                    f"{b.outer_shaft!r}; not supported yet"
                )
            po = frame.to_sim(model.shaft(b.outer_shaft).point(b.outer_axial_position))
            Bq = Bq - point_map(po - centres[b.outer_shaft]) @ shaft_P[b.outer_shaft]
            outer = b.outer_shaft
        elif body is not None:
            Bq = Bq - itf_map[f"bore_{b.name}"]
            outer = "housing"
        else:
            outer = "ground"
        K += Bq.T @ Kb @ Bq
        D += Bq.T @ Cb @ Bq
        table = b if b.type == "linear" and b.coefficients.speed_rpm else None
        links[b.name] = BearingLink(b.name, Bq, Kb, Cb, outer, R.T, table, Rb, abs(parts.ratios[b.shaft]))

    # --- mounts -------------------------------------------------------------------------------
    mounts: dict[str, MountLink] = {}
    if body is not None:
        for m in model.housing.mounts:
            H = itf_map[f"mount_{m.name}"][:3]
            k = np.abs(R) @ np.asarray(m.stiffness, float)  # axis-aligned frame: a permutation
            c = np.abs(R) @ np.asarray(m.damping, float)
            K += H.T @ np.diag(k) @ H
            D += H.T @ np.diag(c) @ H
            mounts[m.name] = MountLink(m.name, H, k, c)

    # --- meshes -------------------------------------------------------------------------------
    meshes: dict[str, MeshLink] = {}
    for pp in parts.pairs:
        d1, d2, _ = mesh_vectors(model, parts.ratios, frame, pp, centres[pp.driving_shaft], centres[pp.driven_shaft])
        if pp.geometry is None:
            # worm pair (mean mesh stiffness only: the parametric k(t) terms need the time domain)
            rb1 = abs(d1[3:] @ spin_axis(model, frame, pp.driving_shaft))
            rb2 = abs(d2[3:] @ spin_axis(model, frame, pp.driven_shaft))
        else:
            rb1, rb2 = pp.r_b_driving, pp.r_b_driven
        g1, g2 = model.gear(pp.pair.driving), model.gear(pp.pair.driven)
        # d1, d2 are about centres[shaft]: on a flexible shaft that point moves rigidly with the gear seat
        Dv = d1 @ station(g1.shaft, g1.name, centres[g1.shaft]) - d2 @ station(g2.shaft, g2.name, centres[g2.shaft])
        F0 = statics.mesh_forces[pp.name]
        k = pp.mesh_stiffness(F0)
        m_eq = gears.equivalent_mass(parts.mass[pp.driving_shaft].polar, parts.mass[pp.driven_shaft].polar, rb1, rb2)
        c = 2.0 * pp.pair.damping_ratio * math.sqrt(k * m_eq)
        link = MeshLink(pp.name, Dv, k, c, m_eq, F0, parts.mesh_order(pp.name))
        if pp.slices > 1:
            dz = mesh_tilt_vectors(model, parts.ratios, pp, d1)
            Dz = dz @ station(g1.shaft, g1.name, centres[g1.shaft]) - dz @ station(g2.shaft, g2.name, centres[g2.shaft])
            kg, zg = gears.slice_stiffness(pp.table, pp.slices, F0)
            kg = kg * (k / kg.sum())
            link = replace(link, Dz=Dz, k1=float(kg @ zg), k2=float(kg @ zg**2))
        Km = link.matrix()
        K += k * Km
        D += c * Km
        meshes[pp.name] = link

    # --- clutches -----------------------------------------------------------------------------
    # the driveline's stiffness (clutches here, couplings and speed loops below) is kept apart in Kd: a coupling on a
    # flexible shaft's spin coordinate lies inside that shaft's block, where the strain-energy split could not tell
    # it from the shaft's own elasticity
    Kd = np.zeros((n, n))
    for cl in model.clutches:
        if cl.engaged and cl.shaft_b:
            e = np.zeros(n)
            e[index[cl.shaft][5]] += 1.0
            e[index[cl.shaft_b][5]] -= 1.0
            Kd += cl.torsional_stiffness * np.outer(e, e)
            ja, jb = parts.mass[cl.shaft].polar, parts.mass[cl.shaft_b].polar
            D += 2 * CLUTCH_DAMPING_RATIO * math.sqrt(cl.torsional_stiffness * ja * jb / (ja + jb)) * np.outer(e, e)

    # --- driveline: motor rotor, load machine, their couplings and speed controllers -------------
    def spin(shaft: str) -> int:
        return int(index[shaft][3 + int(np.argmax(np.abs(spin_axis(model, frame, shaft))))])

    def couple(a: int, b: int, k: float, c: float) -> None:
        e = np.zeros(n)
        e[a], e[b] = 1.0, -1.0
        Kd[:] += k * np.outer(e, e)
        D[:] += c * np.outer(e, e)

    drv, ld = model.drive, model.load
    gains = controller_gains(model, {s: parts.mass[s].polar for s in parts.mass}, parts.ratios)
    for name, J in rotors.items():
        i = int(index[name][0])
        M[i, i] = J
        if name == "motor":
            couple(i, spin(drv.shaft), drv.coupling_stiffness, drv.coupling_damping)
        else:
            couple(spin(ld.shaft), i, ld.coupling_stiffness, ld.coupling_damping)
    for who, target in (
        ("drive", "motor" if "motor" in rotors else drv.shaft),
        ("load", "load_machine" if "load_machine" in rotors else ld.shaft),
    ):
        if who in gains:  # a PI speed loop: ki on the angle, kp on the speed of its coordinate, to ground
            i = int(index[target][0]) if target in rotors else spin(target)
            kp, ki = gains[who]
            Kd[i, i] += ki
            D[i, i] += kp
    K += Kd

    # --- a kinematic drive holds the input spin: remove that coordinate -------------------------
    keep = np.ones(n, dtype=bool)
    if drv.kind == "kinematic":
        keep[spin(drv.shaft)] = False
    new = -np.ones(n, dtype=int)
    new[keep] = np.arange(keep.sum())
    cut = np.ix_(keep, keep)
    lm = LinearModel(
        prepared,
        M[cut],
        D[cut],
        K[cut],
        G1[cut],
        [lab for lab, k_ in zip(labels, keep) if k_],
        {k: new[v][new[v] >= 0] for k, v in index.items()},
        {k: replace(v, B=v.B[:, keep]) for k, v in links.items()},
        {k: replace(v, D=v.D[keep], Dz=None if v.Dz is None else v.Dz[keep]) for k, v in meshes.items()},
        {k: MountLink(v.name, v.H[:, keep], v.k, v.c) for k, v in mounts.items()},
        body,
        HousingSurface(surf.S[:, keep], surf.areas, surf.arrays) if surf is not None else None,
        {s: (shaft_P[s][:, keep], centres[s]) for s in shaft_P},
        {s: {k: (c, A[:, keep]) for k, (c, A) in v.items()} for s, v in seat_maps.items()},
        shaft_bodies,
        housing.centre if body is not None else None,
        Kd[cut],
    )
    return lm
