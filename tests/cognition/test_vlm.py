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
from hrc_bench.cognition.vlm import VLMConfig, VLMProvider, parse_cells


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
        elif mode == "notjson":
            payload = b"<html>not json</html>"
        else:
            content = 'Sure. {"cells": ["E3", "E2", "E1"]}'
            payload = json.dumps({"id": "x", "object": "chat.completion",
                                  "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                               "finish_reason": "stop"}]}).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(payload)))
        self.end_headers()
        try:
            self.wfile.write(payload)
        except BrokenPipeError:
            pass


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
