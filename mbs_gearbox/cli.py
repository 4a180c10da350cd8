"""Command line of mbs_gearbox: parses arguments and calls the packages, nothing more.

Every command turns a bad model file or bad argument into a message whose first line names the file, the
key and the allowed range (exit code 2), never a bare traceback. A simulation that fails ends with one line
naming the time, the step and the most-loaded element (exit code 1); SIGINT and SIGTERM stop a command
cleanly (a run closes its recording first) with exit code 130 or 143. Files a model names must lie in the
model file's folder tree or under ``--allow-path DIR``; outputs are never written through a symbolic link.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from .model import ModelError

if TYPE_CHECKING:  # the command modules are imported when a command runs
    from .simulate.operating_point import RunupArgs

#: set to 1 to see the traceback of an internal error
TRACEBACK_ENV = "MBS_GEARBOX_TRACEBACK"


class UsageError(ValueError):
    """A bad argument found after parsing (an output path, a missing option); exit code 2."""


# --- argument types: finite numbers in the ranges the model file allows for the same quantity ------------


def _number(key_path: str, *, positive: bool = False, integer: bool = False) -> Callable[[str], float]:
    """Type of an option that sets the quantity of model key ``key_path`` (e.g. ``operating_points.speed_rpm``):
    a finite number in that key's range; ``positive`` also refuses 0 (where the file uses 0 for "automatic")."""
    from .model.schema import ROOT

    table, name = ROOT, key_path.split(".")
    for part in name[:-1]:
        table = table.field(part).table
    f = table.field(name[-1])
    low = f.minimum
    exclusive = f.exclusive_minimum or positive
    if positive and (low is None or low < 0):
        low = 0.0
    unit = "" if f.unit == "-" else f" {f.unit}"
    lo = "" if low is None else f"{'>' if exclusive else '>='} {low:g}"
    hi = "" if f.maximum is None else f"<= {f.maximum:g}"
    allowed = " and ".join(p for p in (lo, hi) if p)
    what = "an integer" if integer else "a number"

    def parse(text: str) -> float:
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what} {allowed}{unit}, got {text!r}") from None
        bad = not math.isfinite(v) or (low is not None and (v <= low if exclusive else v < low))
        if bad or (f.maximum is not None and v > f.maximum):
            raise argparse.ArgumentTypeError(f"must be a finite number {allowed}{unit}, got {text!r}")
        return v

    return parse


def _bounded(low: float, high: float, unit: str, *, integer: bool = False) -> Callable[[str], float]:
    """Type of an option that is no model key: a finite number (or integer) in [low, high]."""

    def parse(text: str) -> float:
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be {'an integer' if integer else 'a number'} in {low:g}..{high:g} {unit}, got {text!r}"
            ) from None
        if not (math.isfinite(v) and low <= v <= high):
            raise argparse.ArgumentTypeError(f"must be a finite number in {low:g}..{high:g} {unit}, got {text!r}")
        return v

    return parse


# --- outputs ----------------------------------------------------------------------------------------------


def _output_file(path: str, option: str = "--output") -> Path:
    """A file to write: not a directory, not a symbolic link, in a folder that is one (or can be made)."""
    p = Path(path)
    if p.is_symlink():
        raise UsageError(f"{option} {path}: is a symbolic link; refusing to write through it (give the target itself)")
    if p.is_dir():
        raise UsageError(f"{option} {path}: is a directory; give a file name, e.g. {p / 'run.mcap'}")
    for parent in p.parents:
        if parent.exists() or parent.is_symlink():
            if not parent.is_dir():
                raise UsageError(f"{option} {path}: {parent} is not a folder")
            break
    return p


def _output_dir(path: str, option: str = "--output") -> Path:
    """A folder to write into: a folder or a new path, no symbolic link itself and none inside it (the files
    written there could follow one)."""
    p = Path(path)
    if p.is_symlink():
        raise UsageError(f"{option} {path}: is a symbolic link; refusing to write through it (give the target itself)")
    if p.exists() and not p.is_dir():
        raise UsageError(f"{option} {path}: is a file; give a folder (it is created if missing)")
    if p.is_dir():
        links = sorted(q.name for q in p.iterdir() if q.is_symlink())
        if links:
            raise UsageError(
                f"{option} {path}: the folder holds symbolic links ({', '.join(links[:5])}); refusing to write "
                "where a file could be a link: give a folder without links"
            )
    return p


