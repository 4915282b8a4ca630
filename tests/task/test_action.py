"""The one action rule (hrc_bench/task/action.py): NaN/inf or a wrong shape is an ActionError naming the agent,
the expected shape and what was given; values outside [-1, 1] are clipped; valid values pass unchanged."""
import numpy as np
import pytest

from hrc_bench.errors import ActionError, UnknownNameError
from hrc_bench.task.action import validate, validate_actions


@pytest.mark.parametrize("bad, given", [
    (np.full(11, np.nan), "NaN at indices [0, 1"),
    (np.r_[np.zeros(10), np.inf], "inf at indices [10]"),
    (np.r_[np.nan, -np.inf, np.zeros(9)], "NaN and inf at indices [0, 1]"),
    (np.zeros(10), "shape (10,)"),
    (np.zeros((2, 11)), "shape (2, 11)"),
    (0.5, "shape ()"),
    ("forward", "not numeric (str"),
    (None, "shape ()"),  # np.asarray(None, float) is nan of shape ()
])
def test_bad_action_names_agent_expected_shape_and_what_was_given(bad, given):
    with pytest.raises(ActionError) as e:
        validate(bad, "g1")
    msg = str(e.value)
    assert isinstance(e.value, ValueError)
    assert "'g1'" in msg and "shape (11,)" in msg and given in msg, msg


def test_valid_values_pass_bit_for_bit_as_float64():
    a32 = np.linspace(-1, 1, 11).astype(np.float32)
    out = validate(a32, "g1")
    assert out.dtype == np.float64 and np.array_equal(out, a32.astype(np.float64))
    a64 = np.linspace(-0.9, 0.9, 11)
    assert validate(a64, "g1").tobytes() == a64.tobytes()
    assert validate(list(a64), "g1").tobytes() == a64.tobytes()
    assert validate(a64, "g1") is not a64  # a copy: the caller's array is never kept


def test_out_of_range_is_clipped_and_the_rule_is_idempotent():
    a = np.array([2.0, -3.0, 0.5, 1.5, -1.5, 0.2, 7.0, -0.1, 1.0, -1.0, 0.0], np.float32)
    out = validate(a, "g1")
    np.testing.assert_array_equal(out, np.clip(a.astype(np.float64), -1, 1))
    assert validate(out, "g1").tobytes() == out.tobytes()


def test_a_step_needs_one_action_per_acting_agent():
    ok = np.zeros(11)
    got = validate_actions({"human": ok, "g1": ok}, ["g1", "human"])
    assert list(got) == ["g1", "human"]
    with pytest.raises(ActionError, match=r"no action for \['human'\].*\(11,\)"):
        validate_actions({"g1": ok}, ["g1", "human"])
    with pytest.raises(UnknownNameError, match="unknown acting agent 'robot2'; valid: g1"):
        validate_actions({"g1": ok, "robot2": ok}, ["g1"])
    with pytest.raises(ActionError, match=r"must be a dict.*got ndarray"):
        validate_actions(ok, ["g1"])
    with pytest.raises(ActionError, match="'human'.*NaN"):
        validate_actions({"g1": ok, "human": np.full(11, np.nan)}, ["g1", "human"])
