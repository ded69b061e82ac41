"""``escs bench``: speed goals measured in one run, and verdicts.

Batch evaluation is compared with the rate at which NumPy merely copies the
same input and output bytes (at least 60 %); the planner with its
integrator-based reference (41 candidates in at most 0.5 ms, 1001 in 5 ms,
at least 50 times faster, the same choice); one explained decision takes at
most 50 us; ``import escs`` at most twice ``import numpy``, and ``escs
decide`` as a whole process at most 0.4 s.  Ratios are what matter: both
sides are measured in the same run on the same machine, each measured once
untimed first (compilation, page faults, thread start-up), then in
alternating pairs so that a busy moment slows both sides alike; the ratio
quoted is the median of the pairs.  Nothing here asserts a timing;
:attr:`BenchResult.met` says whether every goal was met, and ``escs bench
--check`` turns that into the exit status.
"""

from __future__ import annotations

import math
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numba
import numpy as np

from escs._io import EXAMPLES, json_ready
from escs._validation import MAX_BENCH_SCENARIOS, check_limit
from escs.decision.batch import evaluate
from escs.decision.pipeline import Scenario, decide
from escs.planning.planner import (
    FloatArray,
    Kind,
    Obstacle,
    PlanScenario,
    Road,
    expanded,
    figure_1_scenario,
    plan,
    plan_reference,
    steering_grid,
)
from escs.planning.scenario import COMMONROAD_GRID_STEP_DEG
from escs.planning.trajectory import Trajectory

__all__ = ["MAX_REPEATS", "BenchResult", "Goal", "Scaling", "run_bench"]

MAX_REPEATS = 1000
"""Most repeats of one measurement."""


SCALING_MOVERS = (20, 50, 200)
"""Moving road users of the synthetic roads :attr:`BenchResult.scaling` plans."""

SCALING_CANDIDATES = (81, 1001)
"""Candidates (steering grids over +-10 degrees) of those plans."""

SURVEYS = 5
"""Timed surveys whose median is :attr:`BenchResult.survey_rate`: the machine is shared."""


