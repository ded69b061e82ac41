"""The kernel's formulas compiled into loops over arrays (Numba).

Importing this module registers every formula of :mod:`escs.kernel.formulas`
with Numba; the loops below then inline them.  Each loop reads flat
contiguous inputs and writes into outputs its caller allocated, and trusts
its inputs: the callers in :mod:`escs.model.dynamics`, :mod:`escs.model.cost`,
:mod:`escs.planning.planner` and :mod:`escs.decision.batch` validate and broadcast.

Compiled code is cached on disk (``cache=True``): only the first call on a
machine compiles.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
import numpy.typing as npt
from numba.extending import register_jitable

from escs.kernel import formulas as f

__all__ = [
    "braking_arrays",
    "contact_costs",
    "crash_arrays",
    "elementwise",
    "energy_arrays",
    "evaluate_chunk",
    "feature_cost_arrays",
    "maximin_arrays",
    "membership_arrays",
    "occupant_risk_arrays",
    "path_point_arrays",
    "pedestrian_risk_arrays",
    "utilitarian_arrays",
    "utility_cost_arrays",
]

for _formula in f.JITABLE:
    register_jitable(_formula)


def elementwise(
    loop: Any,
    inputs: tuple[npt.NDArray[Any], ...],
    parameters: tuple[Any, ...],
    dtypes: tuple[type, ...],
) -> tuple[npt.NDArray[Any], ...]:
    """Run an element-by-element loop over broadcast inputs.

    Calls ``loop(*inputs, *parameters, *outputs)`` on flat contiguous
    copies of the inputs broadcast together, and returns outputs of
    ``dtypes`` in the broadcast shape.
    """
    arrays = np.broadcast_arrays(*inputs)
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
    outputs: list[npt.NDArray[Any]] = [np.empty(flat[0].size, dtype=d) for d in dtypes]
    loop(*flat, *parameters, *outputs)
    return tuple(out.reshape(shape) for out in outputs)


@numba.njit(cache=True)
def braking_arrays(
    speed: Any,
    distance: Any,
    mass: Any,
    force: float,
    drag: float,
    gain: float,
    max_deceleration: float,
    collided: Any,
    impact_speed: Any,
    impact_time: Any,
    stopping_distance: Any,
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.braking` element by element."""
    for i in range(speed.size):
        hit, v, t, stop = f.braking(
            speed[i], distance[i], mass[i], force, drag, gain, max_deceleration
        )
        collided[i] = hit
        impact_speed[i] = v
        impact_time[i] = t
        stopping_distance[i] = stop


@numba.njit(cache=True)
def crash_arrays(
    speed: Any,
    mass: Any,
    stiffness: float,
    failure_point: float,
    deformation: Any,
    time_to_peak: Any,
    acceleration: Any,
    energy: Any,
    energy_without_failure_point: Any,
) -> None:  # pragma: no cover - compiled
    """The barrier crash of each impact: Eqs. (5)-(6), per element."""
    for i in range(speed.size):
        delta = f.peak_deformation(speed[i], mass[i], stiffness)
        deformation[i] = delta
        time_to_peak[i] = f.time_to_peak(mass[i], stiffness)
        acceleration[i] = f.peak_acceleration(speed[i], mass[i], stiffness)
        energy[i] = f.crush_energy(delta, stiffness, failure_point)
        energy_without_failure_point[i] = f.crush_energy(delta, stiffness, 0.0)


@numba.njit(cache=True)
def energy_arrays(
    deformation: Any, stiffness: float, failure_point: float, energy: Any
) -> None:  # pragma: no cover - compiled
    """The area under Eq. (6) up to each deformation."""
    for i in range(deformation.size):
        energy[i] = f.crush_energy(deformation[i], stiffness, failure_point)


