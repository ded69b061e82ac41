"""Every contact of a path to rest, and what hits it stopped.

After each contact a planar impulse (:func:`~escs.kernel.formulas.planar_impulse`)
changes the vehicle's velocity; it slides on along the new velocity, its
heading unchanged, braking by its law with the deceleration capped by the
road's grip, to rest, and stands until the scenario's end
(:func:`~escs.kernel.after.run_out`).  The same never-miss search
(:func:`~escs.kernel.contact.moving_contacts`) then finds what it touches
next among the bodies it has not yet hit.  A body hit once is resolved by
its impulse and not searched again for that path (the struck body's own
motion after it is not predicted), and the road boundary's segments, met one
after another while the vehicle still touches the one before, are one
sustained contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from escs._validation import InputError, shown
from escs.kernel import formulas
from escs.kernel.after import after_impacts
from escs.kernel.contact import MAX_STEPS, Ego, pair_gaps
from escs.planning.contacts import _body_table, _search, _search_bodies, _window
from escs.planning.scenario import PlanScenario, _centred_body, _outlines
from escs.planning.world import (
    MAX_CONTACTS,
    MAX_RUN_OUT_SAMPLES,
    RUN_OUT_STEP,
    FloatArray,
    Obstacle,
)

__all__ = []

if TYPE_CHECKING:
    from escs.kernel.contact import Bodies


_UNUSED = np.zeros(8)  # the fields of arcs, for trajectories
_LIMITS = np.array(MAX_RUN_OUT_SAMPLES, dtype=np.int64)

SUSTAINED_GAP = 1e-3
"""A boundary segment met within this of the one still touched continues its contact [m]."""


class _Touch(NamedTuple):
    """Contacts of one round: one per candidate still followed."""

    candidate: npt.NDArray[np.int64]  # which candidates
    obstacle: npt.NDArray[np.int64]  # index into scenario.bodies
    time: FloatArray
    path_length: FloatArray
    point: FloatArray  # (n, 2)
    normal: FloatArray  # (n, 2): from the vehicle towards the body
    velocity: FloatArray  # (n, 2): the body's velocity at the point
    pose: FloatArray  # (n, 3): the body's reference pose
    ego: FloatArray  # (n, 3): the vehicle's centre pose
    speed: FloatArray  # the vehicle's speed
    travel: FloatArray  # the direction of its velocity [rad]


class _Followed(NamedTuple):
    """What the rounds after the first found."""

    rounds: list[_Touch]  # each round's contacts, in time order
    sustained: list[npt.NDArray[np.bool_]]  # per round: continues the contact before
    glancing: list[npt.NDArray[np.bool_]]  # per round: touches without closing (no collision)
    # Per round: its candidates, their knots and offsets, and when each ran into the next.
    runs: list[tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64], FloatArray]]


def _grip_law(scenario: PlanScenario) -> FloatArray:
    """The braking law, its deceleration capped by the grip."""
    law = scenario.parameters.longitudinal
    mass = scenario.mass
    limit = min(law.max_deceleration, scenario.friction * formulas.STANDARD_GRAVITY)
    rate, saturated, linear, _ = formulas.braking_regime(
        mass, law.force, law.drag_coefficient, law.gain, limit
    )
    return np.array([mass, law.force, law.drag_coefficient, limit, rate, saturated, linear])


def _normals(scenario: PlanScenario, touch: _Touch, velocity: FloatArray) -> FloatArray:
    """The impulse's unit direction at each contact.

    The contacted face's normal; under the paper's frontal crash the
    relative velocity, whose whole size the crash takes.
    """
    if scenario.impact != "frontal":
        return touch.normal
    relative = velocity - touch.velocity
    size = np.hypot(relative[:, 0], relative[:, 1])[:, None]
    return np.where(size > 0.0, relative / np.where(size > 0.0, size, 1.0), touch.normal)


class _Fixed(NamedTuple):
    """What every round of a scenario's plans reads, computed once."""

    law: FloatArray  # the braking law, its deceleration capped by the grip
    body: FloatArray  # the vehicle's corners about its centre
    reach: float
    laden: FloatArray  # mass, restitution, contact friction
    masses: FloatArray  # every body's mass in an impulse (inf: rigid)
    boundary: npt.NDArray[np.bool_]  # which bodies are the road boundary
    groups: npt.NDArray[np.int64]  # each body's road user: bodies of one are hit together


