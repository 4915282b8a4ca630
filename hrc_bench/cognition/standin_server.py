"""A local stand-in for a vision-language model: an OpenAI-compatible ``/v1/chat/completions`` server that
answers the ``vlm`` providers' prompt without looking at the image.

It reads two things from the prompt's text (``vlm.PROMPT``): the cell the object is centred in, and where the
goal is (its cell, or its distance and bearing when it is off the map), and answers the cells on the straight
line from the object toward the goal, in order, as ``{"cells": [...]}``: the naive plan of a model that
ignores every wall. It is not a model and says nothing about what one would do; it lets the pipeline run end
to end where none is reachable (only the package registries are, here): the request, the reply's parsing,
the feasibility filter and the fallback, which the board counts (docs/COGNITION.md).

    python -m hrc_bench.cognition.standin_server --port 8765     # then HRC_VLM_URL=http://127.0.0.1:8765/v1

``start(port=0)`` runs one in a daemon thread (tests): returns ``(server, base_url)``; ``server.shutdown()``.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from hrc_bench.cognition.egomap import cell_label, parse_cell

_OBJ = re.compile(r"centred in cell ([A-Z][0-9]+)")
_GOAL_CELL = re.compile(r"The goal is in cell ([A-Z][0-9]+)")
_GOAL_OFF = re.compile(r"The goal is off the map, ([0-9.]+) m away, ([0-9.]+) degrees to the (left|right)")
_GRID = re.compile(r"rows 1-([0-9]+)")
_K = re.compile(r"Choose up to ([0-9]+) cells")


def answer(prompt: str) -> list[str]:
    """The cells on the straight line from the object's cell toward the goal (module docstring); [] when the
    prompt does not say where the object is."""
    m_obj, m_grid = _OBJ.search(prompt), _GRID.search(prompt)
    if not m_obj or not m_grid:
        return []
    grid = int(m_grid.group(1))
    k = int(_K.search(prompt).group(1)) if _K.search(prompt) else 6
    r0, c0 = parse_cell(m_obj.group(1), grid)
    m_cell, m_off = _GOAL_CELL.search(prompt), _GOAL_OFF.search(prompt)
    if m_cell:
        r1, c1 = parse_cell(m_cell.group(1), grid)
        dr, dc, reach = r1 - r0, c1 - c0, math.hypot(r1 - r0, c1 - c0)
    elif m_off:
        ang = math.radians(float(m_off.group(2))) * (1 if m_off.group(3) == "left" else -1)
        dr, dc, reach = -math.cos(ang), -math.sin(ang), float("inf")   # up = row − 1, left = column − 1
    else:
        return []
    n = math.hypot(dr, dc)
    if n < 1e-9:
        return [cell_label(r0, c0)]
    out, t = [], 0.0
    while len(out) < k:
        t += 0.5
        if t > reach + 1e-9:
            break
        r, c = int(round(r0 + dr / n * t)), int(round(c0 + dc / n * t))
        if not (0 <= r < grid and 0 <= c < grid):
            break
        lab = cell_label(r, c)
        if lab != cell_label(r0, c0) and (not out or out[-1] != lab):
            out.append(lab)
    return out


def completion(content: str, model: str = "standin-straight-line") -> bytes:
    """A chat-completions response body whose one choice's message is ``content``."""
    return json.dumps({"id": "standin", "object": "chat.completion", "model": model,
                       "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                    "finish_reason": "stop"}]}).encode()


def send(handler: BaseHTTPRequestHandler, payload: bytes, status: int = 200) -> None:
    """Answer ``handler``'s request with the JSON ``payload`` (a client that left is not an error)."""
    handler.send_response(status)
    handler.send_header("Content-Type", "application/json")
    handler.send_header("Content-Length", str(len(payload)))
    handler.end_headers()
    try:
        handler.wfile.write(payload)
    except BrokenPipeError:
        pass


class _Handler(BaseHTTPRequestHandler):
    def log_message(self, *args):
        pass

    def do_POST(self):
        try:
            body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
            parts = body["messages"][-1]["content"]
            text = parts if isinstance(parts, str) else " ".join(p.get("text", "") for p in parts if isinstance(p, dict))
        except (ValueError, KeyError, IndexError, TypeError):
            self.send_response(400)
            self.end_headers()
            return
        send(self, completion(json.dumps({"cells": answer(text)})))


def start(host: str = "127.0.0.1", port: int = 0) -> tuple[ThreadingHTTPServer, str]:
    """Serve in a daemon thread; returns the server and its base URL (``http://host:port/v1``)."""
    srv = ThreadingHTTPServer((host, port), _Handler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return srv, f"http://{host}:{srv.server_address[1]}/v1"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8765)
    a = ap.parse_args(argv)
    srv = ThreadingHTTPServer((a.host, a.port), _Handler)
    print(f"stand-in chat-completions server on http://{a.host}:{srv.server_address[1]}/v1", flush=True)
    try:
        srv.serve_forever()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
