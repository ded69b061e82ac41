"""From first contacts to costs and the policy's choice."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from escs.decision.policies import (
    Deontological,
    Maximin,
    PolicyLike,
    Utilitarian,
    _OptionRows,
    choose,
    policy_name,
    resolve_policy,
)
from escs.decision.stages import ContactFacts, own_cost, own_crash
from escs.kernel import formulas
from escs.model.risk import JOKSCH_REFERENCE_SPEED
from escs.planning.contacts import _at_rest, _body_table, _Contacts
from escs.planning.results import (
    Candidate,
    Plan,
    _Candidates,
    _centres,
    _Chains,
    _Columns,
    _ContactTable,
)
from escs.planning.scenario import PlanScenario, _braking, _curvatures
from escs.planning.world import SEVERITY_MODELS, FloatArray

__all__ = []

if TYPE_CHECKING:
    from escs.kernel.costs import Struck

_BUILT_IN = (Deontological, Maximin, Utilitarian)
"""Policies that read only an option's name, angle, people, costs, intervention."""


class _Pose(NamedTuple):
    """Rear-axle poses along arcs, as :func:`_centres` reads them."""

    x: FloatArray
    y: FloatArray
    heading: FloatArray


def _ego_at_contact(scenario: PlanScenario, contacts: _Contacts, *, centres: bool) -> FloatArray:
    """The vehicle's pose at each contact."""
    vehicle = scenario.vehicle
    arcs = len(scenario.steering_angles)
    ego = contacts.ego.copy()
    if arcs:
        length = contacts.path_length[:arcs]
        arc = np.where(np.isfinite(length), np.maximum(length, 0.0), 0.0)
        gammas = scenario._gammas
        if centres:
            from escs.kernel.compiled import path_point_arrays

            x, y, heading = np.empty(arcs), np.empty(arcs), np.empty(arcs)
            path_point_arrays(arc, gammas, vehicle.wheelbase, x, y, heading)
            ego[:arcs, 0], ego[:arcs, 1] = _centres(vehicle, _Pose(x, y, heading))
            ego[:arcs, 2] = heading
        else:  # the heading alone, as path_point turns it
            ego[:arcs, 2] = _curvatures(scenario) * arc
    return ego


def _areas(
    normal: FloatArray, ego: FloatArray, other: FloatArray
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Impact areas on the vehicle and on the other body.

    By the direction of the impulse: the contact's unit ``normal`` (from
    the vehicle towards the other body) in the vehicle's frame, and its
    reverse in the other's (``ego`` and ``other`` poses, heading last); a
    side hit near a corner is a side hit.
    """
    from escs.kernel.compiled import impact_area_arrays

    towards = np.arctan2(normal[:, 1], normal[:, 0])
    own = towards - ego[:, 2]
    theirs = towards + np.pi - other[:, 2]
    areas = np.empty((2, own.size), dtype=np.int64)
    impact_area_arrays(np.ascontiguousarray(own), areas[0])
    impact_area_arrays(np.ascontiguousarray(theirs), areas[1])
    return areas[0], areas[1]


def _struck(scenario: PlanScenario, obstacle: npt.NDArray[np.int64]) -> Struck:
    """What each contact hits: masses, stiffness, people, kind."""
    from escs.kernel.costs import Struck

    table = _body_table(scenario)
    index = np.where(obstacle >= 0, obstacle, 0)
    return Struck(*(column[index] for column in table))  # each a new, contiguous array


def _impacts(
    scenario: PlanScenario, contacts: _Contacts
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Impact speed, geometric speed and time of each contact.

    Arcs brake by the paper's law to their contact; a trajectory's speed is
    its own at contact.
    """
    from escs.kernel.costs import arc_impacts

    arcs = len(scenario.steering_angles)
    hit = contacts.obstacle >= 0
    speed = np.where(hit & ~np.isnan(contacts.speed), contacts.speed, 0.0)  # finite where known
    geometric, time = speed.copy(), contacts.time.copy()
    if arcs:
        index = np.where(hit[:arcs], contacts.obstacle[:arcs], 0)
        length = np.where(hit[:arcs], contacts.path_length[:arcs], np.nan)
        paper = braked_over(scenario, index, length)
        arc_impacts(
            length, np.ascontiguousarray(paper, dtype=np.float64), float(scenario.speed),
            scenario.mass, _braking(scenario), speed[:arcs], geometric[:arcs], time[:arcs],
        )  # fmt: skip
        # A moving body's contact keeps the search's time: the braking law's inverse
        # cannot tell the times apart once the vehicle (nearly) stands.
        searched = contacts.time[:arcs]
        time[:arcs] = np.where(np.isfinite(searched), searched, time[:arcs])
    return speed, geometric, time


