"""Figure 1 fused for the batch: every stage and the policies."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numba.extending
import numpy as np
import numpy.typing as npt

from escs.kernel import compiled  # noqa: F401 - registers the formulas with Numba first
from escs.kernel import formulas as f

__all__ = [
    "BatchLimits",
    "BrakingLaw",
    "LadenVehicle",
    "Regimes",
    "Universe",
    "evaluate_block",
    "maximin_arrays",
    "regime_columns",
    "regime_table",
    "utilitarian_arrays",
]


@numba.njit(cache=True, nogil=True)
def utilitarian_arrays(
    costs: Any, steering_angles: Any, rtol: float, chosen: Any
) -> None:  # pragma: no cover - compiled
    """Algorithm 2 row by row.

    Among the options tied with the cheapest, the one with the smallest
    absolute steering angle (then the first).
    """
    for row in range(costs.shape[0]):
        chosen[row] = f.utilitarian_choice(costs[row], steering_angles[row], rtol)


@numba.njit(cache=True, nogil=True)
def maximin_arrays(
    cost_stay: Any,
    people_stay: Any,
    cost_steer: Any,
    people_steer: Any,
    steering_angle: float,
    steers: Any,
) -> None:  # pragma: no cover - compiled
    """Maximin between staying on course and steering.

    The worst-off person's severity is the cost per person (0 for nobody).
    """
    for i in range(cost_stay.size):
        worst_stay = f.per_person(cost_stay[i], people_stay[i])
        worst_steer = f.per_person(cost_steer[i], people_steer[i])
        steers[i] = f.maximin_prefers(
            worst_steer, cost_steer[i], steering_angle, worst_stay, cost_stay[i], 0.0
        )


class BatchLimits(NamedTuple):
    """What the batch evaluator accepts (speed [m/s], people)."""

    max_speed: float
    seats: float
    max_count: float


class BrakingLaw(NamedTuple):
    """Eq. (4): ``F`` [N], ``c`` [N s/m], ``P`` [s/m], ``a_max``."""

    force: float
    drag: float
    gain: float
    max_deceleration: float


class LadenVehicle(NamedTuple):
    """Masses [kg] and the default crash stiffness [N/m]."""

    base_mass: float
    occupant_mass: float
    stiffness: float


class Universe(NamedTuple):
    """A fuzzy universe: its five peaks and their spacing [unit]."""

    peaks: tuple[float, float, float, float, float]
    spacing: float


_INT32_MAX = 2**31 - 1
"""The largest count :func:`_count` converts as it is (``MAX_COUNT`` is below)."""


def _count(value: Any) -> tuple[float, bool]:  # pragma: no cover - compiled
    """A count read from its array, as a float, and if it is whole.

    Compiled only (:func:`_count_compiled`): an integer is whole, and is
    clamped into int32 before it is converted, as AVX2 converts int32 to
    float64 in vector registers but int64 one element at a time (measured:
    the batch loop vectorises only so).  A count above :data:`_INT32_MAX` is
    out of range either way, and a negative one stays negative.
    """
    raise NotImplementedError("compiled only: called from the batch loop")


@numba.extending.overload(_count)
def _count_compiled(value: Any) -> Any:
    """:func:`_count` for the value's type."""
    if value in numba.types.signed_domain:

        def signed(value: Any) -> tuple[float, bool]:
            return float(np.int32(min(max(value, -1), _INT32_MAX))), True

        return signed
    if isinstance(value, numba.types.Integer):

        def unsigned(value: Any) -> tuple[float, bool]:
            return float(np.int32(min(value, _INT32_MAX))), True

        return unsigned

    def real(value: Any) -> tuple[float, bool]:
        number = float(value)
        return number, number == math.floor(number)

    return real


@numba.njit(cache=True, nogil=True)
def _within(value: float, low: float, high: float) -> bool:  # pragma: no cover - compiled
    """Whether ``value`` is finite and in ``[low, high]``."""
    return math.isfinite(value) & (low <= value) & (value <= high)


@numba.njit(cache=True, nogil=True)
def _whole(value: float, low: float, high: float) -> bool:  # pragma: no cover - compiled
    """:func:`_within`, and a whole number."""
    return _within(value, low, high) & (value == math.floor(value))


@numba.njit(cache=True, nogil=True)
def _positive(value: float) -> bool:  # pragma: no cover - compiled
    return math.isfinite(value) & (value > 0.0)


@numba.njit(cache=True, nogil=True)
def _speed(value: float, limits: Any) -> bool:  # pragma: no cover - compiled
    within: bool = value <= limits.max_speed
    return _positive(value) & within


