"""The kernel's formulas compiled into loops over arrays (Numba).

Importing this module registers every formula of :mod:`escs.kernel.formulas`
with Numba; the loops below then call them.  Each loop reads flat
contiguous inputs and writes into outputs its caller allocated, and trusts
its inputs: the callers in :mod:`escs.model.dynamics`, :mod:`escs.model.cost`,
:mod:`escs.planning.planner` and :mod:`escs.decision.batch` validate and broadcast.

Compiled code is cached on disk (``cache=True``): only the first call on a
machine compiles.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path
from typing import Any, NamedTuple

import numba
import numpy as np
import numpy.typing as npt
from numba.extending import register_jitable

from escs.kernel import formulas as f

__all__ = [
    "BatchLimits",
    "BrakingLaw",
    "Ethics",
    "Laden",
    "LadenVehicle",
    "Regimes",
    "Struck",
    "Universe",
    "after_impacts",
    "arc_impacts",
    "box_contacts",
    "braking_arrays",
    "braking_at_times",
    "contact_costs",
    "crash_arrays",
    "demand_arrays",
    "driven_at",
    "elementwise",
    "energy_arrays",
    "evaluate_block",
    "feature_cost_arrays",
    "friction_arrays",
    "impact_area_arrays",
    "impulse_arrays",
    "maximin_arrays",
    "membership_arrays",
    "occupant_risk_arrays",
    "path_point_arrays",
    "pedestrian_risk_arrays",
    "regime_columns",
    "regime_table",
    "rested",
    "run_out",
    "segment",
    "stand_count",
    "stand_time",
    "trajectory_arrays",
    "utilitarian_arrays",
    "utility_cost_arrays",
]

for _formula in f.JITABLE:
    register_jitable(_formula)


def _drop_stale_cache() -> None:
    """Drop the loops cached in the kernel if any kernel file changed.

    Numba keys its on-disk cache on the file that defines a loop, not on the
    files it calls: a loop of ``contact.py`` cached before an edit of
    ``compiled.py`` or ``formulas.py`` would keep the old code.  A hash of
    every kernel file beside the cache says which code it was compiled
    from.  Best effort: a read-only install has no cache here to go stale.
    """
    cache = Path(__file__).with_name("__pycache__")
    digest = hashlib.sha256()
    for source in sorted(Path(f.__file__).parent.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    stamp = digest.hexdigest()
    marker = cache / "kernel.sha256"
    try:
        if marker.read_text(encoding="ascii") == stamp:
            return
    except OSError:
        pass
    try:
        for stale in cache.glob("*.nb[ic]"):
            stale.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        partial = marker.with_name(f"{marker.name}.{os.getpid()}.tmp")
        partial.write_text(stamp, encoding="ascii")
        partial.replace(marker)
    except OSError:
        pass


_drop_stale_cache()


def elementwise(
    loop: Any,
    inputs: tuple[npt.NDArray[Any], ...],
    parameters: tuple[Any, ...],
    dtypes: tuple[type, ...],
) -> tuple[npt.NDArray[Any], ...]:
    """Run an element-by-element loop over broadcast inputs.

    Calls ``loop(*inputs, *parameters, *outputs)`` on flat contiguous
    copies of the inputs broadcast together, and returns outputs of
    ``dtypes`` in the broadcast shape.
    """
    shape = np.broadcast_shapes(*(a.shape for a in inputs))
    # Inputs of the full shape are read in place, others copied broadcast: a view from
    # np.broadcast_arrays warns when Numba first types it (so callers pass their own).
    flat = [
        a.reshape(-1)
        if a.shape == shape and a.flags.c_contiguous
        else np.array(np.broadcast_to(a, shape), order="C").reshape(-1)
        for a in inputs
    ]
    outputs: list[npt.NDArray[Any]] = [np.empty(math.prod(shape), dtype=d) for d in dtypes]
    loop(*flat, *parameters, *outputs)
    return tuple(out.reshape(shape) for out in outputs)


@numba.njit(cache=True, nogil=True)
def braking_arrays(
    speed: Any,
    distance: Any,
    mass: Any,
    force: float,
    drag: float,
    gain: float,
    max_deceleration: float,
    collided: Any,
    impact_speed: Any,
    impact_time: Any,
    stopping_distance: Any,
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.braking` element by element."""
    for i in range(speed.size):
        hit, v, t, stop = f.braking(
            speed[i], distance[i], mass[i], force, drag, gain, max_deceleration
        )
        collided[i] = hit
        impact_speed[i] = v
        impact_time[i] = t
        stopping_distance[i] = stop


@numba.njit(cache=True, nogil=True)
def crash_arrays(
    speed: Any,
    mass: Any,
    stiffness: float,
    failure_point: float,
    deformation: Any,
    time_to_peak: Any,
    acceleration: Any,
    energy: Any,
    energy_without_failure_point: Any,
) -> None:  # pragma: no cover - compiled
    """The barrier crash of each impact: Eqs. (5)-(6), per element."""
    for i in range(speed.size):
        (
            deformation[i],
            time_to_peak[i],
            acceleration[i],
            energy[i],
            energy_without_failure_point[i],
        ) = f.crash_values(speed[i], mass[i], stiffness, failure_point)


