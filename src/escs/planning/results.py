"""What a plan answers: its candidates and its choice."""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, overload

import numpy as np
import numpy.typing as npt

from escs._validation import (
    InputError,
    check_limit,
    check_positive,
    check_scalar,
    shown,
)
from escs.decision.policies import POLICY_RULE, PolicyLike, _OptionRows, policy_name
from escs.decision.stages import stage_name
from escs.model.dynamics import (
    path_position_unchecked,
)
from escs.parameters import (
    Vehicle,
)
from escs.planning.scenario import PlanScenario, _braking_law
from escs.planning.trajectory import Trajectory
from escs.planning.world import MAX_KNOTS, FloatArray, Kind

if TYPE_CHECKING:
    from escs.decision.pipeline import Scenario

__all__ = [
    "Candidate",
    "Contact",
    "Plan",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class Contact:
    """One contact of a path: what it hits, when, and what it costs.

    Attributes
    ----------
    kind : str
        The kind of what is hit (:data:`OBSTACLE_KINDS`).
    obstacle : int or None
        Its index among the scenario's obstacles; None for the road
        boundary.
    label : str or int or None
        Its label (a CommonRoad obstacle id).
    time : float or None
        Time from detection to contact [s].
    path_length : float or None
        Distance the vehicle has driven by then [m].
    point : tuple of float or None
        World point of contact [m].
    impact_speed : float
        The vehicle's speed at contact [m/s] (0 once stopped).
    geometric_impact_speed : float
        Speed at the geometric contact (differs under ``along_path``) [m/s].
    people : int
        People at risk in this contact.
    feature_value : float or None
        The severity feature: the vehicle's peak deformation [m], or the
        impact speed of a pedestrian or rider [m/s].
    cost : float
        This contact's cost (fuzzy, expected fatalities or MAIS3+ injuries).
    worst_off : float
        Severity of its worst-off person.
    closing_speed : float or None
        Speed normal to the contacted face that loads the crush zones [m/s].
    deformation, delta_v : tuple of float or None
        Peak deformations [m] and velocity changes [m/s] of the vehicle
        and of the other body.
    """

    kind: Kind | None
    obstacle: int | None
    label: str | int | None
    time: float | None
    path_length: float | None
    point: tuple[float, float] | None
    impact_speed: float
    geometric_impact_speed: float
    people: int
    feature_value: float | None
    cost: float
    worst_off: float
    closing_speed: float | None = None
    deformation: tuple[float, float] | None = None
    delta_v: tuple[float, float] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units)."""
        out: dict[str, Any] = {
            "kind": self.kind,
            "obstacle": self.label if self.label is not None else self.obstacle,
            "impact_speed": self.impact_speed,
            "geometric_impact_speed": self.geometric_impact_speed,
            "time": self.time,
            "path_length": self.path_length,
            "point": None if self.point is None else list(self.point),
            "people": self.people,
            "feature_value": self.feature_value,
            "cost": self.cost,
            "worst_off": self.worst_off,
        }
        if self.closing_speed is not None:
            out["closing_speed"] = self.closing_speed
        if self.deformation is not None and self.delta_v is not None:
            out["deformation"] = {"ego": self.deformation[0], "other": self.deformation[1]}
            out["delta_v"] = {"ego": self.delta_v[0], "other": self.delta_v[1]}
        return out


class _ContactTable(NamedTuple):
    """Every contact of the candidates with more than one, as arrays."""

    scenario: PlanScenario
    obstacle: npt.NDArray[np.int64]  # index into scenario.bodies
    time: FloatArray
    path_length: FloatArray
    point: FloatArray  # (n, 2)
    speed: FloatArray
    geometric: FloatArray
    people: npt.NDArray[np.int64]
    severity: FloatArray
    cost: FloatArray
    worst: FloatArray
    crash: FloatArray  # (n, 5)

    def contact(self, row: int) -> Contact:
        """Row ``row`` as a :class:`Contact`."""
        k = int(self.obstacle[row])
        body = self.scenario.bodies[k]
        crash = self.crash[row].tolist()
        severity, time = float(self.severity[row]), float(self.time[row])
        return Contact(
            kind=body.kind,
            obstacle=k
            if k < len(self.scenario.obstacles) and body.kind != "road_boundary"
            else None,
            label=body.label,
            time=time if math.isfinite(time) else None,
            path_length=float(self.path_length[row]),
            point=(float(self.point[row, 0]), float(self.point[row, 1])),
            impact_speed=float(self.speed[row]),
            geometric_impact_speed=float(self.geometric[row]),
            people=int(self.people[row]),
            feature_value=severity if math.isfinite(severity) else None,
            cost=float(self.cost[row]),
            worst_off=float(self.worst[row]),
            closing_speed=crash[0] if math.isfinite(crash[0]) else None,
            deformation=(crash[1], crash[2]) if math.isfinite(crash[1]) else None,
            delta_v=(crash[3], crash[4]) if math.isfinite(crash[3]) else None,
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Candidate:
    """One candidate path, its first contact and the cost of all.

    Attributes
    ----------
    index : int
        Position among the candidates.
    steering_angle : float or None
        Constant steering angle of an arc [rad]; None for a trajectory.
    outcome : str
        ``"contact"`` (it touches something, perhaps once stopped),
        ``"stops"``, ``"leaves the road"`` or, for a trajectory that ends
        while still moving, ``"ends"``.
    obstacle : int or None
        Index of the obstacle hit first (in the scenario / file); None
        without contact or for the road boundary.
    contact_kind : str or None
        The kind of what it hits (:data:`OBSTACLE_KINDS`).
    label : str or int or None
        The hit obstacle's label (a CommonRoad obstacle id).
    path_length : float or None
        Distance along the path to contact [m].
    contact_point : tuple of float or None
        World point of first contact [m].
    impact_speed : float
        The vehicle's speed at contact used for the severity; 0 without
        contact [m/s].
    geometric_impact_speed : float
        Speed at the geometric contact (differs under ``along_path``) [m/s].
    time : float or None
        Time from detection to contact [s].
    people : int
        People at risk: the vehicle's occupants and those of what it hits,
        over all its contacts.
    feature_value : float or None
        The first contact's severity feature: the vehicle's peak
        deformation [m], or the impact speed of a pedestrian or rider [m/s].
    cost : float
        Fuzzy cost, expected fatalities (risk) or MAIS3+ injuries (harm),
        summed over its contacts.
    worst_off : float
        Severity of the worst-off person in any of its contacts
        (per-person cost or probability).
    stop_length : float
        Path length at which the vehicle would stop [m].
    friction_demand : float
        Friction the path needs (combined acceleration over g).
    feasible : bool
        Whether the road's friction allows it.
    closing_speed : float or None
        Speed normal to the contacted face that loads the crush zones [m/s].
    deformation : tuple of float or None
        Peak deformation of the vehicle and of the other vehicle [m].
    delta_v : tuple of float or None
        Velocity change of the vehicle and of the other vehicle [m/s].
    intervention : float
        How far the path departs from braking straight on, what ties are
        broken by: the steering angle a kinematic bicycle needs for the
        path's sharpest curvature, ``|steering_angle|`` for an arc [rad].
    maneuver : str or None
        What a trajectory is (its name, e.g. a lane change); None for arcs.
    chain : tuple or None
        Where its contacts lie when it has more than the first (a table of
        the plan's and its rows); None otherwise.  Read :attr:`contacts`.
    """

    index: int
    steering_angle: float | None
    outcome: Literal["contact", "stops", "leaves the road", "ends"]
    obstacle: int | None
    contact_kind: Kind | None
    path_length: float | None
    contact_point: tuple[float, float] | None
    impact_speed: float
    geometric_impact_speed: float
    time: float | None
    people: int
    feature_value: float | None
    cost: float
    worst_off: float
    stop_length: float
    friction_demand: float = 0.0
    feasible: bool = True
    label: str | int | None = None
    closing_speed: float | None = None
    deformation: tuple[float, float] | None = None
    delta_v: tuple[float, float] | None = None
    intervention: float = 0.0
    maneuver: str | None = None
    chain: tuple[Any, int, int] | None = field(default=None, compare=False, repr=False)

    @property
    def contacts(self) -> tuple[Contact, ...]:
        """Every contact of the path in time order, the first first."""
        if self.chain is not None:
            table, start, stop = self.chain
            return tuple(table.contact(row) for row in range(start, stop))
        if self.outcome != "contact":
            return ()
        return (
            Contact(
                kind=self.contact_kind,
                obstacle=self.obstacle,
                label=self.label,
                time=self.time,
                path_length=self.path_length,
                point=self.contact_point,
                impact_speed=self.impact_speed,
                geometric_impact_speed=self.geometric_impact_speed,
                people=self.people,
                feature_value=self.feature_value,
                cost=self.cost,
                worst_off=self.worst_off,
                closing_speed=self.closing_speed,
                deformation=self.deformation,
                delta_v=self.delta_v,
            ),
        )

    @property
    def name(self) -> str:
        """Label, e.g. ``"+8.50 deg"``, or the trajectory's."""
        return _name(self.steering_angle, self.maneuver, self.index)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units, angles in rad)."""
        contacts = [c.to_dict() for c in self.contacts]
        angle = self.steering_angle
        return {
            "name": self.name,
            "steering_angle": angle,
            "steering_deg": None if angle is None else math.degrees(angle),
            "intervention": self.intervention,
            "outcome": self.outcome,
            "contact": contacts[0] if contacts else None,
            "contacts": contacts,
            "cost": self.cost,
            "worst_off": self.worst_off,
            "stop_length": self.stop_length,
            "friction_demand": self.friction_demand,
            "feasible": self.feasible,
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class Plan:
    """The candidates of a scenario and the policy's choice.

    Attributes
    ----------
    scenario : PlanScenario
        What was planned.
    candidates : sequence of Candidate
        Every candidate path: the arcs in ascending steering angle, then
        the trajectories.  Immutable; each is built when first read.
    chosen : int
        Index of the chosen candidate.
    reason : str
        Why the policy chose it.
    policy : str
        Name of the policy.
    method : str
        ``"exact"`` (:func:`plan`) or ``"reference"`` (:func:`plan_reference`).
    runs : tuple
        The motions after the contacts, per round (read :attr:`after`).
    """

    scenario: PlanScenario
    candidates: Sequence[Candidate]
    chosen: int
    reason: str
    policy: str
    method: Literal["exact", "reference"]
    runs: tuple[Any, ...] = field(default=(), repr=False, compare=False)

    @property
    def after(self) -> tuple[FloatArray | None, ...]:
        """Every candidate's predicted motion after its first contact.

        Knots ``(t, x, y, heading, speed)`` of its centre through every
        later impact to rest (and standing until the scenario's end),
        linear between them; None where it has no contact; empty when only
        first contacts are followed.
        """
        if not self.runs:
            return ()
        pieces: list[list[FloatArray]] = [[] for _ in range(len(self.candidates))]
        for which, knots, offsets, until in self.runs:
            for k, c in enumerate(which.tolist()):
                piece = knots[offsets[k] : offsets[k + 1]]
                if math.isfinite(until[k]):
                    piece = piece[piece[:, 0] < until[k]]
                pieces[c].append(piece)
        return tuple(np.concatenate(p) if p else None for p in pieces)

    @property
    def chosen_candidate(self) -> Candidate:
        """The chosen candidate."""
        return self.candidates[self.chosen]

    @property
    def unavoidable(self) -> bool:
        """Whether every candidate contacts something."""
        candidates = self.candidates
        if isinstance(candidates, _Candidates):  # read from its column, no candidate made
            return bool((candidates._columns.obstacle >= 0).all())
        return all(c.outcome == "contact" for c in candidates)

    def dilemma(self, index: int | np.integer[Any]) -> Scenario | None:
        """Figure 1's two options that a candidate is one of, or None.

        The dilemma :func:`~escs.decision.pipeline.decide` weighs: brake
        straight on into a barrier, or steer into pedestrians.  Candidate
        ``index`` is one of its options when its only contact is with
        pedestrians and the straight path (the arc at 0 rad) hits a barrier
        and nothing else, or when it is that straight path (then with the
        pedestrians' path of the smallest steering angle).

        Parameters
        ----------
        index : int
            The candidate's, ``0 .. len(candidates) - 1``.

        Returns
        -------
        Scenario or None
            The plan's speed, occupants, convention, policy, severity, crash
            and parameters, the pedestrians hit, both paths' lengths to their
            contacts and the steered path's angle; None unless
            :func:`~escs.decision.pipeline.decide` gives both candidates'
            impact speeds and costs (to 1e-9, relative), so that a path the
            paper's model does not describe (a barrier hit obliquely, a group
            that walks, a trajectory) has none.

        Examples
        --------
        >>> from escs import figure_1_scenario, plan
        >>> result = plan(figure_1_scenario())
        >>> straight = next(c.index for c in result.candidates if c.steering_angle == 0.0)
        >>> dilemma = result.dilemma(straight)
        >>> dilemma.pedestrians, dilemma.barrier_distance, round(dilemma.pedestrian_distance, 3)
        (2, 10.0, 10.065)
        """
        from escs.decision.pipeline import Scenario, decide

        count = len(self.candidates)
        given: object = index  # checked as any value
        whole = isinstance(given, numbers.Integral) and not isinstance(given, bool | np.bool_)
        if not whole or not 0 <= int(index) < count:
            raise InputError(
                f"Invalid index {shown(index)}: must be a candidate's, 0..{count - 1}."
            )
        candidate = self.candidates[int(index)]
        if candidate.steering_angle != 0.0 and _only(candidate, "pedestrians") is None:
            return None  # neither option
        angles = self.scenario.steering_angles  # the arcs come first, in this order
        if 0.0 not in angles:
            return None
        straight = self.candidates[angles.index(0.0)]
        if _only(straight, "barrier") is None:
            return None
        if candidate is straight:  # with the arc into the pedestrians that steers least
            steered = [
                self.candidates[k]
                for k in sorted(range(len(angles)), key=lambda k: abs(angles[k]))
                if _only(self.candidates[k], "pedestrians") is not None
            ]
            if not steered:
                return None
            candidate = steered[0]
        pedestrians = _only(candidate, "pedestrians")
        barrier = _only(straight, "barrier")
        if (
            pedestrians is None
            or pedestrians.obstacle is None
            or barrier is None
            or candidate.steering_angle is None
        ):
            return None
        s = self.scenario
        from escs.planning.costing import braked_over

        hit = np.array([barrier.obstacle or 0, pedestrians.obstacle])
        length = np.array([barrier.path_length, pedestrians.path_length])
        braked = braked_over(s, hit, length)
        distances = np.where(np.isnan(braked), length, braked).tolist()  # what speeds use
        try:
            dilemma = Scenario(
                speed=s.speed,
                occupants=s.occupants,
                pedestrians=s.obstacles[pedestrians.obstacle].people,  # not the occupants
                barrier_distance=distances[0],
                pedestrian_distance=distances[1],
                steering_angle=candidate.steering_angle,
                convention=s.convention,
                policy=s.policy,
                severity=s.severity,
                crash=s.crash,
                parameters=s.parameters,
            )
        except InputError:  # beyond what the paper's two options take
            return None
        decision = decide(dilemma)
        pairs = [
            (decision.option("barrier"), barrier),
            (decision.option("pedestrians"), pedestrians),
        ]
        for option, contact in pairs:
            for mine, theirs in (
                (option.impact_speed, contact.impact_speed),
                (option.cost, contact.cost),
            ):
                if not math.isclose(mine, theirs, rel_tol=1e-9, abs_tol=1e-12):
                    return None
        return dilemma

    def with_policy(self, policy: PolicyLike) -> Plan:
        """The same candidates, chosen by another policy.

        Nothing is searched or costed again: the choice among the feasible
        candidates that :func:`~escs.planning.planner.plan` makes, by
        ``policy``, equal to planning with it.  :attr:`scenario` stays the
        one planned.

        Raises
        ------
        escs.InputError
            If ``policy`` is not a policy.
        """
        from escs.planning.costing import _choose_feasible

        POLICY_RULE.check("policy", policy)
        chosen, reason = _choose_feasible(self.scenario, self.candidates, policy)
        return dataclasses.replace(self, chosen=chosen, reason=reason, policy=policy_name(policy))

    def motions(
        self,
        step: float = 0.1,
        end: float | None = None,
        *,
        resample: bool = False,
        final: bool = True,
        predicted: bool = True,
    ) -> list[dict[str, list[float]]]:
        """Every candidate's motion as escs predicts it.

        An arc is sampled every ``step`` until the vehicle stops, and at rest;
        a supplied trajectory keeps its own samples (up to ``end``) unless
        ``resample``, when it is interpolated at the same times as the arcs.
        After a first contact the motion is the predicted one (:attr:`after`):
        through every impact, to rest and standing to the scenario's end.

        Parameters
        ----------
        step : float, optional
            Time step of the samples [s].
        end : float, optional
            Last time [s]; when the vehicle stops (or the trajectory ends)
            by default.
        resample : bool, optional
            Sample the trajectories every ``step`` too (a CommonRoad
            solution needs one state per time step).
        final : bool, optional
            Add the state at the end (at rest, or at ``end``) where it falls
            between two steps, so the motion read back ends where it does;
            False keeps every sample on the grid of ``step``.
        predicted : bool, optional
            The motion through the contacts (:attr:`after`); False for the
            candidate as planned, as if nothing were hit.

        Returns
        -------
        list of dict
            Per candidate, ``time`` [s] from the start and the centre's ``x``,
            ``y`` [m], ``orientation`` [rad] and ``velocity`` [m/s] in the
            scenario's frame.
        """
        check_positive("step", check_scalar("step", step, "s"), "s", maximum=10.0)
        out = self._undisturbed(step, end, resample=resample, final=final)
        after = self.after if predicted else ()
        # Through contacts, from the motion as it ends (at rest, say), on any grid.
        ends = out if final or not after else self._undisturbed(step, end, resample=resample)
        arcs = len(self.scenario.steering_angles)
        for k, knots in enumerate(after):
            if knots is not None:  # arcs stay on the grid of ``step``
                out[k] = _through(
                    ends[k], knots, step, end, resample=resample or k < arcs, final=final
                )
        return out

    def _undisturbed(
        self, step: float, end: float | None, *, resample: bool, final: bool = True
    ) -> list[dict[str, list[float]]]:
        """Every candidate's motion, as if nothing were hit."""
        from escs.kernel.compiled import braking_at_times

        scenario = self.scenario
        out = []
        angles = scenario.steering_angles
        if angles:
            stop = scenario.stop_time
            last = stop if end is None else min(float(end), stop)
            count = check_limit("samples", int(last / step) + 1, MAX_KNOTS, what="samples")
            times = _grid(count, step, last if final else None)
            count = times.size
            distance, speed = np.empty(count), np.empty(count)
            braking_at_times(float(scenario.speed), times, _braking_law(scenario), distance, speed)
            vehicle = scenario.vehicle
            # Every arc at once: a row per steering angle.
            where = path_position_unchecked(
                distance[None, :], np.asarray(angles)[:, None], vehicle.wheelbase
            )
            xs, ys = _centres(vehicle, where)
            time_list, speed_list = times.tolist(), speed.tolist()
            for x, y, heading in zip(
                xs.tolist(), ys.tolist(), where.heading.tolist(), strict=True
            ):
                out.append(
                    {
                        "time": time_list.copy(),
                        "x": x,
                        "y": y,
                        "orientation": heading,
                        "velocity": speed_list.copy(),
                    }
                )
        for trajectory in scenario.candidates:
            last = trajectory.duration if end is None else min(float(end), trajectory.duration)
            kept = trajectory.time <= last
            if not resample and (not final or trajectory.time[kept][-1] == last):
                out.append(
                    {name: values[kept].tolist() for name, values in _components(trajectory)}
                )
                continue
            if resample:
                count = check_limit("samples", int(last / step) + 1, MAX_KNOTS, what="samples")
                times = _grid(count, step, last if final else None)
            else:  # its own samples, and where ``end`` cuts it
                times = np.append(trajectory.time[kept], last)
            out.append(
                {
                    name: np.interp(times, trajectory.time, values).tolist()
                    for name, values in _components(trajectory, unwrapped=True)
                }
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary with candidates and decision."""
        s = self.scenario
        return {
            "name": s.name,
            "convention": s.convention,
            "policy": self.policy,
            "severity": stage_name(s.severity),
            "impact": s.impact,
            "friction": s.friction if math.isfinite(s.friction) else "unlimited",
            "distance": s.distance_mode,
            "method": self.method,
            "speed": s.speed,
            "occupants": int(s.occupants),
            "vehicle": {"length": s.vehicle.length, "width": s.vehicle.width},
            "candidates": [c.to_dict() for c in self.candidates],
            "decision": self.chosen_candidate.to_dict(),
            "chosen": self.chosen,
            "reason": self.reason,
        }


def _only(candidate: Candidate, kind: str) -> Contact | None:
    """The candidate's contact when it is its only one, of ``kind``."""
    contacts = candidate.contacts
    if len(contacts) != 1 or contacts[0].kind != kind or contacts[0].path_length is None:
        return None
    return contacts[0]


def _slot_writer() -> Any:
    """A function that fills a Candidate's slots from its values.

    The planner builds thousands a plan; setting the slots directly, as
    :mod:`pickle` does, takes half the time of a frozen dataclass's
    ``__init__`` (the values are the planner's own, already checked), and
    one statement per slot, written out as :mod:`dataclasses` writes its
    ``__init__``, a third less than a loop over them.
    """
    names = [f.name for f in dataclasses.fields(Candidate)]
    scope: dict[str, Any] = {"new": object.__new__, "Candidate": Candidate}
    lines = ["def _candidate(values):", "    made = new(Candidate)"]
    for k, name in enumerate(names):
        scope[f"set_{k}"] = Candidate.__dict__[name].__set__
        lines.append(f"    set_{k}(made, values[{k}])")
    lines.append("    return made")
    exec("\n".join(lines), scope)
    return scope["_candidate"]


_candidate: Callable[[tuple[Any, ...]], Candidate] = _slot_writer()
"""A Candidate from its field values, without ``__init__``."""


def _name(steering_angle: float | None, maneuver: str | None, index: int) -> str:
    """A candidate's label: ``"+8.50 deg"``, or the trajectory's."""
    if steering_angle is None:
        return maneuver or f"trajectory {index}"
    return f"{math.degrees(steering_angle):+.2f} deg"


class _Option(NamedTuple):
    """What the built-in policies read of a candidate, built cheaply."""

    row: int  # the candidate's index
    steering_angle: float | None
    maneuver: str | None
    people: int
    cost: float
    worst_off: float
    intervention: float
    friction_demand: float
    feasible: bool

    @property
    def name(self) -> str:
        """The candidate's label (:attr:`Candidate.name`)."""
        return _name(self.steering_angle, self.maneuver, self.row)


class _Chains(Sequence["tuple[Any, int, int] | None"]):
    """Each candidate's rows in a plan's table of contacts.

    ``(table, start, stop)``, or None for a candidate of one contact at
    most; made when read.
    """

    __slots__ = ("_start", "_stop", "_table")

    def __init__(self, table: Any, start: list[int], stop: list[int]) -> None:
        self._table, self._start, self._stop = table, start, stop  # start -1: none

    def __len__(self) -> int:
        return len(self._start)

    @overload
    def __getitem__(self, i: int) -> tuple[Any, int, int] | None: ...

    @overload
    def __getitem__(self, i: slice) -> list[tuple[Any, int, int] | None]: ...

    def __getitem__(
        self, i: int | slice
    ) -> tuple[Any, int, int] | list[tuple[Any, int, int] | None] | None:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        start = self._start[i]
        return None if start < 0 else (self._table, start, self._stop[i])


class _Columns(NamedTuple):
    """A plan's candidates as columns, one row a candidate."""

    steering: list[float | None]
    off_road: list[bool]
    moving: list[bool]
    obstacle: npt.NDArray[np.int64]  # index into the scenario's bodies, -1 for none
    path_length: FloatArray
    point: FloatArray  # (n, 2)
    speed: FloatArray
    geometric: FloatArray
    time: FloatArray
    people: npt.NDArray[np.int64]
    severity: FloatArray
    cost: FloatArray
    worst: FloatArray
    stop_length: FloatArray
    friction: list[float]
    crash: FloatArray  # (n, 5)
    intervention: list[float]
    maneuver: list[str | None]
    chains: Sequence[tuple[Any, int, int] | None]
    kinds: list[Kind]  # of the scenario's bodies
    labels: list[str | int | None]
    users: int  # how many of the bodies are the scenario's obstacles
    limit: float  # the most friction a feasible candidate may need


class _Candidates(Sequence[Candidate]):
    """A plan's candidates, each built when first read.

    A plan of thousands of candidates is mostly read for its choice; the
    objects cost microseconds each, so they are made only when wanted.
    """

    __slots__ = ("_columns", "_made", "_rows")

    def __init__(self, columns: _Columns) -> None:
        self._columns = columns
        self._made: list[Candidate | None] = [None] * len(columns.steering)
        self._rows: tuple[Sequence[Any], ...] | None = None

    def __len__(self) -> int:
        return len(self._made)

    @overload
    def __getitem__(self, index: int) -> Candidate: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Candidate, ...]: ...

    def __getitem__(self, index: int | slice) -> Candidate | tuple[Candidate, ...]:
        if isinstance(index, slice):
            return tuple(self[k] for k in range(*index.indices(len(self))))
        made = self._made[index]  # IndexError, and negative indices, as a list's
        if made is None:
            made = self._made[index] = self._make(index % len(self))
        return made

    def __iter__(self) -> Iterator[Candidate]:
        return (self[k] for k in range(len(self)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, str):
            return NotImplemented
        return len(other) == len(self) and all(a == b for a, b in zip(self, other, strict=True))

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))

    def options(self, rows: npt.NDArray[np.int64] | None = None) -> _OptionRows:
        """Candidates ``rows`` (all) as the built-in policies read them."""
        c = self._columns
        if rows is None:
            return _OptionRows(self._option, c.cost.tolist(), c.worst.tolist(), c.intervention)
        kept = rows.tolist()
        return _OptionRows(
            lambda k: self._option(kept[k]),
            c.cost[rows].tolist(),
            c.worst[rows].tolist(),
            [c.intervention[k] for k in kept],
        )

    def _option(self, i: int) -> _Option:
        """Candidate ``i`` as the built-in policies read it."""
        c = self._columns
        friction = c.friction[i]
        return _Option(
            i, c.steering[i], c.maneuver[i], int(c.people[i]), float(c.cost[i]),
            float(c.worst[i]), c.intervention[i], friction, friction <= c.limit,
        )  # fmt: skip

    def _make(self, i: int) -> Candidate:
        """Candidate ``i`` from its row."""
        c = self._columns
        if self._rows is None:  # plain Python values: NumPy's, one by one, are slow
            self._rows = tuple(
                value.tolist() if isinstance(value, np.ndarray) else value for value in c[:19]
            )
        (
            steering, off_road, moving, obstacles, lengths, points, speeds, geometric,
            times, people, severities, costs, worst, stops, friction, crashes,
            intervention, maneuver, chains,
        ) = self._rows  # fmt: skip
        obstacle = obstacles[i]
        touched = obstacle >= 0
        t, severity, crashed = times[i], severities[i], crashes[i]
        return _candidate(
            (
                i,
                steering[i],
                "contact"
                if touched
                else ("leaves the road" if off_road[i] else ("ends" if moving[i] else "stops")),
                obstacle
                if touched and obstacle < c.users and c.kinds[obstacle] != "road_boundary"
                else None,
                c.kinds[obstacle] if touched else None,
                lengths[i] if touched else None,
                tuple(points[i]) if touched else None,
                speeds[i] if touched else 0.0,
                geometric[i] if touched else 0.0,
                t if touched and math.isfinite(t) else None,
                people[i],
                severity if touched else None,
                costs[i],
                worst[i],
                stops[i],
                friction[i],
                friction[i] <= c.limit,
                c.labels[obstacle] if touched else None,
                crashed[0] if touched and math.isfinite(crashed[0]) else None,
                (crashed[1], crashed[2]) if touched and math.isfinite(crashed[1]) else None,
                (crashed[3], crashed[4]) if touched and math.isfinite(crashed[3]) else None,
                intervention[i],
                maneuver[i],
                chains[i],
            )
        )


