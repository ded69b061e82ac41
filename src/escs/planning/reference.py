"""The reference planner, integrated with ``solve_ivp``.

Independent of the closed form and of the compiled search; the tests hold
:func:`~escs.planning.planner.plan` to the same choices.
"""

from __future__ import annotations

import numpy as np

from escs._validation import (
    InputError,
    shown,
)
from escs.model.dynamics import (
    MotionParameters,
    vehicle_rhs,
)
from escs.planning.contacts import _box_details, _no_contacts
from escs.planning.costing import _assemble
from escs.planning.geometry import separation, vehicle_corners
from escs.planning.results import Plan
from escs.planning.scenario import PlanScenario, _stop_length
from escs.planning.world import FloatArray

__all__ = [
    "plan_reference",
]


def _reference_contact(
    scenario: PlanScenario, gamma: float, boxes: FloatArray, stop: float
) -> tuple[int, float, tuple[float, float]]:
    """Integrate one candidate up to its first contact.

    The trajectory is integrated to standstill with dense output; the
    separating-axis gap to every obstacle is sampled every millisecond of
    it, and the first sign change is located with Brent's method on the
    dense output.  Independent of :mod:`escs.planning.geometry`'s closed form.
    """
    from scipy.integrate import solve_ivp  # loaded when first needed
    from scipy.optimize import brentq

    shape = scenario.vehicle
    params = MotionParameters(
        wheelbase=shape.wheelbase,
        mass=scenario.mass,
        longitudinal=scenario.parameters.longitudinal,
    )
    x0, y0 = shape.start

    def stopped(t: float, state: FloatArray, *_: object) -> float:
        return float(state[4] - stop * (1 - 1e-12))

    stopped.terminal = True  # type: ignore[attr-defined]
    stopped.direction = 1.0  # type: ignore[attr-defined]
    v0 = float(scenario.speed)
    # DOP853 divides two error norms; when one underflows to 0 and the other
    # nearly (a step with almost no error) that is 0/0, and SciPy then
    # rejects the step and shortens it: benign, so not a warning here.
    with np.errstate(invalid="ignore", divide="ignore"):
        solution = solve_ivp(
            vehicle_rhs,
            (0.0, 10.0 * v0 / scenario.parameters.longitudinal.max_deceleration + 10.0),
            np.array([x0, y0, 0.0, v0, 0.0]),
            method="DOP853",
            args=((gamma, 0.0), params),
            events=[stopped],
            dense_output=True,
            rtol=1e-10,
            atol=1e-12,
            max_step=0.01,
        )
    end = float(solution.t[-1])
    times = np.linspace(0.0, end, max(int(end / 1e-3) + 2, 3))
    states = solution.sol(times)
    corners = vehicle_corners(states[0], states[1], states[2], shape)  # (T, 4, 2)
    gaps = separation(corners[:, None], boxes[None, :])  # (T, O)
    touching = gaps <= 0.0
    if not touching.any():
        return -1, np.inf, (np.nan, np.nan)
    first = int(touching.any(axis=1).argmax())
    if first == 0:
        return int(np.argmax(touching[0])), 0.0, (float(x0 + shape.front), float(y0))
    best_k, best_t = -1, np.inf
    for obstacle in np.flatnonzero(touching[first]):

        def gap(t: float, k: int = int(obstacle)) -> float:
            state = solution.sol(t)
            return float(
                separation(vehicle_corners(state[0], state[1], state[2], shape), boxes[k])
            )

        t_k = brentq(gap, times[first - 1], times[first], xtol=1e-13, rtol=1e-15)
        if t_k < best_t:
            best_k, best_t = int(obstacle), float(t_k)
    state = solution.sol(best_t)
    corners_at = vehicle_corners(state[0], state[1], state[2], shape)
    centre = corners_at.mean(axis=0)
    return best_k, float(state[4]), (float(centre[0]), float(centre[1]))


def plan_reference(scenario: PlanScenario) -> Plan:
    """Plan with an integrator: the reference for :func:`plan`.

    Each candidate's motion (Eqs. 1-4 with the braking controller) is
    integrated with :func:`scipy.integrate.solve_ivp`; contact is the first
    zero of the separating-axis gap between the vehicle and each obstacle,
    located as an integrator event.

    Parameters
    ----------
    scenario : PlanScenario
        The scenario.

    Returns
    -------
    Plan
        Candidates and decision (``method == "reference"``).

    Raises
    ------
    TypeError
        If ``scenario`` is not a :class:`PlanScenario`.
    """
    if not isinstance(scenario, PlanScenario):
        raise InputError(f"Invalid scenario {shown(scenario)}: must be a PlanScenario instance.")
    if not all(o.aligned for o in scenario.bodies):
        raise InputError(
            "Invalid scenario for plan_reference: it integrates standing obstacles aligned "
            "with the road only; moving or rotated ones are checked by brute force in the tests."
        )
    stop = _stop_length(scenario)
    boxes = scenario.boxes()
    obstacle, length, point = [], [], []
    for gamma in scenario.steering_angles:
        k, s, where = _reference_contact(scenario, gamma, boxes, stop)
        obstacle.append(k)
        length.append(s)
        point.append(where)
    contacts = _no_contacts(len(obstacle), stop)._replace(
        obstacle=np.asarray(obstacle, dtype=np.int64),
        path_length=np.asarray(length, dtype=np.float64),
        point=np.asarray(point, dtype=np.float64),
    )
    _box_details(scenario, contacts, contacts.obstacle)  # every body is a box: its row
    return _assemble(scenario, contacts, "reference")
