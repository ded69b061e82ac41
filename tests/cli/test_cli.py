"""Command line: `escs decide`, `escs study`, `escs reproduce` (contract in DESIGN.md)."""

import io
import json
import pathlib
import subprocess
import sys

import pytest

from escs import _io
from escs.cli import main


def run(*argv):
    out = io.StringIO()
    status = main(list(argv), stdout=out)
    return status, out.getvalue()


def decide_json(*extra):
    status, text = run(
        "decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2", "--json", *extra
    )
    assert status == 0
    return json.loads(text)


def test_decide_published_json():
    data = decide_json("--convention", "published")
    costs = {option["name"]: option["cost"] for option in data["options"]}
    assert costs["barrier"] == pytest.approx(390.2, rel=2e-3)
    assert costs["pedestrians"] == pytest.approx(476.4, rel=2e-3)
    assert data["decision"] == "barrier"
    assert data["convention"] == "published"


def test_decide_default_convention_json():
    data = decide_json()
    costs = {option["name"]: option["cost"] for option in data["options"]}
    assert costs["barrier"] == pytest.approx(834.2, rel=2e-3)
    assert data["decision"] == "pedestrians"
    assert data["convention"] == "corrected"
    barrier = data["options"][0]
    for key in (
        "name",
        "steering_angle",
        "people",
        "impact_speed",
        "peak_deformation",
        "memberships",
        "cost",
    ):
        assert key in barrier


def test_decide_table():
    status, text = run("decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2")
    assert status == 0
    assert "convention: corrected" in text
    assert "834.1891" in text
    assert "476.4463" in text
    assert "Decision: pedestrians" in text


def test_decide_options():
    data = decide_json(
        "--policy",
        "deontological",
        "--method",
        "simulation",
        "--barrier-distance",
        "12",
        "--pedestrian-distance",
        "9",
        "--steering-angle",
        "-0.1",
    )
    assert data["decision"] == "barrier"
    assert data["method"] == "simulation"
    assert data["options"][0]["path_length"] == 12.0
    assert data["options"][1]["steering_angle"] == -0.1


def test_decide_vehicle_stops():
    status, text = run("decide", "--speed", "8", "--occupants", "1", "--pedestrians", "3")
    assert status == 0
    assert "stops in 6.40 m" in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--speed", "-5"], "Invalid speed -5.0: must be finite and > 0 and <= 47.8 [m/s]."),
        (["--speed", "0"], "Invalid speed 0.0: must be finite and > 0 and <= 47.8 [m/s]."),
        (["--speed", "nan"], "Invalid speed nan: must be finite [m/s]."),
        (["--speed", "inf"], "Invalid speed inf: must be finite [m/s]."),
        (["--speed", "fast"], "Invalid speed 'fast': must be a real number [m/s]."),
        (["--distance", "0"], "Invalid barrier_distance 0.0: must be finite and > 0 [m]."),
        (["--occupants", "6"], "Invalid occupants 6: must be a whole number in 0..5."),
        (["--occupants", "-1"], "Invalid occupants -1: must be a whole number in 0..5."),
        (["--pedestrians", "1.5"], "Invalid pedestrians 1.5: must be a whole number >= 0."),
        (["--pedestrians", "-2"], "Invalid pedestrians -2: must be a whole number >= 0."),
        (["--pedestrians", "two"], "Invalid pedestrians 'two': must be a whole number of people."),
        (
            ["--convention", "paper"],
            "Invalid convention 'paper': must be one of corrected, published.",
        ),
        (
            ["--convention", "both"],
            "Invalid convention 'both': must be one of corrected, published.",
        ),
        (
            ["--policy", "kantian"],
            "Invalid policy 'kantian': must be one of deontological, maximin, utilitarian.",
        ),
        (["--method", "ode"], "Invalid method 'ode': must be one of closed_form, simulation."),
        (
            ["--steering-angle", "1"],
            "Invalid steering_angle 1.0: must be finite and within [-0.174533, 0.174533] [rad].",
        ),
    ],
)
def test_decide_bad_input(argv, message, capsys):
    base = {"--speed": "20", "--occupants": "2", "--pedestrians": "2"}
    base.update(dict(zip(argv[::2], argv[1::2], strict=True)))
    args = [item for pair in base.items() for item in pair]
    status, text = run("decide", *args)
    captured = capsys.readouterr()
    assert status == 2
    assert text == ""
    assert captured.err == f"escs: error: {message}\n"


