"""The world of a plan: a straight road and the bodies on it.

:class:`Road` (lanes, walls along its edges) and :class:`Obstacle` (a barrier,
a group of pedestrians, a car, a truck, a road boundary: standing boxes,
outlines, moving or recorded bodies), with the limits that bound them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Literal, NoReturn, cast, get_args

import numpy as np
import numpy.typing as npt

from escs._rules import Bound, Options, Real, Rules, Satisfies, Whole, check_fields
from escs._validation import (
    InputError,
    check_limit,
    check_range,
    check_text,
    shown,
)
from escs.kernel.formulas import SEVERITY_MODELS, SeverityModel, rotated
from escs.parameters import (
    PAPER_LANE_WIDTH,
    ROAD_USERS,
    RoadUserClass,
)

__all__ = [
    "CONTACT_FRICTION",
    "CONTACT_MODES",
    "DISTANCE_MODES",
    "EDGES",
    "IMPACT_MODES",
    "MAX_BODY_SPEED",
    "MAX_CONTACTS",
    "MAX_HEADING",
    "MAX_HORIZON",
    "MAX_KNOTS",
    "MAX_OUTLINE",
    "MAX_RUN_OUT_SAMPLES",
    "MAX_TOTAL_KNOTS",
    "OBSTACLE_KINDS",
    "SEVERITY_MODELS",
    "WORLD",
    "ContactMode",
    "DistanceMode",
    "Edge",
    "FloatArray",
    "ImpactMode",
    "Kind",
    "Obstacle",
    "Road",
    "SeverityModel",
]

WORLD = 10_000.0
"""Largest distance of an obstacle's edge from the vehicle's start, per axis [m]."""

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Kind = Literal[
    "barrier",
    "pedestrians",
    "car",
    "truck",
    "bus",
    "train",
    "motorcycle",
    "bicycle",
    "unknown",
    "road_boundary",
]
OBSTACLE_KINDS: tuple[Kind, ...] = get_args(Kind)
DistanceMode = Literal["geometric", "along_path"]
DISTANCE_MODES: tuple[DistanceMode, ...] = ("geometric", "along_path")
ImpactMode = Literal["oblique", "frontal"]
IMPACT_MODES: tuple[ImpactMode, ...] = ("oblique", "frontal")
ContactMode = Literal["all", "first"]
CONTACT_MODES: tuple[ContactMode, ...] = ("all", "first")
Edge = Literal["open", "barrier"]
EDGES: tuple[Edge, ...] = ("open", "barrier")
MAX_HEADING = 1e3
"""Largest magnitude of an obstacle's heading [rad] (about 159 turns)."""

MAX_KNOTS = 100_000
"""Most poses in one obstacle's trajectory."""
MAX_TOTAL_KNOTS = 1_000_000
"""Most poses of all the obstacles' trajectories of one plan (32 MB for the search)."""
MAX_OUTLINE = 64
"""Most vertices of one obstacle's outline."""
MAX_BODY_SPEED = 1000.0
"""Fastest an obstacle may move [m/s]."""
MAX_HORIZON = 600.0
"""Latest end of a scenario: contacts after it are not looked for [s]."""
MAX_CONTACTS = 16
"""Most contacts followed along one path; the motion after the last is not searched."""
RUN_OUT_STEP = 0.05
"""Time between the samples of the motion after an impact [s] (under 3 mm off at 1 g)."""
MAX_RUN_OUT_SAMPLES = (1_000, 2_000_000)
"""Most samples of one motion after an impact (longer slides get a longer step), and of
all the motions of one round of contacts (80 MB)."""
CONTACT_FRICTION = 0.6
"""Default friction between bodies in contact (the tangential impulse's bound)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Road:
    """A straight road of equal lanes, 0 at the right-hand edge.

    Parameters
    ----------
    lanes : int
        Number of lanes, >= 1.
    lane_width : float
        Width of each lane (§2.1: 3.5 m) [m].
    left, right : {"open", "barrier"}
        What lies beyond each edge: open ground (a path that leaves the road
        costs nothing) or a barrier along it, costed as one.
    """

    lanes: int = 2
    lane_width: float = PAPER_LANE_WIDTH
    left: Edge = "open"
    right: Edge = "open"

    RULES: ClassVar[Rules] = {
        "lanes": Whole(1, 100, people=False),
        "lane_width": Real(0, 100.0, unit="m"),
        "left": Options(EDGES),
        "right": Options(EDGES),
    }

    def __post_init__(self) -> None:
        check_fields(self)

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

    def edge_obstacles(self, vehicle_lane: int) -> tuple[Obstacle, ...]:
        """The barriers along the edges that have one, as obstacles."""
        lo, hi = self.edges(vehicle_lane)
        walls = []
        if self.right == "barrier":
            walls.append((lo - 0.5, lo))
        if self.left == "barrier":
            walls.append((hi, hi + 0.5))
        return tuple(
            Obstacle(kind="road_boundary", x=-WORLD / 2, depth=WORLD, y_min=a, y_max=b)
            for a, b in walls
        )


def _pairs(
    name: str, value: Any, width: int, limit: int, unit: str
) -> tuple[tuple[float, ...], ...]:
    """Rows of ``width`` finite numbers, at most ``limit`` of them."""
    return tuple(map(tuple, _rows(name, value, width, limit, unit).tolist()))


def _rows(name: str, value: Any, width: int, limit: int, unit: str) -> FloatArray:
    """:func:`_pairs` as a new array (the caller may change it)."""
    try:
        count = len(value)
    except TypeError:
        count = -1
    if count > limit:  # the size first, before any work per row
        check_limit(f"{name} length", count, limit, minimum=1, what="rows")
    try:
        rows = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        rows = None
    if rows is None or rows.ndim != 2 or rows.shape[1] != width:
        _pairs_slowly(name, value, width, limit)  # finds the row to name
        raise InputError(
            f"Invalid {name} {shown(value)}: must be a list of {width} numbers per row."
        )
    check_limit(f"{name} length", len(rows), limit, minimum=1, what="rows")
    bad = ~(np.abs(rows) <= WORLD)  # NaN too
    if bad.any():
        k, j = (int(i) for i in np.argwhere(bad)[0])
        check_range(f"{name}[{k}]", float(rows[k, j]), -WORLD, WORLD, unit)
    return rows if rows is not value else rows.copy()


def _pairs_slowly(name: str, value: Any, width: int, limit: int) -> None:
    """Raise for the first row that is not ``width`` numbers."""
    try:
        rows = tuple(tuple(float(v) for v in row) for row in value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(
            f"Invalid {name} {shown(value)}: must be a list of {width} numbers per row."
        ) from None
    check_limit(f"{name} length", len(rows), limit, minimum=1, what="rows")
    for k, row in enumerate(rows):
        if len(row) != width:
            raise InputError(f"Invalid {name}[{k}] {shown(list(row))}: must hold {width} numbers.")


def _convex_hull(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Counter-clockwise convex hull of ``points``.

    :func:`~escs.kernel.hulls.convex_hulls_of` of the one set.
    """
    from escs.kernel.hulls import convex_hulls_of

    hull, _ = convex_hulls_of(np.array(points, dtype=np.float64).reshape(-1, 2), [len(points)])
    return [(x, y) for x, y in hull.tolist()]


