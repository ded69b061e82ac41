"""CommonRoad's reactive planner as a source of candidates.

`commonroad-reactive-planner <https://commonroad.in.tum.de/tools/reactive-planner>`_
samples a bundle of Frenet trajectories every cycle and drives the cheapest
that is kinematically feasible and collision-free; when every sample
collides, its ``_check_collisions`` returns None and the planner has nothing
to drive.  :func:`reactive_bundle` runs one cycle of it on a CommonRoad
scenario's planning problem and keeps every sample of the bundle, with the
planner's own verdict on each; :func:`plan_reactive` lets escs cost them all
and choose by its policy, whether the planner found a collision-free one or
not.

The planner states positions at the rear axle; escs's candidates are the
vehicle's centre, ``wb_rear_axle`` (the planner's ``b``) ahead along the
heading, as the planner's own collision check places its rectangle.

Examples
--------
>>> from escs.planning.commonroad import load_commonroad
>>> road = load_commonroad("examples/commonroad/USA_Lanker-1_1_T-1.xml")  # doctest: +SKIP
>>> result, bundle = plan_reactive(road)  # doctest: +SKIP
>>> bundle.optimal is None, result.chosen_candidate.name  # doctest: +SKIP
"""

from __future__ import annotations

import copy
import logging
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from escs._validation import InputError, check_count
from escs.planning.planner import plan
from escs.planning.trajectory import MAX_TRAJECTORY_SPEED, Trajectory

if TYPE_CHECKING:
    from escs.planning.commonroad import CommonRoadSituation
    from escs.planning.results import Plan

__all__ = [
    "SAMPLING_LEVELS",
    "ReactiveBundle",
    "plan_reactive",
    "reactive_bundle",
    "verdict_counts",
]

SAMPLING_LEVELS = (1, 2, 3)
"""The reactive planner's sampling levels (1: 360 samples a cycle, 3: 8,874)."""


@dataclass(frozen=True, slots=True)
class ReactiveBundle:
    """One cycle of the reactive planner: samples and verdicts.

    Attributes
    ----------
    trajectories : tuple of Trajectory
        The samples, the vehicle's centre in the scenario's frame, each named
        ``reactive k (verdict)``; cut before a state the planner could not
        map back from its curvilinear frame.
    verdicts : tuple of str
        The planner's verdict on each: ``feasible`` (kinematically feasible
        and collision-free), ``infeasible_collision`` or
        ``infeasible_kinematic``.
    optimal : int or None
        Which of them the planner drives; None when none is collision-free.
    left_out : int
        Samples escs cannot judge: fewer than two states mapped back, or a
        negative speed (the planner reverses).
    seconds : float
        How long the cycle took [s].
    """

    trajectories: tuple[Trajectory, ...]
    verdicts: tuple[str, ...]
    optimal: int | None
    left_out: int
    seconds: float


def _reactive() -> Any:
    """Import the reactive planner, or say which extra to install."""
    try:
        import commonroad_rp.reactive_planner as planner
    except ImportError:
        raise InputError(
            "Invalid request: CommonRoad's reactive planner needs the extra 'reactive' "
            '(pip install ".[reactive]" in the escs clone).'
        ) from None
    return planner


def _coordinate_system(reference: Any) -> Any:
    """The planner's curvilinear frame, answering None off its domain.

    The planner's kinematic check expects None for a point its frame cannot
    map (``convert_to_cartesian_coords``), but commonroad-clcs 2025.2 raises
    ``CurvilinearProjectionDomain*Error``; without this, one such sample
    stops the whole cycle.  The frame's settings are the planner's own
    (``create_coordinate_system``).
    """
    from commonroad_clcs.config import CLCSParams, ProcessingOption, ResamplingOption
    from commonroad_rp.utility.utils_coordinate_system import CoordinateSystem

    class Bounded(CoordinateSystem):  # type: ignore[misc]
        def convert_to_cartesian_coords(self, s: float, d: float) -> Any:
            try:
                return super().convert_to_cartesian_coords(s, d)
            except Exception:
                return None

    params = CLCSParams(processing_option=ProcessingOption.SPLINE_SMOOTHING)
    params.spline.degree_spline, params.spline.smoothing_factor = 3, 2.0
    params.resampling.option = ResamplingOption.ADAPTIVE
    params.resampling.min_step, params.resampling.max_step = 0.5, 1.0
    return Bounded(reference, preprocess_reference=True, clcs_params=params)


