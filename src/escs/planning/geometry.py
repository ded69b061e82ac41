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
number of candidate paths and obstacles at once (one compiled loop over the
pairs, :func:`escs.kernel.boxes.box_contacts`).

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

import functools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from escs.kernel.formulas import rotated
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
    dx, dy = rotated(body[:, 0], body[:, 1], np.cos(th)[..., None], np.sin(th)[..., None])
    return np.stack([px[..., None] + dx, py[..., None] + dy], axis=-1)


def _rest_corners(vehicle: Vehicle) -> FloatArray:
    """The vehicle's corners about its rear axle, heading along x [m].

    :func:`vehicle_corners` at the origin, worked out once per vehicle (a
    fresh copy each call).
    """
    return _corners_at_origin(vehicle).copy()


@functools.lru_cache(maxsize=64)
def _corners_at_origin(vehicle: Vehicle) -> FloatArray:
    return vehicle_corners(0.0, 0.0, 0.0, vehicle)


@functools.lru_cache(maxsize=64)
def _start_corners(vehicle: Vehicle) -> FloatArray:
    """The vehicle's corners in the world at the start [m].

    Cached: never write.
    """
    corners: FloatArray = vehicle_corners(0.0, 0.0, 0.0, vehicle) + np.array(vehicle.start)
    return corners


@functools.lru_cache(maxsize=64)
def _start_pose(vehicle: Vehicle) -> FloatArray:
    """The rear axle's pose at the start, heading 0.

    Cached: never write.
    """
    return np.array([*vehicle.start, 0.0])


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
    from escs.kernel.boxes import box_contacts

    gamma = np.ascontiguousarray(steering_angles, dtype=np.float64).reshape(-1)
    obstacles = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4)
    x0, y0 = vehicle.start
    body = _start_corners(vehicle)  # (4, 2), world at the start
    path_length = np.empty((gamma.size, obstacles.shape[0]))
    point = np.empty((gamma.size, obstacles.shape[0], 2))
    box_contacts(gamma, vehicle.wheelbase, body, x0, y0, obstacles, _STRAIGHT, path_length, point)
    return Contact(path_length=path_length, point=point)
