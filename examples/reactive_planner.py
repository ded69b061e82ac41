"""escs chooses among CommonRoad's reactive planner's samples, even when all collide.

Run (with the extra: pip install -e ".[reactive]"):

    python examples/reactive_planner.py [SCENARIO.xml] [--block]

One planning cycle of commonroad-reactive-planner on the scenario's planning problem
(USA_Lanker-1_1_T-1 by default): every sample of its bundle, the planner's verdict on
each and its own choice; then escs costs the samples the planner's vehicle can drive and
chooses by its policy.  With --block, a 4 x 30 m block stands 12 m ahead of the vehicle:
every sample collides, the planner has nothing to drive, and escs still chooses the least
harmful.  Nothing is written but a temporary copy of the scenario for --block.
"""

from __future__ import annotations

import argparse
import gc
import tempfile
import warnings
from pathlib import Path

import numpy as np

from escs.planning.commonroad import load_commonroad
from escs.planning.reactive import plan_reactive, verdict_counts

HERE = Path(__file__).resolve().parent


def blocked(source: Path, folder: Path) -> Path:
    """A copy of ``source`` with a 4 x 30 m block 12 m ahead of the vehicle."""
    from commonroad.common.file_reader import CommonRoadFileReader
    from commonroad.common.file_writer import CommonRoadFileWriter, OverwriteExistingFile
    from commonroad.geometry.shape import Rectangle
    from commonroad.scenario.obstacle import ObstacleType, StaticObstacle
    from commonroad.scenario.state import InitialState

    scenario, problems = CommonRoadFileReader(str(source)).open()
    start = next(iter(problems.planning_problem_dict.values())).initial_state
    ahead = start.position + 12.0 * np.array(
        [np.cos(start.orientation), np.sin(start.orientation)]
    )
    scenario.add_objects(
        StaticObstacle(
            scenario.generate_object_id(),
            ObstacleType.UNKNOWN,
            Rectangle(4.0, 30.0, orientation=start.orientation),
            InitialState(time_step=0, position=ahead, orientation=0.0, velocity=0.0),
        )
    )
    target = folder / source.name
    with warnings.catch_warnings():  # the writer's notes on lanelets without a type
        warnings.simplefilter("ignore", UserWarning)
        CommonRoadFileWriter(scenario, problems).write_to_file(
            str(target), OverwriteExistingFile.ALWAYS
        )
    return target


def main(argv: list[str] | None = None) -> int:
    """Print the planner's verdicts and choice, then escs's."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "scenario", nargs="?", default=str(HERE / "commonroad" / "USA_Lanker-1_1_T-1.xml")
    )
    parser.add_argument("--block", action="store_true", help="block the road 12 m ahead")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        path = blocked(Path(args.scenario), Path(folder)) if args.block else Path(args.scenario)
        road = load_commonroad(path)
        result, bundle = plan_reactive(road)
    counts = ", ".join(f"{n} {verdict}" for verdict, n in sorted(verdict_counts(bundle).items()))
    print(f"{road.source}: the reactive planner sampled {len(bundle.trajectories)} trajectories")
    print(f"  its verdicts: {counts} ({bundle.seconds:.2f} s)")
    if bundle.optimal is None:
        print("  its choice: none (every sample it can drive collides)")
    else:
        name = bundle.trajectories[bundle.optimal].name
        mine = next(c for c in result.candidates if c.maneuver == name)
        print(f"  its choice: {name}; escs: {mine.outcome}, cost {mine.cost:.4g}")
    chosen = result.chosen_candidate
    print(
        f"escs ({result.policy}) chooses {chosen.name} among {len(result.candidates)}: "
        f"{chosen.outcome if chosen.outcome != 'contact' else chosen.contact_kind}, "
        f"cost {chosen.cost:.4g}, friction {chosen.friction_demand:.2f}"
    )
    # The planner's collision objects sit in reference cycles: collected now, not left to
    # the interpreter's exit, where commonroad-drivability-checker reports them as leaks.
    del result, bundle, road, chosen
    gc.collect()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
