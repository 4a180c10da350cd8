"""Figures of a study from its index: key-result maps over speed and torque, sensitivities.

* :func:`map_figure`: one key result over the input-speed x output-torque grid (pcolormesh,
  one cell per point, colour bar with the unit; failed points crossed out).
* :func:`sensitivity_figure`: the change of one key result [%] with each varied parameter (one
  panel per parameter), against the model as it is (one-at-a-time) or the parameter's smallest
  value (factorial), for every group of points that differ only in that parameter, and their mean.
* :func:`study_figures`: the standard set written as PNGs in ``figures/`` next to the index.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend first: figures are written, not shown)
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .results import unit_of  # noqa: E402
from .variation import get_value, schema_field  # noqa: E402

_PARAM_KEYS = ("kind", "speed_rpm", "torque", "from_rpm", "to_rpm", "ramp_time")


def _variation_of(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row["parameters"].items() if k not in _PARAM_KEYS}


def _param_label(path: str) -> str:
    try:
        unit = schema_field(path).unit
    except ValueError:
        unit = "-"
    return f"{path} [{unit}]"


def map_figure(rows: list[dict[str, Any]], key: str, variant: str | None = None, title: str | None = None) -> Figure:
    """Map of key result ``key`` over speed [rpm] and torque [N m].

    Parameters
    ----------
    rows : list of dict
        Index entries (``index.json`` ``points``).
    key : str
        A key result (e.g. ``"mesh.mesh.force.h1"``).
    variant : str, optional
        Variant id to draw (default: the first variant in the index).
    title : str, optional
    """
    ops = [r for r in rows if r["kind"] == "operating_point"]
    if not ops:
        raise ValueError("map_figure: the study has no operating points")
    variant = variant or ops[0]["variant"]
    ops = [r for r in ops if r["variant"] == variant]
    speeds = sorted({r["parameters"]["speed_rpm"] for r in ops})
    torques = sorted({r["parameters"]["torque"] for r in ops})
    z = np.full((len(torques), len(speeds)), np.nan)
    failed = []
    for r in ops:
        i, j = torques.index(r["parameters"]["torque"]), speeds.index(r["parameters"]["speed_rpm"])
        if r["status"] == "ok" and key in r["results"]:
            z[i, j] = r["results"][key]
        elif r["status"] == "failed":
            failed.append((speeds[j], torques[i]))
    if np.all(np.isnan(z)):
        raise ValueError(f"map_figure: no point of variant {variant!r} has key result {key!r}")
    unit = unit_of(key)
    fig, ax = plt.subplots(figsize=(8.0, 5.5), layout="constrained")
    mesh = ax.pcolormesh(_edges(speeds), _edges(torques), np.ma.masked_invalid(z), cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=f"{key} [{unit}]")
    for (s, t), v in zip([(s, t) for t in torques for s in speeds], z.ravel()):
        if np.isfinite(v):
            ax.annotate(
                f"{v:.3g}", (s, t), ha="center", va="center", fontsize=8, color="k" if mesh.norm(v) > 0.6 else "w"
            )
    if failed:
        ax.plot(*zip(*failed), "rx", ms=12, mew=2, label="failed")
        ax.legend(loc="upper right")
    ax.set_xlabel("input speed [rpm]")
    ax.set_ylabel("output torque [N m]")
    var = _variation_of(ops[0])
    ax.set_title(title or f"{key} [{unit}]" + (f"\n{', '.join(f'{k} = {v}' for k, v in var.items())}" if var else ""))
    return fig


def _edges(values: list[float]) -> np.ndarray:
    """Cell edges around sorted centres (a single value gets a cell of +-5 %)."""
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        half = 0.05 * abs(v[0]) or 0.5
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _context(row: dict[str, Any], param: str) -> tuple:
    """Everything that defines a point except ``param``: points that differ only in it."""
    others = tuple(sorted((k, json.dumps(v)) for k, v in _variation_of(row).items() if k != param))
    return tuple(row["parameters"].get(k) for k in _PARAM_KEYS) + others


def sensitivity_figure(rows: list[dict[str, Any]], key: str, baseline: dict[str, Any] | None = None) -> Figure:
    """Relative change of key result ``key`` with each varied parameter (one panel each).

    For every group of points that differ only in the parameter (same speed, torque and other
    parameters) the change is taken against the model as it is (one-at-a-time studies) or
    against the parameter's smallest value (factorial studies), in percent; thin lines are the
    groups, the thick line their mean.

    Parameters
    ----------
    rows : list of dict
        Index entries.
    key : str
    baseline : dict, optional
        The model's own value of each parameter (key path -> value), drawn as a dotted line.
    """
    params = list(dict.fromkeys(k for r in rows for k in _variation_of(r)))
    if not params:
        raise ValueError("sensitivity_figure: the study varies no parameter")
    ok = [r for r in rows if r["status"] == "ok" and key in r["results"]]
    unit = unit_of(key)
    fig, axes = plt.subplots(
        1, len(params), figsize=(4.8 * len(params) + 1.0, 4.5), squeeze=False, layout="constrained"
    )
    for ax, p in zip(axes[0], params):
        groups: dict[tuple, dict[Any, float]] = {}
        refs: dict[tuple, float] = {}
        for r in ok:
            c = _context(r, p)
            if p in r["parameters"]:
                groups.setdefault(c, {})[r["parameters"][p]] = r["results"][key]
            elif not _variation_of(r):
                refs[c] = r["results"][key]
        if baseline and p in baseline:
            # The model as it is is the point of zero change at the model's own value.
            for c, g in groups.items():
                if c in refs:
                    g.setdefault(baseline[p], refs[c])
        xs = sorted({x for g in groups.values() for x in g})
        numeric = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in xs)
        pos = {x: (float(x) if numeric else float(i)) for i, x in enumerate(xs)}
        curves = []
        for c, g in groups.items():
            ref = refs.get(c, g[min(g)] if numeric else g[xs[0]] if xs[0] in g else None)
            if not ref:
                continue
            curve = np.array([100.0 * (g[x] / ref - 1.0) if x in g else np.nan for x in xs])
            curves.append(curve)
            ax.plot([pos[x] for x in xs], curve, "-", color="0.7", lw=0.8)
        if curves:
            ax.plot(
                [pos[x] for x in xs],
                np.nanmean(curves, axis=0),
                "o-",
                color="C0",
                lw=2.5,
                label=f"mean over {len(curves)} operating points / run-ups",
            )
        if baseline and p in baseline and numeric and isinstance(baseline[p], (int, float)):
            ax.axvline(float(baseline[p]), color="k", ls=":", lw=1, label="model's value")
        ax.axhline(0.0, color="k", lw=0.5)
        if not numeric:
            ax.set_xticks(list(pos.values()), [str(x) for x in xs])
        ax.set_xlabel(_param_label(p))
        ax.set_ylabel(f"change of {key} [%]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ref_text = "the model as it is" if any(not _variation_of(r) for r in ok) else "the smallest value"
    fig.suptitle(f"Sensitivity of {key} [{unit}]\nchange against {ref_text} at the same operating point")
    return fig


def default_keys(rows: list[dict[str, Any]]) -> list[str]:
    """Key results worth a figure: mesh force at the first mesh order of every pair (and its
    largest value along run-ups), the largest bearing-force RMS, and the ERP level at the mesh
    order if present."""
    keys = sorted({k for r in rows for k in r.get("results", {})})
    return (
        [k for k in keys if k.startswith("mesh.") and k.endswith((".force.h1", ".force.h1_max"))]
        + [k for k in keys if k == "bearing_force_rms_max"]
        + [k for k in keys if k.startswith("erp.") and k.endswith("h1_level")]
    )


def study_figures(study_dir: str | Path, keys: list[str] | None = None, max_variants: int = 4) -> list[Path]:
    """Write the map of each key per variant (at most ``max_variants``) and, if parameters vary, the
    sensitivity of each key, as PNGs in ``study_dir/figures``; returns the paths."""
    study_dir = Path(study_dir)
    doc = json.loads((study_dir / "index.json").read_text())
    rows = doc["points"]
    keys = keys or default_keys(rows)
    out_dir = study_dir / "figures"
    out_dir.mkdir(exist_ok=True)
    paths = []
    variants = list(dict.fromkeys(r["variant"] for r in rows if r["kind"] == "operating_point"))
    for key in keys:
        for v in variants[:max_variants]:
            try:
                fig = map_figure(rows, key, v)
            except ValueError:
                continue  # this variant has no result for the key (all its points failed)
            paths.append(out_dir / f"map_{key}_{v}.png")
            fig.savefig(paths[-1], dpi=120)
            plt.close(fig)
        if any(_variation_of(r) for r in rows):
            baseline = None
            model = Path(doc["study"]["model"])
            if model.is_file():
                data = tomllib.loads(model.read_text())
                baseline = {p: get_value(data, p) for p in doc["study"]["variations"]}
            fig = sensitivity_figure(rows, key, baseline)
            paths.append(out_dir / f"sensitivity_{key}.png")
            fig.savefig(paths[-1], dpi=120)
            plt.close(fig)
    return paths