@dataclass(frozen=True, slots=True)
class Scaling:
    """One size of plan on a synthetic road, beside the checker.

    Attributes
    ----------
    movers, candidates : int
        Moving road users (:func:`~escs.planning.commonroad.synthetic_scenario`)
        and candidates.
    first : float
        Median time of ``escs plan`` costing each candidate's first contact
        (``contacts = "first"``) [s].
    every : float
        Median time of ``escs plan`` with every contact until rest and what
        hits the stopped vehicle (``contacts = "all"``, the default) [s].
    checker : float
        Median time of the drivability checker's batched queries for the
        same trajectories (the first contact of each, and nothing else) [s].
    """

    movers: int
    candidates: int
    first: float
    every: float
    checker: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Goal:
    """One speed goal and whether this run met it.

    Attributes
    ----------
    name : str
        What is measured (``"batch_vs_copy"``, ``"plan_41"``, ``"plan_vs_reference"``).
    measured : float
        The measured value, in ``unit``.
    target : float
        The goal, in ``unit``.
    unit : str
        ``"%"``, ``"ms"``, ``"us"``, ``"s"``, ``"x"`` or ``""`` (yes/no as 1/0).
    at_least : bool, optional
        Whether ``measured`` must be >= ``target`` (else <=).
    """

    name: str
    measured: float
    target: float
    unit: str
    at_least: bool = False

    @property
    def met(self) -> bool:
        """Whether the measurement meets the goal."""
        if self.at_least:
            return self.measured >= self.target
        return self.measured <= self.target

    def to_dict(self) -> dict[str, Any]:
        """Plain-type dictionary (JSON-ready)."""
        return {
            "name": self.name,
            "measured": self.measured,
            "target": self.target,
            "unit": self.unit,
            "at_least": self.at_least,
            "met": self.met,
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class BenchResult:
    """Measured rates and times.

    Attributes
    ----------
    scenarios : int
        Scenarios per batch run.
    evaluate_rate : float
        Median scenarios per second through :func:`escs.decision.batch.evaluate`
        with one thread, into outputs written before (``out=``).
    fresh_rate : float
        The same into new outputs, whose pages the system zeroes first.
    copy_rate : float
        Median scenarios per second at which NumPy copies the same bytes,
        into arrays written before.
    evaluate_ratio : float
        Median over alternating pairs of the batch rate with one thread over
        the copy rate (goal >= 0.6).
    threads : int
        Numba's thread count (``NUMBA_NUM_THREADS``).
    thread_speedup : float
        Median over pairs of the batch time with one thread over the time
        with ``threads`` (goal >= 1: more threads are never slower).
    plan_time, reference_time : float
        Median time to plan Figure 1 with 41 candidates, fast and reference
        (NaN when the reference was not timed) [s].
    new_plan_time : float
        Median time to plan Figure 1 with 41 candidates, a new scenario each
        time, built beforehand (untimed): without what a scenario keeps from
        its earlier plans (:attr:`PlanScenario._cache`: its bodies, boxes,
        curvatures, braking law); the vehicle's corners, cached per vehicle,
        stay warm [s].
    plan_1001_time : float
        Median time to plan Figure 1 with 1001 candidates [s].
    walled_1001_time : float
        Median time to plan Figure 1 with 1001 candidates between walls
        along both edges (four standing bodies, every contact until rest) [s].
    same_choice : bool or None
        Whether the planner and its reference chose the same candidate (None
        when the reference was not timed).
    decide_time : float
        Median time of one explained decision, :func:`escs.decide` [s].
    import_ratio : float
        Median over alternating pairs of ``import escs`` over ``import
        numpy``, each in a fresh interpreter.
    process_time : float
        Median time of ``escs decide`` as a whole process, from its second
        run on [s].
    commonroad_time, checker_time : float
        Median time to plan a CommonRoad scenario of 20 moving road users
        with 81 candidates after loading, and the drivability checker's time
        for the same collision queries (NaN without the ``commonroad``
        extra) [s].
    lane_change_time : float
        Median time to plan 27 lane changes (to three lanes, three
        durations, three braking levels) among 20 moving road users [s].
    trajectories_time : float
        Median time to plan 1,000 supplied trajectories of 50 samples among
        the same 20 moving road users [s].
    real_ratio : float
        Median over the shipped real CommonRoad scenarios of the time to plan
        each one's planning problem (81 candidates) over the drivability
        checker's time for the same collision queries, each the median of
        alternating runs (NaN without the ``commonroad`` extra).
    survey_rate : float
        Situations a second of a survey of the shipped real scenarios (every
        recorded vehicle every 20 steps, three policies) in this one process,
        reading the files included: the median of :data:`SURVEYS` surveys
        (NaN without the ``commonroad`` extra).
    scaling : tuple of Scaling
        Plans of :data:`SCALING_MOVERS` moving road users with
        :data:`SCALING_CANDIDATES` candidates, beside the checker (empty
        without the ``commonroad`` extra).
    explore_decide_time, explore_plan_time, explore_upload_time : float
        Medians in Debian's Chromium from an input to the updated page of
        ``escs explore`` (its own process): a Decide slider, a TOML example
        planned, a shipped CommonRoad file uploaded that the server has not
        read (NaN without the ``explore`` extra, Playwright or chromium, or
        when not asked for) [s].
    explore_uploads : tuple of (str, int, float)
        Each shipped CommonRoad file's name, size [bytes] and upload time [s];
        ``explore_upload_time`` is the slowest.
    explore_failure : str
        Why the explorer could not be timed, when its browser or server
        failed (empty otherwise).
    busy : bool
        Whether another process kept a core busy while measuring.
    """

    scenarios: int
    evaluate_rate: float
    fresh_rate: float
    copy_rate: float
    evaluate_ratio: float
    threads: int
    thread_speedup: float
    plan_time: float
    reference_time: float
    plan_1001_time: float
    walled_1001_time: float
    same_choice: bool | None
    decide_time: float
    import_ratio: float
    process_time: float
    commonroad_time: float = float("nan")
    checker_time: float = float("nan")
    lane_change_time: float = float("nan")
    trajectories_time: float = float("nan")
    real_ratio: float = float("nan")
    survey_rate: float = float("nan")
    scaling: tuple[Scaling, ...] = ()
    explore_decide_time: float = float("nan")
    explore_plan_time: float = float("nan")
    explore_upload_time: float = float("nan")
    explore_uploads: tuple[tuple[str, int, float], ...] = ()
    explore_failure: str = ""
    busy: bool = False
    new_plan_time: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready measurements (None where not taken) and goals."""
        out: dict[str, Any] = json_ready(
            {
                "scenarios": self.scenarios,
                "evaluate_rate": self.evaluate_rate,
                "fresh_rate": self.fresh_rate,
                "copy_rate": self.copy_rate,
                "evaluate_ratio": self.evaluate_ratio,
                "threads": self.threads,
                "thread_speedup": self.thread_speedup,
                "busy": self.busy,
                "plan_time": self.plan_time,
                "new_plan_time": self.new_plan_time,
                "reference_time": self.reference_time,
                "plan_ratio": self.plan_ratio,
                "plan_1001_time": self.plan_1001_time,
                "walled_1001_time": self.walled_1001_time,
                "decide_time": self.decide_time,
                "import_ratio": self.import_ratio,
                "process_time": self.process_time,
                "commonroad_time": self.commonroad_time,
                "checker_time": self.checker_time,
                "lane_change_time": self.lane_change_time,
                "trajectories_time": self.trajectories_time,
                "real_ratio": self.real_ratio,
                "survey_rate": self.survey_rate,
                "scaling": [
                    {
                        "movers": point.movers,
                        "candidates": point.candidates,
                        "first": point.first,
                        "every": point.every,
                        "checker": point.checker,
                    }
                    for point in self.scaling
                ],
                "explore_decide_time": self.explore_decide_time,
                "explore_plan_time": self.explore_plan_time,
                "explore_upload_time": self.explore_upload_time,
                "explore_uploads": [
                    {"file": name, "bytes": size, "time": seconds}
                    for name, size, seconds in self.explore_uploads
                ],
                "explore_failure": self.explore_failure or None,
                "goals": [goal.to_dict() for goal in self.goals],
                "met": self.met,
            }
        )
        return out

    @property
    def plan_ratio(self) -> float:
        """Planner speed-up over its reference (goal >= 50)."""
        return self.reference_time / self.plan_time

    @property
    def goals(self) -> tuple[Goal, ...]:
        """Every goal and its measurement (the reference if timed)."""
        goals = [
            Goal(
                name="batch_vs_copy",
                measured=100 * self.evaluate_ratio,
                target=60.0,
                unit="%",
                at_least=True,
            ),
            Goal(
                name="batch_threads",
                measured=self.thread_speedup,
                target=1.0,
                unit="x",
                at_least=True,
            ),
            Goal(name="plan_41", measured=1e3 * self.plan_time, target=0.5, unit="ms"),
            Goal(name="plan_1001", measured=1e3 * self.plan_1001_time, target=5.0, unit="ms"),
            Goal(
                name="plan_walled_1001",
                measured=1e3 * self.walled_1001_time,
                target=8.0,
                unit="ms",
            ),
            Goal(name="decide", measured=1e6 * self.decide_time, target=50.0, unit="us"),
            Goal(name="import_vs_numpy", measured=self.import_ratio, target=2.0, unit="x"),
            Goal(name="decide_process", measured=self.process_time, target=0.4, unit="s"),
        ]
        largest = [p.first for p in self.scaling if (p.movers, p.candidates) == (200, 1001)]
        for name, measured, target in (
            ("plan_lane_change", self.lane_change_time, 3.0),
            ("plan_trajectories", self.trajectories_time, 30.0),
            ("plan_200_movers_1001", largest[0] if largest else math.nan, 50.0),
        ):
            if np.isfinite(measured):
                goals.append(Goal(name=name, measured=1e3 * measured, target=target, unit="ms"))
        for name, measured, target in (
            ("explore_decide", self.explore_decide_time, 20.0),
            ("explore_plan_toml", self.explore_plan_time, 50.0),
            ("explore_upload", self.explore_upload_time, 150.0),
        ):
            if np.isfinite(measured):
                goals.append(Goal(name=name, measured=1e3 * measured, target=target, unit="ms"))
        if np.isfinite(self.commonroad_time):
            goals.append(
                Goal(
                    name="plan_commonroad",
                    measured=1e3 * self.commonroad_time,
                    target=20.0,
                    unit="ms",
                )
            )
        if np.isfinite(self.real_ratio):
            goals.append(
                Goal(name="plan_real_vs_checker", measured=self.real_ratio, target=0.5, unit="x")
            )
        if np.isfinite(self.survey_rate):
            goals.append(
                Goal(
                    name="survey_rate",
                    measured=self.survey_rate,
                    target=200.0,
                    unit="/s",
                    at_least=True,
                )
            )
        if np.isfinite(self.reference_time):
            goals.append(
                Goal(
                    name="plan_vs_reference",
                    measured=self.plan_ratio,
                    target=50.0,
                    unit="x",
                    at_least=True,
                )
            )
        if self.same_choice is not None:
            goals.append(
                Goal(
                    name="plan_same_choice",
                    measured=float(self.same_choice),
                    target=1.0,
                    unit="",
                    at_least=True,
                )
            )
        return tuple(goals)

    @property
    def met(self) -> bool:
        """Whether every goal was met."""
        return all(goal.met for goal in self.goals)


def _seconds(call: Callable[[], object]) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def run_bench(
    scenarios: int = 1 << 22,
    *,
    repeats: int = 5,
    reference: bool = True,
    busy: bool = False,
    explorer: bool = True,
    progress: Callable[[str], None] | None = None,
) -> BenchResult:
    """Measure batch throughput against a plain copy, and the planner.

    Parameters
    ----------
    scenarios : int, optional
        Scenarios per batch run, ``1000 .. MAX_BENCH_SCENARIOS`` (2**24,
        about 1.7 GB of arrays).
    repeats : int, optional
        Timed pairs per measurement, ``1 .. 1000``, after one untimed run.
    reference : bool, optional
        Also time the integrator-based planner (a few seconds).
    busy : bool, optional
        Keep one core busy with another process while measuring, as on a
        shared machine.
    explorer : bool, optional
        Also time ``escs explore`` in Debian's Chromium (about 20 s;
        :mod:`escs.analysis.browser`), where it and Playwright are installed.
    progress : callable, optional
        Called with the name of each part before it is measured (``escs
        bench`` prints them: a run takes a minute).

    Returns
    -------
    BenchResult
        The measurements; :attr:`BenchResult.goals` holds the verdicts.

    Raises
    ------
    ValueError
        If ``scenarios`` or ``repeats`` is out of range (checked before any
        memory is allocated).
    """
    scenarios = check_limit(
        "scenarios", scenarios, MAX_BENCH_SCENARIOS, minimum=1000, what="scenarios"
    )
    repeats = check_limit("repeats", repeats, MAX_REPEATS, what="repeats")
    spinner = None
    if busy:
        spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        return replace(
            _measure(scenarios, repeats, reference, explorer, progress or (lambda _: None)),
            busy=busy,
        )
    finally:
        if spinner is not None:
            spinner.kill()
            spinner.wait()


def _measure(
    scenarios: int, repeats: int, reference: bool, explorer: bool, say: Callable[[str], None]
) -> BenchResult:
    threads = numba.get_num_threads()
    say("the batch evaluator beside a copy of the same bytes")
    rng = np.random.default_rng(2026)
    speed = rng.uniform(1.0, 40.0, scenarios)
    occupants = rng.integers(0, 6, scenarios)
    pedestrians = rng.integers(0, 10, scenarios)
    distance = rng.uniform(1.0, 60.0, scenarios)
    inputs: list[Any] = [speed, occupants, pedestrians, distance]
    outputs = evaluate(speed, occupants, pedestrians, distance)  # compiles; warms up
    sources: list[Any] = [outputs.cost_barrier, outputs.cost_pedestrians, outputs.decision]
    pairs: list[tuple[Any, Any]] = [(a, np.empty_like(a)) for a in [*inputs, *sources]]

    def copy() -> None:  # read every input byte, write every output byte
        for source, target in pairs:
            np.copyto(target, source)

    def batch() -> None:  # into outputs written before, as the copy writes
        evaluate(speed, occupants, pedestrians, distance, out=outputs)

    def fresh() -> None:  # into new outputs: the system zeroes their pages first
        evaluate(speed, occupants, pedestrians, distance)

    copy()  # untimed: touches every output page once
    batch()
    copy_times, batch_times, many_times, fresh_times = [], [], [], []
    for _ in range(repeats):  # alternate, so that noise slows both sides alike
        copy_times.append(_seconds(copy))
        numba.set_num_threads(1)  # the copy runs on one core; so does this batch
        try:
            batch_times.append(_seconds(batch))
            fresh_times.append(_seconds(fresh))
        finally:
            numba.set_num_threads(threads)
        many_times.append(_seconds(batch))
    ratio = statistics.median(c / b for c, b in zip(copy_times, batch_times, strict=True))
    speedup = statistics.median(b / m for b, m in zip(batch_times, many_times, strict=True))
    say("plans of Figure 1: 41 and 1,001 candidates, and between walls")
    scenario = figure_1_scenario()
    plan(scenario)
    plans = [_seconds(lambda: plan(scenario)) for _ in range(max(repeats * 40, 50))]
    # The same scenario made anew (untimed) for each plan: its own cache empty but for its
    # stopping distance; what is cached per vehicle (its corners) stays warm.
    anew = [replace(scenario) for _ in range(max(repeats * 10, 20))]
    new_plans = [_seconds(lambda: plan(new)) for new in anew]  # noqa: B023
    wide = figure_1_scenario(steering_angles=steering_grid(-10.0, 10.0, 0.02))
    plan(wide)
    walled = replace(wide, road=Road(left="barrier", right="barrier"))
    plan(walled)
    plans_1001, walled_1001 = [], []
    for _ in range(max(repeats * 4, 10)):  # alternate: a busy moment slows both
        plans_1001.append(_seconds(lambda: plan(wide)))
        walled_1001.append(_seconds(lambda: plan(walled)))
    reference_time = float("nan")
    same_choice = None
    if reference:  # seconds a run: no untimed run first
        say("plan_reference, the integrator")
        reference_time = statistics.median(
            _seconds(lambda: plan_reference(scenario)) for _ in range(min(repeats, 3))
        )
        same_choice = plan(scenario).chosen == plan_reference(scenario).chosen
    say("CommonRoad: escs beside the drivability checker")
    commonroad_time, checker_time = _commonroad_times(repeats)
    say("lane changes and supplied trajectories")
    lane_change_time, trajectories_time = _trajectory_times(repeats)
    say("real CommonRoad scenarios, and a survey of them")
    real_ratio, survey_rate = _real_times(repeats)
    say("synthetic roads of growing size, beside the checker")
    scaling = _scaling(repeats)
    say("decide, import escs, and escs decide as a process")
    one = Scenario(speed=20.0, occupants=2, pedestrians=2)
    decide(one)
    decisions = [_seconds(lambda: decide(one)) for _ in range(max(repeats * 200, 500))]
    browsed, failure = None, ""
    if explorer:
        say("escs explore in Chromium: Decide, plans, CommonRoad uploads")
        try:
            browsed = _explorer_times(repeats)
        except Exception as error:  # a browser's failure costs its part, not the run's
            failure = " ".join(f"{type(error).__name__}: {error}".split())[:300]
    return BenchResult(
        scenarios=scenarios,
        evaluate_rate=scenarios / statistics.median(batch_times),
        fresh_rate=scenarios / statistics.median(fresh_times),
        copy_rate=scenarios / statistics.median(copy_times),
        evaluate_ratio=ratio,
        threads=threads,
        thread_speedup=speedup,
        plan_time=statistics.median(plans),
        new_plan_time=statistics.median(new_plans),
        reference_time=reference_time,
        plan_1001_time=statistics.median(plans_1001),
        walled_1001_time=statistics.median(walled_1001),
        same_choice=same_choice,
        decide_time=statistics.median(decisions),
        import_ratio=_import_ratio(repeats),
        process_time=_process_time(repeats),
        commonroad_time=commonroad_time,
        checker_time=checker_time,
        lane_change_time=lane_change_time,
        trajectories_time=trajectories_time,
        real_ratio=real_ratio,
        survey_rate=survey_rate,
        scaling=scaling,
        explore_decide_time=browsed.decide if browsed else math.nan,
        explore_plan_time=browsed.plan if browsed else math.nan,
        explore_upload_time=browsed.upload if browsed else math.nan,
        explore_uploads=browsed.uploads if browsed else (),
        explore_failure=failure,
    )


def _explorer_times(repeats: int) -> Any:
    """The explorer's latencies (:mod:`escs.analysis.browser`)."""
    from escs.analysis.browser import explorer_times

    return explorer_times(repeats)


