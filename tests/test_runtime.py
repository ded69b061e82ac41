"""escs's effects on the whole process: the cyclic collector spared."""

import gc
import os
import threading
import warnings
import weakref

import pytest

from escs import _runtime
from escs._runtime import collector_spared


@pytest.fixture(autouse=True)
def _thawed():
    """Every test starts and ends with nothing frozen."""
    gc.unfreeze()
    yield
    gc.unfreeze()
    assert _runtime._spared == 0


def test_what_exists_before_is_frozen_and_put_back():
    before = object.__new__(type("Cycle", (), {}))
    before.self = before  # a cycle: only the cyclic collector frees it
    gone = weakref.ref(before)
    with collector_spared():
        frozen = gc.get_freeze_count()
        assert frozen > 0
        made = [[] for _ in range(100)]  # what the block makes is not frozen
        assert gc.get_freeze_count() <= frozen  # frozen objects freed elsewhere leave it
        del made
    assert gc.get_freeze_count() == 0
    del before
    gc.collect()
    assert gone() is None  # collected as ever, once put back


def test_blocks_nest_and_overlap_in_threads():
    inside = threading.Barrier(3)
    leave = threading.Event()
    counts = []

    def block():
        with collector_spared():
            inside.wait()
            leave.wait()
            counts.append(gc.get_freeze_count())

    threads = [threading.Thread(target=block) for _ in range(2)]
    for thread in threads:
        thread.start()
    with collector_spared():
        with collector_spared():
            inside.wait()
        assert gc.get_freeze_count() > 0  # the threads' blocks are open still
    leave.set()
    for thread in threads:
        thread.join()
    assert all(count > 0 for count in counts)  # frozen until the last left
    assert gc.get_freeze_count() == 0


def test_a_freeze_of_the_callers_own_is_left_alone(monkeypatch):
    gc.freeze()
    calls = []
    monkeypatch.setattr(gc, "freeze", lambda: calls.append("freeze"))
    monkeypatch.setattr(gc, "unfreeze", lambda: calls.append("unfreeze"))
    with collector_spared(), collector_spared():
        pass
    assert calls == []  # neither frozen again nor thawed: not escs's to thaw
    monkeypatch.undo()
    assert gc.get_freeze_count() > 0


def test_an_error_in_the_block_puts_everything_back():
    with pytest.raises(ValueError, match="in the block"), collector_spared():
        raise ValueError("in the block")
    assert gc.get_freeze_count() == 0


def test_reading_a_commonroad_file_and_a_survey_part_are_spared(monkeypatch):
    pytest.importorskip("commonroad")
    from escs._io import EXAMPLES
    from escs.analysis import survey as surveys

    monkeypatch.setattr(surveys, "_DOCUMENTS", {})  # read here, not kept from another test
    seen = []
    freeze = gc.freeze
    monkeypatch.setattr(gc, "freeze", lambda: (seen.append("frozen"), freeze()))
    survey = surveys.plan_survey([EXAMPLES / "commonroad" / "DEU_Guetersloh-36_1_T-1.xml"])
    assert seen == ["frozen"]  # the file read
    assert survey.table(0).num_rows == survey.rows
    assert seen == ["frozen"] * 2  # the part planned
    assert gc.get_freeze_count() == 0


def _forked() -> int:
    """``os.fork()``, its warning of other threads (Python >= 3.12) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return os.fork()


def _exit_code(child: int) -> int:
    _, status = os.waitpid(child, 0)
    return os.waitstatus_to_exitcode(status)


def test_a_child_forked_while_another_thread_is_in_a_block_starts_thawed():
    inside, leave = threading.Event(), threading.Event()

    def block():
        with collector_spared():
            inside.set()
            leave.wait()

    other = threading.Thread(target=block)
    other.start()
    inside.wait()
    try:
        child = _forked()
        if child == 0:  # the child: the other thread's block never ends here
            thawed = gc.get_freeze_count() == 0 and _runtime._spared == 0
            with collector_spared():
                frozen = gc.get_freeze_count() > 0
            os._exit(0 if thawed and frozen and gc.get_freeze_count() == 0 else 1)
        assert _exit_code(child) == 0
    finally:
        leave.set()
        other.join()


def test_a_block_a_child_inherits_leaves_the_childs_own_blocks_frozen():
    with collector_spared():
        child = _forked()  # forked inside a block, which the child leaves too
        if child == 0:
            opened, leave, ok = threading.Event(), threading.Event(), []

            def own():
                with collector_spared():
                    opened.set()
                    leave.wait()
                    ok.append(gc.get_freeze_count() > 0)

            thread = threading.Thread(target=own)
            thread.start()
            opened.wait()
    if child == 0:
        # The inherited block has ended: the child's own is still open, still frozen.
        still = gc.get_freeze_count() > 0 and _runtime._spared == 1
        leave.set()
        thread.join()
        os._exit(0 if still and ok == [True] and gc.get_freeze_count() == 0 else 1)
    assert _exit_code(child) == 0
    assert gc.get_freeze_count() == 0
