"""``vlm-v0``: ask a vision-language model, through any OpenAI-compatible chat-completions endpoint.

Per plan: render the agent's egocentric map with its M×M grid (:func:`egomap.render`), send it as a
base64 PNG with a prompt (``POST {url}/chat/completions``, ``urllib``, no extra dependency), parse the cell
labels from the reply (a JSON ``{"cells": [...]}`` or, failing that, labels in the text), turn them into
world points (cell centres), keep those where the formation fits (python-fcl,
:class:`~hrc_bench.cognition.footprint.FormationChecker`, against the walls *perceived* by both agents'
rays), and end the sequence at the goal.

Any failure — no endpoint configured, timeout, connection or HTTP error, a malformed reply, no usable
cell — is retried ``retries`` times (backoff ``backoff_s``·2^k, HTTP 4xx other than 429 not retried), then
logged as a warning and answered by the ``vision`` provider. ``last_source`` says which one produced the
latest anchors (``"vlm"`` or ``"vision"``) and ``last_error`` why the VLM was not used.
"""
from __future__ import annotations

import base64
import json
import logging
import math
import os
import re
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.egomap import EgoMapConfig, build, formation_of, parse_cell, perceived_walls, png_bytes, render
from hrc_bench.cognition.footprint import FormationChecker
from hrc_bench.cognition.paths import ANCHOR_SPACING, densify, tangent_yaws
from hrc_bench.cognition.vision import VisionProvider
from hrc_bench.scenario import ScenarioSpec

log = logging.getLogger(__name__)


class VLMError(RuntimeError):
    """One failed VLM query (the provider catches it and falls back)."""


@dataclass
class VLMConfig:
    """Endpoint and behaviour of :class:`VLMProvider`. ``from_env`` reads ``HRC_VLM_URL``, ``HRC_VLM_MODEL``,
    ``HRC_VLM_API_KEY`` (and ``HRC_VLM_TIMEOUT``, ``HRC_VLM_RETRIES``)."""

    url: str = ""               #: base URL, e.g. "http://localhost:8000/v1" ("/chat/completions" is appended)
    model: str = "gpt-4o-mini"  #: model name sent in the request
    api_key: str = ""           #: sent as "Authorization: Bearer <key>" when set
    timeout_s: float = 20.0     #: per request [s]
    retries: int = 1            #: extra attempts after the first
    backoff_s: float = 0.5      #: wait before retry k: backoff_s·2^k [s]
    max_cells: int = 6          #: cells asked for
    temperature: float = 0.0
    egomap: EgoMapConfig = field(default_factory=EgoMapConfig)

    @classmethod
    def from_env(cls, **overrides) -> "VLMConfig":
        env = os.environ
        kw = dict(url=env.get("HRC_VLM_URL", ""), model=env.get("HRC_VLM_MODEL", cls.model),
                  api_key=env.get("HRC_VLM_API_KEY", ""))
        if "HRC_VLM_TIMEOUT" in env:
            kw["timeout_s"] = float(env["HRC_VLM_TIMEOUT"])
        if "HRC_VLM_RETRIES" in env:
            kw["retries"] = int(env["HRC_VLM_RETRIES"])
        kw.update(overrides)
        return cls(**kw)

    @property
    def endpoint(self) -> str:
        u = self.url.rstrip("/")
        return u if u.endswith("/chat/completions") else u + "/chat/completions"


PROMPT = """You plan for a team carrying an object. The image is a top-down map around the {agent} \
(red triangle, facing up), {size:.0f} m x {size:.0f} m. White: free space seen by its distance sensors; \
black: obstacles; grey: unknown. The grid has columns {c0}-{c1} (left to right) and rows 1-{m} (top to \
bottom); each cell is {cell:.1f} m wide. The carried object and both carriers (blue outline, {length:.1f} m \
long, {width:.1f} m wide) are centred in cell {obj}. The goal {goal}. Choose up to {k} cells, in order, \
that the object's centre should pass through from where it is toward the goal, keeping the whole outline \
in free space. Answer with JSON only, for example {{"cells": ["D4", "D3"]}}."""

_CELL = re.compile(r"\b([A-Z])([1-9][0-9]?)\b")


def parse_cells(text: str, grid: int) -> list[str]:
    """Cell labels from a model reply: the ``"cells"`` list of the first JSON object in it, else every
    label-looking token. Labels off the grid are dropped. Raises VLMError when none is found."""
    cells = None
    m = re.search(r"\{.*\}", text, re.S)
    if m:
        try:
            obj = json.loads(m.group(0))
            if isinstance(obj, dict) and isinstance(obj.get("cells"), list):
                cells = [str(c) for c in obj["cells"]]
        except json.JSONDecodeError:
            cells = None
    if cells is None:
        cells = ["".join(t) for t in _CELL.findall(text.upper())]
    out = []
    for c in cells:
        try:
            parse_cell(c, grid)
            out.append(c.strip().upper())
        except ValueError:
            continue
    if not out:
        raise VLMError(f"no grid cell in the reply {text[:120]!r}")
    return out


