"""CommonRoad scenarios: read, plan, write the solution.

Needs the optional extra ``commonroad`` (commonroad-io and the drivability
checker in versions that work together; see docs/roads.md).  The ego
vehicle starts from a planning problem's initial state, or from a recorded
vehicle at a time step; every other obstacle becomes an
:class:`~escs.planning.planner.Obstacle` of its class, moving along its
recorded trajectory, and the boundary of the drivable area (the union of
the lanelets) a chain of ``road_boundary`` segments.

The planner works in the vehicle's frame (x forward, origin at the front
bumper's centre at the start); :class:`CommonRoadSituation` keeps the transform
back to the scenario's frame, in which trajectories and contact points are
reported.  A state's ``position`` is the centre of the vehicle's rectangle,
as the drivability checker takes it.

Uncertain positions (a shape or an interval instead of a point, and
set-based predictions) are made conservative: the convex hull of such an
obstacle's occupancy at each step stands there until the next step (an
occupancy over an interval of steps, until the step after it).

Before commonroad-io builds a single object, the file is read once (at most
:data:`MAX_COMMONROAD_BYTES`) and streamed through the standard library's
expat parser (a survey): a document type declaration is refused, and with it
every entity declaration (no entity is expanded, none fetched); XInclude is
refused too, and commonroad-io is given the same bytes.  A file whose bytes
hold no declaration or NUL byte, and that declares no XInclude namespace,
is parsed by ElementTree's C parser instead and its tree checked in bulk
(``_cleared``); only a file that check does not clear is streamed, to name
its first breach in document order.  The survey refuses, in one line that names the element,
its id and the file, more obstacles
(:data:`~escs._validation.MAX_OBSTACLES`), states of one trajectory
(:data:`~escs.planning.planner.MAX_KNOTS`), lanelets (:data:`MAX_LANELETS`),
points of one lanelet bound (:data:`MAX_BOUND_POINTS`) or of all
(:data:`MAX_LANELET_POINTS`) and planning problems
(:data:`MAX_PLANNING_PROBLEMS`) than the limits, and any coordinate or size
that is not finite or beyond :data:`MAX_COORDINATE`, any orientation beyond
:data:`MAX_ORIENTATION`, any time step that is not a whole number in
``0..MAX_TIME_STEP``, and a ``timeStepSize`` outside
``(0, MAX_TIME_STEP_SIZE]``.  Within those limits a file loads in a few
seconds (docs/limits.md).

After the survey, :func:`~escs.planning.recording.read_xml` reads the
lanelets, obstacles and planning problems a situation is made of into
records (:class:`~escs.planning.recording.Recording`), the values
commonroad-io would give, bit for bit; a file it leaves to commonroad-io is
read by commonroad-io and its objects turned into the same records.  Every
situation is made from the records; commonroad-io reads the file, once and
when first asked, for lane changes, the drivability checker, the reactive
planner and solutions (:attr:`CommonRoadDocument.commonroad`).

A scenario in CommonRoad's protobuf format (a ``.pb`` file, told apart from
XML by its suffix and its content; at most :data:`MAX_PROTOBUF_BYTES`) is
parsed as a message first and its sizes counted against the same limits;
commonroad-io then builds it and writes it as XML with every digit kept, and
that XML takes the survey above and is read, so both formats meet every
check of one reader.

commonroad-io 2024.3 cannot read two files at once: its XML reader keeps
the speed limits of 2018b lanelets in a class attribute,
``LaneletFactory._speed_limits``, emptied when a read starts and iterated
when it ends, so concurrent reads fail ("Set changed size during
iteration", or another file's lanelet ids: "'NoneType' object has no
attribute 'right_vertices'") or give a scenario another file's speed-limit
signs.  Every read, and the first import, holds one module-level lock
(``_COMMONROAD_LOCK``); the warnings filters and the ``commonroad`` logger
it quiets are process-wide too, so those are changed under it only.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import io
import itertools
import logging
import math
import numbers
import re
import threading
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple, NoReturn
from xml.etree import ElementTree
from xml.parsers import expat

import numpy as np
import numpy.typing as npt

from escs._runtime import collector_spared
from escs._validation import MAX_OBSTACLES, InputError, shown
from escs.kernel.formulas import rotated
from escs.parameters import PAPER, PAPER_VEHICLE, Vehicle
from escs.planning import recording
from escs.planning.maneuvers import Reference, lane_change_reach
from escs.planning.planner import (
    MAX_KNOTS,
    WORLD,
    Obstacle,
    Plan,
    PlanScenario,
    steering_grid,
)
from escs.planning.scenario import COMMONROAD_GRID_STEP_DEG, STARTS_CLEAR, first_touching
from escs.planning.trajectory import MAX_COORDINATE, Trajectory
from escs.planning.world import (
    MAX_BODY_SPEED,
    _BodyError,
    convex_hulls,
    recorded_rectangles,
    road_segments,
    shoelace_terms,
    standing_pieces,
    twice_areas,
)

__all__ = [
    "DEFAULT_VEHICLE_TYPE",
    "EDGE_SPACING",
    "MAX_BOUND_POINTS",
    "MAX_COMMONROAD_BYTES",
    "MAX_COORDINATE",
    "MAX_EDGE_POINTS",
    "MAX_LANELETS",
    "MAX_LANELET_POINTS",
    "MAX_ORIENTATION",
    "MAX_PLANNING_PROBLEMS",
    "MAX_POLYGON_POINTS",
    "MAX_TIME_STEP",
    "MAX_TIME_STEP_SIZE",
    "OBSTACLE_TYPES",
    "VEHICLE_TYPES",
    "CommonRoadDocument",
    "CommonRoadSituation",
    "EdgeIndex",
    "checker_first_steps",
    "checker_obstacles",
    "load_commonroad",
    "parse_commonroad",
    "read_commonroad",
    "situation_of",
    "synthetic_scenario",
    "trajectories",
    "type_vehicle",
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
a person (docs/roads.md).  So does a phantom obstacle, which has no type.
"""

MAX_COMMONROAD_BYTES = 8 << 20
"""Largest CommonRoad file read [bytes]: 8 MiB (of XML; a protobuf file's XML too)."""
MAX_PROTOBUF_BYTES = 1 << 20
"""Largest CommonRoad file in protobuf format [bytes]: 1 MiB.

Protobuf holds about seven times as much as XML in the same bytes (the
shipped files); a file at this limit becomes about 7 MB of XML.
"""
MAX_LANELETS = 5_000
"""Most lanelets of one CommonRoad file."""
MAX_BOUND_POINTS = 100_000
"""Most points of one lanelet bound (left or right)."""
MAX_LANELET_POINTS = 250_000
"""Most points of all lanelet bounds of one CommonRoad file together."""
MAX_PLANNING_PROBLEMS = 1_000
"""Most planning problems of one CommonRoad file."""
VEHICLE_TYPES = ("FORD_ESCORT", "BMW_320i", "VW_VANAGON", "TRUCK")
"""CommonRoad's vehicle types (``VehicleType``), in the order of their parameter sets."""
DEFAULT_VEHICLE_TYPE = "BMW_320i"
"""The type planned and declared in solutions unless another is asked for."""

MAX_POLYGON_POINTS = 1_000
"""Most points of one polygon of an obstacle's shape (its convex hull is planned)."""
MAX_ORIENTATION = 500.0
"""Largest magnitude of an orientation in a CommonRoad file [rad].

The difference of two (an obstacle's heading in the vehicle's frame) stays
within the planner's 1000 rad.
"""
MAX_TIME_STEP = 10_000_000
"""Largest time step in a CommonRoad file (11.6 days at 0.1 s)."""
MAX_TIME_STEP_SIZE = 10.0
"""Longest ``timeStepSize`` of a CommonRoad file [s]."""

_SEAM = 0.05  # half the widest gap between lanelets closed [m]
_REACH_MARGIN = 10.0  # road boundary kept this far beyond what the vehicle can reach [m]

_COMMONROAD_LOCK = threading.RLock()
"""Held by every read of commonroad-io's (see the module's docstring)."""

_FILLS = threading.RLock()
"""Held while a :class:`CommonRoadDocument` fills what it reads once, so that two
plans of one document at once compute each thing once."""

_LAZY_READS = threading.Lock()
"""Held while commonroad-io reads a document when first asked (not :data:`_FILLS`)."""


def _commonroad() -> Any:
    """Import commonroad-io quietly, or say which extra to install."""
    try:
        with _COMMONROAD_LOCK, warnings.catch_warnings():
            warnings.filterwarnings(
                "ignore", "Call to deprecated create function", DeprecationWarning
            )
            import commonroad.common.file_reader as reader
    except ImportError:
        raise InputError(
            "Invalid request: reading CommonRoad scenarios needs the extra 'commonroad' "
            '(pip install ".[commonroad]" in the escs clone).'
        ) from None
    return reader


def _read_bytes(file: Path, given: str | Path, name: str) -> bytes:
    """The file's bytes, read once and bounded (read_once).

    What is checked is what commonroad-io reads; a pipe or device put in
    the file's place is refused rather than waited on.
    """
    from escs._io import read_once

    def refuse(reason: str, detail: Any) -> InputError:
        if reason == "large":
            return _too_large(name, detail)
        return InputError(
            {
                "missing": f"Invalid scenario {str(given)!r}: no such file.",
                "directory": f"Invalid scenario {name}: a directory; must be a regular file.",
                "special": f"Invalid scenario {name}: not a regular file; must be a regular file.",
                "unreadable": f"Invalid scenario {name}: cannot be read ({detail}).",
            }[reason]
        )

    return read_once(file, MAX_COMMONROAD_BYTES, refuse)


def _too_large(name: str, size: int) -> InputError:
    """A file over :data:`MAX_COMMONROAD_BYTES`, refused."""
    return InputError(
        f"Invalid scenario {name}: {size:,} bytes; must be <= {MAX_COMMONROAD_BYTES:,} (the "
        "documented limit)."
    )


_OBSTACLE_TAGS = frozenset(
    {"obstacle", "staticObstacle", "dynamicObstacle", "environmentObstacle", "phantomObstacle"}
)
_COUNTED = {
    "obstacle": "obstacles (static, dynamic, environment and phantom together)",
    "lanelet": "lanelets",
    "planningProblem": "planning problems",
}
_SERIES = {"trajectory": "state", "occupancySet": "occupancy"}
_BOUNDS = frozenset({"leftBound", "rightBound"})
_COORDINATES = frozenset({"x", "y", "z", "length", "width", "radius"})
_VALUES = frozenset({"exact", "intervalStart", "intervalEnd"})
_NUMBERS = _COORDINATES | _VALUES | {"orientation"}
_XINCLUDE = "http://www.w3.org/2001/XInclude"


