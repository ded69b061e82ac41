"""The README's set-up commands, CI and the docs stay true to the code."""

import re
from pathlib import Path

import pytest

import escs
from escs.paper.published import FACTS

ROOT = Path(__file__).resolve().parents[1]


def readme_commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.findall(r"```sh\n(.+?)\n```", text, flags=re.S), text


def test_readme_starts_with_two_setup_commands():
    commands, text = readme_commands()
    assert len(commands) >= 2
    first, second = commands[:2]
    assert text.index(first) < text.index("## ")  # before any section
    assert "pip install ." in first
    assert first.endswith("escs reproduce")
    assert '".[test]"' in second
    for tool in ("ruff format --check", "ruff check", "mypy", "pytest"):
        assert tool in second


def test_ci_runs_the_readme_test_command():
    _, text = readme_commands()
    second = readme_commands()[0][1]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()
    assert ci[-1] == second
    assert text.count(second) == 1


@pytest.mark.parametrize("fact", sorted(FACTS, key=int))
def test_every_fact_is_documented(fact):
    errata = (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")
    assert f"## Fact {fact}\n" in errata


@pytest.mark.parametrize(
    "name",
    [
        "vehicle_rhs",
        "controlled_acceleration",
        "braking_outcome",
        "impact_speed",
        "simulate",
        "path_position",
        "path_length_to_x",
        "peak_deformation",
        "time_to_peak",
        "peak_acceleration",
        "collision_energy",
        "crash_pulse",
        "fit_stiffness",
        "discrepancy",
        "barrier_crash",
        "memberships",
        "factorial_squared",
        "utility_cost",
        "deformation_cost",
        "pedestrian_cost",
        "Deontological",
        "Utilitarian",
        "decide",
        "run_study",
        "evaluate_options",
        "reproduce",
    ],
)
def test_model_doc_maps_function(name):
    model = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    assert f"`{name}" in model


def test_changelog_and_version():
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert "## [Unreleased]" in changelog
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert f'version = "{escs.__version__}"' in pyproject


def test_docstring_summaries_are_short():
    # STYLE.md: a summary line under 64 characters.
    import ast

    long_lines = []
    for path in sorted((ROOT / "src" / "escs").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        nodes = [
            tree,
            *(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.ClassDef)),
        ]
        for node in nodes:
            doc = ast.get_docstring(node)
            if doc and len(doc.splitlines()[0]) >= 64:
                long_lines.append(f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', 1)}")
    assert long_lines == []


def _constants() -> dict[str, list]:
    """Every module-level ``MAX_*`` constant of the package, by name."""
    import importlib
    import pkgutil

    found: dict[str, dict[int, object]] = {}
    for info in pkgutil.walk_packages(escs.__path__, "escs."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            numbers = value if isinstance(value, tuple) else (value,)
            if name.startswith("MAX_") and all(isinstance(v, int | float) for v in numbers):
                found.setdefault(name, {})[id(value)] = value
    return {name: list(values.values()) for name, values in found.items()}


def _shown(value: float) -> set[str]:
    """The ways the limits table may print a limit."""
    forms = {f"{value:,g}", f"{value:g}"}
    if float(value).is_integer():
        forms |= {f"{int(value):,}", str(int(value))}
        if int(value) % (1 << 20) == 0:
            forms.add(f"{int(value) >> 20} MiB")
    return forms


def test_the_limits_table_prints_each_constant_it_names():
    """docs/limits.md's table says the value of every ``MAX_*`` its rows name."""
    text = (ROOT / "docs" / "limits.md").read_text(encoding="utf-8")
    constants = _constants()
    checked = 0
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) != 4 or not line.startswith("| "):
            continue
        limit, where = cells[1], cells[2]
        named = re.findall(r"\bMAX_[A-Z_]+\b", where)
        parts = [part.strip() for part in limit.split(";")]
        for k, name in enumerate(named):
            # "10,000; 1,000,000" beside two constants: each its own part, in order.
            cell = parts[k] if len(named) > 1 and len(parts) == len(named) else limit
            values = constants.get(name)
            assert values, f"docs/limits.md names {name}, which no module defines"
            assert len(set(values)) == 1, f"{name} has several values"
            value = values[0]
            for number in value if isinstance(value, tuple) else (value,):
                forms = _shown(number)
                assert any(
                    re.search(rf"(?<!\d)(?<!\d[.,]){re.escape(f)}(?!\d|[.,]\d)", cell)
                    for f in forms
                ), f"docs/limits.md says {cell!r} for {name} = {value!r}"
            checked += 1
    assert checked >= 40


def test_every_shown_command_with_its_output_is_a_console_block():
    """A block that shows ``$ `` prompts is fenced ``console``, so that it is run."""
    offenders = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text(encoding="utf-8")
        for match in re.finditer(r"^(`{3,})([^\n`]*)\n(.*?)^\1$", text, flags=re.S | re.M):
            language, body = match.group(2).strip(), match.group(3)
            if language != "console" and re.search(r"^\$ ", body, flags=re.M):
                offenders.append(f"{path.name}:{text[: match.start()].count(chr(10)) + 1}")
            if language.lower() in ("console", "shell-session", "pycon") and language != "console":
                offenders.append(f"{path.name}:{text[: match.start()].count(chr(10)) + 1}")
    assert offenders == []
