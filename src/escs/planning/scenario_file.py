"""Planning scenarios from TOML files, validated key by key.

Every key is checked for its type and range, and unknown keys are errors;
a message names the file, the key (e.g. ``obstacles[1].count``), the value
and the rule.  A scenario file never executes code: a policy is named, and
resolved among the built-in policies and those installed packages register.

Examples
--------
>>> text = '''
... name = "two lanes"
... [vehicle]
... speed = 20.0
... occupants = 2
... [[obstacles]]
... kind = "barrier"
... x = 10.0
... lane = 0
... '''
>>> scenario = parse_scenario(text)
>>> scenario.obstacles[0].y_max, len(scenario.steering_angles)
(1.75, 41)
"""

from __future__ import annotations

import contextlib
import functools
import math
from collections.abc import Iterator, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from escs._io import read_text, read_toml
from escs._rules import check_field
from escs._validation import MAX_CANDIDATES, MAX_OBSTACLES, InputError, shown
from escs.parameters import (
    PAPER,
    PAPER_LANE_WIDTH,
    PAPER_VEHICLE,
    Vehicle,
)
from escs.planning.planner import (
    MAX_HEADING,
    MAX_KNOTS,
    MAX_OUTLINE,
    OBSTACLE_KINDS,
    Obstacle,
    PlanScenario,
    Road,
    steering_grid,
)
from escs.planning.scenario import COMMONROAD_GRID_STEP_DEG, GRID_STEP_DEG

__all__ = [
    "load_options",
    "load_scenario",
    "parse_options",
    "parse_scenario",
    "plan_options",
    "with_options",
]

_TOP = {
    "name",
    "convention",
    "policy",
    "severity",
    "impact",
    "vehicle",
    "road",
    "planner",
    "obstacles",
}
_VEHICLE = {"speed", "occupants", "lane", "length", "width", "front_overhang"}
_ROAD = {"lanes", "lane_width", "left", "right"}
_PLANNER = {
    "clearance",
    "contacts",
    "contact_friction",
    "horizon",
    "maneuvers",
    "steering_min_deg",
    "steering_max_deg",
    "steering_step_deg",
    "steering_deg",
    "distance",
    "restitution",
    "friction",
}
_OBSTACLE = {
    "kind",
    "x",
    "depth",
    "lane",
    "y_min",
    "y_max",
    "position",
    "heading_deg",
    "length",
    "width",
    "speed",
    "trajectory",
    "outline",
    "count",
    "mass",
    "stiffness",
    "label",
}
_PLACES = ("x", "position", "trajectory", "outline")


class _Reader:
    """Typed access to one table, with messages naming the key."""

    def __init__(self, source: str, table: dict[str, Any], prefix: str, allowed: set[str]):
        self.source, self.table, self.prefix = source, table, prefix
        for key in table:
            if key not in allowed:
                raise self.error(
                    key, table[key], f"unknown key; allowed: {', '.join(sorted(allowed))}"
                )

    def error(self, key: str, value: Any, rule: str) -> InputError:
        return InputError.in_file(f"{self.prefix}{key}", value, rule, self.source)

    def number(self, key: str, default: float | None = None, *, required: bool = False) -> float:
        if key not in self.table:
            if required:
                raise self.error(key, None, "required, a number")
            assert default is not None
            return default
        value = self.table[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, value, "must be a number")
        if not math.isfinite(value):
            raise self.error(key, value, "must be finite")
        return float(value)

    def length(self, key: str, items: list[Any], limit: int, what: str) -> None:
        """Check the size of a list before reading its items."""
        if len(items) > limit:
            raise InputError(
                f"Invalid {self.prefix}{key} list of {len(items):,} {what} in {self.source}: "
                f"must hold <= {limit:,} {what} (the documented limit)."
            )

    def integer(
        self, key: str, default: int | None = None, *, required: bool = False, minimum: int = 0
    ) -> int:
        if key not in self.table:
            if required:
                raise self.error(key, None, "required, a whole number")
            assert default is not None
            return default
        value = self.table[key]
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, value, "must be a whole number")
        if value < minimum:
            raise self.error(key, value, f"must be a whole number >= {minimum}")
        return value

    def text(self, key: str, default: str, choices: list[str] | None = None) -> str:
        value = self.table.get(key, default)
        if not isinstance(value, str):
            raise self.error(key, value, "must be a string")
        if choices is not None and value not in choices:
            raise self.error(key, value, f"must be one of {', '.join(choices)}")
        return value

    def sub(self, key: str, allowed: set[str]) -> _Reader:
        value = self.table.get(key, {})
        if not isinstance(value, dict):
            raise self.error(key, value, "must be a table")
        return _Reader(self.source, value, f"{self.prefix}{key}.", allowed)


