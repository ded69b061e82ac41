"""Arcs among aligned boxes: first contacts in closed form."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from escs.kernel import compiled  # noqa: F401 - registers the formulas with Numba first
from escs.kernel import formulas as f
from escs.kernel.compiled import counted, uncounted

__all__ = ["box_contacts"]


@numba.njit(cache=True, nogil=True, inline="always")
def _offsets(points: Any, cx: float, cy: float, out: Any, row: int) -> None:  # pragma: no cover
    """The points' offsets from ``(cx, cy)``, radii last.

    Written to ``out[row]`` (3, P): the offsets along x and y, the radii.
    """
    for p in range(points.shape[0]):
        dx, dy = points[p, 0] - cx, points[p, 1] - cy
        out[row, 0, p], out[row, 1, p], out[row, 2, p] = dx, dy, math.hypot(dx, dy)


@numba.njit(cache=True, nogil=True, inline="always")
def _crossing(
    offset: float, r: float, root: float, axis: int, cx: float, cy: float, lo: float, hi: float
) -> tuple[bool, float, float, float]:  # pragma: no cover - compiled
    """Where a circle meets a segment ``offset`` from its centre.

    The circle of radius ``r`` about ``(cx, cy)``; the segment's line is
    ``x = cx + offset`` (``axis`` 0) or ``y = cy + offset`` (1), from ``lo``
    to ``hi`` along it; ``root`` +1 or -1 picks the intersection.  Returns
    whether they meet there, the point from the centre and its place along
    the line.
    """
    if not (abs(offset) <= r and r > 0.0):
        return False, 0.0, 0.0, 0.0
    half = root * math.sqrt(max((r - offset) * (r + offset), 0.0))
    ex, ey = (offset, half) if axis == 0 else (half, offset)
    along = cy + ey if axis == 0 else cx + ex
    return along >= lo and along <= hi, ex, ey, along


@numba.njit(cache=True, nogil=True, inline="always")
def _turn(dx: float, dy: float, ex: float, ey: float, sigma: float) -> float:  # pragma: no cover
    """The rotation from ``(dx, dy)`` to ``(ex, ey)`` [rad].

    In ``[0, 2 pi)``, counter-clockwise where ``sigma`` is +1, from the
    cross and dot products: accurate even for the huge radii of nearly
    straight paths.
    """
    return (sigma * math.atan2(dx * ey - dy * ex, dx * ex + dy * ey)) % (2.0 * math.pi)


@numba.njit(cache=True, nogil=True, inline="always")
def _rotation_event(
    offsets: Any,
    row: int,
    cx: float,
    cy: float,
    sigma: float,
    vertical: Any,
    horizontal: Any,
    below: float,
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Smallest rotation at which points cross fixed segments.

    The points, at ``offsets[row]`` (3, P) from ``(cx, cy)`` with their
    radii (:func:`_offsets`), rotate about it, counter-clockwise where
    ``sigma`` is +1, clockwise where -1.  Segments are ``x = a`` for
    ``lo <= y <= hi`` (``vertical``, (V, 3) as (a, lo, hi)) and ``y = b`` for
    ``lo <= x <= hi`` (``horizontal``).  Returns the smallest rotation angle
    >= 0 of any crossing below ``below`` (``below`` if none, its position
    NaN) [rad] and the moving point's position there [m].  Each crossing is
    a circle-line intersection (:func:`_crossing`, :func:`_turn`).
    Crossings are visited in a fixed order (vertical then horizontal, the
    upper root first), the first of equal angles kept.  One
    whose chord from the point, over the radius, clearly exceeds the best so
    far is not measured: no rotation to it is shorter.
    """
    best, best_x, best_y = below, math.nan, math.nan
    for axis in range(2):
        segments = vertical if axis == 0 else horizontal
        for root in (1.0, -1.0):
            for p in range(offsets.shape[2]):
                dx, dy, r = offsets[row, 0, p], offsets[row, 1, p], offsets[row, 2, p]
                for k in range(segments.shape[0]):
                    line, lo, hi = segments[k, 0], segments[k, 1], segments[k, 2]
                    offset = line - (cx if axis == 0 else cy)
                    meets, ex, ey, along = _crossing(offset, r, root, axis, cx, cy, lo, hi)
                    if not meets:
                        continue
                    # The rotation to it is at least its chord over the radius.
                    chord = (dx - ex) ** 2 + (dy - ey) ** 2
                    if chord > (best * r) ** 2 * (1.0 + 1e-6) + (1e-9 * r) ** 2:
                        continue
                    psi = _turn(dx, dy, ex, ey, sigma)
                    if psi < best:
                        best = psi
                        best_x, best_y = (line, along) if axis == 0 else (along, line)
    return best, best_x, best_y


@counted
def _box_edges(
    x0: float, x1: float, y0: float, y1: float, vertical: Any, horizontal: Any
) -> None:  # pragma: no cover - compiled
    """The edges of a box as vertical and horizontal segments."""
    vertical[0, 0], vertical[0, 1], vertical[0, 2] = x0, y0, y1
    vertical[1, 0], vertical[1, 1], vertical[1, 2] = x1, y0, y1
    horizontal[0, 0], horizontal[0, 1], horizontal[0, 2] = y0, x0, x1
    horizontal[1, 0], horizontal[1, 1], horizontal[1, 2] = y1, x0, x1


