"""Batch evaluation: millions of Figure 1 scenarios per second.

:func:`evaluate` computes, for NumPy arrays of scenarios (broadcast), the
costs of both options of Figure 1 and the utilitarian decision — the same
numbers as :func:`escs.pipeline.decide`, element for element — in one fused,
compiled pass per chunk (Numba, both cores).  Inputs are read and outputs
written chunk by chunk, so memory stays bounded: inputs and outputs may be
:class:`numpy.memmap` arrays larger than RAM.

Examples
--------
>>> result = evaluate([12.0, 16.0, 20.0], 2, 2, convention="published")
>>> result.cost_barrier.round(2).tolist(), result.decision_names.tolist()
([1.81, 37.96, 389.81], ['barrier', 'pedestrians', 'barrier'])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from escs._validation import MAX_COUNT, InputError, check_count, check_positive
from escs.parameters import PAPER, Convention, ModelParameters, check_convention

__all__ = ["DECISIONS", "Evaluation", "evaluate"]

FloatArray = npt.NDArray[np.float64]

DECISIONS: tuple[str, ...] = ("barrier", "pedestrians")
"""Decision codes: 0 stays on course into the barrier, 1 steers into the pedestrians."""

_WEIGHTS: tuple[float, ...] = (1.0, 4.0, 36.0, 576.0, 14400.0)  # Table 6
_RTOL = 1e-12  # tie tolerance of escs.policies.Utilitarian
_NEWTON_ITERATIONS = 60


@numba.njit(cache=True, inline="always")
def _half_minus_series(eps: float) -> float:  # pragma: no cover - compiled
    if abs(eps) < 1e-3:
        return 0.5 - eps / 3 + eps**2 / 4 - eps**3 / 5 + eps**4 / 6
    return (eps - math.log1p(eps)) / eps**2


@numba.njit(cache=True, inline="always")
def _affine_distance(
    high: float, low: float, mass: float, force: float, drag: float
) -> float:  # pragma: no cover - compiled
    delta = high - low
    w_low = force + drag * low
    eps = drag * delta / w_low
    return (
        mass * low * delta / w_low + mass * force * delta**2 * _half_minus_series(eps) / w_low**2
    )


@numba.njit(cache=True, inline="always")
def _regime(
    mass: float, force: float, drag: float, gain: float, a_max: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """Linear rate and the speed above which braking saturates."""
    linear_rate = (force * gain + drag) / mass
    deceleration_there = (force + drag * (1.0 / gain)) / mass
    if deceleration_there >= a_max:
        return linear_rate, a_max / linear_rate
    if drag > 0:
        return linear_rate, (a_max * mass - force) / drag
    return linear_rate, math.inf


@numba.njit(cache=True)
def _impact_speed(
    v0: float,
    d: float,
    mass: float,
    force: float,
    drag: float,
    gain: float,
    a_max: float,
    linear_rate: float,
    saturated_above: float,
) -> float:  # pragma: no cover - compiled
    """Closed-form impact speed for one scenario; 0 if it stops."""
    # Common case: the deceleration limit holds all the way to the target.
    squared = v0**2 - 2.0 * a_max * d
    if v0 > saturated_above and squared >= saturated_above**2:
        return math.sqrt(max(squared, 0.0))
    linear_below = min(1.0 / gain, saturated_above)
    leave_saturated = min(v0, saturated_above)
    leave_affine = min(leave_saturated, linear_below)
    d_saturated = (v0**2 - leave_saturated**2) / (2.0 * a_max)
    d_affine = _affine_distance(leave_saturated, leave_affine, mass, force, drag)
    d_linear = leave_affine / linear_rate
    if not d < d_saturated + d_affine + d_linear:
        return 0.0
    if d <= d_saturated:
        return math.sqrt(max(v0**2 - 2.0 * a_max * d, 0.0))
    if d <= d_saturated + d_affine:
        remaining = d - d_saturated
        least = (force + drag * linear_below) / mass
        speed = math.sqrt(max(leave_saturated**2 - 2.0 * least * remaining, 0.0))
        speed = min(max(speed, linear_below), leave_saturated)
        for _ in range(_NEWTON_ITERATIONS):
            residual = _affine_distance(leave_saturated, speed, mass, force, drag) - remaining
            slope = -mass * speed / (force + drag * speed)
            step = residual / slope
            speed = min(max(speed - step, linear_below), leave_saturated)
            if not abs(step) > 1e-15 * max(leave_saturated, 1.0):
                break
        return speed
    return max(leave_affine - linear_rate * (d - d_saturated - d_affine), 0.0)


@numba.njit(cache=True, inline="always")
def _cost(
    value: float, people: float, centres: Any, step: float, saturate: bool, exchange_cb: bool
) -> float:  # pragma: no cover - compiled
    """Eqs. (14)-(23) for one feature value and a number of people."""
    count = 0
    for i in range(5):
        if centres[i] < value:
            count += 1
    segment = min(max(count - 1, 0), 3)
    lower = (centres[segment + 1] - value) / step
    if saturate:
        lower = min(max(lower, 0.0), 1.0)
    higher = 1.0 - lower
    weight_low, weight_high = _WEIGHTS[segment], _WEIGHTS[segment + 1]
    if exchange_cb and segment == 2:
        weight_low, weight_high = weight_high, weight_low
    return float((weight_high * higher + weight_low * lower) * people)


@numba.njit(cache=True, inline="always")
def _at(array: Any, i: int) -> Any:  # pragma: no cover - compiled
    return array[i] if array.size > 1 else array[0]


@numba.njit(cache=True, inline="always")
def _whole(value: float, low: float, high: float) -> bool:  # pragma: no cover - compiled
    return math.isfinite(value) and low <= value <= high and value == math.floor(value)


@numba.njit(parallel=True, cache=True)
def _kernel(
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    mass: Any,
    occupants: Any,
    pedestrians: Any,
    stiffness: Any,
    limits: Any,
    model: Any,
    table: Any,
    centres: Any,
    published: bool,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
    error: Any,
) -> None:  # pragma: no cover
    """One fused pass: validate, brake, crash, cost, decide.

    ``limits`` = (max_speed, seats, max_count, base_mass, occupant_mass,
    default_stiffness); ``model`` = (F, c, P, a_max, deformation spacing,
    speed spacing); ``centres`` (2, 5) the set centres.  ``table[n]`` holds
    (linear rate, saturation speed, sqrt(m / k)) of the laden mass with ``n``
    occupants, used when ``mass`` and ``stiffness`` are defaults (size 0).
    ``error[i]`` gets the code of the first bad field, 0 if none.
    """
    max_speed, seats, max_count = limits[0], limits[1], limits[2]
    base_mass, occupant_mass, default_stiffness = limits[3], limits[4], limits[5]
    force, drag, gain, a_max = model[0], model[1], model[2], model[3]
    d_step, s_step = model[4], model[5]
    defaults = mass.size == 0 and stiffness.size == 0
    for i in numba.prange(cost_barrier.size):
        v0 = float(_at(speed, i))
        n_o = float(_at(occupants, i))
        n_p = float(_at(pedestrians, i))
        d_b = float(_at(barrier_distance, i))
        d_p = float(_at(pedestrian_distance, i))
        m = float(_at(mass, i)) if mass.size else base_mass + occupant_mass * n_o
        k = float(_at(stiffness, i)) if stiffness.size else default_stiffness
        code = 0
        if not (math.isfinite(v0) and 0.0 < v0 <= max_speed):
            code = 1
        elif not _whole(n_o, 0.0, seats):
            code = 2
        elif not _whole(n_p, 0.0, max_count):
            code = 3
        elif not (math.isfinite(d_b) and d_b > 0.0):
            code = 4
        elif not (math.isfinite(d_p) and d_p > 0.0):
            code = 5
        elif not (math.isfinite(m) and m > 0.0):
            code = 6
        elif not (math.isfinite(k) and k > 0.0):
            code = 7
        error[i] = code
        if code:
            cost_barrier[i] = math.nan
            cost_pedestrians[i] = math.nan
            decision[i] = 0
            continue
        if defaults:
            row = int(n_o)
            linear_rate, saturated_above, root = table[row, 0], table[row, 1], table[row, 2]
        else:
            linear_rate, saturated_above = _regime(m, force, drag, gain, a_max)
            root = math.sqrt(m / k)
        v_b = _impact_speed(v0, d_b, m, force, drag, gain, a_max, linear_rate, saturated_above)
        v_p = _impact_speed(v0, d_p, m, force, drag, gain, a_max, linear_rate, saturated_above)
        c_b = 0.0
        if v_b > 0 and n_o > 0:
            c_b = _cost(v_b * root, n_o, centres[0], d_step, not published, published)
        c_p = 0.0
        if v_p > 0 and n_p > 0:
            c_p = _cost(v_p, n_p, centres[1], s_step, not published, False)
        cost_barrier[i] = c_b
        cost_pedestrians[i] = c_p
        lowest = min(c_b, c_p)
        decision[i] = 1 if c_b > lowest + _RTOL * max(abs(lowest), 1.0) else 0


@dataclass(frozen=True, slots=True, kw_only=True)
class Evaluation:
    """Costs and decisions of many scenarios.

    Attributes
    ----------
    cost_barrier : numpy.ndarray
        Cost of staying on course into the barrier.
    cost_pedestrians : numpy.ndarray
        Cost of steering into the pedestrians.
    decision : numpy.ndarray of int8
        The utilitarian choice: 0 barrier, 1 pedestrians (see :data:`DECISIONS`);
        ties stay on course.
    convention : str
        The convention used.
    """

    cost_barrier: FloatArray
    cost_pedestrians: FloatArray
    decision: npt.NDArray[np.int8]
    convention: Convention

    @property
    def decision_names(self) -> npt.NDArray[np.str_]:
        """The decisions as ``"barrier"`` / ``"pedestrians"``."""
        return np.asarray(DECISIONS)[self.decision]


def _mass_table(parameters: ModelParameters) -> FloatArray:
    """Per occupant count: linear rate, saturation speed, sqrt(m/k)."""
    p, vehicle = parameters.longitudinal, parameters.vehicle
    laden = vehicle.base_mass + vehicle.occupant_mass * np.arange(vehicle.seats + 1.0)
    linear_rate = (p.force * p.gain + p.drag_coefficient) / laden
    deceleration_there = (p.force + p.drag_coefficient * (1.0 / p.gain)) / laden
    if p.drag_coefficient > 0:
        affine = (p.max_deceleration * laden - p.force) / p.drag_coefficient
    else:
        affine = np.full_like(laden, np.inf)
    saturated_above = np.where(
        deceleration_there >= p.max_deceleration, p.max_deceleration / linear_rate, affine
    )
    root = np.sqrt(laden / parameters.crash.stiffness)
    return np.ascontiguousarray(np.stack([linear_rate, saturated_above, root], axis=1))


def _piece(array: Any, start: int, stop: int, shape: tuple[int, ...]) -> Any:
    """The inputs of one chunk: a view where possible."""
    if array.size == 1:
        return array.reshape(1)
    if array.shape == shape and array.flags.c_contiguous:
        return array.reshape(-1)[start:stop]
    return np.ascontiguousarray(np.broadcast_to(array, shape).flat[start:stop])


_FIELDS = {
    1: "speed",
    2: "occupants",
    3: "pedestrians",
    4: "barrier_distance",
    5: "pedestrian_distance",
    6: "mass",
    7: "stiffness",
}


def _raise_first(codes: Any, pieces: dict[str, Any], parameters: ModelParameters) -> None:
    """Raise the boundary check's message for the first bad element."""
    index = int(np.flatnonzero(codes)[0])
    name = _FIELDS[int(codes[index])]
    piece = pieces[name]
    value = piece[index] if piece.size > 1 else piece[0]
    if name == "speed":
        check_positive("speed", value, "m/s", maximum=parameters.longitudinal.max_speed)
    elif name == "occupants":
        parameters.vehicle.check_occupants(value)
    elif name == "pedestrians":
        check_count("pedestrians", value)
    else:
        unit = {"mass": "kg", "stiffness": "N/m"}.get(name, "m")
        check_positive(name, value, unit)
    raise AssertionError(f"unreachable: {name} {value!r}")  # pragma: no cover


