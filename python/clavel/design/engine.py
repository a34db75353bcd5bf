"""The Dask engine of design sweeps (docs/DESIGN.md, "The Dask engine").

:func:`run_sweep` screens a seeded Sobol sequence of designs over a problem's region on a
``distributed`` cluster: a :class:`distributed.LocalCluster` of ``workers`` processes by
default, or the scheduler at ``scheduler`` (``"tcp://host:8786"``) to run the same job on an
existing cluster. The designs are numbered 0..N-1 and cut into tasks of ``designs_per_task``
designs (each task a single call of the core's batch kernel, which releases the GIL: with the
defaults, 32768 designs x 1000 points, 3e7 point evaluations, about a second of work per core, so the scheduler's overhead of a
few milliseconds per task is lost in it). Results stream to a Parquet dataset (a directory of
one file per task, written by the client as tasks finish, each file written under a temporary
name and renamed, so an interrupted run leaves only whole files); the dataset holds every
design's id, variables and metrics. Running the same job again on the same output resumes it:
the tasks whose files exist are skipped. A ``job.json`` beside the files records the job (the
problem's name, the region, the bounds, the seed, the count) and a different job on the same
directory is refused.

The workers are started without re-running the calling script (a script calling
:func:`run_sweep` needs no ``if __name__ == "__main__":`` guard): while the cluster starts, the
main module's file name is hidden from ``multiprocessing``'s spawn, so the new processes start
from a clean interpreter.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import pathlib
import sys
import time
from dataclasses import asdict
from typing import Any, Callable, Iterator, Optional, Union

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from .objectives import SCREEN_COLUMNS, region_points, screen
from .problem import VARIABLES, Problem

__all__ = ["run_sweep", "read_results", "same_results", "sweep_designs", "screen_task", "JobMismatchError"]

F64 = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
Progress = Callable[[int, int], None]


class JobMismatchError(InputError):
    """The output directory holds the results of another job."""


def sweep_designs(problem: Problem, n: int, seed: int) -> F64:
    """The job's designs (n, 4): the first n points of a scrambled Sobol sequence (seeded) over
    the free variables' bounds, the fixed ones at their values."""
    from scipy.stats import qmc
    lo, hi, free = problem.lower, problem.upper, problem.free
    x = np.tile(lo, (n, 1))
    if len(free):
        m = 1 << max(1, (n - 1).bit_length())  # Sobol points come in powers of 2: the first n of them
        u = qmc.Sobol(len(free), scramble=True, seed=seed).random(m)[:n]
        x[:, free] = lo[free] + (hi[free] - lo[free]) * u
    return x


def screen_task(problem: Problem, designs: F64, points: F64, threads: int) -> dict[str, NDArray[Any]]:
    """One task, run on a worker: the screening of ``designs`` (D, 4) over ``points``, on
    ``threads`` of the core's threads; the metric columns (:data:`SCREEN_COLUMNS`, D values
    each). The client, which has the designs, adds their ids and variables (:func:`_columns`),
    so that a task ships back only what it computed."""
    import clavel
    clavel.set_num_threads(threads)
    m = screen(problem, designs, points)
    return {name: m[name] for name in SCREEN_COLUMNS}


def _columns(designs: F64, first_id: int, metrics: dict[str, NDArray[Any]]) -> dict[str, NDArray[Any]]:
    """The columns of one Parquet file: ``design_id``, the variables and the metrics."""
    cols: dict[str, NDArray[Any]] = {"design_id": np.arange(first_id, first_id + len(designs), dtype=np.int64)}
    for k, name in enumerate(VARIABLES):
        cols[name] = designs[:, k]
    cols.update(metrics)
    return cols


def _job(problem: Problem, n: int, seed: int, designs_per_task: int) -> dict[str, Any]:
    return {"kind": "sweep", "problem": problem.name, "region": asdict(problem.region),
            "lower": problem.lower.tolist(), "upper": problem.upper.tolist(), "leg_angles": list(problem.leg_angles),
            "limits": [problem.actuator, problem.elbow_cone, problem.platform_cone],
            "condition_max": problem.condition_max, "measure_min": problem.measure_min,
            "footprint_max": problem.footprint_max, "margin": problem.margin, "screen_points": problem.search.screen_points,
            "designs": n, "seed": seed, "designs_per_task": designs_per_task,
            "screen_precision": problem.search.screen_precision}


def _part(out: pathlib.Path, task: int) -> pathlib.Path:
    return out / f"part-{task:06d}.parquet"


#: The columns of few distinct values, dictionary-encoded in the Parquet files.
_DICTIONARY_COLUMNS = ("geometry_ok", "feasible")