def _fixed(scenario: PlanScenario) -> _Fixed:
    """What every round reads, once per scenario."""
    cached = scenario._cache.get("rounds")
    if cached is None:
        body = _centred_body(scenario.vehicle)
        table = _body_table(scenario)
        cached = scenario._cache["rounds"] = _Fixed(
            _grip_law(scenario),
            body,
            float(np.hypot(body[:, 0], body[:, 1]).max()),
            np.array(
                [scenario.mass, float(scenario.restitution), float(scenario.contact_friction)]
            ),
            np.where(table.rigid, math.inf, table.mass),
            np.array([o.kind == "road_boundary" for o in scenario.bodies] or [False]),
            _groups(scenario.bodies),
        )
    return cast(_Fixed, cached)


def _groups(bodies: Sequence[Obstacle]) -> npt.NDArray[np.int64]:
    """Each body's road user, as the index of its first body.

    The occupancies of one road user over time (a set-based prediction's,
    :func:`~escs.planning.world.standing_pieces`) are one road user: once a
    path has hit one of them, it has hit that road user, as it has hit a
    body that moves (the same body is not hit twice).  Every other body is
    a road user of its own.
    """
    first: dict[str | int, int] = {}
    return np.array(
        [k if o._group is None else first.setdefault(o._group, k) for k, o in enumerate(bodies)],
        dtype=np.int64,
    )


def _follow(scenario: PlanScenario, first: _Touch) -> _Followed:
    """Every contact after the first ones, round by round.

    ``first`` holds the first contact of every candidate that has one.
    """
    count = len(scenario.steering_angles) + len(scenario.candidates)
    fixed = _fixed(scenario)
    hit = np.zeros((count, len(scenario.bodies)), dtype=np.bool_)
    rounds: list[_Touch] = []
    sustained: list[npt.NDArray[np.bool_]] = []
    glancing: list[npt.NDArray[np.bool_]] = []
    runs = []
    last = np.full(count, -1)  # the body each candidate touched last
    budget = np.array([MAX_STEPS], dtype=np.int64)  # for every round together
    touch = first
    before = _velocity(touch)
    for _ in range(MAX_CONTACTS - 1):
        if not touch.candidate.size:
            break
        # Every body of the road user each contact is with.
        hit[touch.candidate] |= fixed.groups[None, :] == fixed.groups[touch.obstacle][:, None]
        last[touch.candidate] = touch.obstacle
        n = touch.candidate.size
        knots, offsets, box, after = _slides(scenario, fixed, touch, before)
        spread = np.zeros((n, 3))
        spread[:, :2] = np.abs(after) * (1.0 + 1e-12)
        ends = knots[offsets[1:] - 1, 0]  # each slide's rest
        ego = Ego(
            False, np.zeros(n), knots, offsets, fixed.body, fixed.reach,
            np.hypot(after[:, 0], after[:, 1]) * (1.0 + 1e-12), spread,
            ends, box, _UNUSED, _UNUSED, scenario.vehicle.wheelbase,
            np.ones(n, dtype=np.bool_),  # a slide to rest along one line
        )  # fmt: skip
        done = hit[touch.candidate]
        until = float(ends.max())  # the last rest: the horizon, as _grid reads it
        record = _record(scenario, until)
        found = _search(scenario, ego, record, done, budget, _window(until))  # never ``done``
        when = found.time
        runs.append((touch.candidate, knots, offsets, when))
        on = np.isfinite(when)
        if not on.any():
            break
        index = np.flatnonzero(on)
        moved = np.hypot(
            found.pose[index, 0] - touch.ego[index, 0],
            found.pose[index, 1] - touch.ego[index, 1],
        )
        touch = _Touch(
            touch.candidate[index],
            found.body[index],
            when[index],
            touch.path_length[index] + moved,
            found.point[index],
            found.normal[index],
            found.velocity[index],
            found.other[index],
            found.pose[index],
            np.maximum(found.speed[index], 0.0),
            np.arctan2(after[index, 1], after[index, 0]),
        )
        sustained.append(_still_touching(scenario, touch, last, fixed.boundary))
        # A touch that does not close (a corner sliding onto the flush face of the next
        # body) is no collision: no impulse follows from it, and it costs nothing.
        before = _velocity(touch)
        relative = before - touch.velocity
        closing = relative[:, 0] * touch.normal[:, 0] + relative[:, 1] * touch.normal[:, 1]
        glancing.append(closing <= formulas.STANDSTILL_SPEED)
        rounds.append(touch)
    else:  # MAX_CONTACTS reached: the motion after the last contact, not searched
        _last_motion(scenario, fixed, touch, before, runs)
    return _Followed(rounds, sustained, glancing, runs)


