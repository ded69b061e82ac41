"""Benchmark: closed-form decision against the integrator, and batch evaluation.

Reports ratios measured in one run; never asserts a timing.

    python benchmarks/bench_decide.py
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from escs import Scenario, decide, evaluate_options


def median_seconds(call: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    scenario = Scenario(speed=20.0, occupants=2, pedestrians=2)
    closed = median_seconds(lambda: decide(scenario), 200)
    simulated = median_seconds(lambda: decide(scenario, method="simulation"), 20)
    print(f"decide, closed form      : {closed * 1e3:8.3f} ms")
    print(f"decide, simulation       : {simulated * 1e3:8.3f} ms")
    print(f"ratio simulation / closed: {simulated / closed:8.1f} x")

    rng = np.random.default_rng(1)
    n = 1_000_000
    speed = rng.uniform(1.0, 40.0, n)
    occupants = rng.integers(0, 6, n)
    pedestrians = rng.integers(0, 10, n)
    batch = median_seconds(lambda: evaluate_options(speed, occupants, pedestrians), 3)
    print(f"evaluate_options, {n:,} scenarios: {batch:.3f} s ({n / batch:,.0f} per second)")
    print(f"ratio one decide / one batch element: {closed / (batch / n):,.0f} x")


if __name__ == "__main__":
    main()
