import dataclasses

import numpy as np
import pytest

from hrc_bench.cognition.footprint import Formation, FormationChecker
from hrc_bench.cognition.raycast2d import make_views
import math

from hrc_bench.cognition.lattice import LatticeSpace
from hrc_bench.cognition.vision import (FootprintVisionConfig, FootprintVisionProvider, VisionProvider,
                                        _start_state, vision_v2, vision_v3)
from hrc_bench.cognition.base import AgentView
from hrc_bench.scenario import Pose2D
import json
import pathlib

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)

MAX_DEV_M = 1.3   # documented in docs/COGNITION.md: vision anchors inside the sensed map vs the oracle path
MEAN_DEV_M = 0.7


def _dist_to_polyline(p, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0, 1)
    return np.hypot(*(a + t[:, None] * ab - p).T).min()


@pytest.mark.parametrize("sid", SCENARIOS)
def test_vision_near_oracle(oracle, sid):
    spec = spec_of(sid)
    views = make_views(spec)
    start = np.array([spec.start.x, spec.start.y])
    poly = np.vstack([start, oracle.plan(spec, spec.start)[:, :2]])
    for agent in ("g1", "human"):
        v = VisionProvider()
        a = v.propose(views[agent])
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9  # ends at the goal
        known = a[: v.last_frontier_index, :2]
        if len(known):
            d = np.array([_dist_to_polyline(p, poly) for p in known])
            assert d.max() <= MAX_DEV_M and d.mean() <= MEAN_DEV_M, (agent, d.round(2))


# --- vision-v1: the formation's footprint through the fused map -------------------------------------------



@pytest.mark.parametrize("sid", SCENARIOS)
def test_v1_known_anchors_clear_the_true_walls(sid):
    """What vision-v1 plans inside the map the agents have seen is collision-free for the whole formation
    against the scenario's true walls, which it never reads (the check here does)."""
    spec = spec_of(sid)
    views = make_views(spec)
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec), arena=spec.arena)
    start = np.array([spec.start.x, spec.start.y, spec.start.yaw])
    plans = {}
    for agent in ("g1", "human"):
        v = FootprintVisionProvider()
        a = v.propose(views[agent])
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9   # ends at the goal
        if spec.goal_yaw_tol is not None:
            assert abs(np.remainder(a[-1, 2] - spec.goal.yaw + np.pi, 2 * np.pi) - np.pi) < 1e-9
        assert 0 <= v.last_frontier_index <= len(a) and (v.last_frontier_index == len(a)) == v.last_reached_goal
        assert chk.path_free(np.vstack([start, a[:v.last_frontier_index]])), agent
        plans[agent] = a
    np.testing.assert_array_equal(plans["g1"], plans["human"])    # one fused map, one plan


@pytest.mark.parametrize("provider,sid", [(VisionProvider, "HRC-S22-v0"), (FootprintVisionProvider, "HRC-S21-v0")])
def test_vision_does_not_read_the_walls(provider, sid):
    spec = spec_of(sid)
    views = make_views(spec)
    blind = dataclasses.replace(spec, walls=(), arena=(-50.0, 50.0, -50.0, 50.0))
    v = views["g1"]
    v2 = dataclasses.replace(v, scenario=blind, partner=dataclasses.replace(v.partner, scenario=blind))
    np.testing.assert_array_equal(provider().propose(v), provider().propose(v2))


def test_v1_plans_heading_through_the_gate_where_v0_does_not_look():
    """S21 seen from just before the gate: the table goes through end-on, and v1's path there is free."""
    spec = spec_of("HRC-S21-v0")
    pose = (1.6, 0.6, 0.0)
    views = make_views(spec, pose)
    v = FootprintVisionProvider()
    a = v.propose(views["g1"])
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec), arena=spec.arena)
    known = np.vstack([pose, a[:v.last_frontier_index]])
    assert chk.path_free(known)
    beyond = known[known[:, 0] > 2.6]
    assert len(beyond), "the plan reaches through the gate"
    at_gate = known[np.argmin(np.abs(known[:, 0] - 2.5))]
    assert abs(np.remainder(at_gate[2] + np.pi / 2, np.pi) - np.pi / 2) <= np.radians(16)


def _crossing_y(path, x):
    """y where the planar polyline ``path`` (n, ≥2) first crosses the line x = ``x``."""
    for a, b in zip(path[:-1], path[1:]):
        if (a[0] - x) * (b[0] - x) <= 0 and a[0] != b[0]:
            return a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
    raise AssertionError("the path does not cross x = %.2f" % x)


