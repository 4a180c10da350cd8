"""Linearised coupled modal analysis and steady-state harmonic response of a gearbox (issue 6).

The same model, parts, statics and force laws as the time domain, linearised at the static state
(:mod:`.linear_model`); modes of the shafts on a rigid frame, the mounted housing and the whole gearbox
(:mod:`.modes`); the response to transmission-error, eccentricity, imbalance and harmonic-force lines
over a speed sweep with bearing forces and ERP (:mod:`.harmonic`); FRFs of the housing alone on its
mounts from bearing-seat loads to housing nodes, the receiver of a transfer-path analysis (:mod:`.housing_frf`).
"""

from .harmonic import HarmonicResult, harmonic_sweep, parse_speeds
from .housing_frf import bearing_load_inputs, housing_bearings, housing_frf, housing_node_outputs
from .linear_model import LinearModel, linear_model
from .modes import ModalResult, Modes, campbell_diagram, complex_modes, gearbox_modes, modal_table

__all__ = [
    "HarmonicResult",
    "LinearModel",
    "ModalResult",
    "Modes",
    "bearing_load_inputs",
    "campbell_diagram",
    "complex_modes",
    "gearbox_modes",
    "harmonic_sweep",
    "housing_bearings",
    "housing_frf",
    "housing_node_outputs",
    "linear_model",
    "modal_table",
    "parse_speeds",
]
