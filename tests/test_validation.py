import numpy as np
import pytest

from escs._validation import check_choice, check_count, check_positive, check_range, check_scalar


def test_check_positive_returns_float_array():
    assert check_positive("speed", 3).dtype == np.float64
    assert check_positive("speed", [1.0, 2.0]).shape == (2,)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (-5.0, r"^Invalid speed -5.0: must be finite and > 0 \[m/s\]\.$"),
        (0.0, r"^Invalid speed 0.0: must be finite and > 0 \[m/s\]\.$"),
        (float("nan"), r"^Invalid speed nan: must be finite and > 0 \[m/s\]\.$"),
        (float("inf"), r"^Invalid speed inf: must be finite"),
        ([1.0, -2.0], r"^Invalid speed -2.0:"),
        (np.float64(-1.0), r"^Invalid speed -1.0:"),
    ],
)
def test_check_positive_rejects(value, match):
    with pytest.raises(ValueError, match=match):
        check_positive("speed", value, "m/s")


def test_check_positive_zero_and_maximum():
    assert float(check_positive("d", 0.0, allow_zero=True)) == 0.0
    with pytest.raises(ValueError, match=r"must be finite and >= 0 \[m\]"):
        check_positive("d", -1e-9, "m", allow_zero=True)
    with pytest.raises(ValueError, match=r"must be finite and > 0 and <= 47.8 \[m/s\]"):
        check_positive("speed", 50.0, "m/s", maximum=47.8)


@pytest.mark.parametrize("value", ["fast", b"1", True, None, object()])
def test_check_positive_rejects_kinds(value):
    with pytest.raises(TypeError, match=r"^Invalid speed .*: must be a real number"):
        check_positive("speed", value, "m/s")


def test_check_range():
    assert float(check_range("angle", 0.1, -0.2, 0.2)) == 0.1
    with pytest.raises(ValueError, match=r"^Invalid angle 0.3: must be finite and within"):
        check_range("angle", 0.3, -0.2, 0.2, "rad")


@pytest.mark.parametrize(
    ("value", "maximum", "match"),
    [
        (-1, None, r"^Invalid people -1: must be a whole number >= 0\.$"),
        (1.5, None, r"^Invalid people 1.5: must be a whole number >= 0\.$"),
        (float("nan"), None, r"^Invalid people nan:"),
        (6, 5, r"^Invalid people 6: must be a whole number in 0\.\.5\.$"),
    ],
)
def test_check_count_rejects(value, maximum, match):
    with pytest.raises(ValueError, match=match):
        check_count("people", value, maximum=maximum)


@pytest.mark.parametrize("value", [True, "2", [object()]])
def test_check_count_rejects_kinds(value):
    with pytest.raises(TypeError, match=r"must be a whole number of people"):
        check_count("people", value)


def test_check_count_accepts_whole_floats():
    assert check_count("people", [0, 2.0, 3]).tolist() == [0, 2, 3]


def test_check_choice():
    assert check_choice("convention", "published", ["corrected", "published"]) == "published"
    with pytest.raises(
        ValueError, match=r"^Invalid convention 'x': must be one of corrected, published\.$"
    ):
        check_choice("convention", "x", ["corrected", "published"])


def test_check_scalar():
    assert check_scalar("x", 2) == 2.0
    with pytest.raises(TypeError, match="must be a real number"):
        check_scalar("x", [1.0])
    with pytest.raises(ValueError, match=r"^Invalid x nan: must be finite"):
        check_scalar("x", float("nan"))


def test_counts_have_an_upper_limit():
    from escs._validation import MAX_COUNT

    assert check_count("people", MAX_COUNT).tolist() == MAX_COUNT
    with pytest.raises(ValueError, match=r"^Invalid people 1e\+19: must be a whole number <= "):
        check_count("people", 1e19)
    with pytest.raises(ValueError, match=r"^Invalid people 10000000000:"):
        check_count("people", [1, 10**10])


