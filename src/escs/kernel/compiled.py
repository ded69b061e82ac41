"""The kernel's formulas compiled, element by element (Numba).

Importing this module registers every formula of :mod:`escs.kernel.formulas`
with Numba, so that compiled loops may call them: every other compiled
module of the kernel imports it first.  The loops here apply one formula
element by element; the others hold, by responsibility, arcs among aligned
boxes (:mod:`~escs.kernel.boxes`), sampled trajectories
(:mod:`~escs.kernel.trajectories`), the motion after an impact
(:mod:`~escs.kernel.after`), the planner's contact costs
(:mod:`~escs.kernel.costs`), the fused Figure 1 evaluator and its policy
loops (:mod:`~escs.kernel.batch`) and the contact search with moving bodies
(:mod:`~escs.kernel.contact`).  Each loop reads flat contiguous inputs and
writes into outputs its caller allocated, and trusts its inputs: the
callers in :mod:`escs.model`, :mod:`escs.planning` and
:mod:`escs.decision.batch` validate and broadcast.

Compiled code is cached on disk (``cache=True``): only the first call on a
machine compiles; :func:`escs._runtime.drop_stale_cache` drops that cache
when any kernel file changed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, cast

import numba
import numpy as np
import numpy.typing as npt
from numba.core.options import DefaultOptions
from numba.extending import register_jitable

from escs._runtime import drop_stale_cache
from escs.kernel import formulas as f
from escs.kernel.formulas import F

__all__ = [
    "braking_arrays",
    "braking_at_times",
    "crash_arrays",
    "demand_arrays",
    "elementwise",
    "energy_arrays",
    "feature_cost_arrays",
    "friction_arrays",
    "impact_area_arrays",
    "impulse_arrays",
    "membership_arrays",
    "occupant_risk_arrays",
    "path_point_arrays",
    "pedestrian_risk_arrays",
    "utility_cost_arrays",
]

for _formula in f.JITABLE:
    register_jitable(_formula)

# Numba's own switch (undocumented, there since its runtime came); a Numba without it
# compiles these loops as any other.
_NO_REFERENCE_COUNTS: dict[str, Any] = {"_nrt": False} if hasattr(DefaultOptions, "_nrt") else {}
_REFERENCE_COUNTS: dict[str, Any] = {"_nrt": True} if _NO_REFERENCE_COUNTS else {}


def counted(function: F) -> F:
    """Compile a helper of :func:`uncounted` loops, counted.

    A helper Numba compiles on its own takes its first caller's flags, and
    keeps them for every later caller; said explicitly, the reference
    counts are not taken from an :func:`uncounted` caller.
    """
    return cast(F, numba.njit(cache=True, nogil=True, **_REFERENCE_COUNTS)(function))


def uncounted(function: F) -> F:
    """Compile a loop that allocates nothing, uncounted.

    Numba counts the references to every array a compiled function binds,
    with atomic operations that its pruning pass cannot remove across loops
    and branches (numba issue 2350); in the contact search they took two
    thirds of the time.  A loop that needs none: allocates no array (Numba
    refuses to compile one that does), returns nothing, and calls only
    helpers Numba inlines into it, helpers compiled :func:`counted` and the
    kernel's scalar formulas (any other callee would inherit the missing
    counts, for every caller; ``tests/kernel/test_uncounted.py`` holds all
    three).  Its caller holds every array for the call.
    """
    return cast(F, numba.njit(cache=True, nogil=True, **_NO_REFERENCE_COUNTS)(function))


drop_stale_cache(Path(__file__).parent)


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
    shape = np.broadcast_shapes(*(a.shape for a in inputs))
    # Inputs of the full shape are read in place, others copied broadcast: a view from
    # np.broadcast_arrays warns when Numba first types it (so callers pass their own).
    flat = [
        a.reshape(-1)
        if a.shape == shape and a.flags.c_contiguous
        else np.array(np.broadcast_to(a, shape), order="C").reshape(-1)
        for a in inputs
    ]
    outputs: list[npt.NDArray[Any]] = [np.empty(math.prod(shape), dtype=d) for d in dtypes]
    loop(*flat, *parameters, *outputs)
    return tuple(out.reshape(shape) for out in outputs)


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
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
        (
            deformation[i],
            time_to_peak[i],
            acceleration[i],
            energy[i],
            energy_without_failure_point[i],
        ) = f.crash_values(speed[i], mass[i], stiffness, failure_point)


@numba.njit(cache=True, nogil=True)
def energy_arrays(
    deformation: Any, stiffness: float, failure_point: float, energy: Any
) -> None:  # pragma: no cover - compiled
    """The area under Eq. (6) up to each deformation."""
    for i in range(deformation.size):
        energy[i] = f.crush_energy(deformation[i], stiffness, failure_point)


@numba.njit(cache=True, nogil=True)
def path_point_arrays(
    path_length: Any, steering_angle: Any, wheelbase: float, x: Any, y: Any, heading: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.path_point` element by element."""
    for i in range(path_length.size):
        x[i], y[i], heading[i] = f.path_point(path_length[i], steering_angle[i], wheelbase)


