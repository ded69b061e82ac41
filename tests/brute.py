"""Brute force for the contact and hull tests, written independently of escs.kernel."""

import math

import numpy as np


def polygons(local, x, y, h):
    """(T, P, 2) world polygons of a local outline at poses (T,)."""
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    return np.stack(
        [
            x[:, None] + c * local[:, 0] - s * local[:, 1],
            y[:, None] + s * local[:, 0] + c * local[:, 1],
        ],
        -1,
    )


def gaps(a, b):
    """Separating-axis gaps of (T, P, 2) and (T, Q, 2) convex polygons."""
    best = np.full(a.shape[0], -np.inf)
    for p, q in ((a, b), (b, a)):
        edges = np.roll(p, -1, axis=1) - p
        nx, ny = edges[..., 1], -edges[..., 0]  # (T, P) outward normals, made unit
        length = np.sqrt(nx * nx + ny * ny)  # as np.linalg.norm rounds it (not hypot)
        nx, ny = nx / length, ny / length
        faces = p[..., 0] * nx + p[..., 1] * ny
        # Each vertex of q on each normal of p: (T, Q, P), the lowest over Q.
        lowest = (q[:, :, None, 0] * nx[:, None, :] + q[:, :, None, 1] * ny[:, None, :]).min(1)
        best = np.maximum(best, (lowest - faces).max(axis=1))
    return best


def _radius(outline):
    """The largest distance of an outline's (P, 2) vertices from their mean."""
    return float(np.hypot(*(outline - outline.mean(axis=0)).T).max())


def grown(local, clearance):
    """A convex polygon grown by ``clearance`` on every side, counter-clockwise.

    The intersection (SciPy's half-space intersection, not the mitres escs
    writes) of the half-planes bounded by the polygon's support lines moved
    out by ``clearance``: along its faces' normals, and along the normals
    that split each corner's turn into equal turns of at most 90 degrees.
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    if clearance == 0.0:
        return local
    edges = np.roll(local, -1, axis=0) - local
    angles = np.arctan2(-edges[:, 0], edges[:, 1])  # each face's outward normal
    directions = []
    for k in range(len(local)):
        turn = (angles[k] - angles[k - 1]) % (2 * math.pi)
        if turn > 1.5 * math.pi:
            turn = 0.0  # collinear faces, rounded
        pieces = max(math.ceil(turn / (0.5 * math.pi) - 1e-9), 1)
        directions += [angles[k - 1] + turn * j / pieces for j in range(1, pieces + 1)]
    normals = np.column_stack([np.cos(directions), np.sin(directions)])
    support = (local @ normals.T).max(axis=0) + clearance
    inside = local.mean(axis=0)
    planes = np.column_stack([normals, -support])
    corners = HalfspaceIntersection(planes, inside).intersections
    return corners[ConvexHull(corners).vertices]  # counter-clockwise in 2-D


def first_touch(ego, obstacle, times, horizon, clearance=0.0):
    """First of ``times`` at which the ego's (T, 4, 2) polygons come within ``clearance``.

    Within: touching the obstacle grown by ``clearance`` (:func:`grown`).
    Only the samples where the two polygons' enclosing circles meet are
    tested: elsewhere they are apart.
    """
    if not times.size:
        return math.inf
    knots = obstacle.knots(horizon)
    there = np.ones(times.size, dtype=bool)
    if len(knots) > 1:
        there = (times >= knots[0, 0]) & (times <= knots[-1, 0])
    poses = [np.interp(times, knots[:, 0], knots[:, k]) for k in (1, 2, 3)]
    local = grown(obstacle.local_outline(), clearance)
    # Rigid outlines: each keeps its vertices' distances from their mean, rounding aside.
    reach = (_radius(ego[0]) + _radius(local)) * (1 + 1e-9) + 1e-9
    centre = polygons(local.mean(axis=0)[None], *poses)[:, 0]
    apart = np.hypot(*(ego.mean(axis=1) - centre).T)
    near = np.flatnonzero(there & (apart <= reach))
    other = polygons(local, *(pose[near] for pose in poses))
    touching = near[gaps(ego[near], other) <= 0.0]
    return float(times[touching[0]]) if touching.size else math.inf


def assert_never_later(candidate, firsts, slack):
    """Escs's first contact is never later than brute force's, and is a real one.

    ``firsts`` holds brute force's first touch of each body (``inf`` if none);
    a contact it finds must be escs's, no later; the body escs names must be
    touched by brute force within ``slack`` after escs's time (one sample, or
    a graze within the search's resolution), unless brute force misses it.
    """
    earliest = min(firsts)
    if math.isinf(earliest):
        return  # escs may still find a graze between the samples
    assert candidate.outcome == "contact"
    assert candidate.time is not None
    assert candidate.time <= earliest + 1e-6
    k = candidate.obstacle
    assert k is not None
    assert firsts[k] <= candidate.time + slack or math.isinf(firsts[k])


def darting(rng, kind="car"):
    """A recorded body whose velocity changes sharply at every knot.

    Each segment (0.2-0.8 s) it crawls or darts (0.2 to 25 m/s) in a new
    direction, turning as it goes: a search that stepped by one segment's
    velocity past that segment's end would miss what the next one hits.
    """
    from escs import Obstacle

    n = int(rng.integers(3, 7))
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 0.8, n - 1))])
    x, y = np.empty(n), np.empty(n)
    x[0], y[0] = rng.uniform(8.0, 30.0), rng.uniform(-8.0, 8.0)
    heading = np.cumsum(rng.normal(0.0, 0.6, n))
    for k in range(1, n):
        speed, direction = rng.choice([0.2, 1.0, 8.0, 25.0]), rng.uniform(-math.pi, math.pi)
        x[k] = x[k - 1] + speed * (t[k] - t[k - 1]) * math.cos(direction)
        y[k] = y[k - 1] + speed * (t[k] - t[k - 1]) * math.sin(direction)
    return Obstacle(kind=kind, trajectory=np.column_stack([t, x, y, heading]).tolist())


def monotone_chain(points):
    """Andrew's monotone chain in plain Python: counter-clockwise, lowest first."""
    unique = sorted(set(points))  # of equal points (0.0 and -0.0) the first is kept
    if len(unique) <= 2:
        return unique

    def chain(ordered):
        out = []
        for q in ordered:
            while len(out) >= 2:
                (ox, oy), (ax, ay) = out[-2], out[-1]
                if (ax - ox) * (q[1] - oy) - (ay - oy) * (q[0] - ox) > 0:
                    break
                out.pop()
            out.append(q)
        return out

    return chain(unique)[:-1] + chain(reversed(unique))[:-1]