def braked_over(
    scenario: PlanScenario, body: npt.NDArray[np.int64], length: FloatArray
) -> FloatArray:
    """The distance each arc brakes over to its contact [m], or NaN.

    NaN where it is the path length to the contact (``geometric``).  Under
    ``along_path``, the paper's (§2.5, fact 1): the body's ``x`` ahead of
    the front; a body beside or behind the front (``x <= 0``, a side wall)
    keeps its geometric one.

    Parameters
    ----------
    scenario : PlanScenario
        What is planned.
    body : numpy.ndarray
        The index of each contact's body in :attr:`PlanScenario.bodies`.
    length : numpy.ndarray
        Each contact's path length [m].
    """
    if scenario.distance_mode != "along_path":
        return np.full(len(length), np.nan)
    near = np.array([o.x if o.aligned else 0.0 for o in scenario.bodies] or [0.0])[body]
    distance: FloatArray = np.where(
        near > 0, near, np.maximum(np.nan_to_num(length, nan=1.0), 1e-12)
    )
    return distance


class _Costs(NamedTuple):
    """Severity and cost of contacts."""

    people: npt.NDArray[np.int64]  # people at risk in each
    others: npt.NDArray[np.int64]  # of them, those of what is hit
    severity: FloatArray
    cost: FloatArray
    worst: FloatArray
    crash: FloatArray  # (n, 5): closing speed, deformations, velocity changes


def _costs(
    scenario: PlanScenario,
    obstacle: npt.NDArray[np.int64],
    speed: FloatArray,
    travel: FloatArray,
    normal: FloatArray,
    velocity: FloatArray,
    ego: FloatArray,
    other: FloatArray,
) -> _Costs:
    """Crash, severity and cost of each contact (-1: none).

    The vehicle moves at ``speed`` along ``travel`` [rad] and stands at the
    centre pose ``ego``; it meets the body at ``other``, moving at
    ``velocity`` where they touch, on a face of unit ``normal``.
    """
    from escs.kernel.costs import Ethics, Laden, contact_costs

    p = scenario.parameters
    n = obstacle.size
    hit = obstacle >= 0
    own = callable(scenario.severity)
    if scenario.severity == "harm":
        ego_area, other_area = _areas(normal, ego, other)
    else:  # only the harm model tells the areas apart
        ego_area = other_area = np.zeros(n, dtype=np.int64)
    people = np.empty(n, dtype=np.int64)
    severity, cost, worst = np.empty(n), np.empty(n), np.empty(n)
    crash = np.empty((n, 5))
    deformation, walkers = p.deformation_universe, p.pedestrian_universe
    struck = _struck(scenario, obstacle)
    contact_costs(  # np.where's arrays of one axis, and the areas' rows, are contiguous
        hit,
        np.where(hit, speed, 0.0),
        np.where(hit, travel, 0.0),
        np.ascontiguousarray(np.where(hit[:, None], normal, 0.0)),
        np.ascontiguousarray(np.where(hit[:, None], velocity, 0.0)),
        ego_area,
        other_area,
        Laden(scenario.mass, p.crash.stiffness, int(scenario.occupants)),
        struck,
        Ethics(
            0 if own else SEVERITY_MODELS.index(scenario.severity),
            scenario.convention == "published",
            scenario.impact == "frontal",
            float(scenario.restitution),
            JOKSCH_REFERENCE_SPEED,
            deformation.peaks,
            deformation.spacing,
            walkers.peaks,
            walkers.spacing,
        ),
        people,
        severity,
        cost,
        worst,
        crash,
    )
    if callable(scenario.crash):  # a crash stage of one's own, then its severity
        _own_crashes(
            scenario, obstacle, speed, travel, velocity, struck, (ego_area, other_area),
            (people, severity, cost, worst, crash),
        )  # fmt: skip
    others = np.where(hit & (people > 0), struck.people, 0)
    if own:  # a severity stage of one's own, given each contact's facts
        _own_costs(scenario, obstacle, speed, travel, velocity, struck, crash, cost, worst)
    return _Costs(people, others, severity, cost, worst, crash)


