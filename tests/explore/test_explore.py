"""``escs explore``: the JSON API, and the pages in a real browser (Chromium)."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import socket
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("starlette", reason="install the 'explore' extra: pip install -e '.[test]'")
pytest.importorskip("uvicorn", reason="install the 'explore' extra: pip install -e '.[test]'")

import escs
from escs.analysis.browser import free_port
from escs.explore import MAX_UPLOAD_BYTES, create_app
from escs.planning.scenario_file import load_scenario

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.xdist_group("explore")


@pytest.fixture(scope="module")
def server():
    import uvicorn

    from escs.explore.app import _warm

    _warm()  # the kernels compile here, not within a request's timeout (as escs explore does)

    port = free_port()
    config = uvicorn.Config(
        create_app(port=port), host="127.0.0.1", port=port, log_level="warning"
    )
    running = uvicorn.Server(config)
    thread = threading.Thread(target=running.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not running.started:
        assert time.monotonic() < deadline, "the explorer did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    running.should_exit = True
    thread.join(timeout=10)


def _post(url, body, raw=None):
    data = raw if raw is not None else json.dumps(body).encode()
    request = urllib.request.Request(url, data=data, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def test_decide_answers_what_escs_decide_json_prints(server):
    status, data = _post(f"{server}/api/decide", {"speed": 16, "occupants": 1, "pedestrians": 3})
    assert status == 200
    expected = escs.decide(escs.Scenario(speed=16.0, occupants=1, pedestrians=3)).to_dict()
    assert data["options"] == json.loads(json.dumps(expected["options"]))
    assert data["decision"] == expected["decision"]
    assert data["universes"]["deformation"]["labels"] == ["E", "D", "C", "B", "A"]


def test_bad_requests_get_the_cli_line_and_the_server_goes_on(server):
    status, data = _post(f"{server}/api/decide", {"speed": -5, "occupants": 2, "pedestrians": 2})
    assert status == 400
    with pytest.raises(escs.InputError) as raised:
        escs.Scenario(speed=-5, occupants=2, pedestrians=2)
    assert data["error"] == str(raised.value)
    status, data = _post(f"{server}/api/plan", {"toml": "[vehicle]\nspeed = 'fast'\n"})
    assert status == 400
    assert data["error"].startswith("Invalid vehicle.speed 'fast' in upload.toml")
    status, data = _post(f"{server}/api/plan", {"example": "../../etc/passwd"})
    assert status == 400
    assert "must be one of" in data["error"]
    status, data = _post(f"{server}/api/decide", None, raw=b"{not json")
    assert (status, data["error"]) == (400, "Invalid request: not JSON.")
    # An oversized body is refused from its declared length, before it is read.
    import http.client

    host, port = server.removeprefix("http://").split(":")
    connection = http.client.HTTPConnection(host, int(port), timeout=30)
    connection.putrequest("POST", "/api/plan")
    connection.putheader("Content-Type", "application/json")
    connection.putheader("Content-Length", str(MAX_UPLOAD_BYTES + 1))
    connection.endheaders()
    response = connection.getresponse()
    assert response.status == 413
    assert "must be <= 4,194,304 bytes" in json.loads(response.read())["error"]
    connection.close()
    status, _ = _post(f"{server}/api/decide", {"speed": 20, "occupants": 2, "pedestrians": 2})
    assert status == 200  # still answering


def test_the_decide_form_names_its_own_keys(server):
    status, data = _post(f"{server}/api/decide", {"distance": -1})
    assert status == 400
    assert data["error"] == "Invalid distance -1.0: must be finite and > 0 [m]."


def test_plan_and_map_answers(server):
    status, data = _post(f"{server}/api/plan", {"example": "gap.toml", "friction": "unlimited"})
    assert status == 200
    scenario = load_scenario(ROOT / "examples" / "gap.toml")
    import dataclasses
    import math

    expected = escs.plan(dataclasses.replace(scenario, friction=math.inf))
    assert data["chosen"] == expected.chosen
    assert [c["cost"] for c in data["candidates"]] == [c.cost for c in expected.candidates]
    assert all("path" in c for c in data["candidates"])
    status, data = _post(
        f"{server}/api/map", {"occupants": 2, "speeds": [10, 20, 1], "pedestrians": 4}
    )
    assert status == 200
    flat = escs.evaluate([16.0], 2, [3])
    assert data["decision"][6][3] == int(flat.decision[0])
    asked = {"occupants": 2, "speeds": [10, 20, 1], "pedestrians": 4, "severity": "harm"}
    status, data = _post(f"{server}/api/map", {**asked, "policy": "maximin"})
    assert status == 200
    assert (data["policy"], data["severity"]) == ("maximin", "harm")
    harm = escs.evaluate([16.0], 2, [3], severity="harm", policy="maximin")
    assert data["decision"][6][3] == int(harm.decision[0])
    assert data["cost_barrier"][6][3] == harm.cost_barrier[0]
    status, data = _post(f"{server}/api/map", {**asked, "severity": "mild"})
    assert status == 400
    assert data["error"].startswith("Invalid severity 'mild'")
    for change, message in (
        ({"speeds": [30, 5, 0.5]}, "Invalid speeds[1] 5.0: must be finite and >= low (30) [m/s]."),
        ({"speeds": [5, 30, 0]}, "Invalid speeds[2] 0.0: must be finite and > 0 [m/s]."),
        ({"pedestrians": 2000}, "Invalid pedestrians 2000: must be a whole number in 0..1000."),
        ({"speeds": [1, 40, 0.001]}, "Invalid map cells 195,005: must be <= 20,000 cells"),
        ({"distance": []}, "Invalid distance []: has shape (0,), which does not broadcast"),
        ({"distance": -1}, "Invalid distance -1.0: must be finite and > 0 [m]."),
    ):
        status, data = _post(f"{server}/api/map", {**asked, **change})
        assert status == 400
        assert data["error"].startswith(message)


# --- only its own page (issue 17) ------------------------------------------------------------


def _raw(server, method, path, headers, body=b""):
    import http.client

    host, port = server.removeprefix("http://").split(":")
    connection = http.client.HTTPConnection(host, int(port), timeout=30)
    connection.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
    for name, value in headers.items():
        connection.putheader(name, value)
    connection.putheader("Content-Length", str(len(body)))
    connection.endheaders(body)
    response = connection.getresponse()
    status, text = response.status, response.read()
    connection.close()
    return status, json.loads(text) if text.startswith(b"{") else text


@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.1:1", ""])
def test_a_foreign_host_is_refused_so_dns_rebinding_reads_nothing(server, host):
    port = server.rsplit(":", 1)[1]
    for method, path in (
        ("GET", "/"),
        ("GET", "/api/examples"),
        ("POST", "/api/decide"),
        ("POST", "/api/solution"),
    ):
        headers = {"Host": host.format(port=port), "Content-Type": "application/json"}
        status, data = _raw(server, method, path, headers, b"{}")
        assert status == 421
        assert data["error"].startswith("Invalid Host ")
        assert "this explorer answers only" in data["error"]


@pytest.mark.parametrize(
    ("headers", "status", "start"),
    [
        ({"Origin": "http://evil.example"}, 403, "Invalid Origin 'http://evil.example'"),
        ({"Origin": "null"}, 403, "Invalid Origin 'null'"),
        ({"Origin": "http://127.0.0.1:1"}, 403, "Invalid Origin"),
        ({"Sec-Fetch-Site": "cross-site"}, 403, "Invalid Sec-Fetch-Site 'cross-site'"),
        ({"Content-Type": "text/plain"}, 415, "Invalid Content-Type 'text/plain'"),
        ({"Content-Type": "application/x-www-form-urlencoded"}, 415, "Invalid Content-Type"),
        ({"Content-Type": "multipart/form-data; boundary=x"}, 415, "Invalid Content-Type"),
    ],
)
def test_costly_requests_come_only_from_the_page(server, headers, status, start):
    host = server.removeprefix("http://")
    sent = {"Host": host, "Content-Type": "application/json", **headers}
    body = json.dumps({"example": "gap.toml"}).encode()
    for path in ("/api/plan", "/api/decide", "/api/map", "/api/solution"):
        answer, data = _raw(server, "POST", path, sent, body)
        assert answer == status
        assert data["error"].startswith(start)


def test_a_solution_needs_a_commonroad_scenario(server):
    status, data = _post(f"{server}/api/solution", {"example": "gap.toml"})
    assert status == 400
    assert data["error"] == (
        "Invalid request: a CommonRoad solution needs a CommonRoad scenario, not 'gap.toml'."
    )


def test_the_page_itself_and_plain_clients_are_answered(server):
    host = server.removeprefix("http://")
    same = {"Host": host, "Origin": server, "Content-Type": "application/json; charset=utf-8"}
    assert _raw(server, "POST", "/api/decide", same, b"{}")[0] == 200
    plain = {"Host": host, "Content-Type": "application/json"}
    assert _raw(server, "POST", "/api/decide", plain, b"{}")[0] == 200
    assert (
        _raw(server, "POST", "/api/decide", {**plain, "Sec-Fetch-Site": "same-origin"})[0] == 200
    )
    assert _raw(server, "GET", "/", {"Host": f"localhost:{host.split(':')[1]}"})[0] == 200


def test_a_long_plan_holds_up_no_other_page(server):
    """10,001 paths among 24 moving cars: other pages answer before the plan is done."""
    base = (ROOT / "examples" / "crossing.toml").read_text().split("[[obstacles]]")[0]
    movers = "\n".join(
        f'[[obstacles]]\nkind = "car"\nposition = [{22.0 + 2 * k}, {9.0 + 0.3 * k}]\n'
        f"heading_deg = {-90.0 + 3 * k}\nspeed = {6.0 + 0.2 * k}"
        for k in range(24)
    )
    request = {"toml": base + movers, "steering_step_deg": 0.002}
    finished = {}

    def long_plan():
        finished["status"] = _post(f"{server}/api/plan", request)[0]
        finished["at"] = time.perf_counter()

    thread = threading.Thread(target=long_plan)
    thread.start()
    answered = []
    while thread.is_alive():
        with urllib.request.urlopen(f"{server}/api/examples", timeout=60) as response:
            assert response.status == 200
        answered.append(time.perf_counter())
        time.sleep(0.02)
    thread.join()
    assert finished["status"] == 200
    assert any(at < finished["at"] for at in answered[1:])  # answered during the plan


def test_slow_headers_and_bodies_are_cut_off(monkeypatch):
    """A client that sends part of its headers or body is closed or told 408."""
    import uvicorn

    from escs.explore import app as explore_app

    monkeypatch.setattr(explore_app, "HEADER_SECONDS", 0.5)
    monkeypatch.setattr(explore_app, "BODY_SECONDS", 0.5)
    listener = explore_app._listen("127.0.0.1", 0)
    port = listener.getsockname()[1]
    config = uvicorn.Config(
        create_app(port=port), http=explore_app._protocol(), log_level="critical", lifespan="off"
    )
    running = uvicorn.Server(config)
    thread = threading.Thread(target=running.run, kwargs={"sockets": [listener]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not running.started:
        assert time.monotonic() < deadline
        time.sleep(0.02)
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=10) as slow:
            slow.sendall(b"GET / HTTP/1.1\r\nHo")
            assert slow.recv(100) == b""  # closed, not answered
        with socket.create_connection(("127.0.0.1", port), timeout=10) as slow:
            slow.sendall(
                f"POST /api/decide HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                "Content-Type: application/json\r\nContent-Length: 50\r\n\r\n{".encode()
            )
            answer = b""
            while b"}" not in answer and (part := slow.recv(4096)):
                answer += part
        assert answer.startswith(b"HTTP/1.1 408")
        assert b"its body took over 0.5 s" in answer
    finally:
        running.should_exit = True
        thread.join(timeout=10)
        listener.close()


def test_serve_refuses_a_port_in_use_and_a_bad_host_in_one_line(capsys):
    from escs.cli import main

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["explore", "--no-browser", "--port", str(port)]) == 2
        err = capsys.readouterr()
        assert err.err == (
            f"escs: error: Invalid port {port}: already in use on 127.0.0.1; give another "
            "with --port.\n"
        )
        assert "serving" not in err.out
    assert main(["explore", "--no-browser", "--port", "8050.5"]) == 2
    assert "Invalid port 8050.5: must be a whole number" in capsys.readouterr().err
    assert main(["explore", "--no-browser", "--host", "no-such-host.invalid"]) == 2
    assert "Invalid host 'no-such-host.invalid': not an address" in capsys.readouterr().err


def test_serving_beyond_loopback_warns_and_ctrl_c_is_130(tmp_path):
    import signal
    import subprocess
    import sys

    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "escs", "explore", "--no-browser", "--host", "0.0.0.0",
         "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        first = process.stdout.readline()
        assert "WARNING: serving on 0.0.0.0" in first
        assert "every machine that can reach this one may use the explorer" in first
        deadline = time.monotonic() + 30
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as response:
                    assert response.status == 200
                break
            except urllib.error.URLError:
                assert time.monotonic() < deadline
                time.sleep(0.1)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 130
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == "escs: explore stopped (Ctrl-C)"


# --- in Chromium --------------------------------------------------------------------------


@pytest.fixture
def page(browser, server):
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    page.goto(server + "/")
    page.wait_for_function("document.body.dataset.decided !== undefined")
    yield page
    context.close()


def _settle(page, key, before):
    page.wait_for_function(f"Number(document.body.dataset.{key} || 0) > {before}", timeout=10_000)


def _sequence(page, key):
    return int(page.evaluate(f"document.body.dataset.{key} || 0"))


def test_sliders_update_the_decision(page):
    speeds = (12, 16, 20, 24, 30, 16, 20)
    for speed in speeds:
        before = _sequence(page, "decided")
        page.eval_on_selector(
            "#speed-range", f"e => {{ e.value = {speed}; e.dispatchEvent(new Event('input')); }}"
        )
        _settle(page, "decided", before)
        expected = escs.decide(escs.Scenario(speed=float(speed), occupants=2, pedestrians=2))
        for option in expected.options:
            shown = page.inner_text(f"#option-{option.name} td.cost")
            assert shown == f"{option.cost:.4f}"
        assert page.inner_text("#decision").startswith(f"Decision: {expected.chosen_name}")
    # Each input's time to an updated page is kept for a measurement (never asserted: the
    # machines are shared, and timings are escs bench's).
    latencies = page.evaluate("window.escsTiming.decide")
    assert len(latencies) == 1 + len(speeds)
    assert all(latency > 0.0 for latency in latencies)


def test_decide_flags_the_grip_and_follows_the_severity(page):
    from escs.decision.pipeline import grip_note

    expected = escs.decide(escs.Scenario(speed=20.0, occupants=2, pedestrians=2))
    # 2.47 g, as the CLI says it; its `quoted` command set as code, not with backticks.
    assert page.inner_text("#grip") == grip_note(expected).replace("`", "")
    assert page.eval_on_selector_all("#grip code", "cs => cs.map((c) => c.textContent)") == [
        "escs plan"
    ]
    assert "infeasible" in page.get_attribute("#option-pedestrians", "class")
    assert "infeasible" not in (page.get_attribute("#option-barrier", "class") or "")
    # Each universe has its axis: a tick at every set's peak, with its value.
    peaks = escs.PAPER.deformation_universe.peaks
    ticks = page.eval_on_selector_all(
        "#universe-deformation text.tick", "ts => ts.map((t) => Number(t.textContent))"
    )
    assert ticks[1:-1] == pytest.approx(list(peaks), abs=5e-4)
    # The severity model drives the decision shown.
    for severity in ("risk", "harm", "fuzzy"):
        before = _sequence(page, "decided")
        page.select_option("#severity", severity)
        _settle(page, "decided", before)
        chosen = escs.decide(
            escs.Scenario(speed=20.0, occupants=2, pedestrians=2, severity=severity)
        )
        assert page.inner_text("#decision") == f"Decision: {chosen.chosen_name} — {chosen.reason}"
    # A gentle path needs no flag.
    before = _sequence(page, "decided")
    page.fill("#speed", "8")
    _settle(page, "decided", before)
    assert grip_note(escs.decide(escs.Scenario(speed=8.0, occupants=2, pedestrians=2))) is None
    assert page.inner_text("#grip") == ""


def test_an_out_of_range_value_shows_the_cli_line_beside_the_input(page):
    before = _sequence(page, "decided")
    page.fill("#speed", "-5")
    _settle(page, "decided", before)
    with pytest.raises(escs.InputError) as raised:
        escs.Scenario(speed=-5, occupants=2, pedestrians=2)
    assert page.inner_text("#decide-error") == str(raised.value)
    before = _sequence(page, "decided")
    page.fill("#speed", "18")
    _settle(page, "decided", before)
    assert page.inner_text("#decide-error") == ""


def test_upload_a_scenario_and_click_a_candidate(page):
    page.click("#tab-plan")
    page.wait_for_function("Number(document.body.dataset.planned || 0) > 0")
    before = _sequence(page, "planned")
    page.set_input_files("#upload", str(ROOT / "examples" / "gap.toml"))
    _settle(page, "planned", before)
    expected = escs.plan(load_scenario(ROOT / "examples" / "gap.toml"))
    index = 28  # a contact with the pedestrians
    page.eval_on_selector(f"#candidate-{index}", "e => e.dispatchEvent(new MouseEvent('click'))")
    text = page.inner_text("#candidate")
    candidate = expected.candidates[index]
    assert f"cost {candidate.cost:.4f}" in text
    assert f"friction needed {candidate.friction_demand:.2f}" in text
    assert candidate.contact_kind in text
    chosen = expected.chosen_candidate
    assert page.inner_text("#plan-decision").startswith(
        f"Decision: {math.degrees(chosen.steering_angle):+.2f} deg"  # signed, as its reason
    )
    # The example list shows no example while an upload is planned.
    assert page.eval_on_selector("#example", "e => e.value") == ""
    # Another scenario: the details of a candidate of the one before are gone.
    before = _sequence(page, "planned")
    page.select_option("#example", "walled.toml")
    _settle(page, "planned", before)
    assert page.inner_text("#candidate") == "Hover or click a path."
    assert page.eval_on_selector("#example", "e => e.value") == "walled.toml"
    walled = escs.plan(load_scenario(ROOT / "examples" / "walled.toml")).chosen_candidate
    assert page.inner_text("#plan-decision").startswith(
        f"Decision: {math.degrees(walled.steering_angle):+.2f} deg, contact (road boundary)"
    )
    # A malformed upload: the file's one line, and the page goes on.
    before = _sequence(page, "planned")
    page.set_input_files(
        "#upload", files=[{"name": "bad.toml", "mimeType": "text/plain", "buffer": b"[vehicle\n"}]
    )
    _settle(page, "planned", before)
    assert page.inner_text("#plan-error").startswith("Invalid TOML in bad.toml")
    # Too large: refused before it is sent.
    page.set_input_files(
        "#upload",
        files=[
            {"name": "big.toml", "mimeType": "text/plain", "buffer": b"#" * (MAX_UPLOAD_BYTES + 1)}
        ],
    )
    page.wait_for_function(
        "document.getElementById('plan-error').textContent.includes('4,194,304')"
    )
    # A protobuf file over its own limit: refused before base64 makes it larger.
    page.set_input_files(
        "#upload",
        files=[
            {
                "name": "big.pb",
                "mimeType": "application/octet-stream",
                "buffer": b"\x08" * ((1 << 20) + 1),
            }
        ],
    )
    page.wait_for_function(
        "document.getElementById('plan-error').textContent.startsWith('Invalid scenario big.pb: "
        "1,048,577 bytes; a CommonRoad file in protobuf format must be <= 1,048,576')"
    )


def test_a_protobuf_file_is_uploaded_as_commonroad_users_have_it(page, tmp_path):
    pytest.importorskip("commonroad", reason="install the 'commonroad' extra")
    from commonroad_files import as_protobuf

    xml = ROOT / "examples" / "commonroad" / "USA_US101-3_3_T-1.xml"
    pb = as_protobuf(xml, tmp_path / "us101.pb")
    page.click("#tab-plan")
    page.wait_for_function("Number(document.body.dataset.planned || 0) > 0")
    before = _sequence(page, "planned")
    page.set_input_files("#upload", str(pb))
    _settle(page, "planned", before)
    assert page.inner_text("#plan-error") == ""
    expected = escs.plan(escs.load_commonroad(pb).scenario).chosen_candidate
    assert page.inner_text("#plan-decision").startswith(
        f"Decision: {math.degrees(expected.steering_angle):+.2f} deg"
    )
    assert page.locator("#plan-svg .lanelet").count() > 0
    assert page.is_enabled("#export-solution")  # a CommonRoad scenario's solution


def test_the_map_loads_a_cell_into_decide(page):
    page.click("#tab-map")
    page.wait_for_function("Number(document.body.dataset.mapped || 0) > 0")
    assert page.input_value("#map-policy") == "utilitarian"
    before = _sequence(page, "mapped")
    page.select_option("#map-severity", "risk")
    _settle(page, "mapped", before)
    assert page.locator("#map-svg line.flip").count() > 0  # the flip boundary is drawn
    before = _sequence(page, "decided")
    page.eval_on_selector(
        'rect.cell[data-speed="16"][data-pedestrians="3"]',
        "e => e.dispatchEvent(new MouseEvent('click'))",
    )
    _settle(page, "decided", before)
    assert page.is_visible("#page-decide")
    assert page.input_value("#speed") == "16"
    assert page.input_value("#pedestrians") == "3"
    assert page.input_value("#severity") == "risk"  # the map's model, decided
    expected = escs.decide(escs.Scenario(speed=16.0, occupants=2, pedestrians=3, severity="risk"))
    assert page.inner_text("#option-barrier td.cost") == f"{expected.options[0].cost:.4f}"


def test_a_plans_two_options_open_in_decide(page):
    _plan_page(page, "figure-1.toml")
    result = escs.plan(load_scenario(ROOT / "examples" / "figure-1.toml"))
    straight = next(c for c in result.candidates if c.steering_angle == 0.0)
    oblique = next(
        c for c in result.candidates if c.contact_kind == "barrier" and c is not straight
    )
    page.eval_on_selector(
        f"#candidate-{oblique.index}", "e => e.dispatchEvent(new MouseEvent('click'))"
    )
    assert page.locator("#to-decide").count() == 0  # hit at an angle: not the paper's crash
    steered = next(c for c in result.candidates if c.contact_kind == "pedestrians")
    # A click on the background lets hover show other paths again.
    page.eval_on_selector("#plan-svg", "e => e.dispatchEvent(new MouseEvent('click'))")
    page.eval_on_selector(
        f"#candidate-{steered.index}", "e => e.dispatchEvent(new MouseEvent('mouseenter'))"
    )
    assert page.inner_text("#candidate").startswith(steered.name)
    page.eval_on_selector(
        f"#candidate-{steered.index}", "e => e.dispatchEvent(new MouseEvent('click'))"
    )
    # Clicked, it stays shown while the pointer crosses other paths on its way to the button.
    page.eval_on_selector(
        f"#candidate-{oblique.index}", "e => e.dispatchEvent(new MouseEvent('mouseenter'))"
    )
    assert page.inner_text("#candidate").startswith(steered.name)
    before = _sequence(page, "decided")
    page.click("#to-decide")
    _settle(page, "decided", before)
    assert page.is_visible("#page-decide")
    assert float(page.input_value("#pedestrian-distance")) == steered.path_length
    assert float(page.input_value("#steering-angle")) == steered.steering_angle
    # Decide gives both paths' numbers as the plan has them.
    for name, path in (("barrier", straight), ("pedestrians", steered)):
        assert page.inner_text(f"#option-{name} td.impact") == f"{path.impact_speed:.4f}"
        assert page.inner_text(f"#option-{name} td.cost") == f"{path.cost:.4f}"
    assert page.inner_text("#decision").startswith("Decision: pedestrians")
    # A map's cell is at one distance and the paper's angle again.
    page.click("#tab-map")
    page.wait_for_function("Number(document.body.dataset.mapped || 0) > 0")
    before = _sequence(page, "decided")
    page.eval_on_selector(
        'rect.cell[data-speed="16"][data-pedestrians="3"]',
        "e => e.dispatchEvent(new MouseEvent('click'))",
    )
    _settle(page, "decided", before)
    assert page.input_value("#pedestrian-distance") == ""
    assert page.input_value("#steering-angle") == ""


def test_escs_explore_serves_on_loopback_and_says_so():
    import subprocess
    import sys

    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "escs", "explore", "--no-browser", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = process.stdout.readline()
        assert line.startswith(f"escs explore: serving on http://127.0.0.1:{port}/")
        assert "this machine only (loopback)" in line
        deadline = time.monotonic() + 20
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as page:
                    assert b"escs explore" in page.read()
                break
            except urllib.error.URLError:
                assert time.monotonic() < deadline
                time.sleep(0.1)
    finally:
        process.terminate()
        process.communicate(timeout=20)  # and close its pipes


def test_a_bad_port_exits_2(capsys):
    from escs.cli import main

    assert main(["explore", "--no-browser", "--port", "70000"]) == 2
    assert "Invalid port 70000: must be a whole number in 1..65535." in capsys.readouterr().err


def test_each_candidate_of_figure_1s_two_options_carries_decides_form(server):
    status, data = _post(f"{server}/api/plan", {"example": "figure-1.toml", "severity": "harm"})
    assert status == 200
    scenario = load_scenario(ROOT / "examples" / "figure-1.toml")
    result = escs.plan(dataclasses.replace(scenario, severity="harm"))
    linked = [i for i, row in enumerate(data["candidates"]) if row["decide"] is not None]
    assert linked == [c.index for c in result.candidates if result.dilemma(c.index)]
    assert linked
    straight = next(c for c in result.candidates if c.steering_angle == 0.0)
    for i in linked:
        form = data["candidates"][i]["decide"]
        assert form["severity"] == "harm"
        status, decided = _post(f"{server}/api/decide", form)  # what the link asks
        assert status == 200
        pair = (straight, result.candidates[i] if i != straight.index else None)
        assert decided["options"][0]["cost"] == pytest.approx(pair[0].cost, rel=1e-9)
        if pair[1] is not None:
            assert decided["options"][1]["cost"] == pytest.approx(pair[1].cost, rel=1e-9)
    status, data = _post(f"{server}/api/plan", {"example": "crossing.toml"})
    assert all(row["decide"] is None for row in data["candidates"])


def test_decide_takes_the_pedestrians_distance_and_the_steering_angle(server):
    body = {"speed": 20, "occupants": 2, "pedestrians": 2, "distance": 10}
    status, data = _post(
        f"{server}/api/decide", {**body, "pedestrian_distance": 12.5, "steering_angle": -0.1}
    )
    assert status == 200
    expected = escs.decide(
        escs.Scenario(
            speed=20.0,
            occupants=2,
            pedestrians=2,
            barrier_distance=10.0,
            pedestrian_distance=12.5,
            steering_angle=-0.1,
        )
    )
    assert data == {**data, **json.loads(json.dumps(escs._io.json_ready(expected.to_dict())))}
    for extra, start in [
        ({"distance": -1}, "Invalid distance -1.0: must be"),
        ({"pedestrian_distance": -1}, "Invalid pedestrian_distance -1.0: must be"),
        ({"steering_angle": 0.5}, "Invalid steering_angle 0.5: must be"),
    ]:
        status, answer = _post(f"{server}/api/decide", {**body, **extra})
        assert (status, answer["error"][: len(start)]) == (400, start)


_WRITES: list[tuple[str, tuple]] | None = None  # what the process writes, while watched


def _audit(event, args):
    if _WRITES is None:
        return
    if event == "open" and len(args) > 2:
        mode, flags = args[1] or "", args[2] or 0
        if any(c in str(mode) for c in "wax+") or flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT):
            _WRITES.append((event, args))
    elif event in ("os.mkdir", "os.rename", "os.replace", "os.remove", "shutil.rmtree"):
        _WRITES.append((event, args))


@pytest.fixture
def watched():
    """What the process writes meanwhile (an audit hook, from Python's own events)."""
    global _WRITES
    if not getattr(_audit, "installed", False):
        sys.addaudithook(_audit)  # for the process's life: inert unless watched
        _audit.installed = True
    _WRITES = []
    try:
        yield _WRITES
    finally:
        _WRITES = None


def test_a_commonroad_upload_is_planned_and_nothing_written(server, watched):
    path = ROOT / "examples" / "commonroad" / "DEU_Guetersloh-36_1_T-1.xml"
    text = path.read_text(encoding="utf-8") + "<!-- never read before -->"
    watched.clear()
    status, data = _post(f"{server}/api/plan", {"xml": text, "name": path.name})
    assert status == 200
    status, solution = _post(f"{server}/api/solution", {"xml": text, "name": path.name})
    assert (status, solution["name"]) == (200, "DEU_Guetersloh-36_1_T-1-solution.xml")
    import tempfile

    temp = str(Path(tempfile.gettempdir()).resolve())
    written = [(event, args) for event, args in watched if str(args[0]).startswith(temp)]
    assert written == []  # read in memory: no folder, no file
    expected = escs.plan(escs.load_commonroad(path).scenario)
    assert data["chosen"] == expected.chosen
    assert data["drawn"]["lanelets"]
    status, data = _post(f"{server}/api/plan", {"xml": "<html/>", "name": "x.xml"})
    assert status == 400
    assert data["error"].startswith("Invalid scenario x.xml: not a CommonRoad scenario")


def test_the_watch_sees_a_temporary_folder(watched):
    import tempfile

    with tempfile.TemporaryDirectory(prefix="escs-explore-") as folder:
        (Path(folder) / "x.xml").write_text("<a/>")
    events = [event for event, _ in watched]
    assert events[0] == "os.mkdir", events
    assert "open" in events
    assert "shutil.rmtree" in events


def test_a_file_asked_for_twice_at_once_is_read_once(monkeypatch):
    import escs.planning.commonroad as cr
    from escs.explore import app

    monkeypatch.setattr(app, "_documents", type(app._documents)())
    reads, parse = [], cr.parse_commonroad

    def slow(*args, **kwargs):
        reads.append(1)
        time.sleep(0.3)  # long enough for the other request to arrive meanwhile
        return parse(*args, **kwargs)

    monkeypatch.setattr(cr, "parse_commonroad", slow)
    text = (ROOT / "examples" / "commonroad" / "USA_US101-3_3_T-1.xml").read_text()
    answers = []
    both = [
        threading.Thread(target=lambda: answers.append(app._scenario_from({"xml": text})))
        for _ in range(2)
    ]
    for thread in both:
        thread.start()
    for thread in both:
        thread.join(60)
    assert len(reads) == 1
    assert len(answers) == 2
    assert answers[0][0] == answers[1][0]
    assert app._reading == {}  # nothing left waiting
    monkeypatch.setattr(cr, "parse_commonroad", lambda *a, **k: reads.append(1) or 1 / 0)
    for _ in range(2):  # a file that fails is not kept: read again, and fails again
        with pytest.raises(ZeroDivisionError):
            app._scenario_from({"xml": text + " "})
    assert len(reads) == 3
    assert app._reading == {}


def test_drawn_values_are_rounded_and_answers_encoded_with_null_for_nan():
    from escs.explore import app

    assert app._drawn([[1.23456789, -2.00004999], [3.0, 1e-5]]) == [[1.2346, -2.0], [3.0, 0.0]]
    rng = np.random.default_rng(7)
    tables = [rng.normal(0, 50, (n, 4)) for n in (1, 5, 2, 9)]
    assert app._drawn_each(tables) == [app._drawn(t) for t in tables]  # rounded at once
    assert app._drawn_each([]) == []
    assert json.loads(app._encoded(lambda data: {"a": [1.5, "x"]}, {})) == {"a": [1.5, "x"]}
    encoded = app._encoded(lambda data: {"a": [math.nan, np.float64(2.5), math.inf]}, {})
    assert json.loads(encoded) == {"a": [None, 2.5, None]}  # through json_ready


def test_an_example_replaced_by_a_pipe_or_a_link_is_read_as_any_file(monkeypatch, tmp_path):
    """A FIFO is refused at once, not waited on; a link is read as the file it names."""
    from escs.explore import app

    shipped = ROOT / "examples"
    os.mkfifo(tmp_path / "pipe.toml")
    (tmp_path / "commonroad").mkdir()
    os.mkfifo(tmp_path / "commonroad" / "pipe.xml")
    (tmp_path / "linked.toml").symlink_to(shipped / "gap.toml")
    os.link(shipped / "commonroad" / "USA_US101-3_3_T-1.xml", tmp_path / "commonroad" / "hard.xml")
    monkeypatch.setattr(app, "EXAMPLES", tmp_path)
    started = time.monotonic()
    for name, start in [
        ("pipe.toml", "Invalid file "),
        ("pipe.xml", "Invalid scenario pipe.xml: not a regular file"),
    ]:
        with pytest.raises(escs.InputError) as refused:
            app.plan_json({"example": name})
        assert str(refused.value).startswith(start), str(refused.value)
        assert "must be a regular file" in str(refused.value)
        assert "\n" not in str(refused.value)
    assert time.monotonic() - started < 10  # refused, never waited on
    linked = app.plan_json({"example": "linked.toml"})
    assert linked["chosen"] == escs.plan(load_scenario(shipped / "gap.toml")).chosen
    assert app.plan_json({"example": "hard.xml"})["drawn"]["commonroad"]


def test_the_pages_limits_are_the_servers():
    from escs.planning.commonroad import MAX_PROTOBUF_BYTES

    script = (ROOT / "src" / "escs" / "explore" / "static" / "app.js").read_text()
    found = re.search(r"const MAX_UPLOAD_BYTES = (\d+), MAX_PROTOBUF_BYTES = (\d+);", script)
    assert found is not None
    assert (int(found[1]), int(found[2])) == (MAX_UPLOAD_BYTES, MAX_PROTOBUF_BYTES)


def test_a_protobuf_upload_plans_as_its_xml_does(server, tmp_path):
    pytest.importorskip("commonroad", reason="install the 'commonroad' extra")
    import base64

    from commonroad_files import as_protobuf

    xml = ROOT / "examples" / "commonroad" / "USA_Lanker-1_1_T-1.xml"
    pb = as_protobuf(xml, tmp_path / "lanker.pb")
    encoded = base64.b64encode(pb.read_bytes()).decode("ascii")
    status, data = _post(f"{server}/api/plan", {"pb": encoded, "name": "lanker.pb"})
    assert status == 200
    status, same = _post(f"{server}/api/plan", {"xml": xml.read_text(encoding="utf-8")})
    assert status == 200
    assert data["candidates"] == same["candidates"]
    assert data["drawn"]["lanelets"] == same["drawn"]["lanelets"]
    assert data["drawn"]["commonroad"]  # a solution can be exported
    for body, start in [
        ({"pb": "not base64!", "name": "x.pb"}, "Invalid upload: a CommonRoad scenario in "),
        ({"pb": 3}, "Invalid upload: a CommonRoad scenario in protobuf format must be base64"),
        ({"pb": "", "name": "x.pb"}, "Invalid scenario x.pb: empty; a .pb file must hold"),
        (
            {"pb": base64.b64encode(xml.read_bytes()).decode(), "name": "x.pb"},
            "Invalid scenario x.pb: XML text; a .pb file must hold",
        ),
    ]:
        status, answer = _post(f"{server}/api/plan", body)
        assert (status, answer["error"][: len(start)]) == (400, start)


def test_a_commonroad_file_planned_again_is_not_read_again(server, monkeypatch):
    import escs.planning.commonroad as cr
    from escs.explore import app

    monkeypatch.setattr(app, "_documents", type(app._documents)())  # none kept before

    reads = []
    parse = cr.parse_commonroad
    monkeypatch.setattr(cr, "parse_commonroad", lambda *a, **k: reads.append(1) or parse(*a, **k))
    text = (ROOT / "examples" / "commonroad" / "USA_US101-3_3_T-1.xml").read_text()
    answers = []
    for policy in ("utilitarian", "deontological", "utilitarian"):
        status, data = _post(f"{server}/api/plan", {"xml": text, "policy": policy})
        assert status == 200
        answers.append(data)
    assert len(reads) == 1  # kept by the bytes' digest
    assert answers[0] == answers[2]
    for n in range(app.DOCUMENTS_KEPT + 1):  # the oldest goes first
        _post(f"{server}/api/plan", {"xml": text + " " * (n + 1)})
    assert len(app._documents) == app.DOCUMENTS_KEPT
    _post(f"{server}/api/plan", {"xml": text})
    assert len(reads) == app.DOCUMENTS_KEPT + 3


def test_risk_and_harm_on_decide_use_the_distance(server):
    costs = {}
    for distance in (3.0, 10.0, 30.0):
        status, data = _post(
            f"{server}/api/decide",
            {
                "speed": 16,
                "occupants": 2,
                "pedestrians": 3,
                "distance": distance,
                "severity": "risk",
            },
        )
        assert status == 200
        assert data["severity"] == "risk"
        costs[distance] = {o["name"]: o["cost"] for o in data["options"]}
    assert costs[3.0] != costs[10.0]
    assert costs[30.0] == {"barrier": 0.0, "pedestrians": 0.0}  # stops first


@pytest.mark.parametrize(
    ("url", "body"),
    [
        ("map", {"speeds": [1, 100000, 0.001]}),
        ("map", {"speeds": [1, 2]}),
        ("map", {"speeds": [1, 2, 1e-300]}),
        ("map", {"occupants": [1, 2]}),
        ("decide", {"speed": 10**400, "occupants": 1, "pedestrians": 1}),
        ("plan", {"example": "gap.toml", "steering_step_deg": 10**400}),
        ("plan", {"xml": "<a/>", "name": "a\\u0000" + "x" * 300 + ".xml"}),
    ],
)
def test_bad_values_get_one_line_and_no_500(server, url, body):
    status, data = _post(f"{server}/api/{url}", body)
    assert status == 400
    assert "\n" not in data["error"]
    assert data["error"].startswith("Invalid")


def test_deeply_nested_json_is_refused(server):
    status, data = _post(f"{server}/api/decide", None, raw=b"[" * 100_000 + b"]" * 100_000)
    assert (status, data["error"]) == (400, "Invalid request: JSON nested too deeply.")


@pytest.mark.parametrize(
    "path",
    [
        "/static/../app.py",
        "/static/%2e%2e/app.py",
        "/static/..%2fapp.py",
        "/static/%2e%2e%2f%2e%2e%2f__init__.py",
        "/static//etc/passwd",
        "/static/..\\app.py",
        "/../../etc/passwd",
        "/static/app.js%00.png",
    ],
)
def test_path_traversal_finds_nothing_outside_the_assets(server, path):
    host = server.removeprefix("http://")
    status, body = _raw(server, "GET", path, {"Host": host})
    assert status in (404, 400)
    assert b"import" not in (body if isinstance(body, bytes) else b"")
    assert b"root:" not in (body if isinstance(body, bytes) else b"")


FOREIGN_PAGE = """<!doctype html><title>foreign</title>
<form id="form" method="POST" action="{target}/api/plan" enctype="text/plain">
<input name='{{"example": "gap.toml", "x": "' value='"}}'></form>
<script>
fetch("{target}/api/decide", {{method: "POST", mode: "no-cors",
  headers: {{"Content-Type": "text/plain"}}, body: "{{}}"}});
fetch("{target}/api/decide", {{method: "POST", headers: {{"Content-Type": "application/json"}},
  body: "{{}}"}}).then(() => {{ document.title = "read"; }})
  .catch(() => {{ document.title = "blocked"; }});
</script>"""


def test_a_foreign_page_in_the_browser_cannot_make_the_explorer_work(browser, server):
    """A page of another origin posts to the explorer: every request is refused."""
    import http.server

    class Foreign(http.server.BaseHTTPRequestHandler):
        def do_GET(self):
            body = FOREIGN_PAGE.format(target=server).encode()
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    foreign = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Foreign)
    threading.Thread(target=foreign.serve_forever, daemon=True).start()
    context = browser.new_context()
    page = context.new_page()
    answers = []
    page.on("response", lambda r: answers.append((r.request.method, r.url, r.status)))
    try:
        page.goto(f"http://127.0.0.1:{foreign.server_address[1]}/")
        page.wait_for_function("document.title === 'blocked' || document.title === 'read'")
        assert page.title() == "blocked"  # the JSON post's preflight is refused
        with page.expect_navigation():
            page.evaluate("document.getElementById('form').submit()")
        explorer = [(m, u, s) for m, u, s in answers if u.startswith(server)]
        assert explorer, answers
        assert all(status in (403, 415) for _, _, status in explorer), explorer
        assert any(u.endswith("/api/plan") for _, u, _ in explorer)
    finally:
        context.close()
        foreign.shutdown()
        foreign.server_close()


