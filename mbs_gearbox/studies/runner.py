"""Run a study on a Dask cluster: one MCAP per point, an index kept up to date, resumable.

Without a scheduler address a :class:`distributed.LocalCluster` is started with one worker
process per core and one thread per worker (Exudyn releases the GIL rarely and multithreading
did not pay on this machine). With an address, the study connects to that scheduler.

Each distinct model variant first gets a *prepare* task that checks the variant's parts once and
builds its reduced flexible housing into the on-disk cache shared by all workers; the points of
that variant depend on it, so they load the body instead of rebuilding it. A point that raises is recorded as failed
with its error and the others go on; a point whose worker dies is re-run elsewhere (Dask
reschedules it, and ``retries`` more times after that); a point lost only because it waited on a
worker that another point crashed is submitted again. Running the same study again skips every
point whose MCAP is complete and whose index entry says ``ok``.

Files in the output folder: ``<point id>.mcap`` per point, ``index.json`` and ``index.csv``
(rewritten atomically after every finished point), ``study.json`` (the study as run).
"""

from __future__ import annotations

import csv
import io
import json
import os
import socket
import sys
import tempfile
import time
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..model import GearboxModel, ModelError
from .results import is_complete, key_results, unit_of
from .spec import StudyPoint, StudySpec
from .variation import variant_model

INDEX_JSON = "index.json"
INDEX_CSV = "index.csv"
RETRIES = 2
MAX_RESUBMITS = 3
"""Times a point lost with a crashing worker before it started is submitted again."""
_CACHE_ENV = "MBS_GEARBOX_CACHE"

PointFunction = Callable[..., Any]
"""``f(model, point, output, *, duration, rigid_housing, time_step) -> result`` writing ``output``."""


def simulate_point(
    model: GearboxModel,
    point: StudyPoint,
    output: Path,
    *,
    duration: float | None = None,
    rigid_housing: bool = False,
    time_step: float | None = None,
) -> Any:
    """Default point function: the Exudyn simulator of :mod:`mbs_gearbox.simulate.operating_point`."""
    from ..simulate.operating_point import run_operating_point, run_runup

    if point.kind == "runup":
        r = point.runup
        return run_runup(
            model,
            from_rpm=r.from_rpm,
            to_rpm=r.to_rpm,
            ramp_time=r.ramp_time,
            torque=r.torque,
            output=output,
            rigid_housing=rigid_housing,
            time_step=time_step,
            progress=False,
        )
    return run_operating_point(
        model,
        speed_rpm=point.speed_rpm,
        torque=point.torque,
        duration=duration,
        output=output,
        rigid_housing=rigid_housing,
        time_step=time_step,
        progress=False,
    )


def warm_caches(model: GearboxModel, rigid_housing: bool) -> dict[str, Any]:
    """Default prepare function, once per model variant before its points.

    Derives the parts (mesh tables; a geometric inconsistency fails here once for the variant) and,
    for a flexible housing (box, shell, imported FE or STEP), meshes or imports and reduces it into the shared
    on-disk cache exactly as :func:`mbs_gearbox.mbs.housing.add_flexible_housing` asks for it, so the points load
    the reduced body instead of rebuilding it. Bearing stiffness maps depend on the static state of a point's load;
    they are cached on disk by bearing and map box (:func:`mbs_gearbox.parts.bearings.generated_map`), so the
    first point of a load tabulates them and the others read them.
    """
    from ..parts import derive

    parts = derive(model)
    info: dict[str, Any] = {"pairs": [p.name for p in parts.pairs], "warnings": list(parts.warnings)}
    h = model.housing
    if not rigid_housing and h.flexible:
        from ..parts.frame import model_frame
        from ..parts.housing import reduced_housing

        _, _, body, hit = reduced_housing(model, model_frame(model))
        info.update(housing_cache_hit=hit, housing_modes=int(body.n_modes))
    return info


def _prepare_task(
    model: GearboxModel, rigid_housing: bool, cache_dir: str, prepare_function: Callable[[GearboxModel, bool], Any]
) -> dict[str, Any]:
    """Prepare one variant on a worker; a failure is returned (not raised) so that Dask does not
    retry a deterministic error, and the variant's points report it."""
    os.environ[_CACHE_ENV] = cache_dir
    t0 = time.perf_counter()
    try:
        info = prepare_function(model, rigid_housing)
    except Exception as exc:  # noqa: BLE001 - reported by every point of the variant
        return {"wall_time_s": time.perf_counter() - t0, "error": f"{type(exc).__name__}: {exc}"}
    return {"wall_time_s": time.perf_counter() - t0, "info": info}


