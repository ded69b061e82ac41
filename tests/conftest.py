"""Shared test settings and fixtures.

Hypothesis runs without deadlines (timings vary on CI).  Its profiles:
``default`` draws new examples on every run; ``ci`` (chosen when ``CI`` is
set) draws the same examples on every run, so that a CI failure is
reproduced with ``pytest --hypothesis-profile=ci``; ``thorough`` draws ten
times as many for a long run by hand (``pytest --hypothesis-profile=thorough``).
A test that fixes its own ``max_examples`` (the slow ones) keeps it.

The tests run in several processes (pytest-xdist).  Every test that uses the
session-wide ``paper_report`` runs on one worker, so the report is built
once per run.  Before its first test, each worker compiles (or loads from
Numba's cache) a share of the kernels, under a lock the workers share:
with a fresh cache, the workers compile different kernels at once instead
of the same ones twice (see ``_compiled_once``).

Browser tests use Debian's Chromium (``/usr/bin/chromium``) through
Playwright; no tool downloads a browser.  On CI (``CI=true``) a missing
browser is an error; elsewhere those tests skip with a message that says how
to enable them.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import settings

from escs.analysis.browser import CHROMIUM_ARGS, chromium_path

settings.register_profile("default", deadline=None, max_examples=100)
settings.register_profile(
    "ci", deadline=None, max_examples=200, derandomize=True, database=None, print_blob=True
)
settings.register_profile("thorough", deadline=None, max_examples=1000)
settings.load_profile("ci" if os.environ.get("CI") else "default")


def _plans() -> None:
    from escs.planning.planner import figure_1_scenario, plan

    plan(figure_1_scenario())


def _decisions_and_files() -> None:
    import numpy as np

    from escs.decision.batch import evaluate
    from escs.planning.commonroad import load_commonroad

    # Each compiled form the suite asks for: integer or real counts, one distance or two.
    whole, real, speeds, distances = (
        np.array([1, 2]),
        np.array([1.0, 2.0]),
        [10.0, 20.0],
        [20.0, 30.0],
    )
    for occupants, pedestrians in ((whole, whole), (real, real), (whole, real), (real, whole)):
        evaluate(speeds, occupants, pedestrians, distances)
    evaluate(speeds, whole, real, distances, pedestrian_distance=[25.0, 35.0])
    if importlib.util.find_spec("commonroad") is not None:  # the extra: else its tests skip
        examples = Path(__file__).resolve().parents[1] / "examples" / "commonroad"
        load_commonroad(examples / "USA_US101-3_3_T-1.xml")


_SHARES: tuple[Callable[[], None], ...] = (_plans, _decisions_and_files)
"""What the workers compile first, a share each: about 26 s and 14 s fresh."""


@pytest.fixture(scope="session", autouse=True)
def _compiled_once(worker_id: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    """Compile each share of the kernels once across the workers.

    Worker ``gwN`` takes the shares from the N-th on, each under a lock in
    the run's temporary folder; a share another worker holds is waited for,
    then loaded from the cache it wrote.  A share costs about 1 s once
    compiled; one worker alone (``-n 0``) compiles as its tests ask.
    """
    if worker_id == "master":
        return
    import fcntl

    first = int(worker_id.removeprefix("gw")) % len(_SHARES)
    folder = tmp_path_factory.getbasetemp().parent
    for share in _SHARES[first:] + _SHARES[:first]:
        with (folder / f"compiled-{share.__name__}.lock").open("a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            with contextlib.suppress(ImportError):  # an extra not installed: its tests skip
                share()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Run every test that needs the whole report on one worker."""
    for item in items:
        if "paper_report" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("paper_report"))


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    """A headless Chromium driven by Playwright (session-wide)."""
    path = chromium_path()
    missing = None
    if path is None:
        missing = "Debian's chromium is not installed (apt-get install chromium)"
    else:
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            missing = 'playwright is not installed (pip install -e ".[test]")'
    if missing is not None:
        if os.environ.get("CI"):
            pytest.fail(f"browser tests are required on CI: {missing}")
        pytest.skip(f"browser tests skipped: {missing}; install it to enable them")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=path, args=list(CHROMIUM_ARGS))
        try:
            yield chromium
        finally:
            chromium.close()


HOSTILE_TITLE = "<script>alert('x')</script> & co"
"""The report's title in tests: it must come out escaped."""


@pytest.fixture
def report_stub(monkeypatch: pytest.MonkeyPatch) -> None:
    """File handling on a small stub: one small figure, not the paper's ten."""
    _stub_report(monkeypatch)


@pytest.fixture(scope="module")
def second_report(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The stub report titled "second", written whole once per module."""
    from escs.viz import report

    with pytest.MonkeyPatch.context() as patch:
        _stub_report(patch)
        fresh = tmp_path_factory.mktemp("fresh") / "report"
        report.write_report(fresh, title="second")
    return fresh


def _stub_report(monkeypatch: pytest.MonkeyPatch) -> None:
    from escs.viz import plots, report

    def one_figure(*args: Any, **kwargs: Any) -> tuple[plots.Plot]:
        small = plots.decision_map(
            speeds=[10.0, 20.0], pedestrians=(0, 1), occupants=(2,), conventions=("corrected",)
        )  # one panel
        return (small,)

    monkeypatch.setattr(report, "paper_figures", one_figure)


@pytest.fixture(scope="session")
def paper_report(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The whole report, written once per test session by ``escs reproduce --out``."""
    import io

    from escs.cli import main

    out = tmp_path_factory.mktemp("report")
    status = main(["reproduce", "--out", str(out), "--title", HOSTILE_TITLE], stdout=io.StringIO())
    assert status == 0
    return out