def test_check_finite():
    from escs._validation import check_finite

    assert check_finite("x", -3.0) == -3.0
    with pytest.raises(ValueError, match=r"^Invalid x inf: must be finite \[m\]\.$"):
        check_finite("x", [1.0, np.inf], "m")


def test_input_error_is_a_value_error_and_the_cli_answers_only_it(monkeypatch):
    import escs
    from escs import cli

    assert issubclass(escs.InputError, ValueError)
    assert issubclass(escs.InputError, TypeError)  # wrong kinds, too
    with pytest.raises(escs.InputError, match=r"^Invalid speed -5.0"):
        escs.decide(escs.Scenario(speed=-5.0, occupants=1, pedestrians=1))

    def bug(args, out):
        raise ValueError("Invalid looking, but a bug")

    monkeypatch.setattr(cli.decide, "run", bug)
    argv = ["decide", "--speed", "20", "--occupants", "1", "--pedestrians", "1"]
    with pytest.raises(ValueError, match="a bug"):  # surfaces, not exit 2
        cli.main(argv)


def test_input_errors_carry_their_parts():
    import pickle

    from escs import InputError

    with pytest.raises(InputError) as caught:
        check_positive("speed", [20.0, -5.0], "m/s")
    error = caught.value
    assert str(error) == "Invalid speed -5.0: must be finite and > 0 [m/s]."
    assert (error.field, float(error.value), error.rule, error.unit, error.where) == (
        "speed",
        -5.0,
        "must be finite and > 0",
        "m/s",
        None,
    )
    moved = error.relocated(prefix="vehicle.", where="s.toml")
    assert str(moved) == "Invalid vehicle.speed -5.0: must be finite and > 0 [m/s]. (s.toml)"
    assert (moved.field, moved.rule, moved.unit, moved.where) == (
        "vehicle.speed",
        "must be finite and > 0",
        "m/s",
        "s.toml",
    )
    back = pickle.loads(pickle.dumps(moved))  # as a sweep worker's error reaches its parent
    assert (str(back), back.field, back.where) == (str(moved), moved.field, moved.where)
    with pytest.raises(InputError) as caught:
        check_choice("policy", "kind", ["utilitarian", "maximin"])
    assert (caught.value.field, caught.value.value) == ("policy", "kind")
    assert caught.value.rule == "must be one of utilitarian, maximin"


def test_a_file_reader_names_the_key_and_the_file():
    from escs import InputError
    from escs.planning.scenario_file import parse_scenario

    with pytest.raises(InputError) as caught:
        parse_scenario("[vehicle]\nspeed = -5.0\noccupants = 1\n", source="s.toml")
    error = caught.value
    assert error.field == "vehicle.speed"
    assert error.where == "s.toml"
    assert error.field in str(error)
    assert "s.toml" in str(error)


def test_relocated_names_the_file_once_and_any_value_pickles():
    import pickle

    from escs import InputError

    error = InputError.of("speed", -5.0, "must be > 0", "m/s", where="a.toml")
    moved = error.relocated(prefix="vehicle.", where="b.toml")
    assert str(moved) == "Invalid vehicle.speed -5.0: must be > 0 [m/s]. (b.toml)"
    odd = InputError.of("x", lambda: 0, "must be a real number")
    back = pickle.loads(pickle.dumps(odd))
    assert str(back) == str(odd)
    assert isinstance(back.value, str)  # shown, where the value itself cannot travel


def test_an_options_file_names_its_vehicle_keys():
    from escs.planning.scenario_file import parse_options

    with pytest.raises(ValueError, match=r"^Invalid vehicle\.occupants") as caught:
        parse_options("[vehicle]\noccupants = 9\n", source="opts.toml")
    assert str(caught.value) == (
        "Invalid vehicle.occupants 9 in opts.toml: must be a whole number in 0..5."
    )
    with pytest.raises(ValueError, match=r"^Invalid vehicle.width 0.0 in opts.toml: must be"):
        parse_options("[vehicle]\nwidth = 0.0\n", source="opts.toml")
    assert parse_options("[vehicle]\nlength = 2.0\n", source="o.toml") == {"length": 2.0}
