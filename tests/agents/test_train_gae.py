import torch

from hrc_bench_agents.common.gae import gae


def test_gae_hand_computed():
    # one env, 3 steps: step 0 ordinary, step 1 truncated (bootstrap 5.0), step 2 terminated.
    g, lam = 0.9, 0.5
    r = torch.tensor([[1.0], [2.0], [3.0]])
    v = torch.tensor([[0.5], [1.0], [2.0]])
    nv = torch.tensor([[1.0], [5.0], [7.0]])    # V(s1); V(final obs of ep 1); ignored (terminal)
    term = torch.tensor([[False], [False], [True]])
    trunc = torch.tensor([[False], [True], [False]])
    adv, ret = gae(r, v, nv, term, trunc, g, lam)
    d2 = 3.0 - 2.0                      # terminal: no bootstrap
    d1 = 2.0 + g * 5.0 - 1.0            # truncated: bootstrap, then the recursion is cut
    d0 = 1.0 + g * 1.0 - 0.5
    a2, a1 = d2, d1
    a0 = d0 + g * lam * a1
    assert torch.allclose(adv[:, 0], torch.tensor([a0, a1, a2]))
    assert torch.allclose(ret, adv + v)


def test_gae_multi_head_is_linear():
    T, N, H = 5, 2, 3
    torch.manual_seed(0)
    r, v, nv = torch.randn(T, N, H), torch.randn(T, N, H), torch.randn(T, N, H)
    term = torch.zeros(T, N, dtype=torch.bool)
    trunc = torch.zeros(T, N, dtype=torch.bool)
    term[2, 0] = True
    trunc[3, 1] = True
    adv, _ = gae(r, v, nv, term, trunc, 0.99, 0.95)
    total, _ = gae(r.sum(-1), v.sum(-1), nv.sum(-1), term, trunc, 0.99, 0.95)
    assert torch.allclose(adv.sum(-1), total, atol=1e-5)
