"""Running a sweep's tasks on Dask (:func:`run_dask`, called by :func:`simcat.app.sweep.run_sweep`)
and the local cluster it starts (:func:`local_cluster`).

The workers of :func:`local_cluster` run with glibc's default allocator settings: Dask's
nannies set ``MALLOC_TRIM_THRESHOLD_`` in their workers (``distributed.nanny.pre-spawn-environ``),
which fixes glibc's mmap threshold at 128 KiB, so that each of a task's large arrays (records
of ~10 MB) is mapped, faulted in page by page and unmapped again: a task ran 1.8x slower on
such a worker than in the submitting process (docs/sweeps.md, "Speed"). They run without
Dask's statistical profiler and with its loop's diagnostics woken less often
(:data:`WORKER_CONFIG`): CPU time the worker's own threads took beside its task's.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
import traceback
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..post.sweeps import SweepSpec, SweepTask
    from .sweep import SweepModel, TaskResult

WORKER_UNSET_ENVIRON: tuple[str, ...] = ("MALLOC_TRIM_THRESHOLD_",)
"""Variables of Dask's ``distributed.nanny.pre-spawn-environ`` that :func:`local_cluster` does
not set in its workers. ``MALLOC_TRIM_THRESHOLD_`` (65536 by default) fixes glibc's mmap
threshold at 128 KiB: every array above it (a task's records are ~10 MB) is then mapped and
unmapped each time, and its pages faulted in again, which made a task 1.8x slower on a worker
than in this process."""


WORKER_CONFIG: dict[str, Any] = {"distributed.worker.profile.enabled": False,
                                 "distributed.admin.tick.interval": "1s",
                                 "distributed.admin.system-monitor.interval": "5s"}
"""Dask settings of :func:`local_cluster`'s workers: no statistical profiler, and its event
loop's diagnostics woken less often (the tick that measures the loop's latency, 20 ms by
default, and the system monitor's CPU and memory samples, 500 ms: neither limits nor schedules
anything; the memory limits keep their own monitor). Dask's profiler samples the task's stack
every 10 ms from a thread of its own: a worker's process spent 0.09 s of CPU beside its task's
thread on a 0.68-s task, CPU that two workers on two cores take from their tasks; without it
0.04 s; with the tick and the monitor slowed too, 0.05 s against 0.16 s in a noisier run
(process against thread CPU time of a task, one worker, a shared machine at load 7-12;
docs/sweeps.md)."""


def local_cluster(workers: int, **kwargs: Any) -> Any:
    """A ``distributed.LocalCluster`` of ``workers`` single-threaded worker processes, started
    with glibc's default memory allocator settings (:data:`WORKER_UNSET_ENVIRON` unset in
    their environment, whether Dask's config or this process's environment sets them) and
    without Dask's statistical profiler, its loop's diagnostics woken less often
    (:data:`WORKER_CONFIG`).

    Parameters
    ----------
    workers : int
        Worker processes (>= 1).
    **kwargs
        Passed on to ``LocalCluster`` (default: no dashboard, the cluster's logs silenced).

    Returns
    -------
    distributed.LocalCluster
    """
    import dask
    from distributed import LocalCluster

    options = {"dashboard_address": None, "silence_logs": logging.CRITICAL, **kwargs}
    # the nannies take the variables from Dask's config when they are made (None: not set)
    # and the workers inherit this process's environment when they are spawned (a nanny
    # started here before has put Dask's values in it): neither, while the workers start
    unset: dict[str, Any] = {f"distributed.nanny.pre-spawn-environ.{k}": None
                             for k in WORKER_UNSET_ENVIRON}
    unset.update(WORKER_CONFIG)
    saved = {k: os.environ.pop(k) for k in WORKER_UNSET_ENVIRON if k in os.environ}
    try:
        with dask.config.set(unset):
            return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                **options)
    finally:
        os.environ.update(saved)


def run_dask(models: dict[str, SweepModel], spec: SweepSpec, todo: Sequence[SweepTask],
             runner: Callable[..., TaskResult], finished: Callable[..., None],
             failed: Callable[..., None], progress: Callable[[int, int], None] | None, *,
             workers: int, scheduler: str | None, client: Any) -> None:
    """Run ``todo`` on Dask: ``client`` as it is, else a client of ``scheduler``, else a
    :func:`local_cluster` of ``workers``.

    Each variant's model is scattered to every worker once (the tasks get its future);
    ``finished(task, result)`` or ``failed(task, exc, traceback)`` as each task ends, then
    ``progress(done, total)``.
    """
    from distributed import Client, as_completed

    with contextlib.ExitStack() as stack:
        if client is None:
            if scheduler is not None:
                client = stack.enter_context(Client(scheduler))
            else:
                cluster = stack.enter_context(local_cluster(workers))
                client = stack.enter_context(Client(cluster))
        # each model once to every worker; the tasks get its future
        shipped = {v: client.scatter(m, broadcast=True, hash=False) for v, m in models.items()}
        futures = {}
        for task in todo:
            fut = client.submit(runner, shipped[task.variant], task, spec.sea(task), pure=False,
                                key=f"simcat-sweep-{spec.name}-{task.label}-{time.monotonic_ns()}")
            futures[fut] = task
        n = 0
        try:
            for fut in as_completed(futures):
                task = futures[fut]
                if fut.status == "error":
                    exc = fut.exception()
                    tb = "".join(traceback.format_tb(fut.traceback())) if fut.traceback() else ""
                    failed(task, exc, tb)
                else:
                    finished(task, fut.result())
                n += 1
                if progress is not None:
                    progress(n, len(todo))
        finally:
            client.cancel(list(futures))