def _velocity(touch: _Touch) -> FloatArray:
    """The vehicle's velocity at each contact (n, 2) [m/s]."""
    velocity = np.empty((touch.travel.size, 2))
    velocity[:, 0] = np.cos(touch.travel)  # into contiguous arrays first: NumPy's SIMD loops
    velocity[:, 1] = np.sin(touch.travel)
    velocity *= touch.speed[:, None]
    return velocity


def _slides(
    scenario: PlanScenario, fixed: _Fixed, touch: _Touch, before: FloatArray
) -> tuple[FloatArray, npt.NDArray[np.int64], FloatArray, FloatArray]:
    """Each contact's impulse and the slide after it.

    ``before`` is the vehicle's velocity at each contact (:func:`_velocity`).
    Refuses a round whose slides need more than the documented samples.
    """
    start = np.empty((touch.time.size, 4))  # each contact's time and centre pose
    start[:, 0], start[:, 1:] = touch.time, touch.ego
    knots, offsets, box, after = after_impacts(
        start, before, touch.velocity,
        np.ascontiguousarray(_normals(scenario, touch, before)), fixed.masses[touch.obstacle],
        fixed.laden, fixed.law, RUN_OUT_STEP, scenario.end, fixed.body, _LIMITS,
    )  # fmt: skip
    if not knots.shape[0]:
        raise InputError(
            f"Invalid scenario {shown(scenario.name)}: the motions after its contacts need "
            f"more than {MAX_RUN_OUT_SAMPLES[1]:,} samples (the documented limit): plan "
            "fewer candidates, or a shorter horizon."
        )
    return knots, offsets, box, after


def _last_motion(
    scenario: PlanScenario,
    fixed: _Fixed,
    touch: _Touch,
    before: FloatArray,
    runs: list[tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64], FloatArray]],
) -> None:
    """The slide after the last contact followed, to rest."""
    knots, offsets, _, _ = _slides(scenario, fixed, touch, before)
    runs.append((touch.candidate, knots, offsets, np.full(touch.candidate.size, np.inf)))


def _record(scenario: PlanScenario, until: float) -> Bodies:
    """Every body for the searches after contacts.

    Kept by the scenario (:func:`~escs.planning.contacts._search_bodies`):
    by horizon where a body moves at a constant velocity, else one for all.

    A road user at a constant speed keeps it while the vehicle slides on
    (past the scenario's end too); a recorded one is there within its
    recording, its speed bounded over the whole of it; what stands, stands.
    """
    return _search_bodies(scenario, None, max(until, scenario.end), whole=True)


def _still_touching(
    scenario: PlanScenario,
    touch: _Touch,
    last: npt.NDArray[np.int64],
    boundary: npt.NDArray[np.bool_],
) -> npt.NDArray[np.bool_]:
    """Which contacts continue a contact with the road boundary.

    A boundary segment met while the vehicle still touches (within
    :data:`SUSTAINED_GAP`) the segment it met before is the same scrape.
    """
    from escs.planning.geometry import vehicle_corners

    before = last[touch.candidate]
    both = np.flatnonzero(boundary[touch.obstacle] & boundary[before])
    out = np.zeros(touch.candidate.size, dtype=np.bool_)
    if not both.size:
        return out
    vehicle = scenario.vehicle
    x, y, h = touch.ego[both, 0], touch.ego[both, 1], touch.ego[both, 2]
    corners = vehicle_corners(
        x - vehicle.middle * np.cos(h), y - vehicle.middle * np.sin(h), h, vehicle
    )
    outlines, sizes = _outlines(
        [scenario.bodies[k] for k in before[both].tolist()],
        at_start=True,
        clearance=scenario.clearance,
    )
    gaps = np.empty(both.size)
    pair_gaps(np.ascontiguousarray(corners), outlines, sizes, gaps)
    out[both] = gaps <= SUSTAINED_GAP
    return out
