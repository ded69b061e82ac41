"""A study file's grid, its rows and chunks, read and checked."""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from escs._io import json_ready, read_text, read_toml
from escs._rules import Each, Instance, Options, Real, Rules, Satisfies, Size, Whole, check_fields
from escs._validation import (
    MAX_AXIS_VALUES,
    MAX_CHUNK_ROWS,
    MAX_CHUNKS,
    MAX_GRID_ROWS,
    InputError,
    check_limit,
)
from escs.decision.batch import VECTORISED_POLICY_RULE
from escs.decision.stages import named_severity
from escs.kernel.formulas import SeverityModel
from escs.parameters import (
    CONVENTIONS,
    MODEL_TABLES,
    PAPER,
    PAPER_DISTANCE,
    PARAMETERS_MAX_SPEED,
    PARAMETERS_SEATS,
    Convention,
    ModelParameters,
    parameters_from,
)

__all__ = [
    "BACKENDS",
    "COLUMNS",
    "SWEEP_POLICIES",
    "Backend",
    "SweepGrid",
    "load_grid",
    "parse_grid",
]


Backend = Literal["local", "processes", "dask"]


BACKENDS: tuple[Backend, ...] = ("local", "processes", "dask")


SWEEP_POLICIES: tuple[str, ...] = ("utilitarian", "deontological", "maximin")
"""The built-in policies a study can name; installed policies with a vectorised form
(:func:`~escs.decision.policies.vectorised_policies`) too; ties stay on course."""


COLUMNS: tuple[str, ...] = (
    "speed",
    "distance",
    "occupants",
    "pedestrians",
    "convention",
    "policy",
    "cost_barrier",
    "cost_pedestrians",
    "decision",
)
"""Columns of every row of the dataset."""


_GRID_KEYS = {"speed", "distance", "occupants", "pedestrians", "conventions", "policies"}