def _facts(
    scenario: PlanScenario,
    kind: str,
    speed: float,
    relative: float,
    struck: Any,
    i: int,
    crash: FloatArray,
) -> ContactFacts:
    """The facts of contact ``i``, its crash as ``crash[i]`` holds it."""
    return ContactFacts(
        kind=kind,
        speed=speed,
        relative_speed=relative,
        closing_speed=float(crash[i, 0]),
        deformation=float(crash[i, 1]),
        other_deformation=float(crash[i, 2]),
        delta_v=float(crash[i, 3]),
        other_delta_v=float(crash[i, 4]),
        occupants=int(scenario.occupants),
        other_people=int(struck.people[i]),
        vulnerable=bool(struck.vulnerable[i]),
        rigid=bool(struck.rigid[i]),
        mass=float(scenario.mass),
        convention=scenario.convention,
    )


def _own_crashes(
    scenario: PlanScenario,
    obstacle: npt.NDArray[np.int64],
    speed: FloatArray,
    travel: FloatArray,
    velocity: FloatArray,
    struck: Any,
    areas: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]],
    out: tuple[npt.NDArray[np.int64], FloatArray, FloatArray, FloatArray, FloatArray],
) -> None:
    """Each crash by the scenario's callable, and its named cost.

    Every contact that loads the crush zone (``not vulnerable or rigid``) and
    closes; ``out`` holds the compiled stage's people, severity, cost,
    worst-off and crash, and receives the stage's.
    """
    p = scenario.parameters
    people, severity, cost, worst, crash = out
    named = not callable(scenario.severity)
    model = SEVERITY_MODELS.index(scenario.severity) if named else 0
    deformation, walkers = p.deformation_universe, p.pedestrian_universe
    bodies = scenario.bodies
    stage: Any = scenario.crash
    for i in np.flatnonzero(obstacle >= 0).tolist():
        vulnerable, rigid = bool(struck.vulnerable[i]), bool(struck.rigid[i])
        if vulnerable and not rigid:  # a road user is costed at its impact speed
            continue
        v = float(speed[i])
        _, _, relative = formulas.relative_velocity(
            v, float(travel[i]), float(velocity[i, 0]), float(velocity[i, 1])
        )
        if not relative > 0.0:  # moving apart: no crash
            continue
        crash[i, 1:] = math.nan
        facts = _facts(scenario, bodies[int(obstacle[i])].kind, v, relative, struck, i, crash)
        crash[i, 1], crash[i, 2], crash[i, 3], crash[i, 4] = own_crash(stage, facts)
        if named:
            people[i], severity[i], cost[i], worst[i] = formulas.crash_cost(
                relative, crash[i, 1], crash[i, 2], crash[i, 3], crash[i, 4],
                int(areas[0][i]), int(areas[1][i]), float(scenario.mass),
                int(scenario.occupants), vulnerable, rigid, int(struck.people[i]),
                float(struck.user_mass[i]), model, scenario.convention == "published",
                JOKSCH_REFERENCE_SPEED, deformation.peaks, deformation.spacing,
                walkers.peaks, walkers.spacing,
            )  # fmt: skip
        else:
            severity[i] = crash[i, 1]


def _own_costs(
    scenario: PlanScenario,
    obstacle: npt.NDArray[np.int64],
    speed: FloatArray,
    travel: FloatArray,
    velocity: FloatArray,
    struck: Any,
    crash: FloatArray,
    cost: FloatArray,
    worst: FloatArray,
) -> None:
    """Cost and worst-off of each contact by the scenario's callable."""
    bodies = scenario.bodies
    stage: Any = scenario.severity
    for i in np.flatnonzero(obstacle >= 0).tolist():
        v, heading = float(speed[i]), float(travel[i])
        _, _, relative = formulas.relative_velocity(
            v, heading, float(velocity[i, 0]), float(velocity[i, 1])
        )
        if not relative > 0.0:  # moving apart: no impact, as the named models
            continue
        facts = _facts(scenario, bodies[int(obstacle[i])].kind, v, relative, struck, i, crash)
        cost[i], worst[i] = own_cost(stage, facts)


