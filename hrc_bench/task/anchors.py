"""Anchor metrics: how good the cognition layer's plan was, judged by the engine against the true walls.

The providers never see what is computed here (the non-privileged ones plan from the agents' maps); the
task does, with the scenario's geometry, so a planning failure can be told from a control failure.

"The true walls" are the scenario's wall bodies (``ScenarioSpec.walls``), what the object can collide with.
The arena (``ScenarioSpec.arena``) is not among them: it bounds the oracle's search, but the floor goes on
and nothing stands at its edge, so a plan that leaves it crosses no wall. (Until this was fixed, leaving the
arena counted: S21's first vision-v1 plans, which round the upper wall's unseen top a few centimetres past
the arena's edge, were labelled planning failures; docs/COGNITION.md.)

| key                    | what                                                                                     |
|------------------------|------------------------------------------------------------------------------------------|
| anchor_clearance_m     | the smallest clearance [m] of the whole formation (object + both agents' discs) from the true walls, swept along every anchor segment the object was sent along (from the anchor before the one it heads for, or the pose it was planned from, to that anchor; a segment from a pose where the formation already touched a wall counts from where it is clear of them: the contact is the control's, not the plan's); 0.0: a segment touches or crosses a wall |
| anchor_crossed_wall    | ``anchor_clearance_m`` is 0.0: the object was sent along a segment through a wall          |
| planning_failure       | the episode failed and ``anchor_crossed_wall``: a planning failure, not (only) a control one |
| anchor_length_ratio    | the length of the anchor segments the object completed (on success, the rest of the last plan too) ÷ the length of the oracle's path from the episode's start [m/m]; None where the oracle finds none |
| anchor_disagreement_m  | the largest disagreement of the two agents' proposals before consensus over the episode's plans [m] (cognition/consensus.py ``disagreement``) |
| replans                | plans made after the reset's                                                             |
| anchor_fallbacks       | the agents' proposals (two per plan) that a provider's fallback made: ``vlm`` answered by ``vision``, ``vision-v1`` or ``vision-v2`` by ``vision`` (``CognitionLayer.n_fallbacks``) |
"""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.cognition.footprint import Formation, FormationChecker

#: The audit's rule, written into every record (``package.anchor_audit``; absent: 1). 1: the arena's edge
#: counted as a wall, and the clearance was rounded to 0.1 mm before it was judged. 2: the wall bodies only,
#: judged before rounding (module docstring). The planning-failure label depends on it; the episodes do not.
AUDIT_VERSION = 2


class AnchorAudit:
    """Per episode: :meth:`reset` with the scenario, :meth:`follow` the cognition layer after its reset and
    after every policy step's update, :meth:`result` at the end."""

    KEYS = ("anchor_clearance_m", "anchor_crossed_wall", "planning_failure", "anchor_length_ratio",
            "anchor_disagreement_m", "replans", "anchor_fallbacks")

    def __init__(self):
        self._checkers: dict = {}
        self._oracle = None

    def reset(self, spec, start) -> None:
        """A new episode of ``spec`` from the object's planar ``start`` pose (3,)."""
        key = (spec.id, spec.walls)
        if key not in self._checkers:   # the wall bodies only: the arena is the oracle's search bound, no body
            self._checkers[key] = FormationChecker(spec.walls, Formation.from_scenario(spec))
        self.spec, self.chk = spec, self._checkers[key]
        self.start = np.asarray(start, float)
        self.seen: set = set()
        self.current: tuple | None = None   # (plan, segment index) the object heads along
        self._seg = np.zeros(0)             # the current plan's segment lengths [m]
        self.clearance, self.done_m, self.disagreement, self.replans = math.inf, 0.0, 0.0, 0
        self.fallbacks = 0
        self._oracle_m: float | None | bool = False   # False: not computed yet

    def follow(self, layer) -> None:
        """The layer's state now: the segment the object heads along is checked once per plan and index."""
        self.fallbacks = max(self.fallbacks, int(getattr(layer, "n_fallbacks", 0)))
        key = (layer.n_replans, layer.index)
        if key in self.seen:
            return
        self.seen.add(key)
        poses = np.column_stack([layer.path, layer.path_yaw])
        i = min(layer.index, len(poses) - 2)
        if self.current is not None and self.current[0] == key[0] and i > self.current[1]:
            self.done_m += float(self._seg[self.current[1]:i].sum())   # segments of this plan completed
        self._seg = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        self.replans = max(self.replans, layer.n_replans - 1)
        self.disagreement = max(self.disagreement, float(getattr(layer, "last_disagreement_m", 0.0)))
        # a plan's first segment starts where the object was when it was planned: if the formation touched a
        # wall there (a partner pushed it against one), the plan is judged from where that segment is clear
        self.clearance = min(self.clearance, self.chk.segment_clearance(poses[i], poses[i + 1], from_clear=i == 0))
        self.current = (key[0], i)

    def _oracle_length(self) -> float | None:
        if self._oracle_m is False:
            from hrc_bench.cognition.oracle import NoPathFound, OracleProvider
            from hrc_bench.cognition.paths import arc_length
            if self._oracle is None:
                self._oracle = OracleProvider()
            try:
                path = self._oracle.plan(self.spec, self.start)
                self._oracle_m = arc_length(np.vstack([self.start, path]))
            except NoPathFound:
                self._oracle_m = None
        return self._oracle_m

    def result(self, success: bool, failure: str | None) -> dict:
        """The episode's anchor metrics (module docstring); ``success`` adds the last segment reached."""
        done = self.done_m + (float(self._seg[self.current[1]:].sum()) if success and self.current else 0.0)
        oracle = self._oracle_length()
        # judged before rounding: FormationChecker.clearance is exactly 0.0 only where the formation touches;
        # a first segment leaving a contact is first clear by micrometres, which 4 decimals made a "crossing"
        crossed = not math.isinf(self.clearance) and self.clearance <= 0.0
        clear = None if math.isinf(self.clearance) else round(float(self.clearance), 6)
        return {"anchor_clearance_m": clear, "anchor_crossed_wall": crossed,
                "planning_failure": bool(failure is not None and crossed),
                "anchor_length_ratio": round(done / oracle, 4) if oracle else None,
                "anchor_disagreement_m": round(self.disagreement, 4), "replans": int(self.replans),
                "anchor_fallbacks": int(self.fallbacks)}
