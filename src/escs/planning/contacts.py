"""First contacts of every candidate with every body.

The arcs' contacts with aligned boxes in closed form
(:func:`~escs.planning.geometry.first_contact`), and every other pair -- arcs
among moving or askew bodies, trajectories among all -- by the compiled search
(:func:`~escs.kernel.contact.moving_contacts`), crossing the boundary as
named records.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from escs._validation import (
    InputError,
    shown,
)
from escs.kernel import formulas
from escs.parameters import ROAD_USERS, RoadUserClass
from escs.planning.geometry import _rest_corners, _start_pose, first_contact
from escs.planning.scenario import (
    PlanScenario,
    _braking_law,
    _centred_body,
    _curvatures,
    _outlines,
    _stop_length,
)
from escs.planning.world import FloatArray, Obstacle, _ahead, _knot_end, _point_speeds

__all__ = []

if TYPE_CHECKING:
    from escs.kernel.contact import Bodies, Ego, Found
    from escs.kernel.costs import Struck


class _Contacts(NamedTuple):
    """First contact of every candidate, before severity."""

    obstacle: npt.NDArray[np.int64]  # index into scenario.bodies; -1 where none before stopping
    path_length: FloatArray  # inf where none
    point: FloatArray  # (C, 2)
    stop_length: FloatArray  # (C,): distance driven to rest (or to the trajectory's end)
    normal: FloatArray  # (C, 2): unit normal of the contacted face, from the vehicle
    velocity: FloatArray  # (C, 2): the other body's velocity at the contact point
    pose: FloatArray  # (C, 3): the other body's reference pose at contact
    speed: FloatArray  # (C,): the vehicle's speed at contact; NaN: from the braking law (arcs)
    time: FloatArray  # (C,): time of contact; NaN: from the braking law (arcs)
    ego: FloatArray  # (C, 3): the vehicle's centre pose at contact; NaN: from the arc
    demand: FloatArray  # (C,): friction a trajectory needs [g]; NaN: from the arc
    sharpest: FloatArray  # (C,): a trajectory's sharpest curvature [1/m]; NaN: from the arc


def _no_contacts(n: int, stop: float) -> _Contacts:
    # Every field its own array: _box_details writes normals and poses in place.
    nan2 = np.full((n, 2), np.nan)
    nan3 = np.full((n, 3), np.nan)
    return _Contacts(
        np.full(n, -1), np.full(n, np.inf), nan2, np.full(n, stop), nan2.copy(),
        np.zeros((n, 2)), nan3, np.full(n, np.nan), np.full(n, np.nan), nan3.copy(),
        np.full(n, np.nan), np.full(n, np.nan),
    )  # fmt: skip


def _body_table(scenario: PlanScenario) -> Struck:
    """Every body's masses, stiffness, people and kind (cached)."""
    cached = scenario._cache.get("struck")
    if cached is not None:
        return cast("Struck", cached)
    from escs.kernel.costs import Struck

    bodies = scenario.bodies
    classes = [o.road_user for o in bodies] or [ROAD_USERS["barrier"]]
    masses = np.array(
        [c.mass if o.mass is None else o.mass for o, c in zip(bodies, classes, strict=False)]
        or [math.inf],
        dtype=np.float64,
    )
    stiffness = np.array(
        [_stiffness(o, c) for o, c in zip(bodies, classes, strict=False)] or [math.inf],
        dtype=np.float64,
    )
    rigid = np.array([c.rigid for c in classes])
    # A person of an unknown obstacle has a pedestrian's mass, not the rigid body's.
    person = ROAD_USERS["pedestrians"].mass
    table = Struck(
        masses,
        stiffness,
        np.array([o.people for o in bodies] or [0], dtype=np.int64),
        np.where(rigid, person, masses).astype(np.float64),
        np.array([c.vulnerable for c in classes]),
        rigid,
    )
    scenario._cache["struck"] = table
    return table


def _stiffness(body: Obstacle, kind: RoadUserClass) -> float:
    """A body's stiffness: its own, or its class's at its mass [N/m].

    A mass given without a stiffness keeps the class's crush per impact
    speed, ``sqrt(m / k)``: the stiffness scales with the mass (docs/roads.md).
    """
    if body.stiffness is not None:
        return float(body.stiffness)
    if body.mass is None or not math.isfinite(kind.mass) or not math.isfinite(kind.stiffness):
        return float(kind.stiffness)
    return float(kind.stiffness) * float(body.mass) / float(kind.mass)


