"""Scenario files (TOML): the documented keys, and every bad key named in one line."""

import io
from pathlib import Path

import pytest

from escs.cli import main
from escs.scenario_file import load_scenario, parse_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

ISSUE_EXAMPLE = """
name = "Figure 1"
convention = "corrected"
policy = "utilitarian"
[vehicle]
speed = 20.0
occupants = 2
lane = 0
[road]
lanes = 2
lane_width = 3.5
[planner]
steering_min_deg = -10.0
steering_max_deg = 10.0
steering_step_deg = 0.5
[[obstacles]]
kind = "barrier"
x = 10.0
depth = 0.5
lane = 0
[[obstacles]]
kind = "pedestrians"
count = 2
x = 10.0
lane = 1
"""


def test_the_documented_example():
    scenario = parse_scenario(ISSUE_EXAMPLE)
    assert scenario.name == "Figure 1"
    assert len(scenario.steering_angles) == 41
    barrier, walkers = scenario.obstacles
    assert (barrier.kind, barrier.y_min, barrier.y_max, barrier.depth) == (
        "barrier",
        -1.75,
        1.75,
        0.5,
    )
    assert (walkers.kind, walkers.count, walkers.y_min, walkers.y_max) == (
        "pedestrians",
        2,
        1.75,
        5.25,
    )


def test_lanes_are_numbered_from_the_right_edge():
    scenario = parse_scenario(
        ISSUE_EXAMPLE.replace("lane = 0\n[road]", "lane = 1\n[road]").replace(
            "lanes = 2", "lanes = 3"
        )
    )
    barrier, walkers = scenario.obstacles
    assert (barrier.y_min, barrier.y_max) == (-5.25, -1.75)  # lane 0 is right of lane 1
    assert (walkers.y_min, walkers.y_max) == (-1.75, 1.75)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_examples_load(path):
    scenario = load_scenario(path)
    assert scenario.obstacles


def bad(text_change):
    old, new = text_change
    assert old in ISSUE_EXAMPLE
    return ISSUE_EXAMPLE.replace(old, new, 1)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("name = ", "colour = 3\nname = "), "Invalid colour 3 in s.toml: unknown key; allowed:"),
        (
            ("speed = 20.0", "speed = 20.0\nspeeed = 1"),
            "Invalid vehicle.speeed 1 in s.toml: unknown key",
        ),
        (
            ("count = 2", "count = -2"),
            "Invalid obstacles[1].count -2 in s.toml: must be a whole number >= 0.",
        ),
        (
            ("count = 2", "count = 2.5"),
            "Invalid obstacles[1].count 2.5 in s.toml: must be a whole number.",
        ),
        (
            ("speed = 20.0", 'speed = "fast"'),
            "Invalid vehicle.speed 'fast' in s.toml: must be a number.",
        ),
        (
            ("steering_min_deg = -10.0", "steering_min_deg = -15.0"),
            "Invalid planner.steering_min_deg -15.0 in s.toml: must be within [-10, 10]",
        ),
        (
            ("steering_step_deg = 0.5", "steering_step_deg = 0.0"),
            "Invalid planner.steering_step_deg 0.0 in s.toml: must be > 0 [deg].",
        ),
        (
            ("steering_step_deg = 0.5", "steering_step_deg = -1"),
            "Invalid planner.steering_step_deg -1.0 in s.toml: must be > 0 [deg].",
        ),
        (
            ("x = 10.0\nlane = 1", "x = 10.0\nlane = 2"),
            "Invalid obstacles[1].lane 2 in s.toml: must be a lane index in 0..1.",
        ),
        (
            ("x = 10.0\nlane = 1", "x = 10.0\nlane = 1\ny_min = 0.0"),
            "Invalid obstacles[1].lane 1 in s.toml: give either lane or y_min and y_max, "
            "not both.",
        ),
        (
            ('kind = "barrier"', 'kind = "tree"'),
            "Invalid obstacles[0].kind 'tree' in s.toml: must be one of barrier, pedestrians.",
        ),
        (
            ('convention = "corrected"', 'convention = "paper"'),
            "Invalid convention 'paper' in s.toml: must be one of corrected, published.",
        ),
        (
            ('policy = "utilitarian"', 'policy = "kantian"'),
            "Invalid policy 'kantian' in s.toml: must be one of deontological, maximin, "
            "utilitarian.",
        ),
        (
            ("occupants = 2", "occupants = 7"),
            "Invalid vehicle.occupants 7 in s.toml: must be a whole number in 0..5.",
        ),
        (
            ("lanes = 2", "lanes = 0"),
            "Invalid road.lanes 0 in s.toml: must be a whole number >= 1.",
        ),
        (
            ("depth = 0.5", "depth = 0"),
            "Invalid obstacles[0].depth 0.0 in s.toml: must be > 0 [m].",
        ),
        (
            ("x = 10.0\ndepth", "x = -3.0\ndepth"),
            "Invalid obstacles[0]: it touches the vehicle at the start",
        ),
        (
            ("[vehicle]\nspeed = 20.0\noccupants = 2\nlane = 0", "vehicle = 3"),
            "Invalid vehicle 3 in s.toml: must be a table.",
        ),
        (("lane_width = 3.5", "lane_width = 3.5.1"), "Invalid TOML in s.toml:"),
        (("speed = 20.0\n", ""), "Invalid vehicle.speed None in s.toml: required, a number."),
    ],
)
def test_bad_files(tmp_path, capsys, change, message):
    path = tmp_path / "s.toml"
    path.write_text(bad(change))
    with pytest.raises(ValueError, match=r"^Invalid ") as error:
        load_scenario(path)
    assert message in str(error.value)
    status = main(["plan", str(path)], stdout=io.StringIO())
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("escs: error: Invalid ")
    assert message in err
    assert err.count("\n") == 1


def test_missing_file(tmp_path, capsys):
    assert main(["plan", str(tmp_path / "none.toml")], stdout=io.StringIO()) == 2
    assert "does not exist." in capsys.readouterr().err


def test_plan_command(tmp_path):
    out = io.StringIO()
    assert (
        main(
            ["plan", str(EXAMPLES / "figure-1.toml"), "--plot", str(tmp_path / "p.png")],
            stdout=out,
        )
        == 0
    )
    text = out.getvalue()
    assert "Decision:" in text
    assert "barrier #0" in text
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = io.StringIO()
    assert main(["plan", str(EXAMPLES / "figure-1-paper.toml"), "--json"], stdout=out) == 0
    import json

    data = json.loads(out.getvalue())
    assert data["decision"]["contact"]["kind"] == "barrier"
    assert data["decision"]["cost"] == pytest.approx(390.2, rel=2e-3)
    assert len(data["candidates"]) == 2


def test_plan_plot_bad_target(tmp_path, capsys):
    status = main(
        ["plan", str(EXAMPLES / "figure-1.toml"), "--plot", str(tmp_path)], stdout=io.StringIO()
    )
    assert status == 2
    assert "Invalid plot" in capsys.readouterr().err
