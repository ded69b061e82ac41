"""Exact first contact (circle-line events) against a brute-force sweep."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from escs.parameters import PAPER_VEHICLE, Vehicle
from escs.planning.geometry import first_contact, overlap, separation, vehicle_corners

SHAPE = PAPER_VEHICLE


def brute_force(gamma, box, length=60.0, samples=60001):
    """First overlapping sample along the path (1 mm resolution by default).

    ``box`` is one box ``(4,)`` or several ``(n, 4)``: one path, sampled once,
    against each of them (a float, or an array of ``n``).
    """
    s = np.linspace(0.0, length, samples)
    kappa = np.tan(gamma) / SHAPE.wheelbase
    x0, y0 = SHAPE.start
    if abs(kappa) < 1e-12:
        x, y, th = x0 + s, np.full_like(s, y0), np.zeros_like(s)
    else:
        x, y, th = x0 + np.sin(kappa * s) / kappa, y0 + (1 - np.cos(kappa * s)) / kappa, kappa * s
    boxes = np.atleast_2d(box)
    hits = overlap(vehicle_corners(x, y, th, SHAPE)[:, None], boxes[None, :])  # (samples, n)
    first = np.where(hits.any(axis=0), s[np.argmax(hits, axis=0)], np.inf)
    return float(first[0]) if np.ndim(box) == 1 else first


def test_straight_barrier():
    contact = first_contact(np.array([0.0]), np.array([[10.0, 10.5, -1.75, 1.75]]), vehicle=SHAPE)
    assert contact.path_length[0, 0] == 10.0
    np.testing.assert_allclose(contact.point[0, 0], [10.0, -SHAPE.width / 2])


def test_narrow_obstacle_meets_the_front_edge():
    # Narrower than the car: an obstacle corner meets the front edge (event type b).
    contact = first_contact(np.array([0.0]), np.array([[5.0, 5.2, -0.1, 0.1]]), vehicle=SHAPE)
    assert contact.path_length[0, 0] == pytest.approx(5.0)
    np.testing.assert_allclose(contact.point[0, 0], [5.0, -0.1])


def test_missed_and_behind():
    boxes = np.array([[10.0, 10.5, 3.0, 4.0], [-20.0, -15.0, -1.0, 1.0]])
    contact = first_contact(np.array([0.0]), boxes, vehicle=SHAPE)
    assert np.isinf(contact.path_length).all()
    assert np.isnan(contact.point).all()


def test_touching_at_the_start_is_contact_at_zero():
    contact = first_contact(np.array([0.1]), np.array([[0.0, 1.0, -0.5, 0.5]]), vehicle=SHAPE)
    assert contact.path_length[0, 0] == 0.0


def test_grid_against_brute_force():
    boxes = np.array(
        [
            [10, 10.5, -1.75, 1.75],
            [10, 10.5, 1.75, 5.25],
            [3, 60, 5.5, 6.0],
            [20, 21, -6, -5],
            [6.0, 6.3, 2.0, 2.2],
        ]
    )
    gammas = np.deg2rad(np.arange(-10.0, 10.5, 1.0))
    contact = first_contact(gammas, boxes, vehicle=SHAPE)
    for i, gamma in enumerate(gammas):
        for j, expected in enumerate(brute_force(gamma, boxes)):
            if np.isinf(expected):
                assert np.isinf(contact.path_length[i, j]), (i, j)
            else:
                # The sweep samples every 1 mm; the exact value lies just before it.
                assert 0.0 <= expected - contact.path_length[i, j] <= 1.5e-3, (i, j)


@settings(max_examples=60)
@given(
    gamma=st.floats(-0.1745, 0.1745),
    x=st.floats(0.5, 30.0),
    depth=st.floats(0.05, 5.0),
    y=st.floats(-12.0, 12.0),
    width=st.floats(0.05, 4.0),
)
def test_exact_contact_property(gamma, x, depth, y, width):
    box = np.array([x, x + depth, y, y + width])
    contact = first_contact(np.array([gamma]), box[None], vehicle=SHAPE)
    exact = contact.path_length[0, 0]
    expected = brute_force(gamma, box, length=40.0, samples=20001)
    if np.isinf(expected):
        # Only a graze thinner than the sweep's 2 mm step can be missed by it.
        if np.isfinite(exact) and exact < 40.0:
            kappa = np.tan(gamma) / SHAPE.wheelbase
            x0, y0 = SHAPE.start
            s = np.linspace(max(exact - 0.01, 0), min(exact + 0.01, 40.0), 2001)
            px = x0 + (np.sin(kappa * s) / kappa if abs(kappa) > 1e-12 else s)
            py = y0 + ((1 - np.cos(kappa * s)) / kappa if abs(kappa) > 1e-12 else 0 * s)
            corners = vehicle_corners(px, py, kappa * s, SHAPE)
            assert separation(corners, np.broadcast_to(box, (s.size, 4))).min() <= 1e-9
    else:
        # Never after the sweep's first overlap, but for rounding (found by Hypothesis: a
        # contact at 1 + 2e-16 m that the sweep samples at 1 m exactly).
        assert -1e-12 <= expected - exact <= 2.5e-3
        # At the exact contact the gap is zero.
        kappa = np.tan(gamma) / SHAPE.wheelbase
        x0, y0 = SHAPE.start
        if abs(kappa) > 1e-12:
            px, py = x0 + np.sin(kappa * exact) / kappa, y0 + (1 - np.cos(kappa * exact)) / kappa
        else:
            px, py = x0 + exact, y0
        gap = separation(vehicle_corners(px, py, kappa * exact, SHAPE)[None], box[None])[0]
        assert abs(gap) < 1e-7


def test_vehicle_shape_defaults_and_validation():
    assert SHAPE.rear_overhang == pytest.approx(0.92)
    assert SHAPE.start == (-3.38, 0.0)
    with pytest.raises(ValueError, match=r"^Invalid length 3.0: must be finite and >= wheelbase"):
        Vehicle(length=3.0)
    with pytest.raises(ValueError, match=r"^Invalid width 0.0"):
        Vehicle(width=0.0)


def test_separation_sign():
    corners = vehicle_corners(0.0, 0.0, 0.3, SHAPE)
    assert separation(corners, np.array([10.0, 11.0, 0.0, 1.0])) > 0
    assert separation(corners, np.array([0.0, 1.0, -0.2, 0.2])) < 0


@pytest.mark.parametrize("gamma", [1.3651397652017348e-10, 1e-8, -1e-6, 1e-4])
def test_nearly_straight_paths_keep_precision(gamma):
    # Radii up to 1e10 m: the rotation is computed from cross and dot products.
    box = np.array([[2.0, 3.0, 0.0, 1.0]])
    exact = first_contact(np.array([gamma]), box, vehicle=SHAPE).path_length[0, 0]
    assert exact == pytest.approx(2.0, abs=1e-6)


def _unpruned_event(points, cx, cy, sigma, vertical, horizontal):
    """Every crossing of ``_rotation_event`` measured, none skipped (the reference)."""
    from escs.kernel.boxes import _crossing, _turn

    best, best_x, best_y = math.inf, math.nan, math.nan
    for axis, segments in enumerate((vertical, horizontal)):
        for root in (1.0, -1.0):
            for px, py in points:
                dx, dy = px - cx, py - cy
                r = float(np.hypot(dx, dy))  # the C library's, as the kernel's
                for line, lo, hi in segments:
                    offset = line - (cx if axis == 0 else cy)
                    meets, ex, ey, along = _crossing.py_func(offset, r, root, axis, cx, cy, lo, hi)
                    psi = _turn.py_func(dx, dy, ex, ey, sigma) if meets else math.inf
                    if psi < best:
                        best = psi
                        best_x, best_y = (line, along) if axis == 0 else (along, line)
    return best, best_x, best_y


def _unpruned_contact(gamma, box):
    """The first contact of a curved arc with a box, every crossing measured."""
    x0, y0 = SHAPE.start
    body = vehicle_corners(x0, y0, 0.0, SHAPE)
    kappa = math.tan(gamma) / SHAPE.wheelbase
    cx, cy, sigma = x0, y0 + 1.0 / kappa, 1.0 if kappa > 0 else -1.0
    bx0, bx1, by0, by1 = box
    corners = [(bx0, by0), (bx1, by0), (bx1, by1), (bx0, by1)]
    own = [(body[0, 0], body[0, 1], body[2, 1]), (body[1, 0], body[0, 1], body[2, 1])]
    own_h = [(body[0, 1], body[0, 0], body[1, 0]), (body[2, 1], body[0, 0], body[1, 0])]
    a = _unpruned_event(
        body, cx, cy, sigma, [(bx0, by0, by1), (bx1, by0, by1)], [(by0, bx0, bx1), (by1, bx0, bx1)]
    )
    b = _unpruned_event(corners, cx, cy, -sigma, own, own_h)
    angle, px, py = a
    if b[0] < a[0]:
        phi = sigma * b[0]
        dx, dy = b[1] - cx, b[2] - cy
        c, s = math.cos(phi), math.sin(phi)
        angle, px, py = b[0], cx + (dx * c - dy * s), cy + (dx * s + dy * c)
    arc = angle / abs(kappa)
    touching = bx0 <= body[1, 0] and bx1 >= body[0, 0] and by0 <= body[2, 1] and by1 >= body[0, 1]
    arc = 0.0 if touching else arc
    return arc, (px, py) if math.isfinite(arc) else (math.nan, math.nan)


def test_the_crossings_left_unmeasured_change_no_contact():
    # The kernel skips a crossing whose chord already exceeds the best rotation, seeks a
    # box corner only before the vehicle's, and measures no box off the ring its body
    # sweeps: the same contact, bit for bit, as measuring every crossing. Boxes on a
    # whole-metre grid give flush faces and equal rotations; walls along the road, rings.
    rng = np.random.default_rng(19)
    for k in range(400):
        x, y = rng.uniform(-8, 30), rng.uniform(-12, 12)
        box = np.array([x, x + rng.uniform(0.05, 15), y, y + rng.uniform(0.05, 15)])
        if k % 4 == 0:
            box = np.round(box)
        if k % 4 == 1:  # a wall along the road, beside the vehicle or farther off
            box = np.array([-500.0, 500.0, y, y + 0.5])
        gammas = np.concatenate([rng.uniform(-0.6, 0.6, 6), [1e-9, -1e-7, 0.15, -0.15]])
        contact = first_contact(gammas, box[None], vehicle=SHAPE)
        for i, gamma in enumerate(gammas):
            arc, point = _unpruned_contact(float(gamma), box)
            assert contact.path_length[i, 0] == arc or (
                np.isinf(arc) and np.isinf(contact.path_length[i, 0])
            ), (k, i)
            np.testing.assert_array_equal(contact.point[i, 0], point)
