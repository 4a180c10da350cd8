"""The gearbox in the Exudyn engine: bodies, force elements, housing, drive, sensors.

What it offers: :func:`build_gearbox` turns a :class:`~mbs_gearbox.parts.PreparedGearbox` into an assembled
Exudyn system (:class:`Gearbox`) in small steps (:mod:`.assembly`); the force elements wrap the laws of
``gears/`` and ``bearings/`` (:mod:`.force_bank` evaluates the meshes, map bearings, modal damping and road
load in one compiled item); :mod:`.gearbox_sensors` says what a run records.

It knows nothing of model files, recorded files or plots: it receives everything derived from the model
through the parts layer (:mod:`mbs_gearbox.parts`), and hands samples to a sink (the MCAP recorder of
``record/``, through ``simulate/``).
"""

from .assembly import build_gearbox
from .gearbox import Gearbox, GearboxBearing, GearMesh, ShaftBody

__all__ = ["Gearbox", "GearboxBearing", "GearMesh", "ShaftBody", "build_gearbox"]