def _sidecar(out_dir: Path, point_id: str, token: str) -> Path:
    return out_dir / f".{point_id}.{token}.row.json"


def _started(out_dir: Path, point_id: str, token: str) -> Path:
    return out_dir / f".{point_id}.{token}.started"


def _point_task(
    point: StudyPoint,
    model: GearboxModel,
    output_dir: str,
    options: dict[str, Any],
    cache_dir: str,
    point_function: PointFunction,
    prepared: Any = None,
    token: str = "",
) -> dict[str, Any]:
    """Run one point on a worker; never raises for a failure of the point itself.

    The row is also written next to the MCAP (``.<id>.<token>.row.json``): a worker that dies after
    finishing a point takes the returned row with it, the file stays.
    """
    if token:
        # Marks that this attempt started: a point lost with a worker without this mark only waited
        # in that worker's queue and is innocent of the crash (see run_study).
        with open(_started(Path(output_dir), point.id, token), "a") as f:
            f.write(f"{os.getpid()}\n")
    row = _run_point(point, model, Path(output_dir), options, cache_dir, point_function, prepared)
    if token:
        _atomic_write(_sidecar(Path(output_dir), point.id, token), json.dumps(row, default=str))
    return row


def _run_point(
    point: StudyPoint,
    model: GearboxModel,
    out_dir: Path,
    options: dict[str, Any],
    cache_dir: str,
    point_function: PointFunction,
    prepared: Any,
) -> dict[str, Any]:
    if prepared and prepared.get("error"):
        return {
            "status": "failed",
            "error": f"preparing the model variant failed: {prepared['error']}",
            "results": {},
            "wall_time_s": 0.0,
            "cpu_time_s": 0.0,
        }
    os.environ[_CACHE_ENV] = cache_dir
    final = out_dir / f"{point.id}.mcap"
    # A unique temporary name per attempt: an orphaned attempt of an interrupted study and the
    # attempt of its re-run never write the same file; the rename makes a complete MCAP appear whole.
    tmp = out_dir / f".{point.id}.{uuid.uuid4().hex[:8]}.partial.mcap"
    row: dict[str, Any] = {"worker": f"{socket.gethostname()}:{os.getpid()}"}
    t0, cpu0 = time.perf_counter(), time.process_time()
    try:
        point_function(model, point, tmp, **options)
        os.replace(tmp, final)
        row["simulation_time_s"] = time.perf_counter() - t0
        try:
            row["results"] = key_results(final)
            row["status"], row["error"] = "ok", ""
        except Exception as exc:  # noqa: BLE001 - any analysis failure is reported in the index
            row["results"], row["status"] = {}, "failed"
            row["error"] = f"key results of {final.name}: {type(exc).__name__}: {exc}"
    except Exception as exc:  # noqa: BLE001 - any simulation failure is reported in the index
        row.update(
            status="failed", error=f"{type(exc).__name__}: {exc}", results={}, traceback=traceback.format_exc(limit=8)
        )
        if tmp.exists():
            # what the simulator flushed before failing, kept for diagnosis (never counted complete)
            failed = out_dir / f"{point.id}.failed.mcap"
            os.replace(tmp, failed)
            row["failed_mcap"] = failed.name
    row["wall_time_s"] = time.perf_counter() - t0
    # CPU time of the worker process: below the wall time when the core is shared with others
    row["cpu_time_s"] = time.process_time() - cpu0
    return row


@dataclass
class StudyResult:
    """Outcome of :func:`run_study`.

    Attributes
    ----------
    output : Path
        The study folder.
    rows : list of dict
        Index entries in study order (see ``docs/studies.md``).
    wall_time : float
        Wall time of this run [s].
    skipped : list of str
        Point ids found complete and not run again.
    timings : dict of str to float
        ``cluster_start_s`` (starting or connecting to the cluster) and ``points_s`` (first
        submission to the last finished point) [s].
    """

    output: Path
    rows: list[dict[str, Any]]
    wall_time: float
    skipped: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] == "ok"]

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] == "failed"]

    def describe(self) -> str:
        lines = [
            f"study {self.output}: {len(self.ok)} ok, {len(self.failed)} failed, "
            f"{len(self.skipped)} skipped as already complete, {self.wall_time:.1f} s"
        ]
        lines += [f"  failed {r['id']}: {r['error'].splitlines()[0] if r['error'] else ''}" for r in self.failed]
        lines.append(f"  index: {self.output / INDEX_CSV}")
        return "\n".join(lines)


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _variation_text(variation: tuple[tuple[str, Any], ...]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in variation) or "(the model as it is)"


