"""The HTML report in Chromium: it fits the page, on screen and in print.

One report is written per module and opened at the report's full width
(1180 px), at an A4 width (794 px) on screen and in print, and at the A4
content width (703 px: 210 mm less the 12 mm margins of ``@page``) in print.
"""

from __future__ import annotations

from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

LAYOUTS = [
    pytest.param((1180, "screen"), id="screen-1180"),
    pytest.param((794, "screen"), id="screen-794"),
    pytest.param((794, "print"), id="print-794"),
    pytest.param((703, "print"), id="print-a4-content"),
]

OVERFLOWING = """() => {
  const root = document.documentElement;
  const width = root.clientWidth;
  const out = [];
  if (root.scrollWidth > width) out.push(['document', root.scrollWidth, width]);
  for (const element of document.body.querySelectorAll('*')) {
    const box = element.getBoundingClientRect();
    const name = element.tagName + (element.id ? '#' + element.id : '');
    if (box.width > 0 && (box.left < -0.5 || box.right > width + 0.5))
      out.push([name, box.left, box.right]);
    if (element.clientWidth > 0 && element.scrollWidth > element.clientWidth + 1)
      out.push([name, element.scrollWidth, element.clientWidth]);
    if (element.tagName === 'TABLE' && box.width > element.parentElement.clientWidth + 0.5)
      out.push([name, box.width, element.parentElement.clientWidth]);
  }
  return out;
}"""

LINES = """
function lines(node) {
  const range = document.createRange();
  range.selectNodeContents(node);
  const tops = new Set();
  for (const rect of range.getClientRects()) if (rect.width > 0) tops.add(Math.round(rect.top));
  return tops.size;
}
"""

WRAPPED_VALUES = (
    "() => {"
    + LINES
    + """
  const cells = [...document.querySelectorAll('tbody td:not(.check), tbody th')];
  const wrapped = cells.filter(cell => lines(cell) > 1).map(cell => cell.textContent);
  return {count: cells.length, wrapped};
}"""
)

BROKEN_WORDS = """() => {
  const out = [];
  for (const cell of document.querySelectorAll('td.check')) {
    const walker = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);
    for (let node = walker.nextNode(); node; node = walker.nextNode()) {
      for (const word of node.data.matchAll(/\\S+/g)) {
        const range = document.createRange();
        range.setStart(node, word.index);
        range.setEnd(node, word.index + word[0].length);
        const tops = new Set([...range.getClientRects()].map(rect => Math.round(rect.top)));
        if (tops.size > 1) out.push(word[0]);
      }
    }
  }
  return out;
}"""

CELLS = """([table, prefix]) => {
  const width = document.documentElement.clientWidth;
  return [...document.querySelectorAll(`#${table} td`)]
    .filter(cell => cell.textContent.startsWith(prefix))
    .map(cell => {
      const box = cell.getBoundingClientRect();
      return {left: box.left, right: box.right, width, visible: cell.checkVisibility()};
    });
}"""


@pytest.fixture(scope="module")
def report(paper_report: Path) -> Path:
    return paper_report / "report.html"


@pytest.fixture(scope="module", params=LAYOUTS)
def page(browser, report, request):
    width, media = request.param
    context = browser.new_context(viewport={"width": width, "height": 900})
    page = context.new_page()
    page.emulate_media(media=media)
    page.goto(report.as_uri())
    yield page
    context.close()


def test_nothing_is_wider_than_the_page(page):
    assert page.evaluate(OVERFLOWING) == []
    assert page.locator("table").count() >= 17


def test_every_value_stays_on_one_line(page):
    cells = page.evaluate(WRAPPED_VALUES)
    assert cells["wrapped"] == []
    assert cells["count"] > 2000


def test_prose_wraps_between_words_only(page):
    assert page.locator("td.check").count() >= 40  # one per explained value
    assert page.evaluate(BROKEN_WORDS) == []


@pytest.mark.parametrize(
    ("convention", "computed"),
    [("corrected", "834.1891"), ("published", "389.8109")],
)
def test_the_occupants_costs_are_in_view(page, convention, computed):
    table = f"table-tables-8-10-{convention}-occupants"
    for prefix, rows in (("390.2050", 5), (computed, 5)):
        cells = page.evaluate(CELLS, [table, prefix])
        assert len(cells) == rows
        for cell in cells:
            assert cell["visible"]
            assert 0 <= cell["left"] < cell["right"] <= cell["width"]


def test_the_file_list_links_to_the_files(page, report):
    entries = page.eval_on_selector_all(
        "#files li",
        """items => items.map(item => {
          const link = item.querySelector('a[href]');
          return link && [link.getAttribute('href'), link.href, item.textContent.trim()];
        })""",
    )
    names = {str(p.relative_to(report.parent)) for p in report.parent.rglob("*") if p.is_file()}
    assert len(entries) == len(names - {"manifest.json"})
    for entry in entries:
        assert entry is not None
        href, resolved, text = entry
        assert href == text
        assert urlsplit(href).scheme == ""
        assert not href.startswith(("/", ".."))
        target = Path(unquote(urlsplit(resolved).path))
        assert target.is_relative_to(report.parent)
        assert target.is_file(), href