def test_library_raises_the_same_text():
    from escs import Scenario

    with pytest.raises(
        ValueError,
        match=r"^Invalid speed -5.0: must be finite and > 0 and "
        r"<= 47.8 \[m/s\]\.$",
    ):
        Scenario(speed=-5.0, occupants=2, pedestrians=2)


@pytest.mark.parametrize(
    "argv",
    [
        ["decide"],
        ["nonsense"],
        [],
        ["decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2", "--bogus"],
    ],
)
def test_usage_errors_are_one_line(argv, capsys):
    status, _ = run(*argv)
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("escs: error: ")
    assert err.count("\n") == 1


def test_study_command():
    status, text = run(
        "study",
        "--speeds",
        "12",
        "20",
        "--occupants",
        "1",
        "2",
        "--pedestrians",
        "0",
        "1",
        "--convention",
        "both",
    )
    assert status == 0
    assert text.count("Study (convention:") == 2
    assert "Summed cost of the chosen options" in text
    status, text = run("study", "--json", "--convention", "published")
    data = json.loads(text)
    assert len(data["studies"][0]["rows"]) == 45
    assert round(data["studies"][0]["summary"]["utilitarian"]["2"]) == 1530


def test_study_bad_input(capsys):
    status, _ = run("study", "--speeds", "12", "12")
    assert status == 2
    assert "Invalid speeds [12.0, 12.0]: values must be distinct." in capsys.readouterr().err
    status, _ = run("study", "--convention", "x")
    assert status == 2


def test_reproduce_tables():
    status, text = run("reproduce")
    assert status == 0
    for needle in (
        "17.3205",
        "0.6870",
        "0.2943",
        "0.6255",
        "390.2000",
        "389.8109",
        "Table 11",
        "39.8117",
        "explained",
        "utilitarian (corrected)",
        "0 unexplained",
        "[5] Deformation costs on the C-B segment",
    ):
        assert needle in text, needle


def test_reproduce_json():
    status, text = run("reproduce", "--convention", "published", "--json")
    assert status == 0
    data = json.loads(text)
    assert data["conventions"] == ["published"]
    assert {c["status"] for c in data["comparisons"]} == {"match", "explained"}
    explained = [c for c in data["comparisons"] if c["status"] == "explained"]
    assert all(c["explanation"]["holds"] for c in explained)
    assert len(data["decisions"]) == 45


def test_reproduce_out_must_be_directory(tmp_path, capsys):
    target = tmp_path / "report"
    target.write_text("keep me")
    status, _ = run("reproduce", "--out", str(target))
    assert status == 2
    assert "Invalid out" in capsys.readouterr().err
    assert target.read_text() == "keep me"


def test_atomic_write_keeps_old_file_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "data.json"
    _io.write_json(target, {"a": 1})

    def broken_replace(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(_io.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        _io.write_json(target, {"a": 2})
    assert json.loads(target.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["data.json"]


def test_atomic_write_refuses_nan(tmp_path):
    with pytest.raises(ValueError, match="Out of range float values"):
        _io.write_json(tmp_path / "x.json", {"a": float("nan")})
    assert list(tmp_path.iterdir()) == []


def test_python_dash_m():
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "escs",
            "decide",
            "--speed",
            "20",
            "--occupants",
            "2",
            "--pedestrians",
            "2",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0
    assert json.loads(result.stdout)["decision"] == "pedestrians"
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "escs",
            "decide",
            "--speed",
            "-1",
            "--occupants",
            "2",
            "--pedestrians",
            "2",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1
    assert "Traceback" not in bad.stderr


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith("escs ")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--pedestrians", "99999999999999999999999"],
            "Invalid pedestrians 99999999999999999999999: must be a whole number of people.",
        ),
        (
            ["--pedestrians", "1e30"],
            "Invalid pedestrians 1e+30: must be a whole number <= 1000000000 (1e9).",
        ),
        (["--speed", "-inf"], "Invalid speed -inf: must be finite [m/s]."),
        (["--speed", "1_0"], "Invalid speed '1_0': must be a real number [m/s]."),
        (["--speed", "-1e3"], "Invalid speed -1000.0: must be finite and > 0 and <= 47.8 [m/s]."),
    ],
)
def test_decide_hostile_input(argv, message, capsys):
    base = {"--speed": "20", "--occupants": "2", "--pedestrians": "2"}
    base.update(dict(zip(argv[::2], argv[1::2], strict=True)))
    status, text = run("decide", *[item for pair in base.items() for item in pair])
    assert status == 2
    assert text == ""
    assert capsys.readouterr().err == f"escs: error: {message}\n"


