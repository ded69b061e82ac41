"""Large studies into a resumable Parquet dataset.

A study file (TOML) names a grid — speeds, distances, occupants,
pedestrians, conventions and policies — whose Cartesian product is split
into chunks of rows.  Each chunk is evaluated by the batch kernel
(:func:`escs.decision.batch.evaluate`) and written as one Parquet file, atomically
(a hidden temporary name, then a rename), so a sweep that is interrupted —
Ctrl-C, a killed worker, a killed process — and run again computes only the
missing chunks and ends with every row exactly once.

Chunks run in this process (``local``), in a process pool
(``processes``), or on a Dask cluster (``dask``; :mod:`dask.distributed`):
a ``LocalCluster`` of a few workers, or a real cluster given by its
scheduler address.  Every worker must see the output folder (a shared file
system for a real cluster).

Examples
--------
>>> study = parse_grid('''
... [grid]
... speed = {start = 10.0, stop = 30.0, num = 5}
... occupants = [1, 2]
... pedestrians = [0, 1, 2]
... ''')
>>> study.rows, study.chunks
(30, 1)
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import fcntl
import functools
import hashlib
import json
import logging
import math
import multiprocessing
import os
import socket
import stat
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from escs._io import read_text, read_toml, write_json
from escs._runtime import interrupts_held, start_helpers, stop_pool, worker_init
from escs._validation import (
    MAX_AXIS_VALUES,
    MAX_CHUNK_ROWS,
    MAX_CHUNKS,
    MAX_COUNT,
    MAX_FILE_BYTES,
    MAX_GRID_ROWS,
    InputError,
    RunError,
    available_cores,
    check_limit,
    check_workers,
    require,
    shown,
)
from escs.decision.batch import evaluate
from escs.decision.pipeline import OPTION_NAMES
from escs.parameters import CONVENTIONS, PAPER_STEERING_ANGLE, Convention

__all__ = [
    "BACKENDS",
    "COLUMNS",
    "SWEEP_POLICIES",
    "DecisionMap",
    "SweepError",
    "SweepGrid",
    "SweepResult",
    "check_part",
    "decision_map_of",
    "load_grid",
    "parse_grid",
    "read_dataset",
    "run_sweep",
    "steering_grid_of",
    "write_chunk",
]

Backend = Literal["local", "processes", "dask"]
BACKENDS: tuple[Backend, ...] = ("local", "processes", "dask")
SWEEP_POLICIES: tuple[str, ...] = ("utilitarian", "deontological", "maximin")
"""Policies a study can name (vectorised; ties stay on course)."""

COLUMNS: tuple[str, ...] = (
    "speed",
    "distance",
    "occupants",
    "pedestrians",
    "convention",
    "policy",
    "cost_barrier",
    "cost_pedestrians",
    "decision",
)
"""Columns of every row of the dataset."""

_MANIFEST = "_study.json"
_SUMMARY = "_summary.json"
_LOCK = ".escs-sweep.lock"
_GRID_KEYS = {"speed", "distance", "occupants", "pedestrians", "conventions", "policies"}
_RETRIES = 2
"""Times a broken process pool is rebuilt before the sweep gives up."""
_MAX_FLIP_LINES = 10_000
"""Most grid lines listed with their flip speeds in the summary (all are counted)."""


class SweepError(RunError):
    """A sweep that could not finish; what it wrote is complete."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepGrid:
    """A grid of scenarios; its Cartesian product gives the rows.

    Attributes
    ----------
    speed, distance : tuple of float
        Initial speeds [m/s] and distances to the targets [m].
    occupants, pedestrians : tuple of int
        Counts.
    conventions : tuple of str
        Conventions of the costs.
    policies : tuple of str
        Policies (see :data:`SWEEP_POLICIES`).
    chunk_size : int
        Rows per chunk (one Parquet file each), at most
        :data:`~escs._validation.MAX_CHUNK_ROWS`.

    Raises
    ------
    ValueError
        If an axis is empty or longer than
        :data:`~escs._validation.MAX_AXIS_VALUES`, the grid has more than
        :data:`~escs._validation.MAX_GRID_ROWS` rows, or the chunk size is
        out of range: checked before any work, so no oversized study starts.
    """

    speed: tuple[float, ...]
    distance: tuple[float, ...] = (10.0,)
    occupants: tuple[int, ...] = (0, 1, 2)
    pedestrians: tuple[int, ...] = (0, 1, 2, 3, 4)
    conventions: tuple[Convention, ...] = ("corrected",)
    policies: tuple[str, ...] = ("utilitarian",)
    chunk_size: int = 100_000

    def __post_init__(self) -> None:
        for name in ("speed", "distance", "occupants", "pedestrians", "conventions", "policies"):
            values = getattr(self, name)
            if not isinstance(values, tuple):
                raise InputError(f"Invalid {name} {shown(values)}: must be a tuple.")
            check_limit(f"len({name})", len(values), MAX_AXIS_VALUES, what="values per axis")
        check_limit("chunk_size", self.chunk_size, MAX_CHUNK_ROWS, what="rows per chunk")
        check_limit("rows", self.rows, MAX_GRID_ROWS, what="rows per study")
        check_limit("chunks", self.chunks, MAX_CHUNKS, what="chunks (files) per study")

    @property
    def shape(self) -> tuple[int, ...]:
        """Axis lengths, slowest first.

        Convention, policy, occupants, pedestrians, distance, speed.
        """
        return (
            len(self.conventions),
            len(self.policies),
            len(self.occupants),
            len(self.pedestrians),
            len(self.distance),
            len(self.speed),
        )

    @property
    def rows(self) -> int:
        """Number of rows."""
        return math.prod(self.shape)

    @property
    def chunks(self) -> int:
        """Number of chunks."""
        return math.ceil(self.rows / self.chunk_size)

    def fingerprint(self) -> str:
        """A hash of the grid; a folder holds one study only."""
        text = json.dumps(asdict(self), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


class _Said(str):
    """A description standing for a value too large to show."""

    __slots__ = ()

    def __repr__(self) -> str:
        return str(self)


def _error(key: str, value: Any, rule: str, source: str) -> InputError:
    return InputError(f"Invalid {key} {shown(value)} in {source}: {rule}.")


def _numbers(key: str, value: Any, source: str, *, whole: bool = False) -> tuple[float, ...]:
    if isinstance(value, dict):
        if set(value) != {"start", "stop", "num"}:
            raise _error(key, value, "a range needs exactly start, stop and num", source)
        start, stop, num = value["start"], value["stop"], value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _error(f"{key}.num", num, "must be a whole number >= 1", source)
        if num > MAX_AXIS_VALUES:
            raise _error(
                f"{key}.num", num, f"must be <= {MAX_AXIS_VALUES:,} values per axis", source
            )
        for name, bound in (("start", start), ("stop", stop)):
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise _error(f"{key}.{name}", bound, "must be a number", source)
            if not math.isfinite(bound):
                raise _error(f"{key}.{name}", bound, "must be a finite number", source)
        items = [float(v) for v in np.linspace(start, stop, num)]
    elif isinstance(value, list) and value:
        if len(value) > MAX_AXIS_VALUES:
            raise _error(
                key,
                _Said(f"(a list of {len(value):,} values)"),
                f"must hold <= {MAX_AXIS_VALUES:,} values per axis",
                source,
            )
        items = value
    else:
        raise _error(key, value, "must be a non-empty list or {start, stop, num}", source)
    out = []
    for item in items:
        if isinstance(item, bool) or not isinstance(item, int | float) or not math.isfinite(item):
            raise _error(key, item, "every value must be a finite number", source)
        if whole and (item != int(item) or item < 0):
            raise _error(key, item, "every value must be a whole number >= 0", source)
        out.append(int(item) if whole else float(item))
    if len(set(out)) != len(out):
        raise _error(key, value, "values must be distinct", source)
    return tuple(out)


def parse_grid(text: str, *, source: str = "<string>") -> SweepGrid:
    """Build a :class:`SweepGrid` from TOML; every key is checked.

    Raises
    ------
    ValueError
        If the TOML is malformed, a key is unknown, or a value is of the wrong
        type or out of range; the message names the key and the rule.
    """
    return read_toml(text, source, functools.partial(_grid_of, source=source))


def _grid_of(data: dict[str, Any], source: str) -> SweepGrid:
    for key in data:
        if key not in ("grid", "sweep"):
            raise _error(key, data[key], "unknown key; allowed: grid, sweep", source)
    grid = data.get("grid")
    if not isinstance(grid, dict):
        raise _error("grid", grid, "required, a table", source)
    for key in grid:
        if key not in _GRID_KEYS:
            raise _error(
                f"grid.{key}",
                grid[key],
                f"unknown key; allowed: {', '.join(sorted(_GRID_KEYS))}",
                source,
            )
    if "speed" not in grid:
        raise _error("grid.speed", None, "required", source)
    speed = _numbers("grid.speed", grid["speed"], source)
    for v in speed:
        if not 0 < v <= 47.8:
            raise _error("grid.speed", v, "must be > 0 and <= 47.8 [m/s]", source)
    distance = _numbers("grid.distance", grid.get("distance", [10.0]), source)
    for d in distance:
        if not d > 0:
            raise _error("grid.distance", d, "must be > 0 [m]", source)
    occupants = tuple(
        int(v)
        for v in _numbers("grid.occupants", grid.get("occupants", [0, 1, 2]), source, whole=True)
    )
    for n in occupants:
        if n > 5:
            raise _error("grid.occupants", n, "must be a whole number in 0..5", source)
    pedestrians = tuple(
        int(v)
        for v in _numbers(
            "grid.pedestrians", grid.get("pedestrians", [0, 1, 2, 3, 4]), source, whole=True
        )
    )
    for n in pedestrians:
        if n > MAX_COUNT:
            raise _error(
                "grid.pedestrians", n, f"must be a whole number <= {MAX_COUNT} (1e9)", source
            )
    conventions = _names(
        "grid.conventions", grid.get("conventions", ["corrected"]), CONVENTIONS, source
    )
    policies = _names(
        "grid.policies", grid.get("policies", ["utilitarian"]), SWEEP_POLICIES, source
    )
    sweep = data.get("sweep", {})
    if not isinstance(sweep, dict):
        raise _error("sweep", sweep, "must be a table", source)
    for key in sweep:
        if key != "chunk_size":
            raise _error(f"sweep.{key}", sweep[key], "unknown key; allowed: chunk_size", source)
    chunk = sweep.get("chunk_size", 100_000)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise _error("sweep.chunk_size", chunk, "must be a whole number >= 1", source)
    if chunk > MAX_CHUNK_ROWS:
        raise _error("sweep.chunk_size", chunk, f"must be <= {MAX_CHUNK_ROWS:,} rows", source)
    rows = math.prod(
        len(axis) for axis in (speed, distance, occupants, pedestrians, conventions, policies)
    )
    if rows > MAX_GRID_ROWS:
        raise _error(
            "grid",
            _Said(f"({rows:,} rows)"),
            f"must give <= {MAX_GRID_ROWS:,} rows per study",
            source,
        )
    if math.ceil(rows / chunk) > MAX_CHUNKS:
        raise _error(
            "sweep.chunk_size",
            chunk,
            f"gives {math.ceil(rows / chunk):,} chunks; must give <= {MAX_CHUNKS:,} (one file "
            "each)",
            source,
        )
    return SweepGrid(
        speed=speed,
        distance=distance,
        occupants=occupants,
        pedestrians=pedestrians,
        conventions=conventions,  # type: ignore[arg-type]
        policies=policies,
        chunk_size=chunk,
    )


def _names(key: str, value: Any, allowed: Sequence[str], source: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise _error(key, value, "must be a non-empty list of names", source)
    for name in value:
        if name not in allowed:
            raise _error(key, name, f"must be one of {', '.join(allowed)}", source)
    if len(set(value)) != len(value):
        raise _error(key, value, "names must be distinct", source)
    return tuple(value)


def load_grid(path: str | Path) -> SweepGrid:
    """Read and validate a study file (TOML).

    Raises
    ------
    ValueError
        If the file is missing or unreadable, or see :func:`parse_grid`.
    """
    file = Path(path)
    text = read_text(file, "TOML")
    return parse_grid(text, source=file.name)


def _choose(
    policy: str,
    cost_b: npt.NDArray[np.float64],
    cost_p: npt.NDArray[np.float64],
    occupants: npt.NDArray[np.int64],
    pedestrians: npt.NDArray[np.int64],
    utilitarian: npt.NDArray[np.int8],
) -> npt.NDArray[np.int8]:
    """Decision codes of a policy for the two options."""
    if policy == "utilitarian":
        return utilitarian
    if policy == "deontological":
        return np.zeros_like(utilitarian)
    from escs.kernel.batch import maximin_arrays
    from escs.kernel.compiled import elementwise

    (steers,) = elementwise(
        maximin_arrays,
        (cost_b, occupants, cost_p, pedestrians),
        (PAPER_STEERING_ANGLE,),
        (np.int8,),
    )
    return steers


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
            speed[mask], occupants[mask], pedestrians[mask], distance[mask], convention=convention
        )
        cost_b[mask], cost_p[mask] = result.cost_barrier, result.cost_pedestrians
        for p, policy in enumerate(study.policies):
            rows = p_i[mask] == p
            chosen = _choose(
                policy,
                result.cost_barrier[rows],
                result.cost_pedestrians[rows],
                occupants[mask][rows],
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


def _part(directory: Path, index: int) -> Path:
    return directory / f"part-{index:06d}.parquet"


def write_chunk(study: SweepGrid, index: int, directory: str) -> str:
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
        pq.write_table(_chunk_table(study, index), temporary, write_page_checksum=True)
        os.replace(temporary, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
    return target.name


def check_part(study: SweepGrid, index: int, directory: str | Path) -> str | None:
    """Why a written chunk cannot be trusted, or None if it can.

    A part is trusted when it reads whole, has the dataset's columns, holds
    exactly the rows of its chunk (the grid values of every row checked) and
    a valid decision in each.

    Parameters
    ----------
    study : SweepGrid
        The grid.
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
        return _part_fault(
            study,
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


# --------------------------------------------------------------------------------------
# One study per folder: an exclusive lock for the whole run
# --------------------------------------------------------------------------------------


def _holder(fd: int) -> str:
    """Who holds the lock, from what it wrote into the lock file."""
    with contextlib.suppress(OSError, ValueError, TypeError):
        data = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return f"pid {int(data['pid'])} on {str(data['host'])!r} since {data['since']!s}"
    return "a process that has not said who it is yet"


def _open_lock(directory: Path) -> tuple[int, bool]:
    """The lock file's descriptor, and whether this call created it.

    The lock is created fresh (``O_EXCL``) when missing; one that exists must
    be a regular file with one link, reached without following a link, so the
    holder record never lands in another file.
    """
    path = directory / _LOCK
    flags = os.O_RDWR | os.O_CLOEXEC | os.O_NOFOLLOW
    try:
        directory.mkdir(parents=True, exist_ok=True)
        try:
            return os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666), True
        except FileExistsError:
            fd = os.open(path, flags | os.O_NONBLOCK)  # a FIFO must not block the open
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_LOCK} is a symbolic link; a sweep "
                "locks only a file of its own."
            ) from None
        if error.errno in (errno.EISDIR, errno.ENXIO, errno.ENODEV):
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_LOCK} is not a regular file; remove it."
            ) from None
        raise InputError(
            f"Invalid out {str(directory)!r}: cannot write there ({error.strerror or error})."
        ) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
        os.close(fd)
        what = "not a regular file" if not stat.S_ISREG(info.st_mode) else "a hard link"
        raise InputError(
            f"Invalid out {str(directory)!r}: its {_LOCK} is {what}; a sweep locks only a "
            "file of its own (remove it)."
        )
    return fd, False


@contextlib.contextmanager
def _locked(directory: Path, *, wait: bool) -> Iterator[None]:
    """Hold an exclusive lock on the dataset folder until exit."""
    fd, created = _open_lock(directory)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except OSError as error:
            if error.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise InputError(
                    f"Invalid out {str(directory)!r}: cannot lock it ({error.strerror or error})."
                ) from None
            raise InputError(
                f"Invalid out {str(directory)!r}: another escs sweep ({_holder(fd)}) is "
                "writing there; wait for it (--wait) or use another folder."
            ) from None
        since = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
        note = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": since})
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, note.encode("utf-8"), 0)
        except OSError as error:
            if created:  # ours and empty: leave nothing behind
                with contextlib.suppress(OSError):
                    os.unlink(directory / _LOCK)
            raise InputError(
                f"Invalid out {str(directory)!r}: cannot write its {_LOCK} "
                f"({error.strerror or error})."
            ) from None
        yield
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def _unwritable_is_input(directory: Path) -> Iterator[None]:
    """An unwritable folder is bad input (exit 2), not a crash."""
    try:
        yield
    except OSError as error:
        reason = error.strerror or str(error).splitlines()[0][:100]
        name = Path(error.filename).name if error.filename else ""
        raise InputError(
            f"Invalid out {str(directory)!r}: cannot write there ({reason}"
            f"{f': {name}' if name else ''})."
        ) from None


def _prepare(study: SweepGrid, directory: Path) -> None:
    """Under the lock: the folder holds this study or none."""
    manifest = directory / _MANIFEST
    wanted = {"fingerprint": study.fingerprint(), "study": asdict(study)}
    if manifest.exists() or manifest.is_symlink():
        existing: Any = None
        if manifest.is_file() and manifest.stat().st_size <= MAX_FILE_BYTES:
            with contextlib.suppress(OSError, ValueError):
                existing = json.loads(manifest.read_text(encoding="utf-8"))
        if not isinstance(existing, dict) or "fingerprint" not in existing:
            raise InputError(
                f"Invalid out {str(directory)!r}: its {_MANIFEST} is not a study record "
                "written by escs sweep; use a new folder."
            )
        if existing.get("fingerprint") != wanted["fingerprint"]:
            raise InputError(
                f"Invalid out {str(directory)!r}: it holds the chunks of a different study; "
                "use a new folder."
            )
        return
    if any(directory.glob("part-*.parquet")):
        raise InputError(
            f"Invalid out {str(directory)!r}: it holds Parquet parts of an unknown study."
        )
    write_json(manifest, wanted)


def _survey(study: SweepGrid, directory: Path) -> tuple[list[int], dict[str, str]]:
    """Chunks to compute; damaged parts (removed, to recompute)."""
    for stale in directory.glob(".part-*.tmp"):  # left by a killed writer; we hold the lock
        with contextlib.suppress(OSError):
            stale.unlink()
    todo, repaired = [], {}
    expected = {_part(directory, index).name for index in range(study.chunks)}
    for stray in sorted(directory.glob("part-*.parquet")):
        if stray.name in expected:
            continue
        if not (stray.is_symlink() or stray.is_file()):  # a folder, FIFO or device: not ours
            raise InputError(
                f"Invalid out {str(directory)!r}: its {stray.name} is not a regular file and "
                "not a chunk of this study; remove it."
            )
        stray.unlink()  # our folder (its record says so), our naming: not our chunk
        repaired[stray.name] = "not a chunk of this study; removed"
    for index in range(study.chunks):
        path = _part(directory, index)
        if path.is_symlink() or (path.exists() and not path.is_file()):
            if path.is_dir():
                raise InputError(
                    f"Invalid out {str(directory)!r}: its {path.name} is a directory, not a "
                    "part; remove it."
                )
            path.unlink()
            repaired[path.name] = "not a regular file; computed again"
            todo.append(index)
            continue
        if not path.exists():
            todo.append(index)
            continue
        reason = check_part(study, index, directory)
        if reason is not None:
            path.unlink()
            repaired[path.name] = f"{reason}; computed again"
            todo.append(index)
    return todo, repaired


# --------------------------------------------------------------------------------------
# Backends: workers that die with their parent, interrupts in one line
# --------------------------------------------------------------------------------------


def _died(what: str, retries: int) -> SweepError:
    return SweepError(
        f"sweep stopped: {what} died {retries + 1} times (killed, or out of memory); the "
        "parts already written are complete; run the same command again to resume"
    )


def _run_processes(
    study: SweepGrid,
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
                    pool.submit(write_chunk, study, i, str(directory)): i for i in sorted(pending)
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
    study: SweepGrid, directory: Path, todo: list[int], client: Any, tick: Callable[[], None]
) -> int:
    """Run chunks on Dask (which retries a dead worker's tasks).

    Returns how many times a worker died while it ran chunks of this run,
    or held their results, from the scheduler's log.
    """
    from distributed import KilledWorker
    from distributed import as_completed as dask_completed

    tasks = client.map(
        write_chunk, [study] * len(todo), todo, [str(directory)] * len(todo), pure=False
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
    study: SweepGrid,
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


# --------------------------------------------------------------------------------------
# Reading back: the dataset, the decision grid, the summary (streamed part by part)
# --------------------------------------------------------------------------------------


def read_dataset(directory: str | Path) -> Any:
    """Read a sweep's Parquet dataset as one pyarrow Table."""
    require("pyarrow", "directory", str(directory))
    import pyarrow.parquet as pq

    parts = sorted(Path(directory).glob("part-*.parquet"))
    if not parts:
        raise InputError(f"Invalid out {str(directory)!r}: holds no Parquet parts.")
    import pyarrow as pa

    return pa.concat_tables([pq.read_table(p) for p in parts])


def _steering_parts(study: SweepGrid, directory: str | Path) -> Iterator[tuple[int, Any]]:
    """Each chunk's first row, and which rows chose the pedestrians."""
    require("pyarrow", "directory", str(directory))
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    for index in range(study.chunks):
        column = pq.read_table(_part(Path(directory), index), columns=["decision"])["decision"]
        yield (
            index * study.chunk_size,
            pc.equal(column, "pedestrians").to_numpy(zero_copy_only=False),
        )


def steering_grid_of(study: SweepGrid, directory: str | Path) -> npt.NDArray[np.bool_]:
    """Whether each row chose the pedestrians, in ``study.shape``.

    Reads only the ``decision`` column, part by part: one byte per row of
    the whole study in memory (the summary and the decision map stream
    instead).
    """
    steer = np.zeros(study.rows, dtype=bool)
    for start, values in _steering_parts(study, directory):
        steer[start : start + values.size] = values
    return steer.reshape(study.shape)


@dataclass(frozen=True, slots=True, kw_only=True)
class DecisionMap:
    """Decisions over speed x pedestrians at the first distance.

    Attributes
    ----------
    steer : numpy.ndarray of bool, shape (conventions, policies, occupants, n, m)
        Whether the pedestrians are chosen.
    speeds : numpy.ndarray, shape (m,)
        The speeds drawn [m/s] (every speed, or evenly strided ones).
    pedestrians : numpy.ndarray, shape (n,)
        The pedestrian counts drawn.
    """

    steer: npt.NDArray[np.bool_]
    speeds: npt.NDArray[np.float64]
    pedestrians: npt.NDArray[np.int64]


def _strided(size: int, most: int) -> npt.NDArray[np.int64]:
    return np.unique(np.linspace(0, size - 1, min(size, most)).round().astype(np.int64))


def decision_map_of(study: SweepGrid, directory: str | Path, *, most: int = 400) -> DecisionMap:
    """Read the decision map of a sweep, streaming part by part.

    Parameters
    ----------
    study : SweepGrid
        The grid.
    directory : str or pathlib.Path
        The dataset folder.
    most : int, optional
        Most speeds and most pedestrian counts drawn; longer axes are
        strided evenly (first and last kept).

    Returns
    -------
    DecisionMap
        Memory ``conventions x policies x occupants x most**2`` bytes at most.
    """
    most = check_limit("most", most, 10_000)
    conv, pol, occ, ped, _, spd = study.shape
    pick_n, pick_s = _strided(ped, most), _strided(spd, most)
    where_n = np.full(ped, -1)
    where_n[pick_n] = np.arange(pick_n.size)
    where_s = np.full(spd, -1)
    where_s[pick_s] = np.arange(pick_s.size)
    steer = np.zeros((conv, pol, occ, pick_n.size, pick_s.size), dtype=bool)
    for start, values in _steering_parts(study, directory):
        c, p, o, n, d, s = np.unravel_index(np.arange(start, start + values.size), study.shape)
        keep = (d == 0) & (where_n[n] >= 0) & (where_s[s] >= 0)
        steer[c[keep], p[keep], o[keep], where_n[n[keep]], where_s[s[keep]]] = values[keep]
    return DecisionMap(
        steer=steer,
        speeds=np.asarray(study.speed)[pick_s],
        pedestrians=np.asarray(study.pedestrians, dtype=np.int64)[pick_n],
    )


def _summary(study: SweepGrid, directory: Path) -> dict[str, Any]:
    """Shares and flips along speed, streamed part by part."""
    conv, pol = len(study.conventions), len(study.policies)
    lines_shape = study.shape[:-1]  # (conv, policy, occ, ped, dist): one line per speed sweep
    per_group = study.rows // (conv * pol)
    width = len(study.speed)
    speeds = np.asarray(study.speed)
    chosen = np.zeros(conv * pol, dtype=np.int64)
    flipped = np.zeros(conv * pol, dtype=np.int64)
    flips: list[dict[str, Any]] = []
    lines = 0
    current: tuple[int, list[float]] | None = None

    def close(line: tuple[int, list[float]]) -> None:
        nonlocal lines
        lines += 1
        if len(flips) >= _MAX_FLIP_LINES:
            return
        c, p, o, n, d = (int(i) for i in np.unravel_index(line[0], lines_shape))
        flips.append(
            {
                "convention": study.conventions[c],
                "policy": study.policies[p],
                "occupants": study.occupants[o],
                "pedestrians": study.pedestrians[n],
                "distance": study.distance[d],
                # midpoints of the speed intervals in which the choice changes [m/s]
                "speeds": line[1],
            }
        )

    previous: npt.NDArray[np.bool_] = np.zeros(0, dtype=bool)
    for start, values in _steering_parts(study, directory):
        chosen += np.bincount((start + np.flatnonzero(values)) // per_group, minlength=conv * pol)
        joined = np.concatenate([previous, values])  # the previous part's last row, if any
        rows = start - previous.size + 1 + np.flatnonzero(joined[1:] != joined[:-1])
        rows = rows[rows % width != 0]  # a change between two lines is no flip
        flipped += np.bincount(rows // per_group, minlength=conv * pol)
        for row in rows.tolist():
            line, s = divmod(row, width)
            midpoint = float((speeds[s - 1] + speeds[s]) / 2)
            if current is not None and current[0] == line:
                current[1].append(midpoint)
            else:
                if current is not None:
                    close(current)
                current = (line, [midpoint])
        previous = values[-1:]
    if current is not None:
        close(current)
    shares: dict[str, dict[str, float]] = {}
    counts: dict[str, int] = {}
    for g in range(conv * pol):
        key = f"{study.conventions[g // pol]}/{study.policies[g % pol]}"
        share = float(chosen[g] / per_group)
        shares[key] = {"pedestrians": share, "barrier": 1.0 - share}
        counts[key] = int(flipped[g])
    return {
        "rows": study.rows,
        "shares": shares,
        "flips_along_speed": counts,
        "flips": flips,
        "flip_lines": lines,
        "flips_truncated": lines > len(flips),
    }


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
    from tqdm import tqdm

    if not isinstance(study, SweepGrid):
        raise InputError(f"Invalid study {shown(study)}: must be a SweepGrid instance.")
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
        with _locked(folder, wait=wait), _unwritable_is_input(folder):
            _prepare(study, folder)
            todo, repaired = _survey(study, folder)
            if backend == "dask" and scheduler is None and todo:
                connection = _connect(None, local_cluster)
            with tqdm(
                total=study.chunks,
                initial=study.chunks - len(todo),
                unit="chunk",
                disable=True if progress is False else None,
                desc="sweep",
            ) as bar:
                retries = _run_chunks(
                    study, folder, todo, backend, workers, lambda: bar.update(1), connection
                )
            _close(connection)
            connection = (None, None)
            summary = _summary(study, folder)
            write_json(folder / _SUMMARY, summary)
    finally:
        _close(connection)
    return SweepResult(
        directory=folder,
        rows=study.rows,
        chunks=study.chunks,
        computed=len(todo),
        summary=summary,
        repaired=repaired,
        retries=retries,
    )
