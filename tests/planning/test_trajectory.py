"""Candidates as trajectories: the type, its checks and its JSON shape (issue 18, a step)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from escs import InputError
from escs.kernel import formulas
from escs.planning.trajectory import MAX_TRAJECTORY_POSES, Trajectory

STRAIGHT = {
    "time": [0.0, 0.5, 1.0],
    "x": [0.0, 5.0, 10.0],
    "y": [0.0, 0.0, 0.0],
    "orientation": [0.0, 0.0, 0.0],
    "velocity": [10.0, 10.0, 10.0],
}


def test_the_json_shape_round_trips():
    trajectory = Trajectory.from_mapping(STRAIGHT)
    assert trajectory.to_dict() == STRAIGHT
    again = Trajectory.from_mapping(trajectory.to_dict())
    assert again.to_dict() == STRAIGHT
    assert trajectory.duration == 1.0


def test_motion_between_samples_is_linear():
    t = Trajectory(
        time=[0.0, 1.0], x=[0.0, 10.0], y=[0.0, 2.0], orientation=[3.1, -3.1], velocity=[10, 8]
    )
    x, y, heading, speed = t.pose_at(0.5)
    assert (x, y, speed) == (5.0, 1.0, 9.0)
    assert heading == pytest.approx(math.pi)  # unwrapped: the short way round
    assert t.pose_at(-1.0)[0] == 0.0
    assert t.pose_at(5.0)[0] == 10.0


def test_friction_demand_of_a_held_arc_is_the_formula_at_the_start():
    """A braking arc sampled finely needs what formulas.start_friction says."""
    v0, decel, kappa = 20.0, 5.0, 0.05
    times = np.linspace(0.0, 1.0, 2001)
    speed = v0 - decel * times
    driven = v0 * times - 0.5 * decel * times**2
    heading = kappa * driven
    t = Trajectory(
        time=times, x=np.sin(heading) / kappa, y=(1 - np.cos(heading)) / kappa,
        orientation=heading, velocity=speed,
    )  # fmt: skip
    expected = formulas.friction_demand(v0, decel, kappa)
    assert t.friction_demand() == pytest.approx(expected, rel=1e-3)
    given = Trajectory(
        **{**t.to_dict(), "acceleration": [-decel] * 2001, "curvature": [kappa] * 2001}
    )
    assert given.friction_demand() == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"time": [0.0, 1.0, 0.5]}, r"^Invalid trajectory\.time\[2\] 0\.5: times must increase"),
        ({"time": [0.5, 1.0, 1.5]}, r"^Invalid trajectory\.time\[0\] 0\.5: must be 0"),
        ({"x": [0.0, math.nan, 1.0]}, r"^Invalid trajectory\.x\[1\] nan: must be finite"),
        ({"y": [0.0, 1e8, 1.0]}, r"^Invalid trajectory\.y\[1\] 100000000\.0: must be within"),
        (
            {"velocity": [1.0, -1.0, 1.0]},
            r"^Invalid trajectory\.velocity\[1\] -1\.0: must be within \[0, 100\] \[m/s\]",
        ),
        ({"velocity": [1.0, 1.0]}, r"velocity: has 2 samples, time has 3"),
        ({"orientation": "fast"}, r"orientation 'fast': must be a list of numbers"),
        ({"x": [0, True, 1]}, r"^Invalid trajectory\.x\[1\] True: must be a number\.$"),
        ({"x": [0, "1", 2]}, r"^Invalid trajectory\.x\[1\] '1': must be a number\.$"),
        ({"x": [0, None, 2]}, r"^Invalid trajectory\.x\[1\] None: must be a number\.$"),
        ({"time": [0, 1e-5, 1]}, r"time\[1\] 1e-05: must be at least 0\.0001 after"),
        ({"time": [0, 1, 4000]}, r"time\[2\] 4000\.0: must be <= 3600 \[s\]"),
        ({"curvature": [0, 1e308, 0]}, r"curvature\[1\] 1e\+308: must be within \[-100, 100\] "),
        ({"acceleration": [0, 1e300, 0]}, r"acceleration\[1\] 1e\+300: must be within "),
        ({"time": [0.0]}, r"time length 1: must be a whole number >= 2"),
        ({"extra": [1]}, r"^Invalid trajectory\.'extra': unknown key"),
    ],
)
def test_bad_trajectories_name_the_field_the_value_and_the_rule(change, message):
    with pytest.raises(InputError, match=message):
        Trajectory.from_mapping({**STRAIGHT, **change})


def test_a_missing_component_and_a_size_over_the_limit_are_refused():
    with pytest.raises(InputError, match=r"^Invalid candidates\[3\]\.trajectory: velocity is"):
        Trajectory.from_mapping(
            {k: v for k, v in STRAIGHT.items() if k != "velocity"},
            where="candidates[3].trajectory",
        )
    size = MAX_TRAJECTORY_POSES + 1
    with pytest.raises(InputError, match=r"time length 10,001: must be <= 10,000"):
        Trajectory(
            time=np.arange(size) * 0.1, x=np.zeros(size), y=np.zeros(size),
            orientation=np.zeros(size), velocity=np.zeros(size),
        )  # fmt: skip
    with pytest.raises(InputError, match=r"must be an object"):
        Trajectory.from_mapping([1, 2, 3])


def test_the_arrays_are_read_only():
    t = Trajectory.from_mapping(STRAIGHT)
    with pytest.raises(ValueError, match="read-only"):
        t.x[0] = 1.0


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(0.01, 10.0), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3),
            st.floats(-10.0, 10.0), st.floats(0.0, 100.0),
        ),
        min_size=2,
        max_size=30,
    )
)  # fmt: skip
def test_any_valid_trajectory_round_trips_exactly(rows):
    time = np.concatenate([[0.0], np.cumsum([r[0] for r in rows[1:]])])
    data = {
        "time": time.tolist(),
        "x": [r[1] for r in rows],
        "y": [r[2] for r in rows],
        "orientation": [r[3] for r in rows],
        "velocity": [r[4] for r in rows],
    }
    t = Trajectory.from_mapping(data)
    assert t.to_dict() == data
    assert math.isfinite(t.friction_demand())


# --- candidate files: the shape escs plan --json prints ------------------------------------

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "argv",
    [
        ["examples/gap.toml"],
        ["examples/crossing.toml"],
        ["examples/commonroad/USA_Lanker-1_1_T-1.xml"],
    ],
)
def test_every_trajectory_escs_prints_reads_back(argv, tmp_path):
    import io
    import json

    from escs.cli import main
    from escs.planning.trajectory import load_candidates

    if argv[0].endswith(".xml"):
        pytest.importorskip("commonroad")
    out = io.StringIO()
    assert main(["plan", str(ROOT / argv[0]), "--json"], stdout=out) == 0
    path = tmp_path / "candidates.json"
    path.write_text(out.getvalue())
    printed = json.loads(out.getvalue())["candidates"]
    read = load_candidates(path)
    assert len(read) == len(printed)
    for trajectory, candidate in zip(read, printed, strict=True):
        assert trajectory.to_dict() == candidate.get("planned", candidate["trajectory"])


def _file(tmp_path, data, raw=None):
    import json

    path = tmp_path / "c.json"
    path.write_text(raw if raw is not None else json.dumps(data))
    return path


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"candidates": []}, r"^Invalid candidates in c\.json: the list is empty; give at least"),
        ({}, r"^Invalid candidates in c\.json: must be a list of objects with a trajectory"),
        ({"candidates": [{"x": 1}]}, r"^Invalid candidates\[0\] in c\.json: must hold a traj"),
        (
            {"candidates": [{"trajectory": {**STRAIGHT, "time": [0.0, 1.0, 0.9]}}]},
            r"^Invalid c\.json: candidates\[0\]\.trajectory\.time\[2\] 0\.9: times must",
        ),
        (
            {"candidates": [{"trajectory": STRAIGHT}, {"trajectory": {**STRAIGHT, "x": [0, 1]}}]},
            r"^Invalid c\.json: candidates\[1\]\.trajectory\.x: has 2 samples, time has 3",
        ),
        (
            {"candidates": [{"trajectory": {k: v[:1] for k, v in STRAIGHT.items()}}]},
            r"time length 1: must be a whole number >= 2",
        ),
        ({"candidates": [{"trajectory": STRAIGHT}] * 10_002}, r"must be <= 10,001"),
    ],
)
def test_hostile_candidate_files_name_the_candidate_the_field_and_the_rule(
    tmp_path, data, message
):
    from escs.planning.trajectory import load_candidates

    with pytest.raises(InputError, match=message):
        load_candidates(_file(tmp_path, data))


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        ('{"candidates": [{"trajectory": {"time": [0, NaN]', r"^Invalid JSON in c\.json"),
        ("[" * 100_000, r"^Invalid JSON in c\.json"),
        ('{"candidates": [{"trajectory": {"time": [0, 1], "time": [0, 2]}}]}', r"given twice"),
        ('{"candidates": [{"trajectory": {"time": [0, ' + "9" * 5000 + "]}}]}", r"4,300 digits"),
        (
            '{"candidates": [{"trajectory": {"time": [0, 1], "x": [0, NaN], "y": [0, 0], '
            '"orientation": [0, 0], "velocity": [1, 1]}}]}',
            r"x\[1\] nan: must be finite",
        ),
    ],
)
def test_malformed_candidate_files_are_one_line(tmp_path, raw, message):
    from escs.planning.trajectory import load_candidates

    with pytest.raises(InputError, match=message):
        load_candidates(_file(tmp_path, None, raw=raw))