def _box_details(scenario: PlanScenario, contacts: _Contacts, rows: npt.NDArray[np.int64]) -> None:
    """Write the face normals and poses of arcs' contacts with boxes.

    ``rows`` (C,) holds each arc's box among the scenario's aligned boxes,
    -1 for none; ``contacts``' normals and poses are written where it is
    one.
    """
    from escs.kernel.contact import box_normals

    index = np.flatnonzero(rows >= 0)
    if not index.size:
        return
    vehicle = scenario.vehicle
    boxes = scenario._aligned().boxes[rows[index]]
    faces = np.empty((index.size, 2))
    box_normals(
        scenario._gammas[index],
        contacts.path_length[index],
        vehicle.wheelbase,
        _rest_corners(vehicle),
        _start_pose(vehicle),
        boxes,
        faces,
    )
    contacts.normal[index] = faces
    contacts.pose[index, 0] = 0.5 * (boxes[:, 0] + boxes[:, 1])
    contacts.pose[index, 1] = 0.5 * (boxes[:, 2] + boxes[:, 3])
    contacts.pose[index, 2] = 0.0


def _exact_contacts(scenario: PlanScenario) -> _Contacts:
    """First contacts: the arcs', then the trajectories'."""
    if not scenario.steering_angles:
        return _trajectory_contacts(scenario)
    arcs = _arc_contacts(scenario)
    if not scenario.candidates:
        return arcs
    more = _trajectory_contacts(scenario)
    return _Contacts._make(np.concatenate([a, b]) for a, b in zip(arcs, more, strict=True))


def _arc_contacts(scenario: PlanScenario) -> _Contacts:
    stop = _stop_length(scenario)
    gammas = scenario._gammas
    n = gammas.size
    contacts = _no_contacts(n, stop)
    if not scenario.bodies:
        return contacts
    table = scenario._aligned()
    if table.boxes.size:
        contact = first_contact(gammas, table.boxes, vehicle=scenario.vehicle)
        reached = np.where(contact.path_length < stop, contact.path_length, np.inf)
        first = np.argmin(reached, axis=1)
        every = np.arange(n)
        length = reached[every, first]
        hit = np.isfinite(length)
        contacts = contacts._replace(
            obstacle=np.where(hit, table.which[first], -1),
            path_length=length,
            point=np.where(hit[:, None], contact.point[every, first], np.nan),
        )
        _box_details(scenario, contacts, np.where(hit, first, -1))
    if table.which.size == table.mask.size:
        return contacts
    return _merge_moving(scenario, contacts, np.flatnonzero(~table.mask))


def _search_bodies(
    scenario: PlanScenario,
    which: npt.NDArray[np.int64] | None,
    horizon: float,
    *,
    whole: bool = False,
) -> Bodies:
    """:func:`_bodies` of the scenario's bodies ``which``, cached.

    ``which`` None: all of them.  By horizon: bodies built for a later one
    would give the moving bodies' knots other rounding, and a plan would
    then depend on the plans before it.  What no horizon changes (their
    outlines, their recorded knots) is read once for all horizons
    (:class:`_BodyParts`), and bodies of ``whole`` recordings with none
    moving at a constant velocity are one for every horizon.  The search
    only reads them.
    """
    every = scenario.bodies
    if which is not None and which.size == len(every):  # all of them, in order
        which = None
    chosen = None if which is None else tuple(which.tolist())
    parts = cast(
        "_BodyParts",
        scenario._kept(
            ("body parts", chosen),
            lambda: _body_parts(
                every if chosen is None else [every[k] for k in chosen], scenario.clearance
            ),
        ),
    )
    # With nothing to place at the horizon, the whole recordings' bodies are one for all.
    key = ("bodies", chosen, None if whole and not parts.drifting.size else horizon, whole)
    return cast("Bodies", scenario._kept(key, lambda: _bodies(parts, horizon, whole)))


class _BodyParts(NamedTuple):
    """What the search reads of some bodies, at any horizon.

    ``outlines``, ``sizes`` their polygons about their reference points,
    grown by the clearance and padded; ``radius`` each one's farthest point
    from its reference point [m]; ``knots`` (K, 4) and ``offsets`` (B + 1)
    their poses one after another (:func:`_knots`), those of a body moving
    at a constant velocity, row ``drifting`` its second, still to be placed at
    the horizon from its first with velocity ``velocity`` (A, 2) [m/s].
    """

    outlines: FloatArray
    sizes: npt.NDArray[np.int64]
    radius: FloatArray
    knots: FloatArray
    offsets: npt.NDArray[np.int64]
    drifting: npt.NDArray[np.int64]
    velocity: FloatArray


