"""What a CommonRoad file records, as escs plans with it.

A :class:`Recording` holds the parts of a CommonRoad scenario that a
situation is made of: the time step, the lanelets' polygons, every
obstacle's shape, states and occupancies, and each planning problem's
initial state.  Two readers make one, and one consumer
(:mod:`escs.planning.commonroad`) takes either:

- :func:`read_xml` reads an XML file of the formats 2018b and 2020a into these
  records, from the tree of ElementTree's own builder (the parser
  commonroad-io uses), which the check of the file's bytes builds as it
  passes.  It reads
  only what commonroad-io would read into the same values, and declines
  (returns None) any file with something else in the elements it reads:
  an uncertain state, a trailer's wheelbase, a point with a ``z``, states
  of a trajectory with different fields, ids given twice, a shape that
  commonroad-io would refuse.
- :func:`from_commonroad` takes the objects commonroad-io made, for a file
  :func:`read_xml` declines (and so for a protobuf file, once it is XML).

Both give the values commonroad-io gives, bit for bit: numbers are parsed by
``float`` and ``int`` as it parses them; a polygon's vertices are closed and
clockwise as its ``Polygon`` keeps them (the same GEOS call, made for every
polygon at once); a shape moved to a state is its ``rotate_translate_local``
(:func:`moved`); a rectangle's vertices are its own transform's
(:func:`vertices`).  The tests hold the two readers to each other on every
shipped file and on generated ones.

Needs the optional extra ``commonroad``; the caller has checked the bytes
first (:class:`escs.planning.commonroad._Survey`: no document type, no
entities, every number finite and bounded, the sizes within their limits).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar
from xml.etree import ElementTree

import numpy as np
import numpy.typing as npt

from escs._validation import InputError

FloatArray = npt.NDArray[np.float64]

_Number = TypeVar("_Number", int, float)

Time = int | tuple[int, int]
"""A time step, or the first and last of an interval of them."""


@dataclass(frozen=True, slots=True)
class Rectangle:
    """A rectangle: length, width, centre [m], orientation [rad]."""

    length: float
    width: float
    center: tuple[float, float]
    orientation: float


@dataclass(frozen=True, slots=True)
class Circle:
    """A circle: its radius and centre [m]."""

    radius: float
    center: tuple[float, float]


@dataclass(frozen=True, slots=True, eq=False)
class Polygon:
    """A polygon's vertices, closed and clockwise, (N, 2) [m].

    ``points`` are the points as the file gives them (None where
    commonroad-io made the polygon): what a rotation turns about.
    """

    vertices: FloatArray
    points: FloatArray | None = field(default=None, repr=False)


@dataclass(frozen=True, slots=True)
class Group:
    """Shapes taken together."""

    shapes: tuple[Shape, ...]


Shape = Rectangle | Circle | Polygon | Group


@dataclass(frozen=True, slots=True)
class State:
    """A recorded state.

    ``time`` its time step; ``position`` its point ``(x, y)`` [m], None
    where it is a shape (uncertain); ``orientation`` [rad], None where it
    is an interval or missing; ``velocity`` [m/s], an interval
    ``(start, end)`` or None where missing.
    """

    time: Time
    position: tuple[float, float] | None
    orientation: float | None
    velocity: float | tuple[float, float] | None

    @property
    def exact(self) -> bool:
        """Whether it is a point with a heading."""
        return self.position is not None and self.orientation is not None


@dataclass(frozen=True, slots=True)
class Occupancy:
    """Where a road user may be at a step or over steps."""

    time: Time
    shape: Shape


@dataclass(frozen=True, slots=True, eq=False)
class Recorded:
    """One obstacle of the file.

    Attributes
    ----------
    label : int
        Its id.
    role : str
        ``static``, ``dynamic``, ``environment`` or ``phantom``.
    type : str or None
        Its CommonRoad obstacle type (``car``, ``pedestrian``...); None for
        a phantom obstacle.
    shape : Shape or None
        Its shape about its reference point (None for a phantom one).
    initial : State or None
        Its initial state.
    trajectory : tuple of State or None
        Its trajectory's states, in the file's order.
    occupancies : tuple of Occupancy or None
        Its set-based prediction; or its trajectory's occupancy at each
        state, where commonroad-io made them (None: each is the shape
        :func:`moved` to its state, every state being exact).
    start : Shape or None
        Its occupancy at its initial state (static and dynamic ones).
    refusal : str or None
        Why commonroad-io cannot give its trajectory's occupancies, where
        it cannot (a situation that needs them is refused, naming it).
    """

    label: int
    role: str
    type: str | None
    shape: Shape | None
    initial: State | None
    trajectory: tuple[State, ...] | None
    occupancies: tuple[Occupancy, ...] | None
    start: Shape | None
    refusal: str | None = None

    @property
    def predicted(self) -> bool:
        """Whether it has a prediction (a trajectory or occupancies)."""
        return self.trajectory is not None or self.occupancies is not None

    def occupancy(self, index: int) -> Shape:
        """Its prediction's occupancy ``index`` (a state's, or a set's).

        Raises
        ------
        InputError
            If commonroad-io cannot give them (:attr:`refusal`).
        """
        if self.refusal is not None:
            raise InputError(f"Invalid occupancies: {self.refusal}.")
        if self.occupancies is not None:
            return self.occupancies[index].shape
        assert self.trajectory is not None
        assert self.shape is not None
        return moved(self.shape, self.trajectory[index])


@dataclass(frozen=True, slots=True, eq=False)
class Recording:
    """The parts of a CommonRoad scenario a situation is made of.

    Attributes
    ----------
    name : str
        The scenario id, as commonroad-io writes it.
    dt : float
        The time step [s].
    lanelets : tuple of numpy.ndarray
        Each lanelet's polygon, closed and clockwise (N, 2) [m].
    obstacles : tuple of Recorded
        The obstacles in commonroad-io's order: static, dynamic, phantom,
        environment, each in the file's order.
    problems : dict
        Each planning problem's initial state, by id, in the file's order.
    """

    name: str
    dt: float
    lanelets: tuple[FloatArray, ...]
    obstacles: tuple[Recorded, ...]
    problems: dict[int, State]


# --- shapes, as commonroad-io computes them -----------------------------------------------


def vertices(shape: Shape) -> FloatArray:
    """A shape's vertices in the file's frame, (N, 2) [m].

    A rectangle's as commonroad-io computes them (its corners, closed, by
    its own transform); a circle's as the 16-gon about it (circumscribed);
    a group's, one after the other.
    """
    if isinstance(shape, Polygon):
        return np.asarray(shape.vertices, dtype=np.float64)[:, :2]
    if isinstance(shape, Rectangle):
        from commonroad.geometry.transform import rotate_translate

        half_length, half_width = 0.5 * shape.length, 0.5 * shape.width
        corners = np.array(
            [
                [-half_length, -half_width],
                [-half_length, +half_width],
                [+half_length, +half_width],
                [+half_length, -half_width],
                [-half_length, -half_width],
            ]
        )
        placed = rotate_translate(corners, np.array(shape.center), shape.orientation)
        return np.asarray(placed, dtype=np.float64)[:, :2]
    if isinstance(shape, Circle):
        k = np.arange(CIRCLE_SIDES) * 2 * math.pi / CIRCLE_SIDES
        r = shape.radius / math.cos(math.pi / CIRCLE_SIDES)  # circumscribed
        x, y = shape.center
        return np.stack([x + r * np.cos(k), y + r * np.sin(k)], -1)
    return np.concatenate([vertices(part) for part in shape.shapes])


CIRCLE_SIDES = 16
"""Sides of the polygon that stands for a circle."""


def moved(shape: Shape, state: State) -> Shape:
    """A shape turned and moved to an exact state.

    commonroad-io's ``rotate_translate_local``: a rectangle's and a
    circle's centre moved, a rectangle's orientation turned (kept within
    [-2 pi, 2 pi] as commonroad-io keeps it), a polygon turned about its
    centroid by shapely, then moved.
    """
    assert state.position is not None
    assert state.orientation is not None
    x, y = state.position
    if isinstance(shape, Rectangle):
        from commonroad.common.util import make_valid_orientation

        cx, cy = shape.center
        turned = make_valid_orientation(shape.orientation + state.orientation)
        return Rectangle(shape.length, shape.width, (cx + x, cy + y), turned)
    if isinstance(shape, Circle):
        cx, cy = shape.center
        return Circle(shape.radius, (cx + x, cy + y))
    if isinstance(shape, Polygon):
        from commonroad.geometry.shape import Polygon as CommonRoadPolygon

        assert shape.points is not None  # read_xml's: commonroad-io's have their occupancies
        turned = CommonRoadPolygon(shape.points).rotate_translate_local(
            np.array([x, y]), state.orientation
        )
        return Polygon(np.asarray(turned.vertices), np.asarray(turned.vertices))
    if not _within_a_turn(state.orientation):
        raise ValueError("commonroad-io turns a shape group within a turn only")
    return Group(tuple(moved(part, state) for part in shape.shapes))


def clockwise(rings: Sequence[FloatArray]) -> list[FloatArray]:
    """Each ring closed and clockwise, as commonroad-io keeps it.

    commonroad-io makes a shapely polygon of the points and keeps the
    exterior of ``orient(polygon, sign=-1)``; here the same GEOS function
    orients every ring at once.

    Raises
    ------
    ValueError
        For a ring shapely refuses (fewer than three points), or if this
        GEOS (< 3.12) leaves orienting to shapely's Python.
    """
    import shapely

    if not rings:
        return []
    if shapely.geos_version < (3, 12, 0):
        raise ValueError("GEOS < 3.12: shapely orients polygons in Python")
    sizes = [len(ring) for ring in rings]
    owners = np.repeat(np.arange(len(rings)), sizes)
    made = shapely.polygons(shapely.linearrings(np.concatenate(rings), indices=owners))
    exteriors = shapely.get_exterior_ring(shapely.orient_polygons(made, exterior_cw=True))
    points, index = shapely.get_coordinates(exteriors, return_index=True)
    ends = np.cumsum(np.bincount(index, minlength=len(rings)))
    return list(np.split(points, ends[:-1]))


# --- the XML reader ------------------------------------------------------------------------


class _Declined(Exception):
    """Something commonroad-io reads its own way: it reads the file."""


def _text(node: ElementTree.Element | None) -> str:
    if node is None or node.text is None:
        raise _Declined("a missing value")
    return node.text


def _point(node: ElementTree.Element) -> tuple[float, float]:
    if node.find("z") is not None:
        raise _Declined("a point with z")
    return float(_text(node.find("x"))), float(_text(node.find("y")))


def _coordinates(node: ElementTree.Element | None) -> list[str]:
    """The texts of the points of a bound or a polygon: x, y, x, y...

    Each point an ``<x>`` and a ``<y>``, in that order and nothing else
    (else declined).
    """
    if node is None:
        raise _Declined("no points")
    points = node.findall("point")
    children = [child for point in points for child in point]
    if [child.tag for child in children] != ["x", "y"] * len(points):
        raise _Declined("a point that is not an x and a y")
    return [child.text or "" for child in children]  # "" is no number: declined


def _points(node: ElementTree.Element | None) -> FloatArray:
    """The points of a bound or a polygon, (N, 2) [m]."""
    values = list(map(float, _coordinates(node)))
    return np.array(values, dtype=np.float64).reshape(-1, 2)


def _exact_or_interval(
    node: ElementTree.Element | None, number: Callable[[str], _Number]
) -> _Number | tuple[_Number, _Number]:
    """An ``<exact>`` number, or an interval's start and end."""
    if node is None:
        raise _Declined("no value")
    exact = node.find("exact")
    if exact is not None:
        return number(_text(exact))
    start, end = node.find("intervalStart"), node.find("intervalEnd")
    if start is None or end is None:
        raise _Declined("a value neither exact nor an interval")
    low, high = number(_text(start)), number(_text(end))
    if not low <= high:
        raise _Declined("an interval that ends before it starts")  # commonroad-io asserts
    return low, high


