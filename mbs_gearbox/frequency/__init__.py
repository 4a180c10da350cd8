"""Linearised coupled modal analysis and steady-state harmonic response of a gearbox (issue 6).

The same model, parts, statics and force laws as the time domain, linearised at the static state
(:mod:`.linear_model`); modes of the shafts on a rigid frame, the mounted housing and the whole gearbox
(:mod:`.modes`); the response to transmission-error, eccentricity, imbalance and harmonic-force lines
over a speed sweep with bearing forces and ERP (:mod:`.harmonic`).
"""

from .harmonic import HarmonicResult, harmonic_sweep, parse_speeds
from .linear_model import LinearModel, linear_model
from .modes import ModalResult, Modes, campbell_diagram, complex_modes, gearbox_modes, modal_table

__all__ = [
    "HarmonicResult",
    "LinearModel",
    "ModalResult",
    "Modes",
    "campbell_diagram",
    "complex_modes",
    "gearbox_modes",
    "harmonic_sweep",
    "linear_model",
    "modal_table",
    "parse_speeds",
]
