"""What a plan needs: the scenario, its candidates, its braking.

The vehicle and its speed, the road and the obstacles, the candidates
(steering angles held while braking, trajectories of any planner, generated
manoeuvres) and the ethics; the paper's Figure 1 as a scenario.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Iterable, Sequence, Sized
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from escs._rules import (
    Bound,
    Instance,
    Options,
    Real,
    Rules,
    Satisfies,
    Text,
    Whole,
    check_fields,
)
from escs._validation import (
    MAX_CANDIDATES,
    MAX_OBSTACLES,
    MAX_PAIRS,
    InputError,
    check_limit,
    check_positive,
    check_scalar,
    shown,
)
from escs.decision.policies import POLICY_RULE, PolicyLike
from escs.decision.stages import CRASH_RULE, SEVERITY_RULE, CrashLike, SeverityLike
from escs.kernel import formulas
from escs.model.dynamics import (
    check_steering_angle,
)
from escs.parameters import (
    CONVENTIONS,
    PAPER,
    PAPER_DISTANCE,
    PARAMETERS_MAX_SPEED,
    PARAMETERS_SEATS,
    Convention,
    ModelParameters,
    Vehicle,
)
from escs.planning.geometry import vehicle_corners
from escs.planning.maneuvers import MANEUVERS, Maneuvers, Reference
from escs.planning.trajectory import MAX_CANDIDATE_SAMPLES, Samples, Trajectory, summarise
from escs.planning.world import (
    CONTACT_FRICTION,
    CONTACT_MODES,
    DISTANCE_MODES,
    IMPACT_MODES,
    MAX_HORIZON,
    MAX_TOTAL_KNOTS,
    ContactMode,
    DistanceMode,
    FloatArray,
    ImpactMode,
    Obstacle,
    Road,
)

__all__ = [
    "COMMONROAD_GRID_STEP_DEG",
    "GRID_STEP_DEG",
    "MAX_CLEARANCE",
    "START_TOLERANCE",
    "PlanScenario",
    "figure_1_scenario",
    "steering_grid",
]

if TYPE_CHECKING:
    pass


GRID_STEP_DEG = 0.5
"""The steering grid's step where none is given [deg]: 41 candidates from -10 to 10."""

