"""Batch evaluation: millions of Figure 1 scenarios per second.

:func:`evaluate` computes, for NumPy arrays of scenarios (broadcast), the
costs of both options of Figure 1 and the utilitarian decision — the same
numbers as :func:`escs.decision.pipeline.decide`, element for element — in one fused,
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

import functools
import math
import mmap
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from escs._rules import Satisfies
from escs._runtime import in_blocks
from escs._validation import (
    MAX_COUNT,
    InputError,
    check_count,
    check_positive,
    shown,
)
from escs.decision.pipeline import OPTION_NAMES
from escs.decision.policies import (
    PolicyLike,
    Utilitarian,
    VectorisedPolicy,
    policy_name,
    resolve_policy,
)
from escs.decision.stages import named_severity
from escs.kernel.batch import (
    BatchLimits,
    BrakingLaw,
    LadenVehicle,
    Universe,
    evaluate_block,
    regime_columns,
    regime_table,
)
from escs.kernel.formulas import SEVERITY_MODELS, TIE_RTOL, SeverityModel
from escs.parameters import (
    PAPER,
    PAPER_DISTANCE,
    PAPER_STEERING_ANGLE,
    ROAD_USERS,
    Convention,
    ModelParameters,
    check_convention,
)

__all__ = ["Evaluation", "evaluate", "policy_decisions", "vectorised"]

FloatArray = npt.NDArray[np.float64]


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
        The policy's choice: 0 barrier, 1 pedestrians (see
        :data:`~escs.decision.pipeline.OPTION_NAMES`); ties stay on course.
    convention : str
        The convention used.
    severity : str
        The severity model of the costs.
    """

    cost_barrier: FloatArray
    cost_pedestrians: FloatArray
    decision: npt.NDArray[np.int8]
    convention: Convention
    severity: SeverityModel = "fuzzy"

    @property
    def decision_names(self) -> npt.NDArray[np.str_]:
        """The decisions as ``"barrier"`` / ``"pedestrians"``."""
        return np.asarray(OPTION_NAMES)[self.decision]


def _piece(array: Any, start: int, stop: int, shape: tuple[int, ...]) -> Any:
    """The inputs of one chunk: a view where possible."""
    if array.size == 1:
        return array.reshape(1)
    if array.shape == shape and array.flags.c_contiguous:
        return array.reshape(-1)[start:stop]
    return np.ascontiguousarray(np.broadcast_to(array, shape).flat[start:stop])


_COUNTS = ("occupants", "pedestrians")


def _compiled_dtype(name: str, dtype: np.dtype[Any]) -> np.dtype[Any]:
    """The dtype :func:`evaluate_block` takes a field in.

    Counts of whole numbers as int64, all else as float64: the loop is
    compiled once for each kind of count (whole or real), not once for each
    input dtype (each form takes about 2 s to compile).  The kernel converts
    each value to a float either way, so widening first gives the same
    floats.
    """
    return np.dtype(np.int64 if name in _COUNTS and dtype.kind in "iu" else np.float64)


def _compiled(name: str, piece: Any) -> Any:
    """A chunk's input in :func:`_compiled_dtype` (itself if it is)."""
    dtype = _compiled_dtype(name, piece.dtype)
    if piece.dtype == dtype:
        return piece
    if dtype.kind == "i" and piece.dtype == np.uint64:  # a count above int64's is out of range
        piece = np.minimum(piece, np.uint64(np.iinfo(np.int64).max))
    return piece.astype(dtype)


_FIELDS = (
    ("barrier_distance", "m"),
    ("pedestrian_distance", "m"),
    ("mass", "kg"),
    ("stiffness", "N/m"),
)
"""Fields checked after speed, occupants and pedestrians, in this order."""