def _body_parts(bodies: Sequence[Obstacle], clearance: float) -> _BodyParts:
    """The :class:`_BodyParts` of ``bodies``, clearance [m] added."""
    outlines, sizes = _outlines(bodies, clearance=clearance)
    knots_list = _knots(bodies, 1.0)  # a moving body's second knot is placed per horizon
    offsets = np.zeros(len(bodies) + 1, dtype=np.int64)
    np.cumsum([len(k) for k in knots_list], out=offsets[1:])
    drifts = [o._drift() for o in bodies]
    moving = [k for k, drift in enumerate(drifts) if drift is not None]
    velocity = np.array([drifts[k] for k in moving], dtype=np.float64) if moving else _STANDING
    return _BodyParts(
        outlines,
        sizes,
        np.hypot(outlines[..., 0], outlines[..., 1]).max(axis=1),  # padded with 0
        np.concatenate(knots_list),  # one after another, never padded to the longest
        offsets,
        offsets[moving] + 1 if moving else _NONE_DRIFTING,
        velocity,
    )


_STANDING = np.zeros((0, 2))
_STANDING.setflags(write=False)
_NONE_DRIFTING = np.zeros(0, dtype=np.int64)
_NONE_DRIFTING.setflags(write=False)


def _bodies(parts: _BodyParts, horizon: float, whole: bool = False) -> Bodies:
    """The bodies for the contact search, up to ``horizon``.

    Each is grown by the clearance on every side, so a contact with it is a
    pass within the clearance.  A body moving at a constant velocity goes on
    to ``horizon`` (as :meth:`~escs.planning.world.Obstacle.knots`).  A
    recorded body's speed bound covers the segments that begin before
    ``horizon``, or, ``whole``, its whole recording (a search that may run
    past ``horizon``).
    """
    from escs.kernel.contact import Bodies

    outlines, offsets, radius = parts.outlines, parts.offsets, parts.radius
    knots = parts.knots
    if parts.drifting.size:
        knots = knots.copy()
        end = _knot_end(horizon)
        first = knots[parts.drifting - 1]
        knots[parts.drifting, 0] = end
        knots[parts.drifting, 1], knots[parts.drifting, 2] = _ahead(
            (first[:, 1], first[:, 2]), parts.velocity.T, end
        )
    m = offsets.size - 1
    # The fastest point over the segments the plan can reach (those that begin before
    # the vehicle stops, the first always), not over the whole recording; every
    # body's segments at once, the rows between two bodies left out.
    owner = np.repeat(np.arange(m), np.diff(offsets))[:-1]  # the body of each row's segment
    step = np.diff(knots, axis=0)
    speeds = np.full(len(knots), -np.inf)  # one row more: every body's range holds one
    ends = offsets[1:-1] - 1  # a body's last knot, to the next body's first: no segment
    counted = np.ones(len(step), dtype=np.bool_)
    counted[ends] = False
    if not whole:
        counted &= (knots[:-1, 0] <= horizon) | np.isin(np.arange(len(step)), offsets[:-1])
    speeds[:-1][counted] = _point_speeds(step[counted], radius[owner[counted]])
    bound = np.maximum.reduceat(speeds, offsets[:-1]) * (1.0 + 1e-12)
    bound[np.diff(offsets) < 2] = 0.0  # one knot: it stands
    return Bodies(outlines, parts.sizes, knots, offsets, bound, _swept(knots, offsets, radius))


def _knots(bodies: Sequence[Obstacle], horizon: float) -> list[FloatArray]:
    """Every body's knots, their headings unwrapped at once.

    As :meth:`~escs.planning.world.Obstacle.knots` gives them, but for the
    sign of a zero heading after the first, which :func:`numpy.unwrap`
    turns from -0.0 to 0.0.

    A recorded heading is unwrapped (:func:`numpy.unwrap`) only where it
    jumps by pi or more: elsewhere unwrapping leaves it as it is, so the
    headings of all the recordings are read in one pass.
    """
    raw = [o.poses() for o in bodies]  # read-only: unwrapped copies replace them
    recorded = [(k, r) for k, r in enumerate(raw) if r is not None]
    if recorded:
        headings = np.concatenate([r[:, 3] for _, r in recorded])
        jumps = np.abs(np.diff(headings)) >= math.pi
        starts = np.cumsum([0] + [len(r) for _, r in recorded])
        jumps[starts[1:-1] - 1] = False  # from one recording to the next is no jump
        counts = np.add.reduceat(np.r_[jumps, False], starts[:-1])
        for j in np.flatnonzero(counts).tolist():
            k = recorded[j][0]
            raw[k] = bodies[k].knots(horizon)
    return [o.knots(horizon) if r is None else r for o, r in zip(bodies, raw, strict=True)]