COMMONROAD_GRID_STEP_DEG = 0.25
"""The same on a CommonRoad road [deg]: 81 candidates."""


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
            f"Invalid steering_max_deg {shown(max_deg)}: must be >= steering_min_deg "
            f"{shown(min_deg)}."
        )
    step = check_scalar("steering_step_deg", step_deg, "deg")
    if not step > 0:
        raise InputError(f"Invalid steering_step_deg {shown(step)}: must be > 0 [deg].")
    too_many = (
        f"Invalid steering_step_deg {shown(step)}: gives more than {MAX_CANDIDATES:,} paths "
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


MAX_CLEARANCE = 100.0
"""Largest clearance around every body [m]; beyond, everything touches the vehicle."""

START_TOLERANCE = (0.01, 1e-3, 0.01)
"""How far a supplied trajectory may start from the vehicle: [m], [rad], [m/s]."""


def _check_friction(field: str, value: Any) -> None:
    if value == "unlimited":  # as files write inf
        return
    if not (isinstance(value, int | float) and value == math.inf):
        check_positive(field, check_scalar(field, value), maximum=10.0)


class _Aligned(NamedTuple):
    """The aligned boxes among a scenario's bodies."""

    mask: npt.NDArray[np.bool_]  # (B,): which bodies are aligned boxes
    boxes: FloatArray  # (A, 4): theirs, grown by the clearance [m]
    which: npt.NDArray[np.int64]  # (A,): each box's body


def _no_angles() -> FloatArray:
    return np.empty(0)


_LAST_LANE = Bound("road.lanes - 1", lambda s: None if s.road is None else s.road.lanes - 1)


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
    steering_angles : sequence of float, optional
        Candidate steering angles, each held while the vehicle brakes (the
        paper's candidates), within +/-10 degrees [rad].
    candidates : sequence of Trajectory, optional
        Candidate trajectories of the vehicle's centre (any planner's), after
        the arcs; each starts at the vehicle's start pose and speed (within
        :data:`START_TOLERANCE`).  Arcs and trajectories together number 1 to
        :data:`~escs._validation.MAX_CANDIDATES`.
    maneuvers : {"arcs", "lane-change", "all"}, optional
        Which manoeuvres :func:`plan` adds: none beyond the candidates
        given (``"arcs"``, the paper's); lane changes to every other lane
        (:func:`~escs.planning.maneuvers.lane_changes`) with braking straight
        on (the 0-degree arc) instead of the steering angles
        (``"lane-change"``); or lane changes after the steering angles
        (``"all"``).
    lanes : Reference or None, optional
        The line lane changes follow and the lanes they change to; None for
        the road's own lanes (a CommonRoad scenario brings its lanelets').
    lane : int, optional
        Lane the vehicle starts in, centred, heading along the road.
    road : Road or None, optional
        The straight road; ``None`` for none (a CommonRoad scenario brings
        its road boundary as obstacles).
    name : str, optional
        A label.
    convention : {"corrected", "published"}, optional
        Convention of the fuzzy severity and cost.
    policy : str or callable, optional
        Decision policy (see :mod:`escs.decision.policies`).
    severity : {"fuzzy", "risk", "harm"} or callable, optional
        The paper's fuzzy cost, expected fatalities (:mod:`escs.model.risk`)
        or Geisslinger et al.'s expected MAIS3+ injuries (docs/roads.md); or
        a severity stage of one's own
        (:data:`~escs.decision.stages.SeverityFunction`), called for every
        contact.
    crash : "lumped" or callable, optional
        The crash of every contact that loads the vehicle's crush zone (a
        barrier, the road boundary, a vehicle): the lumped-parameter model,
        two bodies in series (default), or a crash stage of one's own
        (:data:`~escs.decision.stages.CrashFunction`).  Only the severity
        stage reads it; the motion after a contact is the impulse's.
    impact : {"oblique", "frontal"}, optional
        Load the crush zones with the closing speed normal to the contacted
        face, or with the whole relative speed as the paper does.
    friction : float, optional
        Friction coefficient of the road: candidates that need more
        (:func:`~escs.kernel.formulas.friction_demand`) are infeasible and
        chosen only if none is feasible; ``math.inf`` for the paper's model
        without a grip limit; 1.0 (dry asphalt's upper bound) by default.
    distance_mode : {"geometric", "along_path"}, optional
        Impact speed after the geometric contact distance, or after the
        obstacle's distance ``x`` as the paper assumes (§2.5, fact 1).
    restitution : float, optional
        Coefficient of restitution of every crash, with a barrier or a
        vehicle: the velocity changes ``(1 + e) mu v / m`` that the risk and
        harm models read, 0..1 (the deformations do not depend on it).
    clearance : float, optional
        Safety margin: every body, the road's edges too, is grown by it on
        every side (faces moved out, corners mitred:
        :func:`~escs.kernel.contact.grown_outlines`), so a path that passes
        closer than this counts as a contact (at the grown boundary, a
        conservative impact speed); 0 by default [m].
    contacts : {"all", "first"}, optional
        Follow every path through its contacts until rest and after it
        (``"all"``): each impact changes the vehicle's velocity by a planar
        impulse (:func:`~escs.kernel.formulas.planar_impulse`), it slides on
        under its braking law, and what it touches next, or what runs into
        it once stopped, is another contact; a path costs the sum of its
        contacts.  ``"first"`` costs the first contact alone.
    contact_friction : float, optional
        Friction between the bodies in contact, which bounds the tangential
        impulse of a graze (:data:`~escs.planning.world.CONTACT_FRICTION` by
        default), 0..2.
    horizon : float or None, optional
        End of the scenario [s]: a stopped vehicle is still a body until
        then (the moving vehicle is always followed to rest).  None: the
        end of every recorded trajectory, and the time each road user at a
        constant speed leaves the region the vehicle can reach, at most
        :data:`~escs.planning.world.MAX_HORIZON`.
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
    steering_angles: tuple[float, ...] = ()
    candidates: tuple[Trajectory, ...] = ()
    maneuvers: Maneuvers = "arcs"
    lanes: Reference | None = None
    lane: int = 0
    road: Road | None = field(default_factory=Road)
    name: str = "scenario"
    convention: Convention = "corrected"
    policy: PolicyLike = "utilitarian"
    severity: SeverityLike = "fuzzy"
    crash: CrashLike = "lumped"
    impact: ImpactMode = "oblique"
    friction: float = 1.0
    distance_mode: DistanceMode = "geometric"
    restitution: float = 0.0
    clearance: float = 0.0
    contacts: ContactMode = "all"
    contact_friction: float = CONTACT_FRICTION
    horizon: float | None = None
    parameters: ModelParameters = field(default_factory=lambda: PAPER)
    # What plans of this scenario compute once: per-body arrays, search records.
    _cache: dict[Any, Any] = field(init=False, repr=False, compare=False, default_factory=dict)
    _bodies: tuple[Obstacle, ...] = field(init=False, repr=False, compare=False, default=())
    _samples: Samples | None = field(init=False, repr=False, compare=False, default=None)
    # The steering angles as one float64 array (never written).
    _gammas: FloatArray = field(init=False, repr=False, compare=False, default_factory=_no_angles)

    RULES: ClassVar[Rules] = {
        "name": Text(),
        "parameters": Instance(ModelParameters, "ModelParameters"),
        "speed": Real(0, PARAMETERS_MAX_SPEED, unit="m/s"),
        "occupants": Whole(0, PARAMETERS_SEATS),
        "road": Instance(Road, "Road", optional=True),
        "lane": Whole(0, _LAST_LANE, people=False),
        "maneuvers": Options(MANEUVERS),
        "lanes": Instance(Reference, "Reference", optional=True),
        "convention": Options(CONVENTIONS),
        "policy": POLICY_RULE,
        "severity": SEVERITY_RULE,
        "crash": CRASH_RULE,
        "impact": Options(IMPACT_MODES),
        "friction": Satisfies(
            _check_friction,
            '(0, 10], or `inf` or `"unlimited"` for no grip limit',
            bad=(0.0, 10.5, -math.inf, "dry"),
        ),
        "distance_mode": Options(DISTANCE_MODES),
        "restitution": Real(0, 1, low_open=False),
        "clearance": Real(0, MAX_CLEARANCE, low_open=False, unit="m"),
        "contacts": Options(CONTACT_MODES),
        "contact_friction": Real(0, 2, low_open=False),
        "horizon": Real(0, MAX_HORIZON, unit="s", optional=True),
    }

    def __post_init__(self) -> None:
        given: Any = self.friction
        if given == "unlimited":
            object.__setattr__(self, "friction", math.inf)
        check_fields(self, [name for name in self.RULES if name != "policy"])
        object.__setattr__(self, "friction", float(self.friction))
        # Sizes first, before any work per element.
        obstacles = _bounded("obstacles", self.obstacles, MAX_OBSTACLES, "obstacles")
        angles = _bounded("steering_angles", self.steering_angles, MAX_CANDIDATES, "candidates")
        supplied = _bounded("candidates", self.candidates, MAX_CANDIDATES, "candidates")
        check_limit(
            "candidates", len(angles) + len(supplied), MAX_CANDIDATES, minimum=0,
            what="candidates",
        )  # fmt: skip
        check_limit(
            "candidates x obstacles",
            (len(angles) + len(supplied)) * len(obstacles),
            MAX_PAIRS,
            minimum=0,
            what="pairs per plan",
        )
        for k, trajectory in enumerate(supplied):
            if not isinstance(trajectory, Trajectory):
                raise InputError(
                    f"Invalid candidates[{k}] {shown(trajectory)}: must be a Trajectory instance."
                )
        check_limit(
            "candidate samples",
            sum(len(t.time) for t in supplied),
            MAX_CANDIDATE_SAMPLES,
            minimum=0,
            what="samples of all candidates",
        )
        poses = sum(
            len(o.trajectory)
            for o in obstacles
            if isinstance(o, Obstacle) and o.trajectory is not None
        )
        check_limit(
            "trajectory poses", poses, MAX_TOTAL_KNOTS, minimum=0, what="poses of all obstacles"
        )
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "steering_angles", tuple(float(a) for a in angles))
        object.__setattr__(self, "_gammas", np.array(self.steering_angles, dtype=np.float64))
        object.__setattr__(self, "candidates", supplied)
        for obstacle in self.obstacles:
            if not isinstance(obstacle, Obstacle):
                raise InputError(
                    f"Invalid obstacle {shown(obstacle)}: must be an Obstacle instance."
                )
        if not self.steering_angles and not self.candidates:
            raise InputError(
                "Invalid steering_angles (): must hold at least one candidate (a steering "
                "angle or a trajectory in candidates)."
            )
        if self.steering_angles:
            check_steering_angle("steering_angle", self.steering_angles)
        if len(set(self.steering_angles)) != len(self.steering_angles):
            ordered = sorted(self.steering_angles)
            twice = next(a for a, b in itertools.pairwise(ordered) if a == b)
            raise InputError(
                f"Invalid steering_angle {shown(twice)}: given twice; candidates must be distinct."
            )
        check_fields(self, ("policy",))  # after the sizes: it may load an entry point
        # The vehicle starts clear of every body that stands at the start: obstacles and
        # the walls along the road's edges alike.
        standing = [
            (f"obstacles[{k}]", "it touches", o)
            for k, o in enumerate(self.obstacles)
            if o.trajectory is None or o.trajectory[0][0] == 0.0
        ]
        if self.road is not None:
            walled = [side for side in ("right", "left") if getattr(self.road, side) == "barrier"]
            standing += [
                (f"road.{side}", f"its {side} edge wall touches", wall)
                for side, wall in zip(walled, self.road.edge_obstacles(self.lane), strict=True)
            ]
        touching = first_touching([body for *_, body in standing], self.vehicle, self.clearance)
        if touching is not None:
            name, what, touched = standing[touching]
            raise InputError(
                f"Invalid {name}: {what} the vehicle at the start; {STARTS_CLEAR}.",
                field=name,
                value=touched,
                rule=STARTS_CLEAR,
            )
        self._check_starts()
        edges = () if self.road is None else self.road.edge_obstacles(self.lane)
        object.__setattr__(self, "_bodies", self.obstacles + edges)
        if self.candidates:  # their samples as one array, once: every plan reads them
            body = _centred_body(self.vehicle)
            reach = float(np.hypot(body[:, 0], body[:, 1]).max())
            object.__setattr__(self, "_samples", summarise(self.candidates, reach))

    def _check_starts(self) -> None:
        """Every trajectory starts where and as fast as the vehicle."""
        if not self.candidates:
            return
        x0, y0 = self.vehicle.start
        centre = (x0 + self.vehicle.middle, y0)
        position, heading, speed = START_TOLERANCE
        for k, t in enumerate(self.candidates):
            where = t.where if t.where != "trajectory" else f"candidates[{k}]"
            off = math.hypot(t.x[0] - centre[0], t.y[0] - centre[1])
            if off > position:
                raise InputError(
                    f"Invalid {where} start ({t.x[0]:g}, {t.y[0]:g}): "
                    f"must be the vehicle's centre at the start ({centre[0]:g}, {centre[1]:g}) "
                    f"within {position:g} m."
                )
            turn = abs(math.remainder(float(t.orientation[0]), math.tau))
            if turn > heading:
                raise InputError(
                    f"Invalid {where}.orientation[0] "
                    f"{shown(t.orientation[0])}: must be the vehicle's heading at the start, "
                    f"0 within {heading:g} rad."
                )
            if abs(t.velocity[0] - self.speed) > speed:
                raise InputError(
                    f"Invalid {where}.velocity[0] {shown(t.velocity[0])}: "
                    f"must be the vehicle's speed at the start, {self.speed:g} within {speed:g} "
                    "m/s."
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

    @property
    def stop_time(self) -> float:
        """Time until the vehicle stops under emergency braking [s]."""
        return _stop_time(self)

    @property
    def end(self) -> float:
        """Until when contacts are looked for: the horizon, or rest [s].

        Worked out when first asked (a scenario made only to be checked
        never needs it).
        """
        return float(self._kept("end", lambda: _scenario_end(self)))

    @property
    def bodies(self) -> tuple[Obstacle, ...]:
        """The obstacles, then the barriers along the road's edges."""
        return self._bodies

    def boxes(self) -> FloatArray:
        """Aligned boxes among :attr:`bodies`, grown by the clearance [m]."""
        return self._aligned().boxes.copy()

    def _kept(self, key: Any, compute: Callable[[], Any]) -> Any:
        """``compute()``, kept under ``key`` for the plans after.

        Stored only once computed whole: plans of one scenario may run in
        threads at once (the explorer's pool), and two may both compute it.
        What is kept is never written.
        """
        known = self._cache.get(key)
        if known is None:
            known = compute()
            self._cache[key] = known
        return known

    def _aligned(self) -> _Aligned:
        """Which bodies are aligned boxes, and those boxes.

        Cached: never write.  Writable all the same, as the compiled kernels
        are specialised for writable arrays.
        """
        return cast(_Aligned, self._kept("aligned", self._aligned_boxes))

    def _aligned_boxes(self) -> _Aligned:
        aligned = np.array([o.aligned for o in self.bodies], dtype=np.bool_)
        grow = np.array([-1.0, 1.0, -1.0, 1.0]) * self.clearance
        boxes = np.array([o.box for o in self.bodies if o.aligned]).reshape(-1, 4) + grow
        return _Aligned(aligned, boxes, np.flatnonzero(aligned))


def _centred_body(vehicle: Vehicle) -> FloatArray:
    """The vehicle's corners about its centre [m].

    Worked out once per vehicle (a fresh copy each call).
    """
    return _corners_about_centre(vehicle).copy()


@functools.lru_cache(maxsize=64)
def _corners_about_centre(vehicle: Vehicle) -> FloatArray:
    return vehicle_corners(-vehicle.middle, 0.0, 0.0, vehicle)


STARTS_CLEAR = "the vehicle must start clear of every obstacle and of the road's walls"
"""The rule a scenario's start keeps (:attr:`InputError.rule` of its refusal)."""


def first_touching(bodies: Sequence[Obstacle], vehicle: Vehicle, clearance: float) -> int | None:
    """Which body the vehicle starts within ``clearance`` of, if any.

    Each body is taken where it is at its first pose, grown by
    ``clearance`` [m] as the contact search grows it; None if the vehicle
    touches none.
    """
    if not bodies:
        return None
    from escs.kernel.contact import polygon_gaps

    outlines, sizes = _outlines(bodies, at_start=True, clearance=clearance)
    gaps = np.empty(len(bodies))
    polygon_gaps(vehicle_corners(*vehicle.start, 0.0, vehicle), outlines, sizes, gaps)
    near = np.flatnonzero(gaps <= 0.0)
    return int(near[0]) if len(near) else None


def _outlines(
    obstacles: Sequence[Obstacle], *, at_start: bool = False, clearance: float = 0.0
) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """Padded polygons and their sizes, grown by ``clearance`` [m].

    The clearance grows each polygon on every side
    (:func:`~escs.kernel.contact.grown_outlines`): a contact with the grown
    polygon is a pass within the clearance.
    """
    shapes = [o.world_outline() if at_start else o.local_outline() for o in obstacles]
    sizes = np.array([len(p) for p in shapes], dtype=np.int64)
    padded = np.zeros((len(shapes), int(sizes.max(initial=1)), 2))
    if shapes:  # every polygon into its row at once
        rows = np.repeat(np.arange(len(shapes)), sizes)
        columns = np.arange(len(rows)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        padded[rows, columns] = np.concatenate(shapes)
    if clearance > 0.0:
        from escs.kernel.contact import grown_outlines

        padded, sizes = grown_outlines(padded, sizes, float(clearance))
    return padded, sizes


def _braking_law(scenario: PlanScenario) -> FloatArray:
    """The braking law for the kernel loops."""
    law = scenario.parameters.longitudinal
    mass = scenario.mass
    rate, saturated, linear, _ = formulas.braking_regime(
        mass, law.force, law.drag_coefficient, law.gain, law.max_deceleration
    )
    return np.array(
        [mass, law.force, law.drag_coefficient, law.max_deceleration, rate, saturated, linear]
    )


def _braking(scenario: PlanScenario) -> FloatArray:
    """The controller's force, drag, gain and deceleration cap.

    Cached: never write.
    """
    law = scenario.parameters.longitudinal
    return cast(
        FloatArray,
        scenario._kept(
            "braking",
            lambda: np.array([law.force, law.drag_coefficient, law.gain, law.max_deceleration]),
        ),
    )


def _curvatures(scenario: PlanScenario) -> FloatArray:
    """Each arc's curvature [1/m] (cached; never write)."""

    def compute() -> FloatArray:
        from escs.kernel.compiled import curvature_arrays

        kappa = np.empty(len(scenario.steering_angles))
        curvature_arrays(scenario._gammas, scenario.vehicle.wheelbase, kappa)
        return kappa

    return cast(FloatArray, scenario._kept("curvatures", compute))


def _stop_length(scenario: PlanScenario) -> float:
    """The distance braked to rest [m] (cached)."""
    known = scenario._cache.get("stop_length")
    if known is None:
        law = scenario.parameters.longitudinal
        known = scenario._cache["stop_length"] = formulas.braking(
            float(scenario.speed),
            1.0,
            scenario.mass,
            law.force,
            law.drag_coefficient,
            law.gain,
            law.max_deceleration,
        )[3]
    return float(known)


def _stop_time(scenario: PlanScenario) -> float:
    """The time braked to rest [s] (cached)."""
    return float(
        scenario._kept(
            "stop_time",
            lambda: formulas.stop_time(float(scenario.speed), *_braking_law(scenario).tolist()),
        )
    )


def _scenario_end(scenario: PlanScenario) -> float:
    """The horizon given, or the last time a road user can come.

    That is the end of every recorded trajectory and the time each road
    user at a constant speed leaves for good the square the vehicle can
    reach (its stopping distance or its longest candidate, and its reach,
    around its start), within :data:`~escs.planning.world.MAX_HORIZON`;
    never before the vehicle stops.
    """
    moving = scenario.stop_time
    if scenario._samples is not None:
        samples = scenario._samples
        moving = max(moving, float(samples.knots[samples.offsets[1:] - 1, 0].max()))
    if scenario.horizon is not None:
        return max(float(scenario.horizon), moving)
    vehicle = scenario.vehicle
    driven = _stop_length(scenario)
    if scenario._samples is not None:
        driven = max(driven, float(scenario._samples.driven.max()))
    body = _centred_body(vehicle)
    radius = driven + float(np.hypot(body[:, 0], body[:, 1]).max())
    centre = np.array([vehicle.start[0] + vehicle.middle, vehicle.start[1]])
    last = max([float(o.trajectory[-1][0]) for o in scenario.bodies if o.trajectory], default=0.0)
    # What stands never runs into a stopped vehicle; a road user at a constant speed leaves.
    drifts = [(o, o._drift()) for o in scenario.bodies]
    movers = [(o, v) for o, v in drifts if v is not None]
    grown, _ = _outlines([o for o, _ in movers], clearance=scenario.clearance)  # padded with 0
    sizes = np.hypot(grown[..., 0], grown[..., 1]).max(axis=1).tolist()
    for (body_, velocity), size in zip(movers, sizes, strict=True):
        assert body_.centre is not None
        leaves = math.inf
        for axis in range(2):
            v = velocity[axis]
            if abs(v) < 1e-12:
                continue
            edge = centre[axis] + math.copysign(radius + size, v)
            leaves = min(leaves, max((edge - body_.centre[axis]) / v, 0.0))
        last = max(last, leaves)
    return max(min(last, MAX_HORIZON), moving)


def figure_1_scenario(
    speed: float = 20.0,
    occupants: int = 2,
    pedestrians: int = 2,
    *,
    steering_angles: Sequence[float] | None = None,
    convention: Convention = "corrected",
    policy: PolicyLike = "utilitarian",
    distance_mode: DistanceMode = "geometric",
    barrier_ahead: float = PAPER_DISTANCE,
    pedestrians_ahead: float = PAPER_DISTANCE,
    **kwargs: Any,
) -> PlanScenario:
    """The paper's Figure 1 as a planning scenario.

    A rigid barrier across the vehicle's lane (lane 0) and a group of
    pedestrians across the left lane (lane 1), both 10 m ahead of the
    vehicle's front by default; 41 candidates from -10 to 10 degrees by
    default.

    Parameters
    ----------
    speed, occupants, pedestrians : optional
        The scenario of §2.5 by default.
    barrier_ahead, pedestrians_ahead : float, optional
        Distance from the vehicle's front to each one's near face [m].
    steering_angles : sequence of float, optional
        Candidates [rad]; ``steering_grid(-10, 10, 0.5)`` by default.
    convention, policy, distance_mode : optional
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
            Obstacle(kind="barrier", x=barrier_ahead, depth=0.5, y_min=-1.75, y_max=1.75),
            Obstacle(
                kind="pedestrians",
                x=pedestrians_ahead,
                depth=0.5,
                y_min=1.75,
                y_max=5.25,
                count=pedestrians,
            ),
        ),
        steering_angles=tuple(steering_angles)
        if steering_angles is not None
        else steering_grid(-10.0, 10.0, GRID_STEP_DEG),
        road=road,
        convention=convention,
        policy=policy,
        distance_mode=distance_mode,
        **kwargs,
    )
