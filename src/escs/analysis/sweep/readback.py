"""Reading a dataset back: rows, the decision map, the summary."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._validation import (
    InputError,
    check_limit,
    require,
)
from escs.analysis.sweep.chunks import _part
from escs.analysis.sweep.grid import SweepGrid

__all__ = ["DecisionMap", "decision_map_of", "read_dataset", "steering_map_of"]


_MAX_FLIP_LINES = 10_000
"""Most grid lines listed with their flip speeds in the summary (all are counted)."""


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


def steering_map_of(study: SweepGrid, directory: str | Path) -> npt.NDArray[np.bool_]:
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