class _Survey:
    """Checks of a CommonRoad document before commonroad-io reads it.

    Fed by expat's callbacks; counts what sizes commonroad-io's work and
    checks every number it turns into geometry or time, and raises
    :class:`~escs._validation.InputError` at the first breach, naming the
    top-level element (its tag and id), the file, and the place within the
    element as a path (``trajectory/state[3]/position/point/x``).

    Parameters
    ----------
    name : str
        The file's name, for messages.
    """

    def __init__(self, name: str) -> None:
        self.name = name
        self.tags: list[str] = []  # the open elements, outermost first
        self.owner = "scenario"  # the top-level element being read: "lanelet 42"
        self.counts = dict.fromkeys(_COUNTED, 0)
        self.counted = False  # whether the open element below the top level counts its items
        self.items = 0  # states of this trajectory, occupancies of this set, points of this bound
        self.points = 0  # points of every lanelet bound so far
        self.text: list[str] | None = None  # the text of the open number element
        self.version: str | None = None  # commonRoadVersion
        self.bounds: dict[str, int] = {}  # points of the open lanelet's bounds so far
        self.corners = 0  # points of the open polygon
        self.polygon_points = 0  # points of every polygon so far
        self.tree = ElementTree.TreeBuilder()  # the document, as ElementTree parses it

    def feed(self, data: bytes) -> ElementTree.Element:
        """Parse the whole document; its root element.

        The elements are built as they pass, by ElementTree's own builder:
        the tree ``ElementTree.fromstring`` makes of the same bytes (no
        comments, no processing instructions), for one parse, not two.

        Raises
        ------
        InputError
            At the first breach, or if the document is not well-formed XML.
        """
        parser = expat.ParserCreate(namespace_separator=" ")
        parser.buffer_text = True
        parser.buffer_size = 1 << 16
        parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        parser.StartDoctypeDeclHandler = self.doctype
        parser.EntityDeclHandler = self.entity
        parser.ExternalEntityRefHandler = self.external
        parser.StartNamespaceDeclHandler = self.namespace
        parser.StartElementHandler = self.start
        parser.EndElementHandler = self.end
        parser.CharacterDataHandler = self.characters
        try:
            parser.Parse(data, True)
        except expat.ExpatError as error:
            raise InputError(
                f"Invalid scenario {self.name}: not a CommonRoad scenario (not well-formed XML: "
                f"{expat.ErrorString(error.code)}, line {error.lineno}, column {error.offset})."
            ) from None
        return self.tree.close()

    def clears(self, root: ElementTree.Element) -> bool:
        """Whether a tree breaks none of the rules :meth:`feed` checks.

        The same checks on the tree ElementTree built, in bulk: the root,
        each top-level element and each series or bound as :meth:`feed`
        checks them, the polygons' points and every number by its kind.  A
        breach raises, or returns False where it is only found, not named.
        """
        self.root(root.tag, root.attrib)
        for top in root:
            self.top(top.tag, top.attrib)
            lanelet = top.tag == "lanelet"
            for part in top:
                if part.tag in _SERIES or (lanelet and part.tag in _BOUNDS):
                    self.tags, self.counted, self.items = (
                        [root.tag, top.tag, part.tag],
                        True,
                        len(part),
                    )
                    self.points += self.items if lanelet else 0
                    self.series(part.tag)
                if not _intervals_allowed(top.tag, part.tag):
                    for time in part.iter("time"):
                        if any(value.tag in _VALUES and value.tag != "exact" for value in time):
                            return False
        for polygon in root.iter("polygon"):
            if next(itertools.islice(polygon.iter("polygon"), 1, None), None) is not None:
                return False  # a polygon within: the stream counts on across it
            self.corners = 0
            for _ in polygon.iterfind("point"):
                self.corner()
        angles: list[str | None] = []
        steps: list[str | None] = []
        for orientation in root.iter("orientation"):
            angles.append(orientation.text)
            angles.extend(v.text for v in orientation if v.tag in _VALUES or v.tag in _COORDINATES)
        for time in root.iter("time"):
            steps.extend(value.text for value in time if value.tag in _VALUES)
        coordinates = [e.text for tag in _COORDINATES for e in root.iter(tag)]
        return (
            _within(coordinates, MAX_COORDINATE)
            and _within(angles, MAX_ORIENTATION)
            and _whole_steps(steps)
        )

    def doctype(self, *_: Any) -> None:
        raise InputError(
            f"Invalid scenario {self.name}: it has a document type declaration (<!DOCTYPE>); "
            "CommonRoad files have none, and DTDs and entities are refused."
        )

    def entity(self, *_: Any) -> None:
        raise InputError(
            f"Invalid scenario {self.name}: it declares or references an external entity; "
            "entities are refused."
        )

    def external(self, *_: Any) -> int:
        self.entity()
        return 0  # pragma: no cover - entity() raises

    def namespace(self, _prefix: str | None, uri: str) -> None:
        if uri == _XINCLUDE:
            raise InputError(
                f"Invalid scenario {self.name}: it declares XInclude's namespace; XInclude is "
                "refused."
            )

    def characters(self, data: str) -> None:
        self.tree.data(data)
        if self.text is not None:
            self.text.append(data)

    def start(self, tag: str, attributes: dict[str, str]) -> None:
        named = attributes
        if attributes and any(" " in name for name in attributes):
            named = {_element_tag(name): value for name, value in attributes.items()}
        self.tree.start(tag if " " not in tag else _element_tag(tag), named)
        tags = self.tags
        if self.text is not None:  # the text before a number element's first child
            self.number(tags[-1], tags[-2], "".join(self.text))
            self.text = None
        depth = len(tags)
        if depth == 3:
            if self.counted:
                self.items += 1
                if tags[1] == "lanelet":
                    self.points += 1
        elif depth == 2:
            self.items = 0
            self.counted = tag in _SERIES or (tag in _BOUNDS and tags[1] == "lanelet")
        elif depth == 1:
            self.top(tag, attributes)
        elif depth == 0:
            self.root(tag, attributes)
        if tag == "polygon":
            self.corners = 0
        elif tag == "point" and tags[-1] == "polygon":
            self.corner()
        tags.append(tag)
        if tag in _NUMBERS:
            self.text = []

    def corner(self) -> None:
        """Count a point of a polygon: the polygon's, and the file's."""
        self.corners += 1
        self.polygon_points += 1
        if self.corners > MAX_POLYGON_POINTS:
            raise InputError(
                f"Invalid {self.owner} in {self.name}: a polygon of its shape has more than "
                f"{MAX_POLYGON_POINTS:,} points; must be <= {MAX_POLYGON_POINTS:,} (the "
                "documented limit)."
            )
        if self.polygon_points > MAX_LANELET_POINTS:
            raise InputError(
                f"Invalid {self.owner} in {self.name}: its polygon brings the points of the "
                f"file's polygons over {MAX_LANELET_POINTS:,}; must be <= "
                f"{MAX_LANELET_POINTS:,} in all (the documented limit)."
            )

    def end(self, tag: str) -> None:
        self.tree.end(tag if " " not in tag else _element_tag(tag))
        tags = self.tags
        if self.text is not None:
            self.number(tag, tags[-2] if len(tags) > 1 else "", "".join(self.text))
            self.text = None
        if len(tags) == 3:
            if self.counted:
                self.series(tag)
            self.counted = False
        tags.pop()

    def place(self) -> str:
        """Where the open element lies: ``leftBound/point[3]/x``."""
        labels = self.tags[2:]
        if self.counted and len(labels) > 1:
            labels[1] = f"{labels[1]}[{self.items}]"
        return "/".join(labels) or self.tags[-1]

    def root(self, tag: str, attributes: dict[str, str]) -> None:
        if tag != "commonRoad":
            raise InputError(
                f"Invalid scenario {self.name}: not a CommonRoad scenario (its root element is "
                f"{shown(tag.split(' ')[-1], 40)}, not 'commonRoad')."
            )
        self.version = attributes.get("commonRoadVersion")
        text = attributes.get("timeStepSize")
        try:
            dt = float(text) if text is not None else math.nan
        except ValueError:
            dt = math.nan
        if not (math.isfinite(dt) and 0.0 < dt <= MAX_TIME_STEP_SIZE):
            raise InputError(
                f"Invalid timeStepSize {shown(text)} in {self.name}: must be finite and within "
                f"(0, {MAX_TIME_STEP_SIZE:g}] [s]."
            )

    def top(self, tag: str, attributes: dict[str, str]) -> None:
        self.bounds = {}
        ident = attributes.get("id")
        if ident is None:
            self.owner = tag
        elif ident.isdigit() and len(ident) <= 20:
            self.owner = f"{tag} {ident}"
        else:
            self.owner = f"{tag} {shown(ident, 40)}"
        group = "obstacle" if tag in _OBSTACLE_TAGS else tag
        if group in self.counts:
            self.counts[group] += 1
            limit = {
                "obstacle": MAX_OBSTACLES,
                "lanelet": MAX_LANELETS,
                "planningProblem": MAX_PLANNING_PROBLEMS,
            }[group]
            what = _COUNTED[group]
            if self.counts[group] > limit:
                raise InputError(
                    f"Invalid {self.owner} in {self.name}: number {self.counts[group]:,} of the "
                    f"file's {what}; must be <= {limit:,} (the documented limit)."
                )

    def series(self, tag: str) -> None:
        """Check the counts of a trajectory, set or bound that ends."""
        if tag in _SERIES and self.items > MAX_KNOTS:
            raise InputError(
                f"Invalid {self.owner} in {self.name}: its {tag} has {self.items:,} "
                f"{_SERIES[tag]}s; must be <= {MAX_KNOTS:,} (the documented limit)."
            )
        if tag in _BOUNDS and len(self.tags) == 3 and self.tags[1] == "lanelet":
            self.bounds[tag] = self.items
            if len(self.bounds) == 2 and len(set(self.bounds.values())) == 2:
                raise InputError(
                    f"Invalid {self.owner} in {self.name}: its leftBound has "
                    f"{self.bounds['leftBound']:,} points and its rightBound "
                    f"{self.bounds['rightBound']:,}; a lanelet's bounds must have as many."
                )
        if tag in _BOUNDS:
            if self.items > MAX_BOUND_POINTS:
                raise InputError(
                    f"Invalid {self.owner} in {self.name}: its {tag} has {self.items:,} points; "
                    f"must be <= {MAX_BOUND_POINTS:,} (the documented limit)."
                )
            if self.points > MAX_LANELET_POINTS:
                raise InputError(
                    f"Invalid {self.owner} in {self.name}: its {tag} brings the points of the "
                    f"file's lanelet bounds to {self.points:,}; must be <= "
                    f"{MAX_LANELET_POINTS:,} in all (the documented limit)."
                )

    def number(self, tag: str, parent: str, text: str) -> None:
        """Check the number an element holds, if it is geometry or time."""
        if tag in _VALUES:
            if parent == "time":
                self.time_step(tag, text)
                return
            if parent != "orientation":
                return  # a velocity, an acceleration...: the ESCS checks those it uses
        angle = tag == "orientation" or parent == "orientation"
        bound = MAX_ORIENTATION if angle else MAX_COORDINATE
        try:
            number = float(text)  # as commonroad-io reads it
        except ValueError:
            if _blank(text):
                return  # an element of elements, or empty: commonroad-io says what it misses
            number = math.nan
        if _in_bound(number, bound):
            return
        unit = "rad" if angle else "m"
        value = shown(text.strip())
        rule = (
            f"must be finite and within [{-bound:,.0f}, {bound:,.0f}] [{unit}] (the "
            "documented bound)"
            if not math.isnan(number) or text.strip().lower().lstrip("+-") == "nan"
            else f"must be a number [{unit}]"
        )
        raise InputError(f"Invalid {self.owner} in {self.name}: {self.place()} {value}; {rule}.")

    def time_step(self, tag: str, text: str) -> None:
        value = text.strip()
        if not _is_step(_step_of(value)):
            raise InputError(
                f"Invalid {self.owner} in {self.name}: {self.place()} {shown(value)}; must be a "
                f"whole time step in 0..{MAX_TIME_STEP:,} (the documented bound)."
            )
        if tag != "exact" and not _intervals_allowed(self.tags[1], self.tags[2]):
            raise InputError(
                f"Invalid {self.owner} in {self.name}: {self.place()} is an interval; an "
                "obstacle's states need whole time steps (its occupancies may span intervals)."
            )


def _blank(text: str | None) -> bool:
    """Whether a number element's text is blank.

    Such an element is left to commonroad-io, which says what it misses.
    """
    return not text or text.isspace()


def _in_bound(number: float, bound: float) -> bool:
    """Whether a number is within ``[-bound, bound]`` (NaN is not)."""
    return -bound <= number <= bound


def _step_of(value: str) -> int:
    """A stripped text's time step, or -1 if it holds none.

    An ``int`` of at most 20 characters.
    """
    try:
        return int(value) if len(value) <= 20 else -1
    except ValueError:
        return -1


def _is_step(step: int) -> bool:
    """Whether a time step is within ``0..MAX_TIME_STEP``."""
    return 0 <= step <= MAX_TIME_STEP


def _intervals_allowed(top: str, part: str) -> bool:
    """Whether time steps may be intervals within ``top`` / ``part``.

    An obstacle's states need whole steps; its occupancies may span intervals.
    """
    return top not in _OBSTACLE_TAGS or part == "occupancySet"


def _within(texts: list[str | None], bound: float) -> bool:
    """Whether each text is blank or a number in ``[-bound, bound]``.

    As :meth:`_Survey.number` reads each.
    """
    try:
        numbers = [float(text) for text in texts if not _blank(text)]  # type: ignore[arg-type]
    except ValueError:
        return False
    if not numbers:
        return True
    values = np.array(numbers, dtype=np.float64)
    return _in_bound(float(values.min()), bound) and _in_bound(float(values.max()), bound)


def _whole_steps(texts: list[str | None]) -> bool:
    """Whether each text is a whole step in ``0..MAX_TIME_STEP``.

    As :meth:`_Survey.time_step` reads each.
    """
    if not texts:
        return True
    steps = [_step_of((text or "").strip()) for text in texts]
    return _is_step(min(steps)) and _is_step(max(steps))


_ENCODING = re.compile(rb"(?:\xef\xbb\xbf)?<\?xml[^>]*?encoding\s*=\s*[\"']([^\"']*)")
"""The encoding an XML declaration names."""


