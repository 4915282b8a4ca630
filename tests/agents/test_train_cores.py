"""Algorithmic cores: HAPPO's ratio product, HATRPO's KL bound, PCGrad's projection."""
import copy

import numpy as np
import torch
from fake_marl_env import env_fns

from hrc_bench_agents.common.buffer import RolloutBuffer
from hrc_bench_agents.common.networks import gaussian_kl
from hrc_bench_agents.common.rollout import EpisodeStats, VecMultiAgentEnv, collect
from hrc_bench_agents.happo import HAPPO
from hrc_bench_agents.hatrpo import HATRPO
from hrc_bench_agents.pcgrad import pcgrad


def _filled(algo, cfg):
    vec = VecMultiAgentEnv(env_fns(cfg.num_envs), seed=cfg.seed)
    buf = RolloutBuffer(cfg.rollout_steps, vec.num_envs, algo.agents, 210, 11, algo.heads)
    collect(vec, algo, buf, vec.reset(), EpisodeStats(vec.num_envs), cfg.reward_terms)
    vec.close()
    return buf


def test_happo_factor_is_product_of_earlier_ratios(tiny_cfg):
    cfg = tiny_cfg(num_envs=4)
    algo = HAPPO(cfg)
    buf = _filled(algo, cfg)
    algo.update(buf)
    order = algo.last_order
    assert sorted(order) == ["g1", "human"]
    expected = torch.ones(buf.steps * buf.num_envs)
    with torch.no_grad():
        for a in order:
            assert torch.allclose(algo.last_factors[a], expected, rtol=1e-5, atol=1e-6)
            new = algo.actors[a].log_prob(buf.flat(buf.obs[a]), buf.flat(buf.actions[a]))
            expected = expected * torch.exp(new - buf.flat(buf.logp[a]))
    assert not torch.allclose(algo.last_factors[order[1]], torch.ones_like(expected))  # non-trivial


def test_happo_order_is_random(tiny_cfg):
    cfg = tiny_cfg(num_envs=2, rollout_steps=4, epochs=1)
    algo = HAPPO(cfg)
    orders = set()
    for _ in range(8):
        algo.update(_filled(algo, cfg))
        orders.add(tuple(algo.last_order))
    assert len(orders) == 2


def test_hatrpo_accepted_step_within_kl_bound(tiny_cfg):
    cfg = tiny_cfg(num_envs=4, kl_threshold=0.01)
    algo = HATRPO(cfg)
    buf = _filled(algo, cfg)
    old = copy.deepcopy(algo.actors)
    algo.update(buf)
    assert any(algo.last_accepted.values())
    with torch.no_grad():
        for a in algo.agents:
            obs = buf.flat(buf.obs[a])
            kl = gaussian_kl(old[a].dist(obs), algo.actors[a].dist(obs)).mean().item()
            assert kl <= cfg.kl_threshold + 1e-6
            assert abs(kl - algo.last_kl[a]) < 1e-6
            if algo.last_accepted[a]:
                assert kl > 0


def test_pcgrad_projection_removes_conflicts():
    rng = np.random.default_rng(0)
    for trial in range(50):
        K, D = int(rng.integers(2, 5)), 7
        grads = [torch.randn(D, generator=torch.Generator().manual_seed(trial * 10 + k), dtype=torch.float64)
                 for k in range(K)]
        proj, total = pcgrad(grads, rng)
        for i in range(K):
            for j in range(K):
                if i != j and float(grads[i] @ grads[j]) < 0:       # i was projected against j
                    assert float(proj[i] @ grads[j]) >= -1e-9
            for j in range(K):                                       # in fact: against every other term
                if i != j:
                    assert float(proj[i] @ grads[j]) >= -1e-9
        assert torch.allclose(total, torch.stack(proj).sum(0))


def test_pcgrad_two_terms_matches_yu_et_al():
    g1, g2 = torch.tensor([1.0, 0.0]), torch.tensor([-1.0, 1.0])
    proj, _ = pcgrad([g1, g2], np.random.default_rng(0))
    assert torch.allclose(proj[0], g1 - (g1 @ g2) / (g2 @ g2) * g2)
    assert torch.allclose(proj[1], g2 - (g2 @ g1) / (g1 @ g1) * g1)
    same, _ = pcgrad([g1, 2 * g1], np.random.default_rng(0))     # no conflict: unchanged
    assert torch.allclose(same[0], g1) and torch.allclose(same[1], 2 * g1)