def _rows(reader: _Reader, key: str, width: int, limit: int) -> list[list[float]]:
    """A list of rows of ``width`` finite numbers."""
    rows = reader.table[key]
    if not isinstance(rows, list) or not rows:
        raise reader.error(key, rows, f"must be a non-empty list of [{width} numbers]")
    reader.length(key, rows, limit, "rows")
    for k, row in enumerate(rows):
        if (
            not isinstance(row, list)
            or len(row) != width
            or any(
                isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
                for v in row
            )
        ):
            raise reader.error(f"{key}[{k}]", row, f"must be a list of {width} finite numbers")
    return [[float(v) for v in row] for row in rows]


def _obstacle(reader: _Reader, road: Road, vehicle_lane: int) -> Obstacle:
    if "kind" not in reader.table:
        raise reader.error("kind", None, f"required: one of {', '.join(OBSTACLE_KINDS)}")
    kind = reader.text("kind", "", list(OBSTACLE_KINDS))
    places = [key for key in _PLACES if key in reader.table]
    if len(places) != 1:
        given = places[1] if len(places) > 1 else "x"
        raise reader.error(
            given,
            reader.table.get(given),
            "give exactly one of x (with lane or y_min/y_max), position, trajectory or outline",
        )
    fields: dict[str, Any] = {"kind": kind}
    if "x" in reader.table:
        fields.update(_box(reader, road, vehicle_lane))
    for key in ("lane", "y_min", "y_max", "depth"):
        if key in reader.table and "x" not in reader.table:
            raise reader.error(key, reader.table[key], "belongs to a box given by x")
    if "position" in reader.table:
        position = reader.table["position"]
        if (
            not isinstance(position, list)
            or len(position) != 2
            or any(
                isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
                for v in position
            )
        ):
            raise reader.error("position", position, "must be [x, y], two finite numbers [m]")
        fields["centre"] = (position[0], position[1])
        heading = reader.number("heading_deg", 0.0)
        if not abs(heading) <= math.degrees(MAX_HEADING):
            raise reader.error(
                "heading_deg", heading, f"must be within +-{math.degrees(MAX_HEADING):,.0f} [deg]"
            )
        fields["heading"] = math.radians(heading)
        fields["speed"] = reader.number("speed", 0.0)
    else:
        for key in ("heading_deg", "speed"):
            if key in reader.table:
                raise reader.error(key, reader.table[key], "belongs to an obstacle at a position")
    if "trajectory" in reader.table:
        rows = _rows(reader, "trajectory", 4, MAX_KNOTS)
        fields["trajectory"] = tuple((t, x, y, math.radians(h)) for t, x, y, h in rows)
    if "outline" in reader.table:
        fields["outline"] = tuple((x, y) for x, y in _rows(reader, "outline", 2, MAX_OUTLINE))
    for key in ("length", "width"):
        if key in reader.table:
            if "x" in reader.table or "outline" in reader.table:
                raise reader.error(key, reader.table[key], "belongs to a rectangle at a position")
            fields[key] = reader.number(key)
    for key in ("mass", "stiffness"):
        if key in reader.table:
            fields[key] = reader.number(key)
    if "label" in reader.table:
        fields["label"] = reader.table["label"]
    if "count" in reader.table:
        fields["count"] = reader.table["count"]
    elif kind == "pedestrians":
        raise reader.error("count", None, "required for pedestrians, a whole number")
    try:
        return Obstacle(**fields)
    except InputError as error:  # name the obstacle and the file
        raise _relocated(error, reader) from None


def _relocated(error: InputError, reader: _Reader) -> InputError:
    """``error`` of a dataclass, naming its table in the file."""
    if error.field is None or error.stated_rule is None:
        return error.relocated(prefix=reader.prefix, where=reader.source)
    return reader.error(error.field, error.value, error.stated_rule)