def _check_label(field: str, label: Any) -> None:
    if isinstance(label, bool) or not isinstance(label, str | int):
        raise InputError.of(field, label, "must be text or a whole number")
    if isinstance(label, str):
        check_text(field, label)
    elif not abs(label) < 2**63:
        raise InputError.of(field, label, "must be within +-2**63")


@dataclass(frozen=True, slots=True, kw_only=True)
class Obstacle:
    """A barrier, pedestrians or a road user, standing or moving.

    Give its place one way:

    * a box aligned with the road: ``x``, ``depth``, ``y_min``, ``y_max``;
    * a rectangle at a pose: ``centre``, ``heading`` (and ``length``,
      ``width``; the class's size by default), moving at ``speed`` along
      its heading from the start;
    * a rectangle following a ``trajectory`` of time-stamped poses of its
      centre, interpolated linearly; it is there only within them (with an
      ``outline``, that polygon about the poses' point instead);
    * a convex ``outline`` that stands still (a polygon's convex hull is
      used, which never misses a contact).

    Parameters
    ----------
    kind : str
        One of :data:`OBSTACLE_KINDS`; its defaults are
        :data:`~escs.parameters.ROAD_USERS` ``[kind]``.
    x : float, optional
        Distance from the vehicle's front at the start to the near face [m].
    depth : float
        Extent along the road, > 0 [m].
    y_min, y_max : float, optional
        Lateral extent, y = 0 on the vehicle's starting centreline, positive
        to the left [m].
    centre : tuple of float, optional
        Centre at the start ``(x, y)`` [m].
    heading : float
        Heading of the rectangle, from the road's direction, positive to the
        left [rad].
    length, width : float, optional
        Size of the rectangle [m].
    speed : float
        Speed along the heading, constant [m/s].
    trajectory : sequence of (t, x, y, heading), optional
        Poses of the centre at increasing times from the start [s, m, m, rad].
    outline : sequence of (x, y), optional
        Corners of a standing polygon [m].
    count : int, optional
        People at risk: pedestrians, occupants or riders; the class's by
        default (0 for a barrier).
    mass, stiffness : float, optional
        Overrides of the class's mass [kg] and stiffness [N/m]; a mass
        without a stiffness keeps the class's crush per impact speed
        (``sqrt(m / k)``), its stiffness scaled with the mass.
    label : str or int, optional
        Its name in the source (a CommonRoad obstacle id), shown in results.
    """

    kind: Kind
    x: float | None = None
    depth: float = 0.5
    y_min: float | None = None
    y_max: float | None = None
    centre: tuple[float, float] | None = None
    heading: float = 0.0
    length: float | None = None
    width: float | None = None
    speed: float = 0.0
    trajectory: tuple[tuple[float, float, float, float], ...] | None = None
    outline: tuple[tuple[float, float], ...] | None = None
    count: int | None = None
    mass: float | None = None
    stiffness: float | None = None
    label: str | int | None = None
    _local: FloatArray | None = field(default=None, init=False, repr=False, compare=False)
    _world: FloatArray | None = field(default=None, init=False, repr=False, compare=False)
    _poses: FloatArray | None = field(default=None, init=False, repr=False, compare=False)
    # Of a road user's occupancy (standing_pieces): the road user; None: a body of its own.
    # Not kept by dataclasses.replace.
    _group: str | int | None = field(default=None, init=False, repr=False, compare=False)

    RULES: ClassVar[Rules] = {
        "kind": Options(OBSTACLE_KINDS),
        "label": Satisfies(
            _check_label,
            "text of at most 256 characters, or a whole number within +-2**63",
            bad=(True, 1.5, "x" * 257, 2**63),
            optional=True,
        ),
        "x": Real(-WORLD, WORLD, low_open=False, unit="m", optional=True),
        "depth": Real(0, WORLD, unit="m"),
        "y_min": Real(-WORLD, WORLD, low_open=False, unit="m", optional=True),
        "y_max": (
            Real(-WORLD, WORLD, low_open=False, unit="m", optional=True),
            Real(Bound("y_min", lambda o: o.y_min, named=True), unit="m", optional=True),
        ),
        "heading": Real(-MAX_HEADING, MAX_HEADING, low_open=False, unit="rad"),
        "length": Real(0, 1000.0, unit="m", optional=True),
        "width": Real(0, 1000.0, unit="m", optional=True),
        "speed": Real(0, MAX_BODY_SPEED, low_open=False, unit="m/s"),
        "count": Whole(optional=True),
        "mass": Real(0, unit="kg", optional=True),
        "stiffness": Real(0, unit="N/m", optional=True),
    }

    def __post_init__(self) -> None:
        check_fields(self, [name for name in self.RULES if name != "depth"])
        if self.count is not None:  # a whole number, kept as one
            object.__setattr__(self, "count", int(self.count))
        forms = [
            name
            for name, given in (
                ("x", self.x is not None or self.y_min is not None or self.y_max is not None),
                ("centre", self.centre is not None),
                ("trajectory", self.trajectory is not None),
                ("outline", self.outline is not None and self.trajectory is None),
            )
            if given
        ]
        if len(forms) != 1:
            raise InputError(
                f"Invalid obstacle place {forms or 'none'}: give exactly one of x/y_min/y_max, "
                "centre, trajectory or outline."
            )
        form = forms[0]
        if form == "x":
            check_fields(self, ("depth",))  # a box's extent along the road
            for name in ("x", "y_min", "y_max"):
                if getattr(self, name) is None:
                    raise InputError(f"Invalid {name} None: a box needs x, y_min and y_max [m].")
        if form == "centre":
            centre = _pairs("centre", [self.centre], 2, 1, "m")[0]
            object.__setattr__(self, "centre", (centre[0], centre[1]))
        if self.speed and form != "centre":
            raise InputError(
                f"Invalid speed {shown(self.speed)}: only an obstacle given by its centre moves "
                f"at "
                "a constant speed."
            )
        if form == "trajectory":
            table = _rows("trajectory", self.trajectory, 4, MAX_KNOTS, "s, m, m, rad")
            try:
                step, owner = _trajectory_steps([table])
            except _BodyError as error:
                raise InputError(str(error)) from None
            object.__setattr__(self, "trajectory", tuple(map(tuple, table.tolist())))
            poses = np.array(table, dtype=np.float64)  # the same numbers, as an array
            poses.setflags(write=False)
            object.__setattr__(self, "_poses", poses)
        if self.outline is not None:
            if self.length is not None or self.width is not None:
                raise InputError(
                    "Invalid length/width with an outline: the outline gives the size."
                )
            corners = _pairs("outline", self.outline, 2, MAX_OUTLINE, "m")
            hull = _convex_hull([(c[0], c[1]) for c in corners])
            if len(hull) < 2:
                raise InputError(
                    f"Invalid outline {shown([list(c) for c in corners])}: needs two distinct "
                    "points at least."
                )
            object.__setattr__(self, "outline", tuple(hull))
        for name in ("mass", "stiffness"):
            value = getattr(self, name)
            if value is not None and self.road_user.rigid:
                rule = f"a {self.kind} is rigid, it has no {name}"
                raise InputError.of(name, value, rule)
        if self.road_user.rigid and not self.road_user.vulnerable and self.count:
            raise InputError.of("count", self.count, f"a {self.kind} holds no people")
        if form == "trajectory":  # no point of it, turning too, faster than the limit
            outline = self.local_outline()
            try:
                _check_turning(step, owner, [float(np.hypot(outline[:, 0], outline[:, 1]).max())])
            except _BodyError as error:
                raise InputError(str(error)) from None

    @property
    def road_user(self) -> RoadUserClass:
        """The class defaults of its kind."""
        return ROAD_USERS[self.kind]

    @property
    def people(self) -> int:
        """People at risk: ``count``, or the class's."""
        return self.road_user.people if self.count is None else self.count

    @property
    def aligned(self) -> bool:
        """Whether it is a standing box aligned with the road."""
        return self.x is not None

    @property
    def box(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of an aligned box [m]."""
        if self.x is None or self.y_min is None or self.y_max is None:
            raise InputError(f"Invalid obstacle {self.kind}: it is not an aligned box.")
        return (self.x, self.x + self.depth, self.y_min, self.y_max)

    def _anchor(self) -> tuple[float, float]:
        """Reference point of a standing box or outline: its centre [m]."""
        if self.outline is not None:
            n = len(self.outline)  # a few points: plain floats, summed in NumPy's order
            return (
                sum(float(p[0]) for p in self.outline) / n,
                sum(float(p[1]) for p in self.outline) / n,
            )
        x0, x1, y0, y1 = self.box
        return 0.5 * (x0 + x1), 0.5 * (y0 + y1)

    def local_outline(self) -> FloatArray:
        """Polygon about its reference point, counter-clockwise [m].

        Computed once (every plan reads it several times), read-only.
        """
        return self._kept("_local", self._outline_about_reference)

    def _outline_about_reference(self) -> FloatArray:
        if self.outline is not None:
            corners = np.asarray(self.outline, dtype=np.float64)
            if self.trajectory is not None:
                return corners
            return np.asarray(corners - np.array(self._anchor()), dtype=np.float64)
        if self.x is not None and self.y_min is not None and self.y_max is not None:
            half_l, half_w = self.depth / 2, (self.y_max - self.y_min) / 2
        else:
            half_l = (self.road_user.length if self.length is None else self.length) / 2
            half_w = (self.road_user.width if self.width is None else self.width) / 2
        return np.array(
            [[-half_l, -half_w], [half_l, -half_w], [half_l, half_w], [-half_l, half_w]]
        )

    def poses(self) -> FloatArray | None:
        """Its :attr:`trajectory` as a read-only (N, 4) array, or None."""
        return self._poses

    def knots(self, horizon: float) -> FloatArray:
        """Poses ``(t, x, y, heading)`` of its reference point."""
        if self._poses is not None:
            poses = self._poses.copy()
            if len(poses) == 2 and abs(poses[1, 3] - poses[0, 3]) <= math.pi:
                poses[1, 3] += 0.0  # np.unwrap's result (it adds no turn) at a tenth of its cost
            else:
                poses[:, 3] = np.unwrap(poses[:, 3])
            return poses
        if self.centre is None:
            return np.array([[0.0, *self._anchor(), 0.0]])
        x, y = self.centre
        drift = self._drift()
        if drift is None:
            return np.array([[0.0, x, y, self.heading]])
        end = _knot_end(horizon)
        return np.array(
            [[0.0, x, y, self.heading], [end, *_ahead((x, y), drift, end), self.heading]]
        )

    def _drift(self) -> tuple[float, float] | None:
        """Its constant velocity ``(vx, vy)`` [m/s], or None.

        None for a body that is recorded, stands, or has no centre.
        """
        if self._poses is not None or self.centre is None or not self.speed:
            return None
        return self.speed * math.cos(self.heading), self.speed * math.sin(self.heading)

    def world_outline(self) -> FloatArray:
        """Its polygon in the world at the start (first pose) [m].

        Computed once, read-only.
        """
        return self._kept("_world", self._placed_at_start)

    def _kept(self, slot: str, compute: Callable[[], FloatArray]) -> FloatArray:
        """``compute()`` the first time, kept read-only in ``slot``."""
        kept: FloatArray | None = getattr(self, slot)
        if kept is None:
            kept = compute()
            kept.setflags(write=False)
            object.__setattr__(self, slot, kept)
        return kept

    def _placed_at_start(self) -> FloatArray:
        local = self.local_outline()
        if self.trajectory is not None:  # its first pose, without unwrapping the rest
            _, x, y, h = (float(v) for v in self.trajectory[0])
        else:
            _, x, y, h = self.knots(1.0)[0]
        dx, dy = rotated(local[:, 0], local[:, 1], math.cos(h), math.sin(h))
        return np.stack([x + dx, y + dy], -1)


def _knot_end(horizon: float) -> float:
    """A constant-velocity body's last knot's time [s].

    The horizon, or a nanosecond if it is sooner.
    """
    return max(horizon, 1e-9)


def _ahead(start: Any, velocity: Any, time: Any) -> Any:
    """A point at a constant velocity after ``time`` [m].

    ``start`` and ``velocity`` hold one value per axis: floats, or arrays
    of many points [m, m/s].
    """
    return tuple(p + v * time for p, v in zip(start, velocity, strict=True))


def _point_speeds(step: FloatArray, radius: float | FloatArray) -> FloatArray:
    """The fastest point within ``radius`` on each segment [m/s].

    ``step`` holds the differences of successive poses, the headings
    unwrapped (:func:`_trajectory_steps`): the translation of the reference point plus
    the turn rate times the radius.
    """
    return (np.hypot(step[:, 1], step[:, 2]) + np.abs(step[:, 3]) * radius) / step[:, 0]


class _BodyError(InputError):
    """A bad body among many: ``index`` is its place in the batch."""

    def __init__(self, message: str, *, index: int = 0, **parts: Any) -> None:
        super().__init__(message, **parts)
        self.index = index


def _trajectory_steps(tables: Sequence[FloatArray]) -> tuple[FloatArray, IntArray]:
    """Every trajectory's steps, checked, and each step's table.

    ``tables`` are (N, 4) pose tables, each already within the world; each
    must have two poses at least, times from 0 on that increase, and no
    step faster than :data:`MAX_BODY_SPEED`.  One table is one obstacle's
    check; many are checked at once, by the same rules.

    Raises
    ------
    _BodyError
        For the first table that breaks a rule, with its index.
    """
    sizes = np.fromiter(map(len, tables), dtype=np.int64, count=len(tables))
    for k in np.flatnonzero(sizes < 2)[:1].tolist():
        raise _BodyError(
            f"Invalid trajectory {shown(tables[k].tolist())}: needs two poses at least (a body "
            "that stands still is given by its centre).",
            index=k,
        )
    rows = tables[0] if len(tables) == 1 else np.concatenate(tables)
    firsts = np.cumsum(sizes) - sizes
    for k in np.flatnonzero(rows[firsts, 0] < 0)[:1].tolist():
        raise _BodyError(
            f"Invalid trajectory[0] time {shown(tables[k][0, 0])}: must be >= 0 [s].", index=k
        )
    step = np.diff(rows, axis=0)
    if len(tables) > 1:  # no step from one table to the next
        kept = np.ones(len(step), dtype=np.bool_)
        kept[firsts[1:] - 1] = False
        step = step[kept]
    owner = np.repeat(np.arange(len(tables)), sizes - 1)
    begins = firsts - np.arange(len(tables))  # each table's first step
    jumps = ~(np.abs(step[:, 3]) < math.pi)
    for k in np.unique(owner[jumps]).tolist():  # unwrapped only where it jumps by pi
        step[begins[k] : begins[k] + sizes[k] - 1, 3] = np.diff(np.unwrap(tables[k][:, 3]))
    spans = step[:, 0]
    for j in np.flatnonzero(~(spans > 0))[:1].tolist():
        k, i = int(owner[j]), j - int(begins[owner[j]]) + 1
        times = tables[k][:, 0]
        raise _BodyError(
            f"Invalid trajectory[{i}] time {shown(times[i])}: times must increase (the one "
            f"before is {shown(times[i - 1])}) [s].",
            index=k,
        )
    paces = np.hypot(step[:, 1], step[:, 2])
    for j in np.flatnonzero(~(paces <= MAX_BODY_SPEED * spans))[:1].tolist():
        k, i = int(owner[j]), j - int(begins[owner[j]])
        raise _BodyError(
            f"Invalid trajectory[{i + 1}]: moves {paces[j]:g} m in {spans[j]:g} s, faster than "
            f"{MAX_BODY_SPEED:g} m/s.",
            index=k,
        )
    return step, owner


def _check_turning(step: FloatArray, owner: IntArray, radii: Sequence[float]) -> None:
    """No point of a body faster than :data:`MAX_BODY_SPEED`.

    Each point of each body, its turning included: ``step`` and ``owner``
    are :func:`_trajectory_steps`'; ``radii`` each body's reach from its
    reference point [m].

    Raises
    ------
    _BodyError
        For the first body that does, with its index.
    """
    reach = np.asarray(radii, dtype=np.float64)
    speeds = _point_speeds(step, reach[owner])
    for j in np.flatnonzero(~(speeds <= MAX_BODY_SPEED))[:1].tolist():
        k = int(owner[j])
        i = j - int(np.searchsorted(owner, k))
        raise _BodyError(
            f"Invalid trajectory[{i + 1}]: a point of the body {reach[k]:.3g} m from its "
            f"reference moves at {speeds[j]:.4g} m/s, turning, faster than "
            f"{MAX_BODY_SPEED:g} m/s.",
            index=k,
        )


# Many obstacles at once, for a reader that places the same bodies again and again (a
# CommonRoad file's road users, situation after situation): each body's kind, size and
# people are checked once, in a template (an Obstacle), and each new place by the rules
# of Obstacle.__post_init__, for all bodies at once.

_FIELDS = tuple(f.name for f in fields(Obstacle))


_KEPT = ("kind", "length", "width", "count", "mass", "stiffness", "label")
"""What a template gives its copies: the rest is their place's, or the default."""

_DEFAULTS = {f.name: f.default for f in fields(Obstacle) if f.name not in _KEPT}


def _copies(templates: Sequence[Obstacle], **places: Any) -> list[Obstacle]:
    """Each template's kind, size and people at its place, unchecked.

    ``places`` holds, for each field of the place, one value per template,
    or one value (not a list) for all of them; the fields neither gives
    take their defaults.  Only the builders below call it; they check the
    places.
    """
    changed = [name for name in _FIELDS if name in places]
    kept = [name for name in _FIELDS if name in _KEPT and name not in places]
    unset = [(name, _DEFAULTS[name]) for name in _FIELDS if name not in _KEPT + tuple(places)]
    columns = [
        places[name] if isinstance(places[name], list) else [places[name]] * len(templates)
        for name in changed
    ]
    names = [*kept, *(name for name, _ in unset), *changed]
    defaults = [value for _, value in unset]
    # Each slot set by its own descriptor, as object.__setattr__ would (4.5 against 5.6 us a
    # body, here).
    setters = [getattr(Obstacle, name).__set__ for name in names]
    make = object.__new__
    known: dict[int, list[Any]] = {}  # each template's fields kept, and the defaults
    built = []
    for template, *values in zip(templates, *columns, strict=True):
        base = known.get(id(template))
        if base is None:
            base = known[id(template)] = [getattr(template, name) for name in kept] + defaults
        other: Obstacle = make(Obstacle)
        for set_slot, value in zip(setters, [*base, *values], strict=True):
            set_slot(other, value)
        built.append(other)
    return built


def _first_alone(
    templates: Sequence[Obstacle], places: Iterable[dict[str, Any]], error: _BodyError
) -> NoReturn:
    """Raise the first refusal of the bodies made alone.

    As :class:`Obstacle` refuses them.

    A builder that finds a bad body reports, as the constructor would, the
    first body in order and its first broken rule; ``error`` (the builder's
    own) only if the constructor refuses none.
    """
    for k, (template, place) in enumerate(zip(templates, places, strict=False)):
        try:
            Obstacle(**{name: getattr(template, name) for name in _KEPT}, **place)
        except InputError as refusal:
            raise _BodyError(str(refusal), index=k) from None
    raise error


def _read_only(array: FloatArray) -> FloatArray:
    array.setflags(write=False)
    return array


def _within_world(rows: FloatArray, sizes: Sequence[int] | IntArray, name: str, unit: str) -> None:
    """Every value of the concatenated tables within :data:`WORLD`.

    Raises
    ------
    _BodyError
        Naming the first value that is not (``name[row]``) and its table.
    """
    bad = ~(np.abs(rows) <= WORLD)  # NaN too
    if bad.any():
        row, column = (int(i) for i in np.argwhere(bad.reshape(len(rows), -1))[0])
        ends = np.cumsum(sizes)
        k = int(np.searchsorted(ends, row, side="right"))
        try:
            check_range(
                f"{name}[{row - int(ends[k]) + sizes[k]}]",
                float(rows.reshape(len(rows), -1)[row, column]),
                -WORLD,
                WORLD,
                unit,
            )
        except InputError as error:
            raise _BodyError(str(error), index=k) from None


def recorded_rectangles(
    templates: Sequence[Obstacle], tables: Sequence[FloatArray]
) -> list[Obstacle]:
    """Rectangles that follow recorded poses, checked all at once.

    Each is ``Obstacle(trajectory=tables[k], ...)`` with the kind, size,
    label and people of ``templates[k]`` (a rectangle given by its centre,
    checked when it was made).

    Parameters
    ----------
    templates : sequence of Obstacle
        Rectangles given by a centre.
    tables : sequence of ndarray
        Each body's (N, 4) poses ``(t, x, y, heading)`` [s, m, m, rad].

    Raises
    ------
    _BodyError
        An :class:`~escs.InputError` that names the first body breaking a
        rule of :class:`Obstacle` (its ``index``).
    """
    if not tables:
        return []
    outlines = [template.local_outline() for template in templates]
    try:
        sizes = [len(table) for table in tables]
        if not 2 <= min(sizes) <= max(sizes) <= MAX_KNOTS:
            raise _BodyError("a trajectory's length out of range")
        _within_world(np.concatenate(tables), sizes, "trajectory", "s, m, m, rad")
        step, owner = _trajectory_steps(tables)
        _check_turning(step, owner, [float(np.hypot(o[:, 0], o[:, 1]).max()) for o in outlines])
    except _BodyError as error:
        _first_alone(templates, ({"trajectory": table} for table in tables), error)
    # Each body where its first pose puts it, all at once (Obstacle.world_outline; the
    # turn's cosine and sine as it takes them).
    local = np.stack(outlines)
    first = np.array([table[0] for table in tables])
    turns = first[:, 3].tolist()
    c = np.array([math.cos(h) for h in turns])[:, None]
    s = np.array([math.sin(h) for h in turns])[:, None]
    dx, dy = rotated(local[:, :, 0], local[:, :, 1], c, s)
    world = np.stack([first[:, 1:2] + dx, first[:, 2:3] + dy], axis=-1)
    return _copies(
        templates,
        centre=None,
        trajectory=[tuple(map(tuple, table.tolist())) for table in tables],
        _poses=[_read_only(np.array(table, dtype=np.float64)) for table in tables],
        _local=outlines,
        _world=[_read_only(placed) for placed in world],
    )


def ring_successors(sizes: IntArray) -> tuple[IntArray, IntArray]:
    """Each polygon's first point, and each point's successor.

    For polygons of ``sizes`` points (>= 1 each) concatenated: the index
    of each polygon's first point, and of the point after each point (the
    first after the last).
    """
    ends = np.cumsum(sizes)
    firsts = ends - sizes
    after = np.arange(int(ends[-1]) if len(ends) else 0) + 1
    after[ends - 1] = firsts
    return firsts, after


def shoelace_terms(points: FloatArray, sizes: IntArray) -> tuple[IntArray, IntArray, FloatArray]:
    """The shoelace formula's terms of polygons concatenated.

    Returns :func:`ring_successors` and each point's cross product with its
    successor, ``x_i y_(i+1) - x_(i+1) y_i`` [m^2]: their sum over a polygon
    is twice its signed area (positive counter-clockwise).
    """
    firsts, after = ring_successors(sizes)
    x, y = points[:, 0], points[:, 1]
    return firsts, after, x * y[after] - x[after] * y


def twice_areas(points: FloatArray, sizes: IntArray) -> FloatArray:
    """Twice each polygon's signed area (+ counter-clockwise) [m^2]."""
    if not len(sizes):
        return np.zeros(0)
    firsts, _, cross = shoelace_terms(points, sizes)
    return np.add.reduceat(cross, firsts)


def convex_hulls(points: FloatArray, sizes: IntArray) -> tuple[FloatArray, IntArray]:
    """Each polygon's convex hull, as :class:`Obstacle` takes it.

    The hull of :func:`_convex_hull` (counter-clockwise from the lowest
    point, by x then y), with a short way for polygons already strictly
    convex and counter-clockwise (every corner turns left, and the corners'
    turns add up to one turn): they are only turned to start there.

    Parameters
    ----------
    points : ndarray
        The polygons' points, concatenated, (N, 2) [m].
    sizes : ndarray
        Points of each polygon, >= 1.

    Returns
    -------
    hulls, sizes : ndarray
        The hulls' points, concatenated, and the points of each.
    """
    if not len(sizes):
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    firsts, after = ring_successors(sizes)
    ends = firsts + sizes
    owner = np.repeat(np.arange(len(sizes)), sizes)
    # Each point's predecessor within its polygon.
    index = np.arange(len(points))
    before = index - 1
    before[firsts] = ends - 1
    o, a, q = points[before], points, points[after]
    turns = (a[:, 0] - o[:, 0]) * (q[:, 1] - o[:, 1]) - (a[:, 1] - o[:, 1]) * (q[:, 0] - o[:, 0])
    # Left at every corner, and once round (a star's corners turn left too).
    e, f = a - o, q - a
    angles = np.arctan2(e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0], np.einsum("ij,ij->i", e, f))
    convex = np.logical_and.reduceat(turns > 0, firsts)
    convex &= (np.add.reduceat(angles, firsts) < 3 * math.pi) & (sizes >= 3)
    # Each convex one turned to start at its lowest point (by x, then y; the first of equal
    # ones), found by reductions over the polygons (a lexsort of every point is 10x slower).
    x, y = points[:, 0], points[:, 1]
    leftmost = x == np.minimum.reduceat(x, firsts)[owner]
    low = np.where(leftmost, y, np.inf)
    lowest_points = leftmost & (low == np.minimum.reduceat(low, firsts)[owner])
    lowest = np.minimum.reduceat(np.where(lowest_points, index, len(points)), firsts)
    shift = (lowest - firsts)[owner]
    turned = cast(IntArray, firsts[owner] + (index - firsts[owner] + shift) % sizes[owner])
    counts = np.array(sizes, dtype=np.int64)
    if convex.all():
        return points[turned], counts
    # The others' hulls by the monotone chain, all at once.
    from escs.kernel.hulls import convex_hulls_of

    rest = ~convex
    hulls, counts[rest] = convex_hulls_of(points[rest[owner]], counts[rest])
    kept = np.repeat(convex, counts)
    out = np.empty((len(kept), 2))
    out[kept] = points[turned[convex[owner]]]
    out[~kept] = hulls
    return out, counts


