"""The README's and docs/' blocks are tests (Sybil): documentation that cannot drift.

Console blocks run their commands and compare the output (``tests/documented.py``);
Python blocks run, and their ``>>>`` lines are doctests.  ``...`` stands for a figure
that depends on the machine.
"""

from doctest import ELLIPSIS, NORMALIZE_WHITESPACE
from typing import Any

import pytest
from sybil import Sybil
from sybil.parsers.markdown import PythonCodeBlockParser, SkipParser

from documented import ConsoleParser, setup, teardown

collect_ignore = ["docs/conf.py", "docs/_build", "docs/generated"]

pytest_collect_file = Sybil(
    parsers=[
        SkipParser(),
        ConsoleParser(),
        PythonCodeBlockParser(doctest_optionflags=ELLIPSIS | NORMALIZE_WHITESPACE),
    ],
    patterns=["README.md", "docs/*.md"],
    setup=setup,
    teardown=teardown,
).pytest()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
    """A skipped block is reported at its place in the document, with why."""
    outcome = yield
    report = outcome.get_result()
    example = getattr(item, "example", None)
    if example is not None and report.skipped and isinstance(report.longrepr, tuple):
        report.longrepr = (str(example.path), example.line, report.longrepr[2])


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A document's blocks run in order on one worker: they share its names and folder."""
    for item in items:
        example = getattr(item, "example", None)
        if example is not None:
            item.add_marker(pytest.mark.xdist_group(f"document {example.path}"))
