"""Robustness under uncertain inputs: probabilities, regret, sensitivity, reproducibility."""

import io
import json

import pytest

from escs.analysis.robustness import analyse
from escs.cli import main


def test_certain_inputs_give_certain_decisions():
    result = analyse(20.0, 2, 2, samples=1000, seed=0)
    assert result.nominal_decision == "pedestrians"
    assert result.probabilities == {"barrier": 0.0, "pedestrians": 1.0}
    assert result.expected_regret == 0.0
    assert result.sensitivity == ()


def test_reproducible_with_a_seed():
    kwargs = {"samples": 5000, "speed_sd": 1.0, "stiffness_rsd": 0.1, "seed": 7}
    assert analyse(20.0, 2, 2, **kwargs).to_dict() == analyse(20.0, 2, 2, **kwargs).to_dict()
    other = analyse(20.0, 2, 2, **{**kwargs, "seed": 8})
    assert other.probabilities != analyse(20.0, 2, 2, **kwargs).probabilities


def test_stiffness_is_the_most_influential_near_the_example():
    result = analyse(
        20.0, 2, 2, samples=40_000, speed_sd=0.5, mass_sd=30.0, stiffness_rsd=0.1, seed=3
    )
    ranking = [s.input for s in result.sensitivity]
    assert ranking[0] == "stiffness"
    assert set(ranking) == {"speed", "mass", "stiffness"}
    top = result.sensitivity[0]
    assert top.interval[0] <= top.flip_probability <= top.interval[1]
    assert 0.0 < result.probabilities["barrier"] < 0.2
    assert result.regret_interval[0] <= result.expected_regret <= result.regret_interval[1]


def test_regret_is_the_mean_extra_cost():
    # At 16 m/s with one occupant the decision is close: 13.41 (one pedestrian) vs 16.03.
    result = analyse(16.0, 1, 1, samples=20_000, speed_sd=2.0, seed=1)
    assert result.nominal_decision == "pedestrians"
    assert result.expected_regret > 0
    assert sum(result.probabilities.values()) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"samples": 0}, r"^Invalid samples 0: must be a whole number >= 1"),
        ({"speed_sd": -1.0}, r"^Invalid speed_sd -1.0: must be finite and >= 0"),
        ({"mass_sd": float("nan")}, r"^Invalid mass_sd nan"),
        ({"stiffness_rsd": -0.1}, r"^Invalid stiffness_rsd -0.1"),
        ({"confidence": 1.0}, r"^Invalid confidence 1.0: must be within \(0, 1\)"),
        ({"seed": -3}, r"^Invalid seed -3"),
        ({"convention": "x"}, r"^Invalid convention 'x'"),
        ({"speed_sd": 1e6}, r"^Invalid speed_sd 1000000.0: must be <= the nominal speed 20 "),
        ({"speed_sd": 1e300}, r"^Invalid speed_sd 1e\+300: must be <= the nominal speed 20 "),
        (
            {"distance_sd": 1e200},
            r"^Invalid distance_sd 1e\+200: must be <= the nominal distance 10 \[m\]\.$",
        ),
        ({"mass_sd": 2000.0}, r"^Invalid mass_sd 2000.0: must be <= the nominal laden mass 1407 "),
        ({"stiffness_rsd": 1.5}, r"^Invalid stiffness_rsd 1.5: must be <= the nominal relative "),
        (
            {"samples": 10**12},
            r"^Invalid samples 1,000,000,000,000: must be <= 100,000,000 samples \(the documented",
        ),
    ],
)
def test_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        analyse(20.0, 2, 2, **{"samples": 100, **kwargs})


def test_cli(capsys):
    out = io.StringIO()
    assert (
        main(
            [
                "robustness",
                "--speed",
                "20",
                "--occupants",
                "2",
                "--pedestrians",
                "1",
                "--samples",
                "2000",
                "--speed-sd",
                "1",
                "--seed",
                "2",
                "--json",
            ],
            stdout=out,
        )
        == 0
    )
    data = json.loads(out.getvalue())
    assert data["nominal_decision"] == "pedestrians"
    assert data["sensitivity"][0]["input"] == "speed"
    out = io.StringIO()
    assert (
        main(
            [
                "robustness",
                "--speed",
                "20",
                "--occupants",
                "2",
                "--pedestrians",
                "1",
                "--samples",
                "2000",
                "--mass-sd",
                "20",
                "--seed",
                "2",
            ],
            stdout=out,
        )
        == 0
    )
    assert "Sensitivity" in out.getvalue()
    for argv, message in (
        (["--samples", "0"], "Invalid samples 0: must be a whole number >= 1."),
        (
            ["--samples", "1000000000000"],
            "Invalid samples 1,000,000,000,000: must be <= 100,000,000 samples (the documented "
            "limit).",
        ),
        (
            ["--distance-sd", "1e200"],
            "Invalid distance_sd 1e+200: must be <= the nominal distance 10 [m].",
        ),
        (["--speed-sd", "-1"], "Invalid speed_sd -1.0: must be finite and >= 0 [m/s]."),
    ):
        status = main(
            ["robustness", "--speed", "20", "--occupants", "2", "--pedestrians", "1", *argv],
            stdout=io.StringIO(),
        )
        assert status == 2
        assert capsys.readouterr().err == f"escs: error: {message}\n"


def test_cli_accepts_whole_float_samples():
    out = io.StringIO()
    assert (
        main(
            [
                "robustness",
                "--speed",
                "20",
                "--occupants",
                "2",
                "--pedestrians",
                "1",
                "--samples",
                "1e3",
                "--seed",
                "1",
                "--json",
            ],
            stdout=out,
        )
        == 0
    )
    assert json.loads(out.getvalue())["samples"] == 1000


def test_any_vectorised_policy_is_judged():
    from escs.analysis.robustness import analyse

    kept = analyse(20.0, 2, 2, samples=5000, speed_sd=2.0, seed=3, policy="deontological")
    assert kept.policy == "deontological"
    assert kept.nominal_decision == "barrier"
    assert kept.probabilities == {"barrier": 1.0, "pedestrians": 0.0}
    assert kept.expected_regret > 0  # staying is dearer here, in every sample
    chosen = analyse(20.0, 2, 2, samples=5000, speed_sd=2.0, seed=3, policy="utilitarian")
    assert chosen.nominal_decision == "pedestrians"
    assert chosen.to_dict()["policy"] == "utilitarian"
    with pytest.raises(ValueError, match=r"^Invalid policy '<lambda>': has no vectorised form"):
        analyse(20.0, 2, 2, samples=1000, policy=lambda options: 0)


def test_any_severity_model_is_judged(capsys):
    from escs.decision.pipeline import Scenario, decide

    result = analyse(20.0, 2, 2, samples=5000, speed_sd=2.0, seed=3, severity="harm")
    nominal = decide(Scenario(speed=20.0, occupants=2, pedestrians=2, severity="harm"))
    assert result.severity == "harm"
    assert result.nominal_costs["barrier"] == pytest.approx(nominal.option("barrier").cost)
    assert result.nominal_costs["pedestrians"] == pytest.approx(nominal.option("pedestrians").cost)
    assert result.nominal_decision == nominal.chosen_name
    assert result.to_dict()["severity"] == "harm"
    argv = ["robustness", "--speed", "20", "--occupants", "2", "--pedestrians", "2"]
    assert main([*argv, "--samples", "100", "--severity", "risk"], stdout=io.StringIO()) == 0
    assert main([*argv, "--severity", "mild"], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert err == "escs: error: Invalid severity 'mild': must be one of fuzzy, risk, harm.\n"