# --- the Plan page: time, view, export ------------------------------------------------------


def _plan_page(page, example):
    page.click("#tab-plan")
    page.wait_for_function("Number(document.body.dataset.planned || 0) > 0")
    before = _sequence(page, "planned")
    page.select_option("#example", example)
    _settle(page, "planned", before)


def _at(page, t):
    page.eval_on_selector(
        "#plan-time", f"e => {{ e.value = {t}; e.dispatchEvent(new Event('input')); }}"
    )
    assert float(page.evaluate("document.body.dataset.drawnAt")) == pytest.approx(t, abs=1e-9)


def _centre(page, selector):
    """The mean of a polygon's corners, in the drawing's pixels."""
    points = page.get_attribute(selector, "points").split()
    corners = [tuple(map(float, p.split(","))) for p in points]
    return (
        sum(x for x, _ in corners) / len(corners),
        sum(y for _, y in corners) / len(corners),
    )


def test_the_plans_time_moves_every_road_user_and_the_vehicle(page):
    _plan_page(page, "crossing.toml")
    scenario = load_scenario(ROOT / "examples" / "crossing.toml")
    result = escs.plan(scenario)
    _at(page, 0.0)
    starts = [_centre(page, f"#obstacle-{k}") for k in range(len(scenario.obstacles))]
    _at(page, 1.0)
    for k, obstacle in enumerate(scenario.obstacles):
        # Where escs has it at 1 s: its knots, linear between them, its polygon placed there.
        knots = obstacle.knots(scenario.end)
        x, y, h = (float(np.interp(1.0, knots[:, 0], knots[:, j])) for j in (1, 2, 3))
        c, s = math.cos(h), math.sin(h)
        corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in obstacle.local_outline()]
        mx = sum(p[0] for p in corners) / len(corners)
        my = sum(p[1] for p in corners) / len(corners)
        drawn = _centre(page, f"#obstacle-{k}")
        assert drawn[0] == pytest.approx(page.evaluate(f"scene.X({mx})"), abs=0.02)
        assert drawn[1] == pytest.approx(page.evaluate(f"scene.Y({my})"), abs=0.02)
        if len(knots) > 1:
            assert drawn != starts[k], obstacle.kind  # it moved
    # The vehicle is where its chosen motion puts it at that time.
    motion = result.motions(0.05)[result.chosen]
    k = motion["time"].index(min(motion["time"], key=lambda t: abs(t - 0.5)))
    _at(page, motion["time"][k])
    x, y = _centre(page, "#plan-ego")
    assert x == pytest.approx(page.evaluate(f"scene.X({motion['x'][k]})"), abs=0.05)
    assert y == pytest.approx(page.evaluate(f"scene.Y({motion['y'][k]})"), abs=0.05)
    # A contact is marked at its time and place, not before.
    first = result.chosen_candidate.contacts[0]
    _at(page, first.time - 0.01)
    assert page.locator("#plan-contacts circle.contact").count() == 0
    _at(page, first.time + 0.01)
    marks = page.locator("#plan-contacts circle.contact")
    assert marks.count() == 1
    assert float(marks.first.get_attribute("cx")) == pytest.approx(
        page.evaluate(f"scene.X({first.point[0]})"), abs=1e-6
    )
    # Play runs the time on, and pauses.
    _at(page, 0.0)
    page.click("#plan-play")
    page.wait_for_function("Number(document.body.dataset.drawnAt) > 0.2")
    page.click("#plan-play")
    paused = float(page.evaluate("document.body.dataset.drawnAt"))
    page.wait_for_timeout(200)
    assert float(page.evaluate("document.body.dataset.drawnAt")) == paused