def reactive_bundle(
    road: CommonRoadSituation, *, sampling_level: int = 1, time_steps: int | None = None
) -> ReactiveBundle:
    """One cycle of CommonRoad's reactive planner, every sample kept.

    Parameters
    ----------
    road : CommonRoadSituation
        A CommonRoad scenario loaded with its planning problem (not a
        recorded ``--ego``), planned from its start.
    sampling_level : {1, 2, 3}, optional
        How densely the planner samples (360, 1,710 or 8,874 trajectories).
    time_steps : int, optional
        The planner's horizon in time steps of 0.1 s (its default: 60).

    Returns
    -------
    ReactiveBundle
        The samples, the planner's verdicts and its choice.

    Raises
    ------
    escs.InputError
        If the extra is missing, the scenario has no planning problem or is
        planned for a recorded vehicle, or an argument is out of range.
    """
    rp = _reactive()
    from commonroad_rp.trajectories import FeasibilityStatus
    from commonroad_rp.utility.config import ReactivePlannerConfiguration
    from commonroad_rp.utility.utils_coordinate_system import create_initial_ref_path

    if sampling_level not in SAMPLING_LEVELS:
        raise InputError(f"Invalid sampling_level {sampling_level!r}: must be 1, 2 or 3.")
    if time_steps is not None:
        check_count("time_steps", time_steps, minimum=2, maximum=600)
    if road.problems is None or road.planning_problem is None or road.ego is not None:
        raise InputError(
            f"Invalid scenario {road.source} for the reactive planner: it plans a planning "
            "problem of the file from its start, not a recorded vehicle."
        )
    logging.getLogger("RP_LOGGER").addHandler(logging.NullHandler())  # no stray stderr
    # The planner edits what it is given (the initial state loses its slip angle).
    scenario = copy.deepcopy(road.commonroad)
    problem = copy.deepcopy(road.problems.planning_problem_dict[road.planning_problem])
    config = ReactivePlannerConfiguration()  # its defaults: the BMW 320i, 0.1 s, 6 s
    config.debug.multiproc = False  # no worker processes
    config.debug.logging_level = "WARNING"
    if time_steps is not None:
        config.planning.time_steps_computation = time_steps
    config.update(scenario=scenario, planning_problem=problem)
    planner = rp.ReactivePlanner(config)
    planner._draw_traj_set = True  # keep every sample, the infeasible ones too
    reference = create_initial_ref_path(scenario.lanelet_network, problem)
    planner.set_reference_path(coordinate_system=_coordinate_system(reference))
    planner.set_desired_velocity(current_speed=planner.x_0.velocity)
    chosen: list[Any] = []
    optimal = planner._get_optimal_trajectory

    def keep(bundle: Any) -> Any:
        best = optimal(bundle)
        chosen.append(best)
        return best

    planner._get_optimal_trajectory = keep
    start = time.perf_counter()
    planner.plan(sampling_level)
    seconds = time.perf_counter() - start
    samples = list(planner.stored_trajectories)
    for sample in samples:  # the planner stops checking at the first collision-free one
        if sample.feasibility_label == FeasibilityStatus.FEASIBLE:
            planner._check_collision_traj_sample(sample)
    best = chosen[-1] if chosen else None
    ahead = float(config.vehicle.wb_rear_axle)
    heading0 = float(planner.x_0.orientation)
    system = planner.coordinate_system
    trajectories: list[Trajectory] = []
    verdicts: list[str] = []
    left_out, pick = 0, None
    for sample in samples:
        made = _centre_trajectory(sample, system, planner.dt, ahead, heading0, len(trajectories))
        if made is None:
            left_out += 1
            continue
        if sample is best:
            pick = len(trajectories)
        trajectories.append(made)
        verdicts.append(str(sample.feasibility_label.value))
    return ReactiveBundle(tuple(trajectories), tuple(verdicts), pick, left_out, seconds)


def _centre_trajectory(
    sample: Any, system: Any, dt: float, ahead: float, heading0: float, index: int
) -> Trajectory | None:
    """A sample as the vehicle's centre, up to its last mapped state."""
    path = sample.cartesian
    count = len(path.x)
    mapped = count
    for i in range(count):
        s, d = sample.curvilinear.s[i], sample.curvilinear.d[i]
        if system.convert_to_cartesian_coords(s, d) is None:
            mapped = i
            break
    speed = np.asarray(path.v[:mapped], dtype=np.float64)
    if mapped < 2 or (speed < 0).any() or (speed > MAX_TRAJECTORY_SPEED).any():
        return None
    # The planner's headings, within half a turn of the start's, as its output has them.
    heading = np.mod(np.asarray(path.theta[:mapped]) - heading0 + math.pi, math.tau)
    heading = heading + heading0 - math.pi
    x = np.asarray(path.x[:mapped]) + ahead * np.cos(heading)
    y = np.asarray(path.y[:mapped]) + ahead * np.sin(heading)
    verdict = str(sample.feasibility_label.value)
    return Trajectory(
        time=np.arange(mapped, dtype=np.float64) * dt,
        x=x,
        y=y,
        orientation=heading,
        velocity=speed,
        name=f"reactive {index} ({verdict})",
    )


def plan_reactive(
    road: CommonRoadSituation,
    *,
    sampling_level: int = 1,
    time_steps: int | None = None,
    drivable: bool = True,
) -> tuple[Plan, ReactiveBundle]:
    """Cost and choose among one cycle of the planner's samples.

    Every sample the planner's vehicle can drive (not
    ``infeasible_kinematic``; all of them if none can, or with
    ``drivable=False``) is costed -- its contacts, their severity, the
    friction it needs -- and the scenario's policy chooses among them: the
    same answer whether the planner found a collision-free sample or none.

    Returns
    -------
    tuple of Plan and ReactiveBundle
        The plan and the bundle; ``plan.candidates[i].maneuver`` names the
        bundle's sample (``reactive k (verdict)``).
    """
    bundle = reactive_bundle(road, sampling_level=sampling_level, time_steps=time_steps)
    keep = [
        t
        for t, verdict in zip(bundle.trajectories, bundle.verdicts, strict=True)
        if verdict != "infeasible_kinematic" or not drivable
    ]
    if not keep:
        keep = list(bundle.trajectories)  # nothing drivable: judge them all
    if not keep:
        raise InputError(
            f"Invalid scenario {road.source} for the reactive planner: none of its "
            f"{bundle.left_out} samples can be judged (each leaves the planner's frame at once "
            "or reverses)."
        )
    return plan(road.with_candidates(keep).scenario), bundle


def verdict_counts(bundle: ReactiveBundle) -> dict[str, int]:
    """How many samples of each verdict the planner gave."""
    counts: dict[str, int] = {}
    for verdict in bundle.verdicts:
        counts[verdict] = counts.get(verdict, 0) + 1
    return counts
