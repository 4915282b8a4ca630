"""Item-5 probe (#17): can a contestant's observation tell how hard the partner is being pulled?

    python scripts/probe_force_observability.py                 # 14 train episodes per scenario (2 blocks)
    python scripts/probe_force_observability.py --out docs/experiments/force-observability-robot-script.json

Protocol v2's partners let go when the internal force through the object stays above their tolerance
(humans/base.py ``ForceTolerance``); that, "drop", is most of robot-script's test-id losses, and the privileged
reference avoids it by knowing the partner's intent and tolerance. A learned G1 can only do the same if the
force shows in its 210-value observation (task/observation.py), which has no force slice. This probe plays
robot-script (a = 0) on protocol-v2 ``train`` episodes (never the test splits), and at every policy step
records the G1's observation beside the env's privileged ``internal_force`` of the last policy period [N] and
the partner model's ``intent`` (the share of the plan's pace it means to walk at; None for force-driven
models). It fits on the first block of each scenario (one draw of every partner model) and scores on the
second block (other draws of the same models, other starts):

- ridge regression (closed form, features standardised, λ chosen on the fit half by 5-fold CV), and
- a small MLP (2 × 128 ReLU, Adam, early-stopped on a slice of the fit half),

from the full observation and from its current frame only (no t−1, t−2 frames), and prints held-out R² for
the force and for the intent. It is a diagnostic, not an agent; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from hrc_bench.evaluation.episode import EpisodeWorker
from hrc_bench.evaluation.manifest import build_manifest
from hrc_bench.task.observation import FRAME, SLICES

TRACE: list[dict] = []
"""Per policy step of the episode being played: {"obs", "force", "intent"} (the recorder appends)."""


class ForceRecorder:
    """robot-script (a = 0) that reads the privileged state only to record it beside the observation."""

    id = "force-recorder-probe"
    controls = ("g1",)
    privileged = True

    def __init__(self):
        self.config, self.state = {}, None

    def reset(self, seed: int) -> None:
        self.state = None

    def observe_partner(self, partner: dict) -> None:
        pass

    def observe_privileged(self, state: dict | None) -> None:
        self.state = state

    def act(self, observations: dict) -> dict:
        if self.state is not None:
            TRACE.append({"obs": np.asarray(observations["g1"], np.float64).copy(),
                          "force": float(self.state["internal_force"]),
                          "intent": self.state["partner_intent"]})
        return {"g1": np.zeros(11, np.float32)}


def force_recorder(checkpoint: str | None = None, **kwargs) -> ForceRecorder:
    """Agent factory for ``EpisodeWorker("__main__:force_recorder")``."""
    return ForceRecorder()


def collect(specs: list) -> list[dict]:
    """One {"spec", "success", "failure", "X", "force", "intent"} per episode played."""
    worker, out, t0 = EpisodeWorker("__main__:force_recorder", None, act_timeout_s=None), [], time.time()
    try:
        for k, spec in enumerate(specs):
            TRACE.clear()
            e = worker.run(spec)
            if e.get("error"):
                raise SystemExit(f"episode {spec.index} failed: {e['error']}")
            steps = TRACE[1:]          # the first step's force is the reset's 0, not a measurement
            out.append({"spec": spec, "success": bool(e["success"]), "failure": e["failure"],
                        "X": np.stack([s["obs"] for s in steps]) if steps else np.zeros((0, 210)),
                        "force": np.array([s["force"] for s in steps]),
                        "intent": np.array([np.nan if s["intent"] is None else float(s["intent"]) for s in steps])})
            print(f"  {k + 1}/{len(specs)} episodes, {sum(len(o['force']) for o in out)} steps "
                  f"({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    finally:
        worker.close()
    return out


def r2(y: np.ndarray, p: np.ndarray) -> float:
    return float(1.0 - np.sum((y - p) ** 2) / max(np.sum((y - y.mean()) ** 2), 1e-12))


def ridge(Xf: np.ndarray, yf: np.ndarray, Xt: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, float]:
    """Held-out predictions and the λ chosen by 5-fold CV over the fit half's episodes (``groups``)."""
    mu, sd = Xf.mean(0), Xf.std(0) + 1e-8
    A, B = (Xf - mu) / sd, (Xt - mu) / sd
    ym = yf.mean()

    def fit(a, y, lam):
        return np.linalg.solve(a.T @ a + lam * np.eye(a.shape[1]), a.T @ (y - ym))

    folds = np.unique(groups) % 5
    best, best_lam = -np.inf, 1.0
    for lam in (0.1, 1.0, 10.0, 100.0, 1000.0):
        score = []
        for f in range(5):
            held = np.isin(groups, np.unique(groups)[folds == f])
            if held.all() or not held.any():
                continue
            w = fit(A[~held], yf[~held], lam)
            score.append(r2(yf[held], A[held] @ w + ym))
        if score and np.mean(score) > best:
            best, best_lam = float(np.mean(score)), lam
    return B @ fit(A, yf, best_lam) + ym, best_lam