def _box(reader: _Reader, road: Road, vehicle_lane: int) -> dict[str, float]:
    x = reader.number("x", required=True)
    depth = reader.number("depth", 0.5)
    has_lane = "lane" in reader.table
    has_y = "y_min" in reader.table or "y_max" in reader.table
    if has_lane and has_y:
        raise reader.error(
            "lane", reader.table["lane"], "give either lane or y_min and y_max, not both"
        )
    if has_lane:
        lane = reader.integer("lane")
        if lane >= road.lanes:
            raise reader.error("lane", lane, f"must be a lane index in 0..{road.lanes - 1}")
        y_min, y_max = road.lane_bounds(lane, vehicle_lane)
    elif has_y:
        y_min = reader.number("y_min", required=True)
        y_max = reader.number("y_max", required=True)
    else:
        raise reader.error("lane", None, "required: lane, or y_min and y_max")
    return {"x": x, "depth": depth, "y_min": y_min, "y_max": y_max}


def parse_scenario(text: str, *, source: str = "<string>") -> PlanScenario:
    """Build a :class:`~escs.planning.planner.PlanScenario` from TOML.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str, optional
        Name used in messages (the file name).

    Returns
    -------
    PlanScenario
        The validated scenario.

    Raises
    ------
    ValueError
        If the TOML is malformed, a key is unknown, missing, of the wrong type
        or out of range, ``steering_deg`` repeats an angle, or a list is
        longer than its documented limit (``steering_deg`` or the grid:
        :data:`~escs._validation.MAX_CANDIDATES` angles; ``[[obstacles]]``:
        :data:`~escs._validation.MAX_OBSTACLES`); the message names the
        key, the value (a list's length) and the rule.
    """
    return read_toml(text, source, functools.partial(_scenario_of, source=source))


def _scenario_of(data: dict[str, Any], source: str) -> PlanScenario:
    top = _Reader(source, data, "", _TOP)
    vehicle = top.sub("vehicle", _VEHICLE)
    road_table = top.sub("road", _ROAD)
    planner = top.sub("planner", _PLANNER)
    tables = {"vehicle": vehicle, "road": road_table, "planner": planner, "": top}
    with _named_in(tables):
        road = Road(
            lanes=road_table.integer("lanes", 2, minimum=1),
            lane_width=road_table.number("lane_width", PAPER_LANE_WIDTH),
            left=road_table.text("left", "open"),  # type: ignore[arg-type]
            right=road_table.text("right", "open"),  # type: ignore[arg-type]
        )
    lane = vehicle.integer("lane", 0)
    speed = vehicle.number("speed", required=True)
    options = _given_options(data, top, vehicle, planner)
    if "occupants" not in options:
        raise vehicle.error("occupants", None, "required, a whole number")
    size = {
        key: options.pop(key, getattr(PAPER_VEHICLE, key))
        for key in ("length", "width", "front_overhang")
    }
    with _named_in(tables):
        parameters = replace(PAPER, vehicle=replace(PAPER_VEHICLE, **size))
    if "steering_angles" not in options:
        options["steering_angles"] = _steering_angles(planner)  # the default grid
    options.setdefault("name", Path(source).stem)
    items = data.get("obstacles", [])
    if not isinstance(items, list):
        raise top.error("obstacles", items, "must be an array of tables ([[obstacles]])")
    top.length("obstacles", items, MAX_OBSTACLES, "obstacles")
    obstacles = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise top.error(f"obstacles[{i}]", item, "must be a table")
        obstacles.append(
            _obstacle(_Reader(source, item, f"obstacles[{i}].", _OBSTACLE), road, lane)
        )
    try:
        with _named_in(tables):
            return PlanScenario(
                speed=speed,
                lane=lane,
                road=road,
                obstacles=tuple(obstacles),
                parameters=parameters,
                **options,
            )
    except ValueError as error:
        if isinstance(error, InputError) and source in str(error):
            raise  # named in the file already, with its parts
        raise InputError(f"{error} ({source})") from None


_TABLE_OF = {
    **dict.fromkeys(
        ("speed", "occupants", "lane", "length", "width", "front_overhang"), "vehicle"
    ),
    **dict.fromkeys(("lanes", "lane_width", "left", "right"), "road"),
    **dict.fromkeys(
        (
            "friction",
            "distance_mode",
            "maneuvers",
            "contacts",
            "restitution",
            "clearance",
            "contact_friction",
            "horizon",
        ),
        "planner",
    ),
    **dict.fromkeys(("name", "convention", "policy", "severity", "impact"), ""),
}
"""The table of a scenario file that holds each field of the dataclasses it fills."""

_KEY_OF = {"distance_mode": "distance"}
"""The file's key of each field named otherwise in the dataclass."""