def _write_part(out: pathlib.Path, task: int, cols: dict[str, NDArray[Any]]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    tmp = out / f".part-{task:06d}.parquet.tmp"
    # Dictionary encoding only for the 0/1 columns: on the metrics (distinct floats) it is tried,
    # found useless and dropped, which took two thirds of the client's time per task.
    pq.write_table(pa.table(cols), tmp, use_dictionary=list(_DICTIONARY_COLUMNS))
    os.replace(tmp, _part(out, task))


@contextlib.contextmanager
def _no_main_reimport() -> Iterator[None]:
    """While this runs, processes that multiprocessing spawns do not re-run ``__main__``."""
    main = sys.modules.get("__main__")
    saved: dict[str, Any] = {}
    if main is not None:
        for attr in ("__file__", "__spec__"):
            if hasattr(main, attr):
                saved[attr] = getattr(main, attr)
        if "__file__" in saved:
            del main.__file__
        if "__spec__" in saved:
            main.__spec__ = None
    try:
        yield
    finally:
        if main is not None:
            for attr, value in saved.items():
                setattr(main, attr, value)


@contextlib.contextmanager
def _client(workers: Optional[int], scheduler: Optional[str], threads_per_worker: int) -> Iterator[Any]:
    import distributed
    # distributed's constructors are untyped: called through Any.
    Client: Any = distributed.Client
    LocalCluster: Any = distributed.LocalCluster
    if scheduler is not None:
        with Client(scheduler) as client:
            yield client
        return
    n = (os.cpu_count() or 1) if workers is None else workers
    with _no_main_reimport():
        cluster = LocalCluster(n_workers=n, threads_per_worker=threads_per_worker, processes=True,
                               dashboard_address=None, silence_logs=40)
    try:
        with Client(cluster) as client:
            yield client
    finally:
        cluster.close()


def run_sweep(problem: Problem, output: PathLike, *, designs: Optional[int] = None, seed: Optional[int] = None,
              workers: Optional[int] = None, scheduler: Optional[str] = None, threads_per_worker: int = 1,
              designs_per_task: Optional[int] = None, progress: Optional[Progress] = None) -> pathlib.Path:
    """Screens ``designs`` designs (default ``problem.search.designs``) of the seeded Sobol
    sequence (``seed``, default ``problem.search.seed``) on Dask and writes them to the Parquet
    dataset ``output`` (a directory, created; resumed when it holds part of the same job).
    ``workers`` local worker processes (default: one per CPU) of ``threads_per_worker`` core
    threads each, or the cluster at ``scheduler``. ``progress(done, total)`` after each task
    (counts of designs, the resumed ones included). Returns the dataset's path."""
    import distributed
    as_completed: Any = distributed.as_completed  # untyped
    n = problem.search.designs if designs is None else int(designs)
    s = problem.search.seed if seed is None else int(seed)
    per = problem.search.designs_per_task if designs_per_task is None else int(designs_per_task)
    if n < 1 or per < 1:
        raise InputError(f"designs and designs_per_task must be >= 1, got {n} and {per}")
    if workers is not None and workers < 1:
        raise InputError(f"workers must be >= 1, got {workers}")
    out = pathlib.Path(output)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: the output is a Parquet dataset (a directory); a file of that name exists")
    out.mkdir(parents=True, exist_ok=True)
    job = _job(problem, n, s, per)
    manifest = out / "job.json"
    if manifest.exists():
        old = json.loads(manifest.read_text())
        old.setdefault("screen_precision", "double")  # a run from before the option
        if old != json.loads(json.dumps(job)):
            diff = sorted(k for k in set(old) | set(job) if old.get(k) != json.loads(json.dumps(job)).get(k))
            raise JobMismatchError(f"{out} holds the results of another job (it differs in {', '.join(diff)}); "
                                   "name another output, or remove it to start again")
    else:
        manifest.write_text(json.dumps(job, indent=2) + "\n")
    tasks = math.ceil(n / per)
    todo = [t for t in range(tasks) if not _part(out, t).exists()]
    if not todo:
        if progress is not None:
            progress(n, n)
        return out
    x = sweep_designs(problem, n, s)
    points = region_points(problem.region.grown(problem.margin), problem.search.screen_points, problem.search.seed)
    with _client(workers, scheduler, threads_per_worker) as client:
        p_future = client.scatter(points, broadcast=True)
        prob_future = client.scatter(problem, broadcast=True)
        futures = {}
        for t in todo:
            lo, hi = t * per, min(n, (t + 1) * per)
            f = client.submit(screen_task, prob_future, x[lo:hi], p_future, threads_per_worker,
                              key=f"clavel-design-{t}-{time.monotonic_ns()}", pure=False)
            futures[f] = (t, lo, hi)
        finished = n - sum(hi - lo for _, lo, hi in futures.values())
        if progress is not None:
            progress(finished, n)
        for f in as_completed(futures):
            t, lo, hi = futures[f]
            _write_part(out, t, _columns(x[lo:hi], lo, f.result()))
            finished += hi - lo
            if progress is not None:
                progress(finished, n)
    return out


def read_results(output: PathLike) -> Any:
    """The dataset as one pyarrow Table, sorted by ``design_id``."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    out = pathlib.Path(output)
    parts = sorted(out.glob("part-*.parquet"))
    if not parts:
        raise InputError(f"{out}: no results (part-*.parquet) in it")
    table = pa.concat_tables([pq.read_table(p) for p in parts])
    return table.sort_by("design_id")


def same_results(a: Any, b: Any) -> bool:
    """Whether two result tables hold the same columns and values, bit for bit (NaN equal to NaN)."""
    if a.column_names != b.column_names or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name).to_numpy(), b.column(name).to_numpy()
        if x.dtype != y.dtype or not np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
            return False
    return True