@numba.njit(cache=True, nogil=True)
def _first_bad(
    v0: float, n_o: float, n_p: float, d_b: float, d_p: float, m: float, k: float, limits: Any
) -> int:  # pragma: no cover - compiled
    """Code of the first field out of range (1..7), 0 if none."""
    if not _speed(v0, limits):
        return 1
    if not _whole(n_o, 0.0, limits.seats):
        return 2
    if not _whole(n_p, 0.0, limits.max_count):
        return 3
    if not _positive(d_b):
        return 4
    if not _positive(d_p):
        return 5
    if not _positive(m):
        return 6
    if not _positive(k):
        return 7
    return 0


@numba.njit(cache=True, nogil=True)
def _in_range(
    v0: float,
    n_o: float,
    n_p: float,
    whole: bool,
    d_b: float,
    d_p: float,
    m: float,
    k: float,
    limits: Any,
) -> bool:  # pragma: no cover - compiled
    """Whether :func:`_first_bad` finds nothing, without branches.

    ``whole`` says that both counts are whole numbers (:func:`_count`).
    """
    counts = _within(n_o, 0.0, limits.seats) & _within(n_p, 0.0, limits.max_count) & whole
    return (
        _speed(v0, limits) & counts & _positive(d_b) & _positive(d_p) & _positive(m) & _positive(k)
    )


class Regimes(NamedTuple):
    """The table columns the common cases need, by occupants."""

    saturated_above: tuple[float, ...]
    tail: tuple[float, ...]
    per_speed: tuple[float, ...]


def regime_columns(table: npt.NDArray[np.float64]) -> Regimes:
    """Saturation speed, stopping tail and sqrt(m / k) columns."""
    return Regimes(*(tuple(float(x) for x in table[:, column]) for column in (1, 3, 4)))


def regime_table(law: BrakingLaw, vehicle: LadenVehicle, seats: int) -> npt.NDArray[np.float64]:
    """Braking regime and deformation per speed, per occupant count.

    Rows of (linear rate, saturation speed, linear-law speed, distance to stop
    from the saturation speed, sqrt(m / k)),
    from :func:`~escs.kernel.formulas.braking_regime` and
    :func:`~escs.kernel.formulas.deformation_per_speed` of the laden mass.
    """
    rows = []
    for n in range(seats + 1):
        mass = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, float(n))
        regime = f.braking_regime(mass, law.force, law.drag, law.gain, law.max_deceleration)
        rows.append((*regime, f.deformation_per_speed(mass, vehicle.stiffness)))
    return np.array(rows, dtype=np.float64)


@numba.njit(cache=True, nogil=True)
def _pick(values: Any, index: float) -> Any:  # pragma: no cover - compiled
    """``values[index]`` by selection (a whole index in range).

    The index may be an int or a float.  The same as indexing a tuple, but
    with no bounds check and no branch, so that loops calling it vectorise.
    """
    picked = values[0]
    for position, value in enumerate(values):
        if position == index:
            picked = value
    return picked


_STRIDE = 2048
"""Scenarios :func:`evaluate_block` takes at a time (its scratch stays in cache)."""


@numba.njit(cache=True, nogil=True)
def _take(out: Any, array: Any, lo: int) -> None:  # pragma: no cover - compiled
    """``out`` from ``array[lo:]``, or ``array[0]`` broadcast."""
    if array.size == 1:
        value = float(array[0])
        for j in range(out.size):
            out[j] = value
    else:
        piece = array[lo : lo + out.size]
        for j in range(out.size):
            out[j] = piece[j]


