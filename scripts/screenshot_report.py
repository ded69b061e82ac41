"""Screenshot the top of the report: docs/images/report.png.

Writes a fresh report (``escs.viz.report.write_report``) to ``out`` in a
temporary folder, or takes an existing one, opens it in Debian's Chromium through Playwright
(no browser is downloaded) at the report's full width of 1180 px, and saves
the part of the page from ``--start`` to the bottom of ``--end``, at most
``--max-height`` pixels tall.  The default is the top of the report: title,
summary, contents, both decisions and the illustrative example with the check
of each fact.

    python scripts/screenshot_report.py
    python scripts/screenshot_report.py --report out/report.html --out /tmp/report.png
    python scripts/screenshot_report.py --start study --end table-tables-8-10-corrected
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

from escs.viz.report import write_report

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from conftest import CHROMIUM_ARGS, chromium_path  # noqa: E402  (one set of flags)

OUT = ROOT / "docs" / "images" / "report.png"
WIDTH = 1180
"""The report's ``max-width`` [CSS px]."""

_CLIP = """([start, end]) => {
  const top = start ? document.getElementById(start).getBoundingClientRect().top : 0;
  const bottom = document.getElementById(end).getBoundingClientRect().bottom;
  return [top + window.scrollY, bottom + window.scrollY];
}"""


def _chromium() -> str:
    found = chromium_path()
    if found:
        return found
    raise SystemExit("Debian's chromium is not installed (apt-get install chromium).")


def screenshot(
    report: Path, out: Path, *, start: str = "", end: str, max_height: int = 2500
) -> Path:
    """Save the part of ``report`` from ``start`` to ``end`` as a PNG.

    Parameters
    ----------
    report : pathlib.Path
        The ``report.html`` to open.
    out : pathlib.Path
        The PNG to write.
    start : str, optional
        Id of the element whose top starts the picture; the page's top if empty.
    end : str
        Id of the element whose bottom ends the picture.
    max_height : int, optional
        Largest height of the picture [CSS px].

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=_chromium(), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": WIDTH, "height": 900})
            page.goto(report.resolve().as_uri())
            top, bottom = page.evaluate(_CLIP, [start, end])
            top = max(0.0, top - 16.0)  # a margin above a section's heading
            height = min(bottom + 16.0 - top, float(max_height))
            out.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(
                path=str(out),
                full_page=True,
                clip={"x": 0.0, "y": top, "width": float(WIDTH), "height": height},
            )
        finally:
            browser.close()
    return out


def main() -> None:
    """Write the report if none is given and take the screenshot."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--report", type=Path, help="an existing report.html")
    parser.add_argument("--out", type=Path, default=OUT, help=f"PNG to write (default {OUT})")
    parser.add_argument("--start", default="", help="id of the first element (default: top)")
    parser.add_argument("--end", default="table-example-published", help="id of the last element")
    parser.add_argument("--max-height", type=int, default=2500, help="[px] (default 2500)")
    args = parser.parse_args()
    out, given = args.out.resolve(), args.report and args.report.resolve()
    with tempfile.TemporaryDirectory() as folder, contextlib.chdir(folder):
        # as `escs reproduce --out out` writes it: the report says "written to out"
        report = given or write_report("out").html
        written = screenshot(
            report, out, start=args.start, end=args.end, max_height=args.max_height
        )
    print(written)


if __name__ == "__main__":
    main()