def _raise_first(index: int, pieces: dict[str, Any], parameters: ModelParameters) -> None:
    """Raise the boundary check's message for scenario ``index``."""

    def at(name: str) -> Any:
        piece = pieces[name]
        return piece[index] if piece.size > 1 else piece[0]

    check_positive("speed", at("speed"), "m/s", maximum=parameters.longitudinal.max_speed)
    parameters.vehicle.check_occupants(at("occupants"))
    check_count("pedestrians", at("pedestrians"))
    for name, unit in _FIELDS:
        if name in pieces:
            check_positive(name, at(name), unit)
    raise AssertionError(f"unreachable: scenario {index}")  # pragma: no cover


def vectorised(policy: PolicyLike | VectorisedPolicy) -> VectorisedPolicy:
    """The policy in the vectorised form arrays of scenarios need.

    Raises
    ------
    escs.InputError
        If the policy is unknown or has no vectorised form.
    """
    if isinstance(policy, VectorisedPolicy):
        return policy
    resolved = resolve_policy(policy)
    if not isinstance(resolved, VectorisedPolicy):
        rule = "has no vectorised form (a steers method), which arrays of scenarios need"
        raise InputError.of("policy", policy_name(policy), rule)
    return resolved


VECTORISED_POLICY_RULE = Satisfies(
    lambda field, value: vectorised(value),
    "a policy with a vectorised form (`escs policies`)",
    bad=("nobody", 1.5),
)
"""The rule of a policy that arrays of scenarios run."""


def policy_decisions(
    policy: PolicyLike | VectorisedPolicy,
    cost_barrier: npt.ArrayLike,
    occupants: npt.ArrayLike,
    cost_pedestrians: npt.ArrayLike,
    pedestrians: npt.ArrayLike,
    utilitarian: npt.NDArray[np.int8],
    steering_angle: float = PAPER_STEERING_ANGLE,
) -> npt.NDArray[np.int8]:
    """A policy's decision codes for the batch's two options.

    ``utilitarian`` is :attr:`Evaluation.decision` for the same rows: the
    utilitarian policy (at the default tolerance) is that, already made;
    any other policy must have a vectorised form
    (:class:`~escs.decision.policies.VectorisedPolicy`).

    Raises
    ------
    escs.InputError
        If the policy is unknown or has no vectorised form.
    """
    resolved = vectorised(policy)
    if type(resolved) is Utilitarian and resolved.rtol == TIE_RTOL:
        return utilitarian
    steers = resolved.steers(
        cost_barrier, occupants, cost_pedestrians, pedestrians, steering_angle
    )
    return np.asarray(steers, dtype=np.int8).reshape(np.shape(utilitarian))


