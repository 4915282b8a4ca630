#!/usr/bin/env bash
# Train, export and evaluate reference agents one after another (issue 7's "train for real" item).
#
#   scripts/reference_agents.sh happo:0:20000 ippo:0:8192 ...      # AGENT:SEED:STEPS
#
# Each entry: `hrc-bench train` (resumed from its last checkpoint if one exists and the run is not done) →
# an evaluation-only export in agents/checkpoints/AGENT-sSEED.pt → `hrc-bench evaluate` on all nine scenarios
# with the test partners (resumes from its episode log) → leaderboard/results/AGENT-v0__oracle__seedSEED.json.
# Interrupt it at any point and run the same line again: finished work is kept.
# COMMIT=1 commits each exported checkpoint before it is evaluated (so the record's git commit holds the
# weights it scored and the checkout is clean) and each record after it is written; use it on a branch.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib_train.sh
WORKERS="${WORKERS:-2}"
ENVS="${ENVS:-4}"
INIT_LOG_STD="${INIT_LOG_STD:--1.6}"

for entry in "$@"; do
    IFS=: read -r agent seed steps <<<"$entry"
    run="runs/train/${agent}-s${seed}"
    ckpt="agents/checkpoints/${agent}-s${seed}.pt"
    train_once "$run" "$agent seed $seed, $steps steps" --agent "$agent" --steps "$steps" --envs "$ENVS" \
        --workers "$WORKERS" --seed "$seed" --init-log-std "$INIT_LOG_STD" --checkpoint-every 5 --no-progress
    if [[ ! -f "$ckpt" || "$run/checkpoint_last.pt" -nt "$ckpt" ]]; then   # (re)export a newer training run
        export_policy "$run/checkpoint_last.pt" "$ckpt"
        cp "$run/config.json" "agents/checkpoints/${agent}-s${seed}.config.json"
    fi
    if [[ "${COMMIT:-0}" == 1 ]]; then
        git add agents/checkpoints
        git diff --cached --quiet || git commit -q -m "$agent seed $seed: evaluation-only checkpoint ($steps steps)"
    fi
    echo "== evaluate $agent seed $seed ($(date -u +%H:%M))"
    hrc-bench evaluate --agent "$agent" --checkpoint "$ckpt" --scenarios all --partners test --anchors oracle \
        --workers "$WORKERS" --train-seed "$seed" --out "runs/eval/${agent}-s${seed}" --no-progress
    mkdir -p leaderboard/results
    hrc-bench submit "runs/eval/${agent}-s${seed}"      # the board's naming rule: AGENT-v0__oracle__seedSEED.json
    if [[ "${COMMIT:-0}" == 1 ]]; then
        git add leaderboard/results
        git diff --cached --quiet || git commit -q -m "$agent seed $seed: leaderboard record"
    fi
done
hrc-bench leaderboard