def _time(node: ElementTree.Element | None) -> Time:
    return _exact_or_interval(node, int)


def _value(node: ElementTree.Element) -> float | tuple[float, float]:
    return _exact_or_interval(node, float)


class _Shapes:
    """The shapes of one file; its polygons oriented at once."""

    def __init__(self) -> None:
        self.polygons: list[Polygon] = []
        self.texts: list[str] = []  # every polygon's coordinates, one after the other
        self.sizes: list[int] = []  # each polygon's points

    def shape(self, node: ElementTree.Element | None) -> Shape:
        """A <shape>: its one shape, or a group of them."""
        if node is None:
            raise _Declined("no shape")
        parts = [self.single(child) for child in node]
        if not parts:
            raise _Declined("an empty shape")
        return parts[0] if len(parts) == 1 else Group(tuple(parts))

    def single(self, node: ElementTree.Element) -> Shape:
        tag = node.tag
        if tag == "rectangle":
            length = float(_text(node.find("length")))
            width = float(_text(node.find("width")))
            turn = node.find("orientation")
            orientation = float(_text(turn)) if turn is not None else 0.0
            centre = node.find("center")
            center = _point(centre) if centre is not None else (0.0, 0.0)
            # What commonroad-io's Rectangle asserts.
            if not (length > 0.0 and width > 0.0 and _within_a_turn(orientation)):
                raise _Declined("a rectangle commonroad-io refuses")
            return Rectangle(length, width, center, orientation)
        if tag == "circle":
            radius = float(_text(node.find("radius")))
            centre = node.find("center")
            if not radius > 0.0:
                raise _Declined("a circle commonroad-io refuses")
            return Circle(radius, _point(centre) if centre is not None else (0.0, 0.0))
        if tag == "polygon":
            texts = _coordinates(node)
            self.texts.extend(texts)
            self.sizes.append(len(texts) // 2)
            polygon = Polygon(_NO_POINTS, _NO_POINTS)  # its points once every polygon is read
            self.polygons.append(polygon)
            return polygon
        raise _Declined(f"a shape <{tag}>")

    def orient(self, rings: Sequence[FloatArray]) -> list[FloatArray]:
        """``rings`` and every polygon read, closed and clockwise at once.

        The polygons get their vertices (set once, before any record leaves
        the reader); the rings come back.
        """
        values = np.array(list(map(float, self.texts)), dtype=np.float64).reshape(-1, 2)
        points = np.split(values, np.cumsum(self.sizes)[:-1]) if self.sizes else []
        oriented = clockwise([*rings, *points])
        for polygon, read, turned in zip(
            self.polygons, points, oriented[len(rings) :], strict=True
        ):
            object.__setattr__(polygon, "points", read)
            object.__setattr__(polygon, "vertices", turned)
        return oriented[: len(rings)]


_TWO_PI = 2 * math.pi


def _within_a_turn(angle: float) -> bool:
    """Whether an angle is within [-2 pi, 2 pi] [rad].

    The range commonroad-io asserts of a rectangle's orientation, and
    within which it turns a shape group.
    """
    return -_TWO_PI <= angle <= _TWO_PI


_NO_POINTS = np.zeros((0, 2))


_PLACE = frozenset({"position", "orientation", "time", "velocity"})  # read here
_INITIAL_VALUES = ("acceleration", "yawRate", "slipAngle")  # the rest of InitialState's fields


def _state(node: ElementTree.Element | None, initial: bool) -> State:
    """A state whose point and orientation are exact.

    An initial state takes commonroad-io's default velocity, 0, where it has
    none (it fills its fields in the order time, position, orientation,
    velocity and stops at the first one missing: one without the first
    three is left to commonroad-io).  Every other field commonroad-io reads
    (all of a trajectory's state, the rest of an initial state's) must be a
    value, exact or an interval, as it requires.
    """
    if node is None:
        raise _Declined("no state")
    found = {child.tag: child for child in reversed(node)}  # each tag's first, as find
    if not initial and (len(found) != len(node) or not all(map(_read_alike, found))):
        raise _Declined("a state's field commonroad-io may not read")
    position = found.get("position")
    orientation = found.get("orientation")
    time = found.get("time")
    if position is None or orientation is None or time is None:
        raise _Declined("a state without a point, an orientation or a time")
    point = position.find("point")
    if point is None:
        raise _Declined("an uncertain position")
    turn = _value(orientation)
    if isinstance(turn, tuple):
        raise _Declined("an uncertain orientation")
    for name in _INITIAL_VALUES if initial else found.keys() - _PLACE:
        if name in found:
            _value(found[name])  # commonroad-io reads it: it must be a value
    velocity = found.get("velocity")
    return State(
        time=_time(time),
        position=_point(point),
        orientation=turn,
        velocity=_value(velocity) if velocity is not None else (0.0 if initial else None),
    )


_ROUND_TRIPS: dict[str, bool] = {}


def _read_alike(tag: str) -> bool:
    """Whether commonroad-io reads a trajectory state's field ``tag``.

    It reads a state's fields into its class's attributes, or, for a state
    of no class, into attributes named after each tag, found again by the
    tag each name gives back, and stops at the first it cannot find: every
    tag must come back as itself (``curvatureRate`` comes back as
    ``curvatureChange``), and not name one of the state's own properties
    (``attributes``), which it cannot set.  Each tag asked once.
    """
    known = _ROUND_TRIPS.get(tag)
    if known is None:
        from commonroad.common.reader.file_reader_xml import StateFactory
        from commonroad.scenario.state import CustomState

        name = StateFactory._map_to_prop(tag) if isinstance(tag, str) else ""
        known = _ROUND_TRIPS[tag] = (
            bool(name)
            and StateFactory._map_to_xml_prop(name) == tag
            # A state of no class takes its fields by setattr: not on a property of its own.
            and not isinstance(getattr(CustomState, name, None), property)
        )
    return known


def _trajectory(node: ElementTree.Element) -> tuple[State, ...]:
    states = node.findall("state")
    if not states:
        raise _Declined("an empty trajectory")
    fields = {tuple(sorted({child.tag for child in state})) for state in states}
    if len(fields) != 1:
        raise _Declined("states of different fields")  # commonroad-io asserts one set
    read = tuple(_state(state, initial=False) for state in states)
    if any(isinstance(state.time, tuple) or state.time < 0 for state in read):
        raise _Declined("a trajectory's time interval")
    return read


def _occupancies(node: ElementTree.Element, shapes: _Shapes) -> tuple[Occupancy, ...]:
    found = node.findall("occupancy")
    if not found:
        raise _Declined("an empty occupancy set")
    return tuple(
        Occupancy(time=_time(each.find("time")), shape=shapes.shape(each.find("shape")))
        for each in found
    )


def _obstacle(
    node: ElementTree.Element, role: str, shapes: _Shapes, types: frozenset[str]
) -> Recorded:
    """One obstacle of the file (its start occupancy comes later)."""
    label = int(_attribute(node, "id"))
    if node.find("wheelbase") is not None:
        raise _Declined("a trailer's wheelbase")
    if role == "phantom":
        occupancy_set = node.find("occupancySet")
        return Recorded(
            label=label,
            role=role,
            type=None,
            shape=None,
            initial=None,
            trajectory=None,
            occupancies=_occupancies(occupancy_set, shapes) if occupancy_set is not None else None,
            start=None,
        )
    kind = node.find("type")
    if kind is None or kind.text not in types:
        raise _Declined("an obstacle type commonroad-io refuses")
    shape = shapes.shape(node.find("shape"))
    if role == "environment":
        return Recorded(label, role, kind.text, shape, None, None, None, None)
    initial = _state(node.find("initialState"), initial=True)
    trajectory = occupancies = None
    trajectory_node = node.find("trajectory")
    if role == "dynamic" and trajectory_node is not None:
        trajectory = _trajectory(trajectory_node)
    elif role == "dynamic" and (occupancy_set := node.find("occupancySet")) is not None:
        occupancies = _occupancies(occupancy_set, shapes)
    return Recorded(label, role, kind.text, shape, initial, trajectory, occupancies, None)


def _attribute(node: ElementTree.Element, name: str) -> str:
    value = node.get(name)
    if value is None:
        raise _Declined(f"no {name}")
    return value


_OBSTACLES_2020A = {
    "staticObstacle": "static",
    "dynamicObstacle": "dynamic",
    "phantomObstacle": "phantom",
    "environmentObstacle": "environment",
}
_ORDER = ("static", "dynamic", "phantom", "environment")  # commonroad-io's Scenario.obstacles
_NO_NESTED_IDS = frozenset({"lanelet", "obstacle", *_OBSTACLES_2020A})  # their parts have none


def read_xml(root: ElementTree.Element, name_of: Callable[[str, str], str]) -> Recording | None:
    """A CommonRoad XML file's records, or None (commonroad-io's).

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The file's root element, as ElementTree parses it (the survey that
        checked it builds it: see the module's docstring).
    name_of : callable
        The scenario id as commonroad-io writes it, of the file's
        ``benchmarkID`` and format.

    Returns
    -------
    Recording or None
        None if the file holds something this reader leaves to commonroad-io
        (the module's docstring), or that commonroad-io would refuse.
    """
    try:
        return _read_xml(root, name_of)
    except Exception:  # whatever it cannot read, commonroad-io reads
        return None


def _read_xml(root: ElementTree.Element, name_of: Callable[[str, str], str]) -> Recording:
    from commonroad.scenario.obstacle import ObstacleType

    types = frozenset(kind.value for kind in ObstacleType)
    version = str(root.get("commonRoadVersion"))
    if version not in ("2018b", "2020a"):
        raise _Declined(f"format {version}")
    dt = float(_attribute(root, "timeStepSize"))
    name = name_of(_attribute(root, "benchmarkID"), version)
    shapes = _Shapes()
    bounds: list[FloatArray] = []
    found: dict[str, list[Recorded]] = {role: [] for role in _ORDER}
    problems: dict[int, State] = {}
    ids: list[int] = []
    for node in root:
        tag = node.tag
        if tag == "planningProblem":
            label = int(_attribute(node, "id"))
            if label in problems or label < 0:
                raise _Declined("a planning problem's id given twice, or below 0")
            problems[label] = _state(node.find("initialState"), initial=True)
            continue
        if (ident := node.get("id")) is not None:
            ids.append(int(ident))  # commonroad-io's ids are whole numbers
        if tag not in _NO_NESTED_IDS:  # an intersection's incomings have ids of the scenario's
            ids.extend(
                int(str(e.get("id"))) for e in node.iter() if e is not node and "id" in e.attrib
            )
        if tag == "lanelet":
            if int(_attribute(node, "id")) < 0:
                raise _Declined("a lanelet's id below 0")  # commonroad-io asserts
            left, right = _points(node.find("leftBound")), _points(node.find("rightBound"))
            if len(left) != len(right) or len(left) < 2:
                raise _Declined("a lanelet's bounds")
            bounds.append(np.concatenate((right, np.flip(left, 0))))  # as Lanelet.polygon
        elif tag == "obstacle" and version == "2018b":
            role = _text(node.find("role"))
            if role not in ("static", "dynamic"):
                raise _Declined(f"a role {role}")
            found[role].append(_obstacle(node, role, shapes, types))
        elif tag in _OBSTACLES_2020A and version == "2020a":
            role = _OBSTACLES_2020A[tag]
            found[role].append(_obstacle(node, role, shapes, types))
    if len(set(ids)) != len(ids):
        raise _Declined("an id given twice")  # commonroad-io refuses a scenario's id twice
    lanelets = tuple(shapes.orient(bounds))
    obstacles = tuple(_started(obstacle) for role in _ORDER for obstacle in found[role])
    return Recording(name=name, dt=dt, lanelets=lanelets, obstacles=obstacles, problems=problems)


def _started(obstacle: Recorded) -> Recorded:
    """An obstacle with its occupancy at its initial state.

    And, for a shape other than a rectangle, its trajectory's occupancies,
    which commonroad-io computes as it reads (and refuses where it cannot).
    """
    if obstacle.initial is None or obstacle.shape is None:
        return obstacle
    occupancies = obstacle.occupancies
    if obstacle.trajectory is not None and not isinstance(obstacle.shape, Rectangle):
        shape = obstacle.shape
        occupancies = tuple(Occupancy(s.time, moved(shape, s)) for s in obstacle.trajectory)
    return replace(
        obstacle, occupancies=occupancies, start=moved(obstacle.shape, obstacle.initial)
    )


# --- from commonroad-io's objects ----------------------------------------------------------


def from_commonroad(scenario: Any, problems: Any) -> Recording:
    """The records of a scenario commonroad-io read.

    Parameters
    ----------
    scenario : commonroad.scenario.scenario.Scenario
        The scenario.
    problems : commonroad.planning.planning_problem.PlanningProblemSet or None
        Its planning problems.
    """
    found = problems.planning_problem_dict if problems is not None else {}
    return Recording(
        name=f"{scenario.scenario_id}",
        dt=float(scenario.dt),
        lanelets=tuple(
            np.asarray(lanelet.polygon.vertices, dtype=np.float64)
            for lanelet in scenario.lanelet_network.lanelets
        ),
        obstacles=tuple(_recorded(obstacle) for obstacle in scenario.obstacles),
        problems={int(k): _state_of(problem.initial_state) for k, problem in found.items()},
    )


def _shape_of(shape: Any) -> Shape:
    kind = type(shape).__name__
    if kind == "Rectangle":
        x, y = (float(v) for v in shape.center[:2])
        return Rectangle(float(shape.length), float(shape.width), (x, y), float(shape.orientation))
    if kind == "Circle":
        x, y = (float(v) for v in shape.center[:2])
        return Circle(float(shape.radius), (x, y))
    if kind == "ShapeGroup":
        return Group(tuple(_shape_of(part) for part in shape.shapes))
    return Polygon(np.asarray(shape.vertices, dtype=np.float64))


def _time_of(time_step: Any) -> Time:
    if hasattr(time_step, "start"):
        return int(time_step.start), int(time_step.end)
    return int(time_step)


def _state_of(state: Any) -> State:
    position = getattr(state, "position", None)
    orientation = getattr(state, "orientation", None)
    velocity: Any = getattr(state, "velocity", None)
    speed: float | tuple[float, float] | None = None
    if hasattr(velocity, "start"):
        speed = float(velocity.start), float(velocity.end)
    elif velocity is not None:
        speed = float(velocity)
    return State(
        time=_time_of(state.time_step),
        position=(float(position[0]), float(position[1]))
        if isinstance(position, np.ndarray)
        else None,
        orientation=float(orientation) if isinstance(orientation, int | float) else None,
        velocity=speed,
    )


def _recorded(obstacle: Any) -> Recorded:
    role = str(obstacle.obstacle_role.value).lower()
    kind = getattr(obstacle, "obstacle_type", None)  # a phantom obstacle has none
    shape = getattr(obstacle, "obstacle_shape", None)
    initial = getattr(obstacle, "initial_state", None)
    prediction = getattr(obstacle, "prediction", None)
    trajectory = getattr(prediction, "trajectory", None)
    states = None if trajectory is None else tuple(_state_of(s) for s in trajectory.state_list)
    occupancies = refusal = None
    converted = None if shape is None else _shape_of(shape)
    # commonroad-io computes a trajectory's occupancies when first asked, and may fail: a
    # rectangle through exact states needs none (its track is read), the rest on use.
    if prediction is not None and not (
        isinstance(converted, Rectangle) and states is not None and all(s.exact for s in states)
    ):
        try:
            occupancies = tuple(
                Occupancy(_time_of(o.time_step), _shape_of(o.shape))
                for o in prediction.occupancy_set
            )
        except Exception as error:  # commonroad-io's own
            said = str(error).splitlines()[0][:200] if str(error).strip() else ""
            reason = said or type(error).__name__
            refusal = f"commonroad-io cannot place its shape at its states ({reason})"
    start = None
    if initial is not None and role in ("static", "dynamic"):
        time = _time_of(initial.time_step)  # an int: commonroad-io's default is 0.0
        at = time[0] if isinstance(time, tuple) else time
        start = _shape_of(obstacle.occupancy_at_time(at).shape)
    return Recorded(
        label=int(obstacle.obstacle_id),
        role=role,
        type=None if kind is None else str(kind.value),
        shape=converted,
        initial=None if initial is None else _state_of(initial),
        trajectory=states,
        occupancies=occupancies,
        start=start,
        refusal=refusal,
    )
