"""The explorer's web application (Starlette) and its JSON API.

Routes
------
``GET /``
    The page (``static/index.html``); its script and style sheet are served
    from ``/static/`` by the application itself: nothing comes from a CDN.
``POST /api/decide``
    ``{"speed", "distance", "occupants", "pedestrians", "convention",
    "policy", "severity"}`` and, optionally, ``"pedestrian_distance"`` and
    ``"steering_angle"`` -> :meth:`escs.Decision.to_dict` (what ``escs
    decide --json`` prints, under any severity model) and the fuzzy
    universes to draw.
``GET /api/examples``
    The example scenarios' names.
``POST /api/plan``
    ``{"example": name}`` or ``{"toml": text}`` (or, for a CommonRoad
    scenario, ``{"xml": text}`` or ``{"pb": base64}`` of its protobuf file;
    ``name`` for messages) with ``policy``, ``convention``, ``severity``,
    ``friction``, ``steering_min_deg``, ``steering_max_deg``,
    ``steering_step_deg`` -> :meth:`escs.Plan.to_dict` and what to draw;
    each candidate's ``decide`` is Decide's form for its two options
    (:meth:`escs.Plan.dilemma`), or null.
``POST /api/map``
    ``{"occupants", "distance", "convention", "policy", "severity",
    "speeds": [lo, hi, step], "pedestrians": hi}`` -> the policy's decision
    over the grid, under the severity model (:func:`escs.evaluate`).

A request that is not valid gets status 400 and ``{"error": message}``, the
command line's one line; a body over :data:`MAX_UPLOAD_BYTES` gets 413.
Nothing from a request is executed, and nothing is written: a CommonRoad
upload is read from memory, and the last :data:`DOCUMENTS_KEPT` read are kept.

The explorer answers only its own page.  A request whose ``Host`` is not an
address it serves gets 421 (so DNS rebinding reads nothing); a ``POST`` from
another origin (``Origin`` or ``Sec-Fetch-Site``), or of a ``Content-Type``
other than the JSON its page sends (a cross-site form or a ``text/plain``
request needs no preflight), gets 403 or 415 before its body is read.
Headers must arrive within :data:`HEADER_SECONDS` and a body within
:data:`BODY_SECONDS`.  The compiled contact search releases the GIL, so a
long plan holds up no other page, and at most one plan per core runs at
once (others wait up to :data:`BUSY_SECONDS`, then get 503).
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import dataclasses
import errno
import hashlib
import ipaddress
import json
import logging
import math
import os
import socket
import threading
import time
import webbrowser
from collections import OrderedDict
from collections.abc import Awaitable, Callable, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import Headers
from starlette.requests import ClientDisconnect, Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from escs._io import EXAMPLES, json_ready
from escs._rules import Bound, Real, Rules, Whole, check_fields
from escs._runtime import collector_spared
from escs._validation import InputError, check_limit, shown
from escs.decision.batch import evaluate
from escs.decision.pipeline import Scenario, decide, grip_note
from escs.decision.policies import available_policies
from escs.parameters import PAPER, PAPER_DISTANCE, PAPER_STEERING_ANGLE, SEVERITY_LABELS
from escs.planning.planner import (
    Plan,
    PlanScenario,
    figure_1_scenario,
    plan,
)
from escs.planning.scenario_file import (
    load_scenario,
    parse_scenario,
    plan_options,
    steering_step,
    with_options,
)

__all__ = [
    "BODY_SECONDS",
    "BUSY_SECONDS",
    "DOCUMENTS_KEPT",
    "DRAWN_DECIMALS",
    "EXAMPLES",
    "HEADER_SECONDS",
    "MAX_UPLOAD_BYTES",
    "create_app",
    "serve",
]

MAX_UPLOAD_BYTES = 4 << 20
"""Largest request body (an uploaded scenario) [bytes]."""

HEADER_SECONDS = 10.0
"""Time a client has to send a request's headers [s]; then the connection closes."""

BODY_SECONDS = 30.0
"""Time a client has to send a request's body [s]; then it gets 408."""

BUSY_SECONDS = 30.0
"""Time a plan waits for a free core [s]; then it gets 503."""

