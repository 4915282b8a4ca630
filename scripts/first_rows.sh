#!/usr/bin/env bash
# Item 9 of the evaluation issue: the first leaderboard rows from real runs —
# robot-script-v0 (a = 0, the nominal controller alone) on all nine scenarios with the test-split partners,
# under the standard protocol (20 episodes per scenario, the protocol's base seed, oracle anchors),
# plus its straight-anchor ablation row for the Table IV layout.
# Needs the real env (hrc_bench.parallel_env and hrc_bench.humans.splits). ~180 episodes × 2-6 s per run.
set -euo pipefail
cd "$(dirname "$0")/.."
WORKERS="${WORKERS:-2}"

hrc-bench check-agent robot-script

hrc-bench evaluate --agent robot-script --scenarios all --partners test --anchors oracle \
    --workers "$WORKERS" --record 3 --out runs/first-rows/robot-script-oracle
hrc-bench evaluate --agent robot-script --scenarios all --partners test --anchors straight \
    --workers "$WORKERS" --out runs/first-rows/robot-script-straight

mkdir -p leaderboard/results
hrc-bench submit runs/first-rows/robot-script-oracle
hrc-bench submit runs/first-rows/robot-script-straight
hrc-bench leaderboard --strict

git add leaderboard/
git commit -m "leaderboard: first rows, robot-script-v0 on the nine scenarios with the test partners (oracle and straight anchors)"
