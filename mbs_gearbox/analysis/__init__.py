"""NVH analysis of recorded signals, as functions of numpy arrays (no Exudyn, no MCAP).

- ``spectra``: amplitude spectra (peak/RMS), Welch PSD, shaft-harmonic amplitudes.
- ``orders``: angle-domain order tracking, order spectra, order cuts, waterfalls, Campbell.
- ``surface``: face normal velocities from modal velocities, ERP, spatial-average
  mean-square velocity and its level, transmitted mount force and its level.
- ``bands``: A-weighting, octave / one-third-octave bands, band levels and tables.
- ``transfer_paths``: operational transfer-path analysis: path loads from indicator responses (truncated
  pseudo-inverse), path contributions.
"""

from .bands import Bands, BandTable, a_weighting, band_power, band_table, fractional_octave_bands, level
from .orders import (
    AngleSignal,
    CampbellData,
    OrderCuts,
    Waterfall,
    angle_from_tacho,
    campbell,
    order_cuts,
    order_spectrum,
    resample_to_angle,
    waterfall,
)
from .spectra import Spectrum, amplitude_spectrum, enbw, get_window, harmonic_amplitudes, interpolate_peak, psd
from .surface import (
    C_AIR,
    F_REF,
    P_REF,
    RHO_AIR,
    erp,
    erp_density,
    face_geometry,
    face_normal_modes,
    face_normal_velocity,
    power_level,
    spatial_mean_square_velocity,
    transmitted_force,
    transmitted_force_level,
    velocity_level,
)
from .transfer_paths import LoadIdentification, PathContributions, identify_loads, path_contributions, truncated_pinv

__all__ = [
    "Spectrum",
    "amplitude_spectrum",
    "psd",
    "enbw",
    "get_window",
    "harmonic_amplitudes",
    "interpolate_peak",
    "AngleSignal",
    "resample_to_angle",
    "angle_from_tacho",
    "order_spectrum",
    "Waterfall",
    "waterfall",
    "OrderCuts",
    "order_cuts",
    "CampbellData",
    "campbell",
    "face_geometry",
    "face_normal_modes",
    "face_normal_velocity",
    "erp",
    "erp_density",
    "power_level",
    "spatial_mean_square_velocity",
    "velocity_level",
    "transmitted_force",
    "transmitted_force_level",
    "RHO_AIR",
    "C_AIR",
    "P_REF",
    "F_REF",
    "a_weighting",
    "Bands",
    "fractional_octave_bands",
    "band_power",
    "level",
    "BandTable",
    "band_table",
    "LoadIdentification",
    "PathContributions",
    "identify_loads",
    "path_contributions",
    "truncated_pinv",
]
