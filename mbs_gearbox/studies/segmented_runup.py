"""A run-up in time-parallel segments on the Dask cluster of the studies (:func:`.runner.dask_client`).

The plan, the segments and the join are :mod:`mbs_gearbox.simulate.segments`; this module runs the segments at
the same time, one task each, and joins them. The segment files ``<output stem>.segNN.mcap`` stay beside the
output until the join has succeeded. A segment whose worker is lost is run again (Dask ``retries``; it resumes
from its partial file, :func:`~mbs_gearbox.simulate.segments.run_segment`); ``resume`` runs only the segments
whose files are missing or not completed. One line per finished segment goes to stderr.
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..model import GearboxModel
from ..record import read_metadata
from ..record import topics as T
from ..simulate.operating_point import RunResult, RunupArgs
from ..simulate.segments import (
    SegmentJoin,
    SegmentPlan,
    plan_segments,
    run_segment,
    runup_records,
    segment_state,
)
from .runner import _CACHE_ENV, RETRIES, _prepare_task, _shared_cache_dir, dask_client, warm_caches


@dataclass
class SegmentedResult:
    """A joined segmented run-up.

    Attributes
    ----------
    run : RunResult
        The joined recording (its summary's ``notes`` hold the overlap rule and the join checks).
    plan : SegmentPlan
    ran : list of int
        The segments simulated now (the others were complete from before, ``resume``).
    segments : list of dict
        Per segment simulated now: ``index``, ``status``, ``wall_time_s`` (its task), ``simulated_time_s``,
        ``build_time_s`` (build and steady start), ``solver_wall_s`` (time integration), ``hold_s``, ``steps``.
    wall_time : float
        Of the whole call [s].
    timings : dict
        ``plan_s``, ``cluster_start_s``, ``segments_s``; ``join_s`` the join's own time (a segment is joined as soon as
        it and those before it are complete, while later ones run), ``join_after_segments_s`` what was left of it
        after the last segment.
    """

    run: RunResult
    plan: SegmentPlan
    ran: list[int]
    segments: list[dict] = field(default_factory=list)
    wall_time: float = 0.0
    timings: dict[str, float] = field(default_factory=dict)

    def describe(self) -> str:
        return (
            f"{len(self.plan.segments)} segments ({len(self.ran)} run now) joined in {self.wall_time:.1f} s wall; "
            + self.run.describe()
        )


def _segment_task(
    model: GearboxModel, plan: SegmentPlan, index: int, output: str, cache_dir: str, warm: Any = None, **options
) -> dict[str, Any]:
    """Run one segment on a worker (after ``warm``, the reduced housing in the shared cache); a failure of the
    segment is returned, not raised (Dask retries only a lost worker's segment, not a deterministic error)."""
    os.environ[_CACHE_ENV] = cache_dir
    t0 = time.perf_counter()
    try:
        r = run_segment(model, plan, index, Path(output), **options)
    except Exception as exc:  # noqa: BLE001 - reported with the segment, the join is not attempted
        return {
            "index": index,
            "status": f"failed: {type(exc).__name__}: {exc}",
            "error": traceback.format_exc(limit=4),
            "wall_time_s": time.perf_counter() - t0,
        }
    s = r.summary
    op = json.loads(read_metadata(r.output)[T.RUN_RECORD]["operating_point"])
    return {
        "index": index,
        "status": s.get("status", "?"),
        "wall_time_s": time.perf_counter() - t0,
        "simulated_time_s": s.get("simulated_time", 0.0),
        "build_time_s": s.get("build_time", 0.0),
        "solver_wall_s": s.get("wall_time", 0.0),
        "hold_s": op["hold"],
        "steps": s.get("steps", 0),
    }


def run_segmented_runup(
    model: GearboxModel,
    output: Path,
    segments: int,
    runup: RunupArgs | None = None,
    *,
    scheduler: str | None = None,
    n_workers: int | None = None,
    resume: bool = False,
    keep_segments: bool = False,
    overlap: float | None = None,
    retries: int = RETRIES,
    progress: bool = True,
) -> SegmentedResult:
    """Run the run-up ``runup`` (None: the model's first as it is) as ``segments`` segments at the same time and
    join them into ``output``.

    Parameters
    ----------
    scheduler, n_workers
        A Dask scheduler's address, or a local cluster of ``n_workers`` processes (default: one per segment, at
        most one per core), see :func:`.runner.dask_client`.
    resume : bool
        Keep the segment files that hold their segment completed and run only the others (a partial one from
        where it stopped).
    keep_segments : bool
        Keep the segment files after the join.
    overlap : float, optional
        The overlap [s] instead of the decay rule (:mod:`mbs_gearbox.simulate.segments`).
    retries : int
        Extra attempts of a segment whose worker was lost.

    Raises
    ------
    RuntimeError
        A segment did not complete (its file is kept; the message names it and why).
    """
    from distributed import as_completed

    t_start = time.perf_counter()
    output = Path(output).resolve()  # workers may run in another directory
    output.parent.mkdir(parents=True, exist_ok=True)
    runup = runup if runup is not None else RunupArgs()
    plan, prepared = plan_segments(model, segments, runup, overlap)
    timings = {"plan_s": time.perf_counter() - t_start}
    if progress:
        print(f"{segments} segments; {plan.overlap.describe()}", file=sys.stderr)
    paths = plan.segment_paths(output)
    state = [segment_state(paths[s.index], plan, s.index) if resume else "missing" for s in plan.segments]
    todo = [i for i, st in enumerate(state) if st != "completed"]
    for i in todo:
        if state[i] != "partial":  # a file of an earlier run or of another one: the segment starts over
            paths[i].unlink(missing_ok=True)
    rows: list[dict] = []
    t_last_done = 0.0  # when the last segment completed
    done = {i for i, st in enumerate(state) if st == "completed"}
    join: SegmentJoin | None = None

    def join_ready() -> None:
        """Join the segments that are complete in order (segment k while later ones still run); the whole
        run-up's records are computed when segment 0 is in, on the core its worker has left."""
        nonlocal join
        while (join.next if join else 0) in done:
            if join is None:
                t0 = time.perf_counter()
                records = runup_records(prepared, plan)
                join = SegmentJoin(plan, paths, output, prepared, records)
                timings["join_open_s"] = time.perf_counter() - t0
            join.add(join.next)

    try:
        if todo:
            t_cluster = time.perf_counter()
            client, close = dask_client(scheduler, n_workers or min(len(todo), os.cpu_count() or 1))
            timings["cluster_start_s"] = time.perf_counter() - t_cluster
            t_run = time.perf_counter()
            try:
                cache_dir = _shared_cache_dir()
                # the plan reduced the housing into this machine's cache; a remote cluster's workers fill theirs once
                warm = (
                    None
                    if scheduler is None
                    else client.submit(
                        _prepare_task, model, runup.rigid_housing, cache_dir, warm_caches, retries=retries
                    )
                )
                options = {"time_step": runup.time_step, "settle_tolerance": runup.settle_tolerance}
                futures = [
                    client.submit(
                        _segment_task,
                        model,
                        plan,
                        i,
                        str(paths[i]),
                        cache_dir,
                        warm,
                        retries=retries,
                        pure=False,
                        **options,
                    )
                    for i in todo
                ]
                for fut in as_completed(futures):
                    row = fut.result()
                    rows.append(row)
                    t_last_done = time.perf_counter()
                    if progress:
                        sim, wall = row.get("simulated_time_s", 0.0), row["wall_time_s"]
                        print(
                            f"[{len(rows)}/{len(todo)}] segment {row['index']}: {row['status']}, {sim:.4g} s "
                            f"simulated in {wall:.1f} s ({sim / wall if wall > 0 else 0.0:.3g} s/s)",
                            file=sys.stderr,
                        )
                    if row["status"] == "completed":
                        done.add(row["index"])
                        join_ready()
            finally:
                close()
            timings["segments_s"] = time.perf_counter() - t_run
        failed = [r for r in rows if r["status"] != "completed"]
        if failed:
            raise RuntimeError(
                "segments did not complete (their files are kept; rerun with --resume): "
                + "; ".join(f"segment {r['index']} ({paths[r['index']].name}): {r['status']}" for r in failed)
            )
        t_join = time.perf_counter()
        join_ready()
        run = join.close(wall_time=time.perf_counter() - t_start)
        timings["join_after_segments_s"] = time.perf_counter() - (t_last_done if rows else t_join)
        timings["join_s"] = join.wall
    except BaseException:
        if join is not None and not join.closed:
            join.close()
        raise
    if not keep_segments:
        for p in paths:
            p.unlink(missing_ok=True)
    return SegmentedResult(run, plan, sorted(r["index"] for r in rows), rows, time.perf_counter() - t_start, timings)