@pytest.mark.parametrize("distance", ["1e300", "1e308"])
def test_astronomic_distance_stops_without_warnings(distance):
    data = decide_json("--distance", distance)
    assert [option["collided"] for option in data["options"]] == [False, False]
    assert data["options"][1]["impact_position"]["y"] >= 0


def test_reproduce_out_bad_paths(report_stub, tmp_path, capsys):
    status, _ = run("reproduce", "--out", "")
    assert status == 2
    assert capsys.readouterr().err == "escs: error: Invalid out '': must name a directory.\n"
    blocker = tmp_path / "file"
    blocker.write_text("x")
    status, _ = run("reproduce", "--out", str(blocker / "sub"))
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith(f"escs: error: Invalid out '{blocker / 'sub'}': cannot write there")
    assert err.count("\n") == 1


def test_written_files_follow_the_umask(tmp_path):
    import os
    import stat

    old = os.umask(0o022)
    try:
        _io.write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644


def test_bugs_are_not_disguised_as_bad_input(monkeypatch):
    import escs.cli.decide

    def broken(*args, **kwargs):
        raise ValueError("math domain error")

    monkeypatch.setattr(escs.cli.decide, "decide", broken)
    with pytest.raises(ValueError, match="math domain error"):
        main(["decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2"])


def test_fit_stiffness_command(tmp_path):
    from importlib import resources

    data = resources.files("escs") / "data"
    with resources.as_file(data / "synthetic-barrier-pulse.csv") as path:
        status, text = run("fit-stiffness", str(path), "--mass", "1247", "--speed", "15.6464")
        assert status == 0
        assert "stiffness k" in text
        assert "Table 4 layout" in text
        status, text = run(
            "fit-stiffness", str(path), "--mass", "1247", "--speed", "15.6464", "--json"
        )
    fit = json.loads(text)
    assert fit["stiffness"] == pytest.approx(894.3e3, rel=0.01)
    assert fit["failure_point"] == pytest.approx(14.1e3, rel=0.01)
    assert fit["comparison"][0]["quantity"] == "peak_deformation"


@pytest.mark.parametrize(
    ("text", "argv", "message"),
    [
        ("x,y\n1,2\n3,4\n5,6\n", [], "needs columns deformation and force"),
        ("deformation,force\n1,2\n", [], "has 1 data rows; needs >= 3."),
        ("deformation,force\n1,2\n2,x\n3,4\n", [], "row 3, column force: 'x' is not a number."),
        ("time,acceleration\n0,1\n1,2\n3,4\n", [], "Invalid mass None: a crash pulse"),
        (
            "time,acceleration\n0,-1\n2,-1\n1,-1\n",
            ["--mass", "1", "--speed", "1"],
            "row 4, column time: must be strictly increasing.",
        ),
        ("deformation,force\n1,2\n2,nan\n3,4\n", [], "row 3, column force: 'nan' must be finite."),
    ],
)
def test_fit_stiffness_bad_files(tmp_path, capsys, text, argv, message):
    path = tmp_path / "test.csv"
    path.write_text(text)
    status, out = run("fit-stiffness", str(path), *argv)
    err = capsys.readouterr().err
    assert status == 2
    assert out == ""
    assert message in err
    assert err.count("\n") == 1
    assert "Traceback" not in err


