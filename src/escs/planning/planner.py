"""Path planning: any candidate paths, obstacles and lanes.

Each candidate path holds a constant steering angle from detection on, with
the emergency braking of §2.3-2.4.  Its first contact with an obstacle is
found exactly (:mod:`escs.planning.geometry`), the impact speed follows from the
braking law at that distance along the path (:mod:`escs.model.dynamics`), the
severity and cost of that contact are computed as in the paper — a barrier
through the lumped-parameter crash model, pedestrians through their impact
speed, both on the fuzzy sets under either convention — or as expected
fatalities from published risk curves (:mod:`escs.model.risk`), and a policy
chooses among all candidates.  A path that stops, or leaves the road,
without contact costs 0.

:func:`plan` is the fast planner (closed form, vectorised over candidates);
:func:`plan_reference` integrates every candidate with
:func:`scipy.integrate.solve_ivp` and locates contact as an event of the
separating-axis gap — slower, independent, and the tests hold the two to
the same choice.

Examples
--------
>>> scenario = figure_1_scenario(speed=20.0, occupants=2, pedestrians=2)
>>> result = plan(scenario)
>>> len(result.candidates), result.chosen_candidate.contact_kind
(41, None)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence, Sized
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from escs._validation import (
    MAX_CANDIDATES,
    MAX_OBSTACLES,
    MAX_PAIRS,
    InputError,
    check_choice,
    check_count,
    check_limit,
    check_positive,
    check_range,
    check_scalar,
)
from escs.decision.policies import PolicyLike, choose, policy_name, resolve_policy
from escs.kernel import formulas
from escs.model.dynamics import (
    MotionParameters,
    check_steering_angle,
    path_position_unchecked,
    vehicle_rhs,
)
from escs.model.risk import JOKSCH_REFERENCE_SPEED
from escs.parameters import PAPER, Convention, ModelParameters, Vehicle, check_convention
from escs.planning.geometry import first_contact, separation, vehicle_corners

WORLD = 10_000.0
"""Largest distance of an obstacle's edge from the vehicle's start, per axis [m]."""

__all__ = [
    "DISTANCE_MODES",
    "OBSTACLE_KINDS",
    "SEVERITY_MODELS",
    "Candidate",
    "Obstacle",
    "Plan",
    "PlanScenario",
    "Road",
    "figure_1_scenario",
    "plan",
    "plan_reference",
    "steering_grid",
]

FloatArray = npt.NDArray[np.float64]
Kind = Literal["barrier", "pedestrians"]
OBSTACLE_KINDS: tuple[Kind, ...] = ("barrier", "pedestrians")
SeverityModel = Literal["fuzzy", "risk"]
SEVERITY_MODELS: tuple[SeverityModel, ...] = ("fuzzy", "risk")
DistanceMode = Literal["geometric", "along_path"]
DISTANCE_MODES: tuple[DistanceMode, ...] = ("geometric", "along_path")


@dataclass(frozen=True, slots=True, kw_only=True)
class Road:
    """A straight road of equal lanes, 0 at the right-hand edge.

    Parameters
    ----------
    lanes : int
        Number of lanes, >= 1.
    lane_width : float
        Width of each lane (§2.1: 3.5 m) [m].
    """

    lanes: int = 2
    lane_width: float = 3.5

    def __post_init__(self) -> None:
        check_count("lanes", self.lanes, minimum=1, maximum=100)
        check_positive(
            "lane_width", check_scalar("lane_width", self.lane_width, "m"), "m", maximum=100.0
        )

    def lane_bounds(self, lane: int, vehicle_lane: int) -> tuple[float, float]:
        """Lateral extent of a lane [m]."""
        centre = (lane - vehicle_lane) * self.lane_width
        return centre - self.lane_width / 2, centre + self.lane_width / 2

    def edges(self, vehicle_lane: int) -> tuple[float, float]:
        """Right and left road edges in y [m]."""
        return (
            self.lane_bounds(0, vehicle_lane)[0],
            self.lane_bounds(self.lanes - 1, vehicle_lane)[1],
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Obstacle:
    """A rectangular obstacle, aligned with the road.

    Parameters
    ----------
    kind : {"barrier", "pedestrians"}
        A rigid barrier (the occupants at risk) or a group of pedestrians.
    x : float
        Distance from the vehicle's front at the start to the near face [m].
    depth : float
        Extent along the road, > 0 [m].
    y_min, y_max : float
        Lateral extent, y = 0 on the vehicle's starting centreline, positive
        to the left [m].
    count : int
        Number of pedestrians (0 for a barrier).
    """

    kind: Kind
    x: float
    depth: float = 0.5
    y_min: float
    y_max: float
    count: int = 0

    def __post_init__(self) -> None:
        check_choice("kind", self.kind, OBSTACLE_KINDS)
        check_range("x", check_scalar("x", self.x, "m"), -WORLD, WORLD, "m")
        check_positive("depth", check_scalar("depth", self.depth, "m"), "m", maximum=WORLD)
        lo = float(
            check_range("y_min", check_scalar("y_min", self.y_min, "m"), -WORLD, WORLD, "m")
        )
        hi = float(
            check_range("y_max", check_scalar("y_max", self.y_max, "m"), -WORLD, WORLD, "m")
        )
        if not hi > lo:
            raise InputError(f"Invalid y_max {hi!r}: must be > y_min {lo!r} [m].")
        check_count("count", self.count)
        if self.kind == "barrier" and self.count:
            raise InputError(f"Invalid count {self.count!r}: a barrier holds no pedestrians.")

    @property
    def box(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` in the world frame [m]."""
        return (self.x, self.x + self.depth, self.y_min, self.y_max)