@numba.njit(cache=True, nogil=True)
def energy_arrays(
    deformation: Any, stiffness: float, failure_point: float, energy: Any
) -> None:  # pragma: no cover - compiled
    """The area under Eq. (6) up to each deformation."""
    for i in range(deformation.size):
        energy[i] = f.crush_energy(deformation[i], stiffness, failure_point)


@numba.njit(cache=True, nogil=True)
def path_point_arrays(
    path_length: Any, steering_angle: Any, wheelbase: float, x: Any, y: Any, heading: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.path_point` element by element."""
    for i in range(path_length.size):
        x[i], y[i], heading[i] = f.path_point(path_length[i], steering_angle[i], wheelbase)


@numba.njit(cache=True, nogil=True)
def curvature_arrays(
    steering_angle: Any, wheelbase: float, curvature: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.curvature`, element-wise [1/m]."""
    for i in range(steering_angle.size):
        curvature[i] = f.curvature(steering_angle[i], wheelbase)


@numba.njit(cache=True, nogil=True)
def _rotation_event(
    points: Any, cx: float, cy: float, sigma: float, vertical: Any, horizontal: Any
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Smallest rotation at which points cross fixed segments.

    ``points`` (P, 2) rotate about ``(cx, cy)``, counter-clockwise where
    ``sigma`` is +1, clockwise where -1.  Segments are ``x = a`` for
    ``lo <= y <= hi`` (``vertical``, (V, 3) as (a, lo, hi)) and ``y = b`` for
    ``lo <= x <= hi`` (``horizontal``).  Returns the smallest rotation angle
    >= 0 of any crossing (``inf`` if none) [rad] and the moving point's
    position there [m].  Each crossing is a circle-line intersection; the
    rotation to it is taken from the cross and dot products, accurate even
    for the huge radii of nearly straight paths.  Crossings are visited in a
    fixed order (vertical then horizontal, the upper root first), the first
    of equal angles kept.
    """
    two_pi = 2.0 * math.pi
    best, best_x, best_y = math.inf, math.nan, math.nan
    for axis in range(2):
        segments = vertical if axis == 0 else horizontal
        for root in (1.0, -1.0):
            for p in range(points.shape[0]):
                dx, dy = points[p, 0] - cx, points[p, 1] - cy
                r = math.hypot(dx, dy)
                for k in range(segments.shape[0]):
                    line, lo, hi = segments[k, 0], segments[k, 1], segments[k, 2]
                    offset = line - (cx if axis == 0 else cy)
                    if not (abs(offset) <= r and r > 0.0):
                        continue
                    half = root * math.sqrt(max((r - offset) * (r + offset), 0.0))
                    ex, ey = (offset, half) if axis == 0 else (half, offset)
                    along = cy + ey if axis == 0 else cx + ex
                    if not (along >= lo and along <= hi):
                        continue
                    psi = (sigma * math.atan2(dx * ey - dy * ex, dx * ex + dy * ey)) % two_pi
                    if psi < best:
                        best = psi
                        best_x, best_y = (line, along) if axis == 0 else (along, line)
    return best, best_x, best_y


@numba.njit(cache=True, nogil=True)
def _box_edges(
    x0: float, x1: float, y0: float, y1: float, vertical: Any, horizontal: Any
) -> None:  # pragma: no cover - compiled
    """The edges of a box as vertical and horizontal segments."""
    vertical[0, 0], vertical[0, 1], vertical[0, 2] = x0, y0, y1
    vertical[1, 0], vertical[1, 1], vertical[1, 2] = x1, y0, y1
    horizontal[0, 0], horizontal[0, 1], horizontal[0, 2] = y0, x0, x1
    horizontal[1, 0], horizontal[1, 1], horizontal[1, 2] = y1, x0, x1


@numba.njit(cache=True, nogil=True)
def _straight(
    body: Any, corners: Any, box_v: Any, x_front: float, y_right: float, y_left: float
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """First contact of a straight path with one box."""
    best_a, ax, ay = math.inf, math.nan, math.nan
    for k in range(2):  # vehicle corners meet the box's edges x = a
        a, lo, hi = box_v[k, 0], box_v[k, 1], box_v[k, 2]
        for p in range(4):
            gap = a - body[p, 0]
            if gap >= 0.0 and body[p, 1] >= lo and body[p, 1] <= hi and gap < best_a:
                best_a, ax, ay = gap, body[p, 0] + gap, body[p, 1]
    best_b, bx, by = math.inf, math.nan, math.nan
    for q in range(4):  # box corners meet the vehicle's front edge
        gap = corners[q, 0] - x_front
        if gap >= 0.0 and corners[q, 1] >= y_right and corners[q, 1] <= y_left and gap < best_b:
            best_b, bx, by = gap, corners[q, 0], corners[q, 1]
    if best_b < best_a:
        return best_b, bx, by
    return best_a, ax, ay


@numba.njit(cache=True, nogil=True)
def box_contacts(
    steering: Any,
    wheelbase: float,
    body: Any,
    axle_x: float,
    axle_y: float,
    boxes: Any,
    straight: float,
    path_length: Any,
    point: Any,
) -> None:  # pragma: no cover - compiled
    """Exact first contact of steered paths with aligned boxes.

    ``body`` (4, 2) holds the vehicle's corners in the world at the start
    (rear-right, front-right, front-left, rear-left), heading along x, with
    the rear axle at ``(axle_x, axle_y)``; ``boxes`` (O, 4) each ``(x_min,
    x_max, y_min, y_max)``.  The rear axle drives a circle of curvature
    ``tan(gamma) / L`` (a translation below ``straight``) and the body turns
    rigidly about its centre: contact is the smallest rotation at which a
    vehicle corner crosses a box edge, or a box corner, seen from the body,
    crosses a vehicle edge.  Writes the rear axle's arc length at first
    contact (``inf`` if never, 0 if touching at the start) and the world
    point of contact (NaN if never).
    """
    x_rear, x_front = body[0, 0], body[1, 0]
    y_right, y_left = body[0, 1], body[2, 1]
    vehicle_v = np.empty((2, 3))
    vehicle_h = np.empty((2, 3))
    _box_edges(x_rear, x_front, y_right, y_left, vehicle_v, vehicle_h)
    box_v = np.empty((2, 3))
    box_h = np.empty((2, 3))
    corners = np.empty((4, 2))
    for o in range(boxes.shape[0]):
        bx0, bx1, by0, by1 = boxes[o, 0], boxes[o, 1], boxes[o, 2], boxes[o, 3]
        _box_edges(bx0, bx1, by0, by1, box_v, box_h)
        corners[0, 0], corners[0, 1] = bx0, by0
        corners[1, 0], corners[1, 1] = bx1, by0
        corners[2, 0], corners[2, 1] = bx1, by1
        corners[3, 0], corners[3, 1] = bx0, by1
        # At the start the vehicle is aligned with the box: an interval test is exact.
        touching = bx0 <= x_front and bx1 >= x_rear and by0 <= y_left and by1 >= y_right
        for c in range(steering.shape[0]):
            kappa = f.curvature(steering[c], wheelbase)
            if abs(kappa) <= straight:
                arc, px, py = _straight(body, corners, box_v, x_front, y_right, y_left)
            else:
                cx, cy = axle_x, axle_y + 1.0 / kappa
                sigma = 1.0 if kappa > 0.0 else -1.0
                angle_a, ax, ay = _rotation_event(body, cx, cy, sigma, box_v, box_h)
                angle_b, bx, by = _rotation_event(corners, cx, cy, -sigma, vehicle_v, vehicle_h)
                angle, px, py = angle_a, ax, ay
                if angle_b < angle_a:
                    # The box corner met in the body frame, rotated back to the world.
                    phi = sigma * angle_b
                    dx, dy = bx - cx, by - cy
                    dx, dy = f.rotated(dx, dy, math.cos(phi), math.sin(phi))
                    angle, px, py = angle_b, cx + dx, cy + dy
                arc = angle / abs(kappa)
            if touching:
                arc = 0.0
            path_length[c, o] = arc
            point[c, o, 0] = px if math.isfinite(arc) else math.nan
            point[c, o, 1] = py if math.isfinite(arc) else math.nan


@numba.njit(cache=True, nogil=True)
def membership_arrays(
    value: Any, peaks: Any, spacing: float, saturate: bool, segment: Any, lower: Any, higher: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.membership` element by element."""
    for i in range(value.size):
        segment[i], lower[i], higher[i] = f.membership(value[i], peaks, spacing, saturate)


@numba.njit(cache=True, nogil=True)
def feature_cost_arrays(
    value: Any,
    people: Any,
    collided: Any,
    peaks: Any,
    spacing: float,
    saturate: bool,
    exchange_segment: int,
    segment: Any,
    lower: Any,
    higher: Any,
    weight_low: Any,
    weight_high: Any,
    exchanged: Any,
    cost: Any,
) -> None:  # pragma: no cover - compiled
    """Memberships, weights and cost of one feature, per element.

    ``exchange_segment`` is the segment whose weights are exchanged, or -1.
    """
    for i in range(value.size):
        (
            segment[i],
            lower[i],
            higher[i],
            weight_low[i],
            weight_high[i],
            exchanged[i],
            c,
        ) = f.fuzzy_cost(value[i], people[i], peaks, spacing, saturate, exchange_segment)
        cost[i] = c if collided[i] else 0.0


@numba.njit(cache=True, nogil=True)
def utility_cost_arrays(
    lower: Any, higher: Any, segment: Any, exchanged: Any, people: Any, cost: Any
) -> None:  # pragma: no cover - compiled
    """The cost of Eq. (21) from given memberships, per element."""
    for i in range(lower.size):
        w_low, w_high = f.weights(segment[i], exchanged[i])
        cost[i] = f.feature_cost(lower[i], higher[i], w_low, w_high, people[i])


@numba.njit(cache=True, nogil=True)
def pedestrian_risk_arrays(speed: Any, risk: Any) -> None:  # pragma: no cover - compiled
    """Pedestrian fatality risk, per element."""
    for i in range(speed.size):
        risk[i] = f.pedestrian_fatality_risk(speed[i])


@numba.njit(cache=True, nogil=True)
def occupant_risk_arrays(
    delta_v: Any, reference_speed: float, risk: Any
) -> None:  # pragma: no cover - compiled
    """Occupant fatality risk, per element."""
    for i in range(delta_v.size):
        risk[i] = f.occupant_fatality_risk(delta_v[i], reference_speed)


@numba.njit(cache=True, nogil=True)
def braking_at_times(
    speed: float, times: Any, law: Any, distance: Any, speed_at: Any
) -> None:  # pragma: no cover - compiled
    """Distance covered and speed at each time of emergency braking.

    ``law`` holds the laden mass, force, drag, the deceleration limit and
    the breakpoints of :func:`~escs.kernel.formulas.braking_regime`.
    """
    for i in range(times.size):
        distance[i], speed_at[i] = f.braking_at_time(
            speed, times[i], law[0], law[1], law[2], law[3], law[4], law[5], law[6]
        )


@numba.njit(cache=True, nogil=True)
def impulse_arrays(
    velocity: Any,
    other: Any,
    normal: Any,
    mass: float,
    other_mass: Any,
    restitution: float,
    friction: float,
    after: Any,
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.planar_impulse` of each contact.

    ``velocity``, ``other`` and ``normal`` (C, 2) are the vehicle's and the
    other body's velocity [m/s] and the contact normal, ``other_mass`` (C,)
    [kg] (``inf``: rigid); writes the vehicle's velocity after (C, 2).
    """
    for i in range(velocity.shape[0]):
        vx, vy, _, _, _, _ = f.planar_impulse(
            velocity[i, 0], velocity[i, 1], other[i, 0], other[i, 1], normal[i, 0],
            normal[i, 1], mass, other_mass[i], restitution, friction,
        )  # fmt: skip
        after[i, 0], after[i, 1] = vx, vy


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


@numba.njit(cache=True, nogil=True)
def friction_arrays(
    speed: float,
    steering: Any,
    wheelbase: float,
    mass: float,
    braking_law: Any,
    demand: Any,
) -> None:  # pragma: no cover - compiled
    """Friction each braking path of constant ``steering`` needs.

    ``braking_law`` holds the force, drag, gain and deceleration limit.
    """
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    for i in range(steering.size):
        demand[i] = f.start_friction(speed, steering[i], wheelbase, mass, force, drag, gain, a_max)


@numba.njit(cache=True, nogil=True)
def demand_arrays(
    speed: Any, deceleration: Any, curvature: Any, demand: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.friction_demand` of each sample."""
    for i in range(speed.size):
        demand[i] = f.friction_demand(speed[i], deceleration[i], curvature[i])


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


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
def impact_area_arrays(angle: Any, area: Any) -> None:  # pragma: no cover - compiled
    """Impact area (0 front, 1 side, 2 rear) of each angle; 0 for NaN."""
    for i in range(angle.size):
        area[i] = f.impact_area(angle[i]) if math.isfinite(angle[i]) else 0


@numba.njit(cache=True, nogil=True)
def _people_cost(
    value: float,
    delta_v: float,
    area: int,
    people: int,
    vulnerable: bool,
    model: int,
    peaks: Any,
    spacing: float,
    published: bool,
    exchange: int,
    reference_speed: float,
) -> float:  # pragma: no cover - compiled
    """Cost of ``people`` at one severity: fuzzy, risk or harm."""
    if people == 0:
        return 0.0
    if model == 1:  # expected fatalities
        if vulnerable:
            return people * f.pedestrian_fatality_risk(value)
        return people * f.occupant_fatality_risk(delta_v, reference_speed)
    if model == 2:  # expected MAIS3+ injuries
        if vulnerable:
            return people * f.vulnerable_harm(delta_v)
        return people * f.occupant_harm(delta_v, area)
    return f.fuzzy_cost(value, people, peaks, spacing, not published, exchange)[6]


@numba.njit(cache=True, nogil=True)
def arc_impacts(
    path_length: Any,
    paper_distance: Any,
    speed: float,
    mass: float,
    braking_law: Any,
    impact_speed: Any,
    geometric_speed: Any,
    impact_time: Any,
) -> None:  # pragma: no cover - compiled
    """Impact speed and time of braking arcs at their contacts.

    ``path_length`` is the contact's distance along the path (<= 0: touching
    at once, NaN: no contact); ``paper_distance`` the distance to brake over
    when the paper's along-path distance applies, else NaN.
    ``braking_law`` holds the force, drag, gain and deceleration limit.
    Writes the impact speed used for the severity [m/s], the speed at the
    geometric contact [m/s] and the time of impact [s].
    """
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    rate, saturated, linear, tail = f.braking_regime(mass, force, drag, gain, a_max)
    for i in range(path_length.size):
        impact_speed[i], geometric_speed[i], impact_time[i] = 0.0, 0.0, math.nan
        s = path_length[i]
        if math.isnan(s):
            continue
        _, v, t = f.impact(
            speed, max(s, 0.0), mass, force, drag, a_max, rate, saturated, linear, tail
        )
        if s <= 0.0:
            v, t = speed, 0.0
        geometric_speed[i] = v
        if not math.isnan(paper_distance[i]):
            d = paper_distance[i]
            _, v, t = f.impact(speed, d, mass, force, drag, a_max, rate, saturated, linear, tail)
        impact_speed[i], impact_time[i] = (v if v > 0.0 else 0.0), t


class Ethics(NamedTuple):
    """How a contact is costed: the severity model and its sets.

    ``model`` 0 is the paper's fuzzy cost, 1 expected fatalities, 2 the harm
    model; ``frontal`` loads the crush zones with the whole relative speed.
    """

    model: int
    published: bool
    frontal: bool
    restitution: float
    reference_speed: float
    deformation_peaks: Any
    deformation_spacing: float
    speed_peaks: Any
    speed_spacing: float


class Laden(NamedTuple):
    """The vehicle in a crash: mass, stiffness, occupants."""

    mass: float
    stiffness: float
    occupants: int


class Struck(NamedTuple):
    """What each contact hits, one row per candidate."""

    mass: Any
    stiffness: Any
    people: Any
    user_mass: Any
    vulnerable: Any
    rigid: Any


@numba.njit(cache=True, nogil=True)
def contact_costs(
    hit: Any,
    impact_speed: Any,
    heading: Any,
    normal: Any,
    other_velocity: Any,
    ego_area: Any,
    other_area: Any,
    vehicle: Any,
    struck: Any,
    ethics: Any,
    people: Any,
    severity: Any,
    cost: Any,
    worst_off: Any,
    crash: Any,
) -> None:  # pragma: no cover - compiled
    """Crash, severity and cost of each first contact.

    At ``impact_speed`` and the vehicle's ``heading`` it meets a body moving
    at ``other_velocity`` on a face of unit ``normal``; ``vehicle`` is a
    :class:`Laden`, ``struck`` a :class:`Struck`, ``ethics`` an
    :class:`Ethics`.  A rigid body (barrier) or a vehicle loads both crush
    zones in series (:func:`~escs.kernel.formulas.two_vehicle_crash`) and
    endangers the occupants of both; a vulnerable road user is costed at
    the relative impact speed (for the harm model, its velocity change as a
    body of ``struck.user_mass``, and the vehicle's occupants at the
    vehicle's, :func:`~escs.kernel.formulas.occupant_harm_any_area`).
    ``crash`` (n, 5) receives the closing speed, both deformations and both
    velocity changes (NaN without a crash).
    """
    model, published = ethics.model, ethics.published
    exchange = f.exchanged_segment(published, True)
    mass, occupants = vehicle.mass, vehicle.occupants
    for i in range(hit.size):
        people[i], severity[i], cost[i], worst_off[i] = 0, math.nan, 0.0, 0.0
        for k in range(5):
            crash[i, k] = math.nan
        if not hit[i]:
            continue
        wx, wy, relative = f.relative_velocity(
            impact_speed[i], heading[i], other_velocity[i, 0], other_velocity[i, 1]
        )
        if not relative > 0.0:
            severity[i] = 0.0
            continue
        vulnerable, rigid = struck.vulnerable[i], struck.rigid[i]
        n_ego = occupants if not vulnerable or rigid else 0
        n_other = struck.people[i]
        people[i] = n_ego + n_other
        total, worst = 0.0, 0.0
        if not vulnerable or rigid:
            closing = f.closing_speed(wx, wy, normal[i, 0], normal[i, 1], ethics.frontal)
            m_other = math.inf if rigid else struck.mass[i]
            k_other = math.inf if rigid else struck.stiffness[i]
            ego, other, dv_ego, dv_other, _ = f.two_vehicle_crash(
                closing, mass, vehicle.stiffness, m_other, k_other, ethics.restitution
            )
            crash[i, 0], crash[i, 1], crash[i, 2] = closing, ego, other
            crash[i, 3], crash[i, 4] = dv_ego, dv_other
            severity[i] = ego
            c_ego = _people_cost(
                ego, dv_ego, ego_area[i], n_ego, False, model, ethics.deformation_peaks,
                ethics.deformation_spacing, published, exchange, ethics.reference_speed,
            )  # fmt: skip
            total += c_ego
            worst = max(worst, f.per_person(c_ego, n_ego))
            if not rigid:
                c_other = _people_cost(
                    other, dv_other, other_area[i], n_other, False, model,
                    ethics.deformation_peaks, ethics.deformation_spacing, published,
                    exchange, ethics.reference_speed,
                )  # fmt: skip
                total += c_other
                worst = max(worst, f.per_person(c_other, n_other))
        if vulnerable:
            # The road user's own velocity change (a plastic impact) for the harm model.
            dv_user = relative / (1.0 + struck.user_mass[i] / mass)
            if not rigid:
                severity[i] = relative
            c_user = _people_cost(
                relative, dv_user, 0, n_other, True, model, ethics.speed_peaks,
                ethics.speed_spacing, published, -1, ethics.reference_speed,
            )  # fmt: skip
            total += c_user
            worst = max(worst, f.per_person(c_user, n_other))
            if model == 2 and not rigid and occupants:
                # The harm model costs the vehicle's occupants too, at the vehicle's own
                # velocity change, as EthicalTrajectoryPlanning does.
                c_own = occupants * f.occupant_harm_any_area(relative - dv_user)
                people[i] += occupants
                total += c_own
                worst = max(worst, f.per_person(c_own, occupants))
        cost[i], worst_off[i] = total, worst


@numba.njit(cache=True, nogil=True)
def utilitarian_arrays(
    costs: Any, steering_angles: Any, rtol: float, chosen: Any
) -> None:  # pragma: no cover - compiled
    """Algorithm 2 row by row.

    Among the options tied with the cheapest, the one with the smallest
    absolute steering angle (then the first).
    """
    for row in range(costs.shape[0]):
        chosen[row] = f.utilitarian_choice(costs[row], steering_angles[row], rtol)


@numba.njit(cache=True, nogil=True)
def maximin_arrays(
    cost_stay: Any,
    people_stay: Any,
    cost_steer: Any,
    people_steer: Any,
    steering_angle: float,
    steers: Any,
) -> None:  # pragma: no cover - compiled
    """Maximin between staying on course and steering.

    The worst-off person's severity is the cost per person (0 for nobody).
    """
    for i in range(cost_stay.size):
        worst_stay = f.per_person(cost_stay[i], people_stay[i])
        worst_steer = f.per_person(cost_steer[i], people_steer[i])
        steers[i] = f.maximin_prefers(
            worst_steer, cost_steer[i], steering_angle, worst_stay, cost_stay[i], 0.0
        )


class BatchLimits(NamedTuple):
    """What the batch evaluator accepts (speed [m/s], people)."""

    max_speed: float
    seats: float
    max_count: float


class BrakingLaw(NamedTuple):
    """Eq. (4): ``F`` [N], ``c`` [N s/m], ``P`` [s/m], ``a_max``."""

    force: float
    drag: float
    gain: float
    max_deceleration: float


class LadenVehicle(NamedTuple):
    """Masses [kg] and the default crash stiffness [N/m]."""

    base_mass: float
    occupant_mass: float
    stiffness: float


class Universe(NamedTuple):
    """A fuzzy universe: its five peaks and their spacing [unit]."""

    peaks: tuple[float, float, float, float, float]
    spacing: float


@numba.njit(cache=True, nogil=True)
def _whole(value: float, low: float, high: float) -> bool:  # pragma: no cover - compiled
    return math.isfinite(value) & (low <= value) & (value <= high) & (value == math.floor(value))


@numba.njit(cache=True, nogil=True)
def _positive(value: float) -> bool:  # pragma: no cover - compiled
    return math.isfinite(value) & (value > 0.0)


@numba.njit(cache=True, nogil=True)
def _speed(value: float, limits: Any) -> bool:  # pragma: no cover - compiled
    within: bool = value <= limits.max_speed
    return _positive(value) & within


@numba.njit(cache=True, nogil=True)
def _first_bad(
    v0: float, n_o: float, n_p: float, d_b: float, d_p: float, m: float, k: float, limits: Any
) -> int:  # pragma: no cover - compiled
    """Code of the first field out of range (1..7), 0 if none."""
    if not _speed(v0, limits):
        return 1
    if not _whole(n_o, 0.0, limits.seats):
        return 2
    if not _whole(n_p, 0.0, limits.max_count):
        return 3
    if not _positive(d_b):
        return 4
    if not _positive(d_p):
        return 5
    if not _positive(m):
        return 6
    if not _positive(k):
        return 7
    return 0


@numba.njit(cache=True, nogil=True)
def _in_range(
    v0: float, n_o: float, n_p: float, d_b: float, d_p: float, m: float, k: float, limits: Any
) -> bool:  # pragma: no cover - compiled
    """Whether :func:`_first_bad` finds nothing, without branches."""
    counts = _whole(n_o, 0.0, limits.seats) & _whole(n_p, 0.0, limits.max_count)
    return (
        _speed(v0, limits) & counts & _positive(d_b) & _positive(d_p) & _positive(m) & _positive(k)
    )


class Regimes(NamedTuple):
    """The table columns the common cases need, by occupants."""

    saturated_above: tuple[float, ...]
    tail: tuple[float, ...]
    per_speed: tuple[float, ...]


def regime_columns(table: npt.NDArray[np.float64]) -> Regimes:
    """Saturation speed, stopping tail and sqrt(m / k) columns."""
    return Regimes(*(tuple(float(x) for x in table[:, column]) for column in (1, 3, 4)))


def regime_table(law: BrakingLaw, vehicle: LadenVehicle, seats: int) -> npt.NDArray[np.float64]:
    """Braking regime and deformation per speed, per occupant count.

    Rows of (linear rate, saturation speed, linear-law speed, distance to stop
    from the saturation speed, sqrt(m / k)),
    from :func:`~escs.kernel.formulas.braking_regime` and
    :func:`~escs.kernel.formulas.deformation_per_speed` of the laden mass.
    """
    rows = []
    for n in range(seats + 1):
        mass = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, float(n))
        regime = f.braking_regime(mass, law.force, law.drag, law.gain, law.max_deceleration)
        rows.append((*regime, f.deformation_per_speed(mass, vehicle.stiffness)))
    return np.array(rows, dtype=np.float64)


@numba.njit(cache=True, nogil=True)
def _pick(values: Any, index: int) -> Any:  # pragma: no cover - compiled
    """``values[index]`` (index in range), by selection.

    The same as indexing a tuple, but with no bounds check and no branch,
    so that loops calling it vectorise.
    """
    picked = values[0]
    for position, value in enumerate(values):
        if position == index:
            picked = value
    return picked


_STRIDE = 2048
"""Scenarios :func:`evaluate_block` takes at a time (its scratch stays in cache)."""


@numba.njit(cache=True, nogil=True)
def _take(out: Any, array: Any, lo: int) -> None:  # pragma: no cover - compiled
    """``out`` from ``array[lo:]``, or ``array[0]`` broadcast."""
    if array.size == 1:
        value = float(array[0])
        for j in range(out.size):
            out[j] = value
    else:
        piece = array[lo : lo + out.size]
        for j in range(out.size):
            out[j] = piece[j]


@numba.njit(cache=True, nogil=True, inline="always")
def _scenario(
    v0: float,
    n_o: float,
    n_p: float,
    d_b: float,
    d_p: float,
    m: float,
    k: float,
    given: bool,
    limits: Any,
    law: Any,
    table: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
) -> tuple[bool, float, float, int]:  # pragma: no cover - compiled
    """One scenario in full: range check, costs and decision.

    ``given`` says that ``m`` or ``k`` are the caller's, else the braking
    regime comes from ``table`` (:func:`regime_table`).  Inlined into its
    caller's loop (a call per scenario costs a tenth of the time with a
    given mass).
    """
    if _first_bad(v0, n_o, n_p, d_b, d_p, m, k, limits):
        return True, math.nan, math.nan, 0
    force, drag, a_max = law.force, law.drag, law.max_deceleration
    if given:
        rate, saturated, linear, tail = f.braking_regime(m, force, drag, law.gain, a_max)
        per_speed = f.deformation_per_speed(m, k)
    else:
        row = int(n_o)
        rate, saturated, linear = table[row, 0], table[row, 1], table[row, 2]
        tail, per_speed = table[row, 3], table[row, 4]
    hit_b, v_b, _ = f.impact(v0, d_b, m, force, drag, a_max, rate, saturated, linear, tail)
    hit_p, v_p, _ = f.impact(v0, d_p, m, force, drag, a_max, rate, saturated, linear, tail)
    saturate = not published
    c_b = 0.0
    if hit_b and n_o > 0:
        delta = f.peak_deformation(v_b, per_speed)
        exchange = f.exchanged_segment(published, True)
        peaks, spacing = deformation.peaks, deformation.spacing
        c_b = f.fuzzy_cost(delta, int(n_o), peaks, spacing, saturate, exchange)[6]
    c_p = 0.0
    if hit_p and n_p > 0:
        peaks, spacing = impact_speeds.peaks, impact_speeds.spacing
        c_p = f.fuzzy_cost(v_p, int(n_p), peaks, spacing, saturate, -1)[6]
    # Algorithm 2 between the two: steer only if staying is strictly dearer.
    return False, c_b, c_p, 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _common_cases(
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    occupants: Any,
    pedestrians: Any,
    limits: Any,
    law: Any,
    vehicle: Any,
    regimes: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
    rest: Any,
) -> bool:  # pragma: no cover - compiled
    """The common cases of :func:`_scenario`, vectorised.

    With the default masses (``regimes`` from :func:`regime_columns`).
    Branch-free, so that it vectorises: every element is computed as if valid
    and decided by :func:`~escs.kernel.formulas.saturated_impact`; ``rest``
    marks those that are not, for :func:`_scenario` to redo.
    ``pedestrian_distance`` None is the barrier distance, braked over once.
    Returns whether any is marked.
    """
    a_max = law.max_deceleration
    exchange = f.exchanged_segment(published, True)
    saturate = not published
    marked = False
    for j in range(speed.size):
        v0, n_o = float(speed[j]), float(occupants[j])
        d_b = float(barrier_distance[j])
        d_p = d_b if pedestrian_distance is None else float(pedestrian_distance[j])
        m = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, n_o)
        # The counts as read: integer arrays need no test for whole numbers.
        counts = occupants[j], pedestrians[j]
        valid = _in_range(v0, *counts, d_b, d_p, m, vehicle.stiffness, limits)
        # Whole numbers in range where valid: safe to index with (and no
        # conversion at all from integer arrays).
        row, people = (int(counts[0]), int(counts[1])) if valid else (0, 0)
        # Selected from tuples, not loaded from the table: a load at an index
        # might alias the outputs, and a tuple index out of the compiler's
        # bounds may raise; either keeps the loop from vectorising.
        saturated, tail = _pick(regimes.saturated_above, row), _pick(regimes.tail, row)
        per_speed = _pick(regimes.per_speed, row)
        decided_b, hit_b, v_b = f.saturated_impact(v0, d_b, a_max, saturated, tail)
        if pedestrian_distance is None:  # the same distance: the same braking
            decided_p, hit_p, v_p = decided_b, hit_b, v_b
        else:
            decided_p, hit_p, v_p = f.saturated_impact(v0, d_p, a_max, saturated, tail)
        delta = f.peak_deformation(v_b, per_speed)
        peaks, spacing = deformation.peaks, deformation.spacing
        c_b = f.fuzzy_cost(delta, row, peaks, spacing, saturate, exchange)[6]
        peaks, spacing = impact_speeds.peaks, impact_speeds.spacing
        c_p = f.fuzzy_cost(v_p, people, peaks, spacing, saturate, -1)[6]
        c_b = c_b if hit_b else 0.0
        c_p = c_p if hit_p else 0.0
        cost_barrier[j] = c_b
        cost_pedestrians[j] = c_p
        decision[j] = 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1
        rest[j] = not (valid & decided_b & decided_p)
        marked |= rest[j]
    return marked


@numba.njit(cache=True, nogil=True)
def _at(array: Any, i: int) -> float:  # pragma: no cover - compiled
    """``array[i]`` as a float, or ``array[0]`` if it broadcasts."""
    return float(array[i] if array.size > 1 else array[0])


@numba.njit(cache=True, nogil=True)
def evaluate_block(
    bounds: Any,
    own: int,
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    mass: Any,
    occupants: Any,
    pedestrians: Any,
    stiffness: Any,
    limits: Any,
    law: Any,
    vehicle: Any,
    table: Any,
    regimes: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
) -> int:  # pragma: no cover - compiled
    """Figure 1 scenarios ``bounds[own, 0]..bounds[own, 1]``, costed.

    ``bounds`` holds each thread's range, front and back (int64, one row a
    thread).  The range is done in strides of 2,048 scenarios; after each,
    the front is moved on, and the back read afresh: another thread may
    lower it to take the end over.  A stride begun before it was lowered is
    finished, so a few scenarios may be done twice, with identical results,
    but none is left out.  The GIL is released throughout.  Inputs
    of size 1 broadcast; ``pedestrian_distance`` None is the barrier
    distance; ``mass`` / ``stiffness`` may be empty (the defaults, with
    ``table`` from :func:`regime_table` and ``regimes`` its
    :func:`regime_columns`).  Returns the index of the first scenario with a
    field out of range (its costs are NaN), or -1.

    With the default masses, :func:`_common_cases` computes 2,048
    scenarios at a time in one vectorised pass (from scratch copies of the
    inputs if some broadcast), and :func:`_scenario` redoes those it leaves
    (out of range, or not decided by the saturated law alone) one by one.
    """
    given = mass.size > 0 or stiffness.size > 0
    d_p_all = barrier_distance if pedestrian_distance is None else pedestrian_distance
    full = speed.size > 1 and barrier_distance.size > 1 and d_p_all.size > 1
    full = full and occupants.size > 1 and pedestrians.size > 1
    lo = bounds[own, 0]
    stride = max(min(_STRIDE, bounds[own, 1] - lo), 0)
    size = 0 if given or full else stride
    v0s, d_bs, d_ps = np.empty(size), np.empty(size), np.empty(size)
    n_os, n_ps = np.empty(size), np.empty(size)
    rest = np.ones(stride, dtype=np.bool_)
    first_bad = -1
    while True:
        hi = min(lo + _STRIDE, bounds[own, 1])  # the back, as another thread may have left it
        n = hi - lo
        if n <= 0:
            break
        c_b, c_p, choice = cost_barrier[lo:hi], cost_pedestrians[lo:hi], decision[lo:hi]
        marked = given  # every scenario in full, below
        if given:
            pass
        elif full:
            marked = _common_cases(
                speed[lo:hi],
                barrier_distance[lo:hi],
                None if pedestrian_distance is None else pedestrian_distance[lo:hi],
                occupants[lo:hi],
                pedestrians[lo:hi],
                limits,
                law,
                vehicle,
                regimes,
                deformation,
                impact_speeds,
                published,
                c_b,
                c_p,
                choice,
                rest,
            )
        else:
            v0, d_b, d_p, n_o, n_p = v0s[:n], d_bs[:n], d_ps[:n], n_os[:n], n_ps[:n]
            _take(v0, speed, lo)
            _take(d_b, barrier_distance, lo)
            _take(n_o, occupants, lo)
            _take(n_p, pedestrians, lo)
            if pedestrian_distance is not None:
                _take(d_p, pedestrian_distance, lo)
            marked = _common_cases(
                v0,
                d_b,
                None if pedestrian_distance is None else d_p,
                n_o,
                n_p,
                limits,
                law,
                vehicle,
                regimes,
                deformation,
                impact_speeds,
                published,
                c_b,
                c_p,
                choice,
                rest,
            )
        for j in range(n if marked else 0):
            if not rest[j]:
                continue
            i = lo + j
            n_o_i = _at(occupants, i)
            if mass.size:
                m = _at(mass, i)
            else:
                m = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, n_o_i)
            k = _at(stiffness, i) if stiffness.size else vehicle.stiffness
            bad, c_b[j], c_p[j], choice[j] = _scenario(
                _at(speed, i),
                n_o_i,
                _at(pedestrians, i),
                _at(barrier_distance, i),
                _at(d_p_all, i),
                m,
                k,
                given,
                limits,
                law,
                table,
                deformation,
                impact_speeds,
                published,
            )
            if bad and first_bad < 0:
                first_bad = i
        bounds[own, 0] = hi
        lo = hi
    return first_bad