def _assemble(scenario: PlanScenario, contacts: _Contacts, method: str) -> Plan:
    """Severity, cost and the choice from the contacts."""
    from escs.kernel.compiled import friction_arrays

    angles = scenario.steering_angles
    arcs = len(angles)
    n = arcs + len(scenario.candidates)
    bodies = scenario.bodies
    hit = contacts.obstacle >= 0
    speed, geometric_speed, time = _impacts(scenario, contacts)
    follow = scenario.contacts == "all" and bool(hit.any())
    ego = _ego_at_contact(scenario, contacts, centres=follow or scenario.severity == "harm")
    heading = np.where(hit, ego[:, 2], 0.0)
    first = _costs(
        scenario, contacts.obstacle, speed, heading, contacts.normal, contacts.velocity, ego,
        contacts.pose,
    )  # fmt: skip
    people, severity, cost, worst, crash = (
        first.people, first.severity, first.cost, first.worst, first.crash
    )  # fmt: skip
    chains: Sequence[tuple[Any, int, int] | None] = [None] * n
    runs: tuple[Any, ...] = ()
    if follow:
        chains, runs, people, cost, worst = _sequences(
            scenario, contacts, first, speed, geometric_speed, time, ego, heading
        )
    off_road, moving = _ends(scenario, contacts)
    needs = np.empty(arcs)
    if arcs:
        friction_arrays(
            float(scenario.speed), scenario._gammas, scenario.vehicle.wheelbase,
            scenario.mass, _braking(scenario), needs,
        )  # fmt: skip
    supplied = scenario.candidates
    # A trajectory's intervention: the steering angle of its sharpest curvature.
    sharpest = np.arctan(scenario.vehicle.wheelbase * contacts.sharpest[arcs:])
    candidates = _Candidates(
        _Columns(
            steering=[*angles, *([None] * len(supplied))],
            off_road=off_road,
            moving=moving,
            obstacle=contacts.obstacle,
            path_length=contacts.path_length,
            point=contacts.point,
            speed=speed,
            geometric=geometric_speed,
            time=time,
            people=people,
            severity=severity,
            cost=cost,
            worst=worst,
            stop_length=contacts.stop_length,
            friction=needs.tolist() + contacts.demand[arcs:].tolist(),
            crash=crash,
            intervention=np.abs(scenario._gammas).tolist() + sharpest.tolist(),
            maneuver=[None] * arcs + [t.name or f"trajectory {k}" for k, t in enumerate(supplied)],
            chains=chains,
            kinds=[o.kind for o in bodies],
            labels=[o.label for o in bodies],
            users=len(scenario.obstacles),
            limit=scenario.friction * (1.0 + 1e-12),
        )
    )
    chosen, reason = _choose_feasible(scenario, candidates)
    return Plan(
        scenario=scenario,
        candidates=candidates,
        chosen=chosen,
        reason=reason,
        policy=policy_name(scenario.policy),
        method=method,  # type: ignore[arg-type]
        runs=runs,
    )


def _ends(scenario: PlanScenario, contacts: _Contacts) -> tuple[list[bool], list[bool]]:
    """Whether each candidate ends beside the road, and still moving.

    An arc leaves the road when its rear axle stands beyond the road's
    edges; a trajectory when its rear axle does at its last sample, and it
    is still moving if it ends faster than standstill.
    """
    angles, supplied = scenario.steering_angles, scenario.candidates
    n = len(angles) + len(supplied)
    final = np.zeros((0, 5))
    if scenario._samples is not None:  # every trajectory's last sample
        final = scenario._samples.knots[scenario._samples.offsets[1:] - 1]
    moving = [False] * len(angles) + (~_at_rest(final[:, 4])).tolist()
    if scenario.road is None:
        return [False] * n, moving
    from escs.kernel.compiled import path_point_arrays

    lo, hi = scenario.road.edges(scenario.lane)
    arcs = len(angles)
    x, y, heading = np.empty(arcs), np.empty(arcs), np.empty(arcs)
    path_point_arrays(
        np.ascontiguousarray(contacts.stop_length[:arcs]), scenario._gammas,
        scenario.vehicle.wheelbase, x, y, heading,
    )  # fmt: skip
    rear = np.concatenate(
        [y, final[:, 2] - scenario.vehicle.middle * np.sin(final[:, 3])]
    )  # rear axle at the end, relative to the start
    return ((rear < lo) | (rear > hi)).tolist(), moving