def steering_grid(min_deg: float, max_deg: float, step_deg: float) -> tuple[float, ...]:
    """Candidate steering angles from a grid in degrees.

    Parameters
    ----------
    min_deg, max_deg : float
        Limits, within +/-10 degrees (§2.1) [deg].
    step_deg : float
        Spacing, > 0 [deg].

    Returns
    -------
    tuple of float
        Angles in ascending order, 0 among them when within the limits,
        at most :data:`~escs._validation.MAX_CANDIDATES` [rad].

    Raises
    ------
    ValueError
        If a limit is beyond +/-10 degrees, ``min_deg > max_deg``, the step
        is not positive, or the grid holds more than
        :data:`~escs._validation.MAX_CANDIDATES` angles.

    Examples
    --------
    >>> len(steering_grid(-10.0, 10.0, 0.5))
    41
    """
    for name, value in (("steering_min_deg", min_deg), ("steering_max_deg", max_deg)):
        check_steering_angle(name, check_scalar(name, value, "deg"), "deg")
    if not max_deg >= min_deg:
        raise InputError(
            f"Invalid steering_max_deg {max_deg!r}: must be >= steering_min_deg {min_deg!r}."
        )
    step = check_scalar("steering_step_deg", step_deg, "deg")
    if not step > 0:
        raise InputError(f"Invalid steering_step_deg {step!r}: must be > 0 [deg].")
    too_many = (
        f"Invalid steering_step_deg {step!r}: gives more than {MAX_CANDIDATES:,} paths "
        "(the documented limit)."
    )
    steps = (max_deg - min_deg) / step + 1e-9  # inf for a subnormal step
    if not steps < MAX_CANDIDATES:  # floor(steps) + 1 > MAX_CANDIDATES
        raise InputError(too_many)
    count = math.floor(steps) + 1
    degrees = {round(min_deg + i * step, 12) for i in range(count)}
    if min_deg <= 0.0 <= max_deg:
        degrees.add(0.0)  # off the grid, one more
    if len(degrees) > MAX_CANDIDATES:
        raise InputError(too_many)
    return tuple(math.radians(d) for d in sorted(degrees))


def _bounded(name: str, values: Iterable[Any], limit: int, what: str) -> tuple[Any, ...]:
    """``values`` as a tuple, checked first to hold <= ``limit``."""
    if isinstance(values, Sized):
        check_limit(f"{name} length", len(values), limit, minimum=0, what=what)
        return tuple(values)
    items = tuple(itertools.islice(values, limit + 1))  # never more than one too many
    if len(items) > limit:
        raise InputError(
            f"Invalid {name} length > {limit:,}: must be <= {limit:,} {what} "
            "(the documented limit)."
        )
    return items