@numba.njit(cache=True, nogil=True, inline="always")
def _scenario(
    v0: float,
    n_o: float,
    n_p: float,
    d_b: float,
    d_p: float,
    m: float,
    k: float,
    given: bool,
    limits: Any,
    law: Any,
    table: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
    model: int,
    walker_mass: float,
) -> tuple[bool, float, float, int]:  # pragma: no cover - compiled
    """One scenario in full: range check, costs and decision.

    ``given`` says that ``m`` or ``k`` are the caller's, else the braking
    regime comes from ``table`` (:func:`regime_table`).  Inlined into its
    caller's loop (a call per scenario costs a tenth of the time with a
    given mass).  ``model`` is the severity model's index in
    :data:`~escs.kernel.formulas.SEVERITY_MODELS`: the fuzzy cost (0) directly,
    the others through :func:`~escs.kernel.formulas.figure_1_contact`, as
    the scalar decision costs them.
    """
    if _first_bad(v0, n_o, n_p, d_b, d_p, m, k, limits):
        return True, math.nan, math.nan, 0
    force, drag, a_max = law.force, law.drag, law.max_deceleration
    if given:
        rate, saturated, linear, tail = f.braking_regime(m, force, drag, law.gain, a_max)
        per_speed = f.deformation_per_speed(m, k)
    else:
        row = int(n_o)
        rate, saturated, linear = table[row, 0], table[row, 1], table[row, 2]
        tail, per_speed = table[row, 3], table[row, 4]
    hit_b, v_b, _ = f.impact(v0, d_b, m, force, drag, a_max, rate, saturated, linear, tail)
    hit_p, v_p, _ = f.impact(v0, d_p, m, force, drag, a_max, rate, saturated, linear, tail)
    saturate = not published
    if model != 0:
        d, s = deformation, impact_speeds
        c_b = f.figure_1_contact(
            True, v_b if hit_b else 0.0, m, k, int(n_o), int(n_p), walker_mass, model,
            published, d.peaks, d.spacing, s.peaks, s.spacing,
        )[2]  # fmt: skip
        c_p = f.figure_1_contact(
            False, v_p if hit_p else 0.0, m, k, int(n_o), int(n_p), walker_mass, model,
            published, d.peaks, d.spacing, s.peaks, s.spacing,
        )[2]  # fmt: skip
        return False, c_b, c_p, 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1
    c_b = 0.0
    if hit_b and n_o > 0:
        delta = f.peak_deformation(v_b, per_speed)
        exchange = f.exchanged_segment(published, True)
        peaks, spacing = deformation.peaks, deformation.spacing
        c_b = f.fuzzy_cost(delta, int(n_o), peaks, spacing, saturate, exchange)[6]
    c_p = 0.0
    if hit_p and n_p > 0:
        peaks, spacing = impact_speeds.peaks, impact_speeds.spacing
        c_p = f.fuzzy_cost(v_p, int(n_p), peaks, spacing, saturate, -1)[6]
    # Algorithm 2 between the two: steer only if staying is strictly dearer.
    return False, c_b, c_p, 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _common_cases(
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    occupants: Any,
    pedestrians: Any,
    limits: Any,
    law: Any,
    vehicle: Any,
    regimes: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
    rest: Any,
) -> bool:  # pragma: no cover - compiled
    """The common cases of :func:`_scenario`, vectorised.

    With the default masses (``regimes`` from :func:`regime_columns`).
    Branch-free, so that it vectorises: every element is computed as if valid
    and decided by :func:`~escs.kernel.formulas.saturated_impact`; ``rest``
    marks those that are not, for :func:`_scenario` to redo.
    ``pedestrian_distance`` None is the barrier distance, braked over once.
    Returns whether any is marked.
    """
    a_max = law.max_deceleration
    exchange = f.exchanged_segment(published, True)
    saturate = not published
    marked = False
    for j in range(speed.size):
        v0 = float(speed[j])
        (n_o, whole_o), (n_p, whole_p) = _count(occupants[j]), _count(pedestrians[j])
        d_b = float(barrier_distance[j])
        d_p = d_b if pedestrian_distance is None else float(pedestrian_distance[j])
        m = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, n_o)
        whole = whole_o & whole_p
        valid = _in_range(v0, n_o, n_p, whole, d_b, d_p, m, vehicle.stiffness, limits)
        # Whole numbers in range where valid, kept as floats: selection
        # compares them, and the costs multiply them, with no conversion.
        row, people = (n_o, n_p) if valid else (0.0, 0.0)
        # Selected from tuples, not loaded from the table: a load at an index
        # might alias the outputs, and a tuple index out of the compiler's
        # bounds may raise; either keeps the loop from vectorising.
        saturated, tail = _pick(regimes.saturated_above, row), _pick(regimes.tail, row)
        per_speed = _pick(regimes.per_speed, row)
        decided_b, hit_b, v_b = f.saturated_impact(v0, d_b, a_max, saturated, tail)
        if pedestrian_distance is None:  # the same distance: the same braking
            decided_p, hit_p, v_p = decided_b, hit_b, v_b
        else:
            decided_p, hit_p, v_p = f.saturated_impact(v0, d_p, a_max, saturated, tail)
        delta = f.peak_deformation(v_b, per_speed)
        peaks, spacing = deformation.peaks, deformation.spacing
        c_b = f.fuzzy_cost(delta, row, peaks, spacing, saturate, exchange)[6]
        peaks, spacing = impact_speeds.peaks, impact_speeds.spacing
        c_p = f.fuzzy_cost(v_p, people, peaks, spacing, saturate, -1)[6]
        c_b = c_b if hit_b else 0.0
        c_p = c_p if hit_p else 0.0
        cost_barrier[j] = c_b
        cost_pedestrians[j] = c_p
        decision[j] = 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1
        rest[j] = not (valid & decided_b & decided_p)
        marked |= rest[j]
    return marked


@numba.njit(cache=True, nogil=True)
def _at(array: Any, i: int) -> float:  # pragma: no cover - compiled
    """``array[i]`` as a float, or ``array[0]`` if it broadcasts."""
    return float(array[i] if array.size > 1 else array[0])