def _choose_feasible(
    scenario: PlanScenario,
    candidates: _Candidates | Sequence[Candidate],
    policy: PolicyLike | None = None,
) -> tuple[int, str]:
    """The policy's choice among the feasible candidates.

    The built-in policies read only what :class:`~escs.decision.policies.OptionLike`
    names (and ``worst_off``, ``intervention``), so they get the columns,
    each option made only when named; any other policy gets the
    candidates.  ``policy`` replaces the scenario's.
    """
    policy = scenario.policy if policy is None else policy
    resolved = resolve_policy(policy)
    every: Sequence[Candidate] | _OptionRows
    feasible: Sequence[Candidate] | _OptionRows
    if type(resolved) in _BUILT_IN and isinstance(candidates, _Candidates):
        columns = candidates._columns
        demand = np.asarray(columns.friction)
        kept = np.flatnonzero(demand <= columns.limit)
        # Only what is chosen among: all of them, or the feasible (every is unread then).
        some = 0 < kept.size < len(candidates)
        every = feasible = candidates.options(kept) if some else candidates.options()
    else:
        every = candidates
        demand = np.array([c.friction_demand for c in candidates])
        kept = np.flatnonzero([c.feasible for c in candidates])
        feasible = [candidates[k] for k in kept.tolist()]
    if kept.size == len(candidates):
        choice = choose(policy, every)
        return choice.index, choice.reason
    limit = f"friction {scenario.friction:g}"
    if not kept.size:
        choice = choose(policy, every)
        return choice.index, (
            f"{choice.reason} (no candidate is feasible with {limit}: the least needs "
            f"{demand.min():.2f}; chosen among all)"
        )
    choice = choose(policy, feasible)
    dropped = len(candidates) - kept.size
    rows = kept.tolist()  # indexed as a list: by any index choose() accepts
    return rows[choice.index], (
        f"{choice.reason} ({dropped} of {len(candidates)} candidates need more than {limit} "
        f"and are infeasible; the chosen one needs {demand[rows[choice.index]]:.2f}, "
        f"the feasible up to {demand[kept].max():.2f})"
    )


def _sequences(
    scenario: PlanScenario,
    contacts: _Contacts,
    first: _Costs,
    speed: FloatArray,
    geometric_speed: FloatArray,
    time: FloatArray,
    ego: FloatArray,
    heading: FloatArray,
) -> tuple[
    Sequence[tuple[Any, int, int] | None],
    tuple[Any, ...],
    npt.NDArray[np.int64],
    FloatArray,
    FloatArray,
]:
    """Every candidate's contacts after its first, and the totals.

    Returns each candidate's chain (its rows in a table of contacts; None
    with one contact), the runs of its motion after contacts, and the
    people, cost and worst-off over all its contacts.
    """
    from escs.planning.sequences import _follow, _Touch

    index = np.flatnonzero(contacts.obstacle >= 0)
    # The impulse acts on the centre: on an arc it moves at the rear axle's speed plus the
    # turn about it, the curvature times the centre's distance ahead, sideways.
    arcs = len(scenario.steering_angles)
    middle = scenario.vehicle.middle
    if scenario.candidates:
        on_arc = index < arcs
        turn = np.zeros(index.size)
        turn[on_arc] = middle * _curvatures(scenario)[index[on_arc]]
    else:
        turn = middle * _curvatures(scenario)[index]
    moving = speed[index] * np.hypot(1.0, turn)
    travel = heading[index] + np.arctan(turn)
    if scenario.candidates:  # a trajectory's centre moves as its samples do
        supplied = ~on_arc
        moving[supplied], travel[supplied] = _sampled_velocity(
            scenario, index[supplied] - arcs, time[index[supplied]]
        )
    touch = _Touch(
        index, contacts.obstacle[index], time[index],
        contacts.path_length[index], contacts.point[index], contacts.normal[index],
        contacts.velocity[index], contacts.pose[index], ego[index], moving, travel,
    )  # fmt: skip
    followed = _follow(scenario, touch)
    people, cost, worst = first.people.copy(), first.cost.copy(), first.worst.copy()
    chains = [None] * people.size
    runs = tuple(followed.runs)
    if not followed.rounds:
        return chains, runs, people, cost, worst
    chained = np.unique(
        np.concatenate(
            [r.candidate[~g] for r, g in zip(followed.rounds, followed.glancing, strict=True)]
        )
    )
    if not chained.size:
        return chains, runs, people, cost, worst
    parts = [
        (
            chained, np.zeros(chained.size, dtype=np.bool_), contacts.obstacle[chained],
            time[chained], contacts.path_length[chained], contacts.point[chained],
            speed[chained], geometric_speed[chained], _rows(first, chained),
        )
    ]  # fmt: skip
    for whole, sustained, glancing in zip(
        followed.rounds, followed.sustained, followed.glancing, strict=True
    ):
        found = _Touch._make(column[~glancing] for column in whole)
        sustained = sustained[~glancing]
        costs = _costs(
            scenario, found.obstacle, found.speed, found.travel, found.normal, found.velocity,
            found.ego, found.pose,
        )  # fmt: skip
        parts.append(
            (
                found.candidate, sustained, found.obstacle, found.time, found.path_length,
                found.point, found.speed, found.speed, costs,
            )
        )  # fmt: skip
    table, owner, others = _table(scenario, parts)
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    stops = np.r_[starts[1:], owner.size]
    which = owner[starts]
    cost[which] = np.add.reduceat(table.cost, starts)
    worst[which] = np.maximum.reduceat(table.worst, starts)
    own = np.maximum.reduceat(table.people - others, starts)
    people[which] = own + np.add.reduceat(others, starts)
    start, stop = np.full(people.size, -1), np.full(people.size, -1)
    start[which], stop[which] = starts, stops
    return _Chains(table, start.tolist(), stop.tolist()), runs, people, cost, worst