_AXES = ("speed", "distance", "occupants", "pedestrians", "conventions", "policies")


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepGrid:
    """A grid of scenarios; its Cartesian product gives the rows.

    Attributes
    ----------
    speed, distance : tuple of float
        Initial speeds [m/s] and distances to the targets [m].
    occupants, pedestrians : tuple of int
        Counts.
    conventions : tuple of str
        Conventions of the costs.
    policies : tuple of str
        Policies (see :data:`SWEEP_POLICIES`).
    severity : {"fuzzy", "risk", "harm"}
        How every contact is costed (:func:`~escs.decision.batch.evaluate`),
        the paper's fuzzy cost by default; a study file's ``[sweep]
        severity``.
    chunk_size : int
        Rows per chunk (one Parquet file each), at most
        :data:`~escs._validation.MAX_CHUNK_ROWS`.
    parameters : ModelParameters
        The model every row is evaluated with (the paper's by default): the
        speeds must be within its vehicle's top speed, the occupants within
        its seats.

    Raises
    ------
    ValueError
        If a speed, distance or count breaks its rule, an axis is empty or longer than
        :data:`~escs._validation.MAX_AXIS_VALUES`, the grid has more than
        :data:`~escs._validation.MAX_GRID_ROWS` rows, or the chunk size is
        out of range: checked before any work, so no oversized study starts.
    """

    speed: tuple[float, ...]
    distance: tuple[float, ...] = (PAPER_DISTANCE,)
    occupants: tuple[int, ...] = (0, 1, 2)
    pedestrians: tuple[int, ...] = (0, 1, 2, 3, 4)
    conventions: tuple[Convention, ...] = ("corrected",)
    policies: tuple[str, ...] = ("utilitarian",)
    chunk_size: int = 100_000
    severity: SeverityModel = "fuzzy"
    parameters: ModelParameters = field(default=PAPER)

    RULES: ClassVar[Rules] = {
        "parameters": Instance(ModelParameters, "ModelParameters"),
        "speed": Each(Real(0, PARAMETERS_MAX_SPEED, unit="m/s"), MAX_AXIS_VALUES),
        "distance": Each(Real(0, unit="m"), MAX_AXIS_VALUES),
        "occupants": Each(Whole(0, PARAMETERS_SEATS), MAX_AXIS_VALUES),
        "pedestrians": Each(Whole(), MAX_AXIS_VALUES),
        "conventions": Each(Options(CONVENTIONS), MAX_AXIS_VALUES),
        "policies": Each(VECTORISED_POLICY_RULE, MAX_AXIS_VALUES),
        "chunk_size": Size(MAX_CHUNK_ROWS, "rows per chunk"),
        "severity": Satisfies(named_severity, "one of `fuzzy`, `risk`, `harm`", bad=("mild", max)),
    }

    def __post_init__(self) -> None:
        # Sizes first, before any work per value: each axis, the chunks, the rows.
        check_fields(self, ("parameters",))
        for name in _AXES:
            self.RULES[name].check_size(name, getattr(self, name))  # type: ignore[union-attr]
        check_fields(self, ("chunk_size",))
        check_limit("rows", self.rows, MAX_GRID_ROWS, what="rows per study")
        if self.chunks > MAX_CHUNKS:
            rule = f"gives {self.chunks:,} chunks; must give <= {MAX_CHUNKS:,} (one file each)"
            raise InputError.of("chunk_size", self.chunk_size, rule)
        check_fields(self, (*_AXES, "severity"))
        # One grid however its numbers were written: 10 and 10.0 are the same speed.
        for name in ("speed", "distance"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        for name in ("occupants", "pedestrians"):  # whole numbers, kept as integers
            object.__setattr__(self, name, tuple(int(v) for v in getattr(self, name)))

    @property
    def shape(self) -> tuple[int, ...]:
        """Axis lengths, slowest first.

        Convention, policy, occupants, pedestrians, distance, speed.
        """
        return (
            len(self.conventions),
            len(self.policies),
            len(self.occupants),
            len(self.pedestrians),
            len(self.distance),
            len(self.speed),
        )

    @property
    def rows(self) -> int:
        """Number of rows."""
        return math.prod(self.shape)

    @property
    def chunks(self) -> int:
        """Number of chunks."""
        return math.ceil(self.rows / self.chunk_size)

    def record(self) -> dict[str, Any]:
        """The grid and its parameters as plain JSON (the study record)."""
        record: dict[str, Any] = json_ready(asdict(self))
        if self.severity == "fuzzy":  # the paper's cost: the record of studies before severity
            del record["severity"]
        return record

    def fingerprint(self) -> str:
        """A hash of the grid; a folder holds one study only."""
        text = json.dumps(self.record(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


class _Said(str):
    """A description standing for a value too large to show."""

    __slots__ = ()

    def __repr__(self) -> str:
        return str(self)


_error = InputError.in_file


def _numbers(key: str, value: Any, source: str) -> tuple[Any, ...]:
    if isinstance(value, dict):
        if set(value) != {"start", "stop", "num"}:
            raise _error(key, value, "a range needs exactly start, stop and num", source)
        start, stop, num = value["start"], value["stop"], value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _error(f"{key}.num", num, "must be a whole number >= 1", source)
        if num > MAX_AXIS_VALUES:
            raise _error(
                f"{key}.num", num, f"must be <= {MAX_AXIS_VALUES:,} values per axis", source
            )
        for name, bound in (("start", start), ("stop", stop)):
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise _error(f"{key}.{name}", bound, "must be a number", source)
            if not math.isfinite(bound):
                raise _error(f"{key}.{name}", bound, "must be a finite number", source)
        items = [float(v) for v in np.linspace(start, stop, num)]
    elif isinstance(value, list) and value:
        if len(value) > MAX_AXIS_VALUES:
            raise _error(
                key,
                _Said(f"(a list of {len(value):,} values)"),
                f"must hold <= {MAX_AXIS_VALUES:,} values per axis",
                source,
            )
        items = value
    else:
        raise _error(key, value, "must be a non-empty list or {start, stop, num}", source)
    return tuple(items)  # the grid checks every value


def parse_grid(text: str, *, source: str = "<string>") -> SweepGrid:
    """Build a :class:`SweepGrid` from TOML; every key is checked.

    Raises
    ------
    ValueError
        If the TOML is malformed, a key is unknown, or a value is of the wrong
        type or out of range; the message names the key and the rule.
    """
    return read_toml(text, source, functools.partial(_grid_of, source=source))


def _grid_of(data: dict[str, Any], source: str) -> SweepGrid:
    allowed = ("grid", "sweep", *MODEL_TABLES)
    for key in data:
        if key not in allowed:
            rule = f"unknown key; allowed: {', '.join(allowed)}"
            raise _error(key, data[key], rule, source)
    parameters = parameters_from(data, source)
    grid = data.get("grid")
    if not isinstance(grid, dict):
        raise _error("grid", grid, "required, a table", source)
    for key in grid:
        if key not in _GRID_KEYS:
            raise _error(
                f"grid.{key}",
                grid[key],
                f"unknown key; allowed: {', '.join(sorted(_GRID_KEYS))}",
                source,
            )
    if "speed" not in grid:
        raise _error("grid.speed", None, "required", source)
    axes: dict[str, Any] = {
        "speed": _numbers("grid.speed", grid["speed"], source),
        "distance": _numbers("grid.distance", grid.get("distance", [PAPER_DISTANCE]), source),
        "occupants": _numbers("grid.occupants", grid.get("occupants", [0, 1, 2]), source),
        "pedestrians": _numbers(
            "grid.pedestrians", grid.get("pedestrians", [0, 1, 2, 3, 4]), source
        ),
        "conventions": _names("grid.conventions", grid.get("conventions", ["corrected"]), source),
        "policies": _names("grid.policies", grid.get("policies", ["utilitarian"]), source),
    }
    sweep = data.get("sweep", {})
    if not isinstance(sweep, dict):
        raise _error("sweep", sweep, "must be a table", source)
    for key in sweep:
        if key not in ("chunk_size", "severity"):
            rule = "unknown key; allowed: chunk_size, severity"
            raise _error(f"sweep.{key}", sweep[key], rule, source)
    try:
        return SweepGrid(
            **axes,
            chunk_size=sweep.get("chunk_size", 100_000),
            severity=sweep.get("severity", "fuzzy"),
            parameters=parameters,
        )
    except InputError as error:  # the grid's own rules, named as the file's keys
        if error.field is None or error.stated_rule is None:
            raise
        key = _KEY_OF.get(error.field, f"grid.{error.field}")
        value = error.value
        if isinstance(value, int) and not isinstance(value, bool):
            value = _Said(f"{value:,}")
        raise _error(key, value, error.stated_rule, source) from None


_KEY_OF = {"chunk_size": "sweep.chunk_size", "severity": "sweep.severity", "rows": "rows"}
"""The study file's key of each field of :class:`SweepGrid` not in ``[grid]``."""


def _names(key: str, value: Any, source: str) -> tuple[Any, ...]:
    if not isinstance(value, list) or not value:
        raise _error(key, value, "must be a non-empty list of names", source)
    return tuple(value)  # the grid checks every name


def load_grid(path: str | Path) -> SweepGrid:
    """Read and validate a study file (TOML).

    Raises
    ------
    ValueError
        If the file is missing or unreadable, or see :func:`parse_grid`.
    """
    file = Path(path)
    text = read_text(file, "TOML")
    return parse_grid(text, source=file.name)