def _surveyed(data: bytes, name: str) -> tuple[ElementTree.Element, str | None]:
    """The root element, checked by :class:`_Survey`; the version.

    At once where :func:`_cleared` can clear it, else streamed through
    :meth:`_Survey.feed`, which raises at the first breach in document
    order.  Either way the same tree (``ElementTree.fromstring``'s).
    """
    cleared = _cleared(data, name)
    if cleared is not None:
        return cleared
    survey = _Survey(name)
    return survey.feed(data), survey.version


def _cleared(data: bytes, name: str) -> tuple[ElementTree.Element, str | None] | None:
    """The tree of a document breaking no survey rule, or None.

    ElementTree's C parser builds the tree with no Python in between (in
    about a third of the stream's time; with the checks, two thirds), after
    scans of the bytes rule out a
    declaration (``<!`` that opens neither a comment nor a CDATA section: a
    document type, and with it every entity), NUL bytes (an encoding of two
    bytes or more) and a declared encoding other than UTF-8 or ASCII (which
    the scans would not read); the parser reports each namespace declared,
    and XInclude's, or one with whitespace in it, is left to the stream.
    :meth:`_Survey.clears` then checks the tree.  None if anything is in
    doubt (a breach, or a document that is not well-formed): the stream
    says what.
    """
    if b"\0" in data:
        return None
    declared = _ENCODING.match(data)
    if declared and declared.group(1).lower() not in (b"utf-8", b"us-ascii"):
        return None
    if data.count(b"<!") != data.count(b"<!--") + data.count(b"<![CDATA["):
        return None
    try:
        parsed = ElementTree.iterparse(io.BytesIO(data), events=("start-ns",))
        namespaces = [uri for _, (_, uri) in parsed]
    except ElementTree.ParseError:
        return None
    # XInclude's is refused; expat refuses a URI with a space, the stream's separator.
    if any(uri == _XINCLUDE or any(c.isspace() for c in uri) for uri in namespaces):
        return None
    root: ElementTree.Element = parsed.root  # type: ignore[attr-defined]  # documented; not in typeshed
    survey = _Survey(name)
    try:
        if not survey.clears(root):
            return None
    except InputError:
        return None
    return root, survey.version


def _element_tag(tag: str) -> str:
    """ElementTree's name for expat's ``uri local``: ``{uri}local``."""
    if " " in tag:
        uri, local = tag.rsplit(" ", 1)
        return f"{{{uri}}}{local}"
    return tag


_XML_START = re.compile(rb"(?:\xef\xbb\xbf)?[ \t\r\n]*<")
"""How an XML document begins: a byte-order mark and white space at most, then markup."""
PROTOBUF_SUFFIX = ".pb"
"""The suffix of CommonRoad's protobuf files; any other is read as XML."""
SUFFIXES = (".xml", PROTOBUF_SUFFIX)
"""The suffixes the command line reads as CommonRoad scenarios (any other as TOML)."""


def _is_protobuf(suffix: str, data: bytes, name: str) -> bool:
    """Whether the file is in protobuf format, by suffix and content.

    Raises
    ------
    InputError
        If a ``.pb`` file is empty or holds XML, or an XML file holds no text.
    """
    xml = _XML_START.match(data) is not None  # the start alone, not a copy of the file
    if suffix.lower() == PROTOBUF_SUFFIX:
        if not data:
            raise InputError(
                f"Invalid scenario {name}: empty; a .pb file must hold a CommonRoad scenario "
                "in protobuf format."
            )
        if xml:
            raise InputError(
                f"Invalid scenario {name}: XML text; a .pb file must hold a CommonRoad scenario "
                "in protobuf format (name an XML scenario .xml)."
            )
        return True
    if not xml:
        raise InputError(
            f"Invalid scenario {name}: not a CommonRoad scenario (not XML text; one in "
            f"protobuf format is read from a {PROTOBUF_SUFFIX} file)."
        )
    return False


def _protobuf_sizes(message: Any, name: str) -> None:
    """A protobuf scenario's sizes, against the XML reader's limits.

    Before commonroad-io builds anything: the lanelets, the obstacles and the
    planning problems, each bound's points and all of them, each obstacle's
    states or occupancies, and every polygon's points.
    """

    def limit(what: str, count: int, most: int) -> None:
        if count > most:
            raise InputError(
                f"Invalid scenario {name}: {count:,} {what}; must be <= {most:,} (the "
                "documented limit)."
            )

    limit("lanelets", len(message.lanelets), MAX_LANELETS)
    obstacles = (
        len(message.static_obstacles) + len(message.dynamic_obstacles)
        + len(message.environment_obstacles) + len(message.phantom_obstacles)
    )  # fmt: skip
    limit(_COUNTED["obstacle"], obstacles, MAX_OBSTACLES)
    limit("planning problems", len(message.planning_problems), MAX_PLANNING_PROBLEMS)
    points = 0
    for lanelet in message.lanelets:
        for bound in (lanelet.left_bound, lanelet.right_bound):
            limit(f"points of lanelet {lanelet.lanelet_id}'s bound", len(bound.points),
                  MAX_BOUND_POINTS)  # fmt: skip
            points += len(bound.points)
    limit("points of the lanelets' bounds", points, MAX_LANELET_POINTS)
    corners = [0]

    def shape(each: Any) -> None:  # a shape group holds shapes; each polygon counts
        if each.HasField("polygon"):
            limit("points of one polygon", len(each.polygon.vertices), MAX_POLYGON_POINTS)
            corners[0] += len(each.polygon.vertices)
        for inner in each.shape_group.shapes:
            shape(inner)

    for obstacle in message.dynamic_obstacles:
        states = obstacle.trajectory_prediction.trajectory.states
        limit(f"states of dynamic obstacle {obstacle.dynamic_obstacle_id}", len(states), MAX_KNOTS)
        for state in states:
            shape(state.shape)
        sets = [obstacle.set_based_prediction]
        for occupancies in (s.occupancy_set.occupancies for s in sets):
            limit(f"occupancies of dynamic obstacle {obstacle.dynamic_obstacle_id}",
                  len(occupancies), MAX_KNOTS)  # fmt: skip
            for occupancy in occupancies:
                shape(occupancy.shape)
        shape(obstacle.shape)
    for phantom in message.phantom_obstacles:
        occupancies = phantom.prediction.occupancy_set.occupancies
        limit(f"occupancies of phantom obstacle {phantom.obstacle_id}", len(occupancies),
              MAX_KNOTS)  # fmt: skip
        for occupancy in occupancies:
            shape(occupancy.shape)
    for standing in message.static_obstacles:
        shape(standing.shape)
    for environment in message.environment_obstacles:
        shape(environment.obstacle_shape)
    limit("points of the obstacles' polygons", corners[0], MAX_LANELET_POINTS)


def _protobuf_as_xml(data: bytes, name: str) -> bytes:
    """A protobuf scenario as commonroad-io writes it in XML.

    Every digit is kept.  Its sizes are counted first (:func:`_protobuf_sizes`); the XML then takes
    the survey and the reader of every XML file.
    """
    from commonroad.common.reader.file_reader_protobuf import CommonRoadFactory
    from commonroad.common.writer import file_writer_xml
    from commonroad.common.writer.file_writer_interface import precision
    from commonroad.scenario_definition.protobuf_format.generated_scripts import (
        commonroad_pb2,
    )
    from google.protobuf.message import DecodeError

    message = commonroad_pb2.CommonRoad()
    try:
        message.ParseFromString(data)
    except (DecodeError, RuntimeError, ValueError) as error:
        raise InputError(
            f"Invalid scenario {name}: not a CommonRoad scenario in protobuf format "
            f"({shown(str(error) or type(error).__name__, 120)})."
        ) from None
    if not message.HasField("information"):
        raise InputError(
            f"Invalid scenario {name}: not a CommonRoad scenario in protobuf format (it holds "
            "no scenario information)."
        )
    _protobuf_sizes(message, name)
    try:
        with _quietly():
            decimals = precision.decimals  # process-wide: the solution writer's too
            try:
                scenario, problems = CommonRoadFactory.create_from_message(message, False)
                # repr's digits (the shortest that read back the same double) are kept
                writer = file_writer_xml.XMLFileWriter(scenario, problems, decimal_precision=30)
                writer._write_header()
                writer._add_all_objects_from_scenario()
                writer._add_all_planning_problems_from_planning_problem_set()
                xml: bytes = writer._dump()
            finally:
                precision.decimals = decimals
    except Exception as error:
        raise _unreadable(name, error) from None
    return xml


@contextlib.contextmanager
def _quietly() -> Iterator[None]:
    """commonroad-io at work, under its lock, quiet."""
    quiet = logging.getLogger("commonroad")
    with _COMMONROAD_LOCK, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # e.g. scenario ids that do not parse
        level = quiet.level
        quiet.setLevel(logging.ERROR)  # e.g. "Unknown country: Default traffic sign IDs"
        try:
            yield
        finally:
            quiet.setLevel(level)


def _unreadable(name: str, error: Exception) -> InputError:
    """What commonroad-io said of a file it cannot read."""
    text = str(error)
    reason = text.splitlines()[0][:200] if text.strip() else type(error).__name__
    return InputError(
        f"Invalid scenario {name}: not a CommonRoad scenario commonroad-io can read ({reason})."
    )


def _read(reader: Any, data: bytes, name: str) -> tuple[Any, Any]:
    """The scenario and planning problems of the surveyed bytes."""
    from commonroad.common.util import FileFormat

    try:
        with _quietly():
            scenario, problems = reader.CommonRoadFileReader(
                data, file_format=FileFormat.XML
            ).open()
    except Exception as error:
        where = _schema_error(data)  # a line and an element to name, where the schema says
        if where is not None:
            raise InputError(f"Invalid scenario {name}: {where}.") from None
        raise _unreadable(name, error) from None
    return scenario, problems


def _schema_error(data: bytes) -> str | None:
    """The first error of CommonRoad's own XML schema, or None.

    commonroad-io ships the schema of the 2020a format; a file of that
    format that it cannot read is validated against it (lxml, with no
    entities and no network) to name the line and the element.  Files of
    other formats, and files the schema accepts, give None.
    """
    from importlib import resources

    try:
        from lxml import etree

        parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
        document = etree.fromstring(data, parser)
        if document.get("commonRoadVersion") != "2020a":
            return None
        schema_file = resources.files("commonroad.scenario_definition").joinpath(
            "xml_definition_files", "XML_commonRoad_XSD.xsd"
        )
        schema = etree.XMLSchema(etree.fromstring(schema_file.read_bytes(), parser))
    except Exception:  # no schema to hand: say what commonroad-io said
        return None
    if schema.validate(document):
        return None
    first = schema.error_log[0]
    message = " ".join(str(first.message).split())[:200].rstrip(".")
    return f"line {first.line}: {message}"