_LOG = logging.getLogger("escs.explore")
_CORES = max(1, len(os.sched_getaffinity(0)))  # plans that may run at once

STATIC = Path(__file__).with_name("static")


_PATH_POINTS = 40  # points drawn per candidate path

MAX_MAP_CELLS = 20_000
"""Most cells of one decision map."""


def _examples() -> dict[str, Path]:
    files = sorted(EXAMPLES.glob("*.toml")) + sorted(EXAMPLES.glob("commonroad/*.xml"))
    return {f.name: f for f in files}


async def _body(request: Request) -> dict[str, Any]:
    """The request's JSON object, size-limited."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > MAX_UPLOAD_BYTES:
        raise _TooLarge(int(declared))
    data = bytearray()
    try:
        async with asyncio.timeout(BODY_SECONDS):
            async for part in request.stream():
                data += part
                if len(data) > MAX_UPLOAD_BYTES:
                    raise _TooLarge(len(data))
    except TimeoutError:
        raise _Refused(408, f"Invalid request: its body took over {BODY_SECONDS:g} s.") from None
    try:
        value = json.loads(data or b"{}")
    except (ValueError, UnicodeDecodeError):
        raise InputError("Invalid request: not JSON.") from None
    except RecursionError:
        raise InputError("Invalid request: JSON nested too deeply.") from None
    if not isinstance(value, dict):
        raise InputError(f"Invalid request {shown(value)}: must be a JSON object.")
    return value


class _Refused(Exception):
    """A request answered with ``status`` and one line, unworked."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


class _TooLarge(Exception):
    def __init__(self, size: int) -> None:
        super().__init__(
            f"Invalid upload of {size:,} bytes or more: must be <= {MAX_UPLOAD_BYTES:,} bytes "
            "(the documented limit)."
        )


def _universe(universe: Any) -> dict[str, Any]:
    return {
        "name": universe.name,
        "unit": universe.unit,
        "peaks": list(universe.peaks),
        "labels": list(SEVERITY_LABELS),
    }


def decide_json(data: dict[str, Any]) -> dict[str, Any]:
    """The Decide page's answer: ``decide --json``, grip, universes.

    ``distance`` is both paths' unless ``pedestrian_distance`` is given,
    as on the command line; ``steering_angle`` is the steered path's [rad].
    """
    distance = data.get("distance", PAPER_DISTANCE)
    apart = "pedestrian_distance" in data
    try:
        scenario = Scenario(
            speed=data.get("speed", 20.0),
            occupants=data.get("occupants", 2),
            pedestrians=data.get("pedestrians", 2),
            barrier_distance=distance,
            pedestrian_distance=data.get("pedestrian_distance", distance),
            steering_angle=data.get("steering_angle", PAPER_STEERING_ANGLE),
            convention=data.get("convention", "corrected"),
            policy=data.get("policy", "utilitarian"),
            severity=data.get("severity", "fuzzy"),
        )
    except InputError as error:  # the form's one distance is both paths' unless apart
        named = ("barrier_distance",) if apart else ("barrier_distance", "pedestrian_distance")
        if error.field not in named or not error.rule:
            raise
        raise error.renamed("distance") from None
    decision = decide(scenario)
    result = decision.to_dict()
    result["grip"] = grip_note(decision)  # the steered path the tyres cannot hold, as the CLI says
    result["universes"] = {
        "deformation": _universe(PAPER.deformation_universe),
        "pedestrian_speed": _universe(PAPER.pedestrian_universe),
    }
    return result