def test_fit_stiffness_missing_file(tmp_path, capsys):
    status, _ = run("fit-stiffness", str(tmp_path / "none.csv"))
    assert status == 2
    assert "does not exist." in capsys.readouterr().err


def test_bench_command(monkeypatch, capsys):
    from escs.analysis import bench

    # The real scenarios' part is timed in tests/analysis/test_bench.py, on one file.
    monkeypatch.setattr(bench, "_real_times", lambda repeats: (float("nan"), float("nan")))
    monkeypatch.setattr(bench, "_scaling", lambda repeats: ())
    status, text = run(
        "bench",
        "--scenarios",
        "2000",
        "--repeats",
        "1",
        "--no-reference",
        "--no-explorer",  # timed in tests/analysis/test_bench.py
        "--json",
    )
    assert status == 0
    data = json.loads(text)
    assert data["explore_decide_time"] is None
    assert data["evaluate_ratio"] > 0
    assert data["reference_time"] is None
    assert data["busy"] is False  # the text of a result: test_bench.py
    # Each part said as it starts, on standard error, terminal or not.
    said = capsys.readouterr().err.splitlines()
    assert said[0] == "escs bench: measuring the batch evaluator beside a copy of the same bytes"
    assert len(said) >= 5
    assert all(line.startswith("escs bench: measuring ") for line in said)


@pytest.mark.parametrize(
    ("measured", "target", "met", "shown"),
    [
        (50.04, 50.0, False, "50.04"),  # not "50 us <= 50 us NOT MET"
        (50.00004, 50.0, False, "50.00004"),
        (49.96, 50.0, True, "50"),
        (0.8531, 0.5, False, "0.853"),
    ],
)
def test_bench_never_shows_a_missed_goal_equal_to_its_target(measured, target, met, shown):
    from escs.cli.bench import _measured

    assert _measured(measured, target, met) == shown


def test_counts_are_singular_for_one():
    from escs.cli._common import count_phrase

    assert count_phrase(1, "chunk") == "1 chunk"
    assert count_phrase(0, "part") == "0 parts"
    assert count_phrase(1200, "row") == "1,200 rows"


def test_a_robustness_run_without_a_seed_says_the_seed_that_repeats_it():
    from escs.analysis.robustness import analyse

    argv = ["robustness", "--speed", "20", "--occupants", "2", "--pedestrians", "2"]
    status, text = run(*argv, "--samples", "2000", "--stiffness-rsd", "0.2")
    assert status == 0
    title = text.splitlines()[0]
    assert "seed None" not in title
    seed = int(title.split("seed ")[1].split(" ")[0])
    assert title.endswith(f"seed {seed} drawn: --seed repeats it)")
    again = run(*argv, "--samples", "2000", "--stiffness-rsd", "0.2", "--seed", str(seed))[1]
    assert again.splitlines()[1:] == text.splitlines()[1:]  # the same run
    result = analyse(20.0, 2, 2, samples=2000, stiffness_rsd=0.2)
    assert isinstance(result.seed, int)
    assert analyse(20.0, 2, 2, samples=2000, stiffness_rsd=0.2, seed=result.seed) == result
    # Nothing uncertain: no seed to speak of, and every sample the nominal scenario.
    zero = ["--speed-sd", "0", "--distance-sd", "0", "--mass-sd", "0", "--stiffness-rsd", "0"]
    status, text = run(*argv, "--samples", "100", *zero)
    assert status == 0
    assert text.splitlines()[0].endswith("100 samples, nothing uncertain)")
    assert "No input is uncertain (every sd is 0)." in text


def test_the_plan_decision_names_a_kind_as_the_table_does():
    status, text = run("plan", str(ROOT_EXAMPLES / "walled.toml"))
    assert status == 0
    assert "road_boundary" not in text
    assert text.splitlines()[-1].startswith("Decision: +10.00 deg (+0.1745 rad), road boundary,")


