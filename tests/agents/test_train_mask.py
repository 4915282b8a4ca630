"""Rows where another policy acted for a learner (a scripted partner's sub-envs) give that learner's actor
nothing: its advantage there is 0, HAPPO's ratio product skips them, a local critic does not fit them."""
import pytest
import torch
from fake_marl_env import env_fns

from hrc_bench_agents.common.buffer import RolloutBuffer
from hrc_bench_agents.happo import HAPPO
from hrc_bench_agents.hatrpo import HATRPO
from hrc_bench_agents.ippo import IPPO
from hrc_bench_agents.mappo import MAPPO
from hrc_bench_agents.pcgrad import PCGrad
from hrc_bench_agents import happo

T, N = 16, 4


def _filled(cfg, algo, seed=0):
    g = torch.Generator().manual_seed(seed)
    buf = RolloutBuffer(T, N, algo.agents, algo.obs_dim, algo.act_dim, algo.heads, inactive={"human": [0]})
    for t in range(T):
        obs = {a: torch.randn(N, algo.obs_dim, generator=g) for a in algo.agents}
        actions, logp, values = algo.act(obs)
        r = torch.randn(N, generator=g)
        buf.add(t, obs, actions, logp, values, r, r[:, None].expand(N, algo.heads), torch.zeros(N, dtype=torch.bool),
                torch.zeros(N, dtype=torch.bool))
    buf.finish(algo.value({a: torch.randn(N, algo.obs_dim, generator=g) for a in algo.agents}))
    return buf


def _scramble_inactive(buf, agent="human"):
    """What the agent 'did' in its inactive sub-env: actions and log-probs it never applied, replaced."""
    buf.actions[agent][:, 0] = torch.randn(T, buf.actions[agent].shape[-1])
    buf.logp[agent][:, 0] = torch.randn(T)


def test_the_acted_rows_are_the_active_sub_envs_in_flat_order(tiny_cfg):
    algo = IPPO(tiny_cfg())
    buf = _filled(tiny_cfg(), algo)
    rows = buf.acted_rows("human").reshape(T, N)
    assert not rows[:, 0].any() and rows[:, 1:].all() and buf.acted_rows("g1").all()
    algo.compute_advantages(buf)
    adv = algo.policy_advantage(buf, "human").reshape(T, N)
    assert (adv[:, 0] == 0).all()
    assert adv[:, 1:].mean().abs() < 1e-5 and adv[:, 1:].std() == pytest.approx(1.0, abs=1e-4)
    assert (algo.policy_advantage(buf, "g1") != 0).all()


@pytest.mark.parametrize("cls", [IPPO, MAPPO, HAPPO, HATRPO, PCGrad], ids=lambda c: c.name)
def test_what_the_human_did_where_it_did_not_act_changes_nothing_it_learns(tiny_cfg, cls):
    cfg = tiny_cfg(learners=("g1", "human"), num_envs=N)
    results = []
    for scramble in (False, True):
        torch.manual_seed(0)
        algo = cls(cfg)
        buf = _filled(cfg, algo)
        if scramble:
            _scramble_inactive(buf)
        algo.update(buf)
        results.append({k: v.clone() for k, v in algo.actors["human"].state_dict().items()})
    for k in results[0]:
        torch.testing.assert_close(results[0][k], results[1][k], msg=k)


def test_happo_passes_a_ratio_of_one_through_the_humans_inactive_rows(tiny_cfg):
    cfg = tiny_cfg(learners=("g1", "human"), num_envs=N)
    algo = HAPPO(cfg)
    for _ in range(8):                             # until the human is updated first in one iteration
        buf = _filled(cfg, algo)
        algo.update(buf)
        if algo.last_order == ["human", "g1"]:
            break
    factor = algo.last_factors["g1"].reshape(T, N)
    assert (factor[:, 0] == 1).all() and not (factor[:, 1:] == 1).all()


def test_a_run_with_scripted_partner_sub_envs_logs_each_groups_success(tiny_cfg, tmp_path):
    cfg = tiny_cfg(learners=("g1", "human"), total_steps=128 * 2, scripted_partner_envs=3)
    res = happo.train(cfg, env_fns(8, ("g1", "human")), out_dir=str(tmp_path / "run"), progress=False)
    keys = set().union(*res.history)
    assert {"episode/success_rate/scripted_partner", "episode/success_rate/learned_human"} <= keys