@dataclass(frozen=True, slots=True, kw_only=True)
class CommonRoadSituation:
    """One situation of a CommonRoad file, made ready to plan.

    A situation is the file's scene seen by one vehicle (the planning
    problem's, or a recorded one, ``ego``) at one time step: its
    :attr:`scenario` is the :class:`~escs.planning.planner.PlanScenario`
    that :func:`~escs.planning.planner.plan` takes, in the vehicle's frame,
    as :func:`~escs.planning.scenario_file.load_scenario` returns one for a
    TOML file; the rest is what the file adds (its frame, time step,
    lanelets and planning problems).

    Attributes
    ----------
    scenario : PlanScenario
        The scenario in the vehicle's frame.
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
    document : CommonRoadDocument
        The file read: :attr:`source`, :attr:`dt`, :attr:`lanelets`,
        :attr:`edges`, :attr:`commonroad` and :attr:`problems` are its.
    vehicle_type : str
        The CommonRoad vehicle type planned, and declared in a solution.
    """

    scenario: PlanScenario
    start_step: int
    end_time: float
    origin: tuple[float, float, float]
    planning_problem: int | None
    ego: int | None
    document: CommonRoadDocument = field(repr=False)
    vehicle_type: str = DEFAULT_VEHICLE_TYPE

    @property
    def source(self) -> str:
        """The file's name."""
        return self.document.name

    @property
    def dt(self) -> float:
        """The scenario's time step [s]."""
        return self.document.records.dt

    @property
    def lanelets(self) -> tuple[FloatArray, ...]:
        """Each lanelet's polygon, in the file's frame [m]."""
        return self.document.lanelets

    @property
    def edges(self) -> FloatArray:
        """The lanelets' union's boundary as segments ``(n, 2, 2)`` [m].

        In the scenario's frame; computed once a file.
        """
        return self.document.edges

    @property
    def commonroad(self) -> Any:
        """The commonroad-io ``Scenario`` (read when first asked)."""
        return self.document.commonroad

    @property
    def problems(self) -> Any:
        """The commonroad-io ``PlanningProblemSet`` of the file, or None."""
        return self.document.problems

    def with_candidates(self, candidates: Sequence[Trajectory]) -> CommonRoadSituation:
        """The same road with these trajectories as its only candidates.

        Parameters
        ----------
        candidates : sequence of Trajectory
            Trajectories of the vehicle's centre in the scenario's frame
            (what ``escs plan --json`` prints for it), times from the
            planning start [s].

        Returns
        -------
        CommonRoadSituation
            The road, planning them in the vehicle's frame.
        """
        heading = self.origin[2]
        length = self.scenario.vehicle.length
        cx, cy, _ = self.origin
        # The road's edge as far as any candidate goes (the arcs' reach was kept on load).
        reach = max(float(np.hypot(t.x - cx, t.y - cy).max()) for t in candidates)
        grown = math.sqrt(2.0) * self.scenario.clearance  # how far a grown segment reaches
        boundary = self._boundary_within(reach + length + _REACH_MARGIN + grown)
        local = []
        for trajectory in candidates:
            points = _to_frame(np.stack([trajectory.x, trajectory.y], -1), self.origin, length)
            local.append(
                replace(
                    trajectory,
                    x=points[:, 0],
                    y=points[:, 1],
                    orientation=np.asarray(trajectory.orientation) - heading,
                )
            )
        scenario = replace(
            self.scenario, steering_angles=(), candidates=tuple(local), obstacles=boundary
        )
        return replace(self, scenario=scenario)

    def _boundary_within(self, reach: float) -> tuple[Obstacle, ...]:
        """The obstacles, the road's edge within ``reach`` [m]."""
        kept = tuple(o for o in self.scenario.obstacles if o.kind != "road_boundary")
        edge = _boundary(
            self.edges, self.origin, self.scenario.vehicle.length, reach, self.document.edge_index
        )
        if len(kept) + len(edge) > MAX_OBSTACLES:
            raise InputError(
                f"Invalid candidates for {self.source}: they reach {reach:.0f} m, where "
                f"{len(kept):,} obstacles and {len(edge):,} road-boundary segments make more "
                f"than {MAX_OBSTACLES:,} (the documented limit)."
            )
        return kept + tuple(edge) if self.lanelets else kept

    def to_world(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Points of the vehicle's frame in the scenario's frame [m]."""
        cx, cy, heading = self.origin
        # The vehicle's centre sits length / 2 behind the frame's origin.
        u = np.asarray(x, dtype=np.float64) + self.scenario.vehicle.length / 2
        v = np.asarray(y, dtype=np.float64)
        du, dv = rotated(u, v, math.cos(heading), math.sin(heading))
        return cx + du, cy + dv


def _to_frame(points: FloatArray, origin: tuple[float, float, float], length: float) -> FloatArray:
    """Points of the scenario's frame in the vehicle's frame [m]."""
    cx, cy, heading = origin
    c, s = math.cos(heading), math.sin(heading)
    dx, dy = points[..., 0] - cx, points[..., 1] - cy
    return np.stack([c * dx + s * dy - length / 2, -s * dx + c * dy], axis=-1)


def _kind(obstacle: recording.Recorded) -> str:
    kind = obstacle.type  # a phantom obstacle has none
    return OBSTACLE_TYPES.get(kind, "unknown") if kind is not None else "unknown"


def _span(time_step: recording.Time) -> tuple[int, int]:
    """First and last step of a time step or an interval of them."""
    if isinstance(time_step, tuple):
        return time_step
    return time_step, time_step


def _recorded(obstacle: recording.Recorded) -> tuple[int, int]:
    """First and last time step of an obstacle's recording.

    An environment obstacle stands from step 0; a phantom one is recorded by
    its occupancies only.
    """
    initial = obstacle.initial
    spans = [_span(initial.time)] if initial is not None else []
    if obstacle.trajectory is not None:
        spans.append(_span(obstacle.trajectory[-1].time))
    elif obstacle.occupancies is not None:
        spans.extend(_span(o.time) for o in obstacle.occupancies)
    if not spans:
        return 0, 0
    return spans[0][0], max(last for _, last in spans)


def _gone(obstacle: recording.Recorded, start: int, span: tuple[int, int]) -> bool:
    """Whether a recorded obstacle has left before the start step.

    One with no prediction stands for ever if static (or environment), is
    recorded at its first step only if dynamic, and is nothing if phantom.
    ``span`` is its :func:`_recorded`.
    """
    role = obstacle.role
    if not obstacle.predicted:
        if role == "phantom":
            return True
        return role not in ("static", "environment") and span[0] < start
    return span[1] < start


def _states(obstacle: recording.Recorded) -> list[recording.State]:
    """The initial state and the predicted ones, in time."""
    assert obstacle.initial is not None
    return [obstacle.initial, *(obstacle.trajectory or ())]


def _state_at(obstacle: recording.Recorded, step: int) -> recording.State | None:
    """The recorded state at a time step, or None."""
    assert obstacle.initial is not None
    if _span(obstacle.initial.time)[0] == step:
        return obstacle.initial
    return next((s for s in obstacle.trajectory or () if _span(s.time)[0] == step), None)


def _near(points: FloatArray, steps: Any) -> FloatArray:
    """Points in the vehicle's frame, checked to lie in its world.

    ``steps`` is the time step of the points, or of each (a sequence).
    """
    far = ~(np.abs(points) <= WORLD)
    if np.any(far):
        index = np.unravel_index(int(np.argmax(far)), far.shape)
        step = steps if isinstance(steps, int) else steps[int(index[0])]
        raise InputError(  # load_commonroad names the obstacle and the file
            f"at step {step} it lies {float(np.abs(points[index])):,.0f} m from the vehicle's "
            f"start along an axis of the vehicle's frame; must be <= {WORLD:,.0f} (the "
            "planner's world)."
        )
    return points


@dataclass(frozen=True, slots=True)
class _Track:
    """A rectangle's recorded states, in time, as arrays.

    ``steps`` their time steps, ``centres`` their positions (the file's
    frame) [m], ``headings`` their orientations [rad], ``exact`` whether
    each is a point with a heading (:attr:`~escs.planning.recording.State.exact`).
    """

    steps: npt.NDArray[np.int64]
    centres: FloatArray
    headings: FloatArray
    exact: npt.NDArray[np.bool_]


def _track(obstacle: recording.Recorded) -> _Track | None:
    """The states of a rectangle that follows a trajectory.

    None for any other obstacle (:func:`_obstacle` takes it its own way).
    """
    if obstacle.trajectory is None or not isinstance(obstacle.shape, recording.Rectangle):
        return None
    states = _states(obstacle)
    exact = [s.exact for s in states]
    return _Track(
        steps=np.array([_span(s.time)[0] for s in states], dtype=np.int64),
        centres=np.array(
            [s.position if e else (0.0, 0.0) for s, e in zip(states, exact, strict=True)],
            dtype=np.float64,
        ).reshape(-1, 2),
        headings=np.array(
            [s.orientation if e else 0.0 for s, e in zip(states, exact, strict=True)],
            dtype=np.float64,
        ),
        exact=np.array(exact, dtype=np.bool_),
    )


def _obstacle(
    obstacle: recording.Recorded,
    origin: tuple[float, float, float],
    length: float,
    start: int,
    dt: float,
    track: _Track | None = None,
    span: tuple[int, int] | None = None,
) -> Obstacle | tuple[_Track, npt.NDArray[np.bool_]] | None:
    """One CommonRoad obstacle in the vehicle's frame.

    A rectangle following exact states comes back as its track and the
    states kept from ``start`` (:func:`_poses` moves all of them at once);
    None for one whose occupancy is taken step by step (:func:`_occupied`).
    ``track`` is its :func:`_track` and ``span`` its :func:`_recorded`, if
    read before.
    """
    role = obstacle.role
    kind = _kind(obstacle)
    label = obstacle.label
    people = 1 if kind == "pedestrians" else None
    if role == "phantom":
        return None
    if role == "environment":
        shape, first, last = obstacle.shape, 0, 0  # in the scenario's frame
    else:
        first, last = _recorded(obstacle) if span is None else span
        standing = not obstacle.predicted and first <= start
        shape = obstacle.start if role == "static" or standing else None
    if shape is not None:
        if isinstance(shape, recording.Rectangle):  # its heading tells the impact areas apart
            centre = _near(
                _to_frame(np.asarray(shape.center, dtype=np.float64), origin, length), first
            )
            return Obstacle(
                kind=kind,  # type: ignore[arg-type]
                centre=(float(centre[0]), float(centre[1])),
                heading=float(shape.orientation) - origin[2],
                length=float(shape.length),
                width=float(shape.width),
                label=label,
                count=people,
            )
        corners = _near(_to_frame(recording.vertices(shape), origin, length), first)
        return Obstacle(
            kind=kind,  # type: ignore[arg-type]
            outline=tuple(map(tuple, corners)),
            label=label,
            count=people,
        )
    if last < start:
        return None
    track = _track(obstacle) if track is None else track
    if track is None:
        return None  # not a rectangle following a trajectory: see _occupied
    kept = track.steps >= start
    if not track.exact[kept].all():
        return None  # uncertain: see _occupied
    return track, kept


def _poses(
    tracks: Sequence[tuple[_Track, npt.NDArray[np.bool_]]],
    origin: tuple[float, float, float],
    length: float,
    start: int,
    dt: float,
) -> list[FloatArray]:
    """Rectangles' states from ``start``, as poses.

    Poses ``(t, x, y, heading)`` of each track's kept states
    (:func:`_obstacle`), in the vehicle's frame, all moved at once; a
    rectangle with one state left is there for one step.

    Raises
    ------
    _BodyError
        For the first rectangle beyond the planner's world.
    """
    if not tracks:
        return []
    steps = np.concatenate([track.steps[kept] for track, kept in tracks])
    sizes = [int(np.count_nonzero(kept)) for _, kept in tracks]
    centres = _to_frame(
        np.concatenate([track.centres[kept] for track, kept in tracks]), origin, length
    )
    ends = np.cumsum(sizes).tolist()
    spans = list(zip([0, *ends[:-1]], ends, strict=True))
    if not (np.abs(centres) <= WORLD).all():
        for k, (a, b) in enumerate(spans):
            try:
                _near(centres[a:b], steps[a:b])
            except InputError as error:
                raise _BodyError(str(error), index=k) from None
    headings = np.concatenate([track.headings[kept] for track, kept in tracks]) - origin[2]
    table = np.column_stack([(steps - start) * dt, centres, headings])
    poses = []
    for a, b in spans:
        if b - a == 1:  # there for one step
            twice = table[[a, a]]
            twice[1, 0] += dt
            poses.append(twice)
        else:
            poses.append(table[a:b])
    return poses


def _template(obstacle: recording.Recorded, sized: bool) -> Obstacle:
    """An obstacle's kind, size, id and people, checked.

    The size is the rectangle's if ``sized``.

    Checked as an :class:`Obstacle` at the frame's origin; the builders of
    :mod:`escs.planning.world` give it its places.
    """
    kind = _kind(obstacle)
    shape = obstacle.shape if sized else None  # a phantom obstacle has none
    assert shape is None or isinstance(shape, recording.Rectangle)
    return Obstacle(
        kind=kind,  # type: ignore[arg-type]
        centre=(0.0, 0.0),
        length=None if shape is None else shape.length,
        width=None if shape is None else shape.width,
        label=obstacle.label,
        count=1 if kind == "pedestrians" else None,
    )


def _occupied(obstacle: recording.Recorded) -> list[tuple[int, int, recording.Shape]]:
    """Each occupancy of an obstacle: first and last step, shape.

    One pass over the prediction's time steps, keeping at each step the
    occupancy ``occupancy_at_time`` finds there: the initial state's at its
    step, else the first; none before the initial state, nor after a
    trajectory's last state.  An occupancy over an interval of steps is kept
    whole.  Only then are the shapes taken (commonroad-io computes a
    trajectory's occupancies from its states, one each, in order).  In the
    order of their steps.
    """
    trajectory = obstacle.trajectory
    first: int | None = None
    last: int | None = None
    exact: dict[int, int | None] = {}  # step -> index of its occupancy; None: the initial state's
    spans: list[tuple[int, int, int | None]] = []
    if obstacle.initial is not None:
        first, last = _recorded(obstacle)
        exact[first] = None
    if trajectory is not None:
        times = [_span(state.time) for state in trajectory]
    else:
        times = [_span(o.time) for o in obstacle.occupancies or ()]
    for index, (low, high) in enumerate(times):
        if first is not None and high < first:
            continue
        if trajectory is not None and last is not None and low > last:
            continue
        if low == high:
            exact.setdefault(low, index)
        else:
            spans.append((low if first is None else max(low, first), high, index))
    spans.extend((step, step, index) for step, index in exact.items())
    spans.sort(key=lambda span: span[:2])
    start = obstacle.start
    return [
        (low, high, start if index is None else obstacle.occupancy(index))  # type: ignore[misc]
        for low, high, index in spans
    ]


@dataclass(frozen=True, slots=True)
class _Pieces:
    """An obstacle's occupancies, in the file's frame.

    As :func:`_occupied` reads them.

    ``lows``, ``highs`` their first and last steps; ``means`` the mean of
    each one's vertices [m]; ``hulls`` the convex hulls about them,
    concatenated, ``sizes`` each hull's vertices.
    """

    lows: npt.NDArray[np.int64]
    highs: npt.NDArray[np.int64]
    means: FloatArray
    hulls: FloatArray
    sizes: npt.NDArray[np.int64]


def _pieces(obstacle: recording.Recorded) -> _Pieces:
    """An obstacle's occupancies, read once (:class:`_Pieces`)."""
    spans = _occupied(obstacle)
    shapes = [recording.vertices(shape) for _, _, shape in spans]
    means = np.array([points.mean(axis=0) for points in shapes]).reshape(-1, 2)
    # The hull of each about its mean: of the same points open and counter-clockwise, which
    # convex_hulls turns its short way where they are a convex polygon already (most are).
    rings = _counter_clockwise(
        [_open(points - mean) for points, mean in zip(shapes, means, strict=True)]
    )
    hulls, sizes = convex_hulls(
        np.concatenate(rings) if rings else np.zeros((0, 2)),
        np.array([len(ring) for ring in rings], dtype=np.int64),
    )
    return _Pieces(
        lows=np.array([low for low, _, _ in spans], dtype=np.int64),
        highs=np.array([high for _, high, _ in spans], dtype=np.int64),
        means=means,
        hulls=hulls,
        sizes=sizes,
    )


def _open(points: FloatArray) -> FloatArray:
    """A polygon's points without a closing repeat."""
    if len(points) > 1 and points[0, 0] == points[-1, 0] and points[0, 1] == points[-1, 1]:
        return points[:-1]
    return points


def _counter_clockwise(rings: list[FloatArray]) -> list[FloatArray]:
    """Open polygons' points, each counter-clockwise.

    The same points (a hull is of the set), as :func:`convex_hulls` takes a
    convex polygon its short way.  One with a point twice (no convex
    polygon) keeps its order: the hull keeps the first of equal points
    (0.0 or -0.0).
    """
    kept = [k for k, ring in enumerate(rings) if len(ring)]
    if not kept:
        return rings
    sizes = np.array([len(rings[k]) for k in kept], dtype=np.int64)
    areas = twice_areas(np.concatenate([rings[k] for k in kept]), sizes)
    for k in (kept[j] for j in np.flatnonzero(areas < 0).tolist()):
        ring = rings[k]
        if len(set(map(tuple, ring.tolist()))) == len(ring):
            rings[k] = ring[::-1]
    return rings


def _occupancies(
    pieces: Sequence[_Pieces],
    origin: tuple[float, float, float],
    length: float,
    start: int,
    dt: float,
    before: npt.NDArray[np.int64],
) -> tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64], FloatArray, FloatArray]:
    """Obstacles by their occupancy at each step.

    In the vehicle's frame.

    For uncertain positions, set-based predictions and shapes other than a
    rectangle: the convex hull of the occupancy of step ``k`` is there from
    ``k`` to ``k + 1``, moving on from its place at ``k`` towards the next
    step's occupancy (:func:`_velocities`); that of an interval of steps
    ``[a, b]`` stands from ``a`` to ``b + 1``.  Each encloses every place
    the file allows at its step.
    ``before`` holds the plan's other obstacles before each, for the limit
    :data:`~escs._validation.MAX_OBSTACLES`.

    Returns
    -------
    counts : ndarray
        Occupancies left at ``start``, of each obstacle.
    points, sizes, windows : ndarray
        Their polygons about their vertices' means (concatenated), each
        one's points, and each one's ``(t0, t1, x, y)``, for
        :func:`~escs.planning.world.standing_pieces`.
    velocities : ndarray
        Each one's velocity over its window (N, 2) (:func:`_velocities`)
        [m/s].

    Raises
    ------
    _BodyError
        For the first obstacle that brings the plan beyond the limit, or
        with a polygon beyond the planner's world.
    """
    lows, highs, means, hulls, sizes = (
        np.concatenate(parts)
        for parts in zip(
            *((p.lows, p.highs, p.means, p.hulls, p.sizes) for p in pieces), strict=True
        )
    )
    owner = np.repeat(np.arange(len(pieces)), [len(p.lows) for p in pieces])
    kept = highs >= start
    counts = np.bincount(owner[kept], minlength=len(pieces))
    total = before + np.cumsum(counts)  # the plan's obstacles up to each
    for k in np.flatnonzero(total > MAX_OBSTACLES)[:1].tolist():
        raise _BodyError(
            f"its {counts[k]:,} occupancies from step {start}, each an obstacle of the plan (it "
            "is not a rectangle following exact states), bring the plan to "
            f"{total[k]:,} obstacles; must be <= {MAX_OBSTACLES:,} (the documented limit).",
            index=k,
        )
    steps = np.maximum(lows[kept], start)
    highs = highs[kept]
    centres = _to_frame(means[kept], origin, length)
    # The hulls turned into the frame about their means, then checked where they lie.
    dx, dy = hulls[np.repeat(kept, sizes)].T
    sizes = sizes[kept]
    c, s = math.cos(origin[2]), math.sin(origin[2])
    about = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)
    at = np.repeat(steps, sizes)
    try:
        _near(about + np.repeat(centres, sizes, axis=0), at)
    except InputError as error:
        far = ~(np.abs(about + np.repeat(centres, sizes, axis=0)) <= WORLD).all(axis=1)
        index = int(np.repeat(owner[kept], sizes)[int(np.argmax(far))])
        raise _BodyError(str(error), index=index) from None
    t0 = (steps - start) * dt
    t1 = np.where(highs == steps, t0 + dt, (highs + 1 - start) * dt)
    return (
        counts,
        about,
        sizes,
        np.column_stack([t0, t1, centres]),
        _velocities(about, sizes, centres, lows[kept], highs, owner[kept], dt),
    )


