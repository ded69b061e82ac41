"""First contact with moving road users, compiled (Numba).

The vehicle brakes along a constant-steering path
(:func:`~escs.kernel.formulas.braking_at_time`,
:func:`~escs.kernel.formulas.path_point`); every other body is a convex
polygon that stands still or follows time-stamped poses, interpolated
linearly.  The first contact of each pair is found by conservative
advancement: the separating-axis gap ``g`` between the two polygons is a
lower bound on their distance, and no point of either moves faster than a
bound ``V``, so no contact can happen within ``g / V``; the search steps by
that, and refines a gap that turns negative by bisection to
:data:`~escs.kernel.formulas.CONTACT_TIME_TOLERANCE`.  It never steps over a
contact, however short; a pass closer than the closing-rate bound times the
tolerance counts as a contact.

The step is the longer of two safe ones: ``g / V``, and the time the
separation along the axis of the gap can take to close at the speed the two
bodies can approach along it: the vehicle's rear axle along its heading
projected on the axis (the heading turns by at most the path's curvature
times the distance driven), its rotation about the rear axle and the body's
point speed.  A path that runs beside a wall so steps in long strides
instead of gap-sized ones (conservative advancement with a directional
bound, as in Mirtich's and Zhang et al.'s continuous collision detection).

World frame of the caller; headings in radians; polygons counter-clockwise.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np

from escs.kernel import formulas as f
from escs.kernel import trajectories  # imports compiled, which registers the formulas
from escs.kernel.compiled import counted, uncounted
from escs.kernel.sorting import stable_order

__all__ = [
    "MAX_STEPS",
    "Bodies",
    "Ego",
    "Found",
    "box_normals",
    "contact_axes",
    "grown_outlines",
    "moving_contacts",
    "pair_gaps",
    "polygon_gaps",
    "search_order",
]


MAX_STEPS = 10_000_000
"""Most steps of the advancement in one call, over all its pairs (a few seconds)."""

_FLUSH = 1e-6
"""Vertices within this of the farthest along an axis form a face [m]."""


@numba.njit(cache=True, nogil=True, inline="always")
def _normals(polygon: Any, size: int, out: Any) -> None:  # pragma: no cover - compiled
    """Unit outward normal of each edge (zero if degenerate)."""
    for i in range(size):
        j = i + 1 if i + 1 < size else 0
        ex, ey = polygon[j, 0] - polygon[i, 0], polygon[j, 1] - polygon[i, 1]
        norm = math.hypot(ex, ey)
        if norm == 0.0:
            out[i, 0], out[i, 1] = 0.0, 0.0
        else:  # outward for a counter-clockwise polygon
            out[i, 0], out[i, 1] = ey / norm, -ex / norm


@numba.njit(cache=True, nogil=True, inline="always")
def _face_gap(
    p: Any, i: int, nx: float, ny: float, q: Any, n_q: int
) -> float:  # pragma: no cover - compiled
    """Gap of ``q`` beyond face ``i`` of ``p``, along its normal [m]."""
    lowest = math.inf
    for k in range(n_q):
        lowest = min(lowest, q[k, 0] * nx + q[k, 1] * ny)
    gap: float = lowest - (p[i, 0] * nx + p[i, 1] * ny)
    return gap


@numba.njit(cache=True, nogil=True, inline="always")
def _sat_faces(
    a: Any, normals_a: Any, size_a: int, b: Any, normals_b: Any, size_b: int
) -> tuple[float, float, float, int]:  # pragma: no cover - compiled
    """:func:`_sat` of two polygons whose edge normals are known."""
    best, best_x, best_y, owner = -math.inf, 1.0, 0.0, 0
    for side in range(2):
        if side == 0:
            p, normals, n_p, q, n_q = a, normals_a, size_a, b, size_b
        else:
            p, normals, n_p, q, n_q = b, normals_b, size_b, a, size_a
        for i in range(n_p):
            nx, ny = normals[i, 0], normals[i, 1]
            if nx == 0.0 and ny == 0.0:
                continue
            gap = _face_gap(p, i, nx, ny, q, n_q)
            if gap > best:
                best, owner = gap, side
                best_x, best_y = (nx, ny) if side == 0 else (-nx, -ny)
    return best, best_x, best_y, owner


@numba.njit(cache=True, nogil=True)
def _sat(
    a: Any, size_a: int, b: Any, size_b: int
) -> tuple[float, float, float, int]:  # pragma: no cover - compiled
    """Largest separating-axis gap of two convex polygons.

    Returns the gap [m] (> 0 apart, <= 0 touching), the unit axis that
    gives it, pointing from ``a`` towards ``b``, and whose face it is
    (0: of ``a``, 1: of ``b``).
    """
    normals_a, normals_b = np.empty((size_a, 2)), np.empty((size_b, 2))
    _normals(a, size_a, normals_a)
    _normals(b, size_b, normals_b)
    return _sat_faces(a, normals_a, size_a, b, normals_b, size_b)


@counted
def _support(
    a: Any, size_a: int, b: Any, size_b: int, ux: float, uy: float, owner: int
) -> tuple[float, float]:  # pragma: no cover - compiled
    """The point of contact: the middle of the touching features.

    Along the axis ``(ux, uy)`` from ``a`` towards ``b``, the touching
    feature of ``a`` is its vertices farthest along it and that of ``b``
    its nearest (a vertex, or a face when several tie within
    :data:`_FLUSH` m); the point lies midway between the two across the
    axis and in the middle of their overlap along the face, so a face
    flush against a face touches at the middle of the shared segment, a
    corner at the corner.  ``owner`` (whose face the axis is) is unused:
    the rule is the same for either.
    """
    high, low = -math.inf, math.inf
    for k in range(size_a):
        high = max(high, a[k, 0] * ux + a[k, 1] * uy)
    for k in range(size_b):
        low = min(low, b[k, 0] * ux + b[k, 1] * uy)
    tx, ty = -uy, ux
    lo_a, hi_a, lo_b, hi_b = math.inf, -math.inf, math.inf, -math.inf
    for k in range(size_a):
        if a[k, 0] * ux + a[k, 1] * uy >= high - _FLUSH:
            along = a[k, 0] * tx + a[k, 1] * ty
            lo_a, hi_a = min(lo_a, along), max(hi_a, along)
    for k in range(size_b):
        if b[k, 0] * ux + b[k, 1] * uy <= low + _FLUSH:
            along = b[k, 0] * tx + b[k, 1] * ty
            lo_b, hi_b = min(lo_b, along), max(hi_b, along)
    lo, hi = max(lo_a, lo_b), min(hi_a, hi_b)
    if lo > hi:  # the features miss each other along the face: between their ends
        lo, hi = (hi_a, lo_b) if hi_a < lo_b else (hi_b, lo_a)
    along, across = 0.5 * (lo + hi), 0.5 * (high + low)
    return along * tx + across * ux, along * ty + across * uy


@counted
def _least_approach(
    a: Any,
    b: Any,
    size_b: int,
    wx: float,
    wy: float,
    slack: float,
    faces: Any,
    ux: float,
    uy: float,
    owner: int,
) -> tuple[float, float, int]:  # pragma: no cover - compiled
    """The contact's axis where several separate the touching bodies.

    Among the face normals of ``a`` (4 corners) and ``b`` whose gap lies
    within ``slack`` of the largest, the one along which the relative
    velocity ``(wx, wy)`` of ``a`` approaches ``b`` the least: a corner
    sliding along a face onto the flush face of the next body meets that
    face, not its own front (a vertex-to-vertex touch has no one normal).
    Returns ``(ux, uy, owner)``, unchanged where one axis stands out.
    """
    normals_a, normals_b = faces[-2], faces[-1]
    _normals(a, 4, normals_a)
    _normals(b, size_b, normals_b)
    best = _sat_faces(a, normals_a, 4, b, normals_b, size_b)[0]
    least = wx * ux + wy * uy
    for side in range(2):
        p, normals, n_p, q, n_q = (
            (a, normals_a, 4, b, size_b) if side == 0 else (b, normals_b, size_b, a, 4)
        )
        for i in range(n_p):
            nx, ny = normals[i, 0], normals[i, 1]
            if nx == 0.0 and ny == 0.0:
                continue
            if _face_gap(p, i, nx, ny, q, n_q) < best - slack:
                continue
            mx, my = (nx, ny) if side == 0 else (-nx, -ny)  # from a towards b
            approach = wx * mx + wy * my
            if approach < least - 1e-9:
                least, ux, uy, owner = approach, mx, my, side
    return ux, uy, owner


@numba.njit(cache=True, nogil=True)
def contact_axes(
    corners: Any, outlines: Any, sizes: Any, normal: Any, point: Any
) -> None:  # pragma: no cover - compiled
    """Contacted face and touching vertex of vehicles at contact.

    ``corners`` (C, 4, 2) are the vehicle's at the contact pose,
    ``outlines`` (C, P, 2) with ``sizes`` (C,) vertices what it touches.
    Writes the unit normal of the face of contact, from the vehicle towards
    the other body, and the touching vertex.
    """
    for i in range(corners.shape[0]):
        _, ux, uy, owner = _sat(corners[i], 4, outlines[i], sizes[i])
        normal[i, 0], normal[i, 1] = ux, uy
        point[i, 0], point[i, 1] = _support(corners[i], 4, outlines[i], sizes[i], ux, uy, owner)


@numba.njit(cache=True, nogil=True)
def box_normals(
    steering: Any,
    arc: Any,
    wheelbase: float,
    body: Any,
    start: Any,
    boxes: Any,
    normal: Any,
) -> None:  # pragma: no cover - compiled
    """Contacted face of aligned boxes, at the contact poses.

    ``arc`` (C,) is the rear axle's path length at contact, ``boxes`` (C, 4)
    each ``(x_min, x_max, y_min, y_max)``; writes the unit normal of the face
    of contact, from the vehicle towards the box.
    """
    ego = body.copy()
    corners = np.empty((4, 2))
    for i in range(steering.shape[0]):
        x, y, h = f.path_point(max(arc[i], 0.0), steering[i], wheelbase)
        x, y = f.rotated(x, y, math.cos(start[2]), math.sin(start[2]))
        _place(body, 4, start[0] + x, start[1] + y, start[2] + h, ego)
        x0, x1, y0, y1 = boxes[i, 0], boxes[i, 1], boxes[i, 2], boxes[i, 3]
        corners[0, 0], corners[0, 1] = x0, y0
        corners[1, 0], corners[1, 1] = x1, y0
        corners[2, 0], corners[2, 1] = x1, y1
        corners[3, 0], corners[3, 1] = x0, y1
        _, ux, uy, _ = _sat(ego, 4, corners, 4)
        normal[i, 0], normal[i, 1] = ux, uy


@numba.njit(cache=True, nogil=True)
def pair_gaps(corners: Any, outlines: Any, sizes: Any, gaps: Any) -> None:  # pragma: no cover
    """Separating-axis gap of each vehicle to its polygon [m].

    ``corners`` (C, 4, 2), ``outlines`` (C, P, 2) with ``sizes`` (C,).
    """
    for i in range(corners.shape[0]):
        gaps[i] = _sat(corners[i], 4, outlines[i], sizes[i])[0]


@numba.njit(cache=True, nogil=True)
def polygon_gaps(corners: Any, outlines: Any, sizes: Any, gaps: Any) -> None:  # pragma: no cover
    """Separating-axis gap of 4 corners to each polygon [m]."""
    for b in range(outlines.shape[0]):
        gaps[b] = _sat(corners, 4, outlines[b], sizes[b])[0]


@numba.njit(cache=True, nogil=True)
def grown_outlines(
    outlines: Any, sizes: Any, clearance: float
) -> tuple[Any, Any]:  # pragma: no cover - compiled
    """Every polygon grown by ``clearance`` on every side.

    Each face moves out by ``clearance`` along its normal.  A corner where
    the boundary turns by ``phi`` is split into ``ceil(phi / 90 deg)``
    equal turns, and each is a mitre: the meeting point of the two moved
    faces, at most ``clearance * sqrt(2)`` from the corner.  So a box
    grows into the box ``clearance`` larger on every side, a segment into
    a rectangle with square ends, and the grown polygon holds every point
    within ``clearance`` of the polygon, none farther than ``clearance *
    sqrt(2)``; a single point grows into the square of side ``2 clearance``.
    ``outlines`` (B, P, 2) with ``sizes`` (B,) must be convex and
    counter-clockwise, as :class:`~escs.planning.world.Obstacle`'s are
    (ValueError otherwise).  Returns the padded polygons (B, P + 4, 2),
    counter-clockwise, and their sizes (B,); ``clearance`` 0 returns copies.
    """
    count = outlines.shape[0]
    if clearance == 0.0:
        return outlines.copy(), sizes.copy()
    out = np.zeros((count, outlines.shape[1] + 4, 2))
    counts = np.zeros(count, dtype=np.int64)
    quarter = 0.5 * math.pi
    for b in range(count):
        size = sizes[b]
        ring = np.empty((size, 2))  # the distinct vertices, in order
        n = 0
        for k in range(size):
            j = k + 1 if k + 1 < size else 0
            if outlines[b, k, 0] != outlines[b, j, 0] or outlines[b, k, 1] != outlines[b, j, 1]:
                ring[n, 0], ring[n, 1] = outlines[b, k, 0], outlines[b, k, 1]
                n += 1
        if n == 0:  # one point: the square of side 2 clearance around it
            for k, (sx, sy) in enumerate(((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))):
                out[b, k, 0] = outlines[b, 0, 0] + sx * clearance
                out[b, k, 1] = outlines[b, 0, 1] + sy * clearance
            counts[b] = 4
            continue
        normals = np.empty((n, 2))
        _normals(ring, n, normals)
        total = 0.0  # the boundary's whole turn: 2 pi when convex and counter-clockwise
        m = 0
        for k in range(n):
            ax, ay = normals[k - 1, 0], normals[k - 1, 1]  # the face into corner k
            bx, by = normals[k, 0], normals[k, 1]  # the face out of it
            if n == 2:
                turn = math.pi  # a segment's end: a half turn, whatever rounding says
            else:
                turn = math.atan2(ax * by - ay * bx, ax * bx + ay * by)
                if turn < -1e-9:
                    total = math.nan  # turns the other way: not convex, or clockwise
                    break
                turn = max(turn, 0.0)  # collinear faces, rounded
            total += turn
            pieces = max(math.ceil(turn / quarter - 1e-9), 0)
            if m + pieces > out.shape[1]:
                break  # not convex: refused below
            px, py = ax, ay
            for piece in range(1, pieces + 1):
                if piece == pieces:
                    qx, qy = bx, by
                else:
                    angle = turn * piece / pieces
                    qx, qy = f.rotated(ax, ay, math.cos(angle), math.sin(angle))
                scale = clearance / (1.0 + px * qx + py * qy)
                out[b, m, 0] = ring[k, 0] + scale * (px + qx)
                out[b, m, 1] = ring[k, 1] + scale * (py + qy)
                m += 1
                px, py = qx, qy
        if not abs(total - 2.0 * math.pi) <= 1e-6:
            raise ValueError(
                "Invalid outline for grown_outlines: must be a convex polygon, "
                "counter-clockwise (as Obstacle's outlines are)."
            )
        counts[b] = m
    return out, counts


@numba.njit(cache=True, nogil=True, inline="always")
def _ego_pose(
    time: float, steering: float, wheelbase: float, start: Any, law: Any
) -> tuple[float, float, float, float]:  # pragma: no cover - compiled
    """Rear-axle pose and speed of the vehicle at ``time``."""
    distance, speed = f.braking_at_time(
        law[0], time, law[1], law[2], law[3], law[4], law[5], law[6], law[7]
    )
    x, y, h = f.path_point(distance, steering, wheelbase)
    x, y = f.rotated(x, y, math.cos(start[2]), math.sin(start[2]))
    return start[0] + x, start[1] + y, start[2] + h, speed


@numba.njit(cache=True, nogil=True, inline="always")
def _place(
    local: Any, size: int, x: float, y: float, heading: float, out: Any
) -> None:  # pragma: no cover - compiled
    c, s = math.cos(heading), math.sin(heading)
    for k in range(size):
        dx, dy = f.rotated(local[k, 0], local[k, 1], c, s)
        out[k, 0], out[k, 1] = x + dx, y + dy


@numba.njit(cache=True, nogil=True, inline="always")
def _place_faces(
    local: Any, normals: Any, size: int, x: float, y: float, heading: float, out: Any, turned: Any
) -> None:  # pragma: no cover - compiled
    """:func:`_place` a polygon and turn its edge normals with it."""
    c, s = math.cos(heading), math.sin(heading)
    for k in range(size):
        dx, dy = f.rotated(local[k, 0], local[k, 1], c, s)
        out[k, 0], out[k, 1] = x + dx, y + dy
        turned[k, 0], turned[k, 1] = f.rotated(normals[k, 0], normals[k, 1], c, s)


@numba.njit(cache=True, nogil=True, inline="always")
def _body_pose(
    knots: Any, start: int, end: int, time: float
) -> tuple[bool, float, float, float, float, float, float, float]:  # pragma: no cover
    """Pose and velocity at ``time`` of the body in ``start:end``.

    Returns whether it is there (within its recording), its pose
    ``(x, y, heading)``, velocity ``(vx, vy, yaw rate)`` and when it leaves
    that velocity (the end of its segment there) [s]; a single knot stands
    still for ever (``inf``).
    """
    if end - start == 1:
        return True, knots[start, 1], knots[start, 2], knots[start, 3], 0.0, 0.0, 0.0, math.inf
    if time < knots[start, 0] or time > knots[end - 1, 0]:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.inf
    lo = trajectories.segment(knots, start, end - 1, time)
    x, y, h, vx, vy, yaw, _ = _between(knots, lo, time)
    return True, x, y, h, vx, vy, yaw, float(knots[lo + 1, 0])


@numba.njit(cache=True, nogil=True, inline="always")
def _between(
    knots: Any, lo: int, time: float
) -> tuple[float, float, float, float, float, float, float]:  # pragma: no cover - compiled
    """Pose and velocity at ``time`` on the segment from row ``lo``.

    Returns ``(x, y, heading, vx, vy, yaw rate, weight)``, the weight of
    the segment's end row in the interpolation.
    """
    hi = lo + 1
    span = knots[hi, 0] - knots[lo, 0]
    w = (time - knots[lo, 0]) / span
    return (
        knots[lo, 1] + w * (knots[hi, 1] - knots[lo, 1]),
        knots[lo, 2] + w * (knots[hi, 2] - knots[lo, 2]),
        knots[lo, 3] + w * (knots[hi, 3] - knots[lo, 3]),
        (knots[hi, 1] - knots[lo, 1]) / span,
        (knots[hi, 2] - knots[lo, 2]) / span,
        (knots[hi, 3] - knots[lo, 3]) / span,
        w,
    )


@numba.njit(cache=True, nogil=True, inline="always")
def _safe_step(
    gap: float,
    speed: float,
    heading: float,
    ux: float,
    uy: float,
    curvature: float,
    reach: float,
    body_speed: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """The longest step that cannot close ``gap``; the closing rate.

    The separation along the axis ``(ux, uy)`` closes at most at
    ``b + 2 a t`` after ``t``: ``b`` the rear axle's speed along the axis, its
    rotation and the body's speed, ``a`` the turn of the heading towards the
    axis (curvature times speed squared over two); the step solves
    ``a t**2 + b t = gap``, and is never shorter than ``gap`` over the
    largest speed of any point.
    """
    turn = abs(curvature)
    along = abs(math.cos(heading) * ux + math.sin(heading) * uy)
    rate = speed * (along + turn * reach) + body_speed
    a = 0.5 * speed * speed * turn
    root = rate + math.sqrt(rate * rate + 4.0 * a * gap)
    directional = 2.0 * gap / root if root > 0.0 else math.inf
    largest = speed * (1.0 + turn * reach) + body_speed
    plain = gap / largest if largest > 0.0 else math.inf
    return max(directional, plain), rate


class Ego(NamedTuple):
    """The vehicle's candidates, as the contact search reads them.

    Two kinds of candidate, one record: ``arcs`` holds constant-steering
    braking paths (one steering angle each), otherwise every candidate is a
    trajectory of time-stamped poses, interpolated linearly.

    Attributes
    ----------
    arcs : bool
        Whether the candidates are arcs.
    steering : (C,)
        Arcs: steering angles [rad] (unused for trajectories).
    knots, offsets : (K, 5), (C + 1,)
        Trajectories: poses ``(t, x, y, heading, speed)`` of the reference
        point (the centre of the rectangle), candidate ``c``'s in rows
        ``offsets[c]:offsets[c + 1]`` (unused for arcs).
    body : (4, 2)
        Corners about the reference point (arcs: the rear axle),
        counter-clockwise [m].
    reach : float
        Largest distance of a corner from the reference point [m].
    bound : (C,)
        No point of candidate ``c`` moves faster (trajectories) [m/s].
    spread : (C, 3)
        Trajectories: the largest ``|vx|``, ``|vy|`` [m/s] and yaw rate
        [rad/s] of the reference point over all its segments.
    horizon : (C,)
        Time after which nothing counts (stopped, or the trajectory's end) [s].
    box : (C, 4)
        ``(x_min, x_max, y_min, y_max)`` that candidate ``c``'s body never
        leaves up to its horizon (``-inf, inf`` where not bounded) [m].
    start : (3,)
        Arcs: rear-axle pose at the start ``(x, y, heading)``.
    law : (8,)
        Arcs: initial speed, laden mass, force, drag, the deceleration limit
        and the breakpoints of :func:`~escs.kernel.formulas.braking_regime`.
    wheelbase : float
        Arcs: wheelbase [m].
    straight : (C,) bool
        Trajectories: the candidate moves along one direction without
        turning and never speeds up (the slide after an impact), so a step
        safe on one segment is safe on every later one.
    """

    arcs: bool
    steering: Any
    knots: Any
    offsets: Any
    body: Any
    reach: float
    bound: Any
    spread: Any
    horizon: Any
    box: Any
    start: Any
    law: Any
    wheelbase: float
    straight: Any


class Bodies(NamedTuple):
    """Every other body: a convex polygon, standing or moving.

    Attributes
    ----------
    outlines, sizes : (B, P, 2), (B,)
        Each body's polygon about its reference point, counter-clockwise.
    knots, offsets : (K, 4), (B + 1,)
        Every body's poses ``(t, x, y, heading)`` at increasing times, body
        ``b``'s in rows ``offsets[b]:offsets[b + 1]`` (never padded); one
        knot stands still for ever, more are the body's recording.
    bound : (B,)
        No point of the body moves faster [m/s].
    box : (B, 4)
        ``(x_min, x_max, y_min, y_max)`` that the body never leaves [m]: a
        pair whose boxes stay apart never touches (the broad phase).
    """

    outlines: Any
    sizes: Any
    knots: Any
    offsets: Any
    bound: Any
    box: Any


class Found(NamedTuple):
    """First contact of every candidate (outputs).

    Attributes
    ----------
    time : (C,)
        Time of the candidate's first contact, ``inf`` if none [s].
    body : (C,) int64
        The body it touches (of equal times, the lowest index), -1 if none.
    point, normal : (C, 2)
        The touching vertex [m] and the unit normal of the contacted face,
        from the vehicle towards the body.
    pose : (C, 3)
        The vehicle's reference pose at contact ``(x, y, heading)``.
    speed : (C,)
        The vehicle's speed at contact [m/s].
    velocity : (C, 2)
        The body's velocity at the touching vertex [m/s].
    other : (C, 3)
        The body's reference pose at contact ``(x, y, heading)``.
    """

    time: Any
    body: Any
    point: Any
    normal: Any
    pose: Any
    speed: Any
    velocity: Any
    other: Any

    @classmethod
    def empty(cls, count: int) -> Found:
        """Outputs for ``count`` candidates, to be written."""
        return cls(
            np.empty(count), np.empty(count, dtype=np.int64), np.empty((count, 2)),
            np.empty((count, 2)), np.empty((count, 3)), np.empty(count), np.empty((count, 2)),
            np.empty((count, 3)),
        )  # fmt: skip


@numba.njit(cache=True, nogil=True)
def fastest_points(ego: Any, out: Any) -> None:  # pragma: no cover - compiled
    """The speed no point of each candidate's vehicle exceeds [m/s].

    An arc's: its initial speed times ``1 + |curvature| reach`` (the turn
    about the rear axle); a trajectory's: ``ego.bound``.
    """
    for c in range(out.shape[0]):
        if ego.arcs:
            curvature = f.curvature(ego.steering[c], ego.wheelbase)
            out[c] = ego.law[0] * (1.0 + abs(curvature) * ego.reach)
        else:
            out[c] = ego.bound[c]


@numba.njit(cache=True, nogil=True)
def search_order(ego: Any, bodies: Any, tolerance: float, order: Any) -> int:  # pragma: no cover
    """The bodies in the order the search visits them; how many.

    Nearest first to where the candidates start (the arcs' common start, or
    the mean of the trajectories' first samples), by that point's distance
    from each body's box, ties in the bodies' order.  A body whose box,
    grown by the farthest pass the search counts as touching
    (:func:`_near_pass`), misses the box of every candidate's is left out.
    Writes the bodies searched into ``order`` (B,) and returns how many.
    """
    n, m = ego.horizon.shape[0], bodies.box.shape[0]
    if ego.arcs:
        wx, wy = ego.start[0], ego.start[1]
    elif n:
        wx, wy = 0.0, 0.0
        for c in range(n):  # in order, as NumPy's mean along the candidates
            wx += ego.knots[ego.offsets[c], 1]
            wy += ego.knots[ego.offsets[c], 2]
        wx, wy = wx / n, wy / n
    else:
        wx, wy = math.nan, math.nan
    box, reach = bodies.box, ego.box
    distance = np.empty(m)
    for b in range(m):
        dx = max(max(box[b, 0] - wx, wx - box[b, 1]), 0.0)
        dy = max(max(box[b, 2] - wy, wy - box[b, 3]), 0.0)
        distance[b] = math.hypot(dx, dy)
    ranked = stable_order(distance, distance, np.empty(m, np.int64), np.empty(m, np.int64))
    grow, x0, x1, y0, y1 = 0.0, math.inf, -math.inf, math.inf, -math.inf
    if n:
        # Within the farthest pass any pair counts as touching (the search's own test).
        speeds = np.empty(n)
        fastest_points(ego, speeds)
        grow = _near_pass(tolerance, speeds.max(), bodies.bound.max())
        for c in range(n):
            x0, x1 = min(x0, reach[c, 0]), max(x1, reach[c, 1])
            y0, y1 = min(y0, reach[c, 2]), max(y1, reach[c, 3])
    count = 0
    for j in range(m):
        b = ranked[j]
        if n and (
            box[b, 0] - grow > x1
            or box[b, 1] + grow < x0
            or box[b, 2] - grow > y1
            or box[b, 3] + grow < y0
        ):
            continue
        order[count] = b
        count += 1
    return count


@numba.njit(cache=True, nogil=True, inline="always")
def _ego_at(
    ego: Any, c: int, time: float
) -> tuple[float, float, float, float, float, float, float, float]:  # pragma: no cover
    """Pose, speed, velocity and yaw rate of candidate ``c``.

    Returns ``(x, y, heading, speed, vx, vy, yaw rate, end of segment)``;
    for an arc the velocity and the segment are unused (zero, ``inf``).
    """
    if ego.arcs:
        x, y, h, speed = _ego_pose(time, ego.steering[c], ego.wheelbase, ego.start, ego.law)
        return x, y, h, speed, 0.0, 0.0, 0.0, math.inf
    first, last = ego.offsets[c], ego.offsets[c + 1] - 1
    knots = ego.knots
    lo = trajectories.segment(knots, first, last, time)
    x, y, h, vx, vy, yaw, w = _between(knots, lo, time)
    speed = knots[lo, 4] + w * (knots[lo + 1, 4] - knots[lo, 4])
    return x, y, h, speed, vx, vy, yaw, knots[lo + 1, 0]


@numba.njit(cache=True, nogil=True, inline="always")
def _gap_at(
    time: float,
    ego: Any,
    c: int,
    bodies: Any,
    b: int,
    own: Any,
    other: Any,
    state: Any,
    faces: Any,
) -> tuple[bool, float, float, float, int]:  # pragma: no cover - compiled
    """Presence of body ``b``, gap, axis and face owner.

    ``state`` (12,) receives the vehicle's :func:`_ego_at` at ``time``, then
    the body's velocity ``(vx, vy, yaw rate)`` and the end of the segment it
    keeps it on (``inf`` for a body that stands); ``faces`` holds the local
    edge normals of the vehicle (row 0) and of every body (rows ``1 + b``),
    and the turned ones of the vehicle and of body ``b`` (the last two rows).
    """
    start, end = bodies.offsets[b], bodies.offsets[b + 1]
    present, bx, by, bh, bvx, bvy, byaw, leaves = _body_pose(bodies.knots, start, end, time)
    if not present:
        return False, math.inf, 1.0, 0.0, 0
    x, y, h, speed, vx, vy, yaw, until = _ego_at(ego, c, time)
    state[0], state[1], state[2], state[3] = x, y, h, speed
    state[4], state[5], state[6], state[7] = vx, vy, yaw, until
    state[8], state[9], state[10] = bvx, bvy, byaw
    state[11] = leaves
    size = bodies.sizes[b]
    turned_own, turned_other = faces[-2], faces[-1]
    _place_faces(ego.body, faces[0], 4, x, y, h, own, turned_own)
    _place_faces(bodies.outlines[b], faces[1 + b], size, bx, by, bh, other, turned_other)
    gap, ux, uy, owner = _sat_faces(own, turned_own, 4, other, turned_other, size)
    return True, gap, ux, uy, owner


@numba.njit(cache=True, nogil=True, inline="always")
def _segment_step(
    gap: float,
    vx: float,
    vy: float,
    yaw: float,
    ux: float,
    uy: float,
    reach: float,
    body_speed: float,
    spread: Any,
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Safe steps of a trajectory: within its segment, and anywhere.

    On one segment the reference point moves at the constant ``(vx, vy)``
    and turns at the constant ``yaw``, so the separation along the axis
    ``(ux, uy)`` closes at most at the rate ``|v . u| + |yaw| reach`` plus
    the body's speed: ``gap / rate`` is safe up to the segment's end.  On
    every segment it closes at most at ``spread[0] |ux| + spread[1] |uy| +
    spread[2] reach`` plus the body's speed, so ``gap`` over that is safe
    across segments.  Returns both steps and the segment's rate.
    """
    rate = abs(vx * ux + vy * uy) + abs(yaw) * reach + body_speed
    directional = gap / rate if rate > 0.0 else math.inf
    largest = spread[0] * abs(ux) + spread[1] * abs(uy) + spread[2] * reach + body_speed
    anywhere = gap / largest if largest > 0.0 else math.inf
    return directional, anywhere, rate


@numba.njit(cache=True, nogil=True, inline="always")
def _body_box(
    bodies: Any, b: int, radius: float, lo: float, hi: float
) -> tuple[bool, float, float, float, float]:  # pragma: no cover - compiled
    """Where body ``b`` can be between times ``lo`` and ``hi``.

    Returns whether it is there at all in that time, and the box ``(x_min,
    x_max, y_min, y_max)`` of its reference point's path then (its knots
    and its poses at the two ends), grown by ``radius``.
    """
    start, end = bodies.offsets[b], bodies.offsets[b + 1]
    knots = bodies.knots
    if end - start == 1:
        x, y = knots[start, 1], knots[start, 2]
        return True, x - radius, x + radius, y - radius, y + radius
    first, last = knots[start, 0], knots[end - 1, 0]
    if hi < first or lo > last:
        return False, 0.0, 0.0, 0.0, 0.0
    a, z = max(lo, first), min(hi, last)
    k = trajectories.segment(knots, start, end - 1, a)
    x, y = knots[k, 1], knots[k, 2]
    if k < end - 1:
        x, y, _, _, _, _, _ = _between(knots, k, a)
    x0, x1, y0, y1 = x, x, y, y
    j = k + 1
    while j < end and knots[j, 0] < z:
        x0, x1 = min(x0, knots[j, 1]), max(x1, knots[j, 1])
        y0, y1 = min(y0, knots[j, 2]), max(y1, knots[j, 2])
        j += 1
    k = trajectories.segment(knots, start, end - 1, z)
    x, y = knots[k, 1], knots[k, 2]
    if k < end - 1:
        x, y, _, _, _, _, _ = _between(knots, k, z)
    x0, x1 = min(x0, x), max(x1, x)
    y0, y1 = min(y0, y), max(y1, y)
    return True, x0 - radius, x1 + radius, y0 - radius, y1 + radius


@numba.njit(cache=True, nogil=True, inline="always")
def _next_near(
    ego: Any, c: int, bodies: Any, b: int, radius: float, time: float
) -> float:  # pragma: no cover - compiled
    """When candidate ``c`` may next come near body ``b`` [s].

    On a segment the vehicle's reference point stays between the segment's
    ends and every point of its body within ``ego.reach`` of it; the body
    stays within the box of its own path over the segment's time
    (:func:`_body_box`, ``radius`` its reach).  A segment whose ends' box,
    grown by the reach, misses that box holds no contact:
    the search skips it.  Returns ``inf`` when no later segment comes near.
    """
    first, last = ego.offsets[c], ego.offsets[c + 1] - 1
    knots = ego.knots
    grow = ego.reach
    whole = bodies.box[b]  # where the body is ever: the cheap test first
    k = trajectories.segment(knots, first, last, time)
    while k < last:
        x0, x1 = min(knots[k, 1], knots[k + 1, 1]), max(knots[k, 1], knots[k + 1, 1])
        y0, y1 = min(knots[k, 2], knots[k + 1, 2]), max(knots[k, 2], knots[k + 1, 2])
        if not (
            x0 - grow > whole[1]
            or whole[0] > x1 + grow
            or y0 - grow > whole[3]
            or whole[2] > y1 + grow
        ):
            there, bx0, bx1, by0, by1 = _body_box(
                bodies, b, radius, max(time, knots[k, 0]), knots[k + 1, 0]
            )
            if there and not (
                x0 - grow > bx1 or bx0 > x1 + grow or y0 - grow > by1 or by0 > y1 + grow
            ):
                return float(max(time, knots[k, 0]))
        k += 1
    return math.inf


@numba.njit(cache=True, nogil=True, inline="always")
def _near_pass(tolerance: float, fastest: float, bound: float) -> float:  # pragma: no cover
    """The farthest apart two counted as touching may be [m].

    The search counts a pass as touching where the separating-axis gap is at
    most the closing rate (at most ``fastest + bound``) times ``tolerance``.
    The vehicle is a rectangle, so at a corner that gap is at least the
    distance over sqrt(2): twice the rate times the tolerance, and the
    faces' :data:`_FLUSH`, bound the distance of every pass it counts.  A
    box test of the broad phase that allows this never drops one.
    """
    return 2.0 * tolerance * (fastest + bound) + _FLUSH


@numba.njit(cache=True, nogil=True, inline="always")
def _meet_in_windows(
    ego: Any, body: Any, grid: float, lo: float, hi: float, grow: float
) -> bool:  # pragma: no cover - compiled
    """Whether two boxes meet in a window from ``lo`` to ``hi``.

    ``ego`` and ``body`` (W, 4) are their boxes by window
    (:func:`arc_windows`, :func:`knot_windows`), met within ``grow`` [m].
    """
    last = ego.shape[0] - 1
    first = min(int(lo / grid), last)
    end = last if not hi < last * grid else min(int(hi / grid), last)
    for k in range(first, end + 1):
        if not (
            ego[k, 0] - grow > body[k, 1]
            or body[k, 0] - grow > ego[k, 1]
            or ego[k, 2] - grow > body[k, 3]
            or body[k, 2] - grow > ego[k, 3]
        ):
            return True
    return False


@numba.njit(cache=True, nogil=True)
def arc_windows(ego: Any, grid: float, out: Any) -> None:  # pragma: no cover - compiled
    """Each arc's box in each window of time [m].

    The box its body never leaves there.  Window ``k`` of ``out`` (C, W, 4)
    is ``[k grid, (k + 1) grid]``, the last one ``[(W - 1) grid, inf)``.
    The rear axle drives the circle of
    :func:`~escs.kernel.formulas.path_point` from ``ego.start`` as far as
    the braking law takes it within the window; the circle's extremes lie at
    the window's ends or where the heading is a multiple of 90 degrees, and
    every point of the body stays within ``ego.reach`` of the axle.  Rows
    ``(x_min, x_max, y_min, y_max)``.
    """
    windows = out.shape[1]
    law = ego.law
    x0, y0, h0 = ego.start[0], ego.start[1], ego.start[2]
    cos0, sin0 = math.cos(h0), math.sin(h0)
    # The distance driven at each window's end: the same law for every arc.
    distance = np.empty(windows + 1)
    for k in range(windows + 1):
        t = k * grid if k < windows else math.inf
        distance[k] = f.braking_at_time(
            law[0], t, law[1], law[2], law[3], law[4], law[5], law[6], law[7]
        )[0]
    quarter = 0.5 * math.pi
    for c in range(out.shape[0]):
        gamma = ego.steering[c]
        kappa = f.curvature(gamma, ego.wheelbase)
        x, y, _ = f.path_point(distance[0], gamma, ego.wheelbase)
        x, y = f.rotated(x, y, cos0, sin0)
        for k in range(windows):
            lo, hi = distance[k], max(distance[k], distance[k + 1])
            bx0, bx1, by0, by1 = x0 + x, x0 + x, y0 + y, y0 + y  # where the window starts
            x, y, _ = f.path_point(hi, gamma, ego.wheelbase)  # and ends: the next one's start
            x, y = f.rotated(x, y, cos0, sin0)
            bx0, bx1 = min(bx0, x0 + x), max(bx1, x0 + x)
            by0, by1 = min(by0, y0 + y), max(by1, y0 + y)
            if kappa != 0.0:  # where the heading turns through a multiple of 90 degrees
                a, b = h0 + kappa * lo, h0 + kappa * hi
                turns = range(math.ceil(min(a, b) / quarter), math.floor(max(a, b) / quarter) + 1)
                for n in turns:
                    tx, ty, _ = f.path_point((n * quarter - h0) / kappa, gamma, ego.wheelbase)
                    tx, ty = f.rotated(tx, ty, cos0, sin0)
                    bx0, bx1 = min(bx0, x0 + tx), max(bx1, x0 + tx)
                    by0, by1 = min(by0, y0 + ty), max(by1, y0 + ty)
            grow = ego.reach * (1.0 + 1e-9) + 1e-9 * (hi + abs(x0) + abs(y0))  # rounding
            out[c, k, 0], out[c, k, 1] = bx0 - grow, bx1 + grow
            out[c, k, 2], out[c, k, 3] = by0 - grow, by1 + grow


@numba.njit(cache=True, nogil=True)
def knot_windows(
    knots: Any, offsets: Any, radius: Any, grid: float, out: Any, which: Any
) -> None:  # pragma: no cover - compiled
    """Each recorded body's box in each window of time [m].

    The box it never leaves there, in the windows of :func:`arc_windows`.
    Body ``b`` follows ``knots[:, :3]`` ``(t, x, y)`` in rows
    ``offsets[b]:offsets[b + 1]``, linearly between them, and is there only
    within them (one knot: it stands for ever);
    every point of it stays within ``radius[b]`` of its reference point.
    A window it is not in holds an empty box (``inf, -inf, inf, -inf``).
    Only the bodies ``which`` lists are written.
    """
    windows = out.shape[1]
    for b in which:
        start, end = offsets[b], offsets[b + 1] - 1
        r = radius[b]
        j = start  # the last knot at or before the window's start
        for k in range(windows):
            lo = k * grid
            hi = (k + 1) * grid if k < windows - 1 else math.inf
            if end > start and (knots[start, 0] > hi or knots[end, 0] < lo):
                out[b, k, 0], out[b, k, 1] = math.inf, -math.inf
                out[b, k, 2], out[b, k, 3] = math.inf, -math.inf
                continue
            while j < end and knots[j + 1, 0] <= lo:
                j += 1
            bx0, bx1, by0, by1 = knots[j, 1], knots[j, 1], knots[j, 2], knots[j, 2]
            i = j
            while i < end and knots[i, 0] < hi:  # up to the first knot at or past its end
                i += 1
                bx0, bx1 = min(bx0, knots[i, 1]), max(bx1, knots[i, 1])
                by0, by1 = min(by0, knots[i, 2]), max(by1, knots[i, 2])
            out[b, k, 0], out[b, k, 1] = bx0 - r, bx1 + r
            out[b, k, 2], out[b, k, 3] = by0 - r, by1 + r


@numba.njit(cache=True, nogil=True)
def moving_contacts(
    ego: Any,
    bodies: Any,
    skip: Any,
    tolerance: float,
    budget: Any,
    found: Any,
    order: Any,
    grid: float,
    windows: int,
) -> None:  # pragma: no cover - compiled
    """First contact of every candidate, with any of the bodies.

    Each pair is searched only until the candidate's earliest contact so
    far (give or take twice ``tolerance``): the steps before a contact
    never pass it, so the first contact, ties too, is the one the whole
    search of every pair finds.

    Parameters
    ----------
    ego : Ego
        The candidates: arcs or trajectories.
    bodies : Bodies
        What they may touch.
    skip : (C, B) bool
        Pairs not to search (a body the candidate has hit already).
    tolerance : float
        Resolution in time [s].
    budget : (1,) int64
        Steps left; lowered by every step.  Below zero, the search stopped
        early and the outputs are incomplete (the caller refuses the plan).
    found : Found
        Written: the first contact of every candidate.
    order : (N,) int64
        The bodies searched, each once, in that order (those likely touched
        first, first; the body the candidate before touched first goes
        before them); the others are never searched (no candidate comes
        near them).
    grid, windows : float, int
        The windows of time of the broad phase: window ``k`` is ``[k grid,
        (k + 1) grid]`` for ``k < windows``, and one more after them
        (:func:`arc_windows`, :func:`knot_windows`); ``grid`` 0 for none.  A
        pair whose boxes stay apart in every window before the candidate's
        horizon is never searched.
    """
    own = ego.body.copy()
    other = bodies.outlines[0].copy()
    state = np.empty(12)
    count, points = bodies.outlines.shape[0], bodies.outlines.shape[1]
    faces = np.zeros((count + 3, max(points, 4), 2))
    _normals(ego.body, 4, faces[0])
    # Only the bodies searched are measured: the others are never visited.
    reaches = np.zeros(count)  # each body's largest distance from its reference point
    for b in order:
        _normals(bodies.outlines[b], bodies.sizes[b], faces[1 + b])
        for k in range(bodies.sizes[b]):
            reaches[b] = max(
                reaches[b], math.hypot(bodies.outlines[b, k, 0], bodies.outlines[b, k, 1])
            )
    # Where each candidate and each body is in each window of time.
    shape = windows + 1 if grid > 0.0 else 1
    ego_windows = np.empty((found.time.shape[0], shape, 4))
    body_windows = np.empty((count, shape, 4))
    if grid > 0.0:
        if ego.arcs:
            arc_windows(ego, grid, ego_windows)
        else:
            candidates = found.time.shape[0]
            knot_windows(
                ego.knots, ego.offsets, np.full(candidates, ego.reach), grid, ego_windows,
                np.arange(candidates),
            )  # fmt: skip
        knot_windows(bodies.knots, bodies.offsets, reaches, grid, body_windows, order)
    found.time[:], found.body[:] = math.inf, -1  # no contact, until one is found
    found.point[:], found.normal[:], found.velocity[:] = math.nan, math.nan, 0.0
    found.pose[:], found.other[:], found.speed[:] = math.nan, math.nan, math.nan
    # Every arc starts from the same pose: each body's gap then is computed once.
    known = np.zeros(count, dtype=np.bool_)
    at_start = np.empty((count, 5))
    started = np.empty((count, state.size))
    speeds = np.empty(found.time.shape[0])
    fastest_points(ego, speeds)
    work = (own, other, state, faces, reaches, ego_windows, body_windows)
    _search_pairs(
        ego, bodies, order, skip, tolerance, grid, budget, found, work, known, at_start,
        started, speeds,
    )  # fmt: skip


@uncounted
def _search_pairs(
    ego: Any,
    bodies: Any,
    order: Any,
    skip: Any,
    tolerance: float,
    grid: float,
    budget: Any,
    found: Any,
    work: Any,
    known: Any,
    at_start: Any,
    started: Any,
    speeds: Any,
) -> None:  # pragma: no cover - compiled
    """The pairs' search of :func:`moving_contacts`, its arrays given.

    ``work`` holds the polygons, state, faces, reaches and windows it works
    in; ``known``, ``at_start`` and ``started`` each body's gap and state
    at the arcs' start, once measured; ``speeds`` each candidate's fastest
    point's speed.
    """
    own, other, state, faces, reaches, ego_windows, body_windows = work
    first_hit = -1
    for c in range(found.time.shape[0]):
        curvature = f.curvature(ego.steering[c], ego.wheelbase) if ego.arcs else 0.0
        fastest = speeds[c]  # no point of the vehicle moves faster [m/s]
        best = math.inf  # the candidate's earliest contact so far
        hint = first_hit  # the body the candidate before met first: likely this one's too
        first_hit = -1
        for j in range(-1, order.shape[0]):
            if j < 0:
                if hint < 0:
                    continue
                b = hint
            else:
                b = order[j]
                if b == hint:
                    continue  # searched first
            horizon = min(ego.horizon[c], best + 2.0 * tolerance)
            first, last_knot = bodies.offsets[b], bodies.offsets[b + 1] - 1
            appears = bodies.knots[first, 0] if last_knot > first else 0.0
            # Every box test allows the farthest pass the search counts as touching, so
            # that no such pass is dropped, whatever the order of the bodies.
            grow = _near_pass(tolerance, fastest, bodies.bound[b])
            if (
                skip[c, b]
                or ego.box[c, 0] - grow > bodies.box[b, 1]
                or bodies.box[b, 0] - grow > ego.box[c, 1]
                or ego.box[c, 2] - grow > bodies.box[b, 3]
                or bodies.box[b, 2] - grow > ego.box[c, 3]
            ):
                continue  # they never come near each other
            # A trajectory may begin later (the motion after an impact).
            t = 0.0 if ego.arcs else ego.knots[ego.offsets[c], 0]
            if grid > 0.0 and not _meet_in_windows(
                ego_windows[c], body_windows[b], grid, t, horizon, grow
            ):
                continue  # never near each other at the same time
            if t > 0.0 or horizon < ego.horizon[c]:
                # Where the body is from then on (gone past, say), until then (the
                # candidate's earliest contact so far).
                there, bx0, bx1, by0, by1 = _body_box(bodies, b, reaches[b] + grow, t, horizon)
                if not there or (
                    ego.box[c, 0] > bx1
                    or bx0 > ego.box[c, 1]
                    or ego.box[c, 2] > by1
                    or by0 > ego.box[c, 3]
                ):
                    continue
            last = -1.0  # the latest time known apart, -1 if none
            axis_x, axis_y, axis_owner = 1.0, 0.0, 0
            hit = False
            while True:
                if not ego.arcs:
                    t = _next_near(ego, c, bodies, b, reaches[b], t)
                if t > horizon:
                    break
                budget[0] -= 1
                if budget[0] < 0:
                    return  # the caller refuses the plan: over MAX_STEPS
                if ego.arcs and t == 0.0 and known[b]:
                    present, gap = at_start[b, 0] > 0.0, at_start[b, 1]
                    ux, uy, owner = at_start[b, 2], at_start[b, 3], int(at_start[b, 4])
                    for k in range(state.size):
                        state[k] = started[b, k]
                else:
                    present, gap, ux, uy, owner = _gap_at(
                        t, ego, c, bodies, b, own, other, state, faces
                    )
                    if ego.arcs and t == 0.0:
                        known[b] = True
                        at_start[b, 0], at_start[b, 1] = 1.0 if present else 0.0, gap
                        at_start[b, 2], at_start[b, 3], at_start[b, 4] = ux, uy, owner
                        for k in range(state.size):
                            started[b, k] = state[k]
                if not present:
                    if t < appears:
                        t, last = appears, -1.0  # it appears later
                        continue
                    break  # its recording ended
                if gap <= 0.0:
                    if last < 0.0:
                        axis_x, axis_y, axis_owner = ux, uy, owner  # touching when it appears
                    probe = True
                    while t - last > tolerance and last >= 0.0:
                        # First one resolution before: a step that closes the gap exactly
                        # lands on the contact, give or take rounding.
                        mid = t - tolerance if probe else 0.5 * (last + t)
                        probe = False
                        _, g_mid, mx, my, m_owner = _gap_at(
                            mid, ego, c, bodies, b, own, other, state, faces
                        )
                        if g_mid <= 0.0:
                            t = mid
                        else:
                            last, axis_x, axis_y, axis_owner = mid, mx, my, m_owner
                    hit = True
                    break
                axis_x, axis_y, axis_owner = ux, uy, owner
                h, speed, vx, vy, yaw, end = (
                    state[2],
                    state[3],
                    state[4],
                    state[5],
                    state[6],
                    state[7],
                )
                if ego.arcs:
                    step, rate = _safe_step(
                        gap, speed, h, ux, uy, curvature, ego.reach, bodies.bound[b]
                    )
                    # Until the body's segment ends, it closes along the axis at most at
                    # its own velocity's rate there: a longer step, as safe.
                    closing = abs(state[8] * ux + state[9] * uy) + abs(state[10]) * reaches[b]
                    if closing < bodies.bound[b]:
                        local, _ = _safe_step(gap, speed, h, ux, uy, curvature, ego.reach, closing)
                        step = max(step, min(local, state[11] - t))
                    after = t + step
                else:
                    directional, plain, rate = _segment_step(
                        gap, vx, vy, yaw, ux, uy, ego.reach, bodies.bound[b], ego.spread[c]
                    )
                    # Within the segment the directional step holds; at its end the
                    # velocity changes, so the search restarts there exactly (unless it
                    # only slows along the same line, which closes no faster).
                    after = t + directional
                    if after >= end and not ego.straight[c]:
                        after = end
                    after = max(after, t + plain)
                    closing = abs(state[8] * ux + state[9] * uy) + abs(state[10]) * reaches[b]
                    if closing < bodies.bound[b]:  # the body's own rate, until its segment ends
                        local, _, _ = _segment_step(
                            gap, vx, vy, yaw, ux, uy, ego.reach, closing, ego.spread[c]
                        )
                        if not ego.straight[c]:
                            local = min(local, end - t)
                        after = max(after, t + min(local, state[11] - t))
                if gap <= rate * tolerance:
                    hit = True  # within the resolution of touching
                    break
                last = t
                t = after
            if not hit or t > best or (t == best and b > found.body[c]):
                continue  # not the candidate's first (of equal times, the lowest body's)
            x, y, h, speed, ex, ey, _, _ = _ego_at(ego, c, t)
            if ego.arcs:
                ex, ey = speed * math.cos(h), speed * math.sin(h)
            _place(ego.body, 4, x, y, h, own)
            start, end = bodies.offsets[b], bodies.offsets[b + 1]
            _, bx, by, bh, vx, vy, yaw, _ = _body_pose(bodies.knots, start, end, t)
            size = bodies.sizes[b]
            _place(bodies.outlines[b], size, bx, by, bh, other)
            slack = _FLUSH + tolerance * (abs(speed) + math.hypot(vx, vy) + 1.0)
            axis_x, axis_y, axis_owner = _least_approach(
                own, other, size, ex - vx, ey - vy, slack, faces, axis_x, axis_y, axis_owner
            )
            px, py = _support(own, 4, other, size, axis_x, axis_y, axis_owner)
            found.time[c], found.body[c] = t, b
            found.point[c, 0], found.point[c, 1] = px, py
            found.normal[c, 0], found.normal[c, 1] = axis_x, axis_y
            found.pose[c, 0], found.pose[c, 1], found.pose[c, 2] = x, y, h
            found.speed[c] = speed
            found.other[c, 0], found.other[c, 1], found.other[c, 2] = bx, by, bh
            found.velocity[c, 0] = vx - yaw * (py - by)
            found.velocity[c, 1] = vy + yaw * (px - bx)
            best, first_hit = t, b
