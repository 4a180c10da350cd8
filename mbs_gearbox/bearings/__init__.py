"""Rolling-bearing physics: Hertz contact, quasi-static model, stiffness maps, force law.

Pure numpy/scipy; nothing here imports Exudyn.
"""

from .force_law import BearingForceLaw, beta_from_damping_ratio, static_stiffness
from .frequencies import pass_frequencies
from .geometry import ARRANGEMENTS, KINDS, BearingGeometry, axial_play, b71907_e_pair, bearing_209, seed004_bearing
from .hertz import (
    ball_constant,
    ball_race_constant,
    ball_race_curvatures,
    elliptic_contact,
    ellipticity,
    line_contact_constant,
    reduced_modulus,
    roller_constant,
)
from .map_io import load_csv, load_npz, save_csv, save_npz
from .rolling import RollingBearing
from .stiffness_map import StiffnessMap

__all__ = [
    "ARRANGEMENTS",
    "KINDS",
    "BearingGeometry",
    "BearingForceLaw",
    "RollingBearing",
    "StiffnessMap",
    "axial_play",
    "b71907_e_pair",
    "ball_constant",
    "ball_race_constant",
    "ball_race_curvatures",
    "bearing_209",
    "beta_from_damping_ratio",
    "elliptic_contact",
    "ellipticity",
    "line_contact_constant",
    "load_csv",
    "load_npz",
    "pass_frequencies",
    "reduced_modulus",
    "roller_constant",
    "save_csv",
    "save_npz",
    "seed004_bearing",
    "static_stiffness",
]
