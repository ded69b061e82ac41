"""Scenario files (TOML): the documented keys, and every bad key named in one line."""

import io
import math
import re
from pathlib import Path

import numpy as np
import pytest

from escs._validation import MAX_CANDIDATES, MAX_OBSTACLES
from escs.cli import main
from escs.parameters import ROAD_USERS
from escs.planning.planner import plan, steering_grid
from escs.planning.scenario_file import load_scenario, parse_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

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
    import math
    import tomllib

    data = tomllib.loads(path.read_text())
    scenario = load_scenario(path)
    assert scenario.name == data.get("name", path.stem)
    assert scenario.speed == data["vehicle"]["speed"]
    assert scenario.occupants == data["vehicle"]["occupants"]
    assert [o.kind for o in scenario.obstacles] == [o["kind"] for o in data["obstacles"]]
    assert [o.people for o in scenario.obstacles] == [
        o.get("count", ROAD_USERS[o["kind"]].people) for o in data["obstacles"]
    ]
    assert [o.x for o in scenario.obstacles] == [o.get("x") for o in data["obstacles"]]
    for obstacle, given in zip(scenario.obstacles, data["obstacles"], strict=True):
        for key in ("depth", "y_min", "y_max"):  # as written, where the file gives them
            if key in given:
                assert getattr(obstacle, key) == given[key], key
    planner = data.get("planner", {})
    if "steering_deg" in planner:
        expected = sorted(math.radians(d) for d in planner["steering_deg"])
    else:
        expected = list(
            steering_grid(
                planner.get("steering_min_deg", -10.0),
                planner.get("steering_max_deg", 10.0),
                planner.get("steering_step_deg", 0.5),
            )
        )
    assert list(scenario.steering_angles) == expected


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
            "Invalid obstacles[1].count 2.5 in s.toml: must be a whole number >= 0.",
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
            "Invalid obstacles[0].kind 'tree' in s.toml: must be one of barrier, pedestrians, "
            "car, truck, bus, train, motorcycle, bicycle, unknown, road_boundary.",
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
            "Invalid obstacles[0].depth 0.0 in s.toml: must be finite and > 0 and <= 10000 [m].",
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


def with_planner(lines):
    """The documented example with other [planner] keys."""
    grid = "steering_min_deg = -10.0\nsteering_max_deg = 10.0\nsteering_step_deg = 0.5\n"
    return ISSUE_EXAMPLE.replace(grid, lines + "\n", 1)


def test_one_listed_angle_plans_with_a_readable_reason():
    scenario = parse_scenario(with_planner("steering_deg = [0.0]"), source="s.toml")
    assert scenario.steering_angles == (0.0,)
    result = plan(scenario)
    assert result.reason == "utilitarian: +0.00 deg is the only option (cost 834.2)"


def test_listed_angles_are_sorted_and_converted():
    scenario = parse_scenario(with_planner("steering_deg = [8.594, 0, -2.5]"))
    assert scenario.steering_angles == tuple(math.radians(d) for d in (-2.5, 0.0, 8.594))


def test_listed_angles_up_to_the_limit():
    angles = ", ".join(repr(float(d)) for d in np.linspace(-10.0, 10.0, MAX_CANDIDATES))
    scenario = parse_scenario(with_planner(f"steering_deg = [{angles}]"))
    assert len(scenario.steering_angles) == 10_001


@pytest.mark.parametrize(
    ("planner", "message"),
    [
        (
            "steering_deg = [1.0, 1.0]",
            "Invalid planner.steering_deg[1] 1.0 in s.toml: repeats steering_deg[0]; angles "
            "must be distinct.",
        ),
        (
            "steering_deg = [1, 0.5, 1.0]",  # the same angle, written as an integer
            "Invalid planner.steering_deg[2] 1.0 in s.toml: repeats steering_deg[0]; angles "
            "must be distinct.",
        ),
        (
            "steering_deg = [0.0, -0.0]",
            "Invalid planner.steering_deg[1] -0.0 in s.toml: repeats steering_deg[0];",
        ),
        (
            "steering_deg = [0.0, 12.0]",
            "Invalid planner.steering_deg[1] 12.0 in s.toml: must be a finite number within "
            "[-10, 10] [deg].",
        ),
        (
            "steering_deg = [inf]",
            "Invalid planner.steering_deg[0] inf in s.toml: must be a finite number",
        ),
        (
            "steering_deg = [0.0, nan]",
            "Invalid planner.steering_deg[1] nan in s.toml: must be a finite number",
        ),
        (
            'steering_deg = [0.0, "left"]',
            "Invalid planner.steering_deg[1] 'left' in s.toml: must be a finite number",
        ),
        (
            "steering_deg = []",
            "Invalid planner.steering_deg [] in s.toml: must be a non-empty list of numbers.",
        ),
        (
            "steering_deg = [0.0]\nsteering_min_deg = -10.0",
            "Invalid planner.steering_min_deg -10.0 in s.toml: give either steering_deg or "
            "the min/max/step grid, not both.",
        ),
        (
            "steering_step_deg = 0.001",
            "Invalid planner.steering_step_deg 0.001 in s.toml: gives more than 10,001 paths "
            "(the documented limit).",
        ),
        (
            "steering_step_deg = 5e-324",
            "Invalid planner.steering_step_deg 5e-324 in s.toml: gives more than 10,001 paths "
            "(the documented limit).",
        ),
        (  # 10,001 steps, and 0 is not among them: the grid's own count, file named
            "steering_min_deg = -10.0\nsteering_max_deg = 9.999\nsteering_step_deg = 0.0019999",
            "Invalid steering_step_deg 0.0019999: gives more than 10,001 paths "
            "(the documented limit). (s.toml)",
        ),
    ],
)
def test_bad_steering(tmp_path, capsys, planner, message):
    path = tmp_path / "s.toml"
    path.write_text(with_planner(planner))
    with pytest.raises(ValueError, match=r"^Invalid ") as error:
        load_scenario(path)
    assert str(error.value).startswith(message)
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"escs: error: {message}")
    assert err.count("\n") == 1


