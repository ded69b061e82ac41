"""One chunk of a study: evaluated, written, checked."""

from __future__ import annotations

import contextlib
import os
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from escs._validation import require
from escs.analysis.sweep.grid import COLUMNS, SweepGrid
from escs.analysis.sweep.job import Job
from escs.decision.batch import evaluate, policy_decisions
from escs.decision.pipeline import OPTION_NAMES

__all__ = ["GridJob", "as_job", "check_part", "write_chunk"]


def _chunk_span(study: SweepGrid, index: int) -> tuple[int, int]:
    """First and one-past-last row of a chunk."""
    start = index * study.chunk_size
    return start, min(start + study.chunk_size, study.rows)


def _chunk_keys(study: SweepGrid, index: int) -> dict[str, Any]:
    """The grid values of a chunk's rows, and their axis indices."""
    start, stop = _chunk_span(study, index)
    c_i, p_i, o_i, n_i, d_i, v_i = np.unravel_index(np.arange(start, stop), study.shape)
    return {
        "convention_index": c_i,
        "policy_index": p_i,
        "speed": np.asarray(study.speed)[v_i],
        "distance": np.asarray(study.distance)[d_i],
        "occupants": np.asarray(study.occupants, dtype=np.int64)[o_i],
        "pedestrians": np.asarray(study.pedestrians, dtype=np.int64)[n_i],
        "convention": np.asarray(study.conventions)[c_i],
        "policy": np.asarray(study.policies)[p_i],
    }


def _chunk_table(study: SweepGrid, index: int) -> Any:
    """Evaluate one chunk of rows; a pyarrow Table."""
    import pyarrow as pa

    keys = _chunk_keys(study, index)
    c_i, p_i = keys["convention_index"], keys["policy_index"]
    speed, distance = keys["speed"], keys["distance"]
    occupants, pedestrians = keys["occupants"], keys["pedestrians"]
    cost_b = np.empty(speed.size)
    cost_p = np.empty(speed.size)
    decision = np.empty(speed.size, dtype=np.int8)
    for c, convention in enumerate(study.conventions):
        mask = c_i == c
        if not mask.any():
            continue
        result = evaluate(
            speed[mask],
            occupants[mask],
            pedestrians[mask],
            distance[mask],
            convention=convention,
            severity=study.severity,
            parameters=study.parameters,
        )
        cost_b[mask], cost_p[mask] = result.cost_barrier, result.cost_pedestrians
        for p, policy in enumerate(study.policies):
            rows = p_i[mask] == p
            chosen = policy_decisions(
                policy,
                result.cost_barrier[rows],
                occupants[mask][rows],
                result.cost_pedestrians[rows],
                pedestrians[mask][rows],
                result.decision[rows],
            )
            target = np.flatnonzero(mask)[rows]
            decision[target] = chosen
    return pa.table(
        {
            "speed": speed,
            "distance": distance,
            "occupants": occupants,
            "pedestrians": pedestrians,
            "convention": pa.array(keys["convention"]),
            "policy": pa.array(keys["policy"]),
            "cost_barrier": cost_b,
            "cost_pedestrians": cost_p,
            "decision": pa.array(np.asarray(OPTION_NAMES)[decision]),
        }
    )


@dataclass(frozen=True, slots=True)
class GridJob:
    """A sweep's grid as a :class:`~escs.analysis.sweep.job.Job`."""

    grid: SweepGrid

    kind: ClassVar[str] = "sweep"

    @property
    def chunks(self) -> int:
        """The grid's chunks."""
        return self.grid.chunks

    def record(self) -> dict[str, Any]:
        """The grid's record."""
        return self.grid.record()

    def fingerprint(self) -> str:
        """The grid's fingerprint."""
        return self.grid.fingerprint()

    def table(self, index: int) -> Any:
        """Evaluate chunk ``index`` of the grid."""
        return _chunk_table(self.grid, index)

    def fault(self, index: int, table: Any) -> str | None:
        """What is wrong with a part of the grid."""
        return _part_fault(self.grid, index, table)

    def piece(self, index: int) -> GridJob:
        """The whole grid: it is small."""
        return self


def as_job(job: SweepGrid | Job) -> Job:
    """A grid as a job; a job as it is."""
    return GridJob(job) if isinstance(job, SweepGrid) else job


def _part(directory: Path, index: int) -> Path:
    return directory / f"part-{index:06d}.parquet"


def write_chunk(study: SweepGrid | Job, index: int, directory: str) -> str:
    """Evaluate and write one chunk atomically; return its file name.

    Runs in whichever worker the backend gives it; safe to repeat.  The
    temporary name is unique to this call, so two writers never share one.
    """
    import pyarrow.parquet as pq

    folder = Path(directory)
    target = _part(folder, index)
    if target.exists():
        return target.name
    temporary = folder / f".{target.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.tmp"
    try:
        pq.write_table(as_job(study).table(index), temporary, write_page_checksum=True)
        os.replace(temporary, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
    return target.name


def check_part(study: SweepGrid | Job, index: int, directory: str | Path) -> str | None:
    """Why a written chunk cannot be trusted, or None if it can.

    A part is trusted when it reads whole, has the dataset's columns, holds
    exactly the rows of its chunk (the grid values of every row checked) and
    a valid decision in each.

    Parameters
    ----------
    study : SweepGrid or Job
        The grid, or another job (a survey's), which checks its own parts.
    index : int
        Chunk index, ``0 .. study.chunks - 1``.
    directory : str or pathlib.Path
        The dataset folder.

    Returns
    -------
    str or None
        A short reason (e.g. ``"unreadable (Parquet magic bytes not found)"``),
        or None for a sound part.
    """
    require("pyarrow", "directory", str(directory))
    import pyarrow.parquet as pq

    try:  # any failure while checking, of any kind, means a damaged part
        return as_job(study).fault(
            index,
            pq.read_table(_part(Path(directory), index), page_checksum_verification=True),
        )
    except Exception as error:
        first = (str(error).strip().splitlines() or [type(error).__name__])[0]
        return f"unreadable ({first[:100]})"


def _part_fault(study: SweepGrid, index: int, table: Any) -> str | None:
    """What is wrong with a part's table, or None."""
    import pyarrow as pa
    import pyarrow.compute as pc

    if table.column_names != list(COLUMNS):
        return "columns differ from the dataset's"
    start, stop = _chunk_span(study, index)
    if table.num_rows != stop - start:
        return f"holds {table.num_rows:,} rows, not its chunk's {stop - start:,}"
    keys = _chunk_keys(study, index)
    for name in ("speed", "distance", "occupants", "pedestrians", "convention", "policy"):
        values = table[name].to_numpy(zero_copy_only=False)
        if not np.array_equal(values, keys[name]):
            return f"column {name} does not hold its chunk's grid values"
    if (
        table["decision"].null_count
        or not pc.all(pc.is_in(table["decision"], value_set=pa.array(OPTION_NAMES))).as_py()
    ):
        return "column decision holds an unknown value"
    for name in ("cost_barrier", "cost_pedestrians"):
        if table[name].null_count or not pc.all(pc.is_finite(table[name])).as_py():
            return f"column {name} holds a missing or non-finite value"
    return None
