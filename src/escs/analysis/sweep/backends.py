"""Where chunks run: here, in a process pool, or on Dask."""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from escs._runtime import interrupts_held, start_helpers, stop_pool, worker_init
from escs._validation import (
    InputError,
    RunError,
    shown,
)
from escs.analysis.sweep.chunks import _part, write_chunk
from escs.analysis.sweep.grid import Backend
from escs.analysis.sweep.job import Job

__all__ = ["SweepError"]


_RETRIES = 2
"""Times a broken process pool is rebuilt before the sweep gives up."""


class SweepError(RunError):
    """A sweep that could not finish; what it wrote is complete."""


def _died(what: str, retries: int) -> SweepError:
    return SweepError(
        f"sweep stopped: {what} died {retries + 1} times (killed, or out of memory); the "
        "parts already written are complete; run the same command again to resume"
    )


def _run_processes(
    study: Job,
    directory: Path,
    todo: list[int],
    workers: int | None,
    tick: Callable[[], None],
) -> int:
    """Run chunks in a process pool, rebuilt when a worker dies."""
    # "spawn": a fresh interpreter per worker, whatever threads this process runs.
    context = multiprocessing.get_context("spawn")
    start_helpers(fork_server=False)
    pending = set(todo)
    for retries in range(_RETRIES + 1):
        pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=context,
            initializer=worker_init,
            initargs=(os.getpid(),),
        )
        try:
            with interrupts_held():  # workers start on submit
                futures = {
                    pool.submit(write_chunk, study.piece(i), i, str(directory)): i
                    for i in sorted(pending)
                }
            for future in as_completed(futures):
                future.result()
                pending.discard(futures[future])
                tick()
        except BrokenProcessPool:
            stop_pool(pool)
            for index in sorted(pending):  # finished, but not yet seen
                if _part(directory, index).exists():
                    pending.discard(index)
                    tick()
            continue
        except BaseException:
            stop_pool(pool)
            raise
        pool.shutdown(wait=True)
        return retries
    raise _died("a worker process", _RETRIES)


def _connect(scheduler: str | None, local_cluster: int | None) -> tuple[Any, Any]:
    """A Dask client, and the local cluster it started, if any."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler is None:
        # Workers fork from a fork server started with Ctrl-C ignored, and
        # inherit that (restarted workers too), so that only this process
        # answers Ctrl-C; they end with this process (Dask watches the parent
        # through a pipe).  The server imports nothing heavy: forking it is
        # safe although the batch evaluator runs threads.
        start_helpers(fork_server=True)
        with (
            interrupts_held(),  # a Ctrl-C now arrives once the cluster is whole
            dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}),
        ):
            cluster = LocalCluster(
                n_workers=local_cluster or 2,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # a free port: never clashes, never warns
                silence_logs=logging.CRITICAL,  # failures reach us as task errors
            )
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError, ValueError, TypeError) as error:
        reason = " ".join(str(error).split()) or type(error).__name__
        raise InputError(
            f"Invalid scheduler {shown(scheduler)}: cannot connect ({reason[:120]})."
        ) from None


def _close(connection: tuple[Any, Any]) -> None:
    client, cluster = connection
    with contextlib.suppress(Exception):
        if client is not None:
            client.close()
    with contextlib.suppress(Exception):
        if cluster is not None:
            cluster.close()


def _run_dask(
    study: Job, directory: Path, todo: list[int], client: Any, tick: Callable[[], None]
) -> int:
    """Run chunks on Dask (which retries a dead worker's tasks).

    Returns how many times a worker died while it ran chunks of this run,
    or held their results, from the scheduler's log.
    """
    from distributed import KilledWorker
    from distributed import as_completed as dask_completed

    tasks = client.map(
        write_chunk,
        [study.piece(i) for i in todo],
        todo,
        [str(directory)] * len(todo),
        pure=False,
    )
    try:
        for task in dask_completed(tasks):
            task.result()
            tick()
    except KilledWorker:
        raise _died("a Dask worker running one chunk", _RETRIES) from None
    keys = {task.key for task in tasks}
    return sum(
        1
        for _, event in client.get_events("all")
        if isinstance(event, dict)
        and event.get("action") == "remove-worker"
        and not event.get("expected")
        and keys & {*event.get("processing-tasks", ()), *event.get("lost-computed-tasks", ())}
    )


def _run_chunks(
    study: Job,
    directory: Path,
    todo: list[int],
    backend: Backend,
    workers: int | None,
    tick: Callable[[], None],
    connection: tuple[Any, Any],
) -> int:
    if not todo:
        return 0
    if backend == "local":
        for index in todo:
            write_chunk(study, index, str(directory))
            tick()
        return 0
    if backend == "processes":
        return _run_processes(study, directory, todo, workers, tick)
    return _run_dask(study, directory, todo, connection[0], tick)