@contextlib.contextmanager
def _named_in(tables: dict[str, _Reader]) -> Iterator[None]:
    """Name a dataclass's rule by the file's key (``vehicle.speed``).

    The reader maps keys to fields; the dataclasses hold the rules.  An error
    of a field the file gives is told as the reader tells its own.
    """
    try:
        yield
    except InputError as error:
        table = _TABLE_OF.get(error.field or "")
        if table is None or error.stated_rule is None:
            raise
        key = _KEY_OF.get(error.field or "", error.field or "")
        raise tables[table].error(key, error.value, error.stated_rule) from None


def _steering_angles(planner: _Reader) -> tuple[float, ...]:
    """Candidate angles: the ``steering_deg`` list or the grid [rad]."""
    if "steering_deg" in planner.table:
        listed = planner.table["steering_deg"]
        if not isinstance(listed, list) or not listed:
            raise planner.error("steering_deg", listed, "must be a non-empty list of numbers")
        planner.length("steering_deg", listed, MAX_CANDIDATES, "angles")
        for key in ("steering_min_deg", "steering_max_deg", "steering_step_deg"):
            if key in planner.table:
                raise planner.error(
                    key,
                    planner.table[key],
                    "give either steering_deg or the min/max/step grid, not both",
                )
        seen: dict[float, int] = {}  # angle [rad] -> its index in the list
        for i, value in enumerate(listed):
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not math.isfinite(value)
                or abs(value) > 10
            ):
                raise planner.error(
                    f"steering_deg[{i}]", value, "must be a finite number within [-10, 10] [deg]"
                )
            angle = math.radians(float(value))
            if angle in seen:
                raise planner.error(
                    f"steering_deg[{i}]",
                    value,
                    f"repeats steering_deg[{seen[angle]}]; angles must be distinct",
                )
            seen[angle] = i
        return tuple(sorted(seen))
    low = planner.number("steering_min_deg", -10.0)
    high = planner.number("steering_max_deg", 10.0)
    step = planner.number("steering_step_deg", GRID_STEP_DEG)
    for key, value in (("steering_min_deg", low), ("steering_max_deg", high)):
        if abs(value) > 10.0:
            raise planner.error(key, value, "must be within [-10, 10] (the paper's limit) [deg]")
    if high < low:
        raise planner.error("steering_max_deg", high, f"must be >= steering_min_deg {low!r}")
    if not step > 0:
        raise planner.error("steering_step_deg", step, "must be > 0 [deg]")
    if not (high - low) / step < MAX_CANDIDATES:
        raise planner.error(
            "steering_step_deg",
            step,
            f"gives more than {MAX_CANDIDATES:,} paths (the documented limit)",
        )
    try:
        return steering_grid(low, high, step)
    except ValueError as error:  # the grid's exact count (0 added, rounding): file named
        raise InputError(f"{error} ({planner.source})") from None


def load_scenario(path: str | Path) -> PlanScenario:
    """Read and validate a planning scenario file (TOML).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    PlanScenario
        The validated scenario.

    Raises
    ------
    ValueError
        If the file is missing or unreadable, or see :func:`parse_scenario`.
    """
    file = Path(path)
    text = read_text(file, "TOML")
    return parse_scenario(text, source=file.name)


_OPTIONS_TOP = {"name", "convention", "policy", "severity", "impact", "vehicle", "planner"}
_OPTIONS_VEHICLE = {"occupants", "length", "width", "front_overhang"}


def _given_options(
    data: dict[str, Any], top: _Reader, vehicle: _Reader, planner: _Reader
) -> dict[str, Any]:
    """The planning options a TOML document gives, checked."""
    options: dict[str, Any] = {}
    for key in ("convention", "policy", "severity", "impact"):  # the scenario checks the names
        if key in data:
            options[key] = top.text(key, "")
    if "name" in data:
        options["name"] = top.text("name", "")
    if "occupants" in vehicle.table:
        options["occupants"] = vehicle.integer("occupants")
    for key in ("length", "width", "front_overhang"):
        if key in vehicle.table:
            options[key] = vehicle.number(key)
    grid = {"steering_deg", "steering_min_deg", "steering_max_deg", "steering_step_deg"}
    if grid & set(planner.table):
        options["steering_angles"] = _steering_angles(planner)
    if "friction" in planner.table:
        options["friction"] = planner.table["friction"]  # a number or "unlimited"
    if "distance" in planner.table:
        options["distance_mode"] = planner.text("distance", "")
    for key in ("maneuvers", "contacts"):
        if key in planner.table:
            options[key] = planner.text(key, "")
    for key in ("restitution", "clearance", "contact_friction", "horizon"):
        if key in planner.table:
            options[key] = planner.number(key)
    return options