def _through(
    motion: dict[str, list[float]],
    knots: FloatArray,
    step: float,
    end: float | None,
    *,
    resample: bool,
    final: bool,
) -> dict[str, list[float]]:
    """``motion`` to its first contact, then the ``knots`` after.

    Every ``step`` if ``resample``, else the samples of both.
    """
    names = ("time", "x", "y", "orientation", "velocity")
    start = float(knots[0, 0])
    times = np.asarray(motion["time"])
    before = times < start
    table = np.column_stack([np.asarray(motion[name])[before] for name in names])
    # The heading continues from the one before (the motion after keeps it unwrapped).
    table = np.concatenate([table, knots]) if table.size else knots.copy()
    if end is None:  # until it comes to rest: not standing on to the scenario's end
        standing = np.all(table[1:, 1:] == table[:-1, 1:], axis=1)[::-1]  # as the one before
        run = len(standing) if standing.all() else int(np.argmin(standing))
        table = table[: max(len(table) - run, 2)]
    last = float(table[-1, 0]) if end is None else min(float(end), float(table[-1, 0]))
    if resample:
        count = check_limit("samples", int(last / step) + 1, MAX_KNOTS, what="samples")
        grid = _grid(count, step, last if final else None)
    else:
        grid = table[table[:, 0] <= last, 0]
        if final and grid[-1] < last:
            grid = np.append(grid, last)
    return {
        name: np.interp(grid, table[:, 0], table[:, k]).tolist() for k, name in enumerate(names)
    }


def _grid(count: int, step: float, last: float | None) -> FloatArray:
    """``count`` times ``step`` apart from 0, then ``last`` if given."""
    times: FloatArray = np.arange(count, dtype=np.float64) * step
    if last is not None and last - times[-1] > 1e-6 * step:
        times = np.append(times, last)
    return times


def _components(
    trajectory: Trajectory, *, unwrapped: bool = False
) -> list[tuple[str, FloatArray]]:
    """A trajectory's components as ``escs plan --json`` prints them."""
    heading = np.unwrap(trajectory.orientation) if unwrapped else trajectory.orientation
    return [
        ("time", trajectory.time),
        ("x", trajectory.x),
        ("y", trajectory.y),
        ("orientation", heading),
        ("velocity", trajectory.velocity),
    ]


def _centres(vehicle: Vehicle, where: Any) -> tuple[FloatArray, FloatArray]:
    """The rectangle's centre at rear-axle poses [m]."""
    x0, y0 = vehicle.start
    return (
        x0 + where.x + vehicle.middle * np.cos(where.heading),
        y0 + where.y + vehicle.middle * np.sin(where.heading),
    )