def standing_pieces(
    templates: Sequence[Obstacle],
    points: FloatArray,
    sizes: IntArray,
    windows: FloatArray,
    velocities: FloatArray | None = None,
) -> list[Obstacle]:
    """Polygons that are at a place for a while, checked at once.

    Each is ``Obstacle(outline=polygon, trajectory=((t0, x, y, 0), (t1, x
    + vx (t1 - t0), y + vy (t1 - t0), 0)))`` with the kind, label and
    people of ``templates[k]`` (obstacles given by a centre, without a size,
    checked when they were made): the occupancy of a road user over a time
    window, standing or moving on at its velocity.  The pieces of one
    template are one road user's (its label, kept as the piece's road
    user): a path that has hit one of them has hit it
    (:mod:`~escs.planning.sequences`).

    Parameters
    ----------
    templates : sequence of Obstacle
        Obstacles given by a centre, without a size of their own.
    points : ndarray
        The polygons' points about their places, concatenated, (N, 2) [m];
        each one's convex hull is kept (:func:`convex_hulls`).
    sizes : ndarray
        Points of each polygon.
    windows : ndarray
        ``(t0, t1, x, y)`` of each [s, s, m, m].
    velocities : ndarray, optional
        ``(vx, vy)`` of each (N, 2) [m/s]; all stand if not given.

    Raises
    ------
    _BodyError
        An :class:`~escs.InputError` that names the first body breaking a
        rule of :class:`Obstacle` (its ``index``).
    """
    if not len(sizes):
        return []
    t0, t1, x, y = np.asarray(windows, dtype=np.float64).T
    zero = np.zeros_like(x)
    x1, y1 = x, y
    if velocities is not None:
        vx, vy = np.asarray(velocities, dtype=np.float64).reshape(-1, 2).T
        x1, y1 = x + vx * (t1 - t0), y + vy * (t1 - t0)
    poses = np.stack([np.stack([t0, x, y, zero], -1), np.stack([t1, x1, y1, zero], -1)], 1)
    try:
        if not 1 <= int(np.min(sizes)) <= int(np.max(sizes)) <= MAX_OUTLINE:
            raise _BodyError("an outline's length out of range")
        _within_world(poses.reshape(-1, 4), [2] * len(poses), "trajectory", "s, m, m, rad")
        step, owner = _trajectory_steps(list(poses))
        _within_world(points, sizes, "outline", "m")
        hulls, counts = convex_hulls(points, sizes)
        if not (counts >= 2).all():
            raise _BodyError("an outline of fewer than two distinct points")
        owners = np.repeat(np.arange(len(counts)), counts)
        reach = np.zeros(len(counts))
        np.maximum.at(reach, owners, np.hypot(hulls[:, 0], hulls[:, 1]))
        _check_turning(step, owner, reach.tolist())
    except _BodyError as error:
        counted = np.asarray(sizes).tolist()
        places = zip(np.cumsum(counted).tolist(), counted, poses.tolist(), strict=True)
        _first_alone(
            templates,
            (
                {"outline": points[end - size : end], "trajectory": tuple(map(tuple, table))}
                for end, size, table in places
            ),
            error,
        )
    # Obstacle.world_outline: each polygon at its first pose, heading 0.
    placed = _read_only(np.column_stack([x[owners] + hulls[:, 0], y[owners] + hulls[:, 1]]))
    local = _read_only(hulls)
    _read_only(poses)
    ends = np.cumsum(counts).tolist()
    spans = list(zip([0, *ends[:-1]], ends, strict=True))
    corners = list(zip(hulls[:, 0].tolist(), hulls[:, 1].tolist(), strict=True))  # (x, y)s
    rows = map(tuple, poses.reshape(-1, 4).tolist())  # each piece's two poses, in turn
    return _copies(
        templates,
        centre=None,
        length=None,
        width=None,
        outline=[tuple(corners[a:b]) for a, b in spans],
        trajectory=list(zip(rows, rows, strict=True)),
        _poses=list(poses),
        _local=[local[a:b] for a, b in spans],
        _world=[placed[a:b] for a, b in spans],
        _group=[template.label for template in templates],
    )