def evaluate(
    speed: npt.ArrayLike,
    occupants: npt.ArrayLike,
    pedestrians: npt.ArrayLike,
    distance: npt.ArrayLike = PAPER_DISTANCE,
    *,
    barrier_distance: npt.ArrayLike | None = None,
    pedestrian_distance: npt.ArrayLike | None = None,
    mass: npt.ArrayLike | None = None,
    stiffness: npt.ArrayLike | None = None,
    convention: Convention = "corrected",
    severity: SeverityModel = "fuzzy",
    policy: PolicyLike | VectorisedPolicy = "utilitarian",
    parameters: ModelParameters = PAPER,
    chunk_size: int = 1 << 22,
    out: Evaluation | None = None,
) -> Evaluation:
    """Costs of both options and a policy's decision, for arrays.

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
    severity : {"fuzzy", "risk", "harm"}, optional
        How a contact is costed, as :func:`~escs.decision.pipeline.decide`
        costs it (:func:`~escs.kernel.formulas.figure_1_contact`): the
        paper's fuzzy cost (default), expected fatalities or expected MAIS3+
        injuries.  The fuzzy cost has a vectorised fast path; the others are
        costed scenario by scenario (compiled, several times slower).
    policy : str or VectorisedPolicy, optional
        The policy that decides (:func:`vectorised`): any policy with a
        vectorised form, the utilitarian by default.
    parameters : ModelParameters, optional
        Model parameters.
    chunk_size : int, optional
        Scenarios per chunk where inputs must be broadcast or widened (those
        not float64, or int64 for integer counts) or outputs are not
        C-contiguous, which bounds the memory of their buffers: about 8 bytes
        a scenario each (32 MB at the default 4,194,304).  Inputs and outputs
        used in place need no chunks and are evaluated in one pass.
    out : Evaluation, optional
        Preallocated outputs of the broadcast shape (e.g. memory-mapped files).

    Returns
    -------
    Evaluation
        ``cost_barrier``, ``cost_pedestrians`` and ``decision`` (the
        policy's).

    Raises
    ------
    ValueError
        If an input is out of range (the message names the first bad value),
        the convention is unknown, or ``out`` has the wrong shape.

    Notes
    -----
    Equal to :func:`escs.decision.pipeline.decide` with the same severity and policy,
    element for element, to rounding (the same formulas in the same order, compiled).
    """
    convention = check_convention(convention)
    severity = named_severity("severity", severity)
    chooser = vectorised(policy)
    if not isinstance(parameters, ModelParameters):
        raise InputError(
            f"Invalid parameters {shown(parameters)}: must be a ModelParameters instance."
        )
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise InputError(f"Invalid chunk_size {shown(chunk_size)}: must be a whole number >= 1.")
    d_b = distance if barrier_distance is None else barrier_distance
    d_p = distance if pedestrian_distance is None else pedestrian_distance
    vehicle = parameters.vehicle
    inputs = {
        "speed": speed,
        "occupants": occupants,
        "pedestrians": pedestrians,
        "barrier_distance": d_b,
    }
    # One distance for both paths (the default) is braked over once.
    shared = d_p is d_b
    if not shared:
        inputs["pedestrian_distance"] = d_p
    if mass is not None:
        inputs["mass"] = mass
    if stiffness is not None:
        inputs["stiffness"] = stiffness
    arrays: dict[str, npt.NDArray[Any]] = {}
    for name, value in inputs.items():
        try:
            arrays[name] = value if isinstance(value, np.ndarray) else np.asarray(value)
        except ValueError:  # a ragged nesting of lists
            arrays[name] = np.asarray(None)
        if arrays[name].dtype.kind not in "iuf":
            raise InputError.of(name, value, "must be numeric")
        if arrays[name].dtype == np.float16:  # which Numba does not compile: exact in float64
            arrays[name] = arrays[name].astype(np.float64)
    shape: tuple[int, ...] = ()
    for name, array in arrays.items():
        try:
            shape = np.broadcast_shapes(shape, array.shape)
        except ValueError:
            rule = f"has shape {array.shape}, which does not broadcast with {shape}"
            raise InputError.of(name, inputs[name], rule) from None
    total = math.prod(shape)
    fresh_out = out is None
    if out is None:
        out = Evaluation(
            cost_barrier=np.empty(shape),
            cost_pedestrians=np.empty(shape),
            decision=np.empty(shape, dtype=np.int8),
            convention=convention,
            severity=severity,
        )
    else:
        _check_out(out, shape, convention, severity)
    targets: tuple[npt.NDArray[Any], ...] = (out.cost_barrier, out.cost_pedestrians, out.decision)
    # A C-contiguous output is written in place through a flat view; any other
    # layout (a strided slice, a transposed array) through a chunk buffer.
    direct = [target.flags.c_contiguous for target in targets]
    outputs: list[Any] = [
        target.reshape(-1) if flat else np.empty(min(chunk_size, total), dtype=target.dtype)
        for target, flat in zip(targets, direct, strict=True)
    ]
    if numba.get_num_threads() > 1 and total > _LEAST_SHARE:  # threaded: see _touch
        for output, flat in zip(outputs, direct, strict=True):
            if fresh_out or not flat:
                _touch(output)
    p = parameters.longitudinal
    limits = BatchLimits(p.max_speed, float(vehicle.seats), float(MAX_COUNT))
    law = BrakingLaw(p.force, p.drag_coefficient, p.gain, p.max_deceleration)
    laden = LadenVehicle(vehicle.base_mass, vehicle.occupant_mass, parameters.crash.stiffness)
    table = regime_table(law, laden, vehicle.seats)
    deformation, speeds = parameters.deformation_universe, parameters.pedestrian_universe
    universes = (
        Universe(deformation.peaks, deformation.spacing),  # type: ignore[arg-type]
        Universe(speeds.peaks, speeds.spacing),  # type: ignore[arg-type]
    )
    empty = np.empty(0)
    # Inputs read in place and outputs written in place need no chunks: one pass,
    # so that threads never wait for each other at a chunk's end.
    in_place = all(
        a.size == 1
        or (a.shape == shape and a.flags.c_contiguous and a.dtype == _compiled_dtype(k, a.dtype))
        for k, a in arrays.items()
    )
    step = max(total, 1) if in_place and all(direct) else chunk_size
    for start in range(0, total, step):
        stop = min(start + step, total)
        pieces = {k: _piece(a, start, stop, shape) for k, a in arrays.items()}
        given = {k: _compiled(k, piece) for k, piece in pieces.items()}
        views = [
            o[start:stop] if flat else o[: stop - start]
            for o, flat in zip(outputs, direct, strict=True)
        ]
        arguments = (
            given["speed"],
            given["barrier_distance"],
            None if shared else given["pedestrian_distance"],
            given.get("mass", empty),
            given["occupants"],
            given["pedestrians"],
            given.get("stiffness", empty),
            limits,
            law,
            laden,
            table,
            regime_columns(table),
            *universes,
            convention == "published",
            SEVERITY_MODELS.index(severity),
            ROAD_USERS["pedestrians"].mass,
            *views,
        )
        threads = min(numba.get_num_threads(), -(-(stop - start) // _LEAST_SHARE))
        work = functools.partial(_block, arguments)
        bad = [i for i in in_blocks(stop - start, work, threads) if i >= 0]
        if bad:
            _raise_first(min(bad), pieces, parameters)
        for target, buffer, flat in zip(targets, outputs, direct, strict=True):
            if not flat:
                target.flat[start:stop] = buffer[: stop - start]
    decided = policy_decisions(  # the kernel's decision is Algorithm 2's
        chooser,
        out.cost_barrier,
        np.broadcast_to(arrays["occupants"], shape),
        out.cost_pedestrians,
        np.broadcast_to(arrays["pedestrians"], shape),
        out.decision,
    )
    if decided is not out.decision:
        out.decision[...] = decided
    return out


_LEAST_SHARE = 1 << 17  # scenarios worth a thread of their own: about 1 ms of work


def _touch(fresh: npt.NDArray[Any]) -> None:
    """Fault a fresh array's pages in from the calling thread.

    One write a page: the kernel zeroes each page on its first touch either
    way.  Measured with fresh outputs, two threads faulting their pages in
    at once (huge pages, 2 MB at a time) now and then stalled each other
    for milliseconds, and two threads came out slower than one.
    """
    fresh.reshape(-1)[:: max(mmap.PAGESIZE // fresh.itemsize, 1)] = 0


def _block(arguments: tuple[Any, ...], bounds: npt.NDArray[np.int64], own: int) -> int:
    return int(evaluate_block(bounds, own, *arguments))


def _check_out(out: Any, shape: tuple[int, ...], convention: str, severity: str) -> None:
    """Refuse outputs that evaluate() could not fill as asked."""
    if not isinstance(out, Evaluation):
        raise InputError(f"Invalid out {type(out).__name__}: must be an Evaluation.")
    if out.severity != severity:
        rule = f"must be {shown(severity)}, the severity model evaluated"
        raise InputError.of("out severity", out.severity, rule)
    if out.convention != convention:
        raise InputError(
            f"Invalid out convention {shown(out.convention)}: must be {shown(convention)}, the "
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
