"""After an impact: the slide to rest, the stand, their boxes."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from escs.kernel import formulas as f
from escs.kernel.compiled import (  # registers the formulas with Numba
    impulse_arrays,
)

__all__ = ["STAND_FIRST", "after_impacts", "rested", "run_out", "stand_count", "stand_time"]


STAND_FIRST = 0.5
"""The first window of a stand [s]; each next one is twice as long (to the horizon)."""


@numba.njit(cache=True, nogil=True)
def stand_count(rest: float, horizon: float) -> int:  # pragma: no cover - compiled
    """Samples of a stand from ``rest`` to ``horizon``, but its first.

    The stand is sampled at ``rest + STAND_FIRST (2**k - 1)``, k = 1, 2, ...,
    and at the horizon: short windows soon after the stop, where a road
    user is likely near, longer ones later, so that the search can skip
    the windows in which a body is elsewhere (a dozen for 10 minutes).
    """
    if not horizon > rest:
        return 0
    count, width = 1, STAND_FIRST
    while rest + width < horizon:
        count += 1
        width = 2.0 * width + STAND_FIRST
    return count


@numba.njit(cache=True, nogil=True)
def stand_time(rest: float, k: int, count: int, horizon: float) -> float:  # pragma: no cover
    """The time of a stand's ``k``-th sample (:func:`stand_count`)."""
    if k >= count:
        return max(horizon, rest + 1e-9)
    return rest + STAND_FIRST * (2.0**k - 1.0)


@numba.njit(cache=True, nogil=True)
def rested(
    knots: Any, offsets: Any, end: float, speed: float
) -> tuple[Any, Any]:  # pragma: no cover
    """Trajectories that end at rest, standing on until ``end``.

    At rest: at or below ``speed`` [m/s].  ``knots`` (K, 5) ``(t, x, y,
    heading, speed)``, trajectory ``c``'s in rows ``offsets[c]:offsets[c +
    1]``; a stand is sampled as :func:`stand_count` says.
    """
    n = offsets.size - 1
    grown = np.zeros(n + 1, dtype=np.int64)
    for c in range(n):
        last = offsets[c + 1] - 1
        more = stand_count(knots[last, 0], end) if knots[last, 4] <= speed else 0
        grown[c + 1] = grown[c] + offsets[c + 1] - offsets[c] + more
    out = np.empty((grown[n], 5))
    for c in range(n):
        lo, hi = offsets[c], offsets[c + 1]
        row = grown[c]
        out[row : row + hi - lo] = knots[lo:hi]
        more = grown[c + 1] - row - (hi - lo)
        rest = knots[hi - 1, 0]
        for k in range(1, more + 1):
            at = row + hi - lo - 1 + k
            out[at] = knots[hi - 1]
            out[at, 0] = stand_time(rest, k, more, end)
            out[at, 4] = 0.0
    return out, grown