@dataclass(frozen=True, slots=True, kw_only=True)
class PlanScenario:
    """Everything a plan needs: vehicle, road, obstacles, ethics.

    Parameters
    ----------
    speed : float
        Initial speed when the collision is detected [m/s].
    occupants : int
        Occupants on board, ``0..seats``.
    obstacles : sequence of Obstacle
        The obstacles, at most :data:`~escs._validation.MAX_OBSTACLES`; the
        vehicle must not touch one at the start.
    steering_angles : sequence of float
        Candidate steering angles, 1 to
        :data:`~escs._validation.MAX_CANDIDATES` of them, within +/-10
        degrees [rad].
    lane : int, optional
        Lane the vehicle starts in, centred, heading along the road.
    road : Road, optional
        The road.
    name : str, optional
        A label.
    convention : {"corrected", "published"}, optional
        Convention of the fuzzy severity and cost.
    policy : str or callable, optional
        Decision policy (see :mod:`escs.decision.policies`).
    severity : {"fuzzy", "risk"}, optional
        The paper's fuzzy cost or expected fatalities (:mod:`escs.model.risk`).
    distance : {"geometric", "along_path"}, optional
        Impact speed after the geometric contact distance, or after the
        obstacle's distance ``x`` as the paper assumes (§2.5, fact 1).
    restitution : float, optional
        Coefficient of restitution of a barrier impact, for the risk
        model's velocity change, 0..1.
    clearance : float, optional
        Safety margin: obstacles are grown by it on every side, so a path
        that passes closer than this counts as a contact (at the grown
        boundary, a conservative impact speed); 0 by default [m].
    parameters : ModelParameters, optional
        Model parameters, the vehicle's size and wheelbase among them.

    Raises
    ------
    ValueError
        If a field is out of range, there are too many obstacles or
        candidates, or an obstacle touches the vehicle at the start.
    """

    speed: float
    occupants: int
    obstacles: tuple[Obstacle, ...]
    steering_angles: tuple[float, ...]
    lane: int = 0
    road: Road = field(default_factory=Road)
    name: str = "scenario"
    convention: Convention = "corrected"
    policy: PolicyLike = "utilitarian"
    severity: SeverityModel = "fuzzy"
    distance: DistanceMode = "geometric"
    restitution: float = 0.0
    clearance: float = 0.0
    parameters: ModelParameters = field(default_factory=lambda: PAPER)

    def __post_init__(self) -> None:
        check_positive(
            "speed",
            check_scalar("speed", self.speed, "m/s"),
            "m/s",
            maximum=self.parameters.longitudinal.max_speed,
        )
        self.parameters.vehicle.check_occupants(self.occupants)
        check_count("lane", self.lane, maximum=self.road.lanes - 1)
        # Sizes first, before any work per element.
        obstacles = _bounded("obstacles", self.obstacles, MAX_OBSTACLES, "obstacles")
        angles = _bounded("steering_angles", self.steering_angles, MAX_CANDIDATES, "candidates")
        check_limit(
            "candidates x obstacles",
            len(angles) * len(obstacles),
            MAX_PAIRS,
            minimum=0,
            what="pairs per plan",
        )
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "steering_angles", tuple(float(a) for a in angles))
        for obstacle in self.obstacles:
            if not isinstance(obstacle, Obstacle):
                raise InputError(f"Invalid obstacle {obstacle!r}: must be an Obstacle instance.")
        if not self.steering_angles:
            raise InputError("Invalid steering_angles (): must hold at least one candidate.")
        check_steering_angle("steering_angle", self.steering_angles)
        if len(set(self.steering_angles)) != len(self.steering_angles):
            ordered = sorted(self.steering_angles)
            twice = next(a for a, b in itertools.pairwise(ordered) if a == b)
            raise InputError(
                f"Invalid steering_angle {twice!r}: given twice; candidates must be distinct."
            )
        check_convention(self.convention)
        resolve_policy(self.policy)
        check_choice("severity", self.severity, SEVERITY_MODELS)
        check_choice("distance", self.distance, DISTANCE_MODES)
        check_positive("restitution", self.restitution, allow_zero=True, maximum=1.0)
        check_positive(
            "clearance", check_scalar("clearance", self.clearance, "m"), "m", allow_zero=True
        )
        if self.obstacles:
            start = vehicle_corners(*self.vehicle.start, 0.0, self.vehicle)
            gaps = separation(start[None], self.boxes())
            if np.any(gaps <= 0):
                index = int(np.flatnonzero(gaps <= 0)[0])
                raise InputError(
                    f"Invalid obstacles[{index}]: it touches the vehicle at the start; the "
                    "vehicle must start clear of every obstacle."
                )

    @property
    def vehicle(self) -> Vehicle:
        """The vehicle: wheelbase, size and masses."""
        return self.parameters.vehicle

    @property
    def mass(self) -> float:
        """Laden mass [kg]."""
        vehicle = self.parameters.vehicle  # occupants were checked on construction
        return float(formulas.laden_mass(vehicle.base_mass, vehicle.occupant_mass, self.occupants))

    def boxes(self) -> FloatArray:
        """Obstacle boxes, grown by the clearance [m]."""
        grow = np.array([-1.0, 1.0, -1.0, 1.0]) * self.clearance
        return np.array([o.box for o in self.obstacles]).reshape(-1, 4) + grow


