"""Loaded tooth contact analysis (LTCA): static transmission error and mesh
stiffness tables over the mesh cycle and the load.

Model
-----
* Thin-slice model: the face width is cut into ``n_slices`` slices; each slice
  is a spur gear pair with the transverse profile, shifted along the
  transverse line of action by ``zeta tan(beta_b)`` (``zeta`` = axial position).
* Tooth-pair compliance per unit width along the transverse line of action,
  sum of, for each gear, bending + shear + axial compression of the tooth as a
  non-uniform cantilever (potential-energy method, Yang & Lin 1987,
  J. Mech. Transm. Autom. Des. 109:189; Tian 2004, MSc thesis U. Alberta, with
  a radial straight flank between root and base circle when the root circle
  lies inside the base circle) plus the fillet-foundation compliance of
  Sainsot, Velex & Duverger (2004, J. Mech. Des. 126:748, eq. (8) and its
  polynomial coefficients), plus linearised Hertzian line contact
  (Yang & Sun 1985, J. Mech. Transm. Autom. Des. 107:306):
  ``1/k_h = 4(1-nu^2)/(pi E)`` per unit width for equal materials.
  Slices are uncoupled (diagonal compliance matrix H).
* Helical slices: the normal line load along the inclined contact line equals
  the transverse force per unit face width, so a slice of width ``db`` has
  stiffness ``cos(beta_b) db / lambda`` along the transverse line of action.
* Micro-geometry as initial separations ``e``: tip relief (linear or
  parabolic) on each gear over a roll length from its tip, crowning
  ``C_b (2 zeta / b)^2`` and a lead slope (misalignment) across the width.
* Contact problem of Rigaud/Tavakoli as written in the seed paper 003,
  sect. 2.3: ``H P = delta 1 - e`` on loaded points, ``sum P = F``,
  ``P_i >= 0``, others open. With diagonal H the solution is exact and
  piecewise linear in ``delta``; it is solved by sorting the separations.

Tabulated quantities
--------------------
``load`` is the total force along the transverse line of action,
``F_bt = T_1 / r_b1`` [N] (normal force ``F_bt / cos(beta_b)``);
``ste`` is the approach of the gear bodies along the transverse line of action
[m] (``r_b1 theta_1 + r_b2 theta_2`` for a driving pinion), including the
no-load separation created by the modifications; ``stiffness = dF/dSTE``
[N/m]. The mesh position is the fraction of one transverse base pitch,
``frac(z1 theta_1 / 2 pi)``; position 0 puts the start of active profile A
of one tooth pair at the face centre.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .involute import PairGeometry, inv

# Sainsot et al. (2004) coefficients A..F of X*(h_fi, theta_f) = A/theta_f^2 +
# B h_fi^2 + C h_fi/theta_f + D/theta_f + E h_fi + F, for L*, M*, P*, Q*.
_SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}


@dataclass(frozen=True)
class Modifications:
    """Flank modifications (all amounts are material removed, [m]).

    Attributes
    ----------
    tip_relief1, tip_relief2 : float
        Tip relief amount C_a at the tip of pinion / wheel [m] (normal to the
        flank, measured along the line of action).
    tip_length1, tip_length2 : float
        Relief length as roll length along the line of action from the tip [m].
    relief_shape : str
        ``"linear"`` or ``"parabolic"``.
    crowning : float
        Total lead crowning C_b of the pair (sum of both gears) [m].
    lead_slope : float
        Total lead slope (misalignment in the plane of action) across the face
        width [m]: separation grows linearly from 0 at the face end ``zeta = -b/2``
        to ``lead_slope`` at ``+b/2``; negative: from 0 at ``+b/2`` to ``|lead_slope|``
        at ``-b/2``.
    """

    tip_relief1: float = 0.0
    tip_length1: float = 0.0
    tip_relief2: float = 0.0
    tip_length2: float = 0.0
    relief_shape: str = "linear"
    crowning: float = 0.0
    lead_slope: float = 0.0

    def __post_init__(self):
        if self.relief_shape not in ("linear", "parabolic"):
            raise ValueError(f"relief_shape must be 'linear' or 'parabolic', got {self.relief_shape!r}")
        for name in ("tip_relief1", "tip_length1", "tip_relief2", "tip_length2", "crowning"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0 [m], got {getattr(self, name)}")
        for amount, length, k in ((self.tip_relief1, self.tip_length1, 1), (self.tip_relief2, self.tip_length2, 2)):
            if amount > 0 and length <= 0:
                raise ValueError(f"tip_length{k} must be > 0 [m] when tip_relief{k} > 0")


@dataclass(frozen=True)
class MeshTable:
    """Static transmission error and mesh stiffness over mesh position and load.

    Attributes
    ----------
    position : ndarray, shape (P,)
        Mesh position, fraction of one mesh cycle in [0, 1), increasing,
        periodic with period 1.
    load : ndarray, shape (L,)
        Force along the transverse line of action [N], increasing, >= 0.
    ste : ndarray, shape (P, L)
        Static transmission error along the transverse line of action [m].
    stiffness : ndarray, shape (P, L)
        Mesh stiffness dF/dSTE [N/m].
    provenance : dict
        Method, discretisation and parameters that made the table.
    slice_load : ndarray, shape (P, L, S)
        Force carried by each of S slices across the face width at each position and load [N] (they add up
        to ``load``); shape (P, L, 0) for a table without slices.
    slice_position : ndarray, shape (S,)
        Centre of each slice from the face centre [m], increasing in the direction in which the helix moves
        the contact along the line of action (the LTCA's ``zeta``: a slice at larger ``zeta`` meshes later).
    slice_width : ndarray, shape (S,)
        Width of each slice along the face [m].
    """

    position: np.ndarray
    load: np.ndarray
    ste: np.ndarray
    stiffness: np.ndarray
    provenance: dict = field(default_factory=dict)
    slice_load: np.ndarray | None = None
    slice_position: np.ndarray = field(default_factory=lambda: np.zeros(0))
    slice_width: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        if self.slice_load is None:
            object.__setattr__(self, "slice_load", np.zeros(np.shape(self.ste) + (0,)))

    @property
    def n_slices(self) -> int:
        """Slices across the face width (0: a table of the whole mesh only)."""
        return int(self.slice_load.shape[2])

    def _load_weights(self, load: float):
        if not self.load[0] <= load <= self.load[-1]:
            raise ValueError(f"load = {load} N outside the table range [{self.load[0]}, {self.load[-1]}] N")
        i = int(np.clip(np.searchsorted(self.load, load) - 1, 0, len(self.load) - 2)) if len(self.load) > 1 else 0
        if len(self.load) == 1:
            return 0, 0, 1.0
        t = (load - self.load[i]) / (self.load[i + 1] - self.load[i])
        return i, i + 1, t

    def ste_at_load(self, load: float) -> np.ndarray:
        """STE over the mesh positions at ``load`` (linear in load) [m]."""
        i, j, t = self._load_weights(load)
        return (1 - t) * self.ste[:, i] + t * self.ste[:, j]

    def stiffness_at_load(self, load: float) -> np.ndarray:
        """Mesh stiffness over the mesh positions at ``load`` [N/m]."""
        i, j, t = self._load_weights(load)
        return (1 - t) * self.stiffness[:, i] + t * self.stiffness[:, j]

    def mean_stiffness(self, load: float) -> float:
        """Mean of dF/dSTE over one mesh cycle at ``load`` [N/m]."""
        return float(np.mean(self.stiffness_at_load(load)))

    def ste_peak_to_peak(self, load: float) -> float:
        """Peak-to-peak STE over one mesh cycle at ``load`` [m]."""
        s = self.ste_at_load(load)
        return float(s.max() - s.min())


@dataclass(frozen=True)
class BeamIntegrals:
    """Cumulative section integrals of a non-uniform cantilever of unit width.

    Integrals run from the clamped root ``u[0]`` to ``u``: ``I0 = int 1/(E I)``,
    ``I1 = int u/(E I)``, ``I2 = int u^2/(E I)``, ``J_s = int 1.2/(G A)``,
    ``J_a = int 1/(E A)`` with ``A = 2 h``, ``I = (2 h)^3 / 12``.
    """

    u: np.ndarray
    I0: np.ndarray
    I1: np.ndarray
    I2: np.ndarray
    J_s: np.ndarray
    J_a: np.ndarray


def beam_section_integrals(u: np.ndarray, half_thickness: np.ndarray, E: float, nu: float) -> BeamIntegrals:
    """Cumulative integrals (trapezoidal) of a cantilever of half thickness ``h(u)``.

    Parameters
    ----------
    u : ndarray
        Increasing coordinate along the beam axis from the root [m].
    half_thickness : ndarray
        Half thickness at ``u`` [m].
    E, nu : float
        Young's modulus [Pa] and Poisson ratio (shear modulus ``E / 2(1+nu)``).
    """
    h = np.asarray(half_thickness, dtype=float)
    u = np.asarray(u, dtype=float)
    G = E / (2.0 * (1.0 + nu))
    inv_EI = 12.0 / (E * (2.0 * h) ** 3)
    inv_GA = 1.2 / (G * 2.0 * h)
    inv_EA = 1.0 / (E * 2.0 * h)

    def cum(f):
        return np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(u))))

    return BeamIntegrals(
        u=u, I0=cum(inv_EI), I1=cum(u * inv_EI), I2=cum(u**2 * inv_EI), J_s=cum(inv_GA), J_a=cum(inv_EA)
    )


def cantilever_compliance(beam: BeamIntegrals, u_c, y_c, load_angle) -> np.ndarray:
    """Potential-energy compliance of a cantilever for a unit load [m^2/N].

    The load acts at axial position ``u_c`` and lateral offset ``y_c`` from the
    axis, inclined by ``load_angle`` to the normal of the axis (Yang & Lin 1987:
    bending moment ``M(u) = F[(u_c - u) cos a - y_c sin a]``). Returns bending +
    shear + axial compression ``2U/F^2`` per unit width.
    """
    ca, sa = np.cos(load_angle), np.sin(load_angle)
    I0, I1, I2, Js, Ja = (np.interp(u_c, beam.u, q) for q in (beam.I0, beam.I1, beam.I2, beam.J_s, beam.J_a))
    A = u_c * ca - y_c * sa
    return A**2 * I0 - 2 * A * ca * I1 + ca**2 * I2 + ca**2 * Js + sa**2 * Ja


@dataclass(frozen=True)
class _ToothProfile:
    """Discretised tooth of one gear in the transverse plane (unit width)."""

    r_b: float
    r_f: float
    beam: BeamIntegrals
    E: float
    theta_f: float
    h_fi: float
    s_over_d: float
    alpha_t: float


def _profile(
    g: PairGeometry, gear: int, E: float, nu: float, bore_diameter: float | None, n_profile: int
) -> _ToothProfile:
    z, d, d_b, d_a, d_f, x = (
        (g.z1, g.d1, g.d_b1, g.d_a1, g.d_f1, g.x1) if gear == 1 else (g.z2, g.d2, g.d_b2, g.d_a2, g.d_f2, g.x2)
    )
    r_b, r_f, r_a = 0.5 * d_b, 0.5 * d_f, 0.5 * d_a
    s_over_d = g.m_t * (0.5 * np.pi + 2.0 * x * np.tan(g.alpha_n)) / d

    def psi(r):
        return s_over_d + inv(g.alpha_t) - inv(np.arccos(np.minimum(r_b / r, 1.0)))

    r_s = max(r_b, r_f)
    # Dense near the root where 1/I is largest.
    t = np.linspace(0.0, 1.0, n_profile)
    r = r_f + (r_a - r_f) * t**1.5
    ps = np.where(r < r_s, psi(r_s), psi(np.maximum(r, r_s)))
    beam = beam_section_integrals(r * np.cos(ps), r * np.sin(ps), E, nu)
    # Half tooth angle at the root circle from the generating rack (tangency of
    # the rack tip rounding with the root line), transverse plane.
    X = (
        0.25 * np.pi * g.m_t
        + g.h_fP * np.tan(g.alpha_t)
        + g.rho_fP * (1.0 - np.sin(g.alpha_n)) / np.cos(g.alpha_n) / np.cos(g.beta)
    )
    theta_f = X / (0.5 * d)
    r_int = 0.5 * (bore_diameter if bore_diameter is not None else 0.5 * d_f)
    if not 0 < r_int < r_f:
        raise ValueError(f"bore_diameter{gear} must be in (0, d_f{gear}) [m], got {2 * r_int}")
    return _ToothProfile(
        r_b=r_b, r_f=r_f, beam=beam, E=E, theta_f=theta_f, h_fi=r_f / r_int, s_over_d=s_over_d, alpha_t=g.alpha_t
    )


def _sainsot(name: str, h_fi: float, theta_f: float) -> float:
    A, B, C, D, E, F = _SAINSOT[name]
    return A / theta_f**2 + B * h_fi**2 + C * h_fi / theta_f + D / theta_f + E * h_fi + F


def tooth_compliance(p: _ToothProfile, rho: np.ndarray, include_fillet: bool = True) -> np.ndarray:
    """Compliance of one tooth per unit width at roll length ``rho`` [m^2/N].

    Bending + shear + axial compression (potential energy) + fillet foundation,
    for a unit line load along the line of action at the contact point whose
    distance from the tangency point on the base circle is ``rho``.
    """
    rho = np.asarray(rho, dtype=float)
    r_c = np.sqrt(p.r_b**2 + rho**2)
    alpha_c = np.arctan2(rho, p.r_b)
    psi_c = p.s_over_d + inv(p.alpha_t) - inv(alpha_c)
    a1 = alpha_c - psi_c  # angle of the load with the normal to the centreline
    u_c = r_c * np.cos(psi_c)
    y_c = r_c * np.sin(psi_c)
    ca = np.cos(a1)
    q = cantilever_compliance(p.beam, u_c, y_c, a1)
    if include_fillet:
        u_f = u_c - y_c * np.tan(a1) - p.r_f
        S_f = 2.0 * p.r_f * p.theta_f
        L, M, P, Q = (_sainsot(k, p.h_fi, p.theta_f) for k in "LMPQ")
        q = q + ca**2 / p.E * (L * (u_f / S_f) ** 2 + M * (u_f / S_f) + P * (1 + Q * np.tan(a1) ** 2))
    return q


def pair_compliance(
    geometry: PairGeometry,
    rho1: np.ndarray,
    E: tuple[float, float] = (206e9, 206e9),
    nu: tuple[float, float] = (0.3, 0.3),
    bore_diameters: tuple = (None, None),
    n_profile: int = 400,
    include_fillet: bool = True,
) -> np.ndarray:
    """Tooth-pair compliance per unit width along the transverse line of action.

    Parameters
    ----------
    geometry : PairGeometry
    rho1 : array_like
        Roll length of the contact point on the pinion from T1 [m].
    E, nu : tuple of float
        Young's moduli [Pa] and Poisson ratios of pinion and wheel.
    bore_diameters : tuple
        Bore diameters [m] for the fillet foundation (default ``0.5 d_f``).

    Returns
    -------
    ndarray
        Compliance [m^2/N]: approach per unit line load (spur slice).
    """
    g = geometry
    p1 = _profile(g, 1, E[0], nu[0], bore_diameters[0], n_profile)
    p2 = _profile(g, 2, E[1], nu[1], bore_diameters[1], n_profile)
    rho1 = np.asarray(rho1, dtype=float)
    q_h = 2.0 / np.pi * ((1 - nu[0] ** 2) / E[0] + (1 - nu[1] ** 2) / E[1])
    return tooth_compliance(p1, rho1, include_fillet) + tooth_compliance(p2, g.T1T2 - rho1, include_fillet) + q_h


def _separation(g: PairGeometry, mods: Modifications, rho1: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    e = np.zeros(np.broadcast(rho1, zeta).shape)
    power = 1 if mods.relief_shape == "linear" else 2
    if mods.tip_relief1 > 0:
        s = np.clip((rho1 - (g.rho_E - mods.tip_length1)) / mods.tip_length1, 0.0, None)
        e = e + mods.tip_relief1 * s**power
    if mods.tip_relief2 > 0:
        s = np.clip(((g.rho_A + mods.tip_length2) - rho1) / mods.tip_length2, 0.0, None)
        e = e + mods.tip_relief2 * s**power
    return e + lead_separation(mods, zeta, g.b)


def lead_separation(mods: Modifications, zeta, b: float) -> np.ndarray:
    """Separation of the lead modifications (crowning and lead slope) at ``zeta`` across a face of width ``b`` [m].

    Examples
    --------
    >>> lead_separation(Modifications(crowning=4e-6, lead_slope=-2e-6), np.array([-0.01, 0.0, 0.01]), 0.02).tolist()
    [6e-06, 1e-06, 4e-06]
    """
    zeta = np.asarray(zeta, float)
    slope = abs(mods.lead_slope) * (np.sign(mods.lead_slope) * zeta / b + 0.5)
    return mods.crowning * (2.0 * zeta / b) ** 2 + slope


def static_transmission_error(
    geometry: PairGeometry,
    positions,
    loads,
    n_slices: int = 21,
    modifications: Modifications | None = None,
    E: tuple[float, float] = (206e9, 206e9),
    nu: tuple[float, float] = (0.3, 0.3),
    bore_diameters: tuple = (None, None),
    n_profile: int = 400,
    include_fillet: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the contact problem at arbitrary mesh positions and loads.

    Parameters
    ----------
    geometry : PairGeometry
    positions : array_like, shape (P,)
        Mesh positions (fraction of the mesh cycle, any real value).
    loads : array_like, shape (L,)
        Forces along the transverse line of action [N], >= 0.
    n_slices, modifications, E, nu, bore_diameters, n_profile, include_fillet
        See :func:`build_mesh_table`.

    Returns
    -------
    ste, stiffness : ndarray, shape (P, L)
        STE [m] and dF/dSTE [N/m].
    """
    ste, stiffness, _, _ = sliced_transmission_error(
        geometry, positions, loads, n_slices, modifications, E, nu, bore_diameters, n_profile, include_fillet
    )
    return ste, stiffness


def sliced_transmission_error(
    geometry: PairGeometry,
    positions,
    loads,
    n_slices: int = 21,
    modifications: Modifications | None = None,
    E: tuple[float, float] = (206e9, 206e9),
    nu: tuple[float, float] = (0.3, 0.3),
    bore_diameters: tuple = (None, None),
    n_profile: int = 400,
    include_fillet: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`static_transmission_error` with the load distribution across the face width.

    Returns
    -------
    ste, stiffness : ndarray, shape (P, L)
        STE [m] and dF/dSTE [N/m].
    slice_load : ndarray, shape (P, L, n_slices)
        Force each slice carries [N]; the slices add up to the load.
    zeta : ndarray, shape (n_slices,)
        Slice centres from the face centre [m] (see :attr:`MeshTable.slice_position`).

    Examples
    --------
    A lead slope of 20 um over the face puts the load on the end that meets first:

    >>> from mbs_gearbox.gears.involute import pair_geometry
    >>> g = pair_geometry(30, 30, 3e-3, np.radians(20), 0.0, b1=0.03, b2=0.03)
    >>> _, _, w, z = sliced_transmission_error(g, [0.3], [3000.0], 10, Modifications(lead_slope=20e-6))
    >>> bool(w[0, 0, 0] > w[0, 0, -1]), round(float(w.sum()), 6)
    (True, 3000.0)
    """
    g = geometry
    loads = np.asarray(loads, dtype=float)
    pos = np.atleast_1d(np.asarray(positions, dtype=float))
    if loads.ndim != 1 or loads.size < 1 or np.any(loads < 0):
        raise ValueError("loads must be a 1-D array of forces >= 0 [N]")
    if n_slices < 1:
        raise ValueError(f"n_slices must be >= 1, got {n_slices}")
    mods = modifications or Modifications()
    db = g.b / n_slices
    zeta = -0.5 * g.b + db * (np.arange(n_slices) + 0.5)
    shift = zeta * np.tan(g.beta_b)
    # Pairs j whose contact line can lie on the path of contact A-E for any
    # requested position (positions outside [0, 1) only renumber the pairs).
    j_lo = int(np.floor(-shift.max() / g.p_bt - pos.max())) - 1
    j_hi = int(np.ceil((g.g_alpha - shift.min()) / g.p_bt - pos.min())) + 1
    j = np.arange(j_lo, j_hi + 1)
    rho1 = g.rho_A + (pos[:, None, None] + j[None, None, :]) * g.p_bt + shift[None, :, None]
    # Fraction of each slice whose contact line lies on the path of contact A-E,
    # so that contact length (and STE) is continuous in the mesh position.
    d_rho = db * np.tan(g.beta_b)
    if d_rho > 0:
        lo = np.maximum(rho1 - 0.5 * d_rho, g.rho_A)
        hi = np.minimum(rho1 + 0.5 * d_rho, g.rho_E)
        frac = np.clip((hi - lo) / d_rho, 0.0, 1.0)
        rho_eff = np.clip(0.5 * (lo + hi), g.rho_A, g.rho_E)
    else:
        frac = ((rho1 >= g.rho_A) & (rho1 <= g.rho_E)).astype(float)
        rho_eff = rho1
    inside = frac > 0
    lam = np.full(rho1.shape, np.inf)
    lam[inside] = pair_compliance(g, rho_eff[inside], E, nu, bore_diameters, n_profile, include_fillet)
    k_pt = np.where(inside, frac * np.cos(g.beta_b) * db / lam, 0.0)  # point stiffness [N/m]
    e = np.where(inside, _separation(g, mods, rho_eff, zeta[None, :, None]), np.inf)
    n_pos = pos.size
    k_pt = k_pt.reshape(n_pos, -1)
    e = e.reshape(n_pos, -1)
    order = np.argsort(e, axis=1)
    e_s = np.take_along_axis(e, order, axis=1)
    k_s = np.take_along_axis(k_pt, order, axis=1)
    finite = np.isfinite(e_s)
    e_f = np.where(finite, e_s, 0.0)
    S1 = np.cumsum(k_s, axis=1)  # sum of k over the first m+1 points
    S2 = np.cumsum(k_s * e_f, axis=1)
    # Force needed to close point m: G_m = e_m S1_{m-1} - S2_{m-1}
    G = np.where(
        finite,
        e_f * np.concatenate((np.zeros((n_pos, 1)), S1[:, :-1]), axis=1)
        - np.concatenate((np.zeros((n_pos, 1)), S2[:, :-1]), axis=1),
        np.inf,
    )
    m = (G[:, None, :] <= loads[None, :, None]).sum(axis=2) - 1  # last closed point
    m = np.maximum(m, 0)
    S1m = np.take_along_axis(S1, m, axis=1)
    S2m = np.take_along_axis(S2, m, axis=1)
    ste = (loads[None, :] + S2m) / S1m
    # each point's force k (ste - e) where closed, summed per slice
    finite_e = np.isfinite(e)[:, None, :]
    gap = ste[:, :, None] - np.where(finite_e, e[:, None, :], 0.0)
    point_load = np.where(finite_e, k_pt[:, None, :] * np.maximum(gap, 0.0), 0.0)
    slice_load = point_load.reshape(n_pos, loads.size, n_slices, -1).sum(axis=3)
    return ste, S1m, slice_load, zeta


def build_mesh_table(
    geometry: PairGeometry,
    loads,
    n_positions: int = 64,
    n_slices: int = 21,
    modifications: Modifications | None = None,
    E: tuple[float, float] = (206e9, 206e9),
    nu: tuple[float, float] = (0.3, 0.3),
    bore_diameters: tuple = (None, None),
    n_profile: int = 400,
    include_fillet: bool = True,
) -> MeshTable:
    """Build the STE / mesh-stiffness table of a gear pair.

    Parameters
    ----------
    geometry : PairGeometry
    loads : array_like
        Increasing forces along the transverse line of action [N], >= 0.
    n_positions : int
        Number of equally spaced mesh positions in [0, 1).
    n_slices : int
        Number of face-width slices (1 is enough for a spur pair without
        lead modifications).
    modifications : Modifications, optional
    E, nu, bore_diameters, n_profile, include_fillet
        See :func:`pair_compliance`.

    Returns
    -------
    MeshTable

    Examples
    --------
    >>> import numpy as np
    >>> from mbs_gearbox.gears.involute import pair_geometry
    >>> g = pair_geometry(28, 43, 2.5e-3, np.radians(20), np.radians(20), -0.0054, 0.2314, 22e-3, 20e-3)
    >>> t = build_mesh_table(g, [500.0, 2000.0], n_positions=32, n_slices=11)
    >>> 1e8 < t.mean_stiffness(2000.0) < 1e9
    True
    """
    g = geometry
    loads = np.asarray(loads, dtype=float)
    if loads.ndim != 1 or loads.size < 1 or np.any(loads < 0) or np.any(np.diff(loads) <= 0):
        raise ValueError("loads must be a 1-D strictly increasing array of forces >= 0 [N]")
    if n_positions < 4:
        raise ValueError(f"n_positions must be >= 4, got {n_positions}")
    mods = modifications or Modifications()
    pos = np.arange(n_positions) / n_positions
    ste, stiffness, slice_load, zeta = sliced_transmission_error(
        g, pos, loads, n_slices, mods, E, nu, bore_diameters, n_profile, include_fillet
    )
    provenance = {
        "method": "thin-slice LTCA, potential energy (Yang & Lin 1987 / Tian 2004) + fillet foundation "
        "(Sainsot et al. 2004) + linear Hertz (Yang & Sun 1985), uncoupled slices",
        "load_definition": "force along the transverse line of action F_bt = T1/r_b1 [N]",
        "ste_definition": "approach along the transverse line of action [m]",
        "n_slices": n_slices,
        "n_positions": n_positions,
        "n_profile": n_profile,
        "include_fillet": include_fillet,
        "E": list(E),
        "nu": list(nu),
        "bore_diameters": [None if d is None else float(d) for d in bore_diameters],
        "z1": g.z1,
        "z2": g.z2,
        "m_n": g.m_n,
        "alpha_n": g.alpha_n,
        "beta": g.beta,
        "x1": g.x1,
        "x2": g.x2,
        "b": g.b,
        "modifications": {k: getattr(mods, k) for k in mods.__dataclass_fields__},
    }
    return MeshTable(
        position=pos,
        load=loads,
        ste=ste,
        stiffness=stiffness,
        provenance=provenance,
        slice_load=slice_load,
        slice_position=zeta,
        slice_width=np.full(n_slices, g.b / n_slices),
    )
