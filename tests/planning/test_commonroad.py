"""CommonRoad scenarios: reading, planning, the peer's collision checker, solutions, the CLI."""

import io
import json
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "commonroad_dc", reason="install the 'commonroad' extra: pip install -e '.[test]'"
)

from escs import InputError, plan
from escs.cli import main
from escs.planning.commonroad import (
    checker_first_steps,
    load_commonroad,
    synthetic_scenario,
    trajectories,
    write_solution,
)

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "examples" / "commonroad").glob("*.xml"))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return synthetic_scenario(tmp_path_factory.mktemp("cr") / "synthetic.xml", moving=20, seed=3)


def _without_boundary(road):
    scenario = road.scenario
    kept = tuple(o for o in scenario.obstacles if o.kind != "road_boundary")
    return replace(road, scenario=replace(scenario, obstacles=kept))


def _agree(road):
    road = _without_boundary(road)
    result = plan(road.scenario)
    checker = checker_first_steps(road, result)
    same = 0
    for candidate, step in zip(result.candidates, checker, strict=True):
        ours = -1
        if candidate.outcome == "contact":
            ours = road.start_step + math.ceil(candidate.time / road.dt - 1e-9)
        if step >= 0:  # the checker found a collision: escs must have found it, no later
            assert ours >= 0, (candidate.name, step)
            assert ours <= step, (candidate.name, ours, step)
        same += ours == step
    return same, len(checker)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_contacts_agree_with_the_drivability_checker_on_real_scenarios(path):
    same, total = _agree(load_commonroad(path))
    assert same >= 0.9 * total  # escs may also find grazes between the checker's samples


def test_contacts_agree_with_the_drivability_checker_in_dense_traffic(synthetic):
    road = load_commonroad(synthetic)
    result = plan(_without_boundary(road).scenario)
    assert sum(c.outcome == "contact" for c in result.candidates) > 10
    same, total = _agree(road)
    assert same >= 0.9 * total


def test_a_recorded_vehicle_drives_the_escs():
    path = next(p for p in SCENARIOS if "Lanker" in p.name)
    road = load_commonroad(path, ego=1239, at=5)
    assert road.ego == 1239
    assert road.start_step == 5
    assert all(o.label != 1239 for o in road.scenario.obstacles)
    same, total = _agree(road)
    assert same >= 0.9 * total


def test_uncertain_positions_are_enclosed():
    path = next(p for p in SCENARIOS if p.stem.endswith("_S-1"))
    road = load_commonroad(path)
    moving = [o for o in road.scenario.obstacles if o.trajectory is not None]
    assert moving  # set-based predictions become moving boxes
    same, total = _agree(road)
    assert same >= 0.9 * total


def test_json_trajectories_and_solution(synthetic, tmp_path):
    out = io.StringIO()
    solution = tmp_path / "solution.xml"
    status = main(
        ["plan", str(synthetic), "--json", "--write-solution", str(solution)], stdout=out
    )
    assert status == 0
    data = json.loads(out.getvalue())
    assert set(data["vehicle"]) == {"length", "width"}
    assert data["scenario"]["dt"] == pytest.approx(0.1)
    for row in data["candidates"]:
        path = row["trajectory"]
        assert set(path) == {"time", "x", "y", "orientation", "velocity"}
        assert path["time"][0] == 0.0
        # Every time step, then the state at rest where it falls between two.
        assert np.allclose(np.diff(path["time"])[:-1], 0.1)
        assert 0.0 < np.diff(path["time"])[-1] <= 0.1 + 1e-9
        assert {"friction_demand", "feasible"} <= set(row)
        contact = row["contact"]
        if contact is not None and contact["kind"] not in ("road_boundary",):
            assert isinstance(contact["obstacle"], int)
            if contact["kind"] in ("car", "truck"):
                assert set(contact["deformation"]) == {"ego", "other"}
                assert set(contact["delta_v"]) == {"ego", "other"}
        if contact is not None and contact["kind"] == "road_boundary":
            assert contact["obstacle"] is None
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from commonroad.common.solution import CommonRoadSolutionReader

    back = CommonRoadSolutionReader.open(str(solution))
    states = back.planning_problem_solutions[0].trajectory.state_list
    chosen = data["decision"]["trajectory"]
    # One state per time step: the JSON may add the state at rest between two of them.
    steps = [t for t in chosen["time"] if abs(t / road_dt(data) - round(t / road_dt(data))) < 1e-6]
    assert len(states) == len(steps)
    assert states[3].position[0] == pytest.approx(chosen["x"][3], abs=1e-3)


def road_dt(data):
    return data["scenario"]["dt"]


