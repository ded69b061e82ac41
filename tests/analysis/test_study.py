"""The §5 study (Tables 8-11) on the paper's grid and on others."""

import pytest

from escs.analysis.study import run_study


def test_paper_grid_order_and_size():
    study = run_study()
    assert len(study.rows) == 45
    first, last = study.rows[0], study.rows[-1]
    assert (first.occupants, first.speed, first.pedestrians) == (0, 12.0, 0)
    assert (last.occupants, last.speed, last.pedestrians) == (2, 20.0, 4)
    assert study.policies == ("utilitarian", "deontological")


def test_zero_occupants_always_barrier():
    # §5.1: with nobody on board the barrier costs 0, the vehicle self-sacrifices.
    for convention in ("corrected", "published"):
        study = run_study(occupants=[0], convention=convention)
        assert {row.decisions["utilitarian"] for row in study.rows} == {"barrier"}
        assert study.summary() == {"utilitarian": {0: 0.0}, "deontological": {0: 0.0}}


def test_deontological_always_barrier():
    assert {r.decisions["deontological"] for r in run_study().rows} == {"barrier"}


def test_utilitarian_never_costs_more_than_deontological():
    for convention in ("corrected", "published"):
        summary = run_study(convention=convention).summary()
        for occupants in (0, 1, 2):
            assert summary["utilitarian"][occupants] <= summary["deontological"][occupants]


def test_custom_grid_and_policy():
    def fewest_people(options):
        return min(range(len(options)), key=lambda i: (options[i].people, i))

    study = run_study(
        [15.0, 25.0, 30.0],
        [0, 3, 5],
        [0, 6],
        distance=12.5,
        policies=["utilitarian", fewest_people],
    )
    assert len(study.rows) == 18
    assert study.policies == ("utilitarian", "fewest_people")
    row = study.row(25.0, 3, 6)
    assert row.decisions["fewest_people"] == "barrier"
    assert row.impact_speed_barrier == pytest.approx((25.0**2 - 2 * 5 * 12.5) ** 0.5)
    data = study.to_dict()
    assert data["summary"]["utilitarian"].keys() == {"0", "3", "5"}


def test_row_lookup_rejects_missing():
    with pytest.raises(ValueError, match=r"^Invalid scenario \(speed=13.0"):
        run_study().row(13.0, 1, 1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speeds": []}, r"^Invalid speeds \[\]: must be a non-empty 1-D list"),
        ({"speeds": [12.0, 12.0]}, r"^Invalid speeds \[12.0, 12.0\]: values must be distinct"),
        ({"speeds": [-1.0]}, r"^Invalid speeds -1.0:"),
        ({"occupants": [7]}, r"^Invalid occupants 7:"),
        ({"pedestrians": [0.5]}, r"^Invalid pedestrians 0.5:"),
        ({"distance": 0.0}, r"^Invalid distance 0.0:"),
        ({"convention": "x"}, r"^Invalid convention 'x'"),
        ({"policies": []}, r"^Invalid policies \[\]: must name at least one policy"),
        ({"policies": ["utilitarian", "utilitarian"]}, r"names must be distinct"),
        ({"policies": ["kantian"]}, r"^Invalid policy 'kantian'"),
    ],
)
def test_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_study(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"parameters": None}, r"^Invalid parameters None: must be a ModelParameters"),
        ({"policies": "utilitarian"}, r"^Invalid policies 'utilitarian': must be a sequence"),
        ({"speeds": 12.0}, r"^Invalid speeds 12.0: must be a sequence"),
    ],
)
def test_rejects_kinds(kwargs, match):
    with pytest.raises(TypeError, match=match):
        run_study(**kwargs)


def test_study_size_is_bounded_before_any_work(capsys):
    from escs.cli import main

    speeds = [str(v) for v in range(1, 41)]
    pedestrians = [str(n) for n in range(1001)]
    argv = ["study", "--speeds", *speeds, "--occupants", "0", "1", "2", "--pedestrians"]
    assert main([*argv, *pedestrians]) == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid rows 120,120: must be <= 100,000 rows of a study (the documented "
        "limit).\n"
    )