def _velocities(
    about: FloatArray,
    sizes: npt.NDArray[np.int64],
    centres: FloatArray,
    lows: npt.NDArray[np.int64],
    highs: npt.NDArray[np.int64],
    owner: npt.NDArray[np.int64],
    dt: float,
) -> FloatArray:
    """Each occupancy's velocity over its step [m/s].

    From the area centroid of its hull to that of the next occupancy of one
    step of the same obstacle, over the steps between them (occupancies
    over an interval of steps stand, and are passed over).  The first of a
    run of three or more moves as the second does: the first is often the
    initial state's own shape, and the sets after it grow, so that their
    centroids lag behind it.  The last stands, as a recording ends at its
    last state.
    At most :data:`~escs.planning.world.MAX_BODY_SPEED`.
    """
    velocity = np.zeros((len(centres), 2))
    exact = np.flatnonzero(lows == highs)
    if len(exact) < 2:
        return velocity
    centroid = centres[exact] + _centroids(about[np.repeat(lows == highs, sizes)], sizes[exact])
    step = lows[exact]
    pair = (owner[exact][1:] == owner[exact][:-1]) & (step[1:] > step[:-1])
    ahead = np.flatnonzero(pair)  # among the exact ones: this one and the next
    span = (step[ahead + 1] - step[ahead]) * dt
    with np.errstate(over="ignore", invalid="ignore"):
        velocity[exact[ahead]] = (centroid[ahead + 1] - centroid[ahead]) / span[:, None]
    after_one = np.r_[False, pair[:-1]]  # the one before pairs with this one
    before_one = np.r_[pair[1:], False]  # the next pairs with the one after it
    first = ahead[~after_one[ahead] & before_one[ahead]]
    velocity[exact[first]] = velocity[exact[first + 1]]
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    velocity[~np.isfinite(speed)] = 0.0  # a step too short to tell: it stands
    fast = np.isfinite(speed) & (speed > _FASTEST)
    velocity[fast] *= (_FASTEST / speed[fast])[:, None]
    return velocity


_FASTEST = MAX_BODY_SPEED * (1.0 - 1e-9)  # an occupancy's speed, checked after rounding


def _centroids(points: FloatArray, sizes: npt.NDArray[np.int64]) -> FloatArray:
    """Each polygon's area centroid (N, 2) [m].

    Its points' mean where it has no area.
    """
    firsts, after, cross = shoelace_terms(points, sizes)
    x, y = points[:, 0], points[:, 1]
    xn, yn = x[after], y[after]
    twice = np.add.reduceat(cross, firsts)  # twice the signed area
    mean = np.column_stack([np.add.reduceat(x, firsts), np.add.reduceat(y, firsts)])
    mean /= sizes[:, None]
    flat = ~(np.abs(twice) > 1e-12 * np.maximum(np.add.reduceat(x * x + y * y, firsts), 1.0))
    moments = np.column_stack(
        [np.add.reduceat((x + xn) * cross, firsts), np.add.reduceat((y + yn) * cross, firsts)]
    )
    centroid: FloatArray = mean.copy()
    area = ~flat
    centroid[area] = moments[area] / (3.0 * twice[area, None])
    return centroid


def _edges(lanelets: Sequence[FloatArray]) -> FloatArray:
    """The drivable area's boundary as segments (the file's frame)."""
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    # Adjacent lanelets leave gaps of rounding between them: close those under 10 cm, and
    # drop holes smaller than a square metre, so that only the true edge remains.
    grown = unary_union([Polygon(p).buffer(_SEAM) for p in lanelets if len(p) >= 3])
    area = grown.buffer(-_SEAM)
    parts = list(getattr(area, "geoms", [area]))
    pieces = [np.zeros((0, 2, 2))]
    for part in parts:
        holes = [ring for ring in part.interiors if Polygon(ring).area >= 1.0]
        for ring in [part.exterior, *holes]:
            points = np.asarray(ring.simplify(0.01).coords, dtype=np.float64).reshape(-1, 2)
            pieces.append(np.stack([points[:-1], points[1:]], axis=1))
    return np.concatenate(pieces)


class EdgeIndex:
    """The road's edge, its segments found near a point quickly.

    A k-d tree (:class:`scipy.spatial.cKDTree`) of points along every
    segment, at most ``spacing`` apart: a segment within ``r`` of a point
    has one of its points within ``r + spacing / 2``, so a query of that
    radius finds every such segment (and a few more, which the exact
    distance then drops).  Built once per file; a query costs about the
    segments near it, not all of the file's.

    Parameters
    ----------
    edges : ndarray
        (N, 2, 2): the segments' ends [m] (:func:`_edges`).
    smallest : int, optional
        Fewer segments are not indexed: measuring them all is as fast.
    """

    def __init__(self, edges: FloatArray, smallest: int = 1_000) -> None:
        self.edges = edges
        self.tree: Any = None
        self.spacing = EDGE_SPACING
        self.owner = np.zeros(0, dtype=np.int64)
        if len(edges) < smallest:
            return
        from scipy.spatial import cKDTree

        a, b = edges[:, 0], edges[:, 1]
        lengths = np.hypot(*(b - a).T)
        # Points at most EDGE_SPACING apart, fewer on a file whose edge is very long.
        self.spacing = max(EDGE_SPACING, float(lengths.sum()) / MAX_EDGE_POINTS)
        pieces = np.ceil(lengths / self.spacing).astype(np.int64)
        counts = pieces + 1
        self.owner = np.repeat(np.arange(len(edges)), counts)
        along = np.arange(len(self.owner)) - np.repeat(np.cumsum(counts) - counts, counts)
        share = along / np.repeat(np.maximum(pieces, 1), counts)
        points = a[self.owner] + share[:, None] * (b - a)[self.owner]
        self.tree = cKDTree(points.reshape(-1, 2))

    def near(self, centre: FloatArray, reach: float) -> npt.NDArray[np.int64]:
        """The segments within ``reach`` of ``centre``, and a few more.

        Their indices, in the order of :attr:`edges`.
        """
        if self.tree is None:
            return np.arange(len(self.edges))
        found = self.tree.query_ball_point(centre, reach + 0.5 * self.spacing + 1e-6)
        return np.unique(self.owner[np.asarray(found, dtype=np.int64)])


EDGE_SPACING = 10.0
"""Largest spacing of the points that index the road's edge [m]."""

MAX_EDGE_POINTS = 2_000_000
"""Most points that index a file's road edge (the spacing grows beyond)."""