def _scenario_from(data: dict[str, Any]) -> tuple[PlanScenario, Any]:
    """The scenario to plan: an example or an upload."""
    if "example" in data:
        name = data["example"]
        files = _examples()
        if not isinstance(name, str) or name not in files:
            raise InputError(f"Invalid example {shown(name)}: must be one of {', '.join(files)}.")
        path = files[name]  # read once, bounded, a pipe or device refused: as any file
        if path.suffix == ".xml":
            from escs.planning.commonroad import _read_bytes

            return _situated(_read_bytes(path, path, name), name, data)
        return load_scenario(path), None
    if "toml" in data:
        text = data["toml"]
        if not isinstance(text, str):
            raise InputError("Invalid upload: a TOML scenario must be text.")
        return parse_scenario(text, source=_safe_name(data.get("name"), ".toml")), None
    if "xml" in data:
        text = data["xml"]
        if not isinstance(text, str):
            raise InputError("Invalid upload: a CommonRoad scenario must be text.")
        return _situated(text.encode("utf-8"), _safe_name(data.get("name"), ".xml"), data)
    if "pb" in data:
        encoded = data["pb"]
        try:
            if not isinstance(encoded, str):
                raise ValueError
            raw = base64.b64decode(encoded, validate=True)
        except ValueError:
            raise InputError(
                "Invalid upload: a CommonRoad scenario in protobuf format must be base64 text."
            ) from None
        return _situated(raw, _safe_name(data.get("name"), ".pb"), data)
    raise InputError("Invalid request: give an example, a toml, an xml or a pb scenario.")


DOCUMENTS_KEPT = 4
"""CommonRoad files kept read, the most recently planned, so that planning one
again (another policy, another steering range) reads nothing."""

_documents: OrderedDict[tuple[str, str], Any] = OrderedDict()
_reading: dict[tuple[str, str], threading.Lock] = {}  # held while a file is read
_documents_lock = threading.Lock()


def _situated(data: bytes, name: str, form: dict[str, Any]) -> tuple[PlanScenario, Any]:
    """A CommonRoad file's scenario and road, read once while kept.

    Kept by the SHA-256 of the bytes and the name (whose suffix says the
    format); a file asked for again while it is read waits for that read.
    """
    from escs.planning.commonroad import situation_of

    key = (hashlib.sha256(data).hexdigest(), name)
    with _documents_lock:
        document = _documents.get(key)
        if document is not None:
            _documents.move_to_end(key)
        else:
            reading = _reading.setdefault(key, threading.Lock())
    if document is None:
        with reading:  # one read of each file at a time; the others find it kept
            document = _read_once(key, data, name)
    road = situation_of(document, options=_maneuvers(form))
    return road.scenario, road


def _read_once(key: tuple[str, str], data: bytes, name: str) -> Any:
    """The kept document of ``key``, read now if no other request has."""
    from escs.planning.commonroad import parse_commonroad

    with _documents_lock:
        document = _documents.get(key)
    if document is not None:
        return document
    try:
        document = parse_commonroad(data, source=name)
        with _documents_lock:
            _documents[key] = document
            while len(_documents) > DOCUMENTS_KEPT:
                _documents.popitem(last=False)
    finally:  # kept, or refused: the next request reads it again
        with _documents_lock:
            _reading.pop(key, None)
    return document


def _maneuvers(data: dict[str, Any]) -> dict[str, Any]:
    """The manoeuvres asked for (CommonRoad reads its lanes on load).

    Lane changes follow its lanelets, found as it is read; the value is
    checked there, as any option.
    """
    return {} if data.get("maneuvers") is None else {"maneuvers": data["maneuvers"]}


def _safe_name(name: Any, suffix: str) -> str:
    """An upload's name as a plain file name of its format's suffix."""
    stem = "".join(c for c in Path(str(name or "upload")).stem if c.isalnum() or c in "._-")[:80]
    return f"{stem or 'upload'}{suffix}"


def _planned_scenario(data: dict[str, Any]) -> tuple[PlanScenario, Any]:
    """The Plan page's scenario, its form's options applied.

    Also its CommonRoad road with that scenario, or None.
    """
    scenario, road = _scenario_from(data)
    scenario = with_options(scenario, plan_options(data, step=steering_step(road is not None)))
    if road is not None:
        road = dataclasses.replace(road, scenario=scenario)
    return scenario, road


DRAWN_DECIMALS = 4
"""Decimals of what is only drawn (paths, outlines, poses, lanelets): 0.1 mm, 0.1 ms,
0.1 mrad, far below a pixel; the plan's own values keep every digit."""


def _drawn(values: Any) -> Any:
    """Coordinates to draw, as lists, to :data:`DRAWN_DECIMALS`."""
    return np.round(np.asarray(values, dtype=np.float64), DRAWN_DECIMALS).tolist()