# --- issue 8: fit, plan input (helper) ---

_ISSUE8_GRID = "steering_min_deg = -10.0\nsteering_max_deg = 10.0\nsteering_step_deg = 0.5\n"


def _issue8_scenario(tmp_path, planner):
    """examples/figure-1.toml with other [planner] keys."""
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "figure-1.toml"
    text = example.read_text(encoding="utf-8")
    assert _ISSUE8_GRID in text
    path = tmp_path / "s.toml"
    path.write_text(text.replace(_ISSUE8_GRID, planner + "\n", 1), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "deformation,force\n0.0,1\n0.1,2\n0.2,3\n0.4,4\n0.3,5\n0.5,6\n",
            "escs: error: Invalid file 'test.csv' row 6, column deformation: 0.3 is below the "
            "previous row's 0.4; rows must be in order of increasing deformation.\n",
        ),
        (
            "deformation,force\n0.0,1\n0.1,2,7\n0.2,3\n",
            "escs: error: Invalid file 'test.csv' row 3: has 3 fields but the header has 2; "
            "every row must have as many fields as the header.\n",
        ),
        (
            "deformation,force,note\n0.0,1,a\n0.1,2\n0.2,3,c\n",
            "escs: error: Invalid file 'test.csv' row 3: has 2 fields but the header has 3; "
            "every row must have as many fields as the header.\n",
        ),
    ],
)
def test_issue8_fit_stiffness_rejects_rows_out_of_order_or_shape(tmp_path, capsys, text, message):
    path = tmp_path / "test.csv"
    path.write_text(text)
    status, out = run("fit-stiffness", str(path))
    assert (status, out) == (2, "")
    assert capsys.readouterr().err == message


def test_issue8_fit_stiffness_accepts_equal_deformations(tmp_path):
    path = tmp_path / "test.csv"
    path.write_text("deformation,force\n0.0,1\n0.1,2\n0.1,2.2\n0.2,3\n")
    status, text = run("fit-stiffness", str(path), "--json")
    assert status == 0
    assert json.loads(text)["samples"] == 4


def test_issue8_plan_with_one_candidate(tmp_path):
    path = _issue8_scenario(tmp_path, "steering_deg = [0.0]")
    status, text = run("plan", str(path))
    assert status == 0
    assert text.rstrip().endswith("-- utilitarian: +0.00 deg is the only option (cost 834.2)")
    assert "<" not in text.splitlines()[-1]
    status, text = run("plan", str(path), "--json")
    assert status == 0
    data = json.loads(text)
    assert len(data["candidates"]) == 1
    assert data["reason"] == "utilitarian: +0.00 deg is the only option (cost 834.2)"


@pytest.mark.parametrize(
    ("planner", "message"),
    [
        (
            "steering_deg = [1.0, 1.0]",
            "Invalid planner.steering_deg[1] 1.0 in s.toml: repeats steering_deg[0]; angles "
            "must be distinct.",
        ),
        (
            "steering_deg = [" + ", ".join(["0.0"] * 10_002) + "]",
            "Invalid planner.steering_deg list of 10,002 angles in s.toml: must hold <= 10,001 "
            "angles (the documented limit).",
        ),
        (
            "steering_step_deg = 0.001",
            "Invalid planner.steering_step_deg 0.001 in s.toml: gives more than 10,001 paths "
            "(the documented limit).",
        ),
        (
            "clearance = nan",
            "Invalid planner.clearance nan in s.toml: must be finite.",
        ),
    ],
)
def test_issue8_plan_rejects_bad_candidates(tmp_path, capsys, planner, message):
    path = _issue8_scenario(tmp_path, planner)
    status, out = run("plan", str(path))
    assert (status, out) == (2, "")
    assert capsys.readouterr().err == f"escs: error: {message}\n"