def test_the_plan_has_axes_a_legend_labels_and_zoom(page):
    _plan_page(page, "crossing.toml")
    ticks = page.eval_on_selector_all("#plan-axes text", "ts => ts.map((t) => t.textContent)")
    assert len(ticks) >= 4
    assert all(t.endswith(" m") for t in ticks)
    assert page.locator("#plan-legend li").count() == 8
    assert "car" in page.eval_on_selector("#label-0", "t => t.textContent")
    assert page.eval_on_selector("#obstacle-0 title", "t => t.textContent").startswith("car ")
    # The wheel zooms about the pointer, a drag pans, Fit shows the scene again.
    page.hover("#plan-svg")
    page.mouse.wheel(0, -100)
    page.wait_for_function(
        "document.getElementById('plan-svg').getAttribute('viewBox') !== '0 0 800 420'"
    )
    width = float(page.get_attribute("#plan-svg", "viewBox").split()[2])
    assert width == pytest.approx(640.0)
    box = page.locator("#plan-svg").bounding_box()
    page.mouse.move(box["x"] + 400, box["y"] + 200)
    page.mouse.down()
    page.mouse.move(box["x"] + 300, box["y"] + 200)
    page.mouse.up()
    assert float(page.get_attribute("#plan-svg", "viewBox").split()[2]) == pytest.approx(640.0)
    page.click("#plan-fit")
    assert page.get_attribute("#plan-svg", "viewBox") == "0 0 800 420"


