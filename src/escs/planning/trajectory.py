"""Candidates as trajectories: the vehicle's centre in time.

A :class:`Trajectory` is what a planner samples and what ``escs plan
--json`` prints for every candidate: times from the planning start and, at
each, the position of the vehicle's centre (the centre of its rectangle, as
CommonRoad states a vehicle's position), its orientation and its speed, in
the scenario's frame.  Between samples the motion is interpolated linearly
in every component (the orientation unwrapped first), the interpolation
the contact search holds the vehicle to.

The paper's candidates, one steering angle held while the vehicle brakes,
are one generator of trajectories (:func:`held_arcs`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from escs._io import read_text
from escs._validation import MAX_CANDIDATES, InputError, check_limit, shown

__all__ = [
    "MAX_CANDIDATE_SAMPLES",
    "MAX_COORDINATE",
    "MAX_TRAJECTORY_POSES",
    "MAX_TRAJECTORY_SPEED",
    "Trajectory",
    "load_candidates",
    "parse_candidates",
]

FloatArray = npt.NDArray[np.float64]

MAX_TRAJECTORY_POSES = 10_000
"""Most samples of one candidate's trajectory (1,000 s at 0.1 s)."""
MAX_TRAJECTORY_SPEED = 100.0
"""Fastest speed a trajectory may state [m/s] (360 km/h)."""
MAX_COORDINATE = 1e7
"""Largest magnitude of a coordinate in a scenario's frame [m] (UTM fits)."""
MAX_CANDIDATE_SAMPLES = 2_000_000
"""Most samples of all the trajectories of one candidate file (80 MB as arrays)."""

_FIELDS = ("time", "x", "y", "orientation", "velocity")
_OPTIONAL = ("acceleration", "curvature")


