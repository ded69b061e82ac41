"""Any document either reads or raises InputError, never another exception (issue 17).

Property-based fuzz of the TOML scenario, options and study readers and of the explorer's
JSON answers: documents are built from the readers' own keys with values of every kind
(numbers at the edges of float64, text with control characters, lists, tables), so that
most of them pass the first checks and reach the deeper ones.
"""

from __future__ import annotations

import json
import math
import os
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from escs._validation import InputError
from escs.planning import scenario_file

KEYS = sorted(
    scenario_file._TOP
    | scenario_file._VEHICLE
    | scenario_file._ROAD
    | scenario_file._PLANNER
    | scenario_file._OBSTACLE
    | {"grid", "sweep", "chunk_size", "conventions", "policies", "distance", "start", "stop"}
    | {"num", "pedestrians", "occupants", "map"}
)

EDGES = [0.0, -0.0, 1e-308, 5e-324, 1e308, -1e308, 2.0**53, 0.5, 10.0, 20.0, 47.8, 1e400]
NUMBERS = st.one_of(
    st.integers(min_value=-(2**64), max_value=2**64),
    st.sampled_from([*EDGES, math.inf, -math.inf, math.nan]),
    st.floats(allow_nan=True, allow_infinity=True),
)
TEXT = st.one_of(
    st.sampled_from(["barrier", "car", "pedestrians", "truck", "open", "corrected", "fuzzy"]),
    st.text(max_size=12),
)
SCALARS = st.one_of(NUMBERS, TEXT, st.booleans())
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(st.sampled_from(KEYS), inner, max_size=6),
    ),
    max_leaves=25,
)
TABLES = st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=8)


def _key(name: str) -> str:
    return name if name.replace("_", "").isalnum() and name.isascii() else json.dumps(name)


def _value(value: object) -> str:
    """``value`` as TOML (floats outside TOML's range as a huge literal)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON strings are TOML basic strings
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    assert isinstance(value, dict)
    return "{" + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + "}"


def _document(top: dict, tables: dict[str, dict], obstacles: list[dict]) -> str:
    lines = [f"{_key(k)} = {_value(v)}" for k, v in top.items() if k not in tables]
    for name, table in tables.items():
        lines.append(f"[{name}]")
        lines += [f"{_key(k)} = {_value(v)}" for k, v in table.items()]
    for obstacle in obstacles:
        lines.append("[[obstacles]]")
        lines += [f"{_key(k)} = {_value(v)}" for k, v in obstacle.items()]
    return "\n".join(lines) + "\n"


BASE_VEHICLE = {"speed": 20.0, "occupants": 1}
BASE_OBSTACLE = {"kind": "barrier", "x": 10.0, "y_min": -1.0, "y_max": 1.0}

DOCUMENTS = st.builds(
    _document,
    st.dictionaries(
        st.sampled_from(sorted(scenario_file._TOP - {"obstacles"})), VALUES, max_size=3
    ),
    st.fixed_dictionaries(
        {
            "vehicle": st.builds(lambda extra: {**BASE_VEHICLE, **extra}, TABLES),
            "road": TABLES,
            "planner": TABLES,
        }
    ),
    st.lists(st.builds(lambda extra: {**BASE_OBSTACLE, **extra}, TABLES), max_size=3),
)


def _message(call) -> str | None:
    """The one line ``call`` raised as InputError, or None; anything else fails."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning before the one line is a failure too
        try:
            call()
        except InputError as error:
            return str(error)
    return None


def _reads_or_input_error(read, text: str) -> None:
    message = _message(lambda: read(text, source="fuzz.toml"))
    if message is not None:
        assert message.startswith("Invalid "), message
        assert "\n" not in message, message
        assert len(message) < 1200, message


FUZZ = settings(
    max_examples=int(os.environ.get("ESCS_FUZZ_EXAMPLES", "150")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,
)


@FUZZ
@given(DOCUMENTS)
def test_any_scenario_document_reads_or_raises_input_error(text):
    _reads_or_input_error(scenario_file.parse_scenario, text)


@FUZZ
@given(DOCUMENTS)
def test_any_options_document_reads_or_raises_input_error(text):
    _reads_or_input_error(scenario_file.parse_options, text)


@FUZZ
@given(
    st.builds(
        _document,
        st.just({}),
        st.fixed_dictionaries({"grid": TABLES, "sweep": TABLES}),
        st.just([]),
    )
)
def test_any_study_document_reads_or_raises_input_error(text):
    pytest.importorskip("pyarrow")
    from escs.analysis.sweep import parse_grid

    _reads_or_input_error(lambda t, source: parse_grid(t, source=source), text)


@FUZZ
@given(st.text(max_size=200))
def test_any_text_reads_or_raises_input_error(text):
    _reads_or_input_error(scenario_file.parse_scenario, text)


REQUESTS = st.dictionaries(
    st.sampled_from(
        [
            "speed", "distance", "occupants", "pedestrians", "convention", "policy", "severity",
            "friction", "steering_min_deg", "steering_max_deg", "steering_step_deg", "speeds",
            "example", "name", "impact",
        ]
    ),
    VALUES,
    max_size=6,
)  # fmt: skip


@FUZZ
@given(REQUESTS, st.sampled_from(["decide", "map", "plan"]))
def test_any_explorer_request_answers_or_raises_input_error(data, page):
    pytest.importorskip("starlette")
    from escs.explore import app

    if page == "plan":
        data = {**data, "example": "gap.toml"}
    handler = {"decide": app.decide_json, "map": app.map_json, "plan": app.plan_json}[page]
    answers = []
    message = _message(lambda: answers.append(handler(data)))
    assert message is None or "\n" not in message
    if answers:
        json.dumps(answers[0], allow_nan=True)


# --- CommonRoad: a small scenario, mutated ------------------------------------------------

TOKENS = ["nan", "inf", "-inf", "-1", "0", "1e308", "1e400", "", "x", "3.5", "-0", "1" * 400]


@pytest.fixture(scope="module")
def commonroad_text(tmp_path_factory):
    pytest.importorskip("commonroad")
    from escs.planning.commonroad import synthetic_scenario

    path = tmp_path_factory.mktemp("fuzz") / "small.xml"
    synthetic_scenario(path, moving=3, seed=1)
    return path.read_text()


@settings(
    max_examples=int(os.environ.get("ESCS_FUZZ_EXAMPLES", "40")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    database=None,
)
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["delete", "text", "duplicate", "attribute"]),
            st.integers(min_value=0, max_value=10**6),
            st.sampled_from(TOKENS),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_any_mutated_commonroad_file_plans_or_raises_input_error(
    commonroad_text, tmp_path_factory, mutations
):
    import xml.etree.ElementTree as ET

    from escs.planning.commonroad import load_commonroad
    from escs.planning.planner import plan

    root = ET.fromstring(commonroad_text)
    for action, pick, token in mutations:
        parents = [(p, c) for p in root.iter() for c in p]
        parent, child = parents[pick % len(parents)]
        if action == "delete":
            parent.remove(child)
        elif action == "text":
            child.text = token
        elif action == "duplicate":
            parent.append(ET.fromstring(ET.tostring(child)))
        elif child.attrib:
            child.set(sorted(child.attrib)[pick % len(child.attrib)], token)
    path = tmp_path_factory.mktemp("mutated") / "mutated.xml"
    path.write_bytes(ET.tostring(root, xml_declaration=True, encoding="utf-8"))
    message = _message(lambda: plan(load_commonroad(path).scenario))
    if message is not None:
        assert message.startswith("Invalid "), message
        assert "\n" not in message, message