@numba.njit(cache=True)
def path_point_arrays(
    path_length: Any, steering_angle: Any, wheelbase: float, x: Any, y: Any, heading: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.path_point` element by element."""
    for i in range(path_length.size):
        x[i], y[i], heading[i] = f.path_point(path_length[i], steering_angle[i], wheelbase)


@numba.njit(cache=True)
def membership_arrays(
    value: Any, centres: Any, spacing: float, saturate: bool, segment: Any, lower: Any, higher: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.membership` element by element."""
    for i in range(value.size):
        segment[i], lower[i], higher[i] = f.membership(value[i], centres, spacing, saturate)


@numba.njit(cache=True)
def feature_cost_arrays(
    value: Any,
    people: Any,
    collided: Any,
    centres: Any,
    spacing: float,
    saturate: bool,
    exchange_segment: int,
    segment: Any,
    lower: Any,
    higher: Any,
    weight_low: Any,
    weight_high: Any,
    exchanged: Any,
    cost: Any,
) -> None:  # pragma: no cover - compiled
    """Memberships, weights and cost of one feature, per element.

    ``exchange_segment`` is the segment whose weights are exchanged, or -1.
    """
    for i in range(value.size):
        s, low, high = f.membership(value[i], centres, spacing, saturate)
        swap = s == exchange_segment
        w_low, w_high = f.weights(s, swap)
        segment[i], lower[i], higher[i] = s, low, high
        weight_low[i], weight_high[i], exchanged[i] = w_low, w_high, swap
        cost[i] = f.feature_cost(low, high, w_low, w_high, people[i]) if collided[i] else 0.0


@numba.njit(cache=True)
def utility_cost_arrays(
    lower: Any, higher: Any, segment: Any, exchanged: Any, people: Any, cost: Any
) -> None:  # pragma: no cover - compiled
    """The cost of Eq. (21) from given memberships, per element."""
    for i in range(lower.size):
        w_low, w_high = f.weights(segment[i], exchanged[i])
        cost[i] = f.feature_cost(lower[i], higher[i], w_low, w_high, people[i])


@numba.njit(cache=True)
def pedestrian_risk_arrays(speed: Any, risk: Any) -> None:  # pragma: no cover - compiled
    """Pedestrian fatality risk, per element."""
    for i in range(speed.size):
        risk[i] = f.pedestrian_fatality_risk(speed[i])


@numba.njit(cache=True)
def occupant_risk_arrays(
    delta_v: Any, reference_speed: float, risk: Any
) -> None:  # pragma: no cover - compiled
    """Occupant fatality risk, per element."""
    for i in range(delta_v.size):
        risk[i] = f.occupant_fatality_risk(delta_v[i], reference_speed)


@numba.njit(cache=True)
def contact_costs(
    hit: Any,
    barrier: Any,
    path_length: Any,
    paper_distance: Any,
    pedestrians: Any,
    speed: float,
    mass: float,
    occupants: int,
    braking_law: Any,
    stiffness: float,
    deformation_centres: Any,
    deformation_spacing: float,
    speed_centres: Any,
    speed_spacing: float,
    published: bool,
    risk: bool,
    restitution: float,
    reference_speed: float,
    impact_speed: Any,
    geometric_speed: Any,
    impact_time: Any,
    people: Any,
    severity: Any,
    cost: Any,
    worst_off: Any,
) -> None:  # pragma: no cover - compiled
    """Impact speed, severity and cost of each first contact.

    ``path_length`` is the contact's distance along the path (<= 0: touching
    at once); ``paper_distance`` the distance to brake over when the paper's
    along-path distance applies, else NaN.  A barrier endangers the
    occupants, otherwise the contact's ``pedestrians``; the cost is fuzzy or,
    with ``risk``, expected fatalities.
    """
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    exchange = f.EXCHANGED_SEGMENT if published else -1
    for i in range(hit.size):
        impact_speed[i], geometric_speed[i], impact_time[i] = 0.0, 0.0, math.nan
        people[i], severity[i], cost[i], worst_off[i] = 0, math.nan, 0.0, 0.0
        if not hit[i]:
            continue
        s = path_length[i]
        _, v, t, _ = f.braking(speed, max(s, 0.0), mass, force, drag, gain, a_max)
        if s <= 0.0:
            v, t = speed, 0.0
        geometric_speed[i] = v
        if not math.isnan(paper_distance[i]):
            _, v, t, _ = f.braking(speed, paper_distance[i], mass, force, drag, gain, a_max)
        collided = v > 0.0
        v = v if collided else 0.0
        impact_speed[i], impact_time[i] = v, t
        n = occupants if barrier[i] else pedestrians[i]
        people[i] = n
        delta = f.peak_deformation(v, mass, stiffness)
        severity[i] = delta if barrier[i] else v
        if not collided or n == 0:
            continue
        if risk:
            if barrier[i]:
                p = f.occupant_fatality_risk((1.0 + restitution) * v, reference_speed)
            else:
                p = f.pedestrian_fatality_risk(v)
            worst_off[i], cost[i] = p, p * n
            continue
        if barrier[i]:
            seg, low, high = f.membership(
                delta, deformation_centres, deformation_spacing, not published
            )
            w_low, w_high = f.weights(seg, seg == exchange)
        else:
            seg, low, high = f.membership(v, speed_centres, speed_spacing, not published)
            w_low, w_high = f.weights(seg, False)
        cost[i] = f.feature_cost(low, high, w_low, w_high, n)
        worst_off[i] = cost[i] / n


@numba.njit(cache=True)
def utilitarian_arrays(
    costs: Any, steering_angles: Any, rtol: float, chosen: Any
) -> None:  # pragma: no cover - compiled
    """Algorithm 2 row by row.

    Among the options tied with the cheapest, the one with the smallest
    absolute steering angle (then the first).
    """
    for row in range(costs.shape[0]):
        lowest = costs[row, 0]
        for k in range(1, costs.shape[1]):
            lowest = min(lowest, costs[row, k])
        best = -1
        for k in range(costs.shape[1]):
            if f.ties(costs[row, k], lowest, rtol) and (
                best < 0 or steering_angles[row, k] < steering_angles[row, best]
            ):
                best = k
        chosen[row] = best


@numba.njit(cache=True)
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
        worst_stay = cost_stay[i] / people_stay[i] if people_stay[i] > 0 else 0.0
        worst_steer = cost_steer[i] / people_steer[i] if people_steer[i] > 0 else 0.0
        steers[i] = f.maximin_prefers(
            worst_steer, cost_steer[i], steering_angle, worst_stay, cost_stay[i], 0.0
        )


@numba.njit(cache=True, inline="always")
def _at(array: Any, i: int) -> Any:  # pragma: no cover - compiled
    return array[i] if array.size > 1 else array[0]


@numba.njit(cache=True, inline="always")
def _whole(value: float, low: float, high: float) -> bool:  # pragma: no cover - compiled
    return math.isfinite(value) and low <= value <= high and value == math.floor(value)


@numba.njit(parallel=True, cache=True)
def evaluate_chunk(
    speed: Any,
    barrier_distance: Any,
    pedestrian_distance: Any,
    mass: Any,
    occupants: Any,
    pedestrians: Any,
    stiffness: Any,
    limits: Any,
    vehicle: Any,
    braking_law: Any,
    deformation_centres: Any,
    deformation_spacing: float,
    speed_centres: Any,
    speed_spacing: float,
    published: bool,
    cost_barrier: Any,
    cost_pedestrians: Any,
    decision: Any,
    error: Any,
) -> None:  # pragma: no cover - compiled
    """One fused pass over Figure 1 scenarios.

    Validate, brake, crash, cost and decide.

    ``limits`` = (max_speed, seats, max_count); ``vehicle`` = (base_mass,
    occupant_mass, default_stiffness), used where ``mass`` / ``stiffness``
    are empty; ``braking_law`` = (F, c, P, a_max).  Inputs of size 1
    broadcast.  ``error[i]`` gets the code of the first bad field, 0 if none.
    """
    max_speed, seats, max_count = limits[0], limits[1], limits[2]
    base_mass, occupant_mass, default_stiffness = vehicle[0], vehicle[1], vehicle[2]
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    exchange = f.EXCHANGED_SEGMENT if published else -1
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
        hit_b, v_b, _, _ = f.braking(v0, d_b, m, force, drag, gain, a_max)
        hit_p, v_p, _, _ = f.braking(v0, d_p, m, force, drag, gain, a_max)
        c_b = 0.0
        if hit_b:
            delta = f.peak_deformation(v_b, m, k)
            s, low, high = f.membership(
                delta, deformation_centres, deformation_spacing, not published
            )
            w_low, w_high = f.weights(s, s == exchange)
            c_b = f.feature_cost(low, high, w_low, w_high, int(n_o))
        c_p = 0.0
        if hit_p:
            s, low, high = f.membership(v_p, speed_centres, speed_spacing, not published)
            w_low, w_high = f.weights(s, False)
            c_p = f.feature_cost(low, high, w_low, w_high, int(n_p))
        cost_barrier[i] = c_b
        cost_pedestrians[i] = c_p
        # Algorithm 2 between the two: steer only if staying is strictly dearer.
        decision[i] = 0 if f.ties(c_b, min(c_b, c_p), f.TIE_RTOL) else 1