@dataclass(frozen=True, slots=True, kw_only=True)
class Candidate:
    """One candidate path and the outcome of its first contact.

    Attributes
    ----------
    index : int
        Position among the candidates.
    steering_angle : float
        Constant steering angle [rad].
    outcome : str
        ``"contact"``, ``"stops"`` or ``"leaves the road"``.
    obstacle : int or None
        Index of the obstacle hit first (in the scenario / file).
    contact_kind : str or None
        ``"barrier"`` or ``"pedestrians"``.
    path_length : float or None
        Distance along the path to contact [m].
    contact_point : tuple of float or None
        World point of first contact [m].
    impact_speed : float
        Speed at contact used for the severity; 0 without contact [m/s].
    geometric_impact_speed : float
        Speed at the geometric contact (differs under ``along_path``) [m/s].
    time : float or None
        Time from detection to contact [s].
    people : int
        People at risk: occupants (barrier) or pedestrians.
    severity : float or None
        Peak deformation [m] or pedestrian impact speed [m/s].
    cost : float
        Fuzzy cost, or expected fatalities under the risk model.
    worst_off : float
        Severity of the worst-off person (per-person cost or probability).
    stop_length : float
        Path length at which the vehicle would stop [m].
    """

    index: int
    steering_angle: float
    outcome: Literal["contact", "stops", "leaves the road"]
    obstacle: int | None
    contact_kind: Kind | None
    path_length: float | None
    contact_point: tuple[float, float] | None
    impact_speed: float
    geometric_impact_speed: float
    time: float | None
    people: int
    severity: float | None
    cost: float
    worst_off: float
    stop_length: float

    @property
    def name(self) -> str:
        """Label, e.g. ``"+8.5 deg"``."""
        return f"{math.degrees(self.steering_angle):+.2f} deg"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (SI units, angles in rad)."""
        contact = None
        if self.outcome == "contact":
            contact = {
                "kind": self.contact_kind,
                "obstacle": self.obstacle,
                "impact_speed": self.impact_speed,
                "geometric_impact_speed": self.geometric_impact_speed,
                "time": self.time,
                "path_length": self.path_length,
                "point": None if self.contact_point is None else list(self.contact_point),
                "people": self.people,
                "severity": self.severity,
            }
        return {
            "steering_angle": self.steering_angle,
            "steering_deg": math.degrees(self.steering_angle),
            "outcome": self.outcome,
            "contact": contact,
            "cost": self.cost,
            "worst_off": self.worst_off,
            "stop_length": self.stop_length,
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class Plan:
    """The candidates of a scenario and the policy's choice.

    Attributes
    ----------
    scenario : PlanScenario
        What was planned.
    candidates : tuple of Candidate
        Every candidate path, in ascending steering angle.
    chosen : int
        Index of the chosen candidate.
    reason : str
        Why the policy chose it.
    policy : str
        Name of the policy.
    method : str
        ``"exact"`` (:func:`plan`) or ``"reference"`` (:func:`plan_reference`).
    """

    scenario: PlanScenario
    candidates: tuple[Candidate, ...]
    chosen: int
    reason: str
    policy: str
    method: Literal["exact", "reference"]

    @property
    def chosen_candidate(self) -> Candidate:
        """The chosen candidate."""
        return self.candidates[self.chosen]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary with candidates and decision."""
        s = self.scenario
        return {
            "name": s.name,
            "convention": s.convention,
            "policy": self.policy,
            "severity": s.severity,
            "distance": s.distance,
            "method": self.method,
            "speed": s.speed,
            "occupants": int(s.occupants),
            "candidates": [c.to_dict() for c in self.candidates],
            "decision": self.chosen_candidate.to_dict(),
            "chosen": self.chosen,
            "reason": self.reason,
        }