@counted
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
    edges = np.empty((4, 2, 3))  # the vehicle's vertical and horizontal edges, a box's
    _box_edges(x_rear, x_front, y_right, y_left, edges[0], edges[1])
    n = steering.shape[0]
    # Each arc's curvature and centre, the vehicle's corners about it, and the ring
    # between the body's nearest and farthest points from it, which it never leaves.
    turns = np.empty((n, 6))
    offsets = np.empty((n, 3, 4))
    for c in range(n):
        kappa = f.curvature(steering[c], wheelbase)
        cy = axle_y + 1.0 / kappa if abs(kappa) > straight else math.nan
        turns[c, 0], turns[c, 1], turns[c, 2] = kappa, axle_x, cy
        turns[c, 3] = 1.0 if kappa > 0.0 else -1.0
        turns[c, 4], turns[c, 5] = math.nan, math.nan  # no ring: never off it
        if abs(kappa) > straight:
            _offsets(body, axle_x, cy, offsets, c)
            turns[c, 4], turns[c, 5] = _ring(x_rear, x_front, y_right, y_left, axle_x, cy)
    _box_pairs(body, boxes, straight, edges, turns, offsets, np.empty((4, 2)),
               np.empty((1, 3, 4)), path_length, point)  # fmt: skip


@numba.njit(cache=True, nogil=True, inline="always")
def _ring(
    x0: float, x1: float, y0: float, y1: float, cx: float, cy: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """A box's nearest and farthest distances from ``(cx, cy)`` [m].

    The box ``[x0, x1] x [y0, y1]`` (``x0 <= x1``, ``y0 <= y1``): its
    nearest point is the centre clamped into it, its farthest a corner.
    """
    near = math.hypot(max(x0 - cx, 0.0, cx - x1), max(y0 - cy, 0.0, cy - y1))
    far = math.hypot(max(cx - x0, x1 - cx), max(cy - y0, y1 - cy))
    return near, far


@numba.njit(cache=True, nogil=True, inline="always")
def _apart(
    near: float, far: float, x0: float, x1: float, y0: float, y1: float, cx: float, cy: float
) -> bool:  # pragma: no cover - compiled
    """Whether a box lies off the ring ``near..far`` about a centre.

    Wholly within its inner circle or beyond its outer one, by more than a
    margin for rounding.
    """
    closest, farthest = _ring(x0, x1, y0, y1, cx, cy)
    margin = 1e-9 * (far + farthest) + 1e-9
    return closest > far + margin or farthest < near - margin


@uncounted
def _box_pairs(
    body: Any,
    boxes: Any,
    straight: float,
    edges: Any,
    turns: Any,
    offsets: Any,
    corners: Any,
    seen: Any,
    path_length: Any,
    point: Any,
) -> None:  # pragma: no cover - compiled
    """Every pair of :func:`box_contacts`, its arrays given.

    ``edges`` (4, 2, 3) holds the vehicle's edges, then a box's; ``turns``
    (C, 6) each arc's curvature, centre, sense and the ring its body sweeps
    (:func:`_ring`); ``offsets`` (C, 3, 4) the vehicle's corners about each
    centre; ``corners`` and ``seen`` a box's corners, and about a centre.
    A box wholly within the ring's inner circle or beyond its outer one, by
    more than a margin for rounding (:func:`_apart`), is never met: rotation
    keeps every point of the body in the ring, so the pair is not measured
    (unless they touch at the start, where the contact is at 0).
    """
    x_rear, x_front = body[0, 0], body[1, 0]
    y_right, y_left = body[0, 1], body[2, 1]
    vehicle_v, vehicle_h, box_v, box_h = edges[0], edges[1], edges[2], edges[3]
    for o in range(boxes.shape[0]):
        bx0, bx1, by0, by1 = boxes[o, 0], boxes[o, 1], boxes[o, 2], boxes[o, 3]
        _box_edges(bx0, bx1, by0, by1, box_v, box_h)
        corners[0, 0], corners[0, 1] = bx0, by0
        corners[1, 0], corners[1, 1] = bx1, by0
        corners[2, 0], corners[2, 1] = bx1, by1
        corners[3, 0], corners[3, 1] = bx0, by1
        # At the start the vehicle is aligned with the box: an interval test is exact.
        touching = bx0 <= x_front and bx1 >= x_rear and by0 <= y_left and by1 >= y_right
        for c in range(turns.shape[0]):
            kappa, cx, cy, sigma = turns[c, 0], turns[c, 1], turns[c, 2], turns[c, 3]
            if abs(kappa) <= straight:
                arc, px, py = _straight(body, corners, box_v, x_front, y_right, y_left)
            elif not touching and _apart(turns[c, 4], turns[c, 5], bx0, bx1, by0, by1, cx, cy):
                arc, px, py = math.inf, math.nan, math.nan  # as measured: never
            else:
                angle_a, ax, ay = _rotation_event(
                    offsets, c, cx, cy, sigma, box_v, box_h, math.inf
                )
                # Only a box corner met before the vehicle's corners matters.
                _offsets(corners, cx, cy, seen, 0)
                angle_b, bx, by = _rotation_event(
                    seen, 0, cx, cy, -sigma, vehicle_v, vehicle_h, angle_a
                )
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