def test_v1_guess_beyond_the_seen_map_goes_round_the_seen_walls():
    """S21 from the start: the gate is not yet in the seen map, the goal (5, 0) lies behind the lower wall's
    end. Beyond the frontier, v1 follows the frontier's geodesic: the CoM crosses the wall line inside the gate
    (0.1 < y < 1.1), clear of the wall's end by more than the table's half width; the straight guess
    (``geodesic_guess=False``) runs into the lower wall."""
    spec = spec_of("HRC-S21-v0")
    views = make_views(spec)
    start = np.array([[spec.start.x, spec.start.y]])
    ys = {}
    for geo in (True, False):
        v = FootprintVisionProvider(FootprintVisionConfig(geodesic_guess=geo))
        a = v.propose(views["g1"])
        assert not v.last_reached_goal and v.last_frontier_index < len(a)
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9
        ys[geo] = _crossing_y(np.vstack([start, a[:, :2]]), 2.5)
    half = Formation.from_scenario(spec).box[1] / 2
    assert 0.1 + half < ys[True] < 1.1, ys
    assert ys[False] < 0.1, ys


# --- vision-v2: the footprint kept where a partner pushed the formation beside a wall ----------------------


@pytest.mark.parametrize("sid", SCENARIOS)
def test_v2_is_registered_and_plans_as_v1_from_an_open_start(sid):
    """vision-v2 changes only what happens off the plan beside a wall: from each scenario's start its plan is
    vision-v1's, and it reports itself as the plan's source."""
    spec = spec_of(sid)
    views = make_views(spec)
    v2 = plugins.load("anchor_providers", "vision-v2")()
    assert v2.id == v2.source == "vision-v2"
    np.testing.assert_array_equal(v2.propose(views["g1"]), FootprintVisionProvider().propose(views["g1"]))
    assert v2.last_source == "vision-v2"


@pytest.mark.parametrize("sid,pose,v1_crosses", [("HRC-S22-v0", (1.47, 0.72, 0.37), True),
                                                 ("HRC-S23-v0", (1.92, 0.53, -0.07), True),
                                                 ("HRC-S31-v0", (3.3, 0.23, -0.17), False)])
def test_v2_plans_the_footprint_where_v1_fell_back_to_v0(sid, pose, v1_crosses):
    """Poses a drifter pushed the formation to on test-id (docs/COGNITION.md): the seen band round it is too
    thin for the footprint, so v1 took vision-v0's plan, which ignores the footprint and runs the formation
    into a wall (on S31 only later, beyond its known part); v2 plans the footprint through the unseen space near it (ray hits kept) and its known
    anchors clear the true walls, which it never reads."""
    spec = spec_of(sid)
    views = make_views(spec, pose)
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec))
    v1, v2 = FootprintVisionProvider(), vision_v2()
    a1, a2 = v1.propose(views["g1"]), v2.propose(views["g1"])
    assert v1.last_source == "vision" and v2.last_source == "vision-v2"
    k1 = np.vstack([pose, a1[:v1.last_frontier_index]])
    assert (min(chk.segment_clearance(k1[i], k1[i + 1], from_clear=i == 0) for i in range(len(k1) - 1)) <= 0.0) \
        == v1_crosses
    k2 = np.vstack([pose, a2[:v2.last_frontier_index]])
    assert len(k2) >= 3
    assert min(chk.segment_clearance(k2[i], k2[i + 1], from_clear=i == 0) for i in range(len(k2) - 1)) > 0.0
    assert np.hypot(a2[-1, 0] - spec.goal.x, a2[-1, 1] - spec.goal.y) < 1e-9


def test_v2_steps_onto_the_lattice_without_sweeping_into_a_seen_wall():
    """A wall 0.5 m beside the object, which the drifter has turned by −0.15 rad: the nearest lattice state
    (v1's, unchecked) turns it back to 0 rad and sweeps its end into the wall on the raster; v2's state is
    another of the same heading bins whose step keeps clear."""
    spec = spec_of("HRC-S23-v0")
    cfg = FootprintVisionConfig()
    blocked = np.zeros((80, 120), np.uint8)        # 6 m x 4 m from (-3, -2), a wall face at y = 0.5 m
    blocked[[0, -1], :] = blocked[:, [0, -1]] = 1
    blocked[int(round(2.5 / cfg.raster_res)):, :] = 1
    space = LatticeSpace(blocked, (-3.0, -2.0), Formation.from_scenario(spec), cfg, clear_obst=blocked)
    start = np.array([0.02, -0.03, -0.15])
    turn = np.abs(np.remainder(space.yaws - start[2] + np.pi, 2 * np.pi) - np.pi)
    ok = (space.lat_free & (turn <= 1.5 * 2 * math.pi / cfg.n_yaw)[:, None, None]).ravel()
    nearest, checked = _start_state(space, start, ok, None), _start_state(space, start, ok, 0.05)
    assert space.raster_clearance(start, space.node_pose(nearest)) < 0.0
    assert space.raster_clearance(start, space.node_pose(checked)) > 0.0 and ok[checked]