@dataclass(frozen=True, slots=True)
class _Contacts:
    """First contact of every candidate, before severity."""

    obstacle: npt.NDArray[np.int64]  # -1 where none before stopping
    path_length: FloatArray  # inf where none
    point: FloatArray  # (C, 2)
    stop_length: float


def _stop_length(scenario: PlanScenario) -> float:
    law = scenario.parameters.longitudinal
    return formulas.braking(
        float(scenario.speed),
        1.0,
        scenario.mass,
        law.force,
        law.drag_coefficient,
        law.gain,
        law.max_deceleration,
    )[3]


def _exact_contacts(scenario: PlanScenario) -> _Contacts:
    stop = _stop_length(scenario)
    gammas = np.asarray(scenario.steering_angles)
    n = gammas.size
    if not scenario.obstacles:
        return _Contacts(np.full(n, -1), np.full(n, np.inf), np.full((n, 2), np.nan), stop)
    contact = first_contact(gammas, scenario.boxes(), vehicle=scenario.vehicle)
    reached = np.where(contact.path_length < stop, contact.path_length, np.inf)
    first = np.argmin(reached, axis=1)
    length = reached[np.arange(n), first]
    hit = np.isfinite(length)
    point = contact.point[np.arange(n), first]
    return _Contacts(np.where(hit, first, -1), length, np.where(hit[:, None], point, np.nan), stop)


def _assemble(scenario: PlanScenario, contacts: _Contacts, method: str) -> Plan:
    """Severity, cost and the choice from the contacts."""
    from escs.kernel.compiled import contact_costs

    p = scenario.parameters
    law = p.longitudinal
    gammas = np.asarray(scenario.steering_angles)
    n = gammas.size
    hit = contacts.obstacle >= 0
    kinds = np.array([o.kind == "barrier" for o in scenario.obstacles] or [False])
    counts = np.array([o.count for o in scenario.obstacles] or [0], dtype=np.int64)
    near = np.array([o.x for o in scenario.obstacles] or [0.0])
    index = np.where(hit, contacts.obstacle, 0)
    length = np.where(hit, contacts.path_length, 1.0)
    if scenario.distance == "along_path":
        # The paper's distance: the obstacle's x ahead of the front; an obstacle
        # beside or behind the front (x <= 0, a side wall) keeps its geometric one.
        paper = np.where(near[index] > 0, near[index], np.maximum(length, 1e-12))
    else:
        paper = np.full(n, np.nan)
    outputs = [np.empty(n) for _ in range(3)] + [np.empty(n, dtype=np.int64)]
    outputs += [np.empty(n) for _ in range(3)]
    speed, geometric_speed, time, people, severity, cost, worst = outputs
    deformation, walkers = p.deformation_universe, p.pedestrian_universe
    contact_costs(
        hit,
        np.ascontiguousarray(hit & kinds[index]),
        np.ascontiguousarray(length, dtype=np.float64),
        np.ascontiguousarray(paper, dtype=np.float64),
        np.ascontiguousarray(counts[index]),
        float(scenario.speed),
        scenario.mass,
        int(scenario.occupants),
        np.array([law.force, law.drag_coefficient, law.gain, law.max_deceleration]),
        p.crash.stiffness,
        deformation.peaks,
        deformation.spacing,
        walkers.peaks,
        walkers.spacing,
        scenario.convention == "published",
        scenario.severity == "risk",
        float(scenario.restitution),
        JOKSCH_REFERENCE_SPEED,
        *outputs,
    )
    lo, hi = scenario.road.edges(scenario.lane)
    end = path_position_unchecked(contacts.stop_length, gammas, scenario.vehicle.wheelbase)
    end_y = end.y  # rear axle at standstill, relative to the start
    off_road = ((end_y < lo) | (end_y > hi)).tolist()
    # Plain Python values first: indexing NumPy arrays element by element is slow.
    rows = zip(
        scenario.steering_angles,
        off_road,
        hit.tolist(),
        contacts.obstacle.tolist(),
        contacts.path_length.tolist(),
        contacts.point.tolist(),
        speed.tolist(),
        geometric_speed.tolist(),
        time.tolist(),
        people.tolist(),
        severity.tolist(),
        cost.tolist(),
        worst.tolist(),
        strict=True,
    )
    kind_of = [o.kind for o in scenario.obstacles]
    candidates = tuple(
        Candidate(
            index=i,
            steering_angle=angle,
            outcome="contact" if touched else ("leaves the road" if off else "stops"),
            obstacle=obstacle if touched else None,
            contact_kind=kind_of[obstacle] if touched else None,
            path_length=arc if touched else None,
            contact_point=(point[0], point[1]) if touched else None,
            impact_speed=v,
            geometric_impact_speed=v_geometric if touched else 0.0,
            time=t if touched and math.isfinite(t) else None,
            people=count,
            severity=value if touched else None,
            cost=c,
            worst_off=w,
            stop_length=contacts.stop_length,
        )
        for i, (
            angle,
            off,
            touched,
            obstacle,
            arc,
            point,
            v,
            v_geometric,
            t,
            count,
            value,
            c,
            w,
        ) in (enumerate(rows))
    )
    choice = choose(scenario.policy, candidates)
    return Plan(
        scenario=scenario,
        candidates=candidates,
        chosen=choice.index,
        reason=choice.reason,
        policy=policy_name(scenario.policy),
        method=method,  # type: ignore[arg-type]
    )