def _column(where: str, name: str, value: Any, count: int | None) -> FloatArray:
    """One component as a read-only float array, checked."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
        raise InputError(f"Invalid {where}.{name} {shown(value)}: must be a list of numbers.")
    size = len(value)
    check_limit(f"{where}.{name} length", size, MAX_TRAJECTORY_POSES, minimum=2, what="samples")
    if count is not None and size != count:
        raise InputError(
            f"Invalid {where}.{name}: has {size:,} samples, time has {count:,}; every "
            "component needs one per time."
        )
    if any(isinstance(v, bool) for v in value):
        raise InputError(f"Invalid {where}.{name} {shown(value)}: must be a list of numbers.")
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InputError(
            f"Invalid {where}.{name} {shown(value)}: must be a list of numbers."
        ) from None
    if array.ndim != 1:
        raise InputError(f"Invalid {where}.{name} {shown(value)}: must be a list of numbers.")
    bad = ~np.isfinite(array)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InputError(f"Invalid {where}.{name}[{k}] {shown(array[k])}: must be finite.")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Trajectory:
    """A candidate's motion: the vehicle's centre at increasing times.

    Parameters
    ----------
    time : sequence of float
        Times from the planning start, strictly increasing from 0 [s].
    x, y : sequence of float
        The centre of the vehicle's rectangle in the scenario's frame [m].
    orientation : sequence of float
        Heading of the vehicle [rad].
    velocity : sequence of float
        Speed along the heading, >= 0 [m/s].
    acceleration : sequence of float, optional
        Longitudinal acceleration [m/s^2]; from the speeds if not given.
    curvature : sequence of float, optional
        Curvature of the path [1/m]; from the orientations if not given.

    Raises
    ------
    escs.InputError
        If a component is not a list of finite numbers, the lengths differ,
        there are fewer than two samples or more than
        :data:`MAX_TRAJECTORY_POSES`, time does not start at 0 or does not
        increase, a coordinate exceeds :data:`MAX_COORDINATE` or a speed is
        negative or above :data:`MAX_TRAJECTORY_SPEED`.

    Notes
    -----
    Between samples every component is interpolated linearly (the
    orientation after unwrapping); the friction demand is taken on each
    sample and segment (:meth:`friction_demand`).

    Examples
    --------
    >>> t = Trajectory(time=[0, 1], x=[0, 10], y=[0, 0], orientation=[0, 0], velocity=[10, 10])
    >>> t.pose_at(0.5)
    (5.0, 0.0, 0.0, 10.0)
    """

    time: FloatArray
    x: FloatArray
    y: FloatArray
    orientation: FloatArray
    velocity: FloatArray
    acceleration: FloatArray | None = None
    curvature: FloatArray | None = None
    where: str = "trajectory"

    def __post_init__(self) -> None:
        where = self.where
        if not isinstance(where, str):
            raise InputError(f"Invalid where {shown(where)}: must be text.")
        time = _column(where, "time", self.time, None)
        object.__setattr__(self, "time", time)
        for name in _FIELDS[1:]:
            object.__setattr__(self, name, _column(where, name, getattr(self, name), len(time)))
        for name in _OPTIONAL:
            if getattr(self, name) is not None:
                object.__setattr__(
                    self, name, _column(where, name, getattr(self, name), len(time))
                )
        if time[0] != 0.0:
            raise InputError(
                f"Invalid {where}.time[0] {shown(time[0])}: must be 0 (the planning start) [s]."
            )
        steps = np.diff(time)
        if not (steps > 0).all():
            k = int(np.flatnonzero(~(steps > 0))[0]) + 1
            raise InputError(
                f"Invalid {where}.time[{k}] {shown(time[k])}: times must increase (the one "
                f"before is {shown(time[k - 1])}) [s]."
            )
        for name in ("x", "y"):
            values = getattr(self, name)
            far = np.abs(values) > MAX_COORDINATE
            if far.any():
                k = int(np.flatnonzero(far)[0])
                raise InputError(
                    f"Invalid {where}.{name}[{k}] {shown(values[k])}: must be within "
                    f"+-{MAX_COORDINATE:,.0f} [m]."
                )
        speeds = self.velocity
        wrong = (speeds < 0) | (speeds > MAX_TRAJECTORY_SPEED)
        if wrong.any():
            k = int(np.flatnonzero(wrong)[0])
            raise InputError(
                f"Invalid {where}.velocity[{k}] {shown(speeds[k])}: must be >= 0 and <= "
                f"{MAX_TRAJECTORY_SPEED:g} [m/s]."
            )

    @classmethod
    def from_mapping(cls, data: Any, *, where: str = "trajectory") -> Trajectory:
        """A trajectory from the JSON shape ``escs plan --json`` prints.

        ``{"time", "x", "y", "orientation", "velocity"}`` and, optionally,
        ``"acceleration"`` and ``"curvature"``; any other key is refused.
        ``where`` names it in messages (``candidates[3].trajectory``).
        """
        if not isinstance(data, Mapping):
            raise InputError(
                f"Invalid {where} {shown(data)}: must be an object with {', '.join(_FIELDS)}."
            )
        for key in data:
            if key not in _FIELDS + _OPTIONAL:
                raise InputError(
                    f"Invalid {where}.{shown(key, 40)}: unknown key; allowed: "
                    f"{', '.join(_FIELDS + _OPTIONAL)}."
                )
        missing = [key for key in _FIELDS if key not in data]
        if missing:
            raise InputError(f"Invalid {where}: {missing[0]} is missing; it is required.")
        return cls(**{key: data[key] for key in data}, where=where)

    def to_dict(self) -> dict[str, list[float]]:
        """The JSON shape: every component as a list."""
        out = {name: getattr(self, name).tolist() for name in _FIELDS}
        for name in _OPTIONAL:
            if getattr(self, name) is not None:
                out[name] = getattr(self, name).tolist()
        return out

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.time[-1])

    def pose_at(self, time: float) -> tuple[float, float, float, float]:
        """Centre, orientation and speed at ``time``, linearly.

        Before the start it is the first sample, after the end the last.
        """
        heading = np.unwrap(self.orientation)
        return (
            float(np.interp(time, self.time, self.x)),
            float(np.interp(time, self.time, self.y)),
            float(np.interp(time, self.time, heading)),
            float(np.interp(time, self.time, self.velocity)),
        )

    def friction_demand(self) -> float:
        """The most friction the motion needs, over every sample.

        The longitudinal acceleration (given, or the change of speed over
        each segment) and the lateral acceleration ``v**2 * kappa`` (the
        curvature given, or the turn of the orientation over the distance
        driven) combine as :func:`escs.kernel.formulas.friction_demand`
        [g].
        """
        steps = np.diff(self.time)
        if self.acceleration is not None:
            longitudinal = np.abs(self.acceleration)
        else:
            change = np.abs(np.diff(self.velocity)) / steps
            longitudinal = np.maximum(np.r_[change, change[-1]], np.r_[change[0], change])
        if self.curvature is not None:
            curvature = np.abs(self.curvature)
        else:
            turn = np.abs(np.diff(np.unwrap(self.orientation)))
            driven = 0.5 * (self.velocity[1:] + self.velocity[:-1]) * steps
            per_metre = np.divide(turn, driven, out=np.zeros_like(turn), where=driven > 0)
            curvature = np.maximum(np.r_[per_metre, per_metre[-1]], np.r_[per_metre[0], per_metre])
        from escs.kernel.compiled import demand_arrays, elementwise

        (demand,) = elementwise(
            demand_arrays,
            (np.array(self.velocity), np.asarray(longitudinal), np.asarray(curvature)),
            (),
            (np.float64,),
        )
        return float(demand.max())


def parse_candidates(text: str, *, source: str = "<string>") -> tuple[Trajectory, ...]:
    """Candidate trajectories from what ``escs plan --json`` prints.

    ``{"candidates": [{"trajectory": {"time", "x", "y", "orientation",
    "velocity"}}, ...]}``; every other key of the document and of each
    candidate (what ``escs plan`` prints beside the trajectory) is ignored.

    Parameters
    ----------
    text : str
        The document.
    source : str, optional
        Its name, for messages.

    Returns
    -------
    tuple of Trajectory
        One per candidate, in order.

    Raises
    ------
    escs.InputError
        If it is not JSON, holds no candidates or more than
        :data:`~escs._validation.MAX_CANDIDATES`, more than
        :data:`MAX_CANDIDATE_SAMPLES` samples in all, or a trajectory breaks
        a rule of :class:`Trajectory` (named ``candidates[k].trajectory``).
    """
    try:
        data = json.loads(text)
    except RecursionError:
        raise InputError(f"Invalid JSON in {source}: nested too deeply.") from None
    except ValueError as error:
        raise InputError(f"Invalid JSON in {source}: {str(error)[:120]}.") from None
    items = data.get("candidates") if isinstance(data, dict) else None
    if not isinstance(items, list):
        raise InputError(
            f"Invalid candidates in {source}: must be a list of objects with a trajectory, "
            'as escs plan --json prints ({"candidates": [{"trajectory": {...}}]}).'
        )
    check_limit(
        f"candidates in {source}", len(items), MAX_CANDIDATES, minimum=1, what="candidates"
    )
    total = 0
    out = []
    for k, item in enumerate(items):
        where = f"candidates[{k}].trajectory in {source}"
        if not isinstance(item, dict) or "trajectory" not in item:
            raise InputError(f"Invalid candidates[{k}] in {source}: must hold a trajectory.")
        times = item["trajectory"].get("time") if isinstance(item["trajectory"], dict) else None
        total += len(times) if isinstance(times, list) else 0
        check_limit(
            f"samples in {source}", total, MAX_CANDIDATE_SAMPLES, minimum=0, what="samples"
        )
        out.append(Trajectory.from_mapping(item["trajectory"], where=where))
    return tuple(out)


def load_candidates(path: str | Path) -> tuple[Trajectory, ...]:
    """Candidate trajectories from a JSON file (see parse_candidates)."""
    file = Path(path)
    return parse_candidates(read_text(file, "JSON"), source=file.name)