def mlp(Xf: np.ndarray, yf: np.ndarray, Xt: np.ndarray, seed: int = 0) -> np.ndarray:
    """Held-out predictions of a 2 × 128 ReLU MLP, early-stopped on the last 20 % of the fit half."""
    import torch

    torch.manual_seed(seed)
    mu, sd = Xf.mean(0), Xf.std(0) + 1e-8
    ym, ys = yf.mean(), yf.std() + 1e-8
    cut = int(0.8 * len(Xf))
    t = lambda a: torch.as_tensor(a, dtype=torch.float32)  # noqa: E731
    A, y = t((Xf - mu) / sd), t((yf - ym) / ys)
    net = torch.nn.Sequential(torch.nn.Linear(A.shape[1], 128), torch.nn.ReLU(), torch.nn.Linear(128, 128),
                              torch.nn.ReLU(), torch.nn.Linear(128, 1))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-4)
    best, state, patience = np.inf, None, 0
    for epoch in range(400):
        perm = torch.randperm(cut)
        for i in range(0, cut, 128):
            idx = perm[i:i + 128]
            opt.zero_grad()
            loss = torch.mean((net(A[idx]).squeeze(-1) - y[idx]) ** 2)
            loss.backward()
            opt.step()
        with torch.no_grad():
            val = float(torch.mean((net(A[cut:]).squeeze(-1) - y[cut:]) ** 2))
        if val < best - 1e-4:
            best, state, patience = val, {k: v.clone() for k, v in net.state_dict().items()}, 0
        elif (patience := patience + 1) >= 30:
            break
    net.load_state_dict(state)
    with torch.no_grad():
        return net(t((Xt - mu) / sd)).squeeze(-1).numpy() * ys + ym


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--episodes", type=int, default=14, help="train episodes per scenario (whole blocks, even count)")
    ap.add_argument("--out", default=None, help="write the figures (and per-episode counts) as JSON here")
    args = ap.parse_args(argv)
    from hrc_bench.humans.splits import v2_models
    specs = build_manifest(args.scenarios, split="train", episodes_per_scenario=args.episodes, protocol="v2")
    eps = collect(specs)
    n_models = len(v2_models())
    fit_half = np.array([(e["spec"].episode // n_models) % 2 == 0 for e in eps])   # even blocks fit, odd score
    rows, result = [], {"episodes": len(eps), "split": "train", "agent": "robot-script (a = 0)",
                        "steps": int(sum(len(e["force"]) for e in eps)), "figures": []}
    current = np.r_[np.arange(FRAME.stop), np.arange(SLICES["rays"].start, SLICES["rays"].stop)]
    for target in ("force", "intent"):
        X = np.concatenate([e["X"] for e in eps])
        y = np.concatenate([e[target] for e in eps])
        g = np.concatenate([np.full(len(e[target]), i) for i, e in enumerate(eps)])
        half = np.concatenate([np.full(len(e[target]), fit_half[i]) for i, e in enumerate(eps)])
        ok = np.isfinite(y)
        for features, cols in (("full observation (210)", slice(None)), ("current frame only (94)", current)):
            Xf, yf, Xt, yt = X[ok & half][:, cols], y[ok & half], X[ok & ~half][:, cols], y[ok & ~half]
            p_ridge, lam = ridge(Xf, yf, Xt, g[ok & half])
            p_mlp = mlp(Xf, yf, Xt)
            fig = {"target": target, "features": features, "fit_steps": int(len(yf)), "test_steps": int(len(yt)),
                   "std": float(yt.std()), "r2_ridge": r2(yt, p_ridge), "ridge_lambda": lam, "r2_mlp": r2(yt, p_mlp),
                   "mae_mlp": float(np.mean(np.abs(yt - p_mlp)))}
            result["figures"].append(fig)
            rows.append(f"| {target} | {features} | {fig['fit_steps']} / {fig['test_steps']} | {fig['std']:.3g} | "
                        f"{fig['r2_ridge']:.2f} | {fig['r2_mlp']:.2f} | {fig['mae_mlp']:.3g} |")
    print(f"\n{len(eps)} protocol-v2 train episodes, {result['steps']} policy steps, robot-script (a = 0); "
          f"fit on even blocks, scored on odd ones\n")
    print("| target | features | steps fit / scored | std (scored) | R² ridge | R² MLP | MLP mean abs. error |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(result, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
