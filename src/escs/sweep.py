"""Large studies into a resumable Parquet dataset.

A study file (TOML) names a grid — speeds, distances, occupants,
pedestrians, conventions and policies — whose Cartesian product is split
into chunks of rows.  Each chunk is evaluated by the batch kernel
(:func:`escs.batch.evaluate`) and written as one Parquet file, atomically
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
>>> study = parse_study('''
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
import hashlib
import json
import math
import multiprocessing
import os
import tomllib
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from escs._io import read_text
from escs._validation import MAX_COUNT
from escs.batch import DECISIONS, evaluate
from escs.parameters import CONVENTIONS, Convention

__all__ = [
    "BACKENDS",
    "COLUMNS",
    "POLICIES",
    "Study",
    "SweepResult",
    "load_study",
    "parse_study",
    "read_dataset",
    "run_sweep",
    "steering_grid_of",
    "write_chunk",
]

Backend = Literal["local", "processes", "dask"]
BACKENDS: tuple[Backend, ...] = ("local", "processes", "dask")
POLICIES: tuple[str, ...] = ("utilitarian", "deontological", "maximin")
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
_FIGURE = "_decision-map.png"
_GRID_KEYS = {"speed", "distance", "occupants", "pedestrians", "conventions", "policies"}
_RTOL = 1e-12


@dataclass(frozen=True, slots=True, kw_only=True)
class Study:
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
        Policies (see :data:`POLICIES`).
    chunk_size : int
        Rows per chunk (one Parquet file each).
    """

    speed: tuple[float, ...]
    distance: tuple[float, ...] = (10.0,)
    occupants: tuple[int, ...] = (0, 1, 2)
    pedestrians: tuple[int, ...] = (0, 1, 2, 3, 4)
    conventions: tuple[Convention, ...] = ("corrected",)
    policies: tuple[str, ...] = ("utilitarian",)
    chunk_size: int = 100_000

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


def _error(key: str, value: Any, rule: str, source: str) -> ValueError:
    return ValueError(f"Invalid {key} {value!r} in {source}: {rule}.")


def _numbers(key: str, value: Any, source: str, *, whole: bool = False) -> tuple[float, ...]:
    if isinstance(value, dict):
        if set(value) != {"start", "stop", "num"}:
            raise _error(key, value, "a range needs exactly start, stop and num", source)
        start, stop, num = value["start"], value["stop"], value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _error(f"{key}.num", num, "must be a whole number >= 1", source)
        for name, bound in (("start", start), ("stop", stop)):
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise _error(f"{key}.{name}", bound, "must be a number", source)
        items = [float(v) for v in np.linspace(start, stop, num)]
    elif isinstance(value, list) and value:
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


def parse_study(text: str, *, source: str = "<string>") -> Study:
    """Build a :class:`Study` from TOML text; every key is checked.

    Raises
    ------
    ValueError
        If the TOML is malformed, a key is unknown, or a value is of the wrong
        type or out of range; the message names the key and the rule.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"Invalid TOML in {source}: {error}.") from None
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
    policies = _names("grid.policies", grid.get("policies", ["utilitarian"]), POLICIES, source)
    sweep = data.get("sweep", {})
    if not isinstance(sweep, dict):
        raise _error("sweep", sweep, "must be a table", source)
    for key in sweep:
        if key != "chunk_size":
            raise _error(f"sweep.{key}", sweep[key], "unknown key; allowed: chunk_size", source)
    chunk = sweep.get("chunk_size", 100_000)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise _error("sweep.chunk_size", chunk, "must be a whole number >= 1", source)
    return Study(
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


def load_study(path: str | Path) -> Study:
    """Read and validate a study file (TOML).

    Raises
    ------
    ValueError
        If the file is missing or unreadable, or see :func:`parse_study`.
    """
    file = Path(path)
    text = read_text(file, "TOML")
    return parse_study(text, source=file.name)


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
    worst_b = np.where(occupants > 0, cost_b / np.maximum(occupants, 1), 0.0)
    worst_p = np.where(pedestrians > 0, cost_p / np.maximum(pedestrians, 1), 0.0)
    steer = (worst_p < worst_b) | ((worst_p == worst_b) & (cost_p < cost_b))
    return np.asarray(steer, dtype=np.int8)


def _chunk_table(study: Study, index: int) -> Any:
    """Evaluate one chunk of rows; a pyarrow Table."""
    import pyarrow as pa

    start = index * study.chunk_size
    stop = min(start + study.chunk_size, study.rows)
    flat = np.arange(start, stop)
    c_i, p_i, o_i, n_i, d_i, v_i = np.unravel_index(flat, study.shape)
    speed = np.asarray(study.speed)[v_i]
    distance = np.asarray(study.distance)[d_i]
    occupants = np.asarray(study.occupants, dtype=np.int64)[o_i]
    pedestrians = np.asarray(study.pedestrians, dtype=np.int64)[n_i]
    cost_b = np.empty(flat.size)
    cost_p = np.empty(flat.size)
    decision = np.empty(flat.size, dtype=np.int8)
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
            "convention": pa.array(np.asarray(study.conventions)[c_i]),
            "policy": pa.array(np.asarray(study.policies)[p_i]),
            "cost_barrier": cost_b,
            "cost_pedestrians": cost_p,
            "decision": pa.array(np.asarray(DECISIONS)[decision]),
        }
    )


def _part(directory: Path, index: int) -> Path:
    return directory / f"part-{index:06d}.parquet"


def write_chunk(study: Study, index: int, directory: str) -> str:
    """Evaluate and write one chunk atomically; return its file name.

    Runs in whichever worker the backend gives it; safe to repeat.
    """
    import pyarrow.parquet as pq

    folder = Path(directory)
    target = _part(folder, index)
    if target.exists():
        return target.name
    temporary = folder / f".{target.name}.{os.getpid()}.tmp"
    try:
        pq.write_table(_chunk_table(study, index), temporary)
        os.replace(temporary, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
    return target.name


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
    """

    directory: Path
    rows: int
    chunks: int
    computed: int
    summary: dict[str, Any]


