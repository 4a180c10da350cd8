"""mbs_gearbox: gearbox NVH simulation on the Exudyn multibody engine.

The Python API, the same steps as the command line:

- :func:`load` a model file (``models/*.toml``, ``docs/model-format.md``);
- :func:`run` an operating point or :func:`runup` a speed ramp in time, recorded to MCAP;
- :func:`modes`: the coupled modes of the linearised gearbox (types, whirl, energy shares, crossings);
- :func:`harmonic`: the steady-state response to the excitation lines over a speed sweep;
- :func:`read` a recording (:class:`mbs_gearbox.record.Run`: metadata, modes, signals by topic);
- :func:`report`: figures, ``summary.json``/``.md`` and, with ``html=True``, one interactive page.

Example (the quick start on a rigid housing, 0.02 s recorded):

>>> import tempfile
>>> from pathlib import Path
>>> import mbs_gearbox as mg
>>> out = Path(tempfile.mkdtemp())
>>> model = mg.load("models/quickstart.toml")
>>> result = mg.run(model, duration=0.02, rigid_housing=True, output=out / "op.mcap")
>>> run = mg.read(result.output)
>>> run.kind, run.items(mg.topics.BEARING_FORCE)
('operating_point', ['in_front', 'in_rear', 'out_front', 'out_rear'])
>>> run.modes.types[0][:2]  # the coupled modes recorded at the operating speed
('axial', 'axial')
>>> rep = mg.report(result.output, out / "report", html=True)
>>> sorted(p.name for p in rep.files if p.suffix != ".png")
['report.html', 'summary.json', 'summary.md']
>>> m = mg.modes(model, count=4)
>>> [t for t in m.coupled.types]
['axial', 'axial', 'lateral', 'lateral']
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from .record import topics
from .version import __version__

if TYPE_CHECKING:
    from .frequency import HarmonicResult, ModalResult
    from .model import GearboxModel
    from .record import Run
    from .report import ReportResult
    from .simulate.operating_point import RunResult

__all__ = ["load", "run", "runup", "modes", "harmonic", "read", "report", "topics", "__version__"]


def _model(model) -> GearboxModel:
    from .model import GearboxModel
    from .model import load as _load

    return model if isinstance(model, GearboxModel) else _load(model)


def load(path: str | os.PathLike) -> GearboxModel:
    """The gearbox model of a TOML file, validated (a :class:`~mbs_gearbox.model.ModelError` names the file,
    the key and the allowed range)."""
    return _model(path)


def run(
    model,
    speed_rpm: float | None = None,
    torque: float | None = None,
    duration: float | None = None,
    output: str | os.PathLike = "run.mcap",
    *,
    rigid_housing: bool = False,
    progress: bool = False,
    **options,
) -> RunResult:
    """Simulate an operating point from its steady state and record it (``mbs-gearbox run``).

    Parameters
    ----------
    model : GearboxModel or path
    speed_rpm, torque, duration : float, optional
        Input speed [rpm], output torque [N m], recorded time [s]; default the model's operating point.
    output : path
        MCAP file to write.
    rigid_housing, progress : bool
    **options
        Further keywords of :func:`mbs_gearbox.simulate.operating_point.run_operating_point` (``time_step``,
        ``op_name``, ``settle_time``, ``settle_tolerance``).
    """
    from pathlib import Path

    from .simulate.operating_point import run_operating_point

    return run_operating_point(
        _model(model),
        speed_rpm=speed_rpm,
        torque=torque,
        duration=duration,
        output=Path(output),
        rigid_housing=rigid_housing,
        progress=progress,
        **options,
    )


def runup(
    model,
    from_rpm: float | None = None,
    to_rpm: float | None = None,
    time: float | None = None,
    torque: float | None = None,
    output: str | os.PathLike = "runup.mcap",
    *,
    rigid_housing: bool = False,
    progress: bool = False,
    segments: int = 1,
    workers: int | None = None,
    scheduler: str | None = None,
    **options,
) -> RunResult:
    """Simulate a linear speed ramp ``from_rpm`` -> ``to_rpm`` over ``time`` [s] and record it
    (``mbs-gearbox runup``); defaults from the model's run-up. ``**options`` as in :func:`run`
    (``runup_name`` instead of ``op_name``).

    ``segments`` > 1 runs the ramp in that many time-parallel segments on a Dask cluster (``mbs-gearbox runup
    --segments``: a local one of ``workers`` processes, or the one at ``scheduler``) and joins them into
    ``output`` (:func:`mbs_gearbox.studies.segmented_runup.run_segmented_runup`, whose options ``overlap``,
    ``keep_segments`` and ``resume`` (True: run only the segments whose files are not complete) it also takes);
    the joined run's result is returned, its notes hold the overlap rule and every join's check."""
    from pathlib import Path

    if segments != 1:
        from dataclasses import fields

        from .simulate.operating_point import RunupArgs
        from .studies.segmented_runup import run_segmented_runup

        shape = {k: options.pop(k) for k in [f.name for f in fields(RunupArgs)] if k in options}
        return run_segmented_runup(
            _model(model),
            Path(output),
            segments,
            RunupArgs(
                from_rpm=from_rpm, to_rpm=to_rpm, ramp_time=time, torque=torque, rigid_housing=rigid_housing, **shape
            ),
            scheduler=scheduler,
            n_workers=workers,
            progress=progress,
            **options,
        ).run
    if workers is not None or scheduler is not None:
        raise ValueError("workers and scheduler run the segments of a segmented run-up: give segments > 1")
    from .simulate.operating_point import run_runup

    return run_runup(
        _model(model),
        from_rpm=from_rpm,
        to_rpm=to_rpm,
        ramp_time=time,
        torque=torque,
        output=Path(output),
        rigid_housing=rigid_housing,
        progress=progress,
        **options,
    )


def modes(model, speed_rpm: float | None = None, count: int | None = 10, fmax: float | None = None) -> ModalResult:
    """The natural frequencies of the shafts on a rigid frame, the mounted housing and the coupled gearbox,
    with the coupled modes' types, whirl, energy shares and crossings (``mbs-gearbox modes``); ``count``
    modes (None: all) up to ``fmax`` [Hz]."""
    from .frequency import modal_table

    return modal_table(_model(model), speed_rpm=speed_rpm, n=count, fmax=fmax)


def harmonic(
    model,
    speeds_rpm,
    torque: float | None = None,
    output: str | os.PathLike | None = None,
    *,
    harmonics: int = 3,
    rigid_housing: bool = False,
) -> HarmonicResult:
    """The steady-state response to the transmission-error harmonics, eccentricities, imbalances and harmonic
    forces at the input speeds ``speeds_rpm`` (``mbs-gearbox harmonic``), written to ``output`` (MCAP) if given."""
    from .frequency import harmonic_sweep

    return harmonic_sweep(
        _model(model), speeds_rpm, torque=torque, output=output, harmonics=harmonics, rigid_housing=rigid_housing
    )


def read(path: str | os.PathLike, start: float | None = None) -> Run:
    """A recorded run (:class:`mbs_gearbox.record.Run`), analysed from ``start`` [s]."""
    from .record import Run

    return Run(path, start=start)


def report(path: str | os.PathLike, output_dir: str | os.PathLike | None = None, **options) -> ReportResult:
    """The NVH report of a recording (``mbs-gearbox report``): PNG figures, ``summary.json``/``.md`` and, with
    ``html=True``, ``report.html``, with ``foxglove=True`` the 3-D scene ``scene.mcap``; into ``output_dir``
    (default ``<stem>_report`` beside the recording). Keywords: ``compare_with``, ``html``, ``foxglove``,
    ``db``, ``start`` (:func:`mbs_gearbox.report.report`).

    Importing the package ``mbs_gearbox.report`` binds it to this name; the package is callable the same way.
    """
    from .report import report as _report

    return _report(path, output_dir, **options)
