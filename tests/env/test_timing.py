"""The engine's timing hooks (hrc_bench/env/timing.py): each section reported as often as documented, and
timing changes nothing the env does."""
import numpy as np

from hrc_bench.env import readout
from hrc_bench.env.core import HRCCore
from hrc_bench.env.timing import RESET_SECTIONS, SECTIONS, StepTimers


def test_a_step_reports_each_section_and_behaves_the_same():
    timed, plain = HRCCore("HRC-S11-v0", anchors="straight", timers=StepTimers(keep=("controller",))), \
        HRCCore("HRC-S11-v0", anchors="straight")
    try:
        for core in (timed, plain):
            core.reset(seed=0)
        assert timed.timers.take()[1] == dict.fromkeys(SECTIONS, 0) | dict.fromkeys(RESET_SECTIONS, 1)
        out_t, out_p = timed.step({}), plain.step({})
        seconds, calls = timed.timers.take()
        world = timed.world
        wbc_per_step = world.dt_policy / world.g1.ctrl.dt  # WBC ticks in one policy step (60)
        assert calls == {"physics": world.n_sub, "controller": round(wbc_per_step), "partner": world.n_sub + 1,
                         "sensing": 2, "cognition": 1} | dict.fromkeys(RESET_SECTIONS, 0)
        assert all(seconds[k] > 0 for k in SECTIONS)
        assert len(timed.timers.durations["controller"]) == calls["controller"]
        assert timed.timers.take()[1] == dict.fromkeys(SECTIONS + RESET_SECTIONS, 0)
        for core in (timed, plain):                    # a reset after a step rebuilds, places and settles
            core.reset(seed=1)
        seconds, calls = timed.timers.take()
        assert all(calls[k] == 1 and seconds[k] > 0 for k in RESET_SECTIONS)
        assert np.array_equal(readout.state(timed), readout.state(plain)) and out_t[1] == out_p[1]
    finally:
        timed.close()
        plain.close()


def test_the_host_probe_times_the_same_work_every_call_and_refuses_after_close():
    import pytest

    from hrc_bench.env.timing import HostProbe

    probe = HostProbe(boxes=4, steps=20)
    try:
        first = probe.measure()
        after_first = probe.state()
        second = probe.measure()
        assert np.isfinite(first) and first > 0 and np.isfinite(second) and second > 0
        assert after_first.shape == (4, 3)
        assert np.array_equal(probe.state(), after_first)       # restored, then the same 20 steps again
        assert np.all(after_first[:, 2] > 0.05)                 # the cubes rest on the plane, not through it
    finally:
        probe.close()
    probe.close()                                                # idempotent
    with pytest.raises(RuntimeError, match="after close"):
        probe.measure()
    with pytest.raises(ValueError, match="boxes >= 1"):
        HostProbe(boxes=0)
