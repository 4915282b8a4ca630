"""The controller's tasks come from a list of names (control/wbc_tasks.py): a new task is one registered class
and one name in WBCConfig.tasks; the control period (``control``) runs the whole tick on the model alone."""
import numpy as np
import pytest

from hrc_bench.control import command as C
from hrc_bench.control.tasks import PositionTask
from hrc_bench.control.wbc import DEFAULT_TASKS, G1WholeBodyController, WBCConfig
from hrc_bench.control.wbc_tasks import WBC_TASKS, wbc_task
from hrc_bench.errors import UnknownNameError


def test_every_default_task_is_registered_and_follows_the_tick():
    c = G1WholeBodyController()
    assert set(DEFAULT_TASKS) <= set(WBC_TASKS)
    assert list(c.task_by_name) == list(DEFAULT_TASKS) and list(c.task_by_name.values()) == c.tasks
    assert all(callable(getattr(t, "follow", None)) for t in c.tasks)
    assert [t.side for t in c.tasks[:2]] == [0, 1] and [t.side for t in c.tasks[6:8]] == [0, 1]


def test_an_unknown_task_name_is_a_clear_error():
    with pytest.raises(UnknownNameError, match="unknown WBC task 'elbow'.*wrist_left"):
        G1WholeBodyController(WBCConfig(tasks=(*DEFAULT_TASKS, "elbow")))


@pytest.fixture
def raised_hand():
    """A test task: the left hand ``lift`` [m] above its reference target, registered for this test only."""
    @wbc_task("test_left_hand_up")
    class LeftHandUp(PositionTask):
        def __init__(self, model, cfg):
            super().__init__(model, "left_rubber_hand", 1000.0, cfg.gain)
            self.calls, self.lift = 0, 0.0

        def follow(self, r):
            self.calls += 1
            self.target[:] = r.wrist_targets[0] + (0.0, 0.0, self.lift)
    yield "test_left_hand_up"
    del WBC_TASKS["test_left_hand_up"]


def test_a_new_task_is_one_class_and_one_name(raised_hand):
    base = G1WholeBodyController()
    new = G1WholeBodyController(WBCConfig(tasks=(*DEFAULT_TASKS, raised_hand)))
    up = new.task_by_name[raised_hand]
    base.reset(), new.reset()
    up.lift = 0.10    # after the reset's IK, which checks the hands reach their nominal targets
    for c in (base, new):
        c.set_command(np.array([0, 0, 0, *c.nominal, *np.zeros(6)], float))
        for _ in range(120):
            c.tick()
    assert up.calls >= 120
    z_base, z_new = base.measure(base.q_ref).wrists[0, 2], new.measure(new.q_ref).wrists[0, 2]
    assert z_new - z_base > 0.05  # the new task pulls the left hand up (its weight beats the wrist task's 30)


def test_the_control_period_yields_to_a_pull_at_the_hands():
    """control(): the admittance turns a forward pull at both hands into a forward base velocity."""
    out = {}
    for name, fx in (("still", 0.0), ("pulled", 30.0)):
        c = G1WholeBodyController()
        q = c.reset()
        u = C.zeros()
        u[C.HCOM], u[C.PITCH] = c.nominal
        c.set_command(u)
        forces = np.array([[fx, 0.0, 0.0], [fx, 0.0, 0.0]])
        for _ in range(60):   # 0.5 s: the robot tracked perfectly (q_meas = q_ref)
            q, v = c.control(q.copy(), forces)
        out[name] = (c.loco.base[0], c.hand_forces_filtered.copy())   # the walking reference, not the pelvis
        # (the balance regulation moves the pelvis back against a forward pull)
    # walked forward, toward the pull (Δv = 2·30 N / 100 N·s/m, shaped); the still one stays
    assert abs(out["still"][0]) < 1e-9
    assert out["pulled"][0] > 0.02          # ≤ admittance_max 0.3 m/s, low-passed, shaped and stepped
    np.testing.assert_allclose(out["pulled"][1][:, 0], 30.0, rtol=0.02)  # the filter has taken the force