def _boundary(
    edges: FloatArray,
    origin: tuple[float, float, float],
    length: float,
    reach: float,
    index: EdgeIndex | None = None,
) -> list[Obstacle]:
    """The boundary's segments (:func:`_edges`) within reach.

    ``index``, an :class:`EdgeIndex` of ``edges``, finds them without
    measuring every segment's distance.
    """
    a, b = edges[:, 0], edges[:, 1]
    centre = np.array(origin[:2])
    # Distance of each segment from the start, to keep what is reachable.
    near = np.arange(len(edges)) if index is None else index.near(centre, reach)
    a0, d = a[near], b[near] - a[near]
    t = np.clip(
        np.einsum("ij,ij->i", centre - a0, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-12),
        0,
        1,
    )
    near = near[np.hypot(*(a0 + t[:, None] * d - centre).T) <= reach]
    ends = _to_frame(edges[near], origin, length)  # (segment, end, axis), all at once
    for j in np.flatnonzero(~(np.abs(ends) <= WORLD).all(axis=(1, 2))).tolist():
        # A long straight edge: cut to three reaches of the start, which keeps its point
        # nearest to any place within reach (and so every contact).
        k = int(near[j])
        ends[j] = _to_frame(_clip(a[k], b[k], centre, 3 * reach), origin, length)
    # np.allclose's test, per segment: ends that coincide are no segment.
    same = (np.abs(ends[:, 0] - ends[:, 1]) <= 1e-8 + 1e-5 * np.abs(ends[:, 1])).all(axis=1)
    return road_segments(ends[~same])


def _clip(a: FloatArray, b: FloatArray, centre: FloatArray, radius: float) -> FloatArray:
    """The part of segment ``a``-``b`` within a disc it crosses."""
    d, f = b - a, a - centre
    dd = max(float(np.dot(d, d)), 1e-300)
    half = float(np.dot(f, d)) / dd
    root = math.sqrt(max(half * half - (float(np.dot(f, f)) - radius * radius) / dd, 0.0))
    t0, t1 = max(-half - root, 0.0), min(-half + root, 1.0)
    return np.array([a + t0 * d, a + t1 * d])


def type_vehicle(vehicle_type: str) -> Vehicle:
    """A CommonRoad vehicle type's size and wheelbase, as a Vehicle.

    From the type's parameter set in commonroad-vehicle-models (length
    ``l``, width ``w``, centre of gravity to the front and rear axles ``a``,
    ``b``): the wheelbase is ``a + b`` and the front overhang ``l / 2 - a``,
    the centre of gravity at the rectangle's centre, as CommonRoad places a
    vehicle's shape on its position.  The masses stay the paper's (the crash
    model's vehicle); only the body and the steering geometry change.

    Raises
    ------
    escs.InputError
        If ``vehicle_type`` is not one of :data:`VEHICLE_TYPES`.
    """
    if vehicle_type not in VEHICLE_TYPES:
        raise InputError(
            f"Invalid vehicle-type {shown(vehicle_type)}: must be one of "
            f"{', '.join(VEHICLE_TYPES)} (CommonRoad's vehicle types)."
        )
    return _type_vehicle(VEHICLE_TYPES.index(vehicle_type) + 1)


@functools.cache
def _type_vehicle(number: int) -> Vehicle:
    """The Vehicle of parameter set ``number``, read once."""
    import importlib

    module = importlib.import_module(f"vehiclemodels.parameters_vehicle{number}")
    given = getattr(module, f"parameters_vehicle{number}")()
    return replace(
        PAPER_VEHICLE,
        length=float(given.l),
        width=float(given.w),
        wheelbase=float(given.a + given.b),
        front_overhang=float(given.l / 2 - given.a),
    )


def _whole(field: str, value: Any, name: str, rule: str, maximum: int | None = None) -> int | None:
    """A request's id or step: None, or a whole number in range.

    Raises
    ------
    InputError
        If ``value`` is not a whole number (a fraction, a non-finite float,
        text) or out of range; the message names the field, the value and
        ``rule``.
    """
    if value is None:
        return None
    number: int | None = None
    if isinstance(value, bool):
        number = None
    elif isinstance(value, numbers.Integral):
        number = int(value)
    elif isinstance(value, numbers.Real):
        real = float(value)
        number = int(real) if math.isfinite(real) and real.is_integer() else None
    if number is None or number < 0 or (maximum is not None and number > maximum):
        raise InputError(f"Invalid {field} {shown(value)} in {name}: must be {rule}.")
    return number


def load_commonroad(
    path: str | Path,
    *,
    planning_problem: int | None = None,
    ego: int | None = None,
    at: int | None = None,
    options: Mapping[str, Any] | None = None,
    vehicle_type: str = DEFAULT_VEHICLE_TYPE,
) -> CommonRoadSituation:
    """Read a CommonRoad scenario and put the ESCS into it.

    The file is checked before commonroad-io reads it (the limits and bounds
    of the module's docstring); reads are serialised, so threads may call
    this at once.

    Parameters
    ----------
    path : str or pathlib.Path
        The CommonRoad XML file (any suffix).
    planning_problem : int, optional
        Id of the planning problem whose initial state starts the vehicle;
        the first by default.
    ego : int, optional
        Instead, the id of a recorded dynamic obstacle the ESCS drives from
        step ``at``; it leaves the obstacles.
    at : int, optional
        Time step at which to take over ``ego`` (its first by default).
    vehicle_type : str, optional
        The CommonRoad vehicle type whose size and wheelbase the ESCS has
        (:func:`type_vehicle`), and that a solution declares.
    options : mapping, optional
        Further :class:`~escs.planning.planner.PlanScenario` fields
        (``occupants``, ``steering_angles``, ``policy``, ``convention``,
        ``severity``, ``impact``, ``friction``, ...) and ``length``, ``width``
        for the vehicle.

    Returns
    -------
    CommonRoadSituation
        The scenario, ready for :func:`~escs.planning.planner.plan`.

    Raises
    ------
    ValueError
        If the file is not a CommonRoad scenario or breaks a limit, the
        planning problem or the obstacle does not exist, ``at`` is not a whole
        step of its recording, an obstacle cannot be planned with (it names
        the obstacle), or the vehicle does not move; the one-line message
        names the file, the element and the rule.
    """
    return situation_of(
        read_commonroad(path),
        planning_problem=planning_problem,
        ego=ego,
        at=at,
        options=options,
        vehicle_type=vehicle_type,
    )


@dataclass(frozen=True, slots=True)
class CommonRoadDocument:
    """A CommonRoad file read and checked, to situate many times.

    Attributes
    ----------
    name : str
        The file's name, for messages.
    records : escs.planning.recording.Recording
        What a situation is made of: the lanelets, obstacles and planning
        problems, as :func:`~escs.planning.recording.read_xml` read them
        (or commonroad-io, for a file that reader leaves to it).
    digest : str
        SHA-256 of the bytes read, in hexadecimal.
    """

    name: str
    records: recording.Recording = field(repr=False, compare=False)
    digest: str = ""
    _data: bytes = field(default=b"", repr=False, compare=False)
    _read: list[tuple[Any, Any] | str] = field(default_factory=list, repr=False, compare=False)
    _edges: list[FloatArray] = field(default_factory=list, repr=False, compare=False)
    _index: list[EdgeIndex] = field(default_factory=list, repr=False, compare=False)
    _tracks: dict[int, _Track | None] = field(default_factory=dict, repr=False, compare=False)
    _pieces: dict[int, _Pieces] = field(default_factory=dict, repr=False, compare=False)
    _spans: dict[int, tuple[int, int]] = field(default_factory=dict, repr=False, compare=False)
    _templates: dict[tuple[int, bool], Obstacle] = field(
        default_factory=dict, repr=False, compare=False
    )

    @property
    def edges(self) -> FloatArray:
        """The lanelets' union's boundary, as segments [m].

        Computed when first read, once for every situation of the file.
        """
        with _FILLS:
            if not self._edges:
                lanelets = self.lanelets
                self._edges.append(_edges(lanelets) if lanelets else np.zeros((0, 2, 2)))
        return self._edges[0]

    @property
    def edge_index(self) -> EdgeIndex:
        """The :class:`EdgeIndex` of :attr:`edges`, built once."""
        with _FILLS:
            if not self._index:
                self._index.append(EdgeIndex(self.edges))
        return self._index[0]

    @property
    def commonroad(self) -> Any:
        """The commonroad-io ``Scenario``, read when first asked.

        For what needs commonroad-io's objects: lane changes (its lanelet
        network), the drivability checker, the reactive planner, solutions.

        Raises
        ------
        InputError
            If commonroad-io cannot read the file.
        """
        return self._commonroad_io()[0]

    @property
    def problems(self) -> Any:
        """The commonroad-io planning problems (with :attr:`commonroad`)."""
        return self._commonroad_io()[1]

    def _commonroad_io(self) -> tuple[Any, Any]:
        if not self._read:  # read once; a document read before waits for no other
            with _LAZY_READS:
                if not self._read:
                    try:
                        with collector_spared():
                            self._read.append(_read(_commonroad(), self._data, self.name))
                    except InputError as error:
                        self._read.append(str(error))  # said again when asked again
        read = self._read[0]
        if isinstance(read, str):
            raise InputError(read)  # anew: the first one's traceback is not kept growing
        return read

    @property
    def lanelets(self) -> tuple[FloatArray, ...]:
        """Each lanelet's polygon, in the file's frame [m]."""
        return self.records.lanelets

    def start_step(self, problem: int) -> int:
        """The time step at which a planning problem starts.

        Its initial state's; 0 if that is an interval.
        """
        time = self.records.problems[problem].time
        return 0 if isinstance(time, tuple) else time

    def track(self, obstacle: recording.Recorded) -> _Track | None:
        """An obstacle's states as arrays (:func:`_track`), read once."""
        label = obstacle.label
        with _FILLS:
            if label not in self._tracks:
                self._tracks[label] = _track(obstacle)
        return self._tracks[label]

    def span(self, obstacle: recording.Recorded) -> tuple[int, int]:
        """An obstacle's first and last step (:func:`_recorded`)."""
        label = obstacle.label
        with _FILLS:
            if label not in self._spans:
                self._spans[label] = _recorded(obstacle)
        return self._spans[label]

    def pieces(self, obstacle: recording.Recorded) -> _Pieces:
        """An obstacle's occupancies (:func:`_pieces`), read once."""
        label = obstacle.label
        with _FILLS:
            if label not in self._pieces:
                self._pieces[label] = _pieces(obstacle)
        return self._pieces[label]

    def template(self, obstacle: recording.Recorded, *, sized: bool) -> Obstacle:
        """An obstacle's :func:`_template`, checked once."""
        key = (obstacle.label, sized)
        with _FILLS:
            if key not in self._templates:
                self._templates[key] = _template(obstacle, sized)
        return self._templates[key]

    @property
    def planning_problems(self) -> tuple[int, ...]:
        """The ids of the planning problems, ascending."""
        return tuple(sorted(self.records.problems))

    def recorded(self) -> dict[int, tuple[int, int]]:
        """Each dynamic obstacle's first and last recorded step, by id."""
        return {o.label: _recorded(o) for o in self.records.obstacles if o.role == "dynamic"}

    def states(self) -> dict[int, tuple[int, ...]]:
        """The steps at which each dynamic obstacle has a state, by id.

        Its initial state and its trajectory's, where the ESCS can take it
        over; an obstacle predicted by occupancies has its first step only.
        """
        return {
            o.label: tuple(sorted({_span(s.time)[0] for s in _states(o)}))
            for o in self.records.obstacles
            if o.role == "dynamic"
        }


def read_commonroad(path: str | Path) -> CommonRoadDocument:
    """Read and check a CommonRoad file once, to situate in.

    The checks of :func:`load_commonroad` before commonroad-io reads it;
    :func:`situation_of` then puts the ESCS into it at any vehicle and step
    without reading it again.

    Raises
    ------
    ValueError
        If the file is not a CommonRoad scenario or breaks a limit.
    """
    _commonroad()  # the extra, before the file
    file = Path(path)
    return _document(_read_bytes(file, path, file.name), file.name, file.suffix)