def _row(point: StudyPoint) -> dict[str, Any]:
    return {
        "id": point.id,
        "kind": point.kind,
        "variant": point.variant_id,
        "parameters": point.parameters,
        "mcap": f"{point.id}.mcap",
        "status": "pending",
        "error": "",
        "wall_time_s": None,
        "results": {},
    }


def write_index(out_dir: Path, spec: StudySpec, rows: list[dict[str, Any]]) -> None:
    """Write ``index.json`` and ``index.csv`` atomically (each to a temporary file, then renamed)."""
    result_keys = sorted({k for r in rows for k in r.get("results", {})})
    param_keys = list(dict.fromkeys(k for r in rows for k in r["parameters"]))
    doc = {
        "study": spec.as_dict(),
        "units": {
            "speed_rpm": "rpm",
            "torque": "N m",
            "from_rpm": "rpm",
            "to_rpm": "rpm",
            "ramp_time": "s",
            "wall_time_s": "s",
            **{k: unit_of(k) for k in result_keys},
        },
        "points": rows,
    }
    _atomic_write(out_dir / INDEX_JSON, json.dumps(doc, indent=1, default=str))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(
        ["id", "status", "error", "wall_time_s", "mcap"] + param_keys + [f"{k} [{unit_of(k)}]" for k in result_keys]
    )
    for r in rows:
        err = r["error"].replace("\n", " | ") if r["error"] else ""
        w.writerow(
            [r["id"], r["status"], err, "" if r["wall_time_s"] is None else f"{r['wall_time_s']:.3f}", r["mcap"]]
            + [r["parameters"].get(k, "") for k in param_keys]
            + [repr(r["results"][k]) if k in r["results"] else "" for k in result_keys]
        )
    _atomic_write(out_dir / INDEX_CSV, buf.getvalue())


def read_index(out_dir: str | Path) -> dict[str, dict[str, Any]]:
    """Entries of ``index.json`` by point id (empty if there is none or it is unreadable)."""
    try:
        doc = json.loads((Path(out_dir) / INDEX_JSON).read_text())
        return {r["id"]: r for r in doc["points"]}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _shared_cache_dir() -> str:
    """The reduced-body cache all workers use: :func:`mbs_gearbox.flex.cache.cache_dir` as the
    caller sees it (``$MBS_GEARBOX_CACHE`` or ``~/.cache/mbs_gearbox``), made absolute and set on
    every worker, so all workers of one machine share it; on a multi-machine cluster point
    ``MBS_GEARBOX_CACHE`` at a shared file system."""
    from ..flex.cache import cache_dir

    return str(cache_dir().expanduser().resolve())


