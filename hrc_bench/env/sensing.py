"""Sensing: what each agent perceives, read from the world as it is; it steps nothing.

:meth:`Sensing.read` takes one :class:`Snapshot` of both agents after a policy step (their measured states,
36 planar rays each, and the :class:`~hrc_bench.cognition.base.AgentView` the cognition layer plans from);
:meth:`Sensing.observe` turns a snapshot into the two 210-value observations of SPEC.md §2
(task/observation.py holds the layout and frames) and advances each agent's two-frame history.

Rays: from the agent's base at ``RAY_HEIGHT`` above the floor (below the carry height, so the object
is not seen), every 10° counter-clockwise from its heading (``observation.RAY_ANGLES``), ``RAY_MAX`` = 4 m
long; each agent's rays see the walls and its partner (``RAY_MASK``, collision groups of world/scene.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.scenario import Pose2D, ScenarioSpec
from hrc_bench.task import observation as O
from hrc_bench.world.scene import G1 as G1_GROUP, HUMAN as HUMAN_GROUP, WALLS
from hrc_bench.world.world import AGENTS

RAY_MASK = {"g1": WALLS | HUMAN_GROUP, "human": WALLS | G1_GROUP}
RAY_HEIGHT = {"g1": 0.45, "human": 0.45}  # ray origin height above the floor [m], below carry height
WALL_CONTACT_N = 1e-6  # mean wall force over a step [N] above which the object "touches a wall"


@dataclass
class Snapshot:
    """One read of the world. obj: the object's ObjectState (world/objects.py). states: ``{agent: state}``
    (world/g1.py ``G1State``, world/human.py ``HumanState``; world frame). rays: ``{agent: (36,)}``
    distances [m], ``RAY_MAX`` where nothing was hit. views: ``{agent: AgentView}``."""

    obj: object
    states: dict
    rays: dict
    views: dict


class Sensing:
    """Both agents' senses over ``world`` (:class:`~hrc_bench.world.world.World`, rebuilt in place)."""

    def __init__(self, world):
        self.world = world
        self.builders = {a: O.ObservationBuilder() for a in AGENTS}

    def reset(self) -> None:
        """Forget the frame history (at a reset the previous frames repeat the first one)."""
        for b in self.builders.values():
            b.reset()

    def read(self, spec: ScenarioSpec, obj) -> Snapshot:
        """Both agents' states, rays and views now; ``obj``: the object's state, read by the caller."""
        states = {a: self.world.body(a).state() for a in AGENTS}
        rays, views = {}, {}
        for a in AGENTS:
            st = states[a]
            origin = np.array([st.base_xy[0], st.base_xy[1], RAY_HEIGHT[a]])
            rays[a], own = self.world.scene.ray_hits(origin, st.yaw, O.RAY_ANGLES, O.RAY_MAX, RAY_MASK[a])
            views[a] = AgentView(a, Pose2D(float(st.base_xy[0]), float(st.base_xy[1]), st.yaw), obj.pose2d,
                                 O.RAY_ANGLES, rays[a], O.RAY_MAX, spec.goal, spec, ray_own=own)
        return Snapshot(obj, states, rays, views)

    def observe(self, spec: ScenarioSpec, snap: Snapshot, anchors_xy: np.ndarray,
                object_wall_force: float) -> dict[str, np.ndarray]:
        """``{agent: (210,) float32}`` from ``snap``. anchors_xy: (5, 2) the next anchors, world [m].
        object_wall_force: the object's mean wall-contact force over the last step [N] (the contact flag)."""
        held = {a: [float(g.held) for g in self.world.grasps(a)] for a in AGENTS}
        both = {a: float(all(g.held for g in self.world.grasps(a))) for a in AGENTS}
        obs = {}
        for a, other in (("g1", "human"), ("human", "g1")):
            contacts = np.array(held[a] + [both[other], float(object_wall_force > WALL_CONTACT_N)])
            obs[a] = self.builders[a].build(snap.states[a], snap.states[other], snap.obj, anchors_xy, contacts,
                                            snap.rays[a], spec.goal)
        return obs