def parse_commonroad(data: bytes, *, source: str = "scenario.xml") -> CommonRoadDocument:
    """Read and check a CommonRoad file's bytes once, to situate in.

    :func:`read_commonroad` for a file that is already in memory (an
    upload): the same checks and limits, and nothing is written.

    Parameters
    ----------
    data : bytes
        The file's bytes, at most :data:`MAX_COMMONROAD_BYTES`.
    source : str, optional
        The file's name: its suffix says the format (``.pb`` for protobuf,
        any other for XML, which the content must agree with), and messages
        name it.

    Raises
    ------
    InputError
        If ``data`` is not bytes, or as :func:`read_commonroad`.
    """
    name = Path(str(source)).name or "scenario.xml"
    if not isinstance(data, bytes | bytearray | memoryview):
        raise InputError(f"Invalid scenario {name}: {type(data).__name__}; must be bytes.")
    size = memoryview(data).nbytes  # bytes, whatever the items
    if size > MAX_COMMONROAD_BYTES:
        raise _too_large(name, size)
    return _document(memoryview(data).tobytes(), name, Path(name).suffix)


def _document(data: bytes, name: str, suffix: str) -> CommonRoadDocument:
    """A file's bytes, checked, then read into records."""
    reader = _commonroad()
    digest = hashlib.sha256(data).hexdigest()  # of the file as it is
    if _is_protobuf(suffix, data, name):
        if len(data) > MAX_PROTOBUF_BYTES:
            raise InputError(
                f"Invalid scenario {name}: {len(data):,} bytes; a CommonRoad file in protobuf "
                f"format must be <= {MAX_PROTOBUF_BYTES:,} (the documented limit)."
            )
        data = _protobuf_as_xml(data, name)
        if len(data) > MAX_COMMONROAD_BYTES:
            raise InputError(
                f"Invalid scenario {name}: {len(data):,} bytes as XML; must be <= "
                f"{MAX_COMMONROAD_BYTES:,} (the documented limit of a CommonRoad file)."
            )
    with collector_spared():  # a read makes some 100,000 objects: see collector_spared
        root, version = _surveyed(data, name)
        from commonroad import SUPPORTED_COMMONROAD_VERSIONS

        if version not in SUPPORTED_COMMONROAD_VERSIONS:
            raise InputError(
                f"Invalid commonRoadVersion {shown(version)} in {name}: must be one of "
                f"{', '.join(sorted(SUPPORTED_COMMONROAD_VERSIONS))} (those commonroad-io reads)."
            )
        records = recording.read_xml(root, _scenario_name)
        read: list[tuple[Any, Any] | str] = []
        if records is None:  # left to commonroad-io
            scenario, problems = _read(reader, data, name)
            read.append((scenario, problems))
            records = recording.from_commonroad(scenario, problems)
    return CommonRoadDocument(name, records, digest, _data=data, _read=read)


def _scenario_name(benchmark: str, version: str) -> str:
    """A scenario's id as commonroad-io writes it."""
    from commonroad.scenario.scenario import ScenarioID

    with _quietly():
        return f"{ScenarioID.from_benchmark_id(benchmark, version)}"


def _situated(
    document: CommonRoadDocument,
    ego: int | None,
    origin: tuple[float, float, float],
    length: float,
    step: int,
    dt: float,
) -> tuple[list[Obstacle], list[int]]:
    """The file's obstacles at ``step``, in order.

    In the vehicle's frame.

    Also the last recorded step of each predicted one kept.  Moving
    rectangles and occupancies are made obstacles all at once, from what
    the document read once (:func:`~escs.planning.world.recorded_rectangles`,
    :func:`~escs.planning.world.standing_pieces`).

    Raises
    ------
    InputError
        Naming the first obstacle in the file's order that cannot be planned
        with, as one at a time would.
    """
    frame = _Frame(origin, length, step, dt)
    try:
        return _situated_at_once(document, ego, frame)
    except InputError:
        _situated_one_by_one(document, ego, frame)  # the first refusal
        raise


class _Frame(NamedTuple):
    """The vehicle's frame at a step.

    Its start pose, its length [m], the step and its length [s].
    """

    origin: tuple[float, float, float]
    length: float
    step: int
    dt: float


def _present(
    document: CommonRoadDocument, ego: int | None, step: int
) -> Iterator[tuple[recording.Recorded, tuple[int, int]]]:
    """The file's obstacles at ``step`` and their spans.

    The ego's aside.
    """
    for recorded in document.records.obstacles:
        if ego is not None and recorded.label == ego:
            continue
        span = document.span(recorded)
        if not _gone(recorded, step, span):
            yield recorded, span


def _situated_at_once(
    document: CommonRoadDocument, ego: int | None, frame: _Frame
) -> tuple[list[Obstacle], list[int]]:
    """:func:`_situated`, all at once.

    A refusal names some bad obstacle, not always the first.
    """
    origin, length, step, dt = frame
    name = document.name

    def named(recorded: recording.Recorded, error: InputError) -> InputError:
        return InputError(f"Invalid obstacle {recorded.label} in {name}: {error.detail}")

    # In the file's order: an obstacle, a moving rectangle's track, or None (occupancies).
    entries: list[
        tuple[recording.Recorded, Obstacle | tuple[_Track, npt.NDArray[np.bool_]] | None]
    ] = []
    for recorded, span in _present(document, ego, step):
        try:
            item = _obstacle(recorded, origin, length, step, dt, document.track(recorded), span)
            if not isinstance(item, Obstacle):
                document.template(recorded, sized=item is not None)  # its fields checked
        except InputError as error:
            raise named(recorded, error) from None
        entries.append((recorded, item))
    moving = [(recorded, item) for recorded, item in entries if isinstance(item, tuple)]
    try:
        rectangles = recorded_rectangles(
            [document.template(recorded, sized=True) for recorded, _ in moving],
            _poses([track for _, track in moving], origin, length, step, dt),
        )
    except _BodyError as error:
        raise named(moving[error.index][0], error) from None
    taken = [recorded for recorded, item in entries if item is None]
    counts: list[int] = []
    built: list[Obstacle] = []
    if taken:
        # The bodies before each taken obstacle that are not occupancies, for the limit.
        before = np.cumsum([item is not None for _, item in entries])[
            [k for k, (_, item) in enumerate(entries) if item is None]
        ]
        try:
            found, points, sizes, windows, velocities = _occupancies(
                [document.pieces(recorded) for recorded in taken], origin, length, step, dt, before
            )
        except _BodyError as error:
            raise named(taken[error.index], error) from None
        counts = found.tolist()
        templates = [document.template(recorded, sized=False) for recorded in taken]
        owners = np.repeat(np.arange(len(taken)), found).tolist()
        try:
            built = standing_pieces(
                [templates[k] for k in owners], points, sizes, windows, velocities
            )  # fmt: skip
        except _BodyError as error:
            raise named(taken[owners[error.index]], error) from None
    made: list[Obstacle] = []
    ends: list[int] = []
    following, taking, at = iter(rectangles), iter(counts), 0
    for recorded, item in entries:
        if isinstance(item, Obstacle):
            made.append(item)
        elif item is not None:
            made.append(next(following))
        else:
            count = next(taking)
            made.extend(built[at : at + count])
            at += count
            if not count:
                continue
        if recorded.predicted:
            ends.append(document.span(recorded)[1])
    return made, ends


def _situated_one_by_one(document: CommonRoadDocument, ego: int | None, frame: _Frame) -> None:
    """Raise the refusal of the first obstacle that fails.

    In the file's order.

    Each obstacle is made alone, by the builders of :func:`_situated`.
    """
    origin, length, step, dt = frame
    name = document.name
    count = 0  # the plan's obstacles so far, for the limit
    for recorded, span in _present(document, ego, step):
        try:
            item = _obstacle(recorded, origin, length, step, dt, document.track(recorded), span)
            if isinstance(item, Obstacle):
                count += 1
                continue
            template = document.template(recorded, sized=item is not None)
            if item is not None:
                recorded_rectangles([template], _poses([item], origin, length, step, dt))
                count += 1
                continue
            found, points, sizes, windows, velocities = _occupancies(
                [document.pieces(recorded)], origin, length, step, dt, np.array([count])
            )
            standing_pieces(
                [template] * int(found[0]), points, sizes, windows, velocities
            )  # fmt: skip
            count += int(found[0])
        except InputError as error:
            raise InputError(
                f"Invalid obstacle {recorded.label} in {name}: {error.detail}"
            ) from None


def situation_of(
    document: CommonRoadDocument,
    *,
    planning_problem: int | None = None,
    ego: int | None = None,
    at: int | None = None,
    options: Mapping[str, Any] | None = None,
    vehicle_type: str = DEFAULT_VEHICLE_TYPE,
) -> CommonRoadSituation:
    """Put the ESCS into a CommonRoad file already read.

    The parameters and errors of :func:`load_commonroad`, for a file that
    :func:`read_commonroad` read.
    """
    if not isinstance(document, CommonRoadDocument):
        raise InputError(
            f"Invalid document {shown(document)}: must be a CommonRoadDocument (read_commonroad)."
        )
    name = document.name
    planning_problem = _whole(
        "planning problem", planning_problem, name, "a whole number >= 0 (a planning problem id)"
    )
    ego = _whole("ego", ego, name, "a whole number >= 0 (a dynamic obstacle id)")
    at = _whole("at", at, name, f"a whole time step in 0..{MAX_TIME_STEP:,}", MAX_TIME_STEP)
    if options is not None and not isinstance(options, Mapping):
        raise InputError(
            f"Invalid options {shown(options)} for {name}: must be a mapping of PlanScenario "
            "fields."
        )
    records = document.records
    dt = records.dt
    problem_ids = sorted(records.problems)
    options = dict(options or {})
    size = {
        key: options.pop(key) for key in ("length", "width", "front_overhang") if key in options
    }
    body = type_vehicle(vehicle_type)
    vehicle = replace(body, **size) if size else body
    chosen_problem: int | None = None
    if ego is not None:
        if planning_problem is not None:
            raise InputError(
                f"Invalid planning problem {planning_problem} with ego {ego} in {name}: give "
                "one of them."
            )
        dynamic = {o.label: o for o in records.obstacles if o.role == "dynamic"}
        if ego not in dynamic:
            ids = sorted(dynamic)
            shown_ids = ", ".join(map(str, ids[:12])) + (" ..." if len(ids) > 12 else "")
            raise InputError(
                f"Invalid ego {shown(ego)} in {name}: no dynamic obstacle has that id "
                f"(dynamic obstacles: {shown_ids or 'none'})."
            )
        recorded = dynamic[ego]
        first, last = _recorded(recorded)
        step = first if at is None else at
        if not first <= step <= last:
            raise InputError(
                f"Invalid at {step} in {name}: obstacle {ego} is recorded from step {first} to "
                f"{last}."
            )
        state = _state_at(recorded, step)
        if state is None:
            raise InputError(
                f"Invalid at {step} in {name}: obstacle {ego} has no state at that step (its "
                "prediction is a set of occupancies, or its trajectory skips the step); the "
                "ESCS needs a point and a heading."
            )
        if not state.exact:
            raise InputError(
                f"Invalid ego {ego} in {name}: its position at step {step} is uncertain; the "
                "ESCS needs a point and a heading."
            )
        shape = recorded.shape
        if isinstance(shape, recording.Rectangle) and not size:
            length = max(shape.length, vehicle.wheelbase + vehicle.front_overhang)
            try:
                vehicle = replace(vehicle, length=length, width=shape.width)
            except InputError as error:
                raise InputError(
                    f"Invalid ego {ego} in {name}: its rectangle cannot be the vehicle's "
                    f"({error.detail})"
                ) from None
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
            shown_ids = ", ".join(map(str, problem_ids[:12]))
            raise InputError(
                f"Invalid planning problem {shown(chosen_problem)} in {name}: the file has "
                f"{shown_ids}{' ...' if len(problem_ids) > 12 else ''}."
            )
        start_state = records.problems[chosen_problem]
        step = document.start_step(chosen_problem)
        if not start_state.exact:
            raise InputError(
                f"Invalid planning problem {chosen_problem} in {name}: its initial position is "
                "uncertain; the ESCS needs a point and a heading."
            )
    velocity = start_state.velocity
    if isinstance(velocity, tuple):
        raise InputError(
            f"Invalid velocity [{velocity[0]:g}, {velocity[1]:g}] of the vehicle at step "
            f"{step} in {name}: an interval; the ESCS needs one speed [m/s]."
        )
    speed = float(velocity or 0.0)
    if not 0.0 < speed <= PAPER.longitudinal.max_speed:
        raise InputError(
            f"Invalid velocity {speed!r} of the vehicle at step {step} in {name}: must be > 0 "
            f"and <= {PAPER.longitudinal.max_speed:g} [m/s]."
        )
    assert start_state.position is not None
    assert start_state.orientation is not None
    origin = (*start_state.position, start_state.orientation)
    obstacles, ends = _situated(document, ego, origin, vehicle.length, step, dt)
    lanelets = document.lanelets
    parameters = replace(PAPER, vehicle=vehicle)
    fields: dict[str, Any] = {
        "name": records.name,
        "steering_angles": _commonroad_grid(),
        **options,
    }
    fields.setdefault("occupants", 1)
    try:
        # The vehicle alone, with one candidate: what decides touching at the start.
        draft = PlanScenario(
            speed=speed,
            occupants=fields["occupants"],
            obstacles=(),
            steering_angles=(0.0,),
            road=None,
            parameters=parameters,
            **{key: fields[key] for key in ("clearance",) if key in fields},
        )
    except InputError as error:
        raise InputError(f"{error} ({name})") from None
    # As far as the vehicle goes, and the edge's segments grown by the clearance reach.
    margin = vehicle.length + _REACH_MARGIN + math.sqrt(2.0) * draft.clearance
    reach = draft.stop_time * speed + margin
    if fields.get("maneuvers", "arcs") != "arcs":  # lane changes brake gently too
        reach = max(reach, lane_change_reach(draft) + margin)
    edges = document.edges
    boundary = (
        _boundary(edges, origin, vehicle.length, reach, document.edge_index) if lanelets else []
    )
    if len(obstacles) + len(boundary) > MAX_OBSTACLES:
        raise InputError(
            f"Invalid scenario {name}: {len(obstacles):,} obstacles and {len(boundary):,} "
            f"road-boundary segments within reach make {len(obstacles) + len(boundary):,}; "
            f"must be <= {MAX_OBSTACLES:,} (the documented limit)."
        )
    if fields.get("maneuvers", "arcs") != "arcs":
        fields["lanes"] = _lanes(
            document.commonroad, origin, vehicle.length, lane_change_reach(draft), name
        )
    try:
        scenario = PlanScenario(
            speed=speed,
            obstacles=tuple(obstacles + boundary),
            road=None,
            parameters=parameters,
            **fields,
        )
    except InputError as error:
        if error.rule == STARTS_CLEAR:  # said in the file's terms
            _refuse_start(boundary, error.value, vehicle, draft.clearance, name, step)
        raise InputError(f"{error} ({name})") from None
    return CommonRoadSituation(
        scenario=scenario,
        start_step=step,
        end_time=(max(ends) - step) * dt if ends else math.inf,
        origin=origin,
        planning_problem=chosen_problem,
        ego=ego,
        document=document,
        vehicle_type=vehicle_type,
    )


