"""A whole sweep: limits, the lock, the chunks to do, the summary."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from escs._io import write_json
from escs._validation import (
    InputError,
    available_cores,
    check_workers,
    require,
    shown,
)
from escs.analysis.sweep.backends import _close, _connect, _run_chunks
from escs.analysis.sweep.chunks import GridJob
from escs.analysis.sweep.grid import BACKENDS, Backend, SweepGrid
from escs.analysis.sweep.job import Job
from escs.analysis.sweep.readback import _summary
from escs.analysis.sweep.store import _SUMMARY, _locked, _prepare, _survey, _unwritable_is_input

__all__ = ["SweepResult", "run_job", "run_sweep"]


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    directory : pathlib.Path
        The dataset folder.
    rows : int
        Rows of the study.
    chunks : int
        Chunks of the study.
    computed : int
        Chunks computed by this run (the others were already there).
    summary : dict
        Decision shares and flip counts (also written to ``_summary.json``).
    repaired : dict of str to str
        Damaged part files found (computed again) and stray ones (removed):
        file name to what was wrong and what was done.
    retries : int
        Times a process pool or Dask worker died and its chunks were run again.
    """

    directory: Path
    rows: int
    chunks: int
    computed: int
    summary: dict[str, Any]
    repaired: dict[str, str]
    retries: int = 0


def run_sweep(
    study: SweepGrid,
    directory: str | Path,
    *,
    backend: Backend = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    progress: bool | None = None,
    wait: bool = False,
) -> SweepResult:
    """Compute the missing chunks of a study, then summarise it.

    The run holds an exclusive lock on the folder from start to end: a
    second run on the same folder exits at once naming the holder (or
    waits, with ``wait=True``), and the check that the folder holds this
    study is made under the lock.  Every part already there is read and
    checked (:func:`check_part`) before it is trusted; a damaged part is
    computed again and named in :attr:`SweepResult.repaired`.

    Parameters
    ----------
    study : SweepGrid
        The grid.
    directory : str or pathlib.Path
        Output folder (created); it may hold an earlier, interrupted run of
        the same study.
    backend : {"local", "processes", "dask"}, optional
        Where chunks run.
    workers : int, optional
        Processes for the ``processes`` backend, ``1..cores`` (default: the
        cores this machine gives the process).
    scheduler : str, optional
        Address of a Dask scheduler (``dask`` backend).
    local_cluster : int, optional
        Workers of a Dask ``LocalCluster`` started for the run, when no
        scheduler is given, ``1..cores`` (default 2, or 1 on one core).
    progress : bool, optional
        Show a progress bar with an estimate of the time left; by default
        only on a terminal.
    wait : bool, optional
        Wait for another run holding the folder instead of failing.

    Returns
    -------
    SweepResult
        Counts, repaired parts, retries and the summary.

    Raises
    ------
    ValueError
        If the folder holds a different study, is held by another run, cannot
        be written, or an option is invalid.
    SweepError
        If workers keep dying (the parts written so far are complete).
    """
    if not isinstance(study, SweepGrid):
        raise InputError(f"Invalid study {shown(study)}: must be a SweepGrid instance.")
    folder = Path(directory)
    computed, repaired, retries, summary = run_job(
        GridJob(study),
        folder,
        lambda: _summary(study, folder),
        backend=backend,
        workers=workers,
        scheduler=scheduler,
        local_cluster=local_cluster,
        progress=progress,
        wait=wait,
    )
    return SweepResult(
        directory=folder,
        rows=study.rows,
        chunks=study.chunks,
        computed=computed,
        summary=summary,
        repaired=repaired,
        retries=retries,
    )


def run_job(
    job: Job,
    directory: Path,
    summarise: Callable[[], dict[str, Any]],
    *,
    backend: Backend = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    progress: bool | None = None,
    wait: bool = False,
) -> tuple[int, dict[str, str], int, dict[str, Any]]:
    """A job's missing parts, under its folder's lock; its summary.

    The options of :func:`run_sweep`, checked before anything is written;
    ``summarise`` reads the finished dataset back.

    Returns
    -------
    tuple
        Parts computed, parts repaired, worker deaths survived, and the
        summary (also written to ``_summary.json``).
    """
    from tqdm import tqdm

    require("pyarrow", "out", str(directory))
    if backend == "dask":
        require("distributed", "backend", backend)
    if backend not in BACKENDS:
        raise InputError(
            f"Invalid backend {shown(backend)}: must be one of {', '.join(BACKENDS)}."
        )
    if scheduler is not None and local_cluster is not None:
        raise InputError(
            "Invalid scheduler: give either --scheduler or --local-cluster, not both."
        )
    if (scheduler is not None or local_cluster is not None) and backend != "dask":
        raise InputError(
            f"Invalid backend {shown(backend)}: a scheduler or local cluster needs dask."
        )
    if workers is not None:
        if backend != "processes":
            raise InputError(
                f"Invalid workers {shown(workers)}: only the processes backend takes workers "
                f"(backend is {backend!r})."
            )
        workers = check_workers("workers", workers)
    if local_cluster is not None:
        local_cluster = check_workers("local_cluster", local_cluster)
    elif backend == "dask" and scheduler is None:
        local_cluster = min(2, available_cores())
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"Invalid out {str(directory)!r}: must be a directory, not a file.")
    # A scheduler is checked before anything is written; a local cluster
    # starts only when there is work.
    connection = _connect(scheduler, None) if scheduler is not None else (None, None)
    try:
        with _locked(folder, wait=wait, kind=job.kind), _unwritable_is_input(folder):
            _prepare(job, folder)
            todo, repaired = _survey(job, folder)
            if backend == "dask" and scheduler is None and todo:
                connection = _connect(None, local_cluster)
            with tqdm(
                total=job.chunks,
                initial=job.chunks - len(todo),
                unit="chunk",
                disable=True if progress is False else None,
                desc=job.kind,
            ) as bar:
                retries = _run_chunks(
                    job, folder, todo, backend, workers, lambda: bar.update(1), connection
                )
            _close(connection)
            connection = (None, None)
            summary = summarise()
            write_json(folder / _SUMMARY, summary)
    finally:
        _close(connection)
    return len(todo), repaired, retries, summary
