"""CommonRoad scenarios: read, plan, write the solution.

Needs the optional extra ``commonroad`` (commonroad-io and the drivability
checker in versions that work together; see docs/roads.md).  The ego
vehicle starts from a planning problem's initial state, or from a recorded
vehicle at a time step; every other obstacle becomes an
:class:`~escs.planning.planner.Obstacle` of its class, moving along its
recorded trajectory, and the boundary of the drivable area (the union of
the lanelets) a chain of ``road_boundary`` segments.

The planner works in the vehicle's frame (x forward, origin at the front
bumper's centre at the start); :class:`RoadScenario` keeps the transform
back to the scenario's frame, in which trajectories and contact points are
reported.  A state's ``position`` is the centre of the vehicle's rectangle,
as the drivability checker takes it.

Uncertain positions (a shape or an interval instead of a point, and
set-based predictions) are made conservative: the convex hull of such an
obstacle's occupancy at each step stands there until the next step.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._validation import InputError
from escs.parameters import PAPER, PAPER_VEHICLE
from escs.planning.planner import Obstacle, Plan, PlanScenario, steering_grid

__all__ = [
    "MAX_COMMONROAD_BYTES",
    "OBSTACLE_TYPES",
    "RoadScenario",
    "checker_first_steps",
    "checker_obstacles",
    "load_commonroad",
    "synthetic_scenario",
    "trajectories",
    "write_solution",
]

FloatArray = npt.NDArray[np.float64]

OBSTACLE_TYPES: dict[str, str] = {
    "car": "car",
    "taxi": "car",
    "priorityVehicle": "car",
    "parkedVehicle": "car",
    "truck": "truck",
    "bus": "bus",
    "train": "train",
    "bicycle": "bicycle",
    "motorcycle": "motorcycle",
    "pedestrian": "pedestrians",
    "constructionZone": "barrier",
    "building": "barrier",
    "pillar": "barrier",
    "median_strip": "barrier",
    "roadBoundary": "road_boundary",
    "unknown": "unknown",
}
"""CommonRoad obstacle types (their values) and the classes they map to.