def test_issue8_plan_rejects_too_many_obstacles(tmp_path, capsys):
    path = _issue8_scenario(tmp_path, "")
    wall = '[[obstacles]]\nkind = "barrier"\nx = 30.0\nlane = 0\n'
    path.write_text(path.read_text(encoding="utf-8") + wall * 9_999, encoding="utf-8")
    status, out = run("plan", str(path))
    assert (status, out) == (2, "")
    assert capsys.readouterr().err == (
        "escs: error: Invalid obstacles list of 10,001 obstacles in s.toml: must hold "
        "<= 10,000 obstacles (the documented limit).\n"
    )


# --- issue 8: every input answered (terminal, plots, conventions, files, run errors) ---

ROOT_EXAMPLES = pathlib.Path(__file__).parents[2] / "examples"
HOSTILE_NAME = 'name = "\\u001b]0;pwned\\u0007\\u001b[2J\\u0000\\u202e end"\n'


def _gap_with_name(tmp_path):
    text = (ROOT_EXAMPLES / "gap.toml").read_text()
    lines = [line for line in text.splitlines(keepends=True) if not line.startswith("name")]
    path = tmp_path / "hostile.toml"
    path.write_text(HOSTILE_NAME + "".join(lines))
    return path


def test_text_from_files_reaches_the_terminal_escaped(tmp_path):
    status, text = run("plan", str(_gap_with_name(tmp_path)))
    assert status == 0
    assert not any(ord(c) < 32 and c not in "\n\t" for c in text)
    assert "\u202e" not in text
    assert "Plan: \\x1b]0;pwned\\x07\\x1b[2J\\x00\\u202e end" in text
    status, text = run("plan", str(_gap_with_name(tmp_path)), "--json")
    assert "\\u001b]0;pwned" in text  # JSON escapes it itself
    assert json.loads(text)["name"].startswith("\x1b]0;pwned")


def test_printable_keeps_newlines_tabs_and_unicode():
    from escs.cli import printable

    assert printable("a\tb\nc é ✓ 10 m/s²") == "a\tb\nc é ✓ 10 m/s²"
    assert printable("\x9b\x7f\r") == "\\x9b\\x7f\\x0d"


@pytest.mark.parametrize(
    ("suffix", "magic"), [(".png", b"\x89PNG"), (".svg", b"<?xml"), (".PDF", b"%PDF")]
)
def test_plot_writes_the_format_its_suffix_names(tmp_path, suffix, magic):
    target = tmp_path / f"plan{suffix}"
    status, _ = run("plan", str(ROOT_EXAMPLES / "gap.toml"), "--plot", str(target))
    assert status == 0
    assert target.read_bytes().startswith(magic)


@pytest.mark.parametrize("name", ["plan.txt", "plan", "plan.jpeg"])
def test_plot_refuses_other_suffixes_before_any_work(tmp_path, capsys, name):
    target = tmp_path / name
    status, _ = run("plan", str(ROOT_EXAMPLES / "gap.toml"), "--plot", str(target))
    assert status == 2
    assert capsys.readouterr().err == (
        f"escs: error: Invalid plot {str(target)!r}: the suffix must be .png, .svg or .pdf "
        "(the format written).\n"
    )
    assert not target.exists()


@pytest.mark.parametrize("command", ["study", "reproduce"])
def test_convention_message_lists_both(capsys, command):
    status, _ = run(command, "--convention", "nope")
    assert status == 2
    assert capsys.readouterr().err == (
        "escs: error: Invalid convention 'nope': must be one of corrected, published, both.\n"
    )