def parse_options(text: str, *, source: str = "<string>") -> dict[str, Any]:
    """Planning options from TOML, without a road.

    The top-level keys (``name``, ``convention``, ``policy``, ``severity``,
    ``impact``), ``[planner]`` and ``[vehicle]`` ``occupants``, ``length``,
    ``width``, ``front_overhang`` of a scenario file; a CommonRoad scenario
    brings the rest.

    Returns
    -------
    dict
        :class:`~escs.planning.planner.PlanScenario` fields, and the
        vehicle's size keys where given.

    Raises
    ------
    ValueError
        If the TOML is malformed or a key is unknown, of the wrong type or out
        of range; the message names the file, the key, the value and the rule.
    """
    return read_toml(text, source, functools.partial(_options_of, source=source))


def _options_of(data: dict[str, Any], source: str) -> dict[str, Any]:
    top = _Reader(source, data, "", _OPTIONS_TOP)
    vehicle, planner = top.sub("vehicle", _OPTIONS_VEHICLE), top.sub("planner", _PLANNER)
    options = _given_options(data, top, vehicle, planner)
    # The vehicle's own rules, here where the file is known (the scenario comes later,
    # with a vehicle type of its own).
    with _named_in({"vehicle": vehicle, "planner": planner, "": top}):
        for key in ("length", "width", "front_overhang"):
            if key in options:
                check_field(Vehicle, key, options[key])
        if "occupants" in options:
            PAPER_VEHICLE.check_occupants(options["occupants"])
        for key, value in options.items():  # the scenario's own rules, those of one field
            if key in PlanScenario.RULES and key != "occupants":
                check_field(PlanScenario, key, value)
    return options


def load_options(path: str | Path) -> dict[str, Any]:
    """Read planning options from a TOML file."""
    file = Path(path)
    return parse_options(read_text(file, "TOML"), source=file.name)


_LOOSE = ("occupants", "policy", "convention", "severity", "impact", "maneuvers")


def steering_step(commonroad: bool) -> float:
    """The steering grid's step where none is given [deg].

    :data:`~escs.planning.scenario.COMMONROAD_GRID_STEP_DEG` on a CommonRoad
    road, :data:`~escs.planning.scenario.GRID_STEP_DEG` elsewhere.
    """
    return COMMONROAD_GRID_STEP_DEG if commonroad else GRID_STEP_DEG


def plan_options(values: Mapping[str, Any], *, step: float = GRID_STEP_DEG) -> dict[str, Any]:
    """PlanScenario fields from loose values: flags or a web form.

    Reads ``occupants``, ``policy``, ``convention``, ``severity``,
    ``impact``, ``maneuvers``, ``friction`` (a number, its text, or ``"unlimited"``) and the
    steering grid ``steering_min_deg``, ``steering_max_deg`` and
    ``steering_step_deg`` (those not given: -10, 10 and ``step`` degrees);
    None or missing is not given.  :class:`PlanScenario` checks the rest.

    Raises
    ------
    ValueError
        If ``friction`` is text but neither a number nor ``"unlimited"``, or
        the steering grid is out of range.
    """
    options = {key: values[key] for key in _LOOSE if values.get(key) is not None}
    friction = values.get("friction")
    if isinstance(friction, str) and friction.strip() != "unlimited":
        try:
            friction = float(friction)
        except ValueError:
            raise InputError(
                f'Invalid friction {shown(friction)}: must be a number in (0, 10] or "unlimited".'
            ) from None
    if friction is not None:
        options["friction"] = friction.strip() if isinstance(friction, str) else friction
    grid = [values.get(k) for k in ("steering_min_deg", "steering_max_deg", "steering_step_deg")]
    if any(value is not None for value in grid):
        low = -10.0 if grid[0] is None else grid[0]
        high = 10.0 if grid[1] is None else grid[1]
        options["steering_angles"] = steering_grid(low, high, step if grid[2] is None else grid[2])
    return options


def with_options(scenario: PlanScenario, options: Mapping[str, Any]) -> PlanScenario:
    """``scenario`` with the options given.

    Options of :func:`parse_options` or :func:`plan_options`.

    The vehicle's ``length``, ``width`` and ``front_overhang`` go into its
    parameters; everything is checked again.
    """
    changes = dict(options)
    size = {k: changes.pop(k) for k in ("length", "width", "front_overhang") if k in changes}
    if size:
        vehicle = replace(scenario.parameters.vehicle, **size)
        changes["parameters"] = replace(scenario.parameters, vehicle=vehicle)
    return replace(scenario, **changes) if changes else scenario