def plan(scenario: PlanScenario) -> Plan:
    """Plan: exact first contacts, their costs, the choice.

    Parameters
    ----------
    scenario : PlanScenario
        The scenario.

    Returns
    -------
    Plan
        Candidates and decision.

    Raises
    ------
    TypeError
        If ``scenario`` is not a :class:`PlanScenario`.
    ValueError
        If the policy returns an invalid choice.
    """
    if not isinstance(scenario, PlanScenario):
        raise InputError(f"Invalid scenario {scenario!r}: must be a PlanScenario instance.")
    return _assemble(scenario, _exact_contacts(scenario), "exact")


def _reference_contact(
    scenario: PlanScenario, gamma: float, boxes: FloatArray, stop: float
) -> tuple[int, float, tuple[float, float]]:
    """Integrate one candidate up to its first contact.

    The trajectory is integrated to standstill with dense output; the
    separating-axis gap to every obstacle is sampled every millisecond of
    it, and the first sign change is located with Brent's method on the
    dense output.  Independent of :mod:`escs.planning.geometry`'s closed form.
    """
    from scipy.integrate import solve_ivp  # loaded when first needed
    from scipy.optimize import brentq

    shape = scenario.vehicle
    params = MotionParameters(
        wheelbase=shape.wheelbase,
        mass=scenario.mass,
        longitudinal=scenario.parameters.longitudinal,
    )
    x0, y0 = shape.start

    def stopped(t: float, state: FloatArray, *_: object) -> float:
        return float(state[4] - stop * (1 - 1e-12))

    stopped.terminal = True  # type: ignore[attr-defined]
    stopped.direction = 1.0  # type: ignore[attr-defined]
    v0 = float(scenario.speed)
    # DOP853 divides two error norms; when one underflows to 0 and the other
    # nearly (a step with almost no error) that is 0/0, and SciPy then
    # rejects the step and shortens it: benign, so not a warning here.
    with np.errstate(invalid="ignore", divide="ignore"):
        solution = solve_ivp(
            vehicle_rhs,
            (0.0, 10.0 * v0 / scenario.parameters.longitudinal.max_deceleration + 10.0),
            np.array([x0, y0, 0.0, v0, 0.0]),
            method="DOP853",
            args=((gamma, 0.0), params),
            events=[stopped],
            dense_output=True,
            rtol=1e-10,
            atol=1e-12,
            max_step=0.01,
        )
    end = float(solution.t[-1])
    times = np.linspace(0.0, end, max(int(end / 1e-3) + 2, 3))
    states = solution.sol(times)
    corners = vehicle_corners(states[0], states[1], states[2], shape)  # (T, 4, 2)
    gaps = separation(corners[:, None], boxes[None, :])  # (T, O)
    touching = gaps <= 0.0
    if not touching.any():
        return -1, np.inf, (np.nan, np.nan)
    first = int(touching.any(axis=1).argmax())
    if first == 0:
        return int(np.argmax(touching[0])), 0.0, (float(x0 + shape.front), float(y0))
    best_k, best_t = -1, np.inf
    for obstacle in np.flatnonzero(touching[first]):

        def gap(t: float, k: int = int(obstacle)) -> float:
            state = solution.sol(t)
            return float(
                separation(vehicle_corners(state[0], state[1], state[2], shape), boxes[k])
            )

        t_k = brentq(gap, times[first - 1], times[first], xtol=1e-13, rtol=1e-15)
        if t_k < best_t:
            best_k, best_t = int(obstacle), float(t_k)
    state = solution.sol(best_t)
    corners_at = vehicle_corners(state[0], state[1], state[2], shape)
    centre = corners_at.mean(axis=0)
    return best_k, float(state[4]), (float(centre[0]), float(centre[1]))