def _drawn_each(tables: Sequence[npt.NDArray[np.float64]]) -> list[Any]:
    """:func:`_drawn` of each table of rows, all rounded at once.

    A CommonRoad road user predicted by occupancies is hundreds of bodies:
    one rounding and one conversion for all of them, not three each.
    """
    if not tables:
        return []
    rows = _drawn(np.concatenate(tables))
    ends = np.cumsum([len(table) for table in tables]).tolist()
    return [rows[a:b] for a, b in zip([0, *ends[:-1]], ends, strict=True)]


def plan_json(data: dict[str, Any]) -> dict[str, Any]:
    """The Plan page's answer: the plan and what to draw."""
    scenario, road = _planned_scenario(data)
    result: Plan = plan(scenario)
    out = result.to_dict()
    motions = result.motions(0.05)
    for row, motion in zip(out["candidates"], motions, strict=True):
        count = len(motion["time"])  # through every contact, to rest
        keep = list(range(0, count, max(1, count // _PATH_POINTS)))
        keep += [count - 1] if keep[-1] != count - 1 else []
        table = np.array([motion[name] for name in ("time", "x", "y", "orientation")])
        # The centre's pose at enough times to draw it, and to move the vehicle along it.
        row["path"] = dict(zip("txyh", _drawn(table[:, keep]), strict=True))
    for index, row in enumerate(out["candidates"]):
        row["decide"] = _decide_form(result, index)  # None at once for most
    out["decision"] = out["candidates"][result.chosen]
    vehicle = scenario.vehicle
    from escs.planning.geometry import vehicle_corners

    horizon = max(
        [scenario.end, *(row["path"]["t"][-1] for row in out["candidates"] if row["path"]["t"])]
    )
    obstacles = scenario.obstacles
    outlines = _drawn_each([o.world_outline() for o in obstacles])  # at its first pose
    # Its polygon about its reference point, and that point's poses (t, x, y, heading),
    # linear between them; a recorded body is there within them only.
    shapes = _drawn_each([o.local_outline() for o in obstacles])
    knots = _drawn_each([o.knots(horizon)[:, :4] for o in obstacles])
    drawn = {
        "obstacles": [
            {
                "kind": o.kind,
                "label": o.label,
                "outline": outline,
                "people": o.people,
                "shape": shape,
                "knots": knot,
                "recorded": o.trajectory is not None,
            }
            for o, outline, shape, knot in zip(obstacles, outlines, shapes, knots, strict=True)
        ],
        "vehicle": vehicle_corners(*vehicle.start, 0.0, vehicle).tolist(),
        "vehicle_size": [vehicle.length, vehicle.width],
        "commonroad": road is not None,  # a solution can be exported
        "horizon": horizon,
        "road": None,
        "lanelets": [],
    }
    if scenario.road is not None:
        lo, hi = scenario.road.edges(scenario.lane)
        drawn["road"] = {
            "edges": [lo, hi],
            "lanes": [lo + k * scenario.road.lane_width for k in range(scenario.road.lanes + 1)],
            "left": scenario.road.left,
            "right": scenario.road.right,
        }
    if road is not None:
        from escs.planning.commonroad import _to_frame

        drawn["lanelets"] = [
            _drawn(_to_frame(p, road.origin, vehicle.length)) for p in road.lanelets
        ]
    out["drawn"] = drawn
    return out


def _decide_form(result: Plan, index: int) -> dict[str, Any] | None:
    """Decide's form for a candidate's two options, or None.

    Those of :meth:`~escs.planning.results.Plan.dilemma`; None also where
    the form cannot hold them (a model other than the paper's car, a policy
    or stage given as a callable).
    """
    dilemma = result.dilemma(index)
    if (
        dilemma is None
        or dilemma.parameters != PAPER
        or dilemma.crash != "lumped"
        or not isinstance(dilemma.policy, str)
        or not isinstance(dilemma.severity, str)
    ):
        return None
    return {
        "speed": dilemma.speed,
        "occupants": dilemma.occupants,
        "pedestrians": dilemma.pedestrians,
        "distance": dilemma.barrier_distance,
        "pedestrian_distance": dilemma.pedestrian_distance,
        "steering_angle": dilemma.steering_angle,
        "convention": dilemma.convention,
        "policy": dilemma.policy,
        "severity": dilemma.severity,
    }


def solution_json(data: dict[str, Any]) -> dict[str, str]:
    """The CommonRoad solution of the plan the Plan page shows."""
    from escs.planning.commonroad import solution_xml

    _, road = _planned_scenario(data)
    if road is None:
        raise InputError(
            "Invalid request: a CommonRoad solution needs a CommonRoad scenario, not "
            f"{shown(data.get('name') or data.get('example') or 'a TOML file')}."
        )
    stem = Path(road.source).stem or "scenario"
    return {"name": f"{stem}-solution.xml", "solution": solution_xml(road, plan(road.scenario))}


@dataclass(frozen=True, slots=True, kw_only=True)
class MapGrid:
    """The Map page's grid: speeds by a step, pedestrians from 0.

    Attributes
    ----------
    low, high, step : float
        The speeds ``low, low + step, ...`` up to ``high`` [m/s].
    pedestrians : int
        The most pedestrians, from 0.
    """

    low: float = 5.0
    high: float = 30.0
    step: float = 0.5
    pedestrians: int = 10

    RULES: ClassVar[Rules] = {
        "low": Real(0, unit="m/s"),
        "high": Real(Bound("low", lambda grid: grid.low, named=True), low_open=False, unit="m/s"),
        "step": Real(0, unit="m/s"),
        "pedestrians": Whole(0, 1000),
    }

    def __post_init__(self) -> None:
        check_fields(self)
        check_limit("map cells", self.speeds * (self.pedestrians + 1), MAX_MAP_CELLS, what="cells")

    @property
    def speeds(self) -> int:
        """How many speeds the grid holds."""
        return math.floor((self.high - self.low) / self.step + 1e-9) + 1


def map_json(data: dict[str, Any]) -> dict[str, Any]:
    """The Map page's answer: the decision over a grid."""
    occupants = data.get("occupants", 2)
    distance = data.get("distance", PAPER_DISTANCE)
    convention = data.get("convention", "corrected")  # evaluate() checks it
    axis = data.get("speeds", [5.0, 30.0, 0.5])
    if not isinstance(axis, list) or len(axis) != 3:
        raise InputError.of("speeds", axis, "must be [low, high, step]", "m/s")
    try:
        grid = MapGrid(
            low=axis[0], high=axis[1], step=axis[2], pedestrians=data.get("pedestrians", 10)
        )
    except InputError as error:  # the form's keys: speeds[0..2] and pedestrians
        where = {"low": "speeds[0]", "high": "speeds[1]", "step": "speeds[2]"}
        if error.field not in where or error.rule is None:
            raise
        raise error.renamed(where[error.field]) from None
    low, step, top, count = grid.low, grid.step, grid.pedestrians, grid.speeds
    speeds = low + step * np.arange(count)
    walkers = np.arange(top + 1)
    grid_v, grid_p = np.meshgrid(speeds, walkers, indexing="ij")
    policy, severity = data.get("policy", "utilitarian"), data.get("severity", "fuzzy")
    try:
        result = evaluate(
            grid_v, occupants, grid_p, distance, convention=convention, severity=severity,
            policy=policy,
        )  # fmt: skip
    except InputError as error:  # the form's one distance is both paths'
        if error.field != "barrier_distance" or error.rule is None:
            raise
        raise error.renamed("distance") from None
    return {
        "speeds": speeds.tolist(),
        "pedestrians": walkers.tolist(),
        "decision": result.decision.tolist(),
        "cost_barrier": result.cost_barrier.tolist(),
        "cost_pedestrians": result.cost_pedestrians.tolist(),
        "occupants": occupants,
        "distance": distance,
        "convention": convention,
        "policy": policy,
        "severity": severity,
    }


def _one_line(text: str, most: int = 300) -> str:
    """The first line of ``text``, cut to ``most`` characters."""
    first = (text.splitlines() or [""])[0]
    return first if len(first) <= most else first[: most - 3] + "..."


class _Planned:
    """A handler that costs a core: it runs holding a plan slot.

    The slot is awaited on the event loop, before a worker thread is taken, so
    queued plans never tie up the threads the other pages need.
    """

    def __init__(self, handler: Callable[[dict[str, Any]], Any]) -> None:
        self.handler = handler
        self.slots: asyncio.Semaphore | None = None  # made in the server's event loop

    async def __call__(self, data: dict[str, Any]) -> Any:
        if self.slots is None:
            self.slots = asyncio.Semaphore(_CORES)
        try:
            async with asyncio.timeout(BUSY_SECONDS):
                await self.slots.acquire()
        except TimeoutError:
            raise _Refused(
                503, f"Busy: every core is planning for over {BUSY_SECONDS:g} s; try again."
            ) from None
        try:
            return await run_in_threadpool(_encoded, self.handler, data)
        finally:
            self.slots.release()


def _encoded(handler: Callable[[dict[str, Any]], Any], data: dict[str, Any]) -> bytes:
    """The handler's answer as compact JSON (NaN as null).

    In the worker thread, beside the work.  Encoded as it is when it holds
    only JSON's own values (a plan does), through
    :func:`~escs._io.json_ready` only when it does not.
    """
    with collector_spared():  # a plan's objects: see collector_spared
        answer = handler(data)
    try:
        text = json.dumps(answer, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    except (TypeError, ValueError):
        text = json.dumps(
            json_ready(answer), separators=(",", ":"), ensure_ascii=False, allow_nan=False
        )
    return text.encode("utf-8")


def _answer(handler: Any) -> Any:
    async def endpoint(request: Request) -> Response:
        try:
            data = await _body(request) if request.method == "POST" else {}
            # In a worker thread: the compiled search releases the GIL, so one long plan
            # does not hold up the other pages.
            if isinstance(handler, _Planned):
                answer = await handler(data)
            else:
                answer = await run_in_threadpool(_encoded, handler, data)
            return Response(answer, media_type="application/json")
        except ClientDisconnect:
            client = request.client.host if request.client else "a client"
            _DISCONNECTS.say(
                f"{client} disconnected before its request to {request.url.path} was read"
            )
            return Response(status_code=400)
        except _Refused as error:
            return JSONResponse({"error": _one_line(str(error))}, status_code=error.status)
        except _TooLarge as error:
            return JSONResponse({"error": str(error)}, status_code=413)
        except InputError as error:
            return JSONResponse({"error": _one_line(str(error))}, status_code=400)
        except (TypeError, ValueError, OverflowError) as error:
            # A value of a type or size the checks above let through: still the
            # user's input, so a one-line 400, never a traceback.
            text = _one_line(str(error)) if str(error) else type(error).__name__
            return JSONResponse({"error": f"Invalid request: {text}."}, status_code=400)

    return endpoint


_Scope = MutableMapping[str, Any]
_Receive = Callable[[], Awaitable[MutableMapping[str, Any]]]
_Send = Callable[[MutableMapping[str, Any]], Awaitable[None]]


class _OwnPageOnly:
    """ASGI middleware: answer only for and from the page itself.

    ``Host`` must be one of ``hosts`` (DNS rebinding gets 421); a request that
    changes state or costs work (``POST``) must come from the page itself: a
    foreign or ``null`` ``Origin`` or a cross-site ``Sec-Fetch-Site`` gets 403,
    and a body that is not ``application/json`` (which a cross-site page cannot
    send without a preflight that this server never grants) gets 415.
    """

    def __init__(self, app: Any, hosts: frozenset[str]) -> None:
        self.app = app
        self.hosts = hosts

    async def __call__(self, scope: _Scope, receive: _Receive, send: _Send) -> None:
        if scope["type"] == "http":
            refusal = self._refusal(scope)
            if refusal is not None:
                status, message = refusal
                await JSONResponse({"error": message}, status_code=status)(scope, receive, send)
                return
        await self.app(scope, receive, send)

    def _refusal(self, scope: _Scope) -> tuple[int, str] | None:
        headers = Headers(scope=scope)
        host = headers.get("host", "").lower()
        if host not in self.hosts:
            return 421, (
                f"Invalid Host {shown(host, 60)}: this explorer answers only "
                f"{', '.join(sorted(self.hosts))}."
            )
        if scope["method"] in ("GET", "HEAD"):
            return None
        origin = headers.get("origin")
        if origin is not None and origin.lower() != f"http://{host}":
            return 403, (
                f"Invalid Origin {shown(origin, 60)}: requests come only from the explorer's "
                f"own page, http://{host}."
            )
        site = headers.get("sec-fetch-site")
        if site is not None and site not in ("same-origin", "none"):
            return 403, (
                f"Invalid Sec-Fetch-Site {shown(site, 40)}: requests come only from the "
                "explorer's own page."
            )
        kind = headers.get("content-type", "").split(";")[0].strip().lower()
        if kind != "application/json":
            return 415, (
                f"Invalid Content-Type {shown(kind, 60)}: must be application/json, as the "
                "explorer's page sends."
            )
        return None


_LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _wildcard(host: str) -> bool:
    return host in ("0.0.0.0", "::", "")


def _allowed_hosts(host: str, port: int) -> frozenset[str]:
    """The ``Host`` headers a browser sends for this explorer's page."""
    names = {host.lower()} if not _wildcard(host) else set()
    if _wildcard(host) or _is_loopback(host):
        names |= set(_LOOPBACK_NAMES)
    if _wildcard(host):  # every address of this machine: its names and theirs
        for name in {socket.gethostname(), socket.getfqdn()}:
            names.add(name.lower())
            with contextlib.suppress(OSError):
                names |= {str(info[4][0]) for info in socket.getaddrinfo(name, None)}
    bracketed = {f"[{n}]" if ":" in n and not n.startswith("[") else n for n in names}
    return frozenset(f"{name}:{port}" for name in bracketed)


async def _index(request: Request) -> Response:
    return FileResponse(STATIC / "index.html", media_type="text/html")


def create_app(*, host: str = "127.0.0.1", port: int = 8050) -> Any:
    """The explorer's application (see the module's routes).

    Parameters
    ----------
    host : str, optional
        The address it is served on; requests for any other ``Host`` are
        refused.
    port : int, optional
        The port it is served on.
    """
    app = Starlette(
        routes=[
            Route("/", _index),
            Route("/api/decide", _answer(decide_json), methods=["POST"]),
            Route("/api/examples", _answer(lambda _: {"examples": list(_examples())})),
            Route("/api/policies", _answer(lambda _: {"policies": available_policies()})),
            Route("/api/plan", _answer(_Planned(plan_json)), methods=["POST"]),
            Route("/api/solution", _answer(_Planned(solution_json)), methods=["POST"]),
            Route("/api/map", _answer(map_json), methods=["POST"]),
            Mount("/static", StaticFiles(directory=STATIC), name="static"),
        ]
    )
    return _OwnPageOnly(app, _allowed_hosts(host, port))


def _listen(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port``, or one line saying why not."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (OSError, UnicodeError) as error:
        raise InputError(
            f"Invalid host {shown(host, 60)}: not an address of this machine "
            f"({getattr(error, 'strerror', None) or error})."
        ) from None
    family, kind, proto, _, address = infos[0]
    listener = socket.socket(family, kind, proto)
    try:
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind(address)
        listener.listen(128)
    except OSError as error:
        listener.close()
        if error.errno == errno.EADDRINUSE:
            raise InputError(
                f"Invalid port {port}: already in use on {host}; give another with --port."
            ) from None
        raise InputError(
            f"Invalid host {shown(host, 60)}: cannot serve there ({error.strerror or error})."
        ) from None
    listener.set_inheritable(True)
    return listener


class _Throttled:
    """At most one log line per ``every`` seconds, counting the rest."""

    def __init__(self, every: float) -> None:
        self.every, self.last, self.skipped = every, -math.inf, 0

    def say(self, line: str) -> None:
        now = time.monotonic()
        if now - self.last < self.every:
            self.skipped += 1
            return
        more = f" (and {self.skipped:,} more since the last such line)" if self.skipped else ""
        _LOG.warning("escs explore: %s%s", line, more)
        self.last, self.skipped = now, 0


_SLOW_CLIENTS = _Throttled(10.0)
_DISCONNECTS = _Throttled(10.0)


def _protocol() -> type:
    """Uvicorn's HTTP/1.1 with a time limit on the headers."""
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class Protocol(H11Protocol):
        _headers_due: asyncio.TimerHandle | None = None

        def connection_made(self, transport: Any) -> None:
            super().connection_made(transport)
            self._await_headers()

        def _await_headers(self) -> None:
            if self._headers_due is None:
                self._headers_due = self.loop.call_later(HEADER_SECONDS, self._too_slow)

        def _too_slow(self) -> None:
            self._headers_due = None
            client = ":".join(map(str, self.client)) if self.client else "a client"
            _SLOW_CLIENTS.say(
                f"{client} sent no whole request within {HEADER_SECONDS:g} s; closed"
            )
            self.transport.close()

        def data_received(self, data: bytes) -> None:
            idle = self.cycle is None or self.cycle.response_complete
            if idle:
                self._await_headers()
            super().data_received(data)
            if self.cycle is not None and not self.cycle.response_complete:
                self._cancel_headers()

        def connection_lost(self, exc: Exception | None) -> None:
            self._cancel_headers()
            super().connection_lost(exc)

        def _cancel_headers(self) -> None:
            if self._headers_due is not None:
                self._headers_due.cancel()
                self._headers_due = None

    return Protocol


def _warm() -> None:
    """Compile the planner's kernels before the first plan needs them.

    A path that hits the barrier and one that slides on among a moving car
    use every kernel a plan can (cached on disk after the first time).  With
    the ``commonroad`` extra, the smallest CommonRoad example is planned too,
    so that the first upload waits neither for commonroad-io's import (about
    0.4 s) nor for the kernels of recorded road users.
    """
    from escs.planning.planner import Obstacle

    scenario = figure_1_scenario(steering_angles=(0.0, 0.15))
    car = Obstacle(kind="car", centre=(30.0, 12.0), heading=-1.5, speed=5.0)
    plan(dataclasses.replace(scenario, obstacles=(*scenario.obstacles, car)))
    files = [f for f in _examples().values() if f.suffix == ".xml"]
    if files:
        smallest = min(files, key=lambda f: f.stat().st_size)
        with contextlib.suppress(InputError):  # no commonroad extra: nothing more to warm
            _encoded(plan_json, {"example": smallest.name})


def serve(
    host: str = "127.0.0.1", port: int = 8050, *, browser: bool = True, say: Any = print
) -> None:
    """Serve the explorer until interrupted.

    Parameters
    ----------
    host : str, optional
        Address to bind; the loopback address by default, so that only this
        machine reaches it.
    port : int, optional
        Port, 1..65535.
    browser : bool, optional
        Open the page in the default browser.
    say : callable, optional
        Where the address is announced.

    Raises
    ------
    escs.InputError
        If the port is in use or the host is not an address of this machine;
        before anything is announced.
    KeyboardInterrupt
        When stopped by Ctrl-C (the command line exits 130).
    """
    import uvicorn

    if isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535:
        raise InputError(f"Invalid port {shown(port)}: must be a whole number in 1..65535.")
    listener = _listen(host, port)
    shown_host = "127.0.0.1" if _wildcard(host) else (f"[{host}]" if ":" in host else host)
    url = f"http://{shown_host}:{port}/"
    if _is_loopback(host):
        say(f"escs explore: serving on {url} for this machine only (loopback); Ctrl-C stops it.")
    else:
        say(
            f"escs explore: WARNING: serving on {host}:{port}, beyond loopback: every machine "
            "that can reach this one may use the explorer (it has no log-in) and make it "
            "plan; serve on 127.0.0.1 unless you mean it."
        )
        say(f"escs explore: serving on {url}; Ctrl-C stops it.")
    config = uvicorn.Config(
        create_app(host=host, port=port),
        http=_protocol(),
        log_level="warning",
        timeout_keep_alive=5,
        timeout_graceful_shutdown=5,
        lifespan="off",
    )
    server = uvicorn.Server(config)
    if browser:
        webbrowser.open(url)
    interrupted: list[int] = []
    handle_exit = server.handle_exit

    def on_signal(sig: int, frame: Any) -> None:
        interrupted.append(sig)
        handle_exit(sig, frame)

    server.handle_exit = on_signal  # type: ignore[method-assign]
    threading.Thread(target=_warm, name="escs-warm", daemon=True).start()
    try:
        server.run(sockets=[listener])
    finally:
        listener.close()
    if interrupted:
        raise KeyboardInterrupt
