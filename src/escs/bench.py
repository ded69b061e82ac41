"""``escs bench``: speed goals measured in one run (outer layer).

Batch evaluation is compared with the rate at which NumPy merely copies the
same input and output bytes (issue 5: at least 20 %); the planner with its
integrator-based reference (issue 4: at most 2 ms and at least 50 times
faster).  Ratios are what matter: both sides are measured in the same run on
the same machine.  Nothing here asserts a timing.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from escs.batch import evaluate
from escs.planner import figure_1_scenario, plan, plan_reference

__all__ = ["BenchResult", "run_bench"]


@dataclass(frozen=True, slots=True, kw_only=True)
class BenchResult:
    """Measured rates and times.

    Attributes
    ----------
    scenarios : int
        Scenarios per batch run.
    evaluate_rate : float
        Scenarios per second through :func:`escs.batch.evaluate`.
    copy_rate : float
        Scenarios per second at which NumPy copies the same bytes.
    plan_time, reference_time : float
        Median time to plan Figure 1 with 41 candidates, fast and reference [s].
    """

    scenarios: int
    evaluate_rate: float
    copy_rate: float
    plan_time: float
    reference_time: float

    @property
    def evaluate_ratio(self) -> float:
        """Batch rate as a fraction of the copy rate (goal >= 0.2)."""
        return self.evaluate_rate / self.copy_rate

    @property
    def plan_ratio(self) -> float:
        """Planner speed-up over its reference (goal >= 50)."""
        return self.reference_time / self.plan_time


def _best(call: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def run_bench(
    scenarios: int = 1 << 22, *, repeats: int = 5, reference: bool = True
) -> BenchResult:
    """Measure batch throughput against a plain copy, and the planner.

    Parameters
    ----------
    scenarios : int, optional
        Scenarios per batch run, >= 1000.
    repeats : int, optional
        Runs per measurement (the best batch run and the median plan count).
    reference : bool, optional
        Also time the integrator-based planner (a few seconds).

    Returns
    -------
    BenchResult
        The measurements.

    Raises
    ------
    ValueError
        If ``scenarios`` or ``repeats`` is out of range.
    """
    if isinstance(scenarios, bool) or not isinstance(scenarios, int) or scenarios < 1000:
        raise ValueError(f"Invalid scenarios {scenarios!r}: must be a whole number >= 1000.")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"Invalid repeats {repeats!r}: must be a whole number >= 1.")
    rng = np.random.default_rng(2026)
    speed = rng.uniform(1.0, 40.0, scenarios)
    occupants = rng.integers(0, 6, scenarios)
    pedestrians = rng.integers(0, 10, scenarios)
    distance = rng.uniform(1.0, 60.0, scenarios)
    inputs: list[Any] = [speed, occupants, pedestrians, distance]
    evaluate(speed[:10], occupants[:10], pedestrians[:10], distance[:10])  # compile
    outputs = evaluate(speed, occupants, pedestrians, distance)
    sources: list[Any] = [outputs.cost_barrier, outputs.cost_pedestrians, outputs.decision]
    pairs: list[tuple[Any, Any]] = [(a, np.empty_like(a)) for a in [*inputs, *sources]]

    def copy() -> None:  # read every input byte, write every output byte
        for source, target in pairs:
            np.copyto(target, source)

    copy_time = _best(copy, repeats)
    evaluate_time = _best(lambda: evaluate(speed, occupants, pedestrians, distance), repeats)
    scenario = figure_1_scenario()
    plan(scenario)
    plans = []
    for _ in range(max(repeats * 40, 50)):
        start = time.perf_counter()
        plan(scenario)
        plans.append(time.perf_counter() - start)
    reference_time = _best(lambda: plan_reference(scenario), 1) if reference else float("nan")
    return BenchResult(
        scenarios=scenarios,
        evaluate_rate=scenarios / evaluate_time,
        copy_rate=scenarios / copy_time,
        plan_time=statistics.median(plans),
        reference_time=reference_time,
    )