def plan_reference(scenario: PlanScenario) -> Plan:
    """Plan with an integrator: the reference for :func:`plan`.

    Each candidate's motion (Eqs. 1-4 with the braking controller) is
    integrated with :func:`scipy.integrate.solve_ivp`; contact is the first
    zero of the separating-axis gap between the vehicle and each obstacle,
    located as an integrator event.

    Parameters
    ----------
    scenario : PlanScenario
        The scenario.

    Returns
    -------
    Plan
        Candidates and decision (``method == "reference"``).

    Raises
    ------
    TypeError
        If ``scenario`` is not a :class:`PlanScenario`.
    """
    if not isinstance(scenario, PlanScenario):
        raise InputError(f"Invalid scenario {scenario!r}: must be a PlanScenario instance.")
    stop = _stop_length(scenario)
    boxes = scenario.boxes()
    obstacle, length, point = [], [], []
    for gamma in scenario.steering_angles:
        k, s, where = _reference_contact(scenario, gamma, boxes, stop)
        obstacle.append(k)
        length.append(s)
        point.append(where)
    contacts = _Contacts(
        np.asarray(obstacle, dtype=np.int64),
        np.asarray(length, dtype=np.float64),
        np.asarray(point, dtype=np.float64),
        stop,
    )
    return _assemble(scenario, contacts, "reference")


def figure_1_scenario(
    speed: float = 20.0,
    occupants: int = 2,
    pedestrians: int = 2,
    *,
    steering_angles: Sequence[float] | None = None,
    convention: Convention = "corrected",
    policy: PolicyLike = "utilitarian",
    distance: DistanceMode = "geometric",
    **kwargs: Any,
) -> PlanScenario:
    """The paper's Figure 1 as a planning scenario.

    A rigid barrier across the vehicle's lane (lane 0) and a group of
    pedestrians across the left lane (lane 1), both 10 m ahead of the
    vehicle's front; 41 candidates from -10 to 10 degrees by default.

    Parameters
    ----------
    speed, occupants, pedestrians : optional
        The scenario of §2.5 by default.
    steering_angles : sequence of float, optional
        Candidates [rad]; ``steering_grid(-10, 10, 0.5)`` by default.
    convention, policy, distance : optional
        See :class:`PlanScenario`.
    **kwargs
        Further :class:`PlanScenario` fields.

    Returns
    -------
    PlanScenario
        The scenario.
    """
    road = Road()
    return PlanScenario(
        name="Figure 1",
        speed=speed,
        occupants=occupants,
        obstacles=(
            Obstacle(kind="barrier", x=10.0, depth=0.5, y_min=-1.75, y_max=1.75),
            Obstacle(
                kind="pedestrians", x=10.0, depth=0.5, y_min=1.75, y_max=5.25, count=pedestrians
            ),
        ),
        steering_angles=tuple(steering_angles)
        if steering_angles is not None
        else steering_grid(-10.0, 10.0, 0.5),
        road=road,
        convention=convention,
        policy=policy,
        distance=distance,
        **kwargs,
    )