def _allowed(args: argparse.Namespace) -> tuple[str, ...]:
    dirs = tuple(getattr(args, "allow_path", None) or ())
    for d in dirs:
        if not Path(d).is_dir():
            raise UsageError(f"--allow-path {d}: is not a folder")
    return dirs


def _load(args: argparse.Namespace):
    from .model import load

    return load(args.model, allowed_paths=_allowed(args))


# --- commands ---------------------------------------------------------------------------------------------


def _cmd_check(args: argparse.Namespace) -> int:
    from .model.paths import referenced_path

    model = _load(args)
    files = [(f"bearings[{i}].stiffness_map", b.stiffness_map) for i, b in enumerate(model.bearings) if b.stiffness_map]
    files += [(f"gear_pairs[{i}].table.file", p.table.file) for i, p in enumerate(model.gear_pairs) if p.table.file]
    if model.housing.kind == "fe":
        files += [
            (f"housing.fe.{k}", getattr(model.housing.fe, k)) for k in ("file", "mass_matrix", "stiffness_matrix")
        ]
    issues = []
    for key, name in files:
        try:
            referenced_path(model, key, name)
        except ModelError as exc:
            issues += exc.issues
    if issues:
        raise ModelError(model.path, issues)
    print(
        f"{args.model}: valid ({len(model.shafts)} shafts, {len(model.gears)} gears, {len(model.bearings)} "
        f"bearings, housing {model.housing.kind!r}, {len(files)} referenced files)"
    )
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from .parts import derive
    from .summary import info_table, info_text

    parts = derive(_load(args))
    table = info_table(parts)
    print(json.dumps(table, indent=2) if args.json else info_text(table))
    if args.plot:
        from .report.figures import save, ste_figure

        out = Path(args.plot)
        out.mkdir(parents=True, exist_ok=True)
        for p in parts.pairs:
            t = p.table
            curves = {f"{f:.0f} N": (np.asarray(t.position), t.ste_at_load(f), t.stiffness_at_load(f)) for f in t.load}
            title = f"Gear pair {p.name}: static transmission error and mesh stiffness at the table loads"
            print(save(ste_figure(curves, title), out / f"ste_{p.name}.png"))
    return 0


def _sim_output(args: argparse.Namespace) -> tuple[Path, Path | None]:
    resume = Path(args.resume) if args.resume else None
    if resume is not None and not resume.is_file():
        raise UsageError(f"--resume {args.resume}: no such file (the recording of the run to continue)")
    if args.output is None and resume is None:
        raise UsageError("--output FILE.mcap is required (or --resume FILE.mcap, which then is the output)")
    return _output_file(args.output if args.output is not None else args.resume), resume


def _simulate(output: Path, run: Callable[[], object]) -> int:
    from .record import recording_state
    from .simulate.integrator import SimulationFailure
    from .simulate.interruption import Interrupted

    try:
        result = run()
    except SimulationFailure as exc:
        kept = f"; {output} holds the run up to the failure" if output.is_file() else ""
        print(f"error: {exc}{kept}", file=sys.stderr)
        return 1
    except Interrupted as exc:
        if output.is_file() and recording_state(output).status.startswith("interrupted"):
            print(
                f"interrupted: {exc}; {output} is closed with everything recorded; continue with the same command "
                f"and --resume {output}",
                file=sys.stderr,
            )
        else:
            print(f"interrupted: {exc}; the run had not started recording", file=sys.stderr)
        return exc.exit_code
    print(result.describe())
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .simulate.operating_point import run_operating_point

    output, resume = _sim_output(args)
    model = _load(args)
    return _simulate(
        output,
        lambda: run_operating_point(
            model,
            speed_rpm=args.speed,
            torque=args.torque,
            duration=args.duration,
            output=output,
            rigid_housing=args.rigid_housing,
            time_step=args.step,
            progress=not args.quiet,
            op_name=args.op,
            settle_time=args.settle,
            settle_tolerance=args.settle_tol,
            resume=resume,
        ),
    )