def test_plot_and_config(synthetic, tmp_path):
    config = tmp_path / "options.toml"
    config.write_text(
        'policy = "deontological"\nseverity = "harm"\n[vehicle]\noccupants = 2\n'
        "[planner]\nfriction = 0.8\nsteering_min_deg = -5.0\nsteering_max_deg = 5.0\n"
        "steering_step_deg = 1.0\n",
        encoding="utf-8",
    )
    out = io.StringIO()
    picture = tmp_path / "plan.png"
    status = main(
        ["plan", str(synthetic), "--config", str(config), "--json", "--plot", str(picture),
         "--friction", "unlimited"],
        stdout=out,
    )  # fmt: skip
    assert status == 0
    data = json.loads(out.getvalue())
    assert data["policy"] == "deontological"
    assert data["severity"] == "harm"
    assert data["occupants"] == 2
    assert data["friction"] == "unlimited"  # the flag wins over the file
    assert len(data["candidates"]) == 11
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--planning-problem", "9999"], r"Invalid planning problem 9999 in synthetic\.xml"),
        (["--ego", "123456"], r"Invalid ego 123456 in synthetic\.xml: no dynamic obstacle"),
        (["--ego", "{ego}", "--at", "999"], r"Invalid at 999 in synthetic\.xml: obstacle \d+ is"),
        (["--friction", "wet"], r"Invalid friction 'wet'"),
    ],
)
def test_bad_commonroad_requests_exit_2(synthetic, arguments, message, capsys):
    road = load_commonroad(synthetic)
    ego = next(o for o in road.commonroad.dynamic_obstacles).obstacle_id
    arguments = [a.format(ego=ego) for a in arguments]
    out = io.StringIO()
    assert main(["plan", str(synthetic), *arguments], stdout=out) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert re.search(message, err), err


def test_files_that_are_not_commonroad(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text("<html><body>not a scenario</body></html>", encoding="utf-8")
    assert main(["plan", str(bad)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err.strip()
    assert "Invalid scenario bad.xml: not a CommonRoad scenario" in err
    with pytest.raises(InputError, match="no such file"):
        load_commonroad(tmp_path / "missing.xml")
    toml = tmp_path / "s.toml"
    toml.write_text("[vehicle]\nspeed = 10.0\noccupants = 1\n", encoding="utf-8")
    assert main(["plan", str(toml), "--ego", "3"], stdout=io.StringIO()) == 2
    assert "goes with a CommonRoad scenario" in capsys.readouterr().err


def test_a_scenario_without_planning_problem_needs_an_ego(tmp_path, synthetic):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from commonroad.common.file_reader import CommonRoadFileReader
        from commonroad.common.file_writer import CommonRoadFileWriter, OverwriteExistingFile
        from commonroad.planning.planning_problem import PlanningProblemSet
        from commonroad.scenario.scenario import Location

    scenario, _ = CommonRoadFileReader(str(synthetic)).open()
    lonely = tmp_path / "lonely.xml"
    CommonRoadFileWriter(
        scenario, PlanningProblemSet([]), author="t", affiliation="t", source="t", tags=set(),
        location=Location(),
    ).write_to_file(str(lonely), OverwriteExistingFile.ALWAYS)  # fmt: skip
    with pytest.raises(InputError, match=r"lonely\.xml: it has no planning problem"):
        load_commonroad(lonely)
    ego = scenario.dynamic_obstacles[0].obstacle_id
    road = load_commonroad(lonely, ego=ego)
    assert road.planning_problem is None
    with pytest.raises(InputError, match="no planning problem to solve"):
        write_solution(road, plan(road.scenario), tmp_path / "s.xml")


def test_standing_obstacles_stay_when_the_start_is_later(synthetic):
    road = load_commonroad(synthetic)
    parked = [o.obstacle_id for o in road.commonroad.static_obstacles]
    for recorded in road.commonroad.dynamic_obstacles:  # one clear of the others at step 10
        try:
            later = load_commonroad(synthetic, ego=recorded.obstacle_id, at=10)
        except InputError:
            continue
        break
    assert set(parked) <= {o.label for o in later.scenario.obstacles}
    same, total = _agree(later)
    assert same >= 0.9 * total


def test_with_nothing_moving_the_trajectory_runs_until_the_vehicle_stops(tmp_path, synthetic):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from commonroad.common.file_reader import CommonRoadFileReader
        from commonroad.common.file_writer import CommonRoadFileWriter, OverwriteExistingFile
        from commonroad.scenario.scenario import Location

    scenario, problems = CommonRoadFileReader(str(synthetic)).open()
    for obstacle in list(scenario.dynamic_obstacles):
        scenario.remove_obstacle(obstacle)
    still = tmp_path / "still.xml"
    CommonRoadFileWriter(
        scenario, problems, author="t", affiliation="t", source="t", tags=set(),
        location=Location(),
    ).write_to_file(str(still), OverwriteExistingFile.ALWAYS)  # fmt: skip
    road = load_commonroad(still)
    assert road.end_time == math.inf
    result = plan(road.scenario)
    (first, *_) = trajectories(road, result)
    assert first["time"][-1] == pytest.approx(result.scenario.stop_time, abs=0.1)