@numba.njit(cache=True, nogil=True)
def run_out(
    start: Any, velocity: Any, law: Any, step: float, horizon: float, limits: Any
) -> tuple[Any, Any]:  # pragma: no cover - compiled
    """The vehicle's motion after an impulse, to rest and beyond.

    From each ``start`` (C, 4) ``(t, x, y, heading)`` of its centre, the
    vehicle slides along its ``velocity`` (C, 2) after the impulse, its
    heading unchanged, slowing by the braking law ``law`` (laden mass,
    force, drag, deceleration limit and the breakpoints of
    :func:`~escs.kernel.formulas.braking_regime`) from its speed; sampled
    every ``step`` [s] (longer where a slide would need more than
    ``limits[0]`` samples) and at rest, then standing until ``horizon``
    [s].  Returns the knots (K, 5) ``(t, x, y, heading, speed)``, candidate
    ``c``'s in rows ``offsets[c]:offsets[c + 1]`` (C + 1,), two at least;
    no knots (K = 0) when they would number more than ``limits[1]``.
    """
    n = start.shape[0]
    stops = np.empty(n)
    steps = np.empty(n)
    counts = np.empty(n, dtype=np.int64)
    offsets = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        speed = math.hypot(velocity[i, 0], velocity[i, 1])
        stops[i] = f.stop_time(speed, law[0], law[1], law[2], law[3], law[4], law[5], law[6])
        steps[i] = max(step, stops[i] / max(limits[0] - 2, 1))
        moving = math.ceil(stops[i] / steps[i]) if stops[i] > 0.0 else 0
        stands = stand_count(start[i, 0] + stops[i], horizon)
        counts[i] = moving + 1 + max(stands, 1 if moving == 0 else 0)
        offsets[i + 1] = offsets[i] + counts[i]
    if offsets[n] > limits[1]:
        return np.empty((0, 5)), offsets
    knots = np.empty((offsets[n], 5))
    for i in range(n):
        speed = math.hypot(velocity[i, 0], velocity[i, 1])
        ux, uy = (velocity[i, 0] / speed, velocity[i, 1] / speed) if speed > 0.0 else (1.0, 0.0)
        t0, row = start[i, 0], offsets[i]
        moving = math.ceil(stops[i] / steps[i]) if stops[i] > 0.0 else 0
        for k in range(moving + 1):
            tau = min(k * steps[i], stops[i])
            covered, now = f.braking_at_time(
                speed, tau, law[0], law[1], law[2], law[3], law[4], law[5], law[6]
            )
            knots[row + k, 0] = t0 + tau
            knots[row + k, 1] = start[i, 1] + ux * covered
            knots[row + k, 2] = start[i, 2] + uy * covered
            knots[row + k, 3] = start[i, 3]
            knots[row + k, 4] = now if k < moving else 0.0
        last = row + moving  # then at rest until the horizon (stand_count)
        stands = counts[i] - moving - 1
        for k in range(1, stands + 1):
            knots[last + k, :] = knots[last, :]
            knots[last + k, 0] = stand_time(knots[last, 0], k, stands, horizon)
    return knots, offsets


@numba.njit(cache=True, nogil=True)
def after_impacts(
    start: Any,
    velocity: Any,
    other: Any,
    normal: Any,
    other_mass: Any,
    laden: Any,
    law: Any,
    step: float,
    horizon: float,
    body: Any,
    limits: Any,
) -> tuple[Any, Any, Any, Any]:  # pragma: no cover - compiled
    """The impulse of each contact and the vehicle's motion after it.

    ``start`` (C, 4) ``(t, x, y, heading)`` of the centre at contact,
    ``velocity``, ``other`` (C, 2) the vehicle's and the other body's
    velocities [m/s], ``normal`` (C, 2) the unit normal (from the vehicle),
    ``other_mass`` (C,) [kg] (``inf`` rigid), ``laden`` ``(mass,
    restitution, friction)``; ``law``, ``step`` and ``horizon`` as
    :func:`run_out`, ``body`` (4, 2) the vehicle's corners about its centre
    [m].  Returns the knots and offsets of :func:`run_out`, the box each
    motion's body never leaves (C, 4) ``(x_min, x_max, y_min, y_max)`` [m]
    (the body keeps its heading along a straight line: the boxes of its
    ends), and the velocity after the impulse (C, 2) [m/s].
    """
    n = start.shape[0]
    after = np.empty((n, 2))
    impulse_arrays(velocity, other, normal, laden[0], other_mass, laden[1], laden[2], after)
    knots, offsets = run_out(start, after, law, step, horizon, limits)
    box = np.empty((n, 4))
    if not knots.shape[0]:
        return knots, offsets, box, after
    for i in range(n):
        lo, hi = offsets[i], offsets[i + 1] - 1  # a straight line: its ends bound it
        c, s = math.cos(start[i, 3]), math.sin(start[i, 3])
        left, right, low, high = math.inf, -math.inf, math.inf, -math.inf
        for k in range(body.shape[0]):
            px, py = f.rotated(body[k, 0], body[k, 1], c, s)
            left, right = min(left, px), max(right, px)
            low, high = min(low, py), max(high, py)
        box[i, 0] = min(knots[lo, 1], knots[hi, 1]) + left
        box[i, 1] = max(knots[lo, 1], knots[hi, 1]) + right
        box[i, 2] = min(knots[lo, 2], knots[hi, 2]) + low
        box[i, 3] = max(knots[lo, 2], knots[hi, 2]) + high
    return knots, offsets, box, after
