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

import dataclasses
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

from escs._io import read_text
from escs._rules import PerSample, Rules, Satisfies, Text, check_fields
from escs._validation import MAX_CANDIDATES, InputError, check_limit, check_text, shown

__all__ = [
    "MAX_CANDIDATE_BYTES",
    "MAX_CANDIDATE_SAMPLES",
    "MAX_COORDINATE",
    "MAX_TRAJECTORY_ACCELERATION",
    "MAX_TRAJECTORY_CURVATURE",
    "MAX_TRAJECTORY_DURATION",
    "MAX_TRAJECTORY_POSES",
    "MAX_TRAJECTORY_SPEED",
    "MIN_TRAJECTORY_STEP",
    "Samples",
    "Trajectory",
    "load_candidates",
    "parse_candidates",
    "summarise",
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
MAX_CANDIDATE_BYTES = 128 << 20
"""Largest candidate file [bytes]."""
MAX_TRAJECTORY_DURATION = 3600.0
"""Latest time of a trajectory's sample [s]."""
MIN_TRAJECTORY_STEP = 1e-4
"""Shortest time between two samples [s]."""
MAX_TRAJECTORY_ACCELERATION = 1000.0
"""Largest stated longitudinal acceleration [m/s^2] (about 100 g)."""
MAX_TRAJECTORY_CURVATURE = 100.0
"""Largest stated curvature [1/m] (a turn of 1 cm radius)."""

_FIELDS = ("time", "x", "y", "orientation", "velocity")
_OPTIONAL = ("acceleration", "curvature")


def _check_times(field: str, value: Any) -> None:
    """A trajectory's times: from 0, increasing, bounded."""
    time = np.asarray(value, dtype=np.float64)
    if time[0] != 0.0:
        raise InputError.of(f"{field}[0]", float(time[0]), "must be 0 (the planning start)", "s")
    steps = np.diff(time)
    if not (steps > 0).all():
        k = int(np.flatnonzero(~(steps > 0))[0]) + 1
        rule = f"times must increase (the one before is {shown(time[k - 1])})"
        raise InputError.of(f"{field}[{k}]", float(time[k]), rule, "s")
    if not (steps >= MIN_TRAJECTORY_STEP).all():
        k = int(np.flatnonzero(steps < MIN_TRAJECTORY_STEP)[0]) + 1
        rule = (
            f"must be at least {MIN_TRAJECTORY_STEP:g} after the one before ({shown(time[k - 1])})"
        )
        raise InputError.of(f"{field}[{k}]", float(time[k]), rule, "s")
    if time[-1] > MAX_TRAJECTORY_DURATION:
        rule = f"must be <= {MAX_TRAJECTORY_DURATION:g}"
        raise InputError.of(f"{field}[{len(time) - 1}]", float(time[-1]), rule, "s")


def _column(where: str, name: str, value: Any, count: int | None) -> FloatArray:
    """One component as a read-only float array, checked."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
        raise InputError.of(f"{where}.{name}", value, "must be a list of numbers")
    size = len(value)
    check_limit(f"{where}.{name} length", size, MAX_TRAJECTORY_POSES, minimum=2, what="samples")
    if count is not None and size != count:
        raise InputError(
            f"Invalid {where}.{name}: has {size:,} samples, time has {count:,}; every "
            "component needs one per time."
        )
    numeric = isinstance(value, np.ndarray) and value.dtype.kind in "iuf"
    if not numeric:
        wrong = next(
            (
                k
                for k, v in enumerate(value)
                if isinstance(v, bool) or not isinstance(v, int | float)
            ),
            None,
        )  # text, null, lists: what NumPy would parse or refuse is not a number here
        if wrong is not None:
            raise InputError.of(f"{where}.{name}[{wrong}]", value[wrong], "must be a number")
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InputError.of(f"{where}.{name}", value, "must be a list of numbers") from None
    if array.ndim != 1:
        raise InputError.of(f"{where}.{name}", value, "must be a list of numbers")
    bad = ~np.isfinite(array)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InputError.of(f"{where}.{name}[{k}]", float(array[k]), "must be finite")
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
    name : str, optional
        What to call it (a manoeuvre's description).
    where : str, optional
        What to call it in messages.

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
    name: str | None = None
    where: str = "trajectory"

    RULES: ClassVar[Rules] = {
        "time": Satisfies(
            _check_times,
            f"from 0, each sample at least {MIN_TRAJECTORY_STEP:g} s after the one before, "
            f"to at most {MAX_TRAJECTORY_DURATION:g} s",
            bad=([0.5, 1.0], [0.0, 0.0], [0.0, MAX_TRAJECTORY_DURATION + 1.0]),
            unit="s",
        ),
        "x": PerSample(-MAX_COORDINATE, MAX_COORDINATE, unit="m"),
        "y": PerSample(-MAX_COORDINATE, MAX_COORDINATE, unit="m"),
        "velocity": PerSample(0.0, MAX_TRAJECTORY_SPEED, unit="m/s"),
        "acceleration": PerSample(
            -MAX_TRAJECTORY_ACCELERATION, MAX_TRAJECTORY_ACCELERATION, unit="m/s^2", optional=True
        ),
        "curvature": PerSample(
            -MAX_TRAJECTORY_CURVATURE, MAX_TRAJECTORY_CURVATURE, unit="1/m", optional=True
        ),
        "name": Text(optional=True),
    }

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
        check_fields(self, prefix=f"{where}.")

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

    def longitudinal_acceleration(self) -> FloatArray:
        """Longitudinal acceleration at each sample [m/s^2].

        The magnitude of the given ``acceleration``, or of the change of
        speed over the segments on either side (the larger).
        """
        return summarise((self,)).longitudinal

    def path_curvature(self) -> FloatArray:
        """Magnitude of the path's curvature at each sample [1/m].

        The given ``curvature``, or the turn of the orientation over the
        distance driven on the segments on either side (the larger); 0
        where the vehicle does not move.
        """
        return summarise((self,)).curvature

    def friction_demand(self) -> float:
        """The most friction the motion needs, over every sample.

        The longitudinal acceleration (:meth:`longitudinal_acceleration`) and
        the lateral acceleration ``v**2 * kappa`` (:meth:`path_curvature`)
        combine as :func:`escs.kernel.formulas.friction_demand` [g].
        """
        return float(summarise((self,)).demand[0])


class Samples(NamedTuple):
    """Trajectories one after another, for the compiled kernels.

    Attributes
    ----------
    knots : (K, 5)
        Every sample ``(t, x, y, heading, speed)``, headings unwrapped;
        trajectory ``c``'s in rows ``offsets[c]:offsets[c + 1]``.
    offsets : (C + 1,)
        Where each trajectory's samples begin.
    longitudinal, curvature, driven : (K,)
        Longitudinal acceleration [m/s^2], curvature [1/m] and distance
        driven [m] at each sample.
    demand, sharpest, bound : (C,)
        Per trajectory: the most friction it needs [g], its sharpest
        curvature [1/m] and the speed no point within ``reach`` exceeds [m/s].
    spread : (C, 3)
        Per trajectory: the largest ``|vx|``, ``|vy|`` [m/s] and yaw rate
        [rad/s] of its reference point.
    """

    knots: FloatArray
    offsets: npt.NDArray[np.int64]
    longitudinal: FloatArray
    curvature: FloatArray
    driven: FloatArray
    demand: FloatArray
    sharpest: FloatArray
    bound: FloatArray
    spread: FloatArray


def summarise(trajectories: Sequence[Trajectory], reach: float = 0.0) -> Samples:
    """Trajectories as one array, with what each needs of the road.

    Parameters
    ----------
    trajectories : sequence of Trajectory
        At least one.
    reach : float, optional
        Largest distance of a point of the vehicle from its reference
        point, for :attr:`Samples.bound` [m].

    Returns
    -------
    Samples
        The samples and their summaries
        (:func:`~escs.kernel.trajectories.trajectory_arrays`).
    """
    from escs.kernel.trajectories import trajectory_arrays

    n = len(trajectories)
    offsets = np.zeros(n + 1, dtype=np.int64)
    np.cumsum([t.time.size for t in trajectories], out=offsets[1:])
    knots = np.empty((int(offsets[-1]), 5))
    for column, name in enumerate(_FIELDS):
        knots[:, column] = np.concatenate([getattr(t, name) for t in trajectories])
    given = np.full((knots.shape[0], 2), np.nan)
    for column, name in enumerate(_OPTIONAL):
        for k, t in enumerate(trajectories):
            values = getattr(t, name)
            if values is not None:
                given[offsets[k] : offsets[k + 1], column] = values
    longitudinal, curvature, driven = (np.empty(knots.shape[0]) for _ in range(3))
    demand, sharpest, bound = (np.empty(n) for _ in range(3))
    spread = np.empty((n, 3))
    trajectory_arrays(
        knots, given, offsets, float(reach), longitudinal, curvature, driven, demand, sharpest,
        bound, spread,
    )  # fmt: skip
    return Samples(
        knots, offsets, longitudinal, curvature, driven, demand, sharpest, bound, spread
    )


class _Twice(ValueError):
    """A key given twice in one JSON object."""

    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object whose keys are each given once."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Twice(key)
        out[key] = value
    return out


def parse_candidates(text: str, *, source: str = "<string>") -> tuple[Trajectory, ...]:
    """Candidate trajectories from what ``escs plan --json`` prints.

    ``{"candidates": [{"trajectory": {"time", "x", "y", "orientation",
    "velocity"}}, ...]}``; where a candidate holds ``planned`` too (the
    candidate as planned, printed beside its motion through contacts), that
    one.  Every other key of the document and of each candidate (what
    ``escs plan`` prints beside the trajectory) is ignored.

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
        data = json.loads(text, object_pairs_hook=_unique)
    except RecursionError:
        raise InputError(f"Invalid JSON in {source}: nested too deeply.") from None
    except _Twice as twice:
        raise InputError(
            f"Invalid JSON in {source}: the key {shown(twice.key, 40)} is given twice in one "
            "object."
        ) from None
    except ValueError as error:
        if "digits" in str(error):  # Python's limit on the digits of an integer
            raise InputError(
                f"Invalid JSON in {source}: a number has more than 4,300 digits."
            ) from None
        raise InputError(f"Invalid JSON in {source}: {str(error)[:120]}.") from None
    items = data.get("candidates") if isinstance(data, dict) else None
    if not isinstance(items, list):
        raise InputError(
            f"Invalid candidates in {source}: must be a list of objects with a trajectory, "
            'as escs plan --json prints ({"candidates": [{"trajectory": {...}}]}).'
        )
    if not items:
        raise InputError(
            f"Invalid candidates in {source}: the list is empty; give at least one candidate."
        )
    check_limit(f"candidates in {source}", len(items), MAX_CANDIDATES, what="candidates")
    total = 0
    out = []
    for k, item in enumerate(items):
        if not isinstance(item, dict) or "trajectory" not in item:
            raise InputError(f"Invalid candidates[{k}] in {source}: must hold a trajectory.")
        # A candidate deflected by a contact prints its plan beside the prediction.
        key = "planned" if "planned" in item else "trajectory"
        where = f"{source}: candidates[{k}].{key}"
        times = item[key].get("time") if isinstance(item[key], dict) else None
        total += len(times) if isinstance(times, list) else 0
        check_limit(
            f"samples in {source}", total, MAX_CANDIDATE_SAMPLES, minimum=0, what="samples"
        )
        trajectory = Trajectory.from_mapping(item[key], where=where)
        name = item.get("name")
        if name is not None:
            check_text(f"{source}: candidates[{k}].name", name)
            trajectory = dataclasses.replace(trajectory, name=name)
        out.append(trajectory)
    return tuple(out)


def load_candidates(path: str | Path) -> tuple[Trajectory, ...]:
    """Candidate trajectories from a JSON file (see parse_candidates)."""
    file = Path(path)
    return parse_candidates(read_text(file, "JSON", MAX_CANDIDATE_BYTES), source=file.name)