A type missing here maps to ``"unknown"``: the worst case of a rigid body and
a person (docs/roads.md).
"""

MAX_COMMONROAD_BYTES = 64 << 20
"""Largest CommonRoad file read [bytes]."""

_CIRCLE_SIDES = 16
_SEAM = 0.05  # half the widest gap between lanelets closed [m]
_REACH_MARGIN = 10.0  # road boundary kept this far beyond what the vehicle can reach [m]


def _commonroad() -> Any:
    """Import commonroad-io quietly, or say which extra to install."""
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings(
                "ignore", "Call to deprecated create function", DeprecationWarning
            )
            import commonroad.common.file_reader as reader
    except ImportError:
        raise InputError(
            "Invalid request: reading CommonRoad scenarios needs the extra 'commonroad' "
            "(pip install 'ethical-steering[commonroad]')."
        ) from None
    return reader


@dataclass(frozen=True, slots=True, kw_only=True)
class RoadScenario:
    """A CommonRoad scenario made ready to plan.

    Attributes
    ----------
    scenario : PlanScenario
        The scenario in the vehicle's frame.
    source : str
        The file name.
    dt : float
        The scenario's time step [s].
    start_step : int
        Time step of the start.
    end_time : float
        End of the recording (the moving obstacles') after the start; ``inf``
        if nothing moves [s].
    origin : tuple of float
        The vehicle's centre ``(x, y)`` and heading at the start, in the
        scenario's frame [m, m, rad].
    planning_problem : int or None
        Id of the planning problem used (or the first, for a solution).
    ego : int or None
        Id of the recorded vehicle the ESCS drives, if one.
    lanelets : tuple of numpy.ndarray
        Each lanelet's polygon in the scenario's frame [m].
    commonroad : object
        The commonroad-io ``Scenario`` it came from.
    """

    scenario: PlanScenario
    source: str
    dt: float
    start_step: int
    end_time: float
    origin: tuple[float, float, float]
    planning_problem: int | None
    ego: int | None
    lanelets: tuple[FloatArray, ...]
    commonroad: Any

    def to_world(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Points of the vehicle's frame in the scenario's frame [m]."""
        cx, cy, heading = self.origin
        # The vehicle's centre sits length / 2 behind the frame's origin.
        u = np.asarray(x, dtype=np.float64) + self.scenario.vehicle.length / 2
        v = np.asarray(y, dtype=np.float64)
        c, s = math.cos(heading), math.sin(heading)
        return cx + c * u - s * v, cy + s * u + c * v


def _to_frame(points: FloatArray, origin: tuple[float, float, float], length: float) -> FloatArray:
    """Points of the scenario's frame in the vehicle's frame [m]."""
    cx, cy, heading = origin
    c, s = math.cos(heading), math.sin(heading)
    dx, dy = points[..., 0] - cx, points[..., 1] - cy
    return np.stack([c * dx + s * dy - length / 2, -s * dx + c * dy], axis=-1)


def _vertices(shape: Any) -> FloatArray:
    """World vertices of a commonroad-io shape."""
    name = type(shape).__name__
    if name == "ShapeGroup":
        return np.concatenate([_vertices(part) for part in shape.shapes])
    if name == "Circle":
        k = np.arange(_CIRCLE_SIDES) * 2 * math.pi / _CIRCLE_SIDES
        r = shape.radius / math.cos(math.pi / _CIRCLE_SIDES)  # circumscribed
        return np.stack([shape.center[0] + r * np.cos(k), shape.center[1] + r * np.sin(k)], -1)
    return np.asarray(shape.vertices, dtype=np.float64)[:, :2]


def _kind(obstacle: Any) -> str:
    return OBSTACLE_TYPES.get(obstacle.obstacle_type.value, "unknown")


def _recorded(obstacle: Any) -> tuple[int, int]:
    """First and last time step of an obstacle's recording."""
    first = int(obstacle.initial_state.time_step)
    prediction = getattr(obstacle, "prediction", None)
    last = first
    if prediction is not None:
        last = int(prediction.final_time_step)
    return first, last


def _gone(obstacle: Any, start: int) -> bool:
    """Whether a recorded obstacle has left before the start step.

    One with no prediction stands for ever if static, and is recorded at its
    first step only if dynamic.
    """
    first, last = _recorded(obstacle)
    if getattr(obstacle, "prediction", None) is None:
        return obstacle.obstacle_role.value != "static" and first < start
    return last < start


def _states(obstacle: Any) -> list[Any]:
    """The initial state and the predicted ones, in time."""
    states = [obstacle.initial_state]
    trajectory = getattr(getattr(obstacle, "prediction", None), "trajectory", None)
    if trajectory is not None:
        states += list(trajectory.state_list)
    return states


def _exact(state: Any) -> bool:
    position = getattr(state, "position", None)
    orientation = getattr(state, "orientation", None)
    return isinstance(position, np.ndarray) and isinstance(orientation, int | float)


def _obstacle(
    obstacle: Any, origin: tuple[float, float, float], length: float, start: int, dt: float
) -> Obstacle | None:
    """One CommonRoad obstacle in the vehicle's frame."""
    first, last = _recorded(obstacle)
    kind = _kind(obstacle)
    label = int(obstacle.obstacle_id)
    people = 1 if kind == "pedestrians" else None
    standing = getattr(obstacle, "prediction", None) is None and first <= start
    if obstacle.obstacle_role.value == "static" or standing:
        occupancy = obstacle.occupancy_at_time(first)
        shape = occupancy.shape
        if type(shape).__name__ == "Rectangle":  # its heading tells the impact areas apart
            centre = _to_frame(np.asarray(shape.center, dtype=np.float64), origin, length)
            return Obstacle(
                kind=kind,  # type: ignore[arg-type]
                centre=(float(centre[0]), float(centre[1])),
                heading=float(shape.orientation) - origin[2],
                length=float(shape.length),
                width=float(shape.width),
                label=label,
                count=people,
            )
        corners = _to_frame(_vertices(shape), origin, length)
        return Obstacle(
            kind=kind,  # type: ignore[arg-type]
            outline=tuple(map(tuple, corners)),
            label=label,
            count=people,
        )
    if last < start:
        return None
    shape = obstacle.obstacle_shape
    states = [s for s in _states(obstacle) if int(s.time_step) >= start]
    followed = getattr(obstacle.prediction, "trajectory", None) is not None
    if followed and type(shape).__name__ == "Rectangle" and all(_exact(s) for s in states):
        poses = []
        for state in states:
            centre = _to_frame(np.asarray(state.position, dtype=np.float64), origin, length)
            poses.append(
                (
                    (int(state.time_step) - start) * dt,
                    float(centre[0]),
                    float(centre[1]),
                    float(state.orientation) - origin[2],
                )
            )
        if len(poses) == 1:
            poses.append((poses[0][0] + dt, *poses[0][1:]))  # there for one step
        return Obstacle(
            kind=kind,  # type: ignore[arg-type]
            trajectory=tuple(poses),
            length=float(shape.length),
            width=float(shape.width),
            label=label,
            count=people,
        )
    return None  # uncertain or not a rectangle: see _occupancies


def _occupancies(
    obstacle: Any, origin: tuple[float, float, float], length: float, start: int, dt: float
) -> list[Obstacle]:
    """An obstacle by its occupancy at each step.

    For uncertain positions, set-based predictions and shapes other than a
    rectangle: the convex hull of the occupancy of step ``k`` stands from
    ``k`` to ``k + 1``; it encloses every place the file allows at step ``k``.
    """
    first, last = _recorded(obstacle)
    prediction = getattr(obstacle, "prediction", None)
    if prediction is not None and hasattr(prediction, "occupancy_set"):
        steps = sorted({first, *(int(o.time_step) for o in prediction.occupancy_set)})
    else:
        steps = list(range(first, last + 1))
    kind = _kind(obstacle)
    people = 1 if kind == "pedestrians" else None
    parts = []
    for step in steps:
        if step < start:
            continue
        occupancy = obstacle.occupancy_at_time(step)
        if occupancy is None:
            continue
        corners = _to_frame(_vertices(occupancy.shape), origin, length)
        centre = corners.mean(axis=0)
        t = (step - start) * dt
        parts.append(
            Obstacle(
                kind=kind,  # type: ignore[arg-type]
                outline=tuple(map(tuple, corners - centre)),
                trajectory=((t, *centre.tolist(), 0.0), (t + dt, *centre.tolist(), 0.0)),
                label=int(obstacle.obstacle_id),
                count=people,
            )
        )
    return parts


def _boundary(
    lanelets: list[FloatArray], origin: tuple[float, float, float], length: float, reach: float
) -> list[Obstacle]:
    """Segments of the drivable area's boundary within reach."""
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    # Adjacent lanelets leave gaps of rounding between them: close those under 10 cm, and
    # drop holes smaller than a square metre, so that only the true edge remains.
    grown = unary_union([Polygon(p).buffer(_SEAM) for p in lanelets if len(p) >= 3])
    area = grown.buffer(-_SEAM)
    parts = list(getattr(area, "geoms", [area]))
    segments = []
    cx, cy, _ = origin
    for part in parts:
        holes = [ring for ring in part.interiors if Polygon(ring).area >= 1.0]
        for ring in [part.exterior, *holes]:
            ring = ring.simplify(0.01)
            points = np.asarray(ring.coords)
            for a, b in itertools.pairwise(points):
                # Distance of the segment from the start, to keep what is reachable.
                d = b - a
                t = np.clip(np.dot([cx, cy] - a, d) / max(float(np.dot(d, d)), 1e-12), 0, 1)
                if np.hypot(*(a + t * d - [cx, cy])) > reach:
                    continue
                ends = _to_frame(np.array([a, b]), origin, length)
                if np.allclose(ends[0], ends[1]):
                    continue
                segments.append(
                    Obstacle(kind="road_boundary", outline=(tuple(ends[0]), tuple(ends[1])))
                )
    return segments


def load_commonroad(
    path: str | Path,
    *,
    planning_problem: int | None = None,
    ego: int | None = None,
    at: int | None = None,
    options: Mapping[str, Any] | None = None,
) -> RoadScenario:
    """Read a CommonRoad scenario and put the ESCS into it.

    Parameters
    ----------
    path : str or pathlib.Path
        The CommonRoad XML file.
    planning_problem : int, optional
        Id of the planning problem whose initial state starts the vehicle;
        the first by default.
    ego : int, optional
        Instead, the id of a recorded dynamic obstacle the ESCS drives from
        step ``at``; it leaves the obstacles.
    at : int, optional
        Time step at which to take over ``ego`` (its first by default).
    options : mapping, optional
        Further :class:`~escs.planning.planner.PlanScenario` fields
        (``occupants``, ``steering_angles``, ``policy``, ``convention``,
        ``severity``, ``impact``, ``friction``, ...) and ``length``, ``width``
        for the vehicle.

    Returns
    -------
    RoadScenario
        The scenario, ready for :func:`~escs.planning.planner.plan`.

    Raises
    ------
    ValueError
        If the file is not a CommonRoad scenario, the planning problem or the
        obstacle does not exist, the step is outside its recording, or the
        vehicle does not move; the message names the file, the element and
        the rule.
    """
    reader = _commonroad()
    file = Path(path)
    name = file.name
    if not file.is_file():
        raise InputError(f"Invalid scenario {str(path)!r}: no such file.")
    byte_count = file.stat().st_size
    if byte_count > MAX_COMMONROAD_BYTES:
        raise InputError(
            f"Invalid scenario {name}: {byte_count:,} bytes; must be <= {MAX_COMMONROAD_BYTES:,} "
            "(the documented limit)."
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # e.g. scenario ids that do not parse
            commonroad, problems = reader.CommonRoadFileReader(str(file)).open()
    except Exception as error:
        text = str(error).replace(str(file), name)
        reason = text.splitlines()[0][:200] if text else type(error).__name__
        raise InputError(
            f"Invalid scenario {name}: not a CommonRoad scenario ({reason})."
        ) from None
    dt = float(commonroad.dt)
    problem_ids = sorted(problems.planning_problem_dict) if problems is not None else []
    options = dict(options or {})
    size = {
        key: options.pop(key) for key in ("length", "width", "front_overhang") if key in options
    }
    vehicle = replace(PAPER_VEHICLE, **size) if size else PAPER_VEHICLE
    chosen_problem: int | None = None
    if ego is not None:
        if planning_problem is not None:
            raise InputError(
                f"Invalid planning problem {planning_problem} with ego {ego} in {name}: give "
                "one of them."
            )
        ids = sorted(int(o.obstacle_id) for o in commonroad.dynamic_obstacles)
        if ego not in ids:
            shown_ids = ", ".join(map(str, ids[:12])) + (" ..." if len(ids) > 12 else "")
            raise InputError(
                f"Invalid ego {ego} in {name}: no dynamic obstacle has that id "
                f"(dynamic obstacles: {shown_ids or 'none'})."
            )
        recorded = commonroad.obstacle_by_id(ego)
        first, last = _recorded(recorded)
        step = first if at is None else at
        if not first <= step <= last:
            raise InputError(
                f"Invalid at {step} in {name}: obstacle {ego} is recorded from step {first} to "
                f"{last}."
            )
        state = recorded.state_at_time(step)
        if not _exact(state):
            raise InputError(
                f"Invalid ego {ego} in {name}: its position at step {step} is uncertain; the "
                "ESCS needs a point and a heading."
            )
        shape = recorded.obstacle_shape
        if type(shape).__name__ == "Rectangle" and not size:
            length = max(float(shape.length), vehicle.wheelbase + vehicle.front_overhang)
            vehicle = replace(vehicle, length=length, width=float(shape.width))
        start_state = state
        chosen_problem = problem_ids[0] if problem_ids else None
    else:
        if at is not None:
            raise InputError(f"Invalid at {at} in {name}: --at goes with --ego.")
        if not problem_ids:
            raise InputError(
                f"Invalid scenario {name}: it has no planning problem; give --ego OBSTACLE_ID "
                "--at STEP to drive a recorded vehicle."
            )
        chosen_problem = problem_ids[0] if planning_problem is None else planning_problem
        if chosen_problem not in problem_ids:
            raise InputError(
                f"Invalid planning problem {chosen_problem} in {name}: the file has "
                f"{', '.join(map(str, problem_ids))}."
            )
        start_state = problems.planning_problem_dict[chosen_problem].initial_state
        step = int(start_state.time_step) if not hasattr(start_state.time_step, "start") else 0
        if not _exact(start_state):
            raise InputError(
                f"Invalid planning problem {chosen_problem} in {name}: its initial position is "
                "uncertain; the ESCS needs a point and a heading."
            )
    speed = float(getattr(start_state, "velocity", 0.0) or 0.0)
    if not 0.0 < speed <= PAPER.longitudinal.max_speed:
        raise InputError(
            f"Invalid velocity {speed!r} of the vehicle at step {step} in {name}: must be > 0 "
            f"and <= {PAPER.longitudinal.max_speed:g} [m/s]."
        )
    origin = (
        float(start_state.position[0]),
        float(start_state.position[1]),
        float(start_state.orientation),
    )
    obstacles = []
    ends: list[int] = []
    for recorded in commonroad.obstacles:
        if ego is not None and int(recorded.obstacle_id) == ego:
            continue
        if _gone(recorded, step):
            continue
        item = _obstacle(recorded, origin, vehicle.length, step, dt)
        parts = (
            [item]
            if item is not None
            else _occupancies(recorded, origin, vehicle.length, step, dt)
        )
        obstacles.extend(parts)
        if parts and getattr(recorded, "prediction", None) is not None:
            ends.append(_recorded(recorded)[1])
    lanelets = tuple(
        np.asarray(lanelet.polygon.vertices, dtype=np.float64)
        for lanelet in commonroad.lanelet_network.lanelets
    )
    parameters = replace(PAPER, vehicle=vehicle)
    draft = PlanScenario(
        speed=speed,
        occupants=int(options.get("occupants", 1)),
        obstacles=(),
        steering_angles=(0.0,),
        road=None,
        parameters=parameters,
    )
    reach = draft.stop_time * speed + vehicle.length + _REACH_MARGIN
    boundary = _boundary(list(lanelets), origin, vehicle.length, reach) if lanelets else []
    # A boundary segment the vehicle already touches (it starts partly off the map) is dropped.
    boundary = [b for b in boundary if not _touches_at_start(b, draft)]
    fields: dict[str, Any] = {
        "name": f"{commonroad.scenario_id}",
        "steering_angles": steering_grid(-10.0, 10.0, 0.25),
        **options,
    }
    fields.setdefault("occupants", 1)
    try:
        scenario = PlanScenario(
            speed=speed,
            obstacles=tuple(obstacles + boundary),
            road=None,
            parameters=parameters,
            **fields,
        )
    except InputError as error:
        message = str(error)
        if "touches the vehicle at the start" in message:
            index = int(message.split("[", 1)[1].split("]", 1)[0])
            label = (obstacles + boundary)[index].label
            raise InputError(
                f"Invalid ego start in {name}: obstacle {label} already touches the vehicle at "
                f"step {step}; the ESCS starts clear of every obstacle."
            ) from None
        raise InputError(f"{message} ({name})") from None
    return RoadScenario(
        scenario=scenario,
        source=name,
        dt=dt,
        start_step=step,
        end_time=(max(ends) - step) * dt if ends else math.inf,
        origin=origin,
        planning_problem=chosen_problem,
        ego=ego,
        lanelets=lanelets,
        commonroad=commonroad,
    )


def _touches_at_start(segment: Obstacle, draft: PlanScenario) -> bool:
    try:
        replace(draft, obstacles=(segment,))
    except InputError:
        return True
    return False


def trajectories(road: RoadScenario, result: Plan) -> list[dict[str, list[float]]]:
    """Every candidate's motion in the scenario's frame.

    :meth:`~escs.planning.planner.Plan.motions` at the scenario's time step
    from the start until the vehicle stops or the recording ends, as if
    nothing were hit: ``time`` [s] from the start, the centre's ``x``, ``y``
    [m], ``orientation`` [rad] and ``velocity`` [m/s].
    """
    out = []
    for motion in result.motions(road.dt, road.end_time + 1e-9):
        x, y = road.to_world(motion["x"], motion["y"])
        out.append(
            {
                **motion,
                "x": x.tolist(),
                "y": y.tolist(),
                "orientation": (np.asarray(motion["orientation"]) + road.origin[2]).tolist(),
            }
        )
    return out


def write_solution(road: RoadScenario, result: Plan, path: str | Path) -> Path:
    """Write the chosen trajectory as a CommonRoad solution file.

    A kinematic single-track (KS) trajectory of the chosen candidate, for the
    planning problem used (or the file's first); written to a temporary
    name and renamed.

    Raises
    ------
    ValueError
        If the scenario has no planning problem to solve.
    """
    _commonroad()
    from commonroad.common.solution import (
        CommonRoadSolutionWriter,
        CostFunction,
        PlanningProblemSolution,
        Solution,
        VehicleModel,
        VehicleType,
    )
    from commonroad.scenario.state import KSState
    from commonroad.scenario.trajectory import Trajectory

    from escs._io import write_text

    if road.planning_problem is None:
        raise InputError(
            f"Invalid write-solution for {road.source}: the scenario has no planning problem "
            "to solve."
        )
    chosen = trajectories(road, result)[result.chosen]
    angle = result.chosen_candidate.steering_angle
    states = [
        KSState(
            time_step=road.start_step + k,
            position=np.array([x, y]),
            orientation=h,
            velocity=v,
            steering_angle=angle,
        )
        for k, (x, y, h, v) in enumerate(
            zip(chosen["x"], chosen["y"], chosen["orientation"], chosen["velocity"], strict=True)
        )
    ]
    solution = Solution(
        road.commonroad.scenario_id,
        [
            PlanningProblemSolution(
                planning_problem_id=road.planning_problem,
                vehicle_model=VehicleModel.KS,
                vehicle_type=VehicleType.BMW_320i,
                cost_function=CostFunction.SM1,
                trajectory=Trajectory(initial_time_step=road.start_step, state_list=states),
            )
        ],
    )
    target = Path(path)
    write_text(target, CommonRoadSolutionWriter(solution).dump(), field="write-solution")
    return target


def synthetic_scenario(
    path: str | Path, *, moving: int = 20, seed: int = 0, speed: float = 20.0
) -> Path:
    """Write a CommonRoad scenario of a straight road full of traffic.

    Three 3.5 m lanes 300 m long; a planning problem at ``speed`` in the
    middle lane; ``moving`` road users (cars, trucks, bicycles, motorcycles,
    pedestrians) on constant-velocity trajectories of 6 s at 0.1 s steps,
    placed at random ahead of the vehicle and clear of it; one parked car.
    Written with commonroad-io's own writer, for tests and ``escs bench``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    _commonroad()
    from commonroad.common.file_writer import CommonRoadFileWriter, OverwriteExistingFile
    from commonroad.common.util import Interval
    from commonroad.geometry.shape import Rectangle
    from commonroad.planning.goal import GoalRegion
    from commonroad.planning.planning_problem import PlanningProblem, PlanningProblemSet
    from commonroad.prediction.prediction import TrajectoryPrediction
    from commonroad.scenario.lanelet import Lanelet, LaneletNetwork, LaneletType
    from commonroad.scenario.obstacle import DynamicObstacle, ObstacleType, StaticObstacle
    from commonroad.scenario.scenario import Location, Scenario, ScenarioID
    from commonroad.scenario.state import CustomState, InitialState, KSState
    from commonroad.scenario.trajectory import Trajectory

    rng = np.random.default_rng(seed)
    dt, steps = 0.1, 60
    scenario = Scenario(
        dt=dt,
        scenario_id=ScenarioID(
            country_id="ZAM", map_name="Escs", map_id=1, configuration_id=seed + 1,
            obstacle_behavior="T", prediction_id=1,
        ),
    )  # fmt: skip
    xs = np.linspace(-50.0, 250.0, 31)
    lanes = []
    for k in range(3):
        right, left = -5.25 + 3.5 * k, -1.75 + 3.5 * k
        lanes.append(
            Lanelet(
                left_vertices=np.c_[xs, np.full_like(xs, left)],
                center_vertices=np.c_[xs, np.full_like(xs, 0.5 * (left + right))],
                right_vertices=np.c_[xs, np.full_like(xs, right)],
                lanelet_id=100 + k,
                adjacent_left=101 + k if k < 2 else None,
                adjacent_left_same_direction=True if k < 2 else None,
                adjacent_right=99 + k if k > 0 else None,
                adjacent_right_same_direction=True if k > 0 else None,
                lanelet_type={LaneletType.URBAN},
            )
        )
    scenario.add_objects(LaneletNetwork.create_from_lanelet_list(lanes))
    kinds = [
        (ObstacleType.CAR, 4.5, 1.8, (5.0, 15.0)),
        (ObstacleType.TRUCK, 10.0, 2.5, (5.0, 12.0)),
        (ObstacleType.BICYCLE, 1.8, 0.6, (3.0, 7.0)),
        (ObstacleType.MOTORCYCLE, 2.2, 0.8, (5.0, 15.0)),
        (ObstacleType.PEDESTRIAN, 0.6, 0.6, (0.8, 1.8)),
    ]
    placed = 0
    while placed < moving:
        kind, length, width, speeds = kinds[int(rng.integers(len(kinds)))]
        x0, y0 = float(rng.uniform(8.0, 60.0)), float(rng.uniform(-6.0, 6.0))
        if abs(y0) < 2.5 and x0 < 12.0:
            continue  # keep the start clear
        heading = float(rng.choice([0.0, math.pi, rng.uniform(-math.pi, math.pi)]))
        v = float(rng.uniform(*speeds))
        shape = Rectangle(length=length, width=width)

        def at(k: int, x0: float = x0, y0: float = y0, h: float = heading, v: float = v) -> Any:
            return np.array([x0 + v * math.cos(h) * k * dt, y0 + v * math.sin(h) * k * dt])

        states = [
            KSState(time_step=k, position=at(k), orientation=heading, velocity=v,
                    steering_angle=0.0)
            for k in range(1, steps + 1)
        ]  # fmt: skip
        scenario.add_objects(
            DynamicObstacle(
                obstacle_id=scenario.generate_object_id(),
                obstacle_type=kind,
                obstacle_shape=shape,
                initial_state=InitialState(
                    time_step=0, position=at(0), orientation=heading, velocity=v,
                    acceleration=0.0, yaw_rate=0.0, slip_angle=0.0,
                ),
                prediction=TrajectoryPrediction(Trajectory(1, states), shape),
            )
        )  # fmt: skip
        placed += 1
    scenario.add_objects(
        StaticObstacle(
            scenario.generate_object_id(),
            ObstacleType.PARKED_VEHICLE,
            Rectangle(length=4.5, width=1.8),
            InitialState(
                time_step=0, position=np.array([45.0, -3.5]), orientation=0.05, velocity=0.0,
                acceleration=0.0, yaw_rate=0.0, slip_angle=0.0,
            ),
        )
    )  # fmt: skip
    start = InitialState(
        time_step=0, position=np.array([0.0, 0.0]), orientation=0.0, velocity=speed,
        acceleration=0.0, yaw_rate=0.0, slip_angle=0.0,
    )  # fmt: skip
    goal = GoalRegion(
        [CustomState(time_step=Interval(30, 60), position=Rectangle(20.0, 3.5,
                     center=np.array([150.0, 0.0])), velocity=Interval(0.0, 30.0))]
    )  # fmt: skip
    problems = PlanningProblemSet([PlanningProblem(scenario.generate_object_id(), start, goal)])
    target = Path(path)
    partial = target.with_name(f".{target.name}.partial.xml")
    CommonRoadFileWriter(
        scenario, problems, author="escs", affiliation="escs", source="escs synthetic",
        tags=set(), location=Location(),
    ).write_to_file(str(partial), OverwriteExistingFile.ALWAYS)  # fmt: skip
    partial.replace(target)
    return target


def checker_first_steps(
    road: RoadScenario, result: Plan, *, prepared: Any = None
) -> npt.NDArray[np.int64]:
    """The drivability checker's verdict on every candidate.

    Each candidate's :func:`trajectories` becomes a time-variant rectangle of
    the vehicle's size (``pycrcc.OBBTrajectoryBatch``), queried against the
    scenario's dynamic and static obstacles (not the road boundary) by
    ``trajectory_queries`` -- the peer escs is tested against.

    Parameters
    ----------
    road, result
        The scenario and its plan.
    prepared : object, optional
        What :func:`checker_obstacles` returned, to time the queries alone.

    Returns
    -------
    numpy.ndarray of int
        First colliding time step of each candidate (absolute), -1 if none.
    """
    import commonroad_dc.pycrcc as pycrcc
    from commonroad_dc.collision.trajectory_queries import trajectory_queries

    dynamic, statics = prepared if prepared is not None else checker_obstacles(road)
    paths = trajectories(road, result)
    steps = len(paths[0]["time"])
    rows = np.empty((len(paths), 3 * steps))
    for i, p in enumerate(paths):
        rows[i, 0::3], rows[i, 1::3], rows[i, 2::3] = p["x"], p["y"], p["orientation"]
    vehicle = result.scenario.vehicle
    tvos = pycrcc.OBBTrajectoryBatch(
        np.ascontiguousarray(rows),
        np.full(len(paths), road.start_step, dtype=np.int32),
        vehicle.length / 2,
        vehicle.width / 2,
    ).to_tvobstacle()
    first = np.full(len(paths), -1, dtype=np.int64)
    if dynamic:
        first = np.array(
            trajectory_queries.trajectories_collision_dynamic_obstacles(tvos, dynamic),
            dtype=np.int64,
        )
    if statics is not None:
        hit = np.array(
            trajectory_queries.trajectories_collision_static_obstacles(tvos, statics),
            dtype=np.int64,
        )
        first = np.where((first < 0) | ((hit >= 0) & (hit < first)), hit, first)
    return first


def checker_obstacles(road: RoadScenario) -> tuple[list[Any], Any]:
    """The drivability checker's objects of the obstacles.

    Returns the dynamic ones (a list) and the static ones (a
    ``pycrcc.ShapeGroup``, or None); the driven vehicle is left out.
    """
    import commonroad_dc.pycrcc as pycrcc
    from commonroad_dc.collision.collision_detection.pycrcc_collision_dispatch import (
        create_collision_object,
    )

    others = [o for o in road.commonroad.obstacles if o.obstacle_id != road.ego]
    dynamic = [create_collision_object(o) for o in others if o.obstacle_role.value == "dynamic"]
    statics = [o for o in others if o.obstacle_role.value == "static"]
    group = None
    if statics:
        group = pycrcc.ShapeGroup()
        for o in statics:
            group.add_shape(create_collision_object(o))
    return dynamic, group