@pytest.mark.parametrize("value", ['"left"', "1e3"])
def test_too_many_listed_angles_are_counted_before_they_are_read(value):
    # 10,002 entries, each of them invalid: the length is the first thing checked.
    listed = ", ".join([value] * (MAX_CANDIDATES + 1))
    message = (
        "Invalid planner.steering_deg list of 10,002 angles in s.toml: must hold <= 10,001 "
        "angles (the documented limit)."
    )
    with pytest.raises(ValueError, match=rf"^{re.escape(message)}$"):
        parse_scenario(with_planner(f"steering_deg = [{listed}]"), source="s.toml")


def test_too_many_obstacles_are_counted_before_they_are_built():
    # 10,001 tables, each of them invalid: the length is the first thing checked.
    tree = '[[obstacles]]\nkind = "tree"\n'
    text = ISSUE_EXAMPLE + tree * (MAX_OBSTACLES - 1)
    message = (
        "Invalid obstacles list of 10,001 obstacles in s.toml: must hold <= 10,000 obstacles "
        "(the documented limit)."
    )
    with pytest.raises(ValueError, match=rf"^{re.escape(message)}$"):
        parse_scenario(text, source="s.toml")
    # One fewer: the tables are read, and the first bad one is named.
    with pytest.raises(ValueError, match=r"^Invalid obstacles\[2\]\.kind 'tree' in s\.toml"):
        parse_scenario(text.replace(tree, "", 1), source="s.toml")


NUMBER_KEYS = [
    # (text in the example, the line with the number replaced, the key as named)
    ("speed = 20.0", "speed = {}", "vehicle.speed"),
    ("occupants = 2", "occupants = 2\nlength = {}", "vehicle.length"),
    ("occupants = 2", "occupants = 2\nwidth = {}", "vehicle.width"),
    ("occupants = 2", "occupants = 2\nfront_overhang = {}", "vehicle.front_overhang"),
    ("lane_width = 3.5", "lane_width = {}", "road.lane_width"),
    ("steering_min_deg = -10.0", "steering_min_deg = {}", "planner.steering_min_deg"),
    ("steering_max_deg = 10.0", "steering_max_deg = {}", "planner.steering_max_deg"),
    ("steering_step_deg = 0.5", "steering_step_deg = {}", "planner.steering_step_deg"),
    ("steering_step_deg = 0.5", "steering_step_deg = 0.5\nclearance = {}", "planner.clearance"),
    (
        "steering_step_deg = 0.5",
        "steering_step_deg = 0.5\nrestitution = {}",
        "planner.restitution",
    ),
    ('kind = "barrier"\nx = 10.0', 'kind = "barrier"\nx = {}', "obstacles[0].x"),
    ("depth = 0.5", "depth = {}", "obstacles[0].depth"),
    ("x = 10.0\nlane = 1", "x = 10.0\ny_min = {}\ny_max = 5.25", "obstacles[1].y_min"),
    ("x = 10.0\nlane = 1", "x = 10.0\ny_min = 1.75\ny_max = {}", "obstacles[1].y_max"),
]


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "+inf"])
@pytest.mark.parametrize(("old", "new", "key"), NUMBER_KEYS, ids=[k for *_, k in NUMBER_KEYS])
def test_non_finite_numbers_are_named_as_given(old, new, key, value):
    text = bad((old, new.format(value)))
    shown = value.removeprefix("+")  # TOML's +inf is Python's inf
    message = f"Invalid {key} {shown} in x.toml: must be finite."
    with pytest.raises(ValueError, match=rf"^{re.escape(message)}$"):
        parse_scenario(text, source="x.toml")


def test_non_finite_speed_through_the_command_line(tmp_path, capsys):
    path = tmp_path / "x.toml"
    path.write_text(bad(("speed = 20.0", "speed = inf")))
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid vehicle.speed inf in x.toml: must be finite.\n"
    )


DEEP = "a = " + "[" * 5000 + "]" * 5000  # past Python's recursion limit when parsed


def test_toml_nested_too_deeply_is_one_line_everywhere(tmp_path, capsys):
    from escs.analysis.sweep import parse_grid
    from escs.planning.scenario_file import parse_options

    for parse in (parse_scenario, parse_options, parse_grid):
        with pytest.raises(ValueError, match=r"^Invalid TOML in d\.toml: nested too deeply\.$"):
            parse(DEEP, source="d.toml")
    config = tmp_path / "deep.toml"
    config.write_text(DEEP)
    example = Path(__file__).parents[2] / "examples" / "crossing.toml"
    assert main(["plan", str(example), "--config", str(config)], stdout=io.StringIO()) == 2
    assert (
        capsys.readouterr().err == "escs: error: Invalid TOML in deep.toml: nested too deeply.\n"
    )
