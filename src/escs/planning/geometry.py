"""Exact first contact of the vehicle with rectangular obstacles.

The vehicle is a rectangle whose reference point is the rear-axle centre (the
point the kinematic bicycle of Eqs. 1-3 describes).  With a constant
steering angle ``gamma`` that point drives a circle of radius
``L / tan(gamma)``, and the whole body rotates rigidly about the circle's
centre, which is fixed in the world and in the body.  Two convex polygons
first touch when a vertex of one reaches an edge of the other, so the first
contact is the smallest rotation at which

* a vehicle corner (rotating about the centre) crosses an obstacle edge, or
* an obstacle corner (rotating the other way about the centre, seen from the
  body) crosses a vehicle edge.

Each is a circle-line intersection in closed form; a straight path
(``gamma = 0``) is a translation.  The result is exact to rounding, for any
number of candidate paths and obstacles at once (NumPy broadcasting).

World frame: x forward along the road, y to the left, origin at the centre
of the vehicle's front bumper at the start; headings in radians.

Examples
--------
>>> from escs.parameters import PAPER_VEHICLE
>>> box = np.array([[10.0, 10.5, -1.75, 1.75]])  # a barrier 10 m ahead, one lane wide
>>> float(first_contact(np.array([0.0]), box, vehicle=PAPER_VEHICLE).path_length[0, 0])
10.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from escs.parameters import Vehicle

__all__ = [
    "Contact",
    "first_contact",
    "overlap",
    "separation",
    "vehicle_corners",
]

FloatArray = npt.NDArray[np.float64]


_STRAIGHT = 1e-12  # curvature below which a path counts as straight [1/m]


def vehicle_corners(
    x: npt.ArrayLike, y: npt.ArrayLike, heading: npt.ArrayLike, vehicle: Vehicle
) -> FloatArray:
    """World corners of the vehicle at rear-axle poses.

    Corners run rear-right, front-right, front-left, rear-left [m].
    """
    px, py, th = np.broadcast_arrays(
        np.asarray(x, float), np.asarray(y, float), np.asarray(heading, float)
    )
    body = np.array(
        [
            [-vehicle.rear_overhang, -vehicle.width / 2],
            [vehicle.front, -vehicle.width / 2],
            [vehicle.front, vehicle.width / 2],
            [-vehicle.rear_overhang, vehicle.width / 2],
        ]
    )
    c, s = np.cos(th)[..., None], np.sin(th)[..., None]
    wx = px[..., None] + c * body[:, 0] - s * body[:, 1]
    wy = py[..., None] + s * body[:, 0] + c * body[:, 1]
    return np.stack([wx, wy], axis=-1)


def separation(corners: FloatArray, boxes: FloatArray) -> FloatArray:
    """Largest separating gap between vehicle and boxes [m].

    Parameters
    ----------
    corners : numpy.ndarray, shape (..., 4, 2)
        Vehicle corners (see :func:`vehicle_corners`).
    boxes : numpy.ndarray, shape (..., 4)
        Axis-aligned obstacles ``(x_min, x_max, y_min, y_max)``.

    Returns
    -------
    numpy.ndarray
        Positive where apart (a lower bound on the distance), zero or
        negative where they touch or overlap; continuous in the pose.

    Notes
    -----
    The separating-axis test over the four face normals; the largest gap is
    continuous, which lets an integrator locate its zero as an event.
    """
    x_min, x_max, y_min, y_max = (boxes[..., i] for i in range(4))
    gaps = [
        x_min - corners[..., 0].max(axis=-1),
        corners[..., 0].min(axis=-1) - x_max,
        y_min - corners[..., 1].max(axis=-1),
        corners[..., 1].min(axis=-1) - y_max,
    ]
    # The vehicle's own axes: project the box corners on them.
    box = np.stack(
        [
            np.stack([x_min, y_min], -1),
            np.stack([x_max, y_min], -1),
            np.stack([x_max, y_max], -1),
            np.stack([x_min, y_max], -1),
        ],
        axis=-2,
    )
    u = corners[..., 1, :] - corners[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    for axis in (u, n):
        on_vehicle = np.einsum("...kj,...j->...k", corners, axis)
        on_box = np.einsum("...kj,...j->...k", box, axis)
        gaps.append(on_box.min(axis=-1) - on_vehicle.max(axis=-1))
        gaps.append(on_vehicle.min(axis=-1) - on_box.max(axis=-1))
    return np.asarray(np.max(np.stack(gaps, axis=0), axis=0), dtype=np.float64)


def overlap(corners: FloatArray, boxes: FloatArray) -> npt.NDArray[np.bool_]:
    """Whether vehicle rectangles touch or overlap boxes."""
    return separation(corners, boxes) <= 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class Contact:
    """First contact of every candidate path with every obstacle.

    Attributes
    ----------
    path_length : numpy.ndarray, shape (candidates, obstacles)
        Rear-axle arc length at first contact; ``inf`` if never [m].
    point : numpy.ndarray, shape (candidates, obstacles, 2)
        World point of first contact (NaN if never) [m].
    """

    path_length: FloatArray
    point: FloatArray


def _rotation_events(
    points: FloatArray,
    centre: FloatArray,
    direction: FloatArray,
    vertical: FloatArray,
    horizontal: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Smallest rotation at which points cross segments.

    Parameters
    ----------
    points : (C, O, P, 2)
        Points at the start.
    centre : (C, 1, 1, 2)
        Centre of rotation.
    direction : (C, 1, 1)
        +1 counter-clockwise, -1 clockwise.
    vertical : (C|1, O, V, 3)
        Segments ``x = a`` for ``lo <= y <= hi`` as ``(a, lo, hi)``.
    horizontal : (C|1, O, H, 3)
        Segments ``y = b`` for ``lo <= x <= hi`` as ``(b, lo, hi)``.

    Returns
    -------
    angle : (C, O)
        Smallest rotation angle >= 0 of any event; ``inf`` if none [rad].
    where : (C, O, 2)
        Position of the moving point at that event.
    """
    from escs.kernel.compiled import rotation_events

    n_c, n_o = points.shape[0], points.shape[1]
    angle = np.empty((n_c, n_o))
    where = np.empty((n_c, n_o, 2))
    rotation_events(
        points,
        np.ascontiguousarray(centre[:, 0, 0, :]),
        np.ascontiguousarray(direction[:, 0, 0], dtype=np.float64),
        vertical,
        horizontal,
        angle,
        where,
    )
    return angle, where


