"""CommonRoad's reactive planner: its bundle costed and chosen by escs (the real package)."""

import io
import math
import runpy
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "commonroad_rp", reason="install the 'reactive' extra: pip install -e '.[test]'"
)

from escs import InputError
from escs.planning.commonroad import load_commonroad
from escs.planning.reactive import plan_reactive, reactive_bundle, verdict_counts

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LANKER = EXAMPLES / "commonroad" / "USA_Lanker-1_1_T-1.xml"

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def lanker():
    road = load_commonroad(LANKER)
    return road, *plan_reactive(road, drivable=False)


def test_every_sample_of_the_bundle_is_a_candidate_at_the_vehicles_centre(lanker):
    road, result, bundle = lanker
    assert len(bundle.trajectories) + bundle.left_out == 360  # sampling level 1
    assert len(result.candidates) == len(bundle.trajectories)
    assert sum(verdict_counts(bundle).values()) == len(bundle.trajectories)
    assert bundle.optimal is not None
    cx, cy, heading = road.origin
    for t in bundle.trajectories:
        # The planner's rear axle, wb_rear_axle behind the centre: the centre starts at the
        # planning problem's position, heading and speed.
        assert math.hypot(t.x[0] - cx, t.y[0] - cy) < 1e-6
        assert t.orientation[0] == pytest.approx(heading, abs=1e-6)
        assert t.velocity[0] == pytest.approx(road.scenario.speed, abs=1e-6)
        assert np.diff(t.time) == pytest.approx(0.1)


def test_escs_finds_every_collision_the_planner_finds(lanker):
    _, result, bundle = lanker
    verdict = dict(zip((t.name for t in bundle.trajectories), bundle.verdicts, strict=True))
    for candidate in result.candidates:
        if verdict[candidate.maneuver] == "infeasible_collision":
            # The planner checks every 0.1 s; escs the continuous motion: it finds them all.
            assert candidate.outcome == "contact", candidate.name
    optimal = bundle.trajectories[bundle.optimal].name
    mine = next(c for c in result.candidates if c.maneuver == optimal)
    assert mine.outcome != "contact"
    assert result.chosen_candidate.cost == 0.0


def test_with_every_sample_colliding_escs_still_chooses(capsys):
    example = runpy.run_path(str(EXAMPLES / "reactive_planner.py"))
    out = io.StringIO()
    with redirect_stdout(out):
        assert example["main"]([str(LANKER), "--block"]) == 0
    text = out.getvalue()
    assert "its choice: none (every sample it can drive collides)" in text
    assert "escs (utilitarian) chooses reactive " in text
    out = io.StringIO()
    with redirect_stdout(out):
        assert example["main"]([str(LANKER)]) == 0
    assert "its choice: reactive " in out.getvalue()


def test_bad_requests_are_one_line():
    road = load_commonroad(LANKER)
    with pytest.raises(InputError, match=r"^Invalid sampling_level 4: must be 1, 2 or 3\.$"):
        reactive_bundle(road, sampling_level=4)
    with pytest.raises(InputError, match=r"^Invalid time_steps 1: must be"):
        reactive_bundle(road, time_steps=1)
    recorded = load_commonroad(EXAMPLES / "commonroad" / "USA_US101-3_3_T-1.xml", ego=None)
    from dataclasses import replace

    with pytest.raises(InputError, match=r"plans a planning problem of the file"):
        reactive_bundle(replace(recorded, ego=7))
