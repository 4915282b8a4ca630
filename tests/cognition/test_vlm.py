"""The VLM client against a local HTTP server speaking /v1/chat/completions."""
import base64
import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest

from hrc_bench import plugins
from hrc_bench.cognition.raycast2d import make_views
from hrc_bench.cognition import standin_server
from hrc_bench.cognition.footprint import Formation, FormationChecker
from hrc_bench.cognition.vision import FootprintVisionProvider
from hrc_bench.cognition.vlm import VLMConfig, VLMFootprintProvider, VLMProvider, parse_cells


class _Handler(BaseHTTPRequestHandler):
    mode = "good"
    requests: list = []

    def log_message(self, *args):
        pass

    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        type(self).requests.append((self.path, dict(self.headers), body))
        mode = type(self).mode
        if mode == "timeout":
            time.sleep(1.0)
        if mode == "http500":
            self.send_response(500)
            self.end_headers()
            self.wfile.write(b"boom")
            return
        if mode == "malformed":
            payload = b'{"choices": [{"message": {"content": "I would go left, then maybe right."}}]}'
        elif mode == "far":
            payload = b'{"choices": [{"message": {"content": "{\\"cells\\": [\\"A8\\"]}"}}]}'
        elif mode == "notjson":
            payload = b"<html>not json</html>"
        else:
            payload = standin_server.completion('Sure. {"cells": ["E3", "E2", "E1"]}', model="x")
        standin_server.send(self, payload)


@pytest.fixture(scope="module")
def server():
    srv = ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}/v1"
    srv.shutdown()
    srv.server_close()


def _view():
    spec = plugins.load("scenarios", "HRC-S31-v0")  # a straight corridor: "ahead" (row 1..3) is free
    return spec, make_views(spec)["human"]


def _provider(url):
    return VLMProvider(VLMConfig(url=url, model="test-model", api_key="sekret", timeout_s=0.3, retries=1,
                                 backoff_s=0.0))


def _valid(a, spec):
    return a.ndim == 2 and a.shape[1] == 3 and np.isfinite(a).all() and \
        np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9


def test_good_answer(server):
    _Handler.mode, _Handler.requests = "good", []
    spec, view = _view()
    p = _provider(server)
    a = p.propose(view)
    assert _valid(a, spec) and p.last_source == "vlm" and p.last_cells
    path, headers, body = _Handler.requests[0]
    assert path == "/v1/chat/completions" and headers["Authorization"] == "Bearer sekret"
    assert body["model"] == "test-model"
    parts = body["messages"][0]["content"]
    url = next(q["image_url"]["url"] for q in parts if q["type"] == "image_url")
    assert base64.b64decode(url.split(",", 1)[1])[:4] == b"\x89PNG"
    assert "Answer with JSON" in next(q["text"] for q in parts if q["type"] == "text")


@pytest.mark.parametrize("mode", ["malformed", "notjson", "timeout", "http500"])
def test_failures_fall_back_to_vision(server, mode, caplog):
    _Handler.mode, _Handler.requests = mode, []
    spec, view = _view()
    p = _provider(server)
    with caplog.at_level("WARNING"):
        a = p.propose(view)
    assert _valid(a, spec)
    assert p.last_source == "vision" and p.last_error
    assert any("falling back to vision" in r.message for r in caplog.records)
    assert len(_Handler.requests) == 2  # first try + one retry


def test_unconfigured_falls_back(monkeypatch):
    monkeypatch.delenv("HRC_VLM_URL", raising=False)
    spec, view = _view()
    p = VLMProvider()
    assert _valid(p.propose(view), spec) and p.last_source == "vision"


def test_config_from_env(monkeypatch):
    monkeypatch.setenv("HRC_VLM_URL", "http://h:1/v1/")
    monkeypatch.setenv("HRC_VLM_MODEL", "m")
    monkeypatch.setenv("HRC_VLM_API_KEY", "k")
    c = VLMConfig.from_env()
    assert (c.endpoint, c.model, c.api_key) == ("http://h:1/v1/chat/completions", "m", "k")


def test_parse_cells():
    assert parse_cells('```json\n{"cells": ["c4", "Z9", "D5"]}\n```', 8) == ["C4", "D5"]
    assert parse_cells("go C4 then D5", 8) == ["C4", "D5"]
    with pytest.raises(Exception):
        parse_cells("no idea", 8)


def test_standin_server_answers_the_straight_line_to_the_goal():
    """The stand-in reads the object's cell and the goal from the prompt and answers the cells toward the goal,
    each nearer to it than the last, over HTTP as a chat-completions server."""
    srv, url = standin_server.start()
    try:
        for sid in ("HRC-S22-v0", "HRC-S33-v0"):
            spec = plugins.load("scenarios", sid)
            view = make_views(spec)["g1"]
            client = VLMProvider(VLMConfig(url=url, timeout_s=2.0, retries=0))
            body, em = client.build_request(view)
            cells = standin_server.answer(body["messages"][0]["content"][0]["text"])
            assert cells and client.query(view) == cells
            d = [np.hypot(*(em.cell_center(c) - (spec.goal.x, spec.goal.y))) for c in cells]
            d0 = np.hypot(view.object_pose.x - spec.goal.x, view.object_pose.y - spec.goal.y)
            assert all(b < a + 1e-9 for a, b in zip([d0] + d, d)), (sid, cells, np.round(d, 2))
        assert standin_server.answer("no grid here") == []
    finally:
        srv.shutdown()


def test_vlm_v1_plans_to_a_reachable_cell_and_falls_back_to_vision_v1_otherwise(server, caplog):
    """vlm-v1: the model's cells go through vision-v1's feasibility filter. On S22 the stand-in's first cells
    are reachable: the plan is the model's, clear of the true walls inside the seen map. A cell nobody has
    seen (the map's far corner) is not: the plan is vision-v1's own, the error says why. No server: likewise."""
    srv, url = standin_server.start()
    try:
        spec = plugins.load("scenarios", "HRC-S22-v0")
        view = make_views(spec)["g1"]
        p = VLMFootprintProvider(VLMConfig(url=url, timeout_s=2.0, retries=0))
        a = p.propose(view)
        assert p.last_source == "vlm" and p.last_error is None and p.last_cells
        own = FootprintVisionProvider().propose(view)
        assert a.shape != own.shape or not np.allclose(a, own)          # the model's choice, not the frontier's
        chk = FormationChecker(spec.walls, Formation.from_scenario(spec), arena=spec.arena)
        start = np.array([spec.start.x, spec.start.y, spec.start.yaw])
        assert chk.path_free(np.vstack([start, a[:p.last_frontier_index]]))
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9
    finally:
        srv.shutdown()
    _Handler.mode = "far"
    p = VLMFootprintProvider(VLMConfig(url=server, timeout_s=2.0, retries=0))
    np.testing.assert_array_equal(p.propose(view), own)
    assert p.last_source == "vision-v1" and "['A8']" in p.last_error and "reachable" in p.last_error
    p = VLMFootprintProvider(VLMConfig(url="", retries=0))
    with caplog.at_level("WARNING"):
        np.testing.assert_array_equal(p.propose(view), own)
    assert p.last_source == "vision-v1" and "no VLM endpoint" in p.last_error and "vlm-v1" in caplog.text
