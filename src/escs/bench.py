"""``escs bench``: speed goals measured in one run, and verdicts.

Batch evaluation is compared with the rate at which NumPy merely copies the
same input and output bytes (issue 5: at least 20 %); the planner with its
integrator-based reference (issue 4: at most 2 ms and at least 50 times
faster).  Ratios are what matter: both sides are measured in the same run on
the same machine, each measured once untimed first (compilation, page
faults, thread start-up), then in alternating pairs so that a busy moment
slows both sides alike; the ratio quoted is the median of the pairs.
Nothing here asserts a timing; :attr:`BenchResult.met` says whether every
goal was met, and ``escs bench --check`` turns that into the exit status.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from escs._validation import MAX_BENCH_SCENARIOS, check_limit
from escs.batch import evaluate
from escs.planner import figure_1_scenario, plan, plan_reference

__all__ = ["MAX_REPEATS", "BenchResult", "Goal", "run_bench"]

MAX_REPEATS = 1000
"""Most repeats of one measurement."""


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
        ``"%"``, ``"ms"`` or ``"x"``.
    at_least : bool
        Whether ``measured`` must be >= ``target`` (else <=).
    """

    name: str
    measured: float
    target: float
    unit: str
    at_least: bool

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
        Median scenarios per second through :func:`escs.batch.evaluate`.
    copy_rate : float
        Median scenarios per second at which NumPy copies the same bytes.
    evaluate_ratio : float
        Median over alternating pairs of the batch rate over the copy rate
        (goal >= 0.2).
    plan_time, reference_time : float
        Median time to plan Figure 1 with 41 candidates, fast and reference
        (NaN when the reference was not timed) [s].
    """

    scenarios: int
    evaluate_rate: float
    copy_rate: float
    evaluate_ratio: float
    plan_time: float
    reference_time: float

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
                target=20.0,
                unit="%",
                at_least=True,
            ),
            Goal(
                name="plan_41",
                measured=1e3 * self.plan_time,
                target=2.0,
                unit="ms",
                at_least=False,
            ),
        ]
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
    scenarios: int = 1 << 22, *, repeats: int = 5, reference: bool = True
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

    def batch() -> None:
        evaluate(speed, occupants, pedestrians, distance)

    copy()  # untimed: touches every output page once
    batch()
    copy_times, batch_times = [], []
    for _ in range(repeats):  # alternate, so that noise slows both sides alike
        copy_times.append(_seconds(copy))
        batch_times.append(_seconds(batch))
    ratio = statistics.median(c / b for c, b in zip(copy_times, batch_times, strict=True))
    scenario = figure_1_scenario()
    plan(scenario)
    plans = [_seconds(lambda: plan(scenario)) for _ in range(max(repeats * 40, 50))]
    reference_time = float("nan")
    if reference:  # seconds a run: no untimed run first
        reference_time = statistics.median(
            _seconds(lambda: plan_reference(scenario)) for _ in range(min(repeats, 3))
        )
    return BenchResult(
        scenarios=scenarios,
        evaluate_rate=scenarios / statistics.median(batch_times),
        copy_rate=scenarios / statistics.median(copy_times),
        evaluate_ratio=ratio,
        plan_time=statistics.median(plans),
        reference_time=reference_time,
    )
