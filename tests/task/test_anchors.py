import numpy as np

from hrc_bench import plugins
from hrc_bench.cognition.footprint import Formation, FormationChecker
from hrc_bench.cognition.oracle import OracleProvider
from hrc_bench.cognition.consensus import disagreement
from hrc_bench.task.anchors import AnchorAudit

S21 = plugins.load("scenarios", "HRC-S21-v0")   # a wall across x = 2.5 m with a 1 m gate at y = 0.6 m


class _Layer:
    """The cognition layer as the audit reads it: its plan count, anchor index, path and headings."""

    def __init__(self, origin, anchors):
        self.n_replans, self.index, self.last_disagreement_m = 1, 0, 0.0
        self.set(origin, anchors)

    def set(self, origin, anchors):
        self.path = np.vstack([np.asarray(origin, float)[None, :2], np.asarray(anchors, float)[:, :2]])
        self.path_yaw = np.r_[origin[2], np.asarray(anchors, float)[:, 2]]


def test_clearance_is_the_formations_distance_from_the_walls():
    chk = FormationChecker(S21.walls, Formation.from_scenario(S21), arena=S21.arena)
    assert abs(chk.clearance((0.0, 0.0, 0.0)) - 0.87) < 1e-6     # the G1's disc to the arena's edge at x = -2
    assert chk.clearance((2.0, 0.0, 0.0)) == 0.0                  # across the wall below the gate
    assert chk.segment_clearance((0.0, 0.0, 0.0), (2.0, 0.0, 0.0)) == 0.0
    assert 0.0 < chk.segment_clearance((1.6, 0.6, 0.0), (3.4, 0.6, 0.0)) < 0.3   # through the gate, end-on


def test_a_plan_through_the_wall_is_a_planning_failure_and_the_oracles_is_not():
    start = (0.0, 0.0, 0.0)
    audit = AnchorAudit()
    audit.reset(S21, start)
    straight = [(x, 0.0, 0.0) for x in (1.25, 2.5, 3.75, 5.0)]
    layer = _Layer(start, straight)
    for i in range(3):                 # the object heads for anchors 0, 1, 2 of the straight line
        layer.index = i
        audit.follow(layer)
    r = audit.result(success=False, failure="collision")
    assert r["anchor_crossed_wall"] and r["planning_failure"] and r["anchor_clearance_m"] == 0.0
    assert r["anchor_fallbacks"] == 0
    layer.n_fallbacks = 2      # both agents' proposals were a fallback's
    audit.follow(layer)
    assert audit.result(success=False, failure="collision")["anchor_fallbacks"] == 2
    assert r["replans"] == 0 and abs(r["anchor_length_ratio"] * audit._oracle_length() - 2.5) < 1e-3  # 2 segments done

    audit.reset(S21, start)
    plan = OracleProvider().plan(S21, start)
    layer = _Layer(start, plan)
    for i in range(len(plan)):
        layer.index = i
        audit.follow(layer)
    r = audit.result(success=True, failure=None)
    assert not r["anchor_crossed_wall"] and not r["planning_failure"] and r["anchor_clearance_m"] > 0.05
    assert abs(r["anchor_length_ratio"] - 1.0) < 1e-3            # it followed the oracle's own path to its end
    assert audit.result(success=False, failure="collision")["planning_failure"] is False  # a control failure


def test_disagreement_of_two_proposals():
    start = np.zeros(3)
    a = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert disagreement([a, a.copy()], start) == 0.0
    b = a + [0.0, 0.3, 0.0]
    assert abs(disagreement([a, b], start) - 0.3) < 0.01      # resampled by arc length from the start
    assert disagreement([a, b], start) == disagreement([b, a], start)


def test_a_plan_made_against_a_wall_is_judged_from_where_it_is_clear():
    """The formation already touches S21's lower wall when the plan is made (a partner pushed it there): a
    first segment that backs away is not a crossing; a later segment back into the wall is."""
    chk = FormationChecker(S21.walls, Formation.from_scenario(S21), arena=S21.arena)
    touching = (2.0, 0.0, 0.0)
    assert chk.clearance(touching) == 0.0
    assert chk.segment_clearance(touching, (0.5, 0.0, 0.0)) == 0.0
    assert chk.segment_clearance(touching, (0.5, 0.0, 0.0), from_clear=True) > 0.0
    assert chk.segment_clearance(touching, (2.05, 0.0, 0.0), from_clear=True) == float("inf")   # never clear
    audit = AnchorAudit()
    audit.reset(S21, (0.0, 0.0, 0.0))
    layer = _Layer(touching, [(0.5, 0.0, 0.0), (0.0, 0.0, 0.0)])
    audit.follow(layer)
    assert not audit.result(success=False, failure="collision")["planning_failure"]
    layer = _Layer(touching, [(0.5, 0.0, 0.0), (2.0, 0.0, 0.0)])
    layer.n_replans = 2
    for i in range(2):
        layer.index = i
        audit.follow(layer)
    r = audit.result(success=False, failure="collision")
    assert r["anchor_crossed_wall"] and r["planning_failure"]


def test_leaving_the_arena_crosses_no_wall():
    """S21's upper wall reaches the arena's top edge (y = 3): a plan past that edge, clear of the wall bodies,
    is no crossing (nothing stands there; the floor goes on), while the same plan into the wall is one."""
    start = (0.0, 2.6, 0.0)
    assert FormationChecker(S21.walls, Formation.from_scenario(S21), arena=S21.arena).clearance(
        (0.5, 3.1, 0.0)) == 0.0                                    # past the edge: the oracle's bound
    audit = AnchorAudit()
    audit.reset(S21, start)
    layer = _Layer(start, [(0.5, 3.1, 0.0), (1.2, 3.1, 0.0)])
    for i in range(2):
        layer.index = i
        audit.follow(layer)
    r = audit.result(success=False, failure="timeout")
    assert not r["anchor_crossed_wall"] and not r["planning_failure"] and r["anchor_clearance_m"] > 0.2
    layer = _Layer(start, [(0.5, 3.1, 0.0), (2.5, 3.1, 0.0)])   # on into the upper wall's top end
    layer.n_replans = 2
    for i in range(2):
        layer.index = i
        audit.follow(layer)
    assert audit.result(success=False, failure="collision")["planning_failure"]


def test_backing_out_of_a_contact_is_no_crossing_however_close_its_first_clear_sample():
    """A plan made while the human's disc touches S21's lower wall (x = 1.5 is contact) backs away: its first
    sample clear of the wall is 19 µm clear, which is no touch (the record shows the clearance to µm)."""
    chk = FormationChecker(S21.walls, Formation.from_scenario(S21))
    touching = (1.5 + chk.sweep_step - 2e-5, 0.0, 0.0)
    assert chk.clearance(touching) == 0.0
    assert 0.0 < chk.segment_clearance(touching, (0.5, 0.0, 0.0), from_clear=True) < 5e-5
    audit = AnchorAudit()
    audit.reset(S21, (0.0, 0.0, 0.0))
    audit.follow(_Layer(touching, [(0.5, 0.0, 0.0), (0.0, 0.0, 0.0)]))
    r = audit.result(success=False, failure="collision")
    assert not r["anchor_crossed_wall"] and not r["planning_failure"] and 0.0 < r["anchor_clearance_m"] < 5e-5