def _arc_boxes(
    kappa: FloatArray, start: tuple[float, float], stop: float, reach: float
) -> FloatArray:
    """The box each braking arc's body never leaves [m].

    ``(x_min, x_max, y_min, y_max)`` per arc of curvature ``kappa`` [1/m]
    (:func:`~escs.planning.scenario._curvatures`).

    The broad phase of the arcs: the rear axle drives the circle of
    :func:`~escs.kernel.formulas.path_point` from ``start`` (heading 0) to the
    stopping distance ``stop`` and stands there; every point of the body
    stays within ``reach`` of it.  The circle's extremes lie at its ends or
    where its heading is a multiple of 90 degrees; a body whose whole motion
    misses the box is never searched against the arc.
    """
    end = kappa * stop  # the heading at rest
    quarter = 0.5 * math.pi
    most = int(np.ceil(np.abs(end).max(initial=0.0) / quarter)) + 1
    turns = np.arange(-most, most + 1) * quarter
    headings = np.concatenate(
        [
            np.zeros((kappa.size, 1)),
            end[:, None],
            np.broadcast_to(turns, (kappa.size, turns.size)),
        ],
        axis=1,
    )
    inside = (headings >= np.minimum(end, 0.0)[:, None]) & (
        headings <= np.maximum(end, 0.0)[:, None]
    )
    curved = kappa != 0.0
    safe = np.where(curved, kappa, 1.0)[:, None]
    with np.errstate(over="ignore", invalid="ignore"):  # a tiny curvature's far turns: unused
        x = np.where(curved[:, None], np.sin(headings) / safe, 0.0)
        y = np.where(curved[:, None], 2.0 * np.sin(0.5 * headings) ** 2 / safe, 0.0)
    x[~curved, 1] = stop  # a straight path: from the start to rest
    x, y = np.where(inside, x, np.nan), np.where(inside, y, np.nan)
    grow = reach * (1.0 + 1e-9) + 1e-9 * (stop + abs(start[0]) + abs(start[1]))  # rounding
    return np.column_stack(
        [
            start[0] + np.nanmin(x, axis=1) - grow,
            start[0] + np.nanmax(x, axis=1) + grow,
            start[1] + np.nanmin(y, axis=1) - grow,
            start[1] + np.nanmax(y, axis=1) + grow,
        ]
    )


def _swept(
    knots: FloatArray, offsets: npt.NDArray[np.int64], radius: float | FloatArray
) -> FloatArray:
    """``(x_min, x_max, y_min, y_max)`` each body never leaves [m].

    Its reference point's knots (linear between them) grown by ``radius``,
    the largest distance of its polygon from that point: one per body, or
    one for all [m].
    """
    starts = offsets[:-1]
    return np.column_stack(
        [
            np.minimum.reduceat(knots[:, 1], starts) - radius,
            np.maximum.reduceat(knots[:, 1], starts) + radius,
            np.minimum.reduceat(knots[:, 2], starts) - radius,
            np.maximum.reduceat(knots[:, 2], starts) + radius,
        ]
    )


WINDOWS = 32
"""Windows of time the broad phase bounds each motion over (0: none)."""


def _grid(ego: Ego) -> float:
    """The length of the broad phase's windows of time [s].

    :data:`WINDOWS` equal windows up to the end of the candidates' motion
    (an arc's rest, a trajectory's last sample), and one after it
    (:func:`~escs.kernel.contact.moving_contacts`); 0: no windows.
    """
    if ego.arcs:
        span = formulas.stop_time(*ego.law.tolist())
    else:
        span = float(ego.knots[ego.offsets[1:] - 1, 0].max(initial=0.0))
    return _window(min(span, float(ego.horizon.max(initial=0.0))))