def dask_client(scheduler: str | None = None, n_workers: int | None = None) -> tuple[Any, Callable[[], None]]:
    """A Dask client and the function that closes it (and the cluster it started).

    With ``scheduler`` (``tcp://host:8786``) the client connects to it and waits until ``n_workers`` workers are
    connected (when given); without, a :class:`distributed.LocalCluster` of ``n_workers`` processes (default one
    per core) with one thread each is started.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        if n_workers:
            client.wait_for_workers(n_workers, timeout=120)
        return client, client.close
    cluster = LocalCluster(
        n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = Client(cluster)

    def close() -> None:
        client.close()
        cluster.close()

    return client, close


def run_study(
    spec: StudySpec,
    scheduler: str | None = None,
    n_workers: int | None = None,
    point_function: PointFunction | None = None,
    prepare_function: Callable[[GearboxModel, bool], Any] | None = None,
    retries: int = RETRIES,
    progress: bool = True,
) -> StudyResult:
    """Run every point of ``spec`` that is not complete yet.

    Parameters
    ----------
    spec : StudySpec
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``). Without it a local cluster of
        ``n_workers`` processes (default: the number of cores) is started and stopped.
    n_workers : int, optional
        Local cluster size; with ``scheduler``, wait until that many workers are connected.
    point_function : callable, optional
        ``f(model, point, output, *, duration, rigid_housing, time_step)`` writing the MCAP
        ``output``; default :func:`simulate_point` (the Exudyn simulator). Must be importable by
        the workers.
    prepare_function : callable, optional
        ``g(model, rigid_housing)`` run once per model variant before its points; default
        :func:`warm_caches`.
    retries : int
        Extra attempts of a task whose worker was lost beyond Dask's own rescheduling.
    progress : bool
        Print one line per finished point to stderr.

    Returns
    -------
    StudyResult
    """
    from distributed import as_completed

    t_start = time.perf_counter()
    point_function = point_function or simulate_point
    prepare_function = prepare_function or warm_caches
    out_dir = Path(spec.output).resolve()  # workers may run in another directory
    out_dir.mkdir(parents=True, exist_ok=True)
    _atomic_write(out_dir / "study.json", json.dumps(spec.as_dict(), indent=1))
    points = spec.points()
    previous = read_index(out_dir)
    rows = {p.id: _row(p) for p in points}
    skipped = []
    for p in points:
        old = previous.get(p.id)
        if old and old.get("status") == "ok" and is_complete(out_dir / f"{p.id}.mcap"):
            rows[p.id] = old
            skipped.append(p.id)
    todo = [p for p in points if p.id not in skipped]
    order = [p.id for p in points]

    def flush() -> None:
        write_index(out_dir, spec, [rows[i] for i in order])

    # Variants are built and validated here: an invalid variant fails its points at once with the
    # loader's message, and the workers receive the validated model (no model file needed there).
    models: dict[str, GearboxModel] = {}
    for p in todo:
        if p.variant_id in models or rows[p.id]["status"] == "failed":
            continue
        try:
            models[p.variant_id] = variant_model(spec.model, p.variation)
        except (ModelError, ValueError, OSError) as exc:
            for q in todo:
                if q.variant_id == p.variant_id:
                    rows[q.id].update(
                        status="failed",
                        wall_time_s=0.0,
                        error=f"variant {_variation_text(p.variation)}: {type(exc).__name__}: {exc}",
                    )
    todo = [p for p in todo if p.variant_id in models]
    flush()
    if not todo:
        return StudyResult(out_dir, [rows[i] for i in order], time.perf_counter() - t_start, skipped)

    cache_dir = _shared_cache_dir()
    options = {"duration": spec.duration, "rigid_housing": spec.rigid_housing, "time_step": spec.time_step}
    t_cluster = time.perf_counter()
    client, close = dask_client(scheduler, n_workers)
    timings = {"cluster_start_s": time.perf_counter() - t_cluster}
    t_points = time.perf_counter()
    try:
        prepared = {
            vid: client.submit(
                _prepare_task,
                m,
                spec.rigid_housing,
                cache_dir,
                prepare_function,
                key=f"prepare-{vid}-{uuid.uuid4().hex[:8]}",
                retries=retries,
                priority=10,
            )
            for vid, m in models.items()
        }
        tokens: dict[str, str] = {}
        resubmitted: dict[str, int] = {}

        def submit(p: StudyPoint):
            tokens[p.id] = uuid.uuid4().hex[:8]
            return client.submit(
                _point_task,
                p,
                models[p.variant_id],
                str(out_dir),
                options,
                cache_dir,
                point_function,
                prepared[p.variant_id],
                tokens[p.id],
                key=f"point-{p.id}-{tokens[p.id]}",
                retries=retries,
            )

        futures = {submit(p): p for p in todo}
        pending = as_completed(list(futures))
        for fut in pending:
            p = futures.pop(fut)
            side, started = _sidecar(out_dir, p.id, tokens[p.id]), _started(out_dir, p.id, tokens[p.id])
            if fut.status == "finished":
                rows[p.id].update(fut.result())
            elif side.exists():
                # Finished, but the worker holding the result died before it was fetched.
                rows[p.id].update(json.loads(side.read_text()))
            elif not started.exists() and resubmitted.get(p.id, 0) < MAX_RESUBMITS:
                # Lost with workers it only waited on (the scheduler counts queued tasks as running on
                # a worker that dies): it never started, so it did not crash them; submit it again.
                resubmitted[p.id] = resubmitted.get(p.id, 0) + 1
                fut.release()
                new = submit(p)
                futures[new] = p
                pending.add(new)
                continue
            else:
                # The tasks never raise: this point was running each time a worker died (KilledWorker).
                exc = fut.exception()
                n = len(started.read_text().split()) if started.exists() else 0
                rows[p.id].update(
                    status="failed",
                    wall_time_s=0.0,
                    error=f"{type(exc).__name__}: {exc} (the point had started {n} times)",
                )
            fut.release()  # forget the result: a later worker loss must not recompute the point
            flush()
            side.unlink(missing_ok=True)
            started.unlink(missing_ok=True)
            if progress:
                r = rows[p.id]
                print(
                    f"[{sum(rows[i]['status'] != 'pending' for i in order)}/{len(order)}] {p.id}: {r['status']}"
                    f" ({r['wall_time_s']:.1f} s){' ' + r['error'].splitlines()[0] if r['error'] else ''}",
                    file=sys.stderr,
                )
        timings["points_s"] = time.perf_counter() - t_points
    finally:
        close()
    return StudyResult(out_dir, [rows[i] for i in order], time.perf_counter() - t_start, skipped, timings)