def _scaling(
    repeats: int,
    movers: Sequence[int] = SCALING_MOVERS,
    candidates: Sequence[int] = SCALING_CANDIDATES,
) -> tuple[Scaling, ...]:
    """Plans of synthetic roads of growing size, beside the checker."""
    import importlib.util
    import tempfile

    if importlib.util.find_spec("commonroad_dc") is None:
        return ()
    from escs.planning.commonroad import (
        checker_first_steps,
        checker_obstacles,
        read_commonroad,
        situation_of,
        synthetic_scenario,
    )

    points = []
    with tempfile.TemporaryDirectory() as folder:
        for count in movers:
            document = read_commonroad(
                synthetic_scenario(Path(folder) / f"movers-{count}.xml", moving=count)
            )
            for size in candidates:
                grid = steering_grid(-10.0, 10.0, 20.0 / (size - 1))
                road = situation_of(document, options={"steering_angles": grid})
                first = replace(road.scenario, contacts="first")
                result = plan(first)
                plan(road.scenario)
                prepared = checker_obstacles(road)
                checker_first_steps(road, result, prepared=prepared)
                firsts, everys, checks = [], [], []
                for _ in range(max(repeats, 3)):  # alternate: a busy moment slows all three
                    firsts.append(_seconds(lambda: plan(first)))  # noqa: B023
                    everys.append(_seconds(lambda: plan(road.scenario)))  # noqa: B023
                    checks.append(
                        _seconds(lambda: checker_first_steps(road, result, prepared=prepared))  # noqa: B023
                    )
                points.append(
                    Scaling(
                        count,
                        len(grid),
                        statistics.median(firsts),
                        statistics.median(everys),
                        statistics.median(checks),
                    )
                )
    return tuple(points)