def _window(span: float) -> float:
    """The broad phase's window over ``span`` [s] (:func:`_grid`)."""
    return span / WINDOWS if WINDOWS and span > 0.0 else 0.0


def _search(
    scenario: PlanScenario,
    ego: Ego,
    bodies: Bodies,
    skip: npt.NDArray[np.bool_] | None = None,
    budget: npt.NDArray[np.int64] | None = None,
    grid: float | None = None,
) -> Found:
    """Each candidate's first contact, within the step budget.

    ``skip`` (C, B) marks the pairs not to search; ``budget`` (1,) holds
    the steps left when searches share one (the rounds after contacts);
    ``grid`` is :func:`_grid` of ``ego`` when known.  A plan over the
    budget is refused (InputError).
    """
    from escs.kernel.contact import MAX_STEPS, Found, moving_contacts, search_order

    n, m = ego.horizon.size, bodies.sizes.size
    if skip is None:
        skip = np.zeros((n, m), dtype=np.bool_)
    found = Found.empty(n)
    if budget is None:
        budget = np.array([MAX_STEPS], dtype=np.int64)
    # Only each candidate's first contact is read: the bodies nearest where the
    # candidates start are searched first, and the others only until that contact.
    # A body whose box misses the box of every candidate's is never visited.
    order = np.empty(m, dtype=np.int64)
    order = order[: search_order(ego, bodies, formulas.CONTACT_TIME_TOLERANCE, order)]
    if not (np.diff(bodies.offsets)[order] > 1).any():
        # Only standing bodies: each one's box is its box in every window, and bounding
        # the candidates' motions window by window costs more than the pairs it drops.
        grid = 0.0
    moving_contacts(
        ego, bodies, np.ascontiguousarray(skip), formulas.CONTACT_TIME_TOLERANCE, budget,
        found, order, _grid(ego) if grid is None else grid, WINDOWS,
    )  # fmt: skip
    if budget[0] < 0:
        raise InputError(
            f"Invalid scenario {shown(scenario.name)}: its contact search needs more than "
            f"{MAX_STEPS:,} steps (the documented limit, a few seconds): bodies move fast or "
            "stay within millimetres of the paths for long; plan fewer candidates or bodies."
        )
    return found


def _merge_moving(
    scenario: PlanScenario, contacts: _Contacts, which: npt.NDArray[np.int64]
) -> _Contacts:
    """Arcs' contacts with moving or askew bodies, where earlier."""
    from escs.kernel.compiled import braking_arrays, braking_at_times
    from escs.kernel.contact import Ego

    vehicle = scenario.vehicle
    gammas = scenario._gammas
    n = gammas.size
    law = _braking_law(scenario)
    horizon = formulas.stop_time(float(scenario.speed), *law.tolist())
    if scenario.contacts == "all":  # once stopped, it is still a body until the end
        horizon = max(horizon, scenario.end)
    record = _search_bodies(scenario, which, horizon)
    x0, y0 = vehicle.start
    body = _rest_corners(vehicle)  # about the rear axle
    reach = float(np.hypot(body[:, 0], body[:, 1]).max())
    boxes = _arc_boxes(_curvatures(scenario), (x0, y0), _stop_length(scenario), reach)
    ego = Ego(
        True, gammas, np.zeros((1, 5)), np.zeros(n + 1, dtype=np.int64), body, reach,
        np.zeros(n), np.zeros((n, 3)), np.full(n, horizon), boxes, np.array([x0, y0, 0.0]),
        np.concatenate([[float(scenario.speed)], law]), vehicle.wheelbase,
        np.zeros(n, dtype=np.bool_),
    )  # fmt: skip
    found = _search(scenario, ego, record)
    first, t_moving = found.body, found.time
    # The time of each box contact, to compare.
    t_box = np.full(n, np.inf)
    boxed = contacts.obstacle >= 0
    if boxed.any():
        out = [np.empty(int(boxed.sum()), dtype=np.bool_)] + [
            np.empty(int(boxed.sum())) for _ in range(3)
        ]
        lc = scenario.parameters.longitudinal
        braking_arrays(
            np.full(int(boxed.sum()), float(scenario.speed)),
            np.maximum(contacts.path_length[boxed], 0.0), np.full(int(boxed.sum()), law[0]),
            lc.force, lc.drag_coefficient, lc.gain, lc.max_deceleration, *out,
        )  # fmt: skip
        t_box[boxed] = np.where(contacts.path_length[boxed] <= 0.0, 0.0, out[2])
    moving_first = np.isfinite(t_moving) & (t_moving < t_box)
    if not moving_first.any():
        return contacts
    distance = np.empty(n)
    braking_at_times(
        float(scenario.speed), np.where(moving_first, t_moving, 0.0), law, distance,
        np.empty(n),
    )  # fmt: skip
    pick = moving_first
    return contacts._replace(
        obstacle=np.where(pick, which[first], contacts.obstacle),
        path_length=np.where(pick, np.where(t_moving > 0.0, distance, 0.0), contacts.path_length),
        point=np.where(pick[:, None], found.point, contacts.point),
        normal=np.where(pick[:, None], found.normal, contacts.normal),
        velocity=np.where(pick[:, None], found.velocity, contacts.velocity),
        pose=np.where(pick[:, None], found.other, contacts.pose),
        time=np.where(pick, t_moving, contacts.time),
    )