def _refuse_start(
    boundary: Sequence[Obstacle],
    touched: Obstacle,
    vehicle: Vehicle,
    clearance: float,
    name: str,
    step: int,
) -> NoReturn:
    """Refuse a start that touches a body, in the file's terms.

    ``touched`` is the body :class:`PlanScenario` found first.  The road's
    edge is named before it: a vehicle that starts across the edge is
    refused, like one an obstacle touches (dropping the edge would hide
    every later departure from the road, and keeping it would give every
    path a contact at 0 m).
    """
    k = first_touching(boundary, vehicle, clearance)
    if k is not None:
        across = boundary[k]
        assert across.outline is not None
        (x0, y0), (x1, y1) = across.outline
        raise InputError(
            f"Invalid ego start in {name}: the vehicle starts across the road's edge (the "
            f"boundary of the lanelets, from ({x0:.2f}, {y0:.2f}) to ({x1:.2f}, {y1:.2f}) m "
            f"in the vehicle's frame) at step {step}; the ESCS starts on the road."
        )
    raise InputError(
        f"Invalid ego start in {name}: obstacle {touched.label} already touches the "
        f"vehicle at step {step}; the ESCS starts clear of every obstacle."
    )


@functools.cache
def _commonroad_grid() -> tuple[float, ...]:
    """A situation's steering grid where none is given [rad]."""
    return steering_grid(-10.0, 10.0, COMMONROAD_GRID_STEP_DEG)


def _lanes(
    commonroad: Any, origin: tuple[float, float, float], length: float, reach: float, name: str
) -> Reference:
    """The ego's lane and its neighbours, for lane changes.

    The reference line is the centre line of the lanelet the vehicle is in
    (the one best aligned with its heading), continued through its first
    successors, and straight on beyond the last, until it reaches past
    where the vehicle can stop; the targets are its neighbours in the same
    direction, left and right, each at its centre line's offset where the
    vehicle starts (lanes of one width stay parallel).
    """
    network = commonroad.lanelet_network
    x, y, heading = origin
    found = network.find_lanelet_by_position([np.array([x, y])])[0]
    if not found:
        raise InputError(
            f"Invalid maneuvers for {name}: the vehicle is on no lanelet, so there is no lane "
            "to change from; plan the arcs (--maneuvers arcs)."
        )

    def misalignment(lanelet_id: int) -> float:
        centre = np.asarray(network.find_lanelet_by_id(lanelet_id).center_vertices)
        k = int(np.argmin(np.hypot(centre[:, 0] - x, centre[:, 1] - y)))
        k = min(k, len(centre) - 2)
        direction = math.atan2(*(centre[k + 1] - centre[k])[::-1])
        return abs(math.remainder(direction - heading, math.tau))

    own = network.find_lanelet_by_id(min(found, key=misalignment))
    points = [np.asarray(own.center_vertices, dtype=np.float64)]
    ahead, seen = own, {own.lanelet_id}
    while _past(np.concatenate(points), x, y) < reach and ahead.successor:
        ahead = network.find_lanelet_by_id(ahead.successor[0])
        if ahead.lanelet_id in seen:
            break  # a loop of lanelets
        seen.add(ahead.lanelet_id)
        points.append(np.asarray(ahead.center_vertices, dtype=np.float64)[1:])
    line = np.concatenate(points)
    short = reach - _past(line, x, y)
    if short > 0:  # straight on beyond the last lanelet
        step = line[-1] - line[-2]
        line = np.vstack([line, line[-1] + step / np.hypot(*step) * (short + 1.0)])
    local = _to_frame(line, origin, length)
    targets = []
    for side in ("left", "right"):
        lanelet = own
        while getattr(lanelet, f"adj_{side}") is not None and getattr(
            lanelet, f"adj_{side}_same_direction"
        ):
            lanelet = network.find_lanelet_by_id(getattr(lanelet, f"adj_{side}"))
            centre = _to_frame(np.asarray(lanelet.center_vertices), origin, length)
            offset = _offset(local, centre, (-length / 2, 0.0))
            targets.append((f"lanelet {lanelet.lanelet_id}", offset))
    return Reference(local, tuple(targets))


def _past(line: FloatArray, x: float, y: float) -> float:
    """Length of ``line`` beyond its point nearest to ``(x, y)`` [m]."""
    k = int(np.argmin(np.hypot(line[:, 0] - x, line[:, 1] - y)))
    return float(np.hypot(*np.diff(line[k:], axis=0).T).sum())


def _offset(line: FloatArray, other: FloatArray, centre: tuple[float, float]) -> float:
    """Signed offset of ``other`` left of ``line`` [m]."""
    j = int(np.argmin(np.hypot(line[:, 0] - centre[0], line[:, 1] - centre[1])))
    j = min(j, len(line) - 2)
    tangent = (line[j + 1] - line[j]) / np.hypot(*(line[j + 1] - line[j]))
    k = int(np.argmin(np.hypot(other[:, 0] - line[j, 0], other[:, 1] - line[j, 1])))
    dx, dy = other[k] - line[j]
    return float(tangent[0] * dy - tangent[1] * dx)


def trajectories(
    road: CommonRoadSituation, result: Plan, *, resample: bool = False, predicted: bool = True
) -> list[dict[str, list[float]]]:
    """Every candidate's motion in the scenario's frame.

    :meth:`~escs.planning.planner.Plan.motions` at the scenario's time step
    from the start until the vehicle stops or the recording ends, through
    its contacts as escs predicts them (or, not ``predicted``, as if nothing
    were hit): ``time`` [s] from the start, the centre's ``x``, ``y`` [m],
    ``orientation`` [rad] and ``velocity`` [m/s].  A supplied trajectory
    keeps its own samples unless ``resample``.
    """
    out = []
    # A solution or the checker reads one state per time step; the JSON ends at rest.
    for motion in result.motions(
        road.dt, road.end_time + 1e-9, resample=resample, final=not resample,
        predicted=predicted,
    ):  # fmt: skip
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


def _steering(road: CommonRoadSituation, motion: Mapping[str, list[float]]) -> list[float]:
    """Single-track steering angle along a sampled motion [rad].

    ``atan(L kappa)``, the curvature the turn of the orientation over the
    distance to the next sample (the last sample keeps the one before).
    """
    heading = np.asarray(motion["orientation"])
    if heading.size < 2:
        return [0.0] * heading.size
    step = np.hypot(np.diff(motion["x"]), np.diff(motion["y"]))
    turn = np.diff(heading)
    curvature = np.divide(turn, step, out=np.zeros_like(turn), where=step > 0)
    gamma = np.arctan(road.scenario.vehicle.wheelbase * np.r_[curvature, curvature[-1:]])
    return [float(g) for g in gamma[: heading.size]]


def write_solution(road: CommonRoadSituation, result: Plan, path: str | Path) -> Path:
    """Write the chosen trajectory as a CommonRoad solution file.

    A kinematic single-track (KS) trajectory of the chosen candidate, for the
    planning problem used (or the file's first) (:func:`solution_xml`);
    written to a temporary name and renamed.

    Raises
    ------
    ValueError
        If the scenario has no planning problem to solve.
    """
    from escs._io import write_text

    text = solution_xml(road, result)
    target = Path(path)
    write_text(target, text, field="write-solution")
    return target


def solution_xml(road: CommonRoadSituation, result: Plan) -> str:
    """The chosen trajectory as a CommonRoad solution, its XML text.

    What :func:`write_solution` writes (the explorer offers it for download).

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
    from commonroad.scenario.trajectory import Trajectory as CommonRoadTrajectory

    if road.planning_problem is None:
        raise InputError(
            f"Invalid write-solution for {road.source}: the scenario has no planning problem "
            "to solve."
        )
    chosen = trajectories(road, result, resample=True)[result.chosen]
    angle = result.chosen_candidate.steering_angle
    steering = [angle] * len(chosen["time"]) if angle is not None else _steering(road, chosen)
    states = [
        KSState(
            time_step=road.start_step + k,
            position=np.array([x, y]),
            orientation=h,
            velocity=v,
            steering_angle=gamma,
        )
        for k, (x, y, h, v, gamma) in enumerate(
            zip(
                chosen["x"],
                chosen["y"],
                chosen["orientation"],
                chosen["velocity"],
                steering,
                strict=True,
            )
        )
    ]
    solution = Solution(
        road.commonroad.scenario_id,
        [
            PlanningProblemSolution(
                planning_problem_id=road.planning_problem,
                vehicle_model=VehicleModel.KS,
                vehicle_type=VehicleType[road.vehicle_type],
                cost_function=CostFunction.SM1,
                trajectory=CommonRoadTrajectory(
                    initial_time_step=road.start_step, state_list=states
                ),
            )
        ],
    )
    return str(CommonRoadSolutionWriter(solution).dump())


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
    from commonroad.scenario.trajectory import Trajectory as CommonRoadTrajectory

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
                prediction=TrajectoryPrediction(CommonRoadTrajectory(1, states), shape),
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
    road: CommonRoadSituation, result: Plan, *, prepared: Any = None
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
    paths = trajectories(road, result, resample=True)
    vehicle = result.scenario.vehicle
    first = np.full(len(paths), -1, dtype=np.int64)
    # One batch per length: the trajectories of a batch have as many steps each.
    lengths = np.array([len(p["time"]) for p in paths])
    for steps in np.unique(lengths):
        which = np.flatnonzero(lengths == steps)
        rows = np.empty((which.size, 3 * int(steps)))
        for row, i in enumerate(which):
            p = paths[i]
            rows[row, 0::3], rows[row, 1::3], rows[row, 2::3] = p["x"], p["y"], p["orientation"]
        tvos = pycrcc.OBBTrajectoryBatch(
            np.ascontiguousarray(rows),
            np.full(which.size, road.start_step, dtype=np.int32),
            vehicle.length / 2,
            vehicle.width / 2,
        ).to_tvobstacle()
        batch = np.full(which.size, -1, dtype=np.int64)
        if dynamic:
            batch = np.array(
                trajectory_queries.trajectories_collision_dynamic_obstacles(tvos, dynamic),
                dtype=np.int64,
            )
        if statics is not None:
            hit = np.array(
                trajectory_queries.trajectories_collision_static_obstacles(tvos, statics),
                dtype=np.int64,
            )
            batch = np.where((batch < 0) | ((hit >= 0) & (hit < batch)), hit, batch)
        first[which] = batch
    return first


def checker_obstacles(road: CommonRoadSituation) -> tuple[list[Any], Any]:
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
