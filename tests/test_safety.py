"""Nothing outside our own files is ever touched (issue 17), tested as root as CI runs.

Every writer refuses a target that exists and is not a regular file with one link (a
symbolic link, a device, a FIFO, a hard link), and never writes through a linked folder.
"""

import errno
import io
import json
import os
import stat
from pathlib import Path

import pytest

from escs._io import check_targets, remove_own, write_bytes, write_text
from escs._validation import InputError
from escs.cli import main

CROSSING = Path(__file__).resolve().parents[1] / "examples" / "commonroad"
COMMONROAD = sorted(CROSSING.glob("*.xml"))[0]


def _device(path: Path) -> Path:
    """A character device like /dev/null (1, 3), made where a test owns the folder."""
    os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    return path


def _odd_targets(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    """One of each kind of target no writer may replace, with what the message says."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    link = tmp_path / "link.out"
    link.symlink_to(victim)
    fifo = tmp_path / "fifo.out"
    os.mkfifo(fifo)
    hard = tmp_path / "hard.out"
    os.link(victim, hard)
    folder = tmp_path / "folder.out"
    folder.mkdir()
    targets = {
        "symlink": (link, "a symbolic link"),
        "fifo": (fifo, "a FIFO"),
        "hard link": (hard, "a file with 2 hard links"),
        "directory": (folder, "a directory"),
    }
    if os.geteuid() == 0:  # mknod needs root; CI runs as root
        targets["device"] = (_device(tmp_path / "null.out"), "a character device")
    return targets


def _unchanged(tmp_path: Path, target: Path, kind: str) -> None:
    assert (tmp_path / "victim.txt").read_text() == "precious"
    mode = os.lstat(target).st_mode
    expected = {
        "symlink": stat.S_ISLNK,
        "fifo": stat.S_ISFIFO,
        "hard link": stat.S_ISREG,
        "directory": stat.S_ISDIR,
        "device": stat.S_ISCHR,
    }[kind]
    assert expected(mode)
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("kind", ["symlink", "fifo", "hard link", "directory", "device"])
def test_write_bytes_refuses_what_is_not_a_regular_file_of_its_own(tmp_path, kind):
    targets = _odd_targets(tmp_path)
    if kind not in targets:
        pytest.skip("making a device needs root")
    target, what = targets[kind]
    with pytest.raises(InputError, match=rf"^Invalid out '.*': is {what}; escs writes only"):
        write_bytes(target, b"new")
    _unchanged(tmp_path, target, kind)
    with pytest.raises(InputError, match=rf"is {what}"):
        check_targets(tmp_path, [target.name])


def test_write_bytes_replaces_a_regular_file_with_the_umask(tmp_path):
    target = tmp_path / "a" / "b.txt"
    write_text(target, "old")
    previous = os.umask(0o027)
    try:
        write_text(target, "new", root=tmp_path)
    finally:
        os.umask(previous)
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in target.parent.iterdir()) == ["b.txt"]


def test_no_write_through_a_linked_folder(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / "figures").symlink_to(elsewhere)
    with pytest.raises(InputError, match=r"figures': is a symbolic link, not a folder of its own"):
        write_bytes(out / "figures" / "a.png", b"x", root=out)
    with pytest.raises(InputError, match=r"is a symbolic link, not a folder of its own"):
        check_targets(out, [], folders=["figures"])
    with pytest.raises(InputError, match=r"must lie inside"):
        write_bytes(tmp_path / "x.png", b"x", root=out)
    assert list(elsewhere.iterdir()) == []


def test_remove_own_removes_only_regular_files_inside(tmp_path):
    outside = tmp_path / "outside.png"
    outside.write_text("keep")
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "link.png").symlink_to(outside)
    os.link(outside, out / "figures" / "hard.png")
    (out / "figures" / "mine.png").write_text("stale")
    assert not remove_own(out, "figures/link.png")
    assert not remove_own(out, "figures/hard.png")
    assert not remove_own(out, "figures/missing.png")
    assert remove_own(out, "figures/mine.png")
    assert outside.read_text() == "keep"
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["hard.png", "link.png"]


# --- the commands -----------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["symlink", "fifo", "hard link", "device"])
def test_write_solution_and_plot_never_replace_odd_files(tmp_path, capsys, kind):
    targets = _odd_targets(tmp_path)
    if kind not in targets:
        pytest.skip("making a device needs root")
    target, what = targets[kind]
    argv = ["plan", str(COMMONROAD), "--write-solution", str(target)]
    assert main(argv, stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"escs: error: Invalid write-solution {str(target)!r}: is {what}")
    assert err.count("\n") == 1
    _unchanged(tmp_path, target, kind)
    plot = target.with_name(target.name + ".png")
    target.rename(plot)
    assert main(["plan", str(COMMONROAD), "--plot", str(plot)], stdout=io.StringIO()) == 2
    assert capsys.readouterr().err.startswith(
        f"escs: error: Invalid plot {str(plot)!r}: is {what}"
    )
    plot.rename(target)
    _unchanged(tmp_path, target, kind)


def test_reproduce_refuses_linked_report_folders_before_any_work(tmp_path, capsys):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    for name in ("a.png", "b.csv"):
        (elsewhere / name).write_text("theirs")
    out = tmp_path / "out"
    out.mkdir()
    (out / "figures").symlink_to(elsewhere)
    (out / "tables").symlink_to(elsewhere)
    (out / "manifest.json").write_text(
        json.dumps(
            {"generator": "escs reproduce --out", "files": ["figures/a.png", "tables/b.csv"]}
        )
    )
    assert main(["reproduce", "--out", str(out)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert "figures': is a symbolic link, not a folder of its own" in err
    assert err.count("\n") == 1
    assert sorted(p.name for p in elsewhere.iterdir()) == ["a.png", "b.csv"]
    assert all((elsewhere / n).read_text() == "theirs" for n in ("a.png", "b.csv"))
    assert sorted(p.name for p in out.iterdir()) == ["figures", "manifest.json", "tables"]


def test_a_stale_report_file_that_links_out_is_left_alone(report_stub, tmp_path):
    from escs.viz.report import write_report

    outside = tmp_path / "outside.png"
    outside.write_text("theirs")
    out = tmp_path / "out"
    write_report(out)
    (out / "figures" / "figure-99-old.png").symlink_to(outside)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["files"].append("figures/figure-99-old.png")
    (out / "manifest.json").write_text(json.dumps(manifest))
    write_report(out)
    assert outside.read_text() == "theirs"
    assert (out / "figures" / "figure-99-old.png").is_symlink()


@pytest.mark.parametrize("name", ["report.html", "manifest.json", "reproduction.json"])
def test_reproduce_refuses_an_odd_report_file_before_any_work(tmp_path, capsys, name):
    out = tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / name)
    assert main(["reproduce", "--out", str(out)], stdout=io.StringIO()) == 2
    assert f"{name}': is a FIFO" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == [name]


# --- the sweep's lock and parts ---------------------------------------------------------

SMALL = """
[grid]
speed = [10.0, 20.0]
distance = [10.0]
occupants = [1]
pedestrians = [2]
conventions = ["corrected"]
policies = ["utilitarian"]
[sweep]
chunk_size = 2
"""  # one pedestrian count: no decision map


def _sweep(tmp_path: Path, out: Path) -> int:
    study = tmp_path / "s.toml"
    study.write_text(SMALL)
    return main(["sweep", str(study), "--out", str(out)], stdout=io.StringIO())


def test_a_hard_linked_lock_is_refused_and_its_target_kept(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    os.link(victim, out / ".escs-sweep.lock")
    assert _sweep(tmp_path, out) == 2
    assert "its .escs-sweep.lock is a hard link" in capsys.readouterr().err
    assert victim.read_text() == "precious"


def test_a_fifo_lock_is_refused_without_blocking(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / ".escs-sweep.lock")
    assert _sweep(tmp_path, out) == 2
    assert "its .escs-sweep.lock is not a regular file" in capsys.readouterr().err


def test_a_full_disk_at_the_lock_is_one_line_and_leaves_no_lock(tmp_path, capsys, monkeypatch):
    from escs.analysis.sweep import store

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store.os, "pwrite", full)
    out = tmp_path / "out"
    assert _sweep(tmp_path, out) == 2
    err = capsys.readouterr().err
    assert "cannot write its .escs-sweep.lock (No space left on device)" in err
    assert err.count("\n") == 1
    assert not (out / ".escs-sweep.lock").exists()


@pytest.mark.parametrize("kind", ["directory", "fifo"])
def test_a_stray_entry_that_is_not_a_file_is_one_line(tmp_path, capsys, kind):
    out = tmp_path / "out"
    assert _sweep(tmp_path, out) == 0
    stray = out / "part-999998.parquet"
    stray.mkdir() if kind == "directory" else os.mkfifo(stray)
    assert _sweep(tmp_path, out) == 2
    assert "its part-999998.parquet is not a regular file" in capsys.readouterr().err
    assert stray.exists()


def test_any_single_bit_flip_of_a_part_is_a_repair(tmp_path):
    from escs.analysis.sweep import check_part, parse_grid

    out = tmp_path / "out"
    assert _sweep(tmp_path, out) == 0
    study = parse_grid(SMALL)
    part = out / "part-000000.parquet"
    original = part.read_bytes()
    step = max(1, len(original) * 8 // 600)  # ~600 of the file's bits, evenly spread
    for bit in range(0, len(original) * 8, step):
        damaged = bytearray(original)
        damaged[bit // 8] ^= 1 << (bit % 8)
        part.write_bytes(bytes(damaged))
        reason = check_part(study, 0, out)  # never raises
        assert reason is None or isinstance(reason, str)
    part.write_bytes(original)
    assert check_part(study, 0, out) is None


def test_an_exception_of_any_kind_while_checking_means_damaged(tmp_path, monkeypatch):
    import pyarrow.parquet as pq

    from escs.analysis.sweep import check_part, parse_grid

    out = tmp_path / "out"
    assert _sweep(tmp_path, out) == 0

    def broken(*args, **kwargs):
        raise UnicodeDecodeError("utf-8", b"\xff", 0, 1, "invalid start byte")

    monkeypatch.setattr(pq, "read_table", broken)
    assert check_part(parse_grid(SMALL), 0, out).startswith("unreadable (")


# --- text from files, odd inputs -------------------------------------------------------

FORGED = """name = "N\\nDecision: forged name\\u00ad"
[vehicle]
speed = 20.0
occupants = 1
[[obstacles]]
kind = "barrier"
label = "wall\\nDecision: FORGED line -- nobody is hurt\\u00ad\\u2060\\U000E0041\\u202e"
x = 10.0
y_min = -5.0
y_max = 5.0
"""


def test_text_from_a_file_cannot_forge_a_line_or_hide_a_character(tmp_path):
    path = tmp_path / "forged.toml"
    path.write_text(FORGED)
    text = io.StringIO()
    assert main(["plan", str(path)], stdout=text) == 0
    lines = text.getvalue().splitlines()
    assert not any(line.startswith("Decision: FORGED") for line in lines)
    assert not any(line.startswith("Decision: forged") for line in lines)
    assert sum(line.startswith("Decision:") for line in lines) == 1
    for mark in ("\u00ad", "\u2060", "\U000e0041", "\u202e"):
        assert mark not in text.getvalue()
    assert "wall\\x0aDecision: FORGED line -- nobody is hurt\\xad\\u2060\\U000e0041\\u202e" in (
        text.getvalue()
    )
    assert lines[0].startswith("Plan: N\\x0aDecision: forged name\\xad  (convention")


def test_printable_escapes_every_invisible_category():
    from escs._validation import printable

    for mark in ("\u00ad", "\u2060", "\u200b", "\U000e0001", "\ue000", "\u2028", "\x85"):
        assert printable(f"a{mark}b") == f"a{printable(mark)}b" != f"a{mark}b"
        assert printable(mark).startswith("\\")
    assert printable("a\nb\tc") == "a\nb\tc"
    assert printable("a\nb\tc", lines=False) == "a\\x0ab\\x09c"
    assert printable("é ✓ m/s² 日本") == "é ✓ m/s² 日本"


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('name = "' + "n" * 257 + '"', r"Invalid name 'nnn.*must be at most 256 characters"),
        (
            None,
            r"Invalid obstacles\[0\]\.label 'lll.*\(259 characters\) in long\.toml: must be at "
            "most 256",
        ),
    ],
)
def test_long_names_and_labels_are_refused(tmp_path, capsys, line, message):
    text = FORGED.replace(FORGED.splitlines()[0], line or 'name = "n"')
    if line is None:
        text = text.replace(text.splitlines()[6], 'label = "' + "l" * 256 + 'l"')
    path = tmp_path / "long.toml"
    path.write_text(text)
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    import re

    assert re.search(message, err)
    assert len(err) < 400  # the value is cut in the message


WALLED = """name = "walled"
[vehicle]
speed = 20.0
occupants = 1
{vehicle}
[road]
lanes = 1
lane_width = {lane}
left = "barrier"
right = "{right}"
[[obstacles]]
kind = "barrier"
x = 10.0
y_min = -1.0
y_max = 1.0
"""


@pytest.mark.parametrize(
    ("vehicle", "lane", "right", "side"),
    [
        ("width = 5.0", 3.5, "barrier", "right"),
        ("", 0.1, "barrier", "right"),
        ("", 1.6, "open", "left"),
    ],
)
def test_a_vehicle_that_starts_across_a_walled_edge_is_refused(
    tmp_path, capsys, vehicle, lane, right, side
):
    path = tmp_path / "walled.toml"
    path.write_text(WALLED.format(vehicle=vehicle, lane=lane, right=right))
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert f"Invalid road.{side}: its {side} edge wall touches the vehicle at the start" in err
    path.write_text(WALLED.format(vehicle="", lane=3.5, right="barrier"))
    assert main(["plan", str(path)], stdout=io.StringIO()) == 0


@pytest.mark.parametrize(
    ("table", "line", "message"),
    [
        (
            "vehicle",
            "width = 1e6",
            r"Invalid vehicle\.width 1000000\.0 in .*: must be .*<= 50 \[m\]",
        ),
        (
            "planner",
            "clearance = 1e308",
            r"Invalid planner\.clearance 1e\+308 in .*: must be .*100\]? \[m\]",
        ),
        (
            "obstacles",
            "heading_deg = 1e9",
            r"Invalid obstacles\[0\]\.heading_deg 1000000000\.0 in .*: must be within "
            r"\+-57,296 \[deg\]",
        ),
    ],
)
def test_absurd_sizes_are_refused_naming_the_field(tmp_path, capsys, table, line, message):
    import re

    text = 'name = "x"\n[vehicle]\nspeed = 20.0\noccupants = 1\n'
    if table == "vehicle":
        text += line + "\n"
    if table == "planner":
        text += f"[planner]\n{line}\n"
    text += '[[obstacles]]\nkind = "car"\nposition = [12.0, 0.0]\n'
    if table == "obstacles":
        text += line + "\n"
    path = tmp_path / "absurd.toml"
    path.write_text(text)
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    assert re.search(message, capsys.readouterr().err)


def test_all_trajectories_of_a_plan_are_bounded_before_the_search():
    from escs import Obstacle, PlanScenario

    poses = tuple((0.01 * i, 100.0, 20.0, 0.0) for i in range(100_000))
    car = Obstacle(kind="car", trajectory=poses)
    with pytest.raises(InputError, match=r"trajectory poses 1,100,000: must be <= 1,000,000"):
        PlanScenario(speed=20.0, occupants=1, obstacles=(car,) * 11, steering_angles=(0.0,))


@pytest.mark.xdist_group("interrupted-report")  # one worker writes the fresh report once
@pytest.mark.parametrize("stop_at", [1, 17])
def test_an_interrupted_report_leaves_every_file_old_or_new(
    report_stub, second_report, tmp_path, monkeypatch, stop_at
):
    from escs.viz import report

    out = tmp_path / "out"
    report.write_report(out, title="first")
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    calls = {"n": 0}
    real = os.fsync

    def interrupted(fd):  # Ctrl-C while the stop_at-th file is being written
        calls["n"] += 1
        if calls["n"] == stop_at:
            raise KeyboardInterrupt
        return real(fd)

    from escs import _io

    monkeypatch.setattr(_io.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        report.write_report(out, title="second")
    monkeypatch.undo()
    fresh = second_report
    now = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert set(now) == set(before)  # nothing lost, nothing half-written beside
    for path, data in now.items():
        assert data in (before[path], (fresh / path.relative_to(out)).read_bytes())


# --- second review (issue 17) ------------------------------------------------------------


def test_huge_whole_numbers_in_toml_are_one_line(tmp_path, capsys):
    for line, message in (
        ("speed = 1" + "0" * 400, "a number beyond the range of float64"),
        ("lane = 1" + "0" * 5000, "a whole number of more than 4,300 digits"),
    ):
        path = tmp_path / "big.toml"
        path.write_text(
            f"[vehicle]\n{line}\noccupants = 1\nspeed = 20.0\n".replace(
                "speed = 20.0\n", "" if line.startswith("speed") else "speed = 20.0\n"
            )
        )
        assert main(["plan", str(path)], stdout=io.StringIO()) == 2
        err = capsys.readouterr().err
        assert message in err
        assert err.count("\n") == 1


def test_an_input_file_is_checked_on_the_file_that_is_read(tmp_path):
    from escs import _io

    path = tmp_path / "s.toml"
    path.write_text("x = 1\n")
    assert _io.read_text(path, "TOML") == "x = 1\n"
    reasons = []

    def refuse(reason, detail):
        reasons.append((reason, detail))
        return InputError(reason)

    with pytest.raises(InputError):
        _io.read_once(path, 3, refuse)  # more than the limit
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(InputError):
        _io.read_once(fifo, 100, refuse)  # opened without blocking, refused on the open file
    with pytest.raises(InputError, match="must be a regular file"):
        _io.read_text(fifo, "TOML")
    if os.geteuid() == 0:
        with pytest.raises(InputError):
            _io.read_once(_device(tmp_path / "zero"), 100, refuse)
    assert reasons[:2] == [("large", 6), ("special", None)]


def test_queued_plans_wait_on_the_event_loop_not_in_a_thread(monkeypatch):
    import asyncio
    import threading

    pytest.importorskip("starlette")
    from escs.explore import app

    monkeypatch.setattr(app, "_CORES", 1)
    monkeypatch.setattr(app, "BUSY_SECONDS", 0.2)
    release, entered = threading.Event(), []

    def slow(data):
        entered.append(data)
        release.wait(10)
        return data

    planned = app._Planned(slow)

    async def both():
        first = asyncio.ensure_future(planned({"n": 1}))
        await asyncio.sleep(0.05)
        with pytest.raises(app._Refused) as refused:
            await planned({"n": 2})
        release.set()
        return await first, refused.value.status

    results = []  # in a thread of its own: Playwright may hold this thread's event loop
    runner = threading.Thread(target=lambda: results.append(asyncio.run(both())))
    runner.start()
    runner.join(30)
    answer, status = results[0]
    assert json.loads(answer) == {"n": 1}  # encoded in the worker thread
    assert status == 503
    assert entered == [{"n": 1}]  # the second never took a worker thread


def test_default_ignorable_characters_are_escaped():
    from escs._validation import printable

    for mark in ("\u034f", "\u115f", "\u3164", "\ufe0f", "\U000e0100"):
        assert printable(f"a{mark}b").startswith("a\\")


def test_the_solution_never_replaces_the_scenario_read(tmp_path, capsys):
    import shutil

    copy = tmp_path / "scenario.xml"
    shutil.copy(COMMONROAD, copy)
    before = copy.read_bytes()
    assert main(["plan", str(copy), "--write-solution", str(copy)], stdout=io.StringIO()) == 2
    assert "neither a folder nor the scenario read" in capsys.readouterr().err
    assert copy.read_bytes() == before
    assert main(["plan", str(copy), "--write-solution", f"{tmp_path}/sub/"]) == 2
    assert not (tmp_path / "sub").exists()


def test_a_polygon_of_many_points_is_refused_before_reading(tmp_path, capsys):
    pytest.importorskip("commonroad")
    text = COMMONROAD.read_text()
    points = "".join(
        f"<point><x>{k * 1e-3}</x><y>{(k % 2) * 1e-3}</y></point>" for k in range(1001)
    )
    shape = f"<shape><polygon>{points}</polygon></shape>"
    head, _, tail = text.partition("<dynamicObstacle ")
    ident = tail.split('"', 2)[1]
    obstacle = tail.split("</dynamicObstacle>", 1)[0]
    import re

    changed = re.sub(r"<shape>.*?</shape>", shape, obstacle, count=1, flags=re.S)
    path = tmp_path / "poly.xml"
    path.write_text(head + "<dynamicObstacle " + changed + tail[len(obstacle) :])
    assert main(["plan", str(path)], stdout=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert f"Invalid dynamicObstacle {ident} in poly.xml: a polygon of its shape has more" in err


def test_floods_of_slow_clients_are_logged_once_per_ten_seconds(monkeypatch, caplog):
    pytest.importorskip("starlette")
    from escs.explore import app

    now = [100.0]
    monkeypatch.setattr(app.time, "monotonic", lambda: now[0])
    throttled = app._Throttled(10.0)
    with caplog.at_level("WARNING", logger="escs.explore"):
        for _ in range(8000):
            throttled.say("a client sent no whole request")
        now[0] += 10.0
        throttled.say("a client sent no whole request")
    lines = [r.getMessage() for r in caplog.records]
    assert lines == [
        "escs explore: a client sent no whole request",
        "escs explore: a client sent no whole request (and 7,999 more since the last such line)",
    ]


def test_a_hard_link_among_the_report_files_is_refused_before_any_work(
    report_stub, tmp_path, capsys
):
    from escs.viz import report

    out = tmp_path / "out"
    report.write_report(out)
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    victim = tmp_path / "victim.json"
    victim.write_text("precious")
    target = sorted((out / "tables").glob("*.json"))[-1]
    target.unlink()
    os.link(victim, target)
    assert main(["reproduce", "--out", str(out)], stdout=io.StringIO()) == 2
    assert "is a file with 2 hard links" in capsys.readouterr().err
    assert victim.read_text() == "precious"
    after = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file() and p != target}
    assert all(after[p] == before[p] for p in after)  # nothing rewritten first