def road_segments(ends: FloatArray) -> list[Obstacle]:
    """Road-boundary segments, checked at once.

    Each is ``Obstacle(kind="road_boundary", outline=ends[k])``.

    Parameters
    ----------
    ends : ndarray
        (N, 2, 2): each segment's two ends ``(x, y)`` [m], distinct.

    Raises
    ------
    _BodyError
        An :class:`~escs.InputError` that names the first segment breaking
        a rule of :class:`Obstacle` (its ``index``).
    """
    if not len(ends):
        return []
    a, b = ends[:, 0], ends[:, 1]
    try:
        _within_world(ends.reshape(-1, 2), [2] * len(ends), "outline", "m")
        if (a == b).all(axis=1).any():
            raise _BodyError("a segment of one point")
    except _BodyError as error:
        _first_alone([_SEGMENT] * len(ends), ({"outline": e} for e in ends), error)
    # Each from its lower end (by x, then y), as its convex hull lists them.
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    low = np.where(swap[:, None], b, a)
    high = np.where(swap[:, None], a, b)
    # Obstacle.local_outline and world_outline: about its middle, where it stands.
    middle = (low + high) / 2
    local = np.stack([low - middle, high - middle], 1)
    world = np.stack([middle + local[:, 0], middle + local[:, 1]], 1)
    _read_only(local)
    _read_only(world)
    return _copies(
        [_SEGMENT] * len(low),
        outline=[
            ((x0, y0), (x1, y1)) for x0, y0, x1, y1 in np.concatenate([low, high], 1).tolist()
        ],
        _local=list(local),
        _world=list(world),
    )


_SEGMENT = Obstacle(kind="road_boundary", outline=((0.0, 0.0), (1.0, 0.0)))