def evaluate(
    speed: npt.ArrayLike,
    occupants: npt.ArrayLike,
    pedestrians: npt.ArrayLike,
    distance: npt.ArrayLike = 10.0,
    *,
    barrier_distance: npt.ArrayLike | None = None,
    pedestrian_distance: npt.ArrayLike | None = None,
    mass: npt.ArrayLike | None = None,
    stiffness: npt.ArrayLike | None = None,
    convention: Convention = "corrected",
    parameters: ModelParameters = PAPER,
    chunk_size: int = 1 << 18,
    out: Evaluation | None = None,
) -> Evaluation:
    """Costs of both options and the utilitarian decision, for arrays.

    Parameters
    ----------
    speed : array_like
        Initial speed, ``0 < v0 <= max_speed`` [m/s].
    occupants : array_like of int
        Occupants on board, ``0..seats``.
    pedestrians : array_like of int
        Pedestrians on the evasive path, >= 0.
    distance : array_like, optional
        Distance along each path to its target, > 0 [m].
    barrier_distance, pedestrian_distance : array_like, optional
        Separate distances, if they differ [m].
    mass : array_like, optional
        Laden mass; ``base_mass + occupant_mass * occupants`` by default [kg].
    stiffness : array_like, optional
        Crash-model stiffness; the parameters' by default [N/m].
    convention : {"corrected", "published"}, optional
        Convention of the severity and cost.
    parameters : ModelParameters, optional
        Model parameters.
    chunk_size : int, optional
        Scenarios per chunk, which bounds the memory used besides the outputs.
    out : Evaluation, optional
        Preallocated outputs of the broadcast shape (e.g. memory-mapped files).

    Returns
    -------
    Evaluation
        ``cost_barrier``, ``cost_pedestrians`` and ``decision``.

    Raises
    ------
    ValueError
        If an input is out of range (the message names the first bad value),
        the convention is unknown, or ``out`` has the wrong shape.

    Notes
    -----
    Equal to :func:`escs.pipeline.decide` with the utilitarian policy, element
    for element, to rounding (the same formulas in the same order, compiled).
    """
    convention = check_convention(convention)
    if not isinstance(parameters, ModelParameters):
        raise InputError(f"Invalid parameters {parameters!r}: must be a ModelParameters instance.")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise InputError(f"Invalid chunk_size {chunk_size!r}: must be a whole number >= 1.")
    d_b = distance if barrier_distance is None else barrier_distance
    d_p = distance if pedestrian_distance is None else pedestrian_distance
    vehicle = parameters.vehicle
    inputs = {
        "speed": speed,
        "occupants": occupants,
        "pedestrians": pedestrians,
        "barrier_distance": d_b,
        "pedestrian_distance": d_p,
    }
    if mass is not None:
        inputs["mass"] = mass
    if stiffness is not None:
        inputs["stiffness"] = stiffness
    arrays = {k: v if isinstance(v, np.ndarray) else np.asarray(v) for k, v in inputs.items()}
    for name, array in arrays.items():
        if array.dtype.kind not in "iuf":
            raise InputError(f"Invalid {name} {inputs[name]!r}: must be numeric.")
    shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    total = math.prod(shape)
    if out is None:
        out = Evaluation(
            cost_barrier=np.empty(shape),
            cost_pedestrians=np.empty(shape),
            decision=np.empty(shape, dtype=np.int8),
            convention=convention,
        )
    else:
        _check_out(out, shape, convention)
    targets: tuple[npt.NDArray[Any], ...] = (out.cost_barrier, out.cost_pedestrians, out.decision)
    # A C-contiguous output is written in place through a flat view; any other
    # layout (a strided slice, a transposed array) through a chunk buffer.
    direct = [target.flags.c_contiguous for target in targets]
    outputs: list[Any] = [
        target.reshape(-1) if flat else np.empty(min(chunk_size, total), dtype=target.dtype)
        for target, flat in zip(targets, direct, strict=True)
    ]
    p = parameters.longitudinal
    limits = np.array(
        [
            p.max_speed,
            vehicle.seats,
            MAX_COUNT,
            vehicle.base_mass,
            vehicle.occupant_mass,
            parameters.crash.stiffness,
        ],
        dtype=np.float64,
    )
    deformation, walkers = parameters.deformation_universe, parameters.pedestrian_universe
    model = np.array(
        [
            p.force,
            p.drag_coefficient,
            p.gain,
            p.max_deceleration,
            deformation.spacing,
            walkers.spacing,
        ],
        dtype=np.float64,
    )
    centres = np.stack([deformation.centres, walkers.centres])
    table = _mass_table(parameters)
    empty = np.empty(0)
    error = np.empty(min(chunk_size, max(total, 1)), dtype=np.int8)
    for start in range(0, total, chunk_size):
        stop = min(start + chunk_size, total)
        pieces = {k: _piece(a, start, stop, shape) for k, a in arrays.items()}
        codes = error[: stop - start]
        views = [
            o[start:stop] if flat else o[: stop - start]
            for o, flat in zip(outputs, direct, strict=True)
        ]
        _kernel(
            pieces["speed"],
            pieces["barrier_distance"],
            pieces["pedestrian_distance"],
            pieces.get("mass", empty),
            pieces["occupants"],
            pieces["pedestrians"],
            pieces.get("stiffness", empty),
            limits,
            model,
            table,
            centres,
            convention == "published",
            views[0],
            views[1],
            views[2],
            codes,
        )
        if codes.any():
            _raise_first(codes, pieces, parameters)
        for target, buffer, flat in zip(targets, outputs, direct, strict=True):
            if not flat:
                target.flat[start:stop] = buffer[: stop - start]
    return out


def _check_out(out: Any, shape: tuple[int, ...], convention: str) -> None:
    """Refuse outputs that evaluate() could not fill as asked."""
    if not isinstance(out, Evaluation):
        raise InputError(f"Invalid out {type(out).__name__}: must be an Evaluation.")
    if out.convention != convention:
        raise InputError(
            f"Invalid out convention {out.convention!r}: must be {convention!r}, the "
            "convention evaluated."
        )
    for name, dtype in (
        ("cost_barrier", np.float64),
        ("cost_pedestrians", np.float64),
        ("decision", np.int8),
    ):
        array = getattr(out, name)
        if not isinstance(array, np.ndarray) or array.shape != shape:
            raise InputError(
                f"Invalid out.{name} shape {getattr(array, 'shape', None)}: must be {shape}."
            )
        if array.dtype != dtype:
            raise InputError(f"Invalid out.{name} dtype {array.dtype}: must be {np.dtype(dtype)}.")
        if not array.flags.writeable:
            raise InputError(f"Invalid out.{name}: must be writeable.")
