"""What a study runs: the study file (TOML) or command-line arguments, and its list of points.

A study is a grid of operating points (input speed x output torque), optional run-ups, and
parameter variations of the model applied to every one of them, either as a full factorial
design (every combination of the varied values) or one at a time (the model as it is, then each
parameter alone over its values). The format is described in ``docs/studies.md``.

Examples
--------
>>> spec = spec_from_args("models/quickstart.toml", speeds="1000:2000:500", torques="50,100",
...                       vary=["gear_pairs[mesh].damping_ratio=0.03,0.1"], output="out")
>>> len(spec.points())  # 3 speeds x 2 torques x 2 damping ratios
12
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

DESIGNS = ("factorial", "one_at_a_time")
_STUDY_KEYS = (
    "model",
    "output",
    "speeds",
    "torques",
    "duration",
    "rigid_housing",
    "time_step",
    "design",
    "variations",
    "runups",
)
_RUNUP_KEYS = ("from_rpm", "to_rpm", "ramp_time", "torque")
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]+")


def parse_values(text: str | float | Sequence[float], name: str) -> tuple[float, ...]:
    """Numbers from a list, a comma-separated string or an inclusive range ``"FROM:TO:STEP"``.

    Examples
    --------
    >>> parse_values("1000:2000:250", "speeds")
    (1000.0, 1250.0, 1500.0, 1750.0, 2000.0)
    >>> parse_values("50, 100", "torques")
    (50.0, 100.0)
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return (float(text),)
    if isinstance(text, str):
        s = text.strip()
        if ":" in s:
            parts = s.split(":")
            try:
                lo, hi, step = (float(p) for p in parts) if len(parts) == 3 else (math.nan,) * 3
            except ValueError:
                lo = hi = step = math.nan
            if not all(math.isfinite(x) for x in (lo, hi, step)):
                raise ValueError(f"{name}: a range is FROM:TO:STEP with three numbers, got {text!r}")
            if step <= 0 or hi < lo:
                raise ValueError(f"{name}: range {text!r} needs STEP > 0 and TO >= FROM")
            n = int(math.floor((hi - lo) / step + 1e-9)) + 1
            return tuple(float(lo + i * step) for i in range(n))
        items: Sequence[Any] = [p for p in s.split(",") if p.strip()]
    else:
        items = list(text)
    out = []
    for x in items:
        try:
            v = float(x)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: {x!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{name}: values must be finite, got {x!r}")
        out.append(v)
    if not out:
        raise ValueError(f"{name}: give at least one value")
    return tuple(out)


def parse_variation_value(text: str) -> Any:
    """One value given on the command line, read as a TOML value (``0.05``, ``true``, ``"O"``);
    anything that is not TOML is taken as a plain string."""
    try:
        return tomllib.loads(f"v = {text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def parse_vary(arg: str) -> tuple[str, tuple[Any, ...]]:
    """``"gear_pairs[0].damping_ratio=0.03,0.05"`` -> ``("gear_pairs[0].damping_ratio", (0.03, 0.05))``."""
    if "=" not in arg:
        raise ValueError(f"--vary takes KEY_PATH=V1,V2,...; got {arg!r}")
    key, _, values = arg.partition("=")
    vals = tuple(parse_variation_value(v) for v in values.split(",") if v.strip())
    if not key.strip() or not vals:
        raise ValueError(f"--vary takes KEY_PATH=V1,V2,...; got {arg!r}")
    return key.strip(), vals


def _g(v: float) -> str:
    return f"{v:g}"


def _slug(v: Any) -> str:
    return _UNSAFE.sub("-", v if isinstance(v, str) else json.dumps(v) if not isinstance(v, float) else _g(v))


@dataclass(frozen=True)
class Runup:
    """A speed ramp at constant output torque: ``from_rpm`` -> ``to_rpm`` [rpm] in ``ramp_time`` [s]."""

    from_rpm: float
    to_rpm: float
    ramp_time: float
    torque: float

    def __post_init__(self) -> None:
        if self.from_rpm == self.to_rpm or min(self.from_rpm, self.to_rpm) < 0:
            raise ValueError(
                f"runup: from_rpm and to_rpm must differ and be >= 0 rpm, got {self.from_rpm} and {self.to_rpm}"
            )
        if not self.ramp_time > 0:
            raise ValueError(f"runup: ramp_time must be > 0 s, got {self.ramp_time}")


@dataclass(frozen=True)
class StudyPoint:
    """One simulation of a study: an operating point or a run-up of one model variant.

    Attributes
    ----------
    kind : {"operating_point", "runup"}
    speed_rpm, torque : float
        Input speed [rpm] (operating point) and output torque [N m].
    runup : Runup or None
    variation : tuple of (key_path, value)
        Changes to the model file; empty for the model as it is.
    """

    kind: str
    torque: float
    speed_rpm: float | None = None
    runup: Runup | None = None
    variation: tuple[tuple[str, Any], ...] = ()

    @property
    def parameters(self) -> dict[str, Any]:
        """Flat parameters (units in the names' conventions: rpm, N m, s)."""
        p: dict[str, Any] = {"kind": self.kind, "speed_rpm": self.speed_rpm, "torque": self.torque}
        if self.runup is not None:
            p.update(from_rpm=self.runup.from_rpm, to_rpm=self.runup.to_rpm, ramp_time=self.runup.ramp_time)
        p.update({k: v for k, v in self.variation})
        return p

    @property
    def variant_id(self) -> str:
        """Hash of the variation (``"base"`` without one): points that share a model variant."""
        if not self.variation:
            return "base"
        return hashlib.sha256(json.dumps(self.variation).encode()).hexdigest()[:10]

    @property
    def id(self) -> str:
        """Deterministic file-safe name from the parameters (the MCAP is ``<id>.mcap``)."""
        if self.kind == "runup":
            r = self.runup
            head = f"runup_{_g(r.from_rpm)}-{_g(r.to_rpm)}rpm_{_g(r.ramp_time)}s_{_g(self.torque)}Nm"
        else:
            head = f"op_{_g(self.speed_rpm)}rpm_{_g(self.torque)}Nm"
        if not self.variation:
            return head
        parts = []
        for path, value in self.variation:
            m = re.match(r"^.*?(?:\[([^\]]+)\])?\.?([A-Za-z0-9_]+)$", path)
            label = ".".join(x for x in (m.group(1), m.group(2)) if x) if m else path
            parts.append(f"{_slug(label)}={_slug(value)}")
        digest = hashlib.sha256(
            json.dumps(
                [self.parameters[k] for k in ("kind", "speed_rpm", "torque")] + [list(v) for v in self.variation]
            ).encode()
        ).hexdigest()[:8]
        return f"{head}__{'__'.join(parts)}"[:150] + f"_{digest}"


@dataclass(frozen=True)
class StudySpec:
    """A study: model, grid, run-ups, variations and where the results go.

    Attributes
    ----------
    model : Path
    output : Path
        Folder of the MCAP files and the index.
    speeds : tuple of float
        Input speeds [rpm].
    torques : tuple of float
        Output torques [N m].
    runups : tuple of Runup
    variations : tuple of (key_path, tuple of values)
    design : {"factorial", "one_at_a_time"}
    duration : float or None
        Recorded time of an operating point [s] (None: the simulator's default from the model).
    rigid_housing : bool
    time_step : float or None
        Fixed step [s] (None: from the model's solver settings).
    """

    model: Path
    output: Path
    speeds: tuple[float, ...] = ()
    torques: tuple[float, ...] = ()
    runups: tuple[Runup, ...] = ()
    variations: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    design: str = "factorial"
    duration: float | None = None
    rigid_housing: bool = False
    time_step: float | None = None

    def __post_init__(self) -> None:
        if self.design not in DESIGNS:
            raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {self.design!r}")
        if bool(self.speeds) != bool(self.torques):
            raise ValueError("speeds and torques: give both (the operating-point grid) or neither")
        if not self.speeds and not self.runups:
            raise ValueError("a study needs speeds and torques, or run-ups")
        if any(s <= 0 for s in self.speeds):
            raise ValueError(f"speeds must be > 0 rpm, got {self.speeds}")
        if self.duration is not None and not self.duration > 0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")
        if self.time_step is not None and not self.time_step > 0:
            raise ValueError(f"time_step must be > 0 s, got {self.time_step}")
        for path, values in self.variations:
            if not values:
                raise ValueError(f"variations: {path!r} needs at least one value")

    def variants(self) -> list[tuple[tuple[str, Any], ...]]:
        """The model variants in run order (the first is the model as it is for one-at-a-time)."""
        if not self.variations:
            return [()]
        if self.design == "factorial":
            keys = [k for k, _ in self.variations]
            return [tuple(zip(keys, combo)) for combo in itertools.product(*(v for _, v in self.variations))]
        return [()] + [((k, v),) for k, values in self.variations for v in values]

    def points(self) -> list[StudyPoint]:
        """Every point: each variant x (speed x torque grid, then the run-ups)."""
        out = []
        for var in self.variants():
            out += [
                StudyPoint("operating_point", t, speed_rpm=s, variation=var) for s in self.speeds for t in self.torques
            ]
            out += [StudyPoint("runup", r.torque, runup=r, variation=var) for r in self.runups]
        ids = [p.id for p in out]
        if len(set(ids)) != len(ids):
            dup = sorted({i for i in ids if ids.count(i) > 1})
            raise ValueError(f"the study repeats points: {dup[:3]} (duplicate speeds, torques or values?)")
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready description (written to ``study.json`` in the output folder)."""
        return {
            "model": str(self.model),
            "output": str(self.output),
            "speeds_rpm": list(self.speeds),
            "torques_Nm": list(self.torques),
            "design": self.design,
            "duration_s": self.duration,
            "rigid_housing": self.rigid_housing,
            "time_step_s": self.time_step,
            "runups": [vars(r) for r in self.runups],
            "variations": {k: list(v) for k, v in self.variations},
        }


def _runups(items: Any) -> tuple[Runup, ...]:
    if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
        raise ValueError("runups must be an array of tables [[runups]] with from_rpm, to_rpm, ramp_time, torque")
    out = []
    for i, r in enumerate(items):
        unknown = sorted(set(r) - set(_RUNUP_KEYS) - {"torques"})
        missing = [k for k in ("from_rpm", "to_rpm", "ramp_time") if k not in r]
        if unknown or missing or ("torque" in r) == ("torques" in r):
            raise ValueError(
                f"runups[{i}]: keys are from_rpm, to_rpm, ramp_time and torque (or a list torques); "
                f"unknown {unknown}, missing {missing}"
            )
        for t in parse_values(r["torques"], f"runups[{i}].torques") if "torques" in r else (float(r["torque"]),):
            out.append(Runup(float(r["from_rpm"]), float(r["to_rpm"]), float(r["ramp_time"]), t))
    return tuple(out)


def load_study(path: str | Path) -> StudySpec:
    """Read a study file (format in ``docs/studies.md``); relative paths are relative to it.

    Raises
    ------
    ValueError
        Naming the file and the key that is wrong.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"study file {str(path)!r}: {exc}") from None
    unknown = sorted(set(data) - set(_STUDY_KEYS))
    if unknown:
        raise ValueError(f"study file {str(path)!r}: unknown keys {unknown}; allowed: {', '.join(_STUDY_KEYS)}")
    for k in ("model", "output"):
        if not isinstance(data.get(k), str):
            raise ValueError(f"study file {str(path)!r}: {k!r} must be a path string")
    for k in ("duration", "time_step"):
        if k in data and (isinstance(data[k], bool) or not isinstance(data[k], (int, float))):
            raise ValueError(f"study file {str(path)!r}: {k!r} must be a number of seconds, got {data[k]!r}")
    if not isinstance(data.get("rigid_housing", False), bool):
        raise ValueError(f"study file {str(path)!r}: 'rigid_housing' must be true or false")
    base = path.parent
    variations = data.get("variations", {})
    if not isinstance(variations, dict) or not all(isinstance(v, list) for v in variations.values()):
        raise ValueError(
            f"study file {str(path)!r}: [variations] maps key paths to lists of values, "
            '"gear_pairs[0].damping_ratio" = [0.03, 0.05]'
        )
    try:
        return StudySpec(
            model=base / data["model"],
            output=base / data["output"],
            speeds=parse_values(data["speeds"], "speeds") if "speeds" in data else (),
            torques=parse_values(data["torques"], "torques") if "torques" in data else (),
            runups=_runups(data.get("runups", [])),
            variations=tuple((k, tuple(v)) for k, v in variations.items()),
            design=data.get("design", "factorial"),
            duration=data.get("duration"),
            rigid_housing=data.get("rigid_housing", False),
            time_step=data.get("time_step"),
        )
    except ValueError as exc:
        raise ValueError(f"study file {str(path)!r}: {exc}") from None


def spec_from_args(
    model: str | Path,
    speeds: str | Sequence[float] | None = None,
    torques: str | Sequence[float] | None = None,
    vary: Sequence[str] = (),
    output: str | Path = "study",
    duration: float | None = None,
    rigid_housing: bool = False,
    time_step: float | None = None,
    design: str = "factorial",
) -> StudySpec:
    """A study from the ``mbs-gearbox sweep`` arguments.

    Parameters
    ----------
    model : path
    speeds, torques : str or list of float
        ``"1000:3000:500"``, ``"1000,2000"`` or a list [rpm] / [N m].
    vary : list of str
        ``"KEY_PATH=V1,V2,..."`` per varied parameter (``--vary``, repeatable).
    output : path
    duration, rigid_housing, time_step, design
        As in :class:`StudySpec`.
    """
    return StudySpec(
        model=Path(model),
        output=Path(output),
        speeds=parse_values(speeds, "speeds") if speeds is not None else (),
        torques=parse_values(torques, "torques") if torques is not None else (),
        variations=tuple(parse_vary(v) for v in vary),
        design=design,
        duration=duration,
        rigid_housing=rigid_housing,
        time_step=time_step,
    )