def _prepare(study: Study, directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    manifest = directory / _MANIFEST
    wanted = {"fingerprint": study.fingerprint(), "study": asdict(study)}
    if manifest.exists():
        try:
            existing = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            existing = {}
        if existing.get("fingerprint") != wanted["fingerprint"]:
            raise ValueError(
                f"Invalid out {str(directory)!r}: it holds the chunks of a different study; "
                "use a new folder."
            )
        return
    if any(directory.glob("part-*.parquet")):
        raise ValueError(
            f"Invalid out {str(directory)!r}: it holds Parquet parts of an unknown study."
        )
    from escs._io import write_json

    write_json(manifest, wanted)


def _connect(scheduler: str | None, local_cluster: int | None) -> tuple[Any, Any]:
    """A Dask client, and the local cluster it started, if any."""
    from distributed import Client, LocalCluster

    if scheduler is None:
        cluster = LocalCluster(
            n_workers=local_cluster or 2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError, ValueError, TypeError) as error:
        reason = " ".join(str(error).split()) or type(error).__name__
        raise ValueError(
            f"Invalid scheduler {scheduler!r}: cannot connect ({reason[:120]})."
        ) from None


def _close(connection: tuple[Any, Any]) -> None:
    client, cluster = connection
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


def _run_chunks(
    study: Study,
    directory: Path,
    todo: list[int],
    backend: Backend,
    workers: int | None,
    scheduler: str | None,
    local_cluster: int | None,
    tick: Callable[[], None],
    connection: tuple[Any, Any] = (None, None),
) -> None:
    if backend == "local":
        for index in todo:
            write_chunk(study, index, str(directory))
            tick()
    elif backend == "processes":
        # "spawn": the batch kernel's OpenMP threads make fork() unsafe.
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = [pool.submit(write_chunk, study, i, str(directory)) for i in todo]
            for future in as_completed(futures):
                future.result()
                tick()
    else:
        from distributed import as_completed as dask_completed

        client = connection[0]
        try:
            tasks = client.map(
                write_chunk, [study] * len(todo), todo, [str(directory)] * len(todo), pure=False
            )
            for task in dask_completed(tasks):
                task.result()
                tick()
        finally:
            _close(connection)


def read_dataset(directory: str | Path) -> Any:
    """Read a sweep's Parquet dataset as one pyarrow Table."""
    import pyarrow.parquet as pq

    parts = sorted(Path(directory).glob("part-*.parquet"))
    if not parts:
        raise ValueError(f"Invalid out {str(directory)!r}: holds no Parquet parts.")
    import pyarrow as pa

    return pa.concat_tables([pq.read_table(p) for p in parts])


def steering_grid_of(study: Study, directory: str | Path) -> npt.NDArray[np.bool_]:
    """Whether each row chose the pedestrians, in ``study.shape``.

    Reads only the ``decision`` column, part by part: one byte per row.
    """
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    steer = np.zeros(study.rows, dtype=bool)
    for index in range(study.chunks):
        column = pq.read_table(_part(Path(directory), index), columns=["decision"])["decision"]
        start = index * study.chunk_size
        values = pc.equal(column, "pedestrians").to_numpy(zero_copy_only=False)
        steer[start : start + values.size] = values
    return steer.reshape(study.shape)


def _summary(study: Study, directory: Path) -> dict[str, Any]:
    steer = steering_grid_of(study, directory)  # (conv, policy, occ, ped, dist, speed)
    speeds = np.asarray(study.speed)
    shares: dict[str, dict[str, float]] = {}
    counts: dict[str, int] = {}
    flips: list[dict[str, Any]] = []
    changes = np.diff(steer.astype(np.int8), axis=-1) != 0
    for c, convention in enumerate(study.conventions):
        for p, policy in enumerate(study.policies):
            key = f"{convention}/{policy}"
            share = float(steer[c, p].mean())
            shares[key] = {"pedestrians": share, "barrier": 1.0 - share}
            counts[key] = int(changes[c, p].sum())
            lines = np.argwhere(changes[c, p].any(axis=-1))
            for o, n, d in lines:
                where = np.flatnonzero(changes[c, p, o, n, d])
                flips.append(
                    {
                        "convention": convention,
                        "policy": policy,
                        "occupants": study.occupants[o],
                        "pedestrians": study.pedestrians[n],
                        "distance": study.distance[d],
                        # midpoints of the speed intervals in which the choice changes [m/s]
                        "speeds": ((speeds[where] + speeds[where + 1]) / 2).tolist(),
                    }
                )
    return {"rows": study.rows, "shares": shares, "flips_along_speed": counts, "flips": flips}


def run_sweep(
    study: Study,
    directory: str | Path,
    *,
    backend: Backend = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    progress: bool | None = None,
) -> SweepResult:
    """Compute the missing chunks of a study, then summarise it.

    Parameters
    ----------
    study : Study
        The grid.
    directory : str or pathlib.Path
        Output folder (created); it may hold an earlier, interrupted run of
        the same study.
    backend : {"local", "processes", "dask"}, optional
        Where chunks run.
    workers : int, optional
        Processes for the ``processes`` backend.
    scheduler : str, optional
        Address of a Dask scheduler (``dask`` backend).
    local_cluster : int, optional
        Workers of a Dask ``LocalCluster`` started for the run, when no
        scheduler is given (default 2).
    progress : bool, optional
        Show a progress bar; by default only on a terminal.

    Returns
    -------
    SweepResult
        Counts and the summary.

    Raises
    ------
    ValueError
        If the folder holds a different study, or an option is invalid.
    """
    from tqdm import tqdm

    if not isinstance(study, Study):
        raise TypeError(f"Invalid study {study!r}: must be a Study instance.")
    if backend not in BACKENDS:
        raise ValueError(f"Invalid backend {backend!r}: must be one of {', '.join(BACKENDS)}.")
    if scheduler is not None and local_cluster is not None:
        raise ValueError(
            "Invalid scheduler: give either --scheduler or --local-cluster, not both."
        )
    if (scheduler is not None or local_cluster is not None) and backend != "dask":
        raise ValueError(f"Invalid backend {backend!r}: a scheduler or local cluster needs dask.")
    for name, value in (("workers", workers), ("local_cluster", local_cluster)):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int) or value < 1
        ):
            raise ValueError(f"Invalid {name} {value!r}: must be a whole number >= 1.")
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"Invalid out {str(directory)!r}: must be a directory, not a file.")
    connection = _connect(scheduler, local_cluster) if backend == "dask" else (None, None)
    try:
        _prepare(study, folder)
    except BaseException:
        _close(connection)
        raise
    for stale in folder.glob(".part-*.tmp"):  # left by a killed worker
        with contextlib.suppress(OSError):
            stale.unlink()
    todo = [i for i in range(study.chunks) if not _part(folder, i).exists()]
    with tqdm(
        total=study.chunks,
        initial=study.chunks - len(todo),
        unit="chunk",
        disable=True if progress is False else None,
        desc="sweep",
    ) as bar:
        _run_chunks(
            study,
            folder,
            todo,
            backend,
            workers,
            scheduler,
            local_cluster,
            lambda: bar.update(1),
            connection,
        )
    summary = _summary(study, folder)
    from escs._io import write_json

    write_json(folder / _SUMMARY, summary)
    return SweepResult(
        directory=folder, rows=study.rows, chunks=study.chunks, computed=len(todo), summary=summary
    )