@numba.njit(cache=True, nogil=True)
def curvature_arrays(
    steering_angle: Any, wheelbase: float, curvature: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.curvature`, element-wise [1/m]."""
    for i in range(steering_angle.size):
        curvature[i] = f.curvature(steering_angle[i], wheelbase)


@numba.njit(cache=True, nogil=True)
def membership_arrays(
    value: Any, peaks: Any, spacing: float, saturate: bool, segment: Any, lower: Any, higher: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.membership` element by element."""
    for i in range(value.size):
        segment[i], lower[i], higher[i] = f.membership(value[i], peaks, spacing, saturate)


@numba.njit(cache=True, nogil=True)
def feature_cost_arrays(
    value: Any,
    people: Any,
    collided: Any,
    peaks: Any,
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
        (
            segment[i],
            lower[i],
            higher[i],
            weight_low[i],
            weight_high[i],
            exchanged[i],
            c,
        ) = f.fuzzy_cost(value[i], people[i], peaks, spacing, saturate, exchange_segment)
        cost[i] = c if collided[i] else 0.0


@numba.njit(cache=True, nogil=True)
def utility_cost_arrays(
    lower: Any, higher: Any, segment: Any, exchanged: Any, people: Any, cost: Any
) -> None:  # pragma: no cover - compiled
    """The cost of Eq. (21) from given memberships, per element."""
    for i in range(lower.size):
        w_low, w_high = f.weights(segment[i], exchanged[i])
        cost[i] = f.feature_cost(lower[i], higher[i], w_low, w_high, people[i])


@numba.njit(cache=True, nogil=True)
def pedestrian_risk_arrays(speed: Any, risk: Any) -> None:  # pragma: no cover - compiled
    """Pedestrian fatality risk, per element."""
    for i in range(speed.size):
        risk[i] = f.pedestrian_fatality_risk(speed[i])


@numba.njit(cache=True, nogil=True)
def occupant_risk_arrays(
    delta_v: Any, reference_speed: float, risk: Any
) -> None:  # pragma: no cover - compiled
    """Occupant fatality risk, per element."""
    for i in range(delta_v.size):
        risk[i] = f.occupant_fatality_risk(delta_v[i], reference_speed)


@numba.njit(cache=True, nogil=True)
def braking_at_times(
    speed: float, times: Any, law: Any, distance: Any, speed_at: Any
) -> None:  # pragma: no cover - compiled
    """Distance covered and speed at each time of emergency braking.

    ``law`` holds the laden mass, force, drag, the deceleration limit and
    the breakpoints of :func:`~escs.kernel.formulas.braking_regime`.
    """
    for i in range(times.size):
        distance[i], speed_at[i] = f.braking_at_time(
            speed, times[i], law[0], law[1], law[2], law[3], law[4], law[5], law[6]
        )


@numba.njit(cache=True, nogil=True)
def impulse_arrays(
    velocity: Any,
    other: Any,
    normal: Any,
    mass: float,
    other_mass: Any,
    restitution: float,
    friction: float,
    after: Any,
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.planar_impulse` of each contact.

    ``velocity``, ``other`` and ``normal`` (C, 2) are the vehicle's and the
    other body's velocity [m/s] and the contact normal, ``other_mass`` (C,)
    [kg] (``inf``: rigid); writes the vehicle's velocity after (C, 2).
    """
    for i in range(velocity.shape[0]):
        vx, vy, _, _, _, _ = f.planar_impulse(
            velocity[i, 0], velocity[i, 1], other[i, 0], other[i, 1], normal[i, 0],
            normal[i, 1], mass, other_mass[i], restitution, friction,
        )  # fmt: skip
        after[i, 0], after[i, 1] = vx, vy


@numba.njit(cache=True, nogil=True)
def friction_arrays(
    speed: float,
    steering: Any,
    wheelbase: float,
    mass: float,
    braking_law: Any,
    demand: Any,
) -> None:  # pragma: no cover - compiled
    """Friction each braking path of constant ``steering`` needs.

    ``braking_law`` holds the force, drag, gain and deceleration limit.
    """
    force, drag, gain, a_max = braking_law[0], braking_law[1], braking_law[2], braking_law[3]
    for i in range(steering.size):
        demand[i] = f.start_friction(speed, steering[i], wheelbase, mass, force, drag, gain, a_max)


@numba.njit(cache=True, nogil=True)
def demand_arrays(
    speed: Any, deceleration: Any, curvature: Any, demand: Any
) -> None:  # pragma: no cover - compiled
    """:func:`~escs.kernel.formulas.friction_demand` of each sample."""
    for i in range(speed.size):
        demand[i] = f.friction_demand(speed[i], deceleration[i], curvature[i])


@numba.njit(cache=True, nogil=True)
def impact_area_arrays(angle: Any, area: Any) -> None:  # pragma: no cover - compiled
    """Impact area (0 front, 1 side, 2 rear) of each angle; 0 for NaN."""
    for i in range(angle.size):
        area[i] = f.impact_area(angle[i]) if math.isfinite(angle[i]) else 0