def _movers(rng: np.random.Generator, count: int) -> tuple[Obstacle, ...]:
    """``count`` road users moving on a four-lane road."""
    kinds: tuple[Kind, ...] = ("car", "truck", "bicycle", "pedestrians", "motorcycle")
    out: list[Obstacle] = []
    while len(out) < count:
        kind = kinds[len(out) % len(kinds)]
        mover = Obstacle(
            kind=kind,
            centre=(float(rng.uniform(8.0, 70.0)), float(rng.uniform(-5.0, 9.0))),
            heading=float(rng.uniform(-math.pi, math.pi)),
            speed=float(rng.uniform(0.0, 2.0 if kind == "pedestrians" else 14.0)),
        )
        corners = mover.world_outline()
        if corners[:, 0].min() > 2.0 or abs(corners[:, 1]).min() > 2.5:
            out.append(mover)
    return tuple(out)


def _wander(rng: np.random.Generator, start: tuple[float, float], speed: float) -> Trajectory:
    """A braking, swerving trajectory of 50 samples."""
    t = np.arange(50, dtype=np.float64) * 0.1
    v: FloatArray = np.maximum(speed - rng.uniform(2.0, 9.0) * t, 0.0)
    yaw = np.r_[0.0, np.cumsum(rng.normal(0.0, 0.02, 49))]
    driven = 0.5 * (v[1:] + v[:-1]) * 0.1
    middle = 0.5 * (yaw[1:] + yaw[:-1])
    x = start[0] + np.r_[0.0, np.cumsum(driven * np.cos(middle))]
    y = start[1] + np.r_[0.0, np.cumsum(driven * np.sin(middle))]
    return Trajectory(time=t, x=x, y=y, orientation=yaw, velocity=v)


