"""The documentation's console blocks, run and compared (a Sybil parser).

A Markdown block fenced as ``console`` shows commands, each on a line that
starts with ``$ ``, and below each the output it prints (standard output
and standard error together, as a terminal shows them), or nothing.  It must
exit with status 2 where the output ends with ``escs: error:``, 130 where it
ends with ``escs: interrupted``, and 0 otherwise.  Every command runs
with ``bash`` in the document's own folder, beside links to the repository's
``examples`` and ``src``, with this interpreter's ``escs`` and ``python``
first on the ``PATH``; its output must equal the one shown.

Figures that depend on the machine (timings, rates) are written ``...`` in
the block: doctest's ``ELLIPSIS``, which matches any text, across lines too.
A block that cannot run in the test suite is preceded by Sybil's
``<!-- skip: next "why" -->``, and the suite lists it as skipped, with why.
"""

from __future__ import annotations

import doctest
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from sybil import Example
from sybil.parsers.markdown import CodeBlockParser

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 600.0  # [s] per command; the documented ones take seconds
_CHECKER = doctest.OutputChecker()


def commands(block: str) -> list[tuple[str, str]]:
    """Each ``$ `` command of a console block and the output shown below it."""
    shown: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            shown.append((line[2:], []))
        elif shown and shown[-1][0].endswith("\\") and not shown[-1][1]:
            shown[-1] = (shown[-1][0][:-1] + line, [])  # a command continued
        elif shown:
            shown[-1][1].append(line)
        elif line.strip():
            raise ValueError(f"a console block starts with output, not a command: {line!r}")
    return [(command, _text(lines)) for command, lines in shown]


def _text(lines: list[str]) -> str:
    """Lines as compared: trailing spaces and blank lines at the end dropped."""
    text = "\n".join(line.rstrip() for line in lines).rstrip("\n")
    return text + "\n" if text else ""


def run(command: str, folder: Path) -> tuple[int, str]:
    """``command``'s exit status in ``folder``, and what it prints (both streams)."""
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env.pop("CI", None)  # as a reader runs it
    done = subprocess.run(
        ["bash", "-c", command],
        cwd=folder,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )
    return done.returncode, _text(done.stdout.splitlines())


def expected_status(shown: str) -> int:
    """The exit status an output shows: 2 after an error line, 130 after an interrupt."""
    last = shown.rstrip("\n").rsplit("\n", 1)[-1]
    if last.startswith("escs: error:"):
        return 2
    if last.startswith("escs: interrupted"):
        return 130
    return 0


def matches(shown: str, printed: str) -> bool:
    """Whether ``printed`` is the output ``shown``, ``...`` matching any text."""
    return _CHECKER.check_output(shown, printed, doctest.ELLIPSIS)


class ConsoleParser(CodeBlockParser):
    """Blocks fenced as ``console``: each command run, its output compared."""

    language = "console"

    def evaluate(self, example: Example) -> str | None:
        folder = _FOLDERS[id(example.namespace)][0]
        for command, shown in commands(str(example.parsed)):
            status, printed = run(command, folder)
            expected = expected_status(shown)
            if status != expected:
                return f"$ {command}\nexited with status {status}, not {expected}:\n{printed}"
            if shown and not matches(shown, printed):
                difference = _CHECKER.output_difference(
                    doctest.Example(command, shown), printed, doctest.ELLIPSIS
                )
                return f"$ {command}\n{difference}"
        return None


_FOLDERS: dict[int, tuple[Path, str]] = {}
"""Each document's folder and the folder the tests ran in, by its namespace.

Kept out of the namespace, where a block's own names could replace them."""


def setup(namespace: dict[str, Any]) -> None:
    """A folder of the document's own, beside the repository's examples and sources."""
    folder = Path(tempfile.mkdtemp(prefix="escs-docs-"))
    for name in ("examples", "src"):
        (folder / name).symlink_to(ROOT / name, target_is_directory=True)
    _FOLDERS[id(namespace)] = (folder, os.getcwd())
    os.chdir(folder)  # the Python blocks read the same relative paths


def teardown(namespace: dict[str, Any]) -> None:
    """Back to where the tests ran, the document's folder removed."""
    folder, previous = _FOLDERS.pop(id(namespace))
    os.chdir(previous)
    shutil.rmtree(folder, ignore_errors=True)
