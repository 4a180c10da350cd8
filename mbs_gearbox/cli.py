"""Command line of mbs_gearbox: parses arguments and calls the packages, nothing more.

Every command turns a bad model file or bad argument into a one-screen message naming the file,
the key and the allowed range (exit code 2), never a bare traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .model import ModelError


def _cmd_info(args: argparse.Namespace) -> int:
    from .parts import derive
    from .summary import info_table, info_text

    parts = derive(_load(args.model))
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

        report = modal_table(model, speed_rpm=args.speed, n=args.count or None, fmax=args.fmax)
    print(json.dumps(report.as_dict(), indent=2) if args.json else report.describe())
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import write_report

    result = write_report(
        args.mcap,
        args.output,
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
    from .frequency.harmonic import harmonic_sweep, line_label, parse_speeds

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


def _load(path: str):
    from .model import load

    return load(path)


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
    p = argparse.ArgumentParser(prog="mbs-gearbox", description=__doc__.splitlines()[0], formatter_class=fmt)
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("info", formatter_class=fmt, help="derived gear and bearing data of a model")
    s.add_argument("model", help=_MODEL_HELP)
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")
    s.add_argument("--plot", default=None, metavar="DIR", help="also plot each pair's STE and mesh stiffness into DIR")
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

    s = sub.add_parser("run", formatter_class=fmt, help="simulate an operating point (constant speed and torque)")
    s.add_argument("model", help=_MODEL_HELP)
    s.add_argument("--speed", type=float, default=None, help="input speed [rpm] (default: the model's drive)")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument("--duration", type=float, default=None, help="recorded time [s] after settling")
    s.add_argument("--op", default=None, help="the model's operating point to run, by name (default: its first)")
    sim_options(s)
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("runup", formatter_class=fmt, help="simulate a speed ramp at constant torque")
    s.add_argument("model", help=_MODEL_HELP)
    s.add_argument("--runup", default=None, help="the model's run-up to run, by name (default: its first)")
    s.add_argument("--from", type=float, default=None, help="start speed [rpm] (default: the run-up's)")
    s.add_argument("--to", type=float, default=None, help="end speed [rpm] (default: the run-up's)")
    s.add_argument("--time", type=float, default=None, help="ramp duration [s] (default: the run-up's)")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the run-up's)")
    sim_options(s)
    s.set_defaults(func=_cmd_runup)

    s = sub.add_parser("report", formatter_class=fmt, help="figures and summary tables of a recorded run")
    s.add_argument("mcap", help="MCAP file written by run or runup")
    s.add_argument(
        "--output",
        "-o",
        default=None,
        help="folder for the PNG figures and summary.json/.md (default: <mcap stem>_report)",
    )
    s.add_argument("--compare", default=None, help="a second run to overlay (e.g. the rigid-housing run)")
    s.add_argument("--erp-frequency", type=float, default=None, help="frequency [Hz] of an extra ERP surface picture")
    s.add_argument("--start", type=float, default=None, help="analyse from this time [s] (skip a transient)")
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
    s.add_argument("--duration", type=float, default=None, help="recorded time per point [s]")
    s.add_argument("--rigid-housing", action="store_true", help="replace the housing by a rigid one")
    s.add_argument("--step", type=float, default=None, help="fixed time step [s]")
    s.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: local cluster)")
    s.add_argument("--workers", type=int, default=None, help="local workers (default: one per core)")
    s.add_argument("--output", "-o", default=None, help="study folder (one MCAP per point, index.csv/json)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_sweep)

    s = sub.add_parser(
        "harmonic", formatter_class=fmt, help="steady-state response to the mesh excitation over a speed range"
    )
    s.add_argument("model", help=_MODEL_HELP)
    s.add_argument("--speeds", required=True, help="input speeds: FROM:TO:STEP or a comma list [rpm]")
    s.add_argument("--torque", type=float, default=None, help="output torque [N m] (default: the model's load)")
    s.add_argument("--harmonics", type=int, default=3, help="mesh harmonics of the transmission error")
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
    s.add_argument("model", help=_MODEL_HELP)
    s.add_argument("--part", default=None, help="'housing' or a shaft name: full FE vs reduced body and MAC")
    s.add_argument("--speed", type=float, default=None, help="speed [rpm] for the gyroscopic terms (coupled modes)")
    s.add_argument("--count", type=int, default=10, help="modes per system (the lowest); 0 for all up to --fmax")
    s.add_argument("--fmax", type=float, default=None, help="only modes up to this natural frequency [Hz]")
    s.add_argument("--convergence", action="store_true", help="with --part: also vary element size and mode count")
    s.add_argument("--json", action="store_true", help="print JSON instead of the tables")
    s.add_argument("--output", default=None, help="folder for the mode-shape PNG and the JSON")
    s.set_defaults(func=_cmd_modes)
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