def _at_rest(speed: FloatArray) -> npt.NDArray[np.bool_]:
    """Whether a trajectory ending at ``speed`` ends at rest."""
    return np.asarray(speed <= formulas.STANDSTILL_SPEED * (1.0 + 1e-9))


def _rested(
    knots: FloatArray, offsets: npt.NDArray[np.int64], end: float
) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """Trajectories that end at rest, standing on until ``end`` [s]."""
    from escs.kernel.after import rested

    last = knots[offsets[1:] - 1]
    if not (_at_rest(last[:, 4]) & (last[:, 0] < end)).any():
        return knots, offsets
    return cast(
        "tuple[FloatArray, npt.NDArray[np.int64]]",
        rested(knots, offsets, end, formulas.STANDSTILL_SPEED * (1.0 + 1e-9)),
    )


def _trajectory_contacts(scenario: PlanScenario) -> _Contacts:
    """First contacts of the supplied trajectories with every body.

    Every body, aligned boxes and road walls among them, is a polygon to
    the same search (:func:`~escs.kernel.contact.moving_contacts`); the
    vehicle follows each trajectory's samples, linearly between them.
    """
    from escs.kernel.contact import Ego
    from escs.kernel.trajectories import driven_at

    vehicle = scenario.vehicle
    body = _centred_body(vehicle)
    reach = float(np.hypot(body[:, 0], body[:, 1]).max())
    samples = scenario._samples
    assert samples is not None  # the scenario holds trajectories
    n = samples.demand.size
    contacts = _no_contacts(n, 0.0)._replace(
        stop_length=samples.driven[samples.offsets[1:] - 1],
        demand=samples.demand,
        sharpest=samples.sharpest,
    )
    bodies = scenario.bodies
    if not bodies:
        return contacts

    def motions() -> Ego:  # the search only reads it: once a scenario
        knots, offsets = samples.knots, samples.offsets
        if scenario.contacts == "all":  # once stopped, it is still a body until the end
            knots, offsets = _rested(knots, offsets, scenario.end)
        return Ego(
            False, np.zeros(n), knots, offsets, body, reach, samples.bound * (1.0 + 1e-12),
            samples.spread * (1.0 + 1e-12), knots[offsets[1:] - 1, 0],
            _swept(knots, offsets, reach), np.zeros(3), np.zeros(8), vehicle.wheelbase,
            np.zeros(n, dtype=np.bool_),
        )  # fmt: skip

    ego = cast("Ego", scenario._kept("trajectories", motions))
    horizon = ego.horizon
    found = _search(scenario, ego, _search_bodies(scenario, None, float(horizon.max())))
    first, time = found.body, found.time
    hit = np.isfinite(time)
    if not hit.any():
        return contacts
    length = np.full(n, np.inf)
    where = np.flatnonzero(hit)
    reached = np.empty(where.size)
    driven_at(samples.knots, samples.driven, samples.offsets, where, time[where], reached)
    length[where] = reached
    return contacts._replace(
        obstacle=np.where(hit, first, -1),
        path_length=length,
        point=np.where(hit[:, None], found.point, np.nan),
        normal=np.where(hit[:, None], found.normal, np.nan),
        velocity=np.where(hit[:, None], found.velocity, 0.0),
        pose=np.where(hit[:, None], found.other, np.nan),
        speed=np.where(hit, found.speed, np.nan),
        time=np.where(hit, time, np.nan),
        ego=np.where(hit[:, None], found.pose, np.nan),
    )