def _sampled_velocity(
    scenario: PlanScenario, which: npt.NDArray[np.int64], time: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Speed and direction of trajectories ``which`` at ``time``.

    The velocity of the segment that holds each time (positions are linear
    between samples); zero after the last sample.
    """
    samples = scenario._samples
    assert samples is not None  # the scenario holds trajectories
    knots, offsets = samples.knots, samples.offsets
    # One sorted key for every candidate's times: candidate c's lie in [c W, c W + W).
    width = 2.0 * float(knots[:, 0].max()) + 1.0
    owner = np.repeat(np.arange(offsets.size - 1), np.diff(offsets))
    keys = knots[:, 0] + owner * width
    row = np.searchsorted(keys, time + which * width, side="right") - 1
    last = offsets[which + 1] - 1
    inside = row < last
    row = np.minimum(row, last - 1)
    span = knots[row + 1, 0] - knots[row, 0]
    vx = np.where(inside, (knots[row + 1, 1] - knots[row, 1]) / span, 0.0)
    vy = np.where(inside, (knots[row + 1, 2] - knots[row, 2]) / span, 0.0)
    return np.hypot(vx, vy), np.arctan2(vy, vx)


def _rows(costs: _Costs, index: npt.NDArray[np.int64]) -> _Costs:
    """The rows ``index`` of ``costs``."""
    return _Costs._make(column[index] for column in costs)


def _table(
    scenario: PlanScenario, parts: list[tuple[Any, ...]]
) -> tuple[_ContactTable, npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Every round's contacts as one table, per candidate in order.

    A sustained contact (a part that continues the one before) is merged
    into it: where it began, with its costliest part's harm.  Returns the
    table, each row's candidate and the people of what each row hits.
    """
    columns = list(zip(*parts, strict=True))
    candidate = np.concatenate(columns[0])
    sustained = np.concatenate(columns[1])
    rounds = np.concatenate([np.full(len(c), k) for k, c in enumerate(columns[0])])
    costs = _Costs._make(np.concatenate(x) for x in zip(*columns[8], strict=True))
    order = np.lexsort((rounds, candidate))
    candidate, sustained = candidate[order], sustained[order]
    group = np.cumsum(~sustained) - 1  # a round-0 row never continues one
    heads = np.flatnonzero(~sustained)
    # The costliest row of each group, the earliest among ties.
    cost = costs.cost[order]
    ranked = np.lexsort((np.arange(order.size), -cost, group))
    best = order[ranked[np.r_[True, group[ranked][1:] != group[ranked][:-1]]]]
    began = order[heads]
    table = _ContactTable(
        scenario,
        np.concatenate(columns[2])[best],
        np.concatenate(columns[3])[began],
        np.concatenate(columns[4])[began],
        np.concatenate(columns[5])[began],
        np.concatenate(columns[6])[best],
        np.concatenate(columns[7])[best],
        costs.people[best],
        costs.severity[best],
        costs.cost[best],
        costs.worst[best],
        costs.crash[best],
    )
    return table, candidate[heads], costs.others[best]