class VLMProvider:
    """VLM-chosen anchors with a logged fallback to ``vision`` (see the module docstring)."""

    id = "vlm-v0"
    source = "vlm"   #: ``last_source`` when the model's answer was used (else "vision": the fallback's)

    def __init__(self, config: VLMConfig | None = None, fallback=None, **kwargs):
        self.config = config or VLMConfig.from_env(**kwargs)
        self.fallback = fallback or VisionProvider()
        self.last_source: str | None = None
        self.last_error: str | None = None
        self.last_cells: list[str] = []

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.fallback.reset(scenario, rng)
        self.last_source, self.last_error, self.last_cells = None, None, []

    # --- the request -------------------------------------------------------------------------------
    def build_request(self, view: AgentView) -> tuple[dict, object]:
        """The chat-completions JSON body for ``view`` and the egocentric map it shows."""
        cfg = self.config
        em = build(view, cfg.egomap)
        img = render(em, view)
        f = formation_of(view)
        g = view.goal
        gc = em.cell_of((g.x, g.y))
        if gc is None:
            d = em.world_to_px([(g.x, g.y)])[0] - cfg.egomap.n / 2
            ang = math.degrees(math.atan2(-d[0], -d[1]))  # 0 = up (ahead), positive = to the left
            goal = f"is off the map, {math.hypot(g.x - view.pose.x, g.y - view.pose.y):.1f} m away, " \
                   f"{abs(ang):.0f} degrees to the {'left' if ang > 0 else 'right'} of straight up (green arrow)"
        else:
            goal = f"is in cell {gc} (green circle)"
        M = cfg.egomap.grid
        text = PROMPT.format(agent="G1 robot" if view.agent == "g1" else "human", size=cfg.egomap.size_m,
                             c0="A", c1=chr(ord("A") + M - 1), m=M, cell=cfg.egomap.size_m / M,
                             length=f.length, width=2 * f.half_width,
                             obj=em.cell_of((view.object_pose.x, view.object_pose.y)), goal=goal, k=cfg.max_cells)
        b64 = base64.b64encode(png_bytes(img)).decode("ascii")
        body = {"model": cfg.model, "temperature": cfg.temperature, "max_tokens": 200,
                "messages": [{"role": "user", "content": [
                    {"type": "text", "text": text},
                    {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{b64}"}}]}]}
        return body, em

    def _post(self, body: dict) -> str:
        cfg = self.config
        headers = {"Content-Type": "application/json"}
        if cfg.api_key:
            headers["Authorization"] = f"Bearer {cfg.api_key}"
        req = urllib.request.Request(cfg.endpoint, data=json.dumps(body).encode(), headers=headers, method="POST")
        with urllib.request.urlopen(req, timeout=cfg.timeout_s) as r:
            raw = r.read()
        try:
            reply = json.loads(raw)
            content = reply["choices"][0]["message"]["content"]
        except (ValueError, KeyError, IndexError, TypeError) as exc:
            raise VLMError(f"malformed chat-completions response: {raw[:120]!r}") from exc
        if isinstance(content, list):  # content parts
            content = " ".join(str(p.get("text", "")) for p in content if isinstance(p, dict))
        if not isinstance(content, str):
            raise VLMError("the reply has no text content")
        return content

    def query(self, view: AgentView) -> list[str]:
        """Ask the model; returns the parsed cells. Raises VLMError after the last failed attempt."""
        cfg = self.config
        if not cfg.url:
            raise VLMError("no VLM endpoint configured (set HRC_VLM_URL or VLMConfig.url)")
        body, _ = self.build_request(view)
        err = None
        for k in range(cfg.retries + 1):
            if k:
                time.sleep(cfg.backoff_s * 2 ** (k - 1))
            try:
                return parse_cells(self._post(body), cfg.egomap.grid)
            except urllib.error.HTTPError as exc:
                err = VLMError(f"HTTP {exc.code} from {cfg.endpoint}")
                if 400 <= exc.code < 500 and exc.code != 429:
                    break
            except (urllib.error.URLError, TimeoutError, OSError) as exc:
                err = VLMError(f"request to {cfg.endpoint} failed: {type(exc).__name__}: {exc}")
            except VLMError as exc:
                err = exc
        raise err

    # --- the provider ------------------------------------------------------------------------------
    def propose(self, view: AgentView) -> np.ndarray:
        try:
            cells = self.query(view)
            anchors = self.cells_to_anchors(view, cells)
        except VLMError as exc:
            self.last_error = str(exc)
            log.warning("vlm-v0: %s; falling back to vision-v0", exc)
            self.last_source = "vision"
            return self.fallback.propose(view)
        self.last_source, self.last_error = "vlm", None
        return anchors

    def cells_to_anchors(self, view: AgentView, cells: list[str]) -> np.ndarray:
        """Cells → world points → those where the formation fits (perceived walls, FCL) → anchors ending
        at the goal. Raises VLMError when no cell survives."""
        em = build(view, self.config.egomap)
        o, g, spec = view.object_pose, view.goal, view.scenario
        chk = FormationChecker(perceived_walls([view, view.partner], self.config.egomap), formation_of(view))
        pts, prev, kept = [np.array([o.x, o.y])], o.yaw, []
        for c in cells:
            p = em.cell_center(c)
            if np.hypot(*(p - pts[-1])) < 0.3:
                continue
            base = tangent_yaws(np.array([pts[-1], p]), prev)[-1]
            for dy in (0.0, 0.26, -0.26, 0.52, -0.52):  # the formation may turn up to 30° off the tangent
                if not chk.collides((p[0], p[1], base + dy)):
                    pts.append(p)
                    prev = base + dy
                    kept.append(c)
                    break
        if len(pts) == 1:
            raise VLMError(f"none of the cells {cells} is feasible for the formation")
        if np.hypot(pts[-1][0] - g.x, pts[-1][1] - g.y) > 1e-6:
            pts.append(np.array([g.x, g.y]))
        P = np.array(pts)
        yaws = tangent_yaws(P, o.yaw)
        yaws[0] = o.yaw
        if spec.goal_yaw_tol is not None:
            yaws[-1] = g.yaw
        self.last_cells = kept
        return densify(np.column_stack([P, yaws]), ANCHOR_SPACING, yaw_weight=0.0)


class VLMFootprintProvider:
    """``vlm-v1``: the model chooses where the formation heads when the goal is not yet in the seen map, and
    ``vision-v1``'s feasibility filter decides whether it can (module docstring for the client).

    Per plan: the model's cells (``VLMProvider.query``, the same prompt and endpoint) become world points (cell
    centres of the asking agent's egocentric map); :meth:`FootprintVisionProvider.propose` with those points
    as ``targets`` plans the formation's footprint through the space the agents have seen free to the last of
    them it can reach — the model's cells are proposals, the map says which are feasible — and goes on from
    there as vision-v1 does. Where the goal is in the seen map, vision-v1 plans to it and the model's cells
    are not needed. When the query fails, or none of its cells is reachable, the plan is vision-v1's own: a
    fallback (``last_source`` ``"vision-v1"``, ``last_error`` why), counted by the cognition layer."""

    id = "vlm-v1"
    source = "vlm"

    def __init__(self, config: VLMConfig | None = None, planner=None, **kwargs):
        from hrc_bench.cognition.vision import FootprintVisionProvider
        self.client = VLMProvider(config, **kwargs)
        self.config = self.client.config
        self.planner = planner or FootprintVisionProvider()
        self.frontier_replan_s = self.planner.frontier_replan_s
        self.last_source: str | None = None
        self.last_error: str | None = None
        self.last_cells: list[str] = []

    @property
    def last_frontier_index(self) -> int:
        return self.planner.last_frontier_index

    @property
    def last_reached_goal(self) -> bool:
        return self.planner.last_reached_goal

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.planner.reset(scenario, rng)
        self.last_source, self.last_error, self.last_cells = None, None, []

    def propose(self, view: AgentView) -> np.ndarray:
        try:
            cells = self.client.query(view)
        except VLMError as exc:
            self.last_error, self.last_cells = str(exc), []
            log.warning("vlm-v1: %s; falling back to vision-v1", exc)
            anchors = self.planner.propose(view)
            self.last_source = "vision-v1"
            return anchors
        em = build(view, self.config.egomap)
        anchors = self.planner.propose(view, targets=np.array([em.cell_center(c) for c in cells]))
        k = self.planner.last_target
        if self.planner.last_reached_goal:
            self.last_source, self.last_error, self.last_cells = "vlm", None, []
        elif k is None:
            self.last_source, self.last_cells = "vision-v1", []
            self.last_error = f"none of the cells {cells} is reachable for the formation in the seen map"
        else:
            self.last_source, self.last_error, self.last_cells = "vlm", None, cells[:k + 1]
        return anchors