def test_the_plan_exports_its_figure_its_json_and_a_solution(page, tmp_path):
    _plan_page(page, "walled.toml")
    assert page.is_disabled("#export-solution")  # a TOML scenario has no planning problem
    with page.expect_download() as download:
        page.click("#export-json")
    exported = json.loads(Path(download.value.path()).read_text(encoding="utf-8"))
    expected = escs.plan(load_scenario(ROOT / "examples" / "walled.toml")).to_dict()
    assert exported["chosen"] == expected["chosen"]
    assert exported["reason"] == expected["reason"]
    assert "drawn" not in exported
    for row, plain in zip(exported["candidates"], expected["candidates"], strict=True):
        assert set(row) == {*plain, "path", "decide"}  # escs plan --json's, and the page's two
    with page.expect_download() as download:
        page.click("#export-svg")
    assert download.value.suggested_filename.endswith(".svg")
    svg = Path(download.value.path()).read_text(encoding="utf-8")
    assert svg.startswith("<svg")
    assert 'id="plan-ego"' in svg
    with page.expect_download() as download:
        page.click("#export-png")
    assert Path(download.value.path()).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # A CommonRoad scenario: the solution escs plan --write-solution writes.
    _plan_page(page, "USA_Lanker-1_1_T-1.xml")
    assert not page.is_disabled("#export-solution")
    with page.expect_download() as download:
        page.click("#export-solution")
    assert download.value.suggested_filename == "USA_Lanker-1_1_T-1-solution.xml"
    from commonroad.common.solution import CommonRoadSolutionReader

    solution = CommonRoadSolutionReader.open(str(download.value.path()))
    assert solution.planning_problem_solutions[0].planning_problem_id == 1215
