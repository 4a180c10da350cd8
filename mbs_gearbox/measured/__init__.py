"""Measured data: import (CSV, UFF 58/58b, MCAP), units to SI, channel map to model items,
sensor crosstalk compensation, calibration, resampling, tacho and data checks.

File formats: ``docs/measured-data.md``. A recording of this package read as a measurement
(:func:`read_mcap_run`) goes through :class:`mbs_gearbox.record.Run`. It knows nothing of the engine or
the model physics: channels, units, maps and matrices only.
"""

from .channels import Channel, ChannelMap, MapEntry, MeasuredRun, TachoSpec, load_channel_map, parse_channel_map
from .conditioning import (
    EXAMPLE_RING_MATRIX,
    CompensationGroup,
    ConditionedRun,
    DataIssue,
    apply_compensation,
    check_pulses,
    condition,
    detect_pulses,
    fill_nans,
    find_clipping,
    find_nans,
    load_compensation,
)
from .importers import load_measured, read_csv, read_mcap_run, read_uff, write_csv, write_uff
from .units import UNITS, UnitError, canonical_unit, unit_info

__all__ = [
    "Channel",
    "MeasuredRun",
    "MapEntry",
    "TachoSpec",
    "ChannelMap",
    "load_channel_map",
    "parse_channel_map",
    "CompensationGroup",
    "ConditionedRun",
    "DataIssue",
    "EXAMPLE_RING_MATRIX",
    "load_compensation",
    "apply_compensation",
    "condition",
    "detect_pulses",
    "check_pulses",
    "find_nans",
    "fill_nans",
    "find_clipping",
    "read_csv",
    "write_csv",
    "read_uff",
    "write_uff",
    "read_mcap_run",
    "load_measured",
    "UNITS",
    "UnitError",
    "canonical_unit",
    "unit_info",
]