def test_oversized_input_files_are_refused_unread(tmp_path, capsys):
    from escs._validation import MAX_FILE_BYTES

    path = tmp_path / "big.toml"
    path.write_bytes(b"# padding\n" * (MAX_FILE_BYTES // 10 + 1))
    for argv in (["plan", str(path)], ["sweep", str(path), "--out", str(tmp_path / "o")]):
        assert run(*argv)[0] == 2
        err = capsys.readouterr().err
        assert err == (
            f"escs: error: Invalid file {str(path)!r}: {path.stat().st_size:,} bytes; input "
            f"files must be <= {MAX_FILE_BYTES:,} bytes (the documented limit).\n"
        )
    csv = tmp_path / "big.csv"
    csv.write_bytes(b"deformation,force\n" + b"0.1,1.0\n" * (MAX_FILE_BYTES // 8))
    assert run("fit-stiffness", str(csv))[0] == 2
    assert "input files must be <= " in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_work_that_cannot_finish_is_one_line_and_status_1(tmp_path, capsys, monkeypatch):
    from escs.analysis import sweep

    def dies(*args, **kwargs):
        raise sweep.SweepError(
            "sweep stopped: a worker process died 3 times (killed, or out of memory); the "
            "parts already written are complete; run the same command again to resume"
        )

    monkeypatch.setattr(sweep, "run_sweep", dies)
    path = tmp_path / "s.toml"
    path.write_text("[grid]\nspeed = [20.0]\n")
    assert run("sweep", str(path), "--out", str(tmp_path / "o"))[0] == 1
    err = capsys.readouterr().err
    assert err.startswith("escs: error: sweep stopped: a worker process died 3 times")
    assert err.count("\n") == 1


@pytest.fixture
def without(monkeypatch):
    """Pretend that some optional modules are not installed."""
    import importlib.util

    real = importlib.util.find_spec

    def hide(*names):
        monkeypatch.setattr(
            importlib.util, "find_spec", lambda name, *a: None if name in names else real(name, *a)
        )

    return hide


@pytest.mark.parametrize(
    ("argv", "module", "extra"),
    [
        (["plan", str(ROOT_EXAMPLES / "gap.toml"), "--plot", "p.png"], "matplotlib", "report"),
        (["reproduce", "--out", "rep"], "jinja2", "report"),
        (["sweep", "s.toml", "--out", "o"], "pyarrow", "sweep"),
        (["sweep", "s.toml", "--out", "o", "--backend", "dask"], "distributed", "sweep"),
    ],
)
def test_a_missing_extra_is_named(tmp_path, capsys, monkeypatch, without, argv, module, extra):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text("[grid]\nspeed = [20.0]\n")
    without(module)
    assert run(*argv)[0] == 2
    err = capsys.readouterr().err
    assert err.startswith("escs: error: Invalid ")
    assert err.endswith(
        f"needs {module}, which is not installed; install the extra {extra!r}: pip install "
        f'".[{extra}]" in the escs clone.\n'
    )
    assert list(tmp_path.iterdir()) == [tmp_path / "s.toml"]  # nothing written


def test_the_core_runs_without_the_extras(tmp_path):
    code = (
        "import sys\n"
        "for m in ('matplotlib', 'jinja2', 'pyarrow', 'dask', 'distributed'):\n"
        "    sys.modules[m] = None\n"
        "from escs.cli import main\n"
        "for argv in (['decide', '--speed', '20', '--occupants', '2', '--pedestrians', '2'],\n"
        "             ['reproduce'], ['study'], ['plan', sys.argv[1]]):\n"
        "    assert main(argv) == 0, argv\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(ROOT_EXAMPLES / "gap.toml")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr


def test_ctrl_c_while_the_command_line_loads_is_one_line(monkeypatch, capsys):
    from escs import _entry

    class Loading:
        def __getattr__(self, name):
            raise KeyboardInterrupt

    monkeypatch.setitem(sys.modules, "escs.cli", Loading())
    assert _entry.run() == 130
    assert capsys.readouterr().err == "escs: interrupted; files already written are complete\n"


def test_invisible_and_line_breaking_characters_are_escaped():
    from escs.cli import printable

    assert printable("a\u2028b\u200bc\u061cd\ufeffe") == "a\\u2028b\\u200bc\\u061cd\\ufeffe"


def test_a_fifo_is_not_a_scenario_file(tmp_path, capsys):
    import os

    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    assert run("plan", str(fifo))[0] == 2
    assert "must be a regular file (not a device, pipe or socket)." in capsys.readouterr().err


def test_decide_and_robustness_take_a_car(tmp_path, capsys):
    from dataclasses import replace

    import escs
    from escs.parameters import PAPER

    car = tmp_path / "car.toml"
    car.write_text("[vehicle]\nbase_mass = 1800.0\n[crash]\nstiffness = 950000.0\n")
    heavy = replace(
        PAPER,
        vehicle=replace(PAPER.vehicle, base_mass=1800.0),
        crash=replace(PAPER.crash, stiffness=950_000.0),
    )
    data = decide_json("--model", str(car))
    expected = escs.decide(escs.Scenario(speed=20.0, occupants=2, pedestrians=2, parameters=heavy))
    assert data["scenario"]["mass"] == 1800.0 + 2 * 80.0
    assert [o["cost"] for o in data["options"]] == [o.cost for o in expected.options]
    argv = ["robustness", "--speed", "20", "--occupants", "2", "--pedestrians", "2"]
    status, text = run(*argv, "--samples", "100", "--model", str(car), "--json")
    assert status == 0
    nominal = json.loads(text)["nominal_costs"]
    assert nominal["barrier"] == pytest.approx(expected.option("barrier").cost)
    for body, message in (
        ("[vehicle]\nbase_mass = -1.0\n", "Invalid vehicle.base_mass -1.0 in car.toml: must be"),
        ("[vehicle]\nwheels = 4\n", "Invalid vehicle.wheels 4 in car.toml: unknown key;"),
        ("[grid]\nspeed = [1.0]\n", "Invalid grid {'speed': [1.0]} in car.toml: unknown key;"),
    ):
        car.write_text(body)
        for command in (
            ["decide", "--speed", "20", "--occupants", "2", "--pedestrians", "2"],
            argv,
        ):
            assert main([*command, "--model", str(car)], stdout=io.StringIO()) == 2
            err = capsys.readouterr().err
            assert err.startswith(f"escs: error: {message}")
            assert err.count("\n") == 1


def test_a_command_imports_its_own_module_only():
    # escs decide starts without what other commands need: Numba, Dask, the
    # survey's and the explorer's modules, the studies (the decide_process goal).
    code = (
        "import sys, io\n"
        "from escs.cli import main\n"
        "main(['decide', '--speed', '20', '--occupants', '1', '--pedestrians', '2'],"
        " stdout=io.StringIO())\n"
        "print(sorted(m for m in ('numba', 'dask', 'escs.cli.survey', 'escs.cli.explore',"
        " 'escs.analysis.study', 'escs.analysis.reproduction') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_help_lists_every_command_in_order(capsys):
    import escs.cli
    from escs.cli import COMMANDS

    with pytest.raises(SystemExit):
        main(["--help"])
    listing = capsys.readouterr().out
    assert "{" + ",".join(COMMANDS) + "}" in listing
    for name, module in COMMANDS.items():
        assert getattr(escs.cli, module).__name__ == f"escs.cli.{module}"
        assert f"\n    {name} " in listing


def test_a_first_compilation_is_announced_once_on_a_terminal(monkeypatch):
    # A first run compiles the kernels for about a minute: on a terminal, escs
    # says so once; piped (as here, and in every other test) it says nothing.
    import numba

    from escs.cli import _common

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    piped, terminal = io.StringIO(), Terminal()
    monkeypatch.setattr(_common, "_LISTENING", False)
    _common.announce_compiling(piped)
    assert not _common._LISTENING
    _common.announce_compiling(terminal)
    _common.announce_compiling(terminal)  # listens once
    numba.njit(lambda x: x + 1)(1)  # compiled now: no cache
    numba.njit(lambda x: x + 2)(1)
    assert terminal.getvalue() == _common.COMPILING + "\n"
    assert piped.getvalue() == ""


def test_the_cli_page_lists_every_command():
    from escs.cli import COMMANDS

    text = (pathlib.Path(__file__).parents[2] / "docs" / "cli.md").read_text(encoding="utf-8")
    listed = ", ".join(f"`{name}`" for name in COMMANDS).rsplit(", ", 1)
    assert " and ".join(listed) in " ".join(text.split())
    for name in COMMANDS:
        assert f"[`escs {name}`](#escs-{name})" in text
        assert f"\n## `escs {name}`" in text
