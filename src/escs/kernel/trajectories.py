"""Sampled trajectories: demands, segments, distance driven."""

from __future__ import annotations

import math
from typing import Any

import numba

from escs.kernel import compiled  # noqa: F401 - registers the formulas with Numba first
from escs.kernel import formulas as f

__all__ = ["driven_at", "segment", "trajectory_arrays"]


@numba.njit(cache=True, nogil=True)
def trajectory_arrays(
    knots: Any,
    given: Any,
    offsets: Any,
    reach: float,
    longitudinal: Any,
    curvature: Any,
    driven: Any,
    demand: Any,
    sharpest: Any,
    bound: Any,
    spread: Any,
) -> None:  # pragma: no cover - compiled
    """What each trajectory needs of the road, and how fast it moves.

    ``knots`` (K, 5) holds every trajectory's samples ``(t, x, y, heading,
    speed)``, trajectory ``c``'s in rows ``offsets[c]:offsets[c + 1]``; its
    headings are unwrapped in place (as :func:`numpy.unwrap`).  ``given``
    (K, 2) holds the stated longitudinal acceleration and curvature, NaN
    where a trajectory states none: then the acceleration is the change of
    speed and the curvature the turn of the heading over the distance
    driven (speed linear in time), each the larger of the segments on
    either side of a sample.  Writes per sample the magnitudes of both
    [m/s^2, 1/m] and the distance driven [m]; per trajectory the most
    friction it needs (:func:`~escs.kernel.formulas.friction_demand`, the
    maximum over its samples) [g], its sharpest curvature [1/m], the
    speed no point within ``reach`` of the reference point exceeds [m/s]
    and ``spread`` (C, 3): the largest ``|vx|``, ``|vy|`` [m/s] and yaw
    rate [rad/s] of the reference point over its segments.
    """
    for c in range(offsets.size - 1):
        lo, hi = offsets[c], offsets[c + 1]
        shift = 0.0
        for k in range(lo + 1, hi):
            step = knots[k, 3] + shift - knots[k - 1, 3]
            wrapped = (step + math.pi) % (2.0 * math.pi) - math.pi
            if wrapped == -math.pi and step > 0.0:
                wrapped = math.pi
            if abs(step) >= math.pi:
                shift += wrapped - step
            knots[k, 3] += shift
        driven[lo] = 0.0
        fastest, worst, sharp = 0.0, 0.0, 0.0
        spread[c, 0], spread[c, 1], spread[c, 2] = 0.0, 0.0, 0.0
        for k in range(lo, hi):
            dt_before = knots[k, 0] - knots[k - 1, 0] if k > lo else 0.0
            dt_after = knots[k + 1, 0] - knots[k, 0] if k + 1 < hi else 0.0
            a, kappa = given[k, 0], given[k, 1]
            if math.isnan(a):
                a = 0.0
                if k > lo:
                    a = abs(knots[k, 4] - knots[k - 1, 4]) / dt_before
                if k + 1 < hi:
                    a = max(a, abs(knots[k + 1, 4] - knots[k, 4]) / dt_after)
            if math.isnan(kappa):
                kappa = 0.0
                for j in (k - 1, k):
                    if j < lo or j + 1 >= hi:
                        continue
                    dt = knots[j + 1, 0] - knots[j, 0]
                    distance = 0.5 * (knots[j, 4] + knots[j + 1, 4]) * dt
                    if distance > 0.0:
                        kappa = max(kappa, abs(knots[j + 1, 3] - knots[j, 3]) / distance)
            longitudinal[k], curvature[k] = abs(a), abs(kappa)
            worst = max(worst, f.friction_demand(knots[k, 4], abs(a), abs(kappa)))
            sharp = max(sharp, abs(kappa))
            if k > lo:
                driven[k] = driven[k - 1] + 0.5 * (knots[k - 1, 4] + knots[k, 4]) * dt_before
                moved = math.hypot(knots[k, 1] - knots[k - 1, 1], knots[k, 2] - knots[k - 1, 2])
                turned = abs(knots[k, 3] - knots[k - 1, 3]) * reach
                fastest = max(fastest, (moved + turned) / dt_before)
                for axis in range(3):
                    rate = abs(knots[k, axis + 1] - knots[k - 1, axis + 1]) / dt_before
                    spread[c, axis] = max(spread[c, axis], rate)
        demand[c], sharpest[c], bound[c] = worst, sharp, fastest


@numba.njit(cache=True, nogil=True, inline="always")
def segment(knots: Any, lo: int, hi: int, time: float) -> int:  # pragma: no cover - compiled
    """The row that begins the segment holding ``time``.

    ``knots[:, 0]`` holds increasing times; the last row whose time is at
    most ``time`` (``lo`` before the first, ``hi - 1`` at or after the last).
    """
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if knots[mid, 0] <= time:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True, nogil=True)
def driven_at(
    knots: Any, driven: Any, offsets: Any, candidate: Any, time: Any, distance: Any
) -> None:  # pragma: no cover - compiled
    """Distance each trajectory has driven by ``time`` [m].

    The speed is linear in time between samples (see
    :func:`trajectory_arrays` for the layout).
    """
    for i in range(time.size):
        c = candidate[i]
        first, last = offsets[c], offsets[c + 1] - 1
        t = min(max(time[i], knots[first, 0]), knots[last, 0])
        lo = segment(knots, first, last, t)
        hi = lo + 1
        tau = t - knots[lo, 0]
        rate = (knots[hi, 4] - knots[lo, 4]) / (knots[hi, 0] - knots[lo, 0])
        distance[i] = driven[lo] + knots[lo, 4] * tau + 0.5 * rate * tau * tau