@numba.njit(cache=True, nogil=True)
def evaluate_block(
    bounds: Any,
    own: int,
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    mass: Any,
    occupants: Any,
    pedestrians: Any,
    stiffness: Any,
    limits: Any,
    law: Any,
    vehicle: Any,
    table: Any,
    regimes: Any,
    deformation: Any,
    impact_speeds: Any,
    published: bool,
    model: int,
    walker_mass: float,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
) -> int:  # pragma: no cover - compiled
    """Figure 1 scenarios ``bounds[own, 0]..bounds[own, 1]``, costed.

    ``bounds`` holds each thread's range, front and back (int64, one row a
    thread).  The range is done in strides of 2,048 scenarios; after each,
    the front is moved on, and the back read afresh: another thread may
    lower it to take the end over.  A stride begun before it was lowered is
    finished, so a few scenarios may be done twice, with identical results,
    but none is left out.  The GIL is released throughout.  Inputs
    of size 1 broadcast; ``pedestrian_distance`` None is the barrier
    distance; ``mass`` / ``stiffness`` may be empty (the defaults, with
    ``table`` from :func:`regime_table` and ``regimes`` its
    :func:`regime_columns`).  ``model`` is the severity model (0: fuzzy;
    another is costed scenario by scenario, ``walker_mass`` the pedestrians'
    mass [kg]).  Returns the index of the first scenario with a field out of
    range (its costs are NaN), or -1.

    With the default masses, :func:`_common_cases` computes 2,048
    scenarios at a time in one vectorised pass (from scratch copies of the
    inputs if some broadcast), and :func:`_scenario` redoes those it leaves
    (out of range, or not decided by the saturated law alone) one by one.
    """
    given = mass.size > 0 or stiffness.size > 0 or model != 0
    d_p_all = barrier_distance if pedestrian_distance is None else pedestrian_distance
    full = speed.size > 1 and barrier_distance.size > 1 and d_p_all.size > 1
    full = full and occupants.size > 1 and pedestrians.size > 1
    lo = bounds[own, 0]
    stride = max(min(_STRIDE, bounds[own, 1] - lo), 0)
    size = 0 if given or full else stride
    v0s, d_bs, d_ps = np.empty(size), np.empty(size), np.empty(size)
    n_os, n_ps = np.empty(size), np.empty(size)
    rest = np.ones(stride, dtype=np.bool_)
    first_bad = -1
    while True:
        hi = min(lo + _STRIDE, bounds[own, 1])  # the back, as another thread may have left it
        n = hi - lo
        if n <= 0:
            break
        c_b, c_p, choice = cost_barrier[lo:hi], cost_pedestrians[lo:hi], decision[lo:hi]
        marked = given  # every scenario in full, below
        if given:
            pass
        elif full:
            marked = _common_cases(
                speed[lo:hi],
                barrier_distance[lo:hi],
                None if pedestrian_distance is None else pedestrian_distance[lo:hi],
                occupants[lo:hi],
                pedestrians[lo:hi],
                limits,
                law,
                vehicle,
                regimes,
                deformation,
                impact_speeds,
                published,
                c_b,
                c_p,
                choice,
                rest,
            )
        else:
            v0, d_b, d_p, n_o, n_p = v0s[:n], d_bs[:n], d_ps[:n], n_os[:n], n_ps[:n]
            _take(v0, speed, lo)
            _take(d_b, barrier_distance, lo)
            _take(n_o, occupants, lo)
            _take(n_p, pedestrians, lo)
            if pedestrian_distance is not None:
                _take(d_p, pedestrian_distance, lo)
            marked = _common_cases(
                v0,
                d_b,
                None if pedestrian_distance is None else d_p,
                n_o,
                n_p,
                limits,
                law,
                vehicle,
                regimes,
                deformation,
                impact_speeds,
                published,
                c_b,
                c_p,
                choice,
                rest,
            )
        for j in range(n if marked else 0):
            if not rest[j]:
                continue
            i = lo + j
            n_o_i = _at(occupants, i)
            if mass.size:
                m = _at(mass, i)
            else:
                m = f.laden_mass(vehicle.base_mass, vehicle.occupant_mass, n_o_i)
            k = _at(stiffness, i) if stiffness.size else vehicle.stiffness
            bad, c_b[j], c_p[j], choice[j] = _scenario(
                _at(speed, i),
                n_o_i,
                _at(pedestrians, i),
                _at(barrier_distance, i),
                _at(d_p_all, i),
                m,
                k,
                given,
                limits,
                law,
                table,
                deformation,
                impact_speeds,
                published,
                model,
                walker_mass,
            )
            if bad and first_bad < 0:
                first_bad = i
        bounds[own, 0] = hi
        lo = hi
    return first_bad
