"""One finished record of a gearbox at a load torque: parts, simulation frame and static equilibrium.

The time-domain assembly (:func:`mbs_gearbox.mbs.build_gearbox`) and the linearised model
(:func:`mbs_gearbox.frequency.linear_model`) both receive a :class:`PreparedGearbox`, so they derive
nothing of their own and agree on the tables, the frame and the static state.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import GearboxModel, ModelError
from .drivetrain import mesh_forces, output_torque
from .frame import Frame, model_frame
from .gearbox_parts import GearboxParts, derive
from .statics import StaticSolution, solve_statics


@dataclass(frozen=True)
class PreparedGearbox:
    """A model's parts, frame and static state at one load.

    Attributes
    ----------
    model : GearboxModel
    parts : GearboxParts
        Tables covering ``torque``.
    frame : Frame
        Simulation frame (shafts along z).
    torque : float
        Load torque T0 at the output [N m] (the road-load terms come on top at speed).
    output_torque : float
        Total output torque the static state is solved for [N m].
    statics : StaticSolution or None
        Static equilibrium at ``output_torque``; None when none was found (see ``notes``).
    static_mesh_forces : dict of str -> float
        Static mesh forces along the transverse lines of action at ``torque`` [N].
    notes : tuple of str
        What could not be derived, in words.
    speed_rpm : float or None
        Input speed [rpm] of the static state; None: the drive's.
    """

    model: GearboxModel
    parts: GearboxParts
    frame: Frame
    torque: float
    output_torque: float
    statics: StaticSolution | None
    static_mesh_forces: dict[str, float]
    notes: tuple[str, ...] = ()
    speed_rpm: float | None = None

    @property
    def speed(self) -> float:
        """The input speed [rpm] the static state (and speed-dependent bearing data) is taken at."""
        return self.model.drive.speed_rpm if self.speed_rpm is None else self.speed_rpm


def prepare(
    model: GearboxModel,
    torque: float | None = None,
    speed_rpm: float | None = None,
    parts: GearboxParts | None = None,
    strict: bool = True,
) -> PreparedGearbox:
    """Derive the parts, the frame and the static equilibrium of ``model`` at a load.

    Parameters
    ----------
    model : GearboxModel
    torque : float, optional
        Load torque T0 [N m]; default the model's ``load.torque``.
    speed_rpm : float, optional
        Input speed [rpm] at which the road-load terms are added to T0 for the static state; None solves
        the statics at T0 itself.
    parts : GearboxParts, optional
        Reuse a :func:`derive` result (its tables must cover ``torque``).
    strict : bool
        Raise when no static equilibrium is found; False records it in ``notes`` instead (the time domain
        then starts from default map ranges).

    Raises
    ------
    ValueError
        Crossed shafts without a worm pair; no static equilibrium (``strict``).

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> p = prepare(load("models/quickstart.toml"))
    >>> sorted(p.statics.bearings)
    ['in_front', 'in_rear', 'out_front', 'out_rear']
    """
    torque = model.load.torque if torque is None else float(torque)
    parts = parts or derive(model, torque=torque)
    frame = model_frame(model)
    total = torque if speed_rpm is None else output_torque(model, speed_rpm, parts.ratios, torque)
    notes: list[str] = []
    try:
        statics = solve_statics(parts, total, speed_rpm=speed_rpm)
    except ModelError:
        raise  # a file the model names is unreadable: no default ranges can stand in for it
    except ValueError as exc:
        if strict:
            raise
        statics = None
        notes.append(f"no static equilibrium for the bearing map ranges ({exc}); default ranges used")
    forces, _ = mesh_forces(model, {p.name: p.geometry for p in parts.pairs}, torque)
    return PreparedGearbox(model, parts, frame, torque, total, statics, forces, tuple(notes), speed_rpm)
