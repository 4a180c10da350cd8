"""Simulation-vs-measurement comparison: alignment by operating point or by speed (run-ups),
order tracking of both runs the same way, metrics (dB differences per order and band,
resonance-peak shifts, order-cut correlation) and the report (JSON, Markdown, PNG).

Entry point: :func:`compare_runs` (``mbs-gearbox compare``).
"""

from .metrics import db, frac, interpolated_peaks, pair_peaks, pearson
from .runs import ComparisonResult, OrderComparison, PeakShift, SignalComparison, compare_runs
from .simulation import SimulationRun, read_simulation

__all__ = [
    "compare_runs",
    "ComparisonResult",
    "SignalComparison",
    "OrderComparison",
    "PeakShift",
    "SimulationRun",
    "read_simulation",
    "db",
    "frac",
    "pearson",
    "interpolated_peaks",
    "pair_peaks",
]
