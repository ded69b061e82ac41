"""The explorer's latencies in Debian's Chromium (Playwright).

``escs bench`` measures what a user of ``escs explore`` waits for: the time
from an input to the updated page (the page keeps it in
``window.escsTiming``), with the server in a process of its own, as ``escs
explore`` runs it.  No tool downloads a browser: Debian's ``chromium``
(``apt-get install chromium``) is used where installed, and the browser
tests use the same one with the same flags.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import shutil
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from escs._io import EXAMPLES

__all__ = [
    "CHROMIUM_ARGS",
    "ExplorerTimes",
    "chromium_path",
    "explorer_times",
    "free_port",
    "missing",
]

CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
"""Flags that keep Chromium off the (closed) network and out of the sandbox."""

STARTUP_SECONDS = 120.0
"""Longest wait for the explorer's server to answer [s]."""

_TOML_PLANS = ("figure-1.toml", "gap.toml", "crossing.toml", "walled.toml")


def chromium_path() -> str | None:
    """Debian's Chromium, if installed."""
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


def missing() -> str | None:
    """What the latencies need and this machine lacks, or None."""
    if (
        importlib.util.find_spec("starlette") is None
        or importlib.util.find_spec("uvicorn") is None
    ):
        return "the extra 'explore'"
    if importlib.util.find_spec("playwright") is None:
        return "Playwright (the extra 'test')"
    if chromium_path() is None:
        return "Debian's chromium (apt-get install chromium)"
    return None


@dataclass(frozen=True, slots=True)
class ExplorerTimes:
    """Medians from an input to the updated page [s].

    Attributes
    ----------
    decide : float
        A Decide slider moved.
    plan : float
        A TOML example chosen on the Plan page.
    upload : float
        A shipped CommonRoad file uploaded, never read by the server before
        (its bytes made unique by a comment): the slowest file's median
        (NaN without the ``commonroad`` extra).
    uploads : tuple of (str, int, float)
        Each shipped file's name, size [bytes] and median.
    """

    decide: float
    plan: float
    upload: float
    uploads: tuple[tuple[str, int, float], ...] = ()


def explorer_times(repeats: int) -> ExplorerTimes | None:
    """Drive the explorer in Chromium and time each page's answer.

    Each kind of input is given once untimed first, then ``repeats`` times
    per value (speeds, examples, files), interleaved.

    Returns
    -------
    ExplorerTimes or None
        None where :func:`missing` names something, or the server did not
        start.
    """
    if missing() is not None:
        return None
    with _server() as url:
        if url is None:
            return None
        # Playwright's synchronous API refuses a thread whose event loop runs (a notebook,
        # a test's browser): it drives the browser from a thread of its own.
        answer: list[ExplorerTimes] = []
        failed: list[BaseException] = []

        def drive() -> None:
            try:
                answer.append(_browsed(url, repeats))
            except BaseException as error:  # handed to the caller's thread
                failed.append(error)

        driver = threading.Thread(target=drive, name="escs-bench-browser", daemon=True)
        driver.start()
        driver.join()
        if failed:
            raise failed[0]
        return answer[0]


def _browsed(url: str, repeats: int) -> ExplorerTimes:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=chromium_path(), args=list(CHROMIUM_ARGS)
        )
        try:
            page = chromium.new_page(viewport={"width": 1280, "height": 900})
            page.goto(url)
            return _timed(page, repeats)
        finally:
            chromium.close()


def free_port() -> int:
    """A loopback port no one listens on now, for a server to take."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@contextlib.contextmanager
def _server() -> Iterator[str | None]:
    """``escs explore`` on a free loopback port; its address, or None."""
    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "escs", "explore", "--no-browser", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + STARTUP_SECONDS
        while True:
            try:
                with urllib.request.urlopen(url + "api/examples", timeout=5):
                    break
            except OSError:
                if process.poll() is not None or time.monotonic() > deadline:
                    yield None
                    return
                time.sleep(0.2)
        yield url
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _timed(page: Any, repeats: int) -> ExplorerTimes:
    def count(key: str) -> int:
        return int(page.evaluate(f"Number(document.body.dataset.{key} || 0)"))

    def answered(key: str, before: int, error: str) -> None:
        page.wait_for_function(
            f"Number(document.body.dataset.{key} || 0) > {before}", timeout=60_000
        )
        said = page.inner_text(error)
        if said:
            raise RuntimeError(f"the explorer refused a benchmark input: {said}")

    def timings(kind: str) -> list[float]:
        return [t / 1e3 for t in page.evaluate(f"window.escsTiming.{kind}")]

    def decide(speed: int) -> None:
        before = count("decided")
        page.eval_on_selector(
            "#speed-range", f"e => {{ e.value = {speed}; e.dispatchEvent(new Event('input')); }}"
        )
        answered("decided", before, "#decide-error")

    def choose(name: str) -> None:
        before = count("planned")
        page.select_option("#example", name)
        answered("planned", before, "#plan-error")

    def upload(file: Path, k: int) -> None:
        data = file.read_bytes() + f"\n<!-- escs bench {k} -->\n".encode()  # never read
        before = count("planned")
        page.set_input_files(
            "#upload", files=[{"name": file.name, "mimeType": "application/xml", "buffer": data}]
        )
        answered("planned", before, "#plan-error")

    answered("decided", 0, "#decide-error")
    speeds = range(10, 31)
    decide(speeds[0])  # untimed, as every part's first
    start = len(timings("decide"))
    for speed in list(speeds) * repeats:
        decide(speed)
    decided = timings("decide")[start:]
    page.click("#tab-plan")
    answered("planned", 0, "#plan-error")
    for name in _TOML_PLANS:
        choose(name)
    start = len(timings("plan"))
    for name in _TOML_PLANS * repeats:
        choose(name)
    planned = timings("plan")[start:]
    files = sorted((EXAMPLES / "commonroad").glob("*.xml"), key=lambda f: f.stat().st_size)
    if importlib.util.find_spec("commonroad") is None:
        files = []  # the server cannot read them: no uploads to time
    if files:
        upload(files[0], 0)
    start = len(timings("plan"))
    for k, file in enumerate(files * repeats, start=1):
        upload(file, k)
    uploaded = timings("plan")[start:]
    each = tuple(
        (file.name, file.stat().st_size, statistics.median(uploaded[k :: len(files)]))
        for k, file in enumerate(files)
    )
    return ExplorerTimes(
        decide=statistics.median(decided),
        plan=statistics.median(planned),
        upload=max((seconds for _, _, seconds in each), default=math.nan),
        uploads=each,
    )
