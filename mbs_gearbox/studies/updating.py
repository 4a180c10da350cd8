"""FE model updating of the housing to measured natural frequencies (and mode shapes at points).

The housing's reduced body (the one the simulation uses, from the on-disk cache when there) gives the
model's modes, free-free (a free-hanging hammer test) or with the mounts clamped. Each measured mode is
paired with a model mode by MAC with a one-to-one assignment where the measurement gives shapes, else by
order (measured mode i with elastic mode i, as modal test tables list them). ``scipy.optimize.least_squares``
minimises the weighted relative frequency errors over the chosen model keys within bounds; the parameters
are normalised as ``u = ln(x / x_start)`` (a relative change, so keys of any unit weigh alike and
frequencies, which follow powers of the parameters, are nearly linear in them), and the finite-difference
step of a geometric key is a relative change of :data:`RELATIVE_STEP`, large enough that the re-meshed
geometry's noise does not swamp it.

Young's modulus and density of the housing's material do not change the mesh: the body is reduced at
a reference material (E_0, rho_0) and its frequencies scaled by ``sqrt(E rho_0 / (E_0 rho))`` (exact for a homogeneous
linear-elastic body, shapes unchanged), so only geometric keys cost a new reduction, and their Jacobian
columns are exact.

At the optimum the Jacobian tells how well the data determine the keys: its singular values, the
parameters' standard deviation from the residual scatter and their correlation. A key combination the
frequencies do not see (E and density together: only E/rho counts) is reported as not identifiable instead
of a false success.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.optimize import least_squares, linear_sum_assignment

from ..flex.checks import mac, reduced_modes
from ..model import GearboxModel, from_dict
from ..parts.frame import model_frame
from ..parts.housing import reduced_housing
from .variation import get_value, schema_field, set_value

#: finite-difference step of the Jacobian, a relative change of each key
RELATIVE_STEP = 0.05
#: relative singular value below which a direction of the keys counts as not determined by the data
RANK_TOLERANCE = 1e-3
CONDITIONS = ("free", "mounted")
_BOUNDS = re.compile(r"^(?P<key>[^=]+?)\s*(?:=\s*(?P<lo>[^:]+):(?P<hi>.+))?$")


@dataclass(frozen=True)
class Parameter:
    """A model key varied by the updating: its start value and bounds (SI, the key's unit)."""

    path: str
    start: float
    lower: float
    upper: float
    unit: str


def parse_vary(spec: str, data: dict[str, Any], source: str = "<model>") -> Parameter:
    """A parameter from ``KEY`` or ``KEY=LO:HI``; without bounds it may halve or double.

    Raises ``ValueError`` naming the file, the key and its allowed range for an unknown key, a key that
    is not a number, or bounds outside the key's range or not around the start value.

    Examples
    --------
    >>> d = {"housing": {"box": {"wall_thickness": 0.008}}}
    >>> parse_vary("housing.box.wall_thickness=0.006:0.01", d)
    Parameter(path='housing.box.wall_thickness', start=0.008, lower=0.006, upper=0.01, unit='m')
    >>> parse_vary("housing.box.wall_thickness=0.006:0.9", d)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: <model>: --vary housing...=0.006:0.9: the bounds must lie in the key's allowed range > 0 and <= 0.5
    """
    m = _BOUNDS.match(spec.strip())
    if m is None:
        raise ValueError(f"--vary {spec!r}: write KEY or KEY=LO:HI, e.g. housing.box.wall_thickness=0.006:0.01")
    path = m.group("key").strip()
    try:
        f = schema_field(path)
    except ValueError as exc:
        raise ValueError(f"{source}: --vary: {exc}") from None
    if f.kind != "float":
        raise ValueError(f"{source}: --vary {path}: only float keys can be updated, {path} is {f.kind}")
    start = get_value(data, path)
    if not isinstance(start, (int, float)) or isinstance(start, bool):
        raise ValueError(f"{source}: --vary {path}: the model has no value for it (give it in the file)")
    start = float(start)
    lo_key = -math.inf if f.minimum is None else f.minimum
    hi_key = math.inf if f.maximum is None else f.maximum
    if m.group("lo") is None:
        lo, hi = max(0.5 * start, lo_key), min(2.0 * start, hi_key)
    else:
        try:
            lo, hi = float(m.group("lo")), float(m.group("hi"))
        except ValueError:
            raise ValueError(f"{source}: --vary {spec}: LO and HI must be numbers") from None
        if lo < lo_key or hi > hi_key or (f.exclusive_minimum and lo <= lo_key):
            raise ValueError(
                f"{source}: --vary {spec}: the bounds must lie in the key's allowed range {f.range_text()}"
            )
    if not (lo < start < hi) or lo <= 0:
        raise ValueError(
            f"{source}: --vary {spec}: need 0 < LO < start value {start:g} {f.unit} < HI (got {lo:g}:{hi:g}); "
            f"the key's allowed range is {f.range_text()}"
        )
    return Parameter(path, start, lo, hi, f.unit)


@dataclass(frozen=True)
class ModelModes:
    """Elastic modes of the housing model: frequencies (Hz) and shapes at measured DOFs (dofs x n)."""

    frequency_hz: np.ndarray
    shapes: np.ndarray | None


def housing_modes(
    model: GearboxModel, condition: str, n: int, dofs: Sequence[tuple[str, str]] = (), source: str = "<measured>"
) -> ModelModes:
    """The lowest ``n`` elastic modes of the model's reduced box housing, free-free or mounts clamped.

    ``dofs`` are ``(point, direction)`` of ``housing.points`` in gearbox coordinates where the shapes are
    wanted (a point the model does not have is an error naming ``source``).
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition {condition!r}: allowed {', '.join(CONDITIONS)}")
    if model.housing.kind != "box":
        raise ValueError(f"{model.path}: housing.kind = {model.housing.kind!r}; model updating needs the 'box' housing")
    frame = model_frame(model)
    _, _, body, _ = reduced_housing(model, frame)
    fixed = [f"mount_{m.name}" for m in model.housing.mounts] if condition == "mounted" else []
    n = min(n, body.n_modes - 6 * len(fixed) - (0 if fixed else 6))
    hz, shapes = reduced_modes(body, fixed, n)
    if not dofs:
        return ModelModes(hz, None)
    missing = sorted({p for p, _ in dofs} - set(body.points))
    if missing:
        raise ValueError(
            f"{source}: shape columns name points {missing} that are not housing.points of {model.path} "
            f"(defined: {', '.join(body.points) or 'none'})"
        )
    rows = []
    for p, d in dofs:
        j = body.points[p]
        # the body frame is the simulation frame: a gearbox direction e reads R e there
        rows.append(frame.to_sim(np.eye(3)["xyz".index(d)]) @ shapes[3 * j : 3 * j + 3])
    return ModelModes(hz, np.array(rows))


def pair_modes(measured_hz: np.ndarray, model: ModelModes, measured_shapes: np.ndarray | None = None):
    """Model mode index and MAC (NaN without shapes) of every measured mode.

    With shapes: the one-to-one assignment of largest total MAC; else by order.

    Examples
    --------
    >>> pair_modes(np.array([10.0, 20.0]), ModelModes(np.array([9.0, 21.0, 30.0]), None))
    (array([0, 1]), array([nan, nan]))
    """
    n = len(measured_hz)
    if len(model.frequency_hz) < n:
        raise ValueError(f"the model has only {len(model.frequency_hz)} modes for {n} measured ones")
    if measured_shapes is None or model.shapes is None:
        return np.arange(n), np.full(n, np.nan)
    m = mac(measured_shapes.T, model.shapes)
    rows, cols = linear_sum_assignment(-m)
    idx = np.empty(n, dtype=int)
    idx[rows] = cols
    return idx, m[np.arange(n), idx]


@dataclass
class Comparison:
    """Measured vs model modes: the paired model mode, its frequency, relative error and MAC."""

    model_mode: np.ndarray
    model_hz: np.ndarray
    error: np.ndarray
    mac: np.ndarray


@dataclass
class UpdateResult:
    """Result of :func:`update_housing`: the keys before and after, the mode table, identifiability."""

    parameters: list[Parameter]
    values: np.ndarray
    measured_hz: np.ndarray
    before: Comparison
    after: Comparison
    condition: str
    singular_values: np.ndarray
    std_relative: np.ndarray
    correlation: np.ndarray
    evaluations: int
    solver_message: str
    notes: list[str] = field(default_factory=list)

    @property
    def identifiable(self) -> bool:
        """The data determine every key: the Jacobian has full rank (to :data:`RANK_TOLERANCE`)."""
        s = self.singular_values
        return bool(len(s) and s[-1] > RANK_TOLERANCE * s[0])

    def as_dict(self) -> dict:
        return {
            "condition": self.condition,
            "parameters": [
                {
                    "key": p.path,
                    "unit": p.unit,
                    "start": p.start,
                    "updated": float(v),
                    "bounds": [p.lower, p.upper],
                    "std_relative": float(s),
                }
                for p, v, s in zip(self.parameters, self.values, self.std_relative)
            ],
            "identifiable": self.identifiable,
            "singular_values": self.singular_values.tolist(),
            "correlation": self.correlation.tolist(),
            "modes": [
                {
                    "measured_Hz": float(f),
                    "before": {"mode": int(b0 + 1), "Hz": float(b1), "error": float(b2), "mac": _num(b3)},
                    "after": {"mode": int(a0 + 1), "Hz": float(a1), "error": float(a2), "mac": _num(a3)},
                }
                for f, b0, b1, b2, b3, a0, a1, a2, a3 in zip(
                    self.measured_hz, *_columns(self.before), *_columns(self.after)
                )
            ],
            "evaluations": self.evaluations,
            "solver": self.solver_message,
            "notes": self.notes,
        }

    def describe(self) -> str:
        lines = [f"housing model updating ({self.condition} modes), {self.evaluations} model evaluations"]
        lines.append("key                                   start        updated      change   std")
        for p, v, s in zip(self.parameters, self.values, self.std_relative):
            std = f"{100 * s:5.2f} %" if np.isfinite(s) else "  inf"
            lines.append(f"{p.path:<36} {p.start:<12.6g} {v:<12.6g} {100 * (v / p.start - 1):+7.2f} %  {std}")
        lines += [
            "",
            "mode  measured [Hz] | before: mode  model [Hz]  error [%]  MAC | after: mode  model [Hz]  error [%]  MAC",
        ]
        for i, f in enumerate(self.measured_hz):
            b, a = self.before, self.after
            lines.append(
                f"{i + 1:4d} {f:14.2f} | {b.model_mode[i] + 1:12d} {b.model_hz[i]:11.2f} {100 * b.error[i]:10.2f} "
                f"{_mac_text(b.mac[i])} | {a.model_mode[i] + 1:11d} {a.model_hz[i]:11.2f} {100 * a.error[i]:10.2f} "
                f"{_mac_text(a.mac[i])}"
            )
        rms = [100 * float(np.sqrt(np.mean(c.error**2))) for c in (self.before, self.after)]
        lines.append(f"rms frequency error: before {rms[0]:.2f} %, after {rms[1]:.2f} %")
        if len(self.parameters) > 1:
            lines += ["", "correlation of the updated keys"]
            for p, row in zip(self.parameters, self.correlation):
                lines.append(f"  {p.path:<36} " + " ".join(f"{c:+6.3f}" for c in row))
        if not self.identifiable:
            lines.append(
                "NOT IDENTIFIABLE: the frequencies do not determine these keys independently (singular values "
                + ", ".join(f"{s:.3g}" for s in self.singular_values)
                + "); vary fewer keys or add data that separates them"
            )
        lines += [f"note: {n}" for n in self.notes]
        lines.append(f"solver: {self.solver_message}")
        return "\n".join(lines)


def _num(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)


def _mac_text(x: float) -> str:
    return "   - " if not np.isfinite(x) else f"{x:5.3f}"


def _columns(c: Comparison):
    return c.model_mode, c.model_hz, c.error, c.mac


class _Evaluator:
    """Model modes for key values; material E and density scale a body reduced at a reference material."""

    def __init__(self, data, path, parameters, condition, n, dofs, source):
        self.data, self.path, self.parameters = data, path, parameters
        self.condition, self.n, self.dofs, self.source = condition, n, dofs, source
        material = get_value(data, "housing.material")
        self.scales = {f"materials.{material}.youngs_modulus": 0.5, f"materials.{material}.density": -0.5}
        # the body is reduced at the predefined material of that name where there is one (any reference
        # is exact; a fixed one lets every start value reuse the cached bodies), else at the start values
        self.reference = {}
        for p in parameters:
            if p.path in self.scales:
                ref = get_value({}, p.path)
                self.reference[p.path] = float(ref) if isinstance(ref, (int, float)) else p.start
        self.memo: dict[tuple, ModelModes] = {}
        self.count = 0

    def model_data(self, values: np.ndarray) -> dict:
        d = self.data
        for p, v in zip(self.parameters, values):
            d = set_value(d, p.path, float(v))
        return d

    def __call__(self, values: np.ndarray) -> ModelModes:
        geometric = tuple(self.reference.get(p.path, float(v)) for p, v in zip(self.parameters, values))
        if geometric not in self.memo:
            model = from_dict(self.model_data(np.array(geometric)), self.path)
            self.memo[geometric] = housing_modes(model, self.condition, self.n, self.dofs, self.source)
            self.count += 1
        modes = self.memo[geometric]
        factor = math.prod(
            (float(v) / self.reference[p.path]) ** self.scales[p.path]
            for p, v in zip(self.parameters, values)
            if p.path in self.scales
        )
        return ModelModes(modes.frequency_hz * factor, modes.shapes)


def _compare(measured_hz, measured_shapes, modes: ModelModes, pairs: np.ndarray | None = None) -> Comparison:
    """Pair (or keep the model modes ``pairs``) and compare."""
    if pairs is None:
        idx, macs = pair_modes(measured_hz, modes, measured_shapes)
    else:
        idx = pairs
        macs = (
            np.full(len(idx), np.nan)
            if measured_shapes is None or modes.shapes is None
            else np.diag(mac(measured_shapes.T, modes.shapes[:, idx]))
        )
    f = modes.frequency_hz[idx]
    return Comparison(idx, f, (f - measured_hz) / measured_hz, macs)


def update_housing(
    model_path: str | Path,
    measured_hz: Sequence[float],
    vary: Sequence[str],
    *,
    shapes: np.ndarray | None = None,
    dofs: Sequence[tuple[str, str]] = (),
    weights: Sequence[float] | None = None,
    condition: str = "free",
    count: int | None = None,
    extra_modes: int = 6,
    measured_source: str = "<measured>",
    max_evaluations: int = 40,
) -> UpdateResult:
    """Update model keys of the box housing so that its modes match measured ones.

    Parameters
    ----------
    model_path : path of the model file (TOML)
    measured_hz : measured natural frequencies, Hz
    vary : ``KEY`` or ``KEY=LO:HI`` per key (see :func:`parse_vary`)
    shapes : (n, len(dofs)) measured real mode shapes, optional (pairing by MAC)
    dofs : ``(point, direction)`` of the shape columns (``housing.points``, gearbox axes)
    weights : weight of each mode's relative frequency error (default 1)
    condition : ``"free"`` (free-free) or ``"mounted"`` (mounts clamped)
    count : use the first ``count`` measured modes (default all)
    extra_modes : model modes computed beyond the measured count, for the pairing
    measured_source : name of the measured file, for error messages
    max_evaluations : most residual evaluations of the least-squares solver

    Examples
    --------
    >>> r = update_housing("models/quickstart.toml", [3000.0, 3600.0], ["housing.box.wall_thickness"])  # doctest: +SKIP
    >>> print(r.describe())  # doctest: +SKIP
    """
    path = str(model_path)
    data = tomllib.loads(Path(path).read_text())
    params = [parse_vary(v, data, path) for v in vary]
    if not params:
        raise ValueError("--vary: name at least one model key to update")
    if len({p.path for p in params}) != len(params):
        raise ValueError(f"--vary: a key is named twice: {[p.path for p in params]}")
    f_meas = np.asarray(measured_hz, float)
    w = np.ones(len(f_meas)) if weights is None else np.asarray(weights, float)
    if count is not None:
        if not 1 <= count <= len(f_meas):
            raise ValueError(f"--count {count}: allowed 1..{len(f_meas)} (the modes of {measured_source})")
        f_meas, w = f_meas[:count], w[:count]
        shapes = None if shapes is None else np.asarray(shapes)[:count]
    dofs = tuple(dofs) if shapes is not None else ()
    evaluate = _Evaluator(data, path, params, condition, len(f_meas) + extra_modes, dofs, measured_source)
    start = np.array([p.start for p in params])

    def residual(u: np.ndarray) -> np.ndarray:
        return w * _compare(f_meas, shapes, evaluate(start * np.exp(u))).error

    lower = np.log([p.lower / p.start for p in params])
    upper = np.log([p.upper / p.start for p in params])

    def jacobian(u: np.ndarray) -> np.ndarray:
        # material keys: d ln f / d ln E = 1/2, d ln f / d ln rho = -1/2 exactly; others forward differences
        # of RELATIVE_STEP (backwards at an upper bound) of the same model modes: re-pairing at the step
        # could swap a weakly paired mode and make a jump of its frequency look like a derivative
        c = _compare(f_meas, shapes, evaluate(start * np.exp(u)))
        r0 = w * c.error
        jac = np.empty((len(f_meas), len(params)))
        for j, p in enumerate(params):
            if p.path in evaluate.scales:
                jac[:, j] = w * evaluate.scales[p.path] * c.model_hz / f_meas
                continue
            h = RELATIVE_STEP if u[j] + RELATIVE_STEP <= upper[j] else -RELATIVE_STEP
            du = np.zeros_like(u)
            du[j] = h
            jac[:, j] = (w * _compare(f_meas, shapes, evaluate(start * np.exp(u + du)), c.model_mode).error - r0) / h
        return jac

    before = _compare(f_meas, shapes, evaluate(start))
    sol = least_squares(
        residual,
        np.zeros(len(params)),
        jac=jacobian,
        bounds=(lower, upper),
        x_scale=1.0,
        # the keys matter to a tenth of a per cent: finer steps only chase the remeshing noise
        xtol=1e-4,
        ftol=1e-4,
        max_nfev=max_evaluations,
    )
    values = start * np.exp(sol.x)
    after = _compare(f_meas, shapes, evaluate(values))
    sv, std, corr = _identifiability(sol.jac, sol.fun)
    notes = []
    active = [p.path for p, a in zip(params, sol.active_mask) if a != 0]
    if active:
        notes.append(f"at a bound: {', '.join(active)} (widen KEY=LO:HI if the bound is not physical)")
    lost = [i + 1 for i in range(len(f_meas)) if np.isfinite(after.mac[i]) and after.mac[i] < 0.5]
    if lost:
        notes.append(f"measured modes {lost} pair with MAC < 0.5: check the points and directions")
    return UpdateResult(
        params, values, f_meas, before, after, condition, sv, std, corr, evaluate.count, sol.message, notes
    )


def _identifiability(jac: np.ndarray, res: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Singular values of the Jacobian, standard deviation of u = ln(x) (a relative one of x) from the
    residual scatter, and the parameters' correlation; a direction below :data:`RANK_TOLERANCE` has an
    infinite deviation."""
    m, p = jac.shape
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    keep = s > RANK_TOLERANCE * s[0] if len(s) and s[0] > 0 else np.zeros(len(s), dtype=bool)
    sigma2 = float(res @ res) / max(m - p, 1)
    # covariance along the determined directions; a key with a share in an undetermined one has none
    inv = np.where(keep, 1.0 / np.maximum(s, 1e-150) ** 2, 0.0)
    cov = (vt.T * inv) @ vt * sigma2
    std = np.sqrt(np.diag(cov))
    if not keep.all():
        std = np.where(np.abs(vt[~keep]).max(axis=0) > 1e-6, np.inf, std)
    # correlation from the normal matrix's inverse, an exactly undetermined direction floored at round-off
    full = (vt.T / np.maximum(s, max(1e-12 * s[0], 1e-150)) ** 2) @ vt
    d = np.sqrt(np.abs(np.diag(full)))
    corr = full / np.outer(d, d)
    return s, std, corr


def updated_model_text(text: str, values: dict[str, float]) -> str:
    """The model file's text with the keys of ``values`` set, comments and layout kept.

    Every value is replaced where it stands (also inside an inline table), found by trying each
    occurrence of the key and keeping the one whose parse gives exactly the wanted model; a key the
    file leaves out is added under its table's header, or as a new table at the end (a predefined
    material). A file where neither works is written anew from its parsed data, with a note that its
    comments were not kept.

    Examples
    --------
    >>> t = '[housing]\\nbox = { size = [1, 1, 1], wall_thickness = 0.008 }  # walls\\n'
    >>> print(updated_model_text(t, {"housing.box.wall_thickness": 0.0085}), end="")
    [housing]
    box = { size = [1, 1, 1], wall_thickness = 0.0085 }  # walls
    >>> print(updated_model_text(t, {"materials.aluminium.density": 2650.0}), end="")
    [housing]
    box = { size = [1, 1, 1], wall_thickness = 0.008 }  # walls
    <BLANKLINE>
    [materials.aluminium]
    youngs_modulus = 7e+10
    poisson_ratio = 0.33
    density = 2650.0
    """
    from .variation import dumps_toml

    data = tomllib.loads(text)
    # the text carries six significant digits: the wanted model is the one with the printed values
    values = {k: float(_float_text(v)) for k, v in values.items()}
    for path, value in values.items():
        target = set_value(data, path, value)
        new = _substitute(text, path, value, target)
        if new is None:
            return "# comments of the original file were not kept: a key could not be placed in its text\n" + (
                dumps_toml(_all_set(data, values))
            )
        text, data = new, target
    return text


def _all_set(data: dict, values: dict[str, float]) -> dict:
    for path, value in values.items():
        data = set_value(data, path, value)
    return data


_NUMBER = re.compile(r"[+-]?(?:inf|nan|[0-9][0-9_]*(?:\.[0-9_]+)?(?:[eE][+-]?[0-9_]+)?)")


def _float_text(v: float) -> str:
    s = f"{v:.6g}"
    return s if any(c in s for c in ".en") else s + ".0"


def _parses_to(text: str, target: dict) -> bool:
    try:
        return tomllib.loads(text) == target
    except tomllib.TOMLDecodeError:
        return False


def _substitute(text: str, path: str, value: float, target: dict) -> str | None:
    key = path.rsplit(".", 1)[-1]
    for m in re.finditer(rf"(?<![\w\"'-]){re.escape(key)}\s*=\s*", text):
        v = _NUMBER.match(text, m.end())
        if v is None:
            continue
        candidate = text[: v.start()] + _float_text(value) + text[v.end() :]
        if _parses_to(candidate, target):
            return candidate
    # absent from the file: under the table's header, or a new table at the end
    table = path.rsplit(".", 1)[0]
    header = re.search(rf"^\s*\[{re.escape(table)}\]\s*(#.*)?$", text, flags=re.M)
    if header is not None:
        candidate = text[: header.end()] + f"\n{key} = {_float_text(value)}" + text[header.end() :]
        if _parses_to(candidate, target):
            return candidate
    node: Any = target
    for k in table.split("."):
        node = node.get(k) if isinstance(node, dict) else None
    if isinstance(node, dict) and all(isinstance(x, (int, float)) for x in node.values()):
        body = "\n".join(f"{k} = {_float_text(float(x))}" for k, x in node.items())
        candidate = text.rstrip("\n") + f"\n\n[{table}]\n{body}\n"
        if _parses_to(candidate, target):
            return candidate
    return None
