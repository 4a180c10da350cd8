"""Simulation-vs-measurement comparison: alignment by operating point or by speed (run-ups),
order tracking of both runs the same way, metrics (dB differences per order and band,
resonance-peak shifts, order-cut correlation) and the report (JSON, Markdown, PNG).

What it offers: :func:`compare_runs` (a recorded run against a measured one, returning a
:class:`ComparisonResult`) and :func:`write_report` (that result as ``comparison.json``,
``comparison.md`` and figures), the two steps of ``mbs-gearbox compare``; the metrics on their own.

It knows nothing of the engine that made the simulated run: it reads the recording through
:class:`mbs_gearbox.record.Run` and the measurement through :mod:`mbs_gearbox.measured`.
"""

from .metrics import db, frac, interpolated_peaks, pair_peaks, pearson
from .report import markdown, write_report
from .runs import ComparisonResult, OrderComparison, PeakShift, SignalComparison, compare_runs
from .simulation import SimulatedSignals, simulated_signals

__all__ = [
    "compare_runs",
    "write_report",
    "markdown",
    "ComparisonResult",
    "SignalComparison",
    "OrderComparison",
    "PeakShift",
    "SimulatedSignals",
    "simulated_signals",
    "db",
    "frac",
    "pearson",
    "interpolated_peaks",
    "pair_peaks",
]