def _box_segments(boxes: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Vertical and horizontal edges of boxes."""
    x0, x1, y0, y1 = (boxes[..., i] for i in range(4))
    vertical = np.stack([np.stack([x0, y0, y1], -1), np.stack([x1, y0, y1], -1)], axis=-2)
    horizontal = np.stack([np.stack([y0, x0, x1], -1), np.stack([y1, x0, x1], -1)], axis=-2)
    return vertical, horizontal


def _box_corners(boxes: FloatArray) -> FloatArray:
    x0, x1, y0, y1 = (boxes[..., i] for i in range(4))
    return np.stack(
        [
            np.stack([x0, y0], -1),
            np.stack([x1, y0], -1),
            np.stack([x1, y1], -1),
            np.stack([x0, y1], -1),
        ],
        axis=-2,
    )


def first_contact(steering_angles: FloatArray, boxes: FloatArray, *, vehicle: Vehicle) -> Contact:
    """Exact first contact of constant-steering paths with boxes.

    Parameters
    ----------
    steering_angles : numpy.ndarray, shape (C,)
        Steering angle of each candidate path, positive to the left [rad].
    boxes : numpy.ndarray, shape (O, 4)
        Obstacles ``(x_min, x_max, y_min, y_max)`` in the world frame [m].
    vehicle : Vehicle
        The vehicle's rectangle.

    Returns
    -------
    Contact
        Arc length and point of first contact for every pair; arc length 0
        for a box that touches the vehicle at the start.

    Notes
    -----
    Inner kernel: inputs are trusted.  The arc length is measured along the
    rear axle's path; it is not bounded by a stopping distance here.
    """
    gamma = np.asarray(steering_angles, dtype=np.float64)
    obstacles = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    n_c, n_o = gamma.size, obstacles.shape[0]
    kappa = np.tan(gamma) / vehicle.wheelbase  # (C,)
    turning = np.abs(kappa) > _STRAIGHT
    safe_kappa = np.where(turning, kappa, 1.0)
    x0, y0 = vehicle.start
    start = np.array([x0, y0])
    body = vehicle_corners(x0, y0, 0.0, vehicle)  # (4, 2), world at the start
    body_vertical = np.array(
        [
            [x0 - vehicle.rear_overhang, y0 - vehicle.width / 2, y0 + vehicle.width / 2],
            [x0 + vehicle.front, y0 - vehicle.width / 2, y0 + vehicle.width / 2],
        ]
    )
    body_horizontal = np.array(
        [
            [y0 - vehicle.width / 2, x0 - vehicle.rear_overhang, x0 + vehicle.front],
            [y0 + vehicle.width / 2, x0 - vehicle.rear_overhang, x0 + vehicle.front],
        ]
    )
    vertical, horizontal = _box_segments(obstacles)  # (O, 2, 3)
    corners = _box_corners(obstacles)  # (O, 4, 2)

    # Turning paths: rotation about the fixed centre.
    centre = np.stack([np.full(n_c, x0), y0 + 1.0 / safe_kappa], axis=-1)[:, None, None, :]
    sigma = np.sign(safe_kappa)[:, None, None]
    # (a) vehicle corners rotate with the body, cross obstacle edges.
    moving = np.broadcast_to(body, (n_c, n_o, 4, 2))
    angle_a, where_a = _rotation_events(moving, centre, sigma, vertical[None], horizontal[None])
    # (b) obstacle corners, seen from the body, rotate the other way about the
    # same centre (the body frame coincides with the world frame at the start).
    fixed = np.broadcast_to(corners, (n_c, n_o, 4, 2))
    angle_b, where_b = _rotation_events(
        fixed,
        centre,
        -sigma,
        np.broadcast_to(body_vertical, (1, n_o, 2, 3)),
        np.broadcast_to(body_horizontal, (1, n_o, 2, 3)),
    )
    use_b = angle_b < angle_a
    angle = np.where(use_b, angle_b, angle_a)
    arc_turn = angle / np.abs(safe_kappa)[:, None]
    # The contact point in the world: (a) the moving corner's position; (b) the
    # obstacle corner itself, found by undoing the body rotation.
    point_turn = np.where(use_b[..., None], _world_of_b(where_b, centre, sigma, angle_b), where_a)

    # Straight paths: translation along +x.
    arc_straight, point_straight = _straight_events(body, vertical, corners, vehicle, start)

    path_length = np.where(turning[:, None], arc_turn, arc_straight[None, :])
    point = np.where(turning[:, None, None], point_turn, point_straight[None, :, :])
    # A box already touching the vehicle at the start: contact at 0.
    # At the start the vehicle is axis-aligned: an interval test is exact.
    touching = (
        (obstacles[:, 0] <= x0 + vehicle.front)
        & (obstacles[:, 1] >= x0 - vehicle.rear_overhang)
        & (obstacles[:, 2] <= y0 + vehicle.width / 2)
        & (obstacles[:, 3] >= y0 - vehicle.width / 2)
    )
    path_length = np.where(touching[None, :], 0.0, path_length)
    point = np.where(np.isfinite(path_length)[..., None], point, np.nan)
    return Contact(path_length=path_length, point=point)


def _world_of_b(
    where_b: FloatArray, centre: FloatArray, sigma: FloatArray, angle: FloatArray
) -> FloatArray:
    """World position of an obstacle corner met in the body frame."""
    # In the body frame the corner reached ``where_b`` after rotating by -sigma*angle
    # about the centre; rotate back by +sigma*angle to get the world point.
    c = centre[:, 0, 0, :][:, None, :]  # (C, 1, 2)
    phi = (sigma[:, 0, 0][:, None]) * np.where(np.isfinite(angle), angle, 0.0)
    d = where_b - c
    cos, sin = np.cos(phi), np.sin(phi)
    return np.stack(
        [
            c[..., 0] + cos * d[..., 0] - sin * d[..., 1],
            c[..., 1] + sin * d[..., 0] + cos * d[..., 1],
        ],
        axis=-1,
    )


def _straight_events(
    body: FloatArray,
    vertical: FloatArray,
    corners: FloatArray,
    vehicle: Vehicle,
    start: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """First contact of a straight path with each box."""
    # (a) vehicle corners meet vertical obstacle edges x = a.
    a, lo, hi = vertical[..., 0], vertical[..., 1], vertical[..., 2]  # (O, 2)
    px, py = body[:, 0], body[:, 1]  # (4,)
    s_a = a[:, :, None] - px[None, None, :]  # (O, 2, 4)
    ok_a = (s_a >= 0) & (py >= lo[:, :, None]) & (py <= hi[:, :, None])
    s_a = np.where(ok_a, s_a, np.inf).reshape(a.shape[0], -1)
    # (b) obstacle corners meet the vehicle's front edge.
    front = start[0] + vehicle.front
    qx, qy = corners[..., 0], corners[..., 1]  # (O, 4)
    s_b = qx - front
    ok_b = (s_b >= 0) & (qy >= start[1] - vehicle.width / 2) & (qy <= start[1] + vehicle.width / 2)
    s_b = np.where(ok_b, s_b, np.inf)
    best_a, best_b = s_a.min(axis=-1), s_b.min(axis=-1)
    index_a = np.argmin(s_a, axis=-1)
    corner_a = index_a % 4
    point_a = np.stack([px[corner_a] + best_a, py[corner_a]], axis=-1)
    index_b = np.argmin(s_b, axis=-1)
    point_b = np.take_along_axis(corners, index_b[:, None, None], axis=1)[:, 0, :]
    use_b = best_b < best_a
    return np.where(use_b, best_b, best_a), np.where(use_b[:, None], point_b, point_a)
