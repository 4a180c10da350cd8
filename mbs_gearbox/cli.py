"""Command line of mbs_gearbox: parses arguments and calls the packages, nothing more.

Every command turns a bad model file or bad argument into a one-screen message naming the file,
the key and the allowed range (exit code 2), never a bare traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .model import ModelError


def _cmd_info(args: argparse.Namespace) -> int:
    from .parts import derive
    from .summary import info_table, info_text

    parts = derive(_load(args.model))
    table = info_table(parts)
    print(json.dumps(table, indent=2) if args.json else info_text(table))
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .simulate.operating_point import run_operating_point

    model = _load(args.model)
    result = run_operating_point(
        model,
        speed_rpm=args.speed,
        torque=args.torque,
        duration=args.duration,
        output=Path(args.output),
        rigid_housing=args.rigid_housing,
        time_step=args.step,
        progress=not args.quiet,
        op_name=args.op,
        settle_time=args.settle,
        settle_tolerance=args.settle_tol,
    )
    print(result.describe())
    return 0


def _cmd_runup(args: argparse.Namespace) -> int:
    from .simulate.operating_point import run_runup

    model = _load(args.model)
    result = run_runup(
        model,
        from_rpm=getattr(args, "from"),
        to_rpm=args.to,
        ramp_time=args.time,
        torque=args.torque,
        output=Path(args.output),
        rigid_housing=args.rigid_housing,
        time_step=args.step,
        progress=not args.quiet,
        runup_name=args.runup,
        settle_time=args.settle,
        settle_tolerance=args.settle_tol,
    )
    print(result.describe())
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    model = _load(args.model)
    if args.part:
        from .part_modes import part_modes_report

        report = part_modes_report(
            model, args.part, output_dir=Path(args.output) if args.output else None, convergence=args.convergence
        )
    else:
        from .frequency import modal_table

        report = modal_table(model, speed_rpm=args.speed)
    print(json.dumps(report.as_dict(), indent=2) if args.json else report.describe())
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import write_report

    result = write_report(
        args.mcap, args.output, compare_with=args.compare, erp_frequency=args.erp_frequency, start=args.start
    )
    for f in result.files:
        print(f)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import compare_runs, write_report

    result = compare_runs(
        args.sim,
        args.measured,
        args.map,
        compensation_path=args.compensation,
        fill_nan=args.fill_nan,
        remove_offset=args.remove_offset,
    )
    files = write_report(result, Path(args.output))
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    for f in files:
        print(f)
    return 0


def _cmd_harmonic(args: argparse.Namespace) -> int:
    from .frequency.harmonic import harmonic_sweep, parse_speeds

    model = _load(args.model)
    out = Path(args.output)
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
    print(result.describe())
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .studies import load_study, run_study, spec_from_args, study_figures

    if args.study:
        spec = load_study(args.study)
    else:
        if not (args.model and args.speeds and args.torques and args.output):
            raise ValueError("sweep needs MODEL, --speeds, --torques and --output (or --study FILE)")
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
    _load(args.model)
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
        text = Path(args.model).read_text()
        values = {p.path: float(v) for p, v in zip(result.parameters, result.values)}
        Path(args.output).write_text(updated_model_text(text, values))
        print(f"wrote {args.output}", file=sys.stderr if args.json else sys.stdout)
    return 0


def _load(path: str):
    from .model import load

    return load(path)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mbs-gearbox", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("info", help="derived gear and bearing data of a model")
    s.add_argument("model")
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")
    s.set_defaults(func=_cmd_info)

    def sim_options(s: argparse.ArgumentParser) -> None:
        s.add_argument("--output", "-o", required=True, help="MCAP file to write")
        s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
        s.add_argument("--step", type=float, default=None, help="fixed time step [s] (default: from the model)")
        s.add_argument("--quiet", action="store_true", help="no progress bar")
        s.add_argument(
            "--settle", type=float, default=None, help="longest unrecorded settling [s] (default: from the model)"
        )
        s.add_argument(
            "--settle-tol",
            type=float,
            default=None,
            help="largest non-periodic residual of the steady state, a share of the fluctuation RMS "
            "(default: solver.settle_tolerance, 0.01)",
        )

    s = sub.add_parser("run", help="simulate an operating point (constant speed and torque)")
    s.add_argument("model")
    s.add_argument("--speed", type=float, default=None, help="input speed [rpm] (default: the model's drive)")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument("--duration", type=float, default=None, help="recorded time [s] after settling")
    s.add_argument("--op", default=None, help="the model's operating point to run, by name (default: its first)")
    sim_options(s)
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("runup", help="simulate a speed ramp at constant torque")
    s.add_argument("model")
    s.add_argument("--runup", default=None, help="the model's run-up to run, by name (default: its first)")
    s.add_argument("--from", type=float, default=None, help="start speed [rpm] (default: the run-up's)")
    s.add_argument("--to", type=float, default=None, help="end speed [rpm] (default: the run-up's)")
    s.add_argument("--time", type=float, default=None, help="ramp duration [s] (default: the run-up's)")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the run-up's)")
    sim_options(s)
    s.set_defaults(func=_cmd_runup)

    s = sub.add_parser("report", help="figures and summary tables of a recorded run")
    s.add_argument("mcap", help="MCAP file written by run or runup")
    s.add_argument("--output", "-o", required=True, help="folder for the PNG figures and summary.json/.md")
    s.add_argument("--compare", default=None, help="a second run to overlay (e.g. the rigid-housing run)")
    s.add_argument("--erp-frequency", type=float, default=None, help="frequency [Hz] of an extra ERP surface picture")
    s.add_argument("--start", type=float, default=None, help="analyse from this time [s] (skip a transient)")
    s.set_defaults(func=_cmd_report)

    s = sub.add_parser("sweep", help="operating-point grid and parameter variations, on a local or remote Dask cluster")
    s.add_argument("model", nargs="?", default=None)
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
    s.add_argument("--design", default="factorial", choices=("factorial", "one_at_a_time"))
    s.add_argument("--duration", type=float, default=None, help="recorded time per point [s]")
    s.add_argument("--rigid-housing", action="store_true")
    s.add_argument("--step", type=float, default=None, help="fixed time step [s]")
    s.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: local cluster)")
    s.add_argument("--workers", type=int, default=None, help="local workers (default: one per core)")
    s.add_argument("--output", "-o", default=None, help="study folder (one MCAP per point, index.csv/json)")
    s.add_argument("--quiet", action="store_true")
    s.set_defaults(func=_cmd_sweep)

    s = sub.add_parser("harmonic", help="steady-state response to the mesh excitation over a speed range")
    s.add_argument("model")
    s.add_argument("--speeds", required=True, help="input speeds FROM:TO:STEP [rpm]")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument("--harmonics", type=int, default=3, help="mesh harmonics of the transmission error")
    s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
    s.add_argument("--output", "-o", default="out/harmonic", help="folder for harmonic.mcap and the PNG plots")
    s.set_defaults(func=_cmd_harmonic)

    s = sub.add_parser("compare", help="compare a simulated run with measured bearing forces / accelerations")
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

    s = sub.add_parser("modes", help="coupled modes of the gearbox, or full FE vs reduced modes of one part")
    s.add_argument("model")
    s.add_argument("--part", default=None, help="'housing' or a shaft name: full FE vs reduced body and MAC")
    s.add_argument("--speed", type=float, default=None, help="speed [rpm] for the gyroscopic terms (coupled modes)")
    s.add_argument("--convergence", action="store_true", help="with --part: also vary element size and mode count")
    s.add_argument("--json", action="store_true")
    s.add_argument("--output", default=None, help="folder for the mode-shape PNG and the JSON")
    s.set_defaults(func=_cmd_modes)

    s = sub.add_parser("update", help="update housing keys of a model to measured natural frequencies (and shapes)")
    s.add_argument("model")
    s.add_argument("--modes", required=True, help="measured modes: CSV or UFF 55 (see docs/measured-data.md)")
    s.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY[=LO:HI]",
        help="model key to update, e.g. housing.box.wall_thickness=0.006:0.012 or "
        "materials.aluminium.youngs_modulus (default bounds: half to double the start value)",
    )
    s.add_argument("--count", type=int, default=None, help="use the first N measured modes")
    s.add_argument(
        "--condition", default="free", choices=("free", "mounted"), help="free-free (hanging) or mounts clamped"
    )
    s.add_argument("--part", default="housing", help="the part to update (only 'housing' so far)")
    s.add_argument("--max-evaluations", type=int, default=40, help="most model evaluations of the solver")
    s.add_argument("--json", action="store_true")
    s.add_argument("--output", "-o", default=None, help="updated model file (TOML, comments kept)")
    s.set_defaults(func=_cmd_update)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.func(args)
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