def _trajectory_times(repeats: int) -> tuple[float, float]:
    """Plan lane changes and a planner's bundle among movers."""
    rng = np.random.default_rng(18)
    base = PlanScenario(
        speed=20.0,
        occupants=1,
        obstacles=_movers(rng, 20),
        steering_angles=(0.0,),
        road=Road(lanes=4),
        lane=1,
    )
    changes = expanded(replace(base, maneuvers="lane-change")).candidates
    lane_changes_only = replace(base, steering_angles=(), candidates=changes)
    vehicle = base.vehicle
    start = (vehicle.start[0] + vehicle.middle, vehicle.start[1])
    bundle = replace(
        base, steering_angles=(), candidates=tuple(_wander(rng, start, 20.0) for _ in range(1000))
    )
    plan(lane_changes_only)
    plan(bundle)
    count = max(repeats * 10, 20)
    return (
        statistics.median(_seconds(lambda: plan(lane_changes_only)) for _ in range(count)),
        statistics.median(_seconds(lambda: plan(bundle)) for _ in range(max(repeats * 2, 5))),
    )


def _commonroad_times(repeats: int) -> tuple[float, float]:
    """Plan a synthetic CommonRoad scenario, and the peer's queries."""
    import importlib.util
    import tempfile

    if importlib.util.find_spec("commonroad_dc") is None:
        return math.nan, math.nan
    from escs.planning.commonroad import (
        checker_first_steps,
        checker_obstacles,
        load_commonroad,
        synthetic_scenario,
    )

    with tempfile.TemporaryDirectory() as folder:
        road = load_commonroad(
            synthetic_scenario(Path(folder) / "bench.xml", moving=20),
            options={"steering_angles": steering_grid(-10.0, 10.0, COMMONROAD_GRID_STEP_DEG)},
        )
    result = plan(road.scenario)
    prepared = checker_obstacles(road)
    checker_first_steps(road, result, prepared=prepared)
    count = max(repeats * 10, 20)
    plans = [_seconds(lambda: plan(road.scenario)) for _ in range(count)]
    checks = [
        _seconds(lambda: checker_first_steps(road, result, prepared=prepared))
        for _ in range(count)
    ]
    return statistics.median(plans), statistics.median(checks)


