"""Check a solution of `escs plan --write-solution` with CommonRoad's own checker.

Runs each check of the drivability checker's ``valid_solution`` on its own and
says why the ones an emergency manoeuvre fails, fail:

    escs plan examples/commonroad/USA_Lanker-1_1_T-1.xml --write-solution solution.xml
    python examples/check_solution.py examples/commonroad/USA_Lanker-1_1_T-1.xml solution.xml

Needs the extra ``commonroad`` (which brings the drivability checker and the
``triangle`` package its road-boundary check uses).
"""

from __future__ import annotations

import argparse
import warnings
from collections.abc import Callable
from typing import Any

CHECKS: tuple[tuple[str, str, bool, str], ...] = (
    # (the checker's function, what it asks, the answer a valid solution gives, why an
    # emergency manoeuvre may give the other)
    ("solved_all_problems", "solves every planning problem", True, ""),
    ("starts_at_correct_state", "starts at the planning problem's state", True, ""),
    (
        "goal_reached",
        "reaches the goal",
        True,
        "an emergency manoeuvre brakes to rest; it is not driving to the goal",
    ),
    (
        "obstacle_collision",
        "collides with an obstacle",
        False,
        "escs chose among candidates that all make contact: the collision is the point",
    ),
    ("boundary_collision", "leaves the road", False, "a candidate may leave the road"),
    ("ego_collision", "collides with another ego vehicle", False, ""),
)


def _answer(check: Callable[..., bool], wanted: bool, *args: Any) -> bool:
    """The check's answer; the checker raises where it is not the ``wanted`` one."""
    from commonroad_dc.feasibility.solution_checker import SolutionCheckerException

    try:
        return bool(check(*args))
    except SolutionCheckerException:  # "has not reached the goal", "there is a collision"
        return not wanted


def main(argv: list[str] | None = None) -> int:
    """Print each check's answer, and whether ``valid_solution`` accepts the file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="the CommonRoad scenario (.xml)")
    parser.add_argument("solution", help="the solution escs wrote (--write-solution)")
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import commonroad_dc.feasibility.solution_checker as checker
        from commonroad.common.file_reader import CommonRoadFileReader
        from commonroad.common.solution import CommonRoadSolutionReader

        scenario, problems = CommonRoadFileReader(args.scenario).open()
        solution = CommonRoadSolutionReader.open(args.solution)
        for answer in solution.planning_problem_solutions:
            steps = answer.trajectory.state_list
            print(
                f"planning problem {answer.planning_problem_id}: {answer.vehicle_model.name} "
                f"model, {answer.vehicle_type.name}, cost function {answer.cost_function.name}, "
                f"time steps {steps[0].time_step}-{steps[-1].time_step}"
            )
        valid = True
        for name, question, wanted, why in CHECKS:
            check = getattr(checker, name)
            arguments: tuple[Any, ...] = {
                "solved_all_problems": (problems, solution),
                "starts_at_correct_state": (solution, problems),
            }.get(name, (scenario, problems, solution))
            answer = _answer(check, wanted, *arguments)
            valid &= answer == wanted
            reason = f" ({why})" if answer != wanted and why else ""
            print(f"  {question}: {'yes' if answer else 'no'}{reason}")
        feasible = checker.solution_feasible(solution, scenario.dt, problems)
        drivable = all(result[0] for result in feasible.values())
        valid &= drivable
        print(
            f"  drivable by the vehicle model: {'yes' if drivable else 'no'}"
            + (
                ""
                if drivable
                else " (no inputs of the model drive it: through a contact the velocity "
                "changes within a step, as the impulse escs predicts changes it)"
            )
        )
    print(f"valid_solution: {'accepted' if valid else 'refused'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
