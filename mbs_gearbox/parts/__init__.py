"""The model turned into physics inputs, without any engine: the parts layer.

What it offers:

- :func:`derive` -> :class:`GearboxParts`: per gear pair its ISO 21771 geometry, ISO 6336 stiffness and
  STE / mesh-stiffness table, per shaft its speed ratio and rigid mass properties, the static torques;
- :func:`prepare` -> :class:`PreparedGearbox`: the parts plus the simulation frame and the static
  equilibrium at a load, the one record both the time domain and the frequency domain receive;
- :func:`solve_statics`: the static equilibrium of the shafts on their bearings;
- the bearing frames, geometries and laws (:mod:`.bearings`), the gear train's kinematics and torque flow
  (:mod:`.drivetrain`), mass properties (:mod:`.mass`), line-of-action vectors (:mod:`.gearing`), the
  simulation frame (:mod:`.frame`), the flexible housing and shafts as reduced bodies (:mod:`.housing`,
  :mod:`.shaft`).

It knows nothing of Exudyn, of recorded files or of plots; it uses ``model/`` and the physics packages
``gears/``, ``bearings/`` and ``flex/``.

>>> from mbs_gearbox.model import load
>>> parts = derive(load("models/quickstart.toml"))
>>> round(float(parts.pairs[0].geometry.a_w) * 1e3, 2)
95.0
"""

from .bearings import BearingLaws, BearingState, bearing_frame, bearing_geometry, time_domain_map
from .drivetrain import CLUTCH_DAMPING_RATIO, mesh_forces, output_torque, shaft_speed_ratios
from .frame import Frame, model_frame
from .gearbox_parts import GearboxParts, derive
from .gearing import (
    MESH_SLICES,
    PairPart,
    constant_stiffness_table,
    mesh_tilt_vectors,
    mesh_vectors,
    static_ste,
    worm_pair_geometry,
)
from .mass import MassProperties, gear_disc, shaft_mass_properties
from .prepared import PreparedGearbox, prepare
from .statics import StaticSolution, solve_statics

__all__ = [
    "CLUTCH_DAMPING_RATIO",
    "BearingLaws",
    "BearingState",
    "Frame",
    "GearboxParts",
    "MassProperties",
    "PairPart",
    "PreparedGearbox",
    "StaticSolution",
    "bearing_frame",
    "bearing_geometry",
    "constant_stiffness_table",
    "derive",
    "gear_disc",
    "mesh_forces",
    "mesh_vectors",
    "mesh_tilt_vectors",
    "MESH_SLICES",
    "model_frame",
    "output_torque",
    "prepare",
    "shaft_mass_properties",
    "shaft_speed_ratios",
    "solve_statics",
    "static_ste",
    "time_domain_map",
    "worm_pair_geometry",
]