def _cmd_runup(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from .simulate.operating_point import RunupArgs, run_runup

    start, end = getattr(args, "from"), args.to
    if start is not None and start == end:
        raise UsageError(f"--from and --to must differ (a run-up changes the speed), both are {end:g} rpm")
    runup = RunupArgs(
        from_rpm=start,
        to_rpm=end,
        ramp_time=args.time,
        torque=args.torque,
        runup_name=args.runup,
        settle_time=args.settle,
        settle_tolerance=args.settle_tol,
        rigid_housing=args.rigid_housing,
        time_step=args.step,
    )
    if args.segments is not None:
        return _segmented_runup(args, runup)
    given = [f"--{o}" for o in ("workers", "scheduler", "overlap") if getattr(args, o) is not None]
    if given or args.keep_segments:
        raise UsageError(f"{', '.join(given + ['--keep-segments'] * args.keep_segments)} need --segments N")
    output, resume = _sim_output(args)
    model = _load(args)
    return _simulate(
        output,
        lambda: run_runup(model, **asdict(runup), output=output, progress=not args.quiet, resume=resume),
    )


def _segmented_runup(args: argparse.Namespace, runup: RunupArgs) -> int:
    """``runup --segments N``: the segments on a Dask cluster, joined (``--resume FILE``: the joined output
    whose segment files are beside it)."""
    from .studies.segmented_runup import run_segmented_runup

    if args.output is None and args.resume is None:
        raise UsageError("--output FILE.mcap is required (or --resume FILE.mcap, which then is the output)")
    output = _output_file(args.output if args.output is not None else args.resume)
    if args.resume is not None and Path(args.resume).resolve() != output.resolve():
        raise UsageError(f"--resume {args.resume}: with --segments, resume the output ({output}) itself")
    model = _load(args)
    try:
        result = run_segmented_runup(
            model,
            output,
            args.segments,
            runup,
            scheduler=args.scheduler,
            n_workers=args.workers,
            resume=args.resume is not None,
            keep_segments=args.keep_segments,
            overlap=args.overlap,
            progress=not args.quiet,
        )
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(result.describe())
    return 0


def _cmd_recover(args: argparse.Namespace) -> int:
    from .record import recover

    output = _output_file(args.output) if args.output else None
    print(recover(args.mcap, output).describe())
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    output = _output_dir(args.output) if args.output else None
    model = _load(args)
    if args.part:
        from .part_modes import part_modes_report

        report = part_modes_report(model, args.part, output_dir=output, convergence=args.convergence)
    else:
        from .frequency import modal_table

        report = modal_table(model, speed_rpm=args.speed, n=args.count or None, fmax=args.fmax)
    print(json.dumps(report.as_dict(), indent=2) if args.json else report.describe())
    return 0


def _recording(path: str, option: str) -> None:
    """A readable recording, or a clear error before anything is written."""
    from .record import recording_state

    try:
        state = recording_state(path)
    except ValueError as exc:
        raise UsageError(f"{option}: {exc}") from None
    if state.end_time is None:
        how = "partial: the writing process ended before the first samples" if not state.complete else "empty"
        raise UsageError(f"{option}: {path}: the recording holds no samples ({how}); nothing to analyse")


def _cmd_report(args: argparse.Namespace) -> int:
    from .record import partial_note
    from .report import default_output, write_report

    out = _output_dir(args.output if args.output is not None else str(default_output(args.mcap)))
    _recording(args.mcap, "report")
    if args.compare:
        _recording(args.compare, "--compare")
    for path in [args.mcap] + ([args.compare] if args.compare else []):
        note = partial_note(path)
        if note:
            print(f"warning: {Path(path).name}: {note}", file=sys.stderr)
    result = write_report(
        args.mcap,
        out,
        compare_with=args.compare,
        erp_frequency=args.erp_frequency,
        start=args.start,
        db=not args.linear,
        html=args.html,
        foxglove=args.foxglove,
    )
    print(result.describe())
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import compare_runs, write_report

    out = _output_dir(args.output)
    _recording(args.sim, "compare")
    result = compare_runs(
        args.sim,
        args.measured,
        args.map,
        compensation_path=args.compensation,
        fill_nan=args.fill_nan,
        remove_offset=args.remove_offset,
    )
    files = write_report(result, out)
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    for f in files:
        print(f)
    return 0


def _cmd_harmonic(args: argparse.Namespace) -> int:
    from .frequency.harmonic import harmonic_sweep, line_label, parse_speeds

    out = _output_dir(args.output)
    model = _load(args)
    out.mkdir(parents=True, exist_ok=True)
    result = harmonic_sweep(
        model,
        parse_speeds(args.speeds),
        torque=args.torque,
        output=out / "harmonic.mcap",
        plot_dir=out,
        harmonics=args.harmonics,
        rigid_housing=args.rigid_housing,
    )
    result.write_csv(out / "harmonic.csv")
    if result.modes is not None and result.modes.frequency_hz:
        from .report.figures import campbell_figure, save

        orders = [(line_label(n), float(o)) for n, o in zip(result.lines, result.orders) if o > 0]
        rpm = (float(result.speeds_rpm[0]), float(result.speeds_rpm[-1]))
        fig = campbell_figure(rpm, orders, (), result.modes.fmax_hz, result.modes)
        result.outputs.append(str(save(fig, out / "campbell.png")))
    print(result.describe())
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .studies import load_study, run_study, spec_from_args, study_figures

    if args.output:
        _output_dir(args.output)
    if args.study:
        spec = load_study(args.study)
    else:
        if not (args.model and args.speeds and args.torques and args.output):
            raise UsageError("sweep needs MODEL, --speeds, --torques and --output (or --study FILE)")
        spec = spec_from_args(
            args.model,
            speeds=args.speeds,
            torques=args.torques,
            vary=args.vary or (),
            output=args.output,
            duration=args.duration,
            rigid_housing=args.rigid_housing,
            time_step=args.step,
            design=args.design,
        )
    result = run_study(spec, scheduler=args.scheduler, n_workers=args.workers, progress=not args.quiet)
    for f in study_figures(spec.output):
        print(f)
    print(result.describe())
    return 0 if not result.failed else 1


def _cmd_update(args: argparse.Namespace) -> int:
    from .measured.modes import read_modes
    from .studies.updating import update_housing, updated_model_text

    if args.part != "housing":
        raise ValueError(f"--part {args.part!r}: model updating is implemented for the housing only")
    _load(args)
    measured = read_modes(args.modes)
    result = update_housing(
        args.model,
        measured.frequency_hz,
        args.vary,
        shapes=measured.shapes,
        dofs=measured.dofs,
        weights=measured.weights,
        condition=args.condition,
        count=args.count,
        measured_source=measured.source,
        max_evaluations=args.max_evaluations,
    )
    print(json.dumps(result.as_dict(), indent=2) if args.json else result.describe())
    if args.output:
        out = _output_file(args.output)
        text = Path(args.model).read_text()
        values = {p.path: float(v) for p, v in zip(result.parameters, result.values)}
        out.write_text(updated_model_text(text, values))
        print(f"wrote {args.output}", file=sys.stderr if args.json else sys.stdout)
    return 0


# --- parser -----------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with the error on the first line of the message and the usage after it."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n{self.format_usage()}")


_MODEL_HELP = "gearbox model file (TOML, see docs/model-format.md)"


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """Shows a default where there is one to show (not None, not a plain flag) and the help does not say it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


def _parser() -> argparse.ArgumentParser:
    from .version import __version__

    fmt = _Help
    p = _Parser(prog="mbs-gearbox", description=__doc__.splitlines()[0], formatter_class=fmt)
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    speed = _number("operating_points.speed_rpm")
    torque = _number("operating_points.torque")
    step = _number("solver.time_step", positive=True)

    def model_options(s: argparse.ArgumentParser) -> None:
        s.add_argument("model", help=_MODEL_HELP)
        s.add_argument(
            "--allow-path",
            action="append",
            default=None,
            metavar="DIR",
            help="a folder besides the model file's where the files it names may lie (repeatable)",
        )

    s = sub.add_parser(
        "check", formatter_class=fmt, help="validate a model file and the files it names (no physics, no simulation)"
    )
    model_options(s)
    s.set_defaults(func=_cmd_check)

    s = sub.add_parser("info", formatter_class=fmt, help="derived gear and bearing data of a model")
    model_options(s)
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")
    s.add_argument("--plot", default=None, metavar="DIR", help="also plot each pair's STE and mesh stiffness into DIR")
    s.set_defaults(func=_cmd_info)

    def sim_options(s: argparse.ArgumentParser) -> None:
        s.add_argument("--output", "-o", default=None, help="MCAP file to write (default with --resume: that file)")
        s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
        s.add_argument("--step", type=step, default=None, help="fixed time step [s] (default: from the model)")
        s.add_argument("--quiet", action="store_true", help="no progress bar")
        s.add_argument(
            "--resume",
            default=None,
            metavar="FILE.mcap",
            help="continue the interrupted or killed run recorded in FILE (same model and options)",
        )
        s.add_argument(
            "--settle",
            type=_number("operating_points.settle_time"),
            default=None,
            help="longest unrecorded settling [s] (default: from the model)",
        )
        s.add_argument(
            "--settle-tol",
            type=_number("solver.settle_tolerance"),
            default=None,
            help="largest non-periodic residual of the steady state, a share of the fluctuation RMS "
            "(default: solver.settle_tolerance, 0.01)",
        )

    s = sub.add_parser("run", formatter_class=fmt, help="simulate an operating point (constant speed and torque)")
    model_options(s)
    s.add_argument("--speed", type=speed, default=None, help="input speed [rpm] (default: the model's drive)")
    s.add_argument("--torque", type=torque, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument(
        "--duration",
        type=_number("operating_points.duration"),
        default=None,
        help="recorded time [s] after settling",
    )
    s.add_argument("--op", default=None, help="the model's operating point to run, by name (default: its first)")
    sim_options(s)
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("runup", formatter_class=fmt, help="simulate a speed ramp at constant torque")
    model_options(s)
    s.add_argument("--runup", default=None, help="the model's run-up to run, by name (default: its first)")
    s.add_argument(
        "--from", type=_number("runups.from_rpm"), default=None, help="start speed [rpm] (default: the run-up's)"
    )
    s.add_argument("--to", type=_number("runups.to_rpm"), default=None, help="end speed [rpm] (default: the run-up's)")
    s.add_argument(
        "--time", type=_number("runups.time"), default=None, help="ramp duration [s] (default: the run-up's)"
    )
    s.add_argument(
        "--torque", type=_number("runups.torque"), default=None, help="output torque [N m] (default: the run-up's)"
    )
    sim_options(s)
    g = s.add_argument_group(
        "time-parallel run-up",
        "--segments N splits the ramp into N segments that run at the same time on a Dask cluster and are joined "
        "into one recording like a sequential run-up's. Each segment after the first starts steady at the speed "
        "of the ramp one overlap before its part, with the shafts at the run-up's angles, and ramps at once; the "
        "overlap is ln(10/settle_tolerance) / (zeta omega) of the slowest-decaying elastic mode. A segment is joined "
        "as soon as it and those before it are complete. Each join is checked (shaft "
        "angles, band levels) and reported in the run metadata. The segment files (out.seg00.mcap, ... for -o "
        "out.mcap) stay until the join succeeds; --resume out.mcap runs only the segments whose files are missing "
        "or not completed.",
    )
    g.add_argument(
        "--segments",
        type=_bounded(1, 4096, "", integer=True),
        default=None,
        metavar="N",
        help="number of segments (time-parallel)",
    )
    g.add_argument(
        "--workers",
        type=_bounded(1, 1024, "", integer=True),
        default=None,
        metavar="K",
        help="local Dask workers (default: one per segment, at most one per core)",
    )
    g.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="address of a running Dask scheduler (default: local cluster)",
    )
    g.add_argument(
        "--overlap",
        type=_bounded(0.0, 3600.0, "s"),
        default=None,
        metavar="S",
        help="overlap of the segments [s] (default: from the slowest-decaying mode)",
    )
    g.add_argument("--keep-segments", action="store_true", help="keep the segment files after the join")
    s.set_defaults(func=_cmd_runup)

    s = sub.add_parser(
        "recover", formatter_class=fmt, help="rewrite the readable part of a killed run's MCAP as a complete file"
    )
    s.add_argument("mcap", help="the partial MCAP file")
    s.add_argument("--output", "-o", default=None, help="file to write (default: replace the partial file)")
    s.set_defaults(func=_cmd_recover)

    s = sub.add_parser("report", formatter_class=fmt, help="figures and summary tables of a recorded run")
    s.add_argument("mcap", help="MCAP file written by run or runup")
    s.add_argument(
        "--output",
        "-o",
        default=None,
        help="folder for the PNG figures and summary.json/.md (default: <mcap stem>_report)",
    )
    s.add_argument("--compare", default=None, help="a second run to overlay (e.g. the rigid-housing run)")
    s.add_argument(
        "--erp-frequency",
        type=_bounded(0.0, 1e6, "Hz"),
        default=None,
        help="frequency [Hz] of an extra ERP surface picture",
    )
    s.add_argument(
        "--start", type=_bounded(0.0, 1e6, "s"), default=None, help="analyse from this time [s] (skip a transient)"
    )
    s.add_argument(
        "--html", action="store_true", help="also write report.html, one interactive page that opens offline"
    )
    s.add_argument(
        "--linear", action="store_true", help="linear amplitudes instead of dB re 1 N, 1e-9 m/s and 1e-6 m/s²"
    )
    s.add_argument(
        "--foxglove",
        action="store_true",
        help="also write scene.mcap: the housing in 3-D for docs/foxglove-layout.json",
    )
    s.set_defaults(func=_cmd_report)

    s = sub.add_parser(
        "sweep",
        formatter_class=fmt,
        help="operating-point grid and parameter variations, on a local or remote Dask cluster",
    )
    s.add_argument("model", nargs="?", default=None, help=_MODEL_HELP + "; not needed with --study")
    s.add_argument("--study", default=None, help="study file (TOML, see docs/studies.md) instead of the options")
    s.add_argument("--speeds", default=None, help="input speeds: FROM:TO:STEP or a comma list [rpm]")
    s.add_argument("--torques", default=None, help="output torques: FROM:TO:STEP or a comma list [N m]")
    s.add_argument(
        "--vary",
        action="append",
        default=None,
        metavar="KEY=V1,V2",
        help="parameter variation by model key path, e.g. gear_pairs[0].damping_ratio=0.03,0.1",
    )
    s.add_argument(
        "--design",
        default="factorial",
        choices=("factorial", "one_at_a_time"),
        help="variations: every combination, or one key at a time from the model's values",
    )
    s.add_argument(
        "--duration", type=_number("operating_points.duration"), default=None, help="recorded time per point [s]"
    )
    s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
    s.add_argument("--step", type=step, default=None, help="fixed time step [s]")
    s.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: local cluster)")
    s.add_argument(
        "--workers",
        type=_bounded(1, 1024, "", integer=True),
        default=None,
        help="local workers (default: one per core)",
    )
    s.add_argument("--output", "-o", default=None, help="study folder (one MCAP per point, index.csv/json)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_sweep)

    s = sub.add_parser(
        "harmonic", formatter_class=fmt, help="steady-state response to the mesh excitation over a speed range"
    )
    model_options(s)
    s.add_argument("--speeds", required=True, help="input speeds: FROM:TO:STEP or a comma list [rpm]")
    s.add_argument("--torque", type=torque, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument(
        "--harmonics",
        type=_bounded(1, 100, "", integer=True),
        default=3,
        help="mesh harmonics of the transmission error",
    )
    s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
    s.add_argument(
        "--output", "-o", default="out/harmonic", help="folder for harmonic.mcap, harmonic.csv and the PNG plots"
    )
    s.set_defaults(func=_cmd_harmonic)

    s = sub.add_parser(
        "compare", formatter_class=fmt, help="compare a simulated run with measured bearing forces / accelerations"
    )
    s.add_argument("sim", help="simulation MCAP")
    s.add_argument("measured", help="measured data: CSV, UFF 58/58b or MCAP")
    s.add_argument("--map", required=True, help="channel map (TOML, see docs/measured-data.md)")
    s.add_argument("--compensation", default=None, help="sensor compensation matrix (TOML or CSV)")
    s.add_argument("--output", "-o", required=True, help="folder for comparison.json/.md and figures")
    s.add_argument(
        "--fill-nan", default=None, choices=("interpolate",), help="fill NaN samples instead of refusing the data"
    )
    s.add_argument("--remove-offset", action="store_true", help="remove the mean of every measured channel")
    s.set_defaults(func=_cmd_compare)

    s = sub.add_parser(
        "modes", formatter_class=fmt, help="coupled modes of the gearbox, or full FE vs reduced modes of one part"
    )
    model_options(s)
    s.add_argument("--part", default=None, help="'housing' or a shaft name: full FE vs reduced body and MAC")
    s.add_argument(
        "--speed",
        type=_number("runups.from_rpm"),
        default=None,
        help="speed [rpm] for the gyroscopic terms (coupled modes)",
    )
    s.add_argument(
        "--count",
        type=_bounded(0, 100000, "", integer=True),
        default=10,
        help="modes per system (the lowest); 0 for all up to --fmax",
    )
    s.add_argument(
        "--fmax", type=_bounded(0.0, 1e7, "Hz"), default=None, help="only modes up to this natural frequency [Hz]"
    )
    s.add_argument("--convergence", action="store_true", help="with --part: also vary element size and mode count")
    s.add_argument("--json", action="store_true", help="print JSON instead of the tables")
    s.add_argument("--output", default=None, help="folder for the mode-shape PNG and the JSON")
    s.set_defaults(func=_cmd_modes)

    s = sub.add_parser(
        "update",
        formatter_class=fmt,
        help="update housing keys of a model to measured natural frequencies (and shapes)",
    )
    model_options(s)
    s.add_argument("--modes", required=True, help="measured modes: CSV or UFF 55 (see docs/measured-data.md)")
    s.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY[=LO:HI]",
        help="model key to update, e.g. housing.box.wall_thickness=0.006:0.012 or "
        "materials.aluminium.youngs_modulus (default bounds: half to double the start value)",
    )
    s.add_argument(
        "--count", type=_bounded(1, 10000, "", integer=True), default=None, help="use the first N measured modes"
    )
    s.add_argument(
        "--condition", default="free", choices=("free", "mounted"), help="free-free (hanging) or mounts clamped"
    )
    s.add_argument("--part", default="housing", help="the part to update (only 'housing' so far)")
    s.add_argument(
        "--max-evaluations",
        type=_bounded(1, 10000, "", integer=True),
        default=40,
        help="most model evaluations of the solver",
    )
    s.add_argument("--json", action="store_true", help="print JSON instead of the table")
    s.add_argument("--output", "-o", default=None, help="updated model file (TOML, comments kept)")
    s.set_defaults(func=_cmd_update)
    return p


def _one_line_warnings(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"warning: {message}", file=sys.stderr if file is None else file)


def main(argv: list[str] | None = None) -> int:
    from .simulate.interruption import Interrupted, interrupt_on_signals

    args = _parser().parse_args(argv)
    warnings.showwarning = _one_line_warnings
    try:
        with interrupt_on_signals():
            return args.func(args)
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"interrupted: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (e.g. `| head`): stop quietly, with nothing more written to it
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:
        if os.environ.get(TRACEBACK_ENV):
            raise
        print(
            f"error: internal error ({type(exc).__name__}: {exc}); this is a bug of mbs_gearbox, please report it "
            f"(set {TRACEBACK_ENV}=1 to see the traceback)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
