"""Rolling-bearing geometry (frozen dataclass) and presets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .hertz import STEEL_E, STEEL_NU

KINDS = ("deep_groove_ball", "angular_contact_ball", "cylindrical_roller", "tapered_roller")
ARRANGEMENTS = ("single", "O", "X")


@dataclass(frozen=True)
class BearingGeometry:
    """Geometry of a rolling bearing, SI units.

    Parameters
    ----------
    kind : str
        One of ``KINDS``.
    Z : int
        Rolling elements per row.
    D : float
        Ball or mean roller diameter [m].
    d_m : float
        Pitch diameter [m].
    alpha0 : float
        Nominal contact angle [rad] (cup angle for tapered rollers).
    f_i, f_o : float
        Inner/outer groove curvature factors r/D (> 0.5, balls only).
    clearance : float
        Diametral clearance P_d [m]; negative values mean interference.
    preload : float
        Axial preload [N] of an O or X pair (converted to an axial pre-displacement).
    arrangement : str
        ``"single"``, ``"O"`` (back-to-back) or ``"X"`` (face-to-face).
    roller_length : float
        Effective roller contact length [m] (rollers only).
    row_spacing : float
        Axial distance between the two row centres of a pair [m].
    E, nu : float
        Young's modulus [Pa] and Poisson ratio of rings and elements.
    n_slices : int
        Slices per roller for tilt (rollers only).
    """

    kind: str
    Z: int
    D: float
    d_m: float
    alpha0: float = 0.0
    f_i: float = 0.52
    f_o: float = 0.52
    clearance: float = 0.0
    preload: float = 0.0
    arrangement: str = "single"
    roller_length: float = 0.0
    row_spacing: float = 0.0
    E: float = STEEL_E
    nu: float = STEEL_NU
    n_slices: int = 10

    def __post_init__(self) -> None:
        # plain Python numbers keep repr/hash stable (the repr goes into map provenance)
        for name in (
            "D",
            "d_m",
            "alpha0",
            "f_i",
            "f_o",
            "clearance",
            "preload",
            "roller_length",
            "row_spacing",
            "E",
            "nu",
        ):
            try:
                object.__setattr__(self, name, float(getattr(self, name)))
            except (TypeError, ValueError):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a number") from None
        if self.kind not in KINDS:
            raise ValueError(f"kind={self.kind!r} must be one of {KINDS}")
        if self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"arrangement={self.arrangement!r} must be one of {ARRANGEMENTS}")
        if int(self.Z) != self.Z or not 3 <= self.Z <= 200:
            raise ValueError(f"Z={self.Z} must be an integer in [3, 200]")
        object.__setattr__(self, "Z", int(self.Z))
        if int(self.n_slices) != self.n_slices:
            raise ValueError(f"n_slices={self.n_slices} must be an integer")
        object.__setattr__(self, "n_slices", int(self.n_slices))
        if not 0 < self.D < self.d_m:
            raise ValueError(f"D={self.D} m must lie in (0, d_m={self.d_m} m)")
        if not 0 <= self.alpha0 < np.pi / 2:
            raise ValueError(f"alpha0={self.alpha0} rad must lie in [0, pi/2)")
        if self.is_ball:
            for name in ("f_i", "f_o"):
                if not 0.5 < getattr(self, name) < 1.0:
                    raise ValueError(f"{name}={getattr(self, name)} must lie in (0.5, 1.0)")
        else:
            if self.roller_length <= 0:
                raise ValueError(f"roller_length={self.roller_length} m must be > 0 for rollers")
            if self.n_slices < 1:
                raise ValueError(f"n_slices={self.n_slices} must be >= 1")
        if self.kind == "angular_contact_ball" and self.alpha0 <= 0:
            raise ValueError("alpha0 must be > 0 rad for an angular-contact ball bearing")
        if self.kind == "tapered_roller" and self.alpha0 <= 0:
            raise ValueError("alpha0 must be > 0 rad for a tapered roller bearing")
        if self.kind == "cylindrical_roller" and self.alpha0 != 0:
            raise ValueError("alpha0 must be 0 for a cylindrical roller bearing")
        if abs(self.clearance) >= 0.1 * self.D:
            raise ValueError(f"|clearance|={self.clearance} m must be < 0.1 D")
        if self.preload < 0:
            raise ValueError(f"preload={self.preload} N must be >= 0")
        if self.arrangement == "single" and self.preload > 0:
            raise ValueError("preload > 0 N needs arrangement 'O' or 'X'")
        if self.arrangement != "single":
            if self.kind not in ("angular_contact_ball", "tapered_roller"):
                raise ValueError("arrangement 'O'/'X' needs an angular-contact or tapered bearing")
            if self.row_spacing <= 0:
                raise ValueError(f"row_spacing={self.row_spacing} m must be > 0 for a pair")
        if self.E <= 0:
            raise ValueError(f"E={self.E} Pa must be > 0")
        if not 0 <= self.nu < 0.5:
            raise ValueError(f"nu={self.nu} must lie in [0, 0.5)")

    @property
    def is_ball(self) -> bool:
        return self.kind in ("deep_groove_ball", "angular_contact_ball")

    @property
    def n_rows(self) -> int:
        return 1 if self.arrangement == "single" else 2


def axial_play(g: BearingGeometry) -> float:
    """Total axial play [m] of a ball bearing from its diametral clearance (0 for other kinds).

    The races can shift axially until the clearance is taken up at the free contact angle
    ``cos a0 = 1 - P_d / (2 (f_i + f_o - 1) D)``: play ``= 2 (f_i + f_o - 1) D sin a0``
    (Harris & Kotzalas, Rolling Bearing Analysis, 5th ed., 2007, sec. 2.3).
    """
    if not g.is_ball or g.clearance <= 0:
        return 0.0
    B = g.f_i + g.f_o - 1.0
    c = 1.0 - g.clearance / (2 * B * g.D)
    return float(2 * B * g.D * np.sqrt(max(1.0 - c * c, 0.0)))


def b71907_e_pair(preload: float = 180.0, arrangement: str = "O") -> BearingGeometry:
    """Spindle bearing pair B71907-E-T-P4S (FAG), 35 x 55 x 10 mm per row, 25 deg.

    Bore, outside diameter, width and the 25 deg contact angle (suffix -E) are catalogue
    values.  Ball count and diameter are not published in the catalogue tables available
    here; the values used are ASSUMED from typical 719-series proportions: d_m = (35+55)/2 =
    45 mm, ball 6.35 mm (1/4 in), Z = 18, f_i = 0.52, f_o = 0.53.  The preload default
    (180 N) is an assumed 'medium' (UM) preload.  Row spacing = bearing width 10 mm.
    """
    return BearingGeometry(
        kind="angular_contact_ball",
        Z=18,
        D=6.35e-3,
        d_m=45e-3,
        alpha0=np.deg2rad(25.0),
        f_i=0.52,
        f_o=0.53,
        preload=preload,
        arrangement=arrangement,
        row_spacing=10e-3,
    )


def bearing_209() -> BearingGeometry:
    """Deep-groove ball bearing 209 as used throughout Harris & Kotzalas (2007).

    D = 12.7 mm, d_m = 65 mm, Z = 9, f_i = f_o = 0.52, zero clearance (their examples also
    use P_d = 0.015 mm; pass ``dataclasses.replace(..., clearance=15e-6)``).
    """
    return BearingGeometry(kind="deep_groove_ball", Z=9, D=12.7e-3, d_m=65e-3, f_i=0.52, f_o=0.52)


def seed004_bearing(index: int) -> BearingGeometry:
    """Angular-contact ball bearings of seed paper 004, Table 3 (35 deg, ~12 balls).

    ``index`` is the table row 0..4: (d_m, D) = (110, 20), (125, 22.5), (117.5, 21.25),
    (140, 25), (147.5, 26.25) mm.  f_i = f_o = 0.52 assumed (not given in the paper).
    """
    table = [(110.0, 20.0), (125.0, 22.5), (117.5, 21.25), (140.0, 25.0), (147.5, 26.25)]
    if not 0 <= index < len(table):
        raise ValueError(f"index={index} must lie in [0, {len(table) - 1}]")
    dm, d = table[index]
    return BearingGeometry(kind="angular_contact_ball", Z=12, D=d * 1e-3, d_m=dm * 1e-3, alpha0=np.deg2rad(35.0))