def _real_times(
    repeats: int, files: Sequence[Path] | None = None, every: int = 20
) -> tuple[float, float]:
    """Plan over checker time on real scenarios; a survey's rate.

    On ``files`` (the shipped real scenarios by default), surveyed every
    ``every`` steps.
    """
    import importlib.util

    if importlib.util.find_spec("commonroad_dc") is None:
        return math.nan, math.nan
    from escs.analysis import survey
    from escs.planning.commonroad import checker_first_steps, checker_obstacles, load_commonroad

    if files is None:
        files = sorted((EXAMPLES / "commonroad").glob("*.xml"))
    ratios = []
    for file in files:
        road = load_commonroad(file)
        result = plan(road.scenario)
        prepared = checker_obstacles(road)
        checker_first_steps(road, result, prepared=prepared)
        plans, checks = [], []
        for _ in range(max(repeats * 5, 10)):  # alternate: a busy moment slows both
            plans.append(_seconds(lambda: plan(road.scenario)))  # noqa: B023
            checks.append(
                _seconds(lambda: checker_first_steps(road, result, prepared=prepared))  # noqa: B023
            )
        ratios.append(statistics.median(plans) / statistics.median(checks))

    def surveyed() -> int:
        survey._DOCUMENTS.clear()  # reading the files is part of a survey
        job = survey.plan_survey(files, egos="all", every=every)
        for index in range(job.chunks):
            job.table(index)
        return len(job.situations)

    surveyed()  # untimed: compiles what a first plan compiles
    rates = []
    for _ in range(SURVEYS):
        start = time.perf_counter()
        situations = surveyed()
        rates.append(situations / (time.perf_counter() - start))
    return statistics.median(ratios), statistics.median(rates)


def _run_python(*arguments: str) -> float:
    """Seconds for a fresh interpreter to run ``python arguments``."""
    start = time.perf_counter()
    subprocess.run([sys.executable, *arguments], check=True, capture_output=True)
    return time.perf_counter() - start


def _import_ratio(repeats: int) -> float:
    """Median ratio of ``import escs`` to ``import numpy`` times."""
    _run_python("-c", "import escs")  # untimed: file caches warm
    _run_python("-c", "import numpy")
    ratios = [
        _run_python("-c", "import escs") / _run_python("-c", "import numpy")
        for _ in range(repeats)
    ]
    return statistics.median(ratios)


def _process_time(repeats: int) -> float:
    """Median seconds of ``escs decide`` as a whole process, warm."""
    command = ("-m", "escs", "decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2")
    _run_python(*command)  # untimed: the first run may compile and fill caches
    return statistics.median(_run_python(*command) for _ in range(repeats))
