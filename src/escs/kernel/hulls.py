"""Convex hulls of many point sets at once.

Andrew's monotone chain, compiled: the sets of a file's occupancies (a
CommonRoad shape group's points) in one call.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from escs.kernel.sorting import stable_order

__all__ = ["convex_hulls_of"]


@numba.njit(cache=True, nogil=True)
def _hull(points: Any, out: Any) -> int:  # pragma: no cover - compiled
    """The convex hull of ``points`` (N, 2) in ``out``; its size.

    Counter-clockwise from the lowest point by x, then y, without
    collinear points; of equal points (``0.0`` and ``-0.0`` are equal) the
    first is kept.  Two distinct points or fewer: those points, sorted.
    """
    n = points.shape[0]
    order = stable_order(points[:, 0], points[:, 1], np.empty(n, np.int64), np.empty(n, np.int64))
    unique = np.empty((n, 2))
    count = 0
    for i in order:
        x, y = points[i, 0], points[i, 1]
        if count == 0 or x != unique[count - 1, 0] or y != unique[count - 1, 1]:
            unique[count, 0], unique[count, 1] = x, y
            count += 1
    if count <= 2:
        for k in range(count):
            out[k, 0], out[k, 1] = unique[k, 0], unique[k, 1]
        return count
    size = 0
    for half in range(2):  # the lower chain, then the upper one, each without its last point
        base = size
        for k in range(count):
            j = k if half == 0 else count - 1 - k
            qx, qy = unique[j, 0], unique[j, 1]
            while size - base >= 2:  # drop the last point unless q turns left of it
                ox, oy = out[size - 2, 0], out[size - 2, 1]
                ax, ay = out[size - 1, 0], out[size - 1, 1]
                if (ax - ox) * (qy - oy) - (ay - oy) * (qx - ox) > 0:
                    break
                size -= 1
            out[size, 0], out[size, 1] = qx, qy
            size += 1
        size -= 1
    return size


@numba.njit(cache=True, nogil=True)
def _hulls(points: Any, firsts: Any, ends: Any, out: Any, sizes: Any) -> int:  # pragma: no cover
    """Each set's hull (:func:`_hull`), one after another in ``out``.

    Their sizes in ``sizes``; the points written.
    """
    at = 0
    for k in range(firsts.shape[0]):
        size = _hull(points[firsts[k] : ends[k]], out[at:])
        sizes[k] = size
        at += size
    return at


def convex_hulls_of(
    points: Any, sizes: Any
) -> tuple[np.ndarray[Any, np.dtype[np.float64]], np.ndarray[Any, np.dtype[np.int64]]]:
    """Each point set's convex hull.

    Parameters
    ----------
    points : ndarray
        The sets' points, concatenated, (N, 2), finite [m].
    sizes : ndarray
        Points of each set, >= 1.

    Returns
    -------
    hulls, counts : ndarray
        The hulls' points, concatenated (each counter-clockwise from its
        lowest point by x, then y, without collinear points), and the points
        of each: two or fewer where the set has at most two distinct points
        (those, sorted).
    """
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    sizes = np.asarray(sizes, dtype=np.int64)
    ends = np.cumsum(sizes)
    out = np.empty((2 * len(points) + 2, 2))  # each set's chains hold at most twice its points
    counts = np.empty(len(sizes), dtype=np.int64)
    used = _hulls(points, ends - sizes, ends, out, counts)
    return out[:used].copy(), counts