# --- vision-v3: hits remembered, and backing out of a contact ----------------------------------------------

DATA = pathlib.Path(__file__).parent / "data"


def recorded_views(name):
    """(spec, [g1 view with the human's as partner, ...]): the views both agents planned from at some plans
    of a test-id episode (ppo seed 2 with vision-v2; the file says which), recorded from the env."""
    d = json.loads((DATA / f"{name}.json").read_text())
    spec = spec_of(d["scenario"])

    def view(v):
        own = None if v["ray_own"] is None else np.array(v["ray_own"], bool)
        return AgentView(v["agent"], Pose2D(*v["pose"]), Pose2D(*v["object_pose"]), np.array(v["ray_angles"]),
                         np.array(v["ray_dist"]), v["ray_max"], spec.goal, spec, ray_own=own)
    return spec, [view(p["g1"]).with_partner(view(p["human"])) for p in d["views"]]


def known_clearance(spec, view, anchors, n):
    """Smallest clearance from the true walls of the formation's motion from the object's pose through the
    first ``n`` anchors (the first segment judged from where it leaves a contact, as the anchor audit does)."""
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec))
    o = view.object_pose
    k = np.vstack([(o.x, o.y, o.yaw), anchors[:n]])
    return min(chk.segment_clearance(k[i], k[i + 1], from_clear=i == 0) for i in range(len(k) - 1))


@pytest.mark.parametrize("sid", SCENARIOS)
def test_v3_is_registered_and_plans_as_v2_from_a_start(sid):
    """With nothing remembered yet and the formation clear of the walls, vision-v3's plan is vision-v2's."""
    spec = spec_of(sid)
    views = make_views(spec)
    v3 = plugins.load("anchor_providers", "vision-v3")()
    assert v3.id == v3.source == "vision-v3"
    v3.reset(spec, np.random.default_rng(0))
    np.testing.assert_array_equal(v3.propose(views["g1"]), vision_v2().propose(views["g1"]))
    assert v3.last_source == "vision-v3"


def test_v3_keeps_a_wall_a_later_view_misses_between_two_rays():
    """S21, test-id episode 42: at the start the agents see the lower gate wall; 8 s later, from up the
    corridor, it stands end-on between two rays that both pass it, and the wedge between them reads free.
    vision-v2's replan from those views cuts the wall's end; vision-v3, which saw the start, does not."""
    spec, (at_start, later) = recorded_views("views_S21_42")
    rng = np.random.default_rng(0)
    v2, v3 = vision_v2(), vision_v3()
    for p in (v2, v3):
        p.reset(spec, rng)
        p.propose(at_start)
    a2, a3 = v2.propose(later), v3.propose(later)
    assert known_clearance(spec, later, a2, v2.last_frontier_index) <= 0.0
    assert v3.last_frontier_index >= 3 and known_clearance(spec, later, a3, v3.last_frontier_index) > 0.0
    fresh = vision_v3()          # the memory is the episode's: after reset() the same views plan as v2's
    fresh.reset(spec, rng)
    np.testing.assert_array_equal(fresh.propose(later), a2)


@pytest.mark.parametrize("name", ["views_S22_14", "views_S23_35"])
def test_v3_backs_out_of_a_contact_where_v2_took_v0s_turn(name):
    """A drifter has pushed the formation against a wall beside the goal (S22 episode 14, S23 episode 35 of
    test-id): no start state fits, so vision-v2 took vision-v0's plan, whose turn in place sweeps the board
    through the wall. vision-v3 plans its own from a state it backs out to, and that motion leaves the
    contact and stays clear of the true walls."""
    spec, (view,) = recorded_views(name)
    v2, v3 = vision_v2(), vision_v3()
    for p in (v2, v3):
        p.reset(spec, np.random.default_rng(0))
    a2, a3 = v2.propose(view), v3.propose(view)
    assert v2.last_source == "vision" and known_clearance(spec, view, a2, 1) <= 0.0
    assert v3.last_source == "vision-v3"
    assert known_clearance(spec, view, a3, max(v3.last_frontier_index, 2)) > 0.0
