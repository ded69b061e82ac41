"""Benchmark: planning the Figure 1 scenario with 41 candidates.

Reports the median time of the fast planner (exact, vectorised over
candidates) and of the integrator-based reference, and their ratio, in one
run. Goal (issue 4): <= 2 ms and >= 50 x faster than the reference. Never
asserts a timing.

    python benchmarks/bench_plan.py
"""

from __future__ import annotations

import statistics
import time

from escs.planning.planner import figure_1_scenario, plan, plan_reference


def main() -> None:
    scenario = figure_1_scenario()  # 41 candidates, -10 to 10 degrees by 0.5
    plan(scenario)  # warm up
    fast = []
    for _ in range(300):
        start = time.perf_counter()
        plan(scenario)
        fast.append(time.perf_counter() - start)
    reference = []
    for _ in range(3):
        start = time.perf_counter()
        plan_reference(scenario)
        reference.append(time.perf_counter() - start)
    f, r = statistics.median(fast), statistics.median(reference)
    print(f"candidates                   : {len(scenario.steering_angles)}")
    print(f"plan (exact, vectorised)     : {f * 1e3:8.3f} ms  (goal <= 2 ms)")
    print(f"plan_reference (solve_ivp)   : {r * 1e3:8.1f} ms")
    print(f"ratio reference / fast       : {r / f:8.0f} x  (goal >= 50 x)")


if __name__ == "__main__":
    main()
