#!/usr/bin/env bash
# Train reference agents on a fixed-budget track, one run after another, resumably (issue #17; docs/TRAINING.md).
#
#   nohup scripts/track_runs.sh 100k ppo:0 happo:0 ippo:0 ... > runs/track100k/log.txt 2>&1 &
#
# Each AGENT:SEED entry: `hrc-bench train --agent AGENT --track TRACK --seed SEED` into runs/trackTRACK/AGENT-sSEED
# (resumed from its checkpoint_last.pt when a run was interrupted; a finished run, marked DONE, is skipped), then
# `hrc-bench curve` on it (its 25/50/75/100 % checkpoints on one block of test-id; resumes too). Interrupt it at any
# point and run the same line again: finished work is kept, an interrupted run loses at most the iterations since
# its last checkpoint (every 10 iterations, 5,120 steps). WORKERS (default 2) env worker processes.
#
# A variant of the recipe (what a track may tune: docs/TRAINING.md) gets its own run folders:
#
#   TAG=rv2 TRAIN_ARGS="--reward v2" nohup scripts/track_runs.sh 100k ppo:0 > runs/track100k/log-rv2.txt 2>&1 &
#
# trains into runs/track100k/ppo-rv2-s0 with `--reward v2` added to every `hrc-bench train`.
#
# EVALS=1 then scores each finished run for the board, in the `eval` profile, each evaluation resumable:
# RUN/export.pt (the evaluation-only checkpoint that gets committed as agents/checkpoints/TRACK/AGENT-sSEED.pt),
# then `hrc-bench evaluate --checkpoint RUN/export.pt --track TRACK --train-seed SEED` on the full test-id and
# test-ood manifests and on protocol v2's train split (partner generalization) into RUN/eval/SPLIT. Run it in
# a clean clone (runs/ is ignored, so the records say git_dirty false) and `hrc-bench submit` them from main.
# A run outlives its checkout only when parked and committed before the session stops (scripts/park_runs.py park
# runs/trackTRACK); this script restores each run folder it is given from its parked copy when the folder is
# missing. Commit a byte copy of export.pt (cp): torch.save writes the file's name into its archive, so an export
# made under another name has another SHA-256 than the one the records hold.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib_train.sh
track="$1"; shift
WORKERS="${WORKERS:-2}"
read -r -a extra <<<"${TRAIN_ARGS:-}"

for entry in "$@"; do
    IFS=: read -r agent seed <<<"$entry"
    run="runs/track${track}/${agent}${TAG:+-$TAG}-s${seed}"
    python scripts/park_runs.py restore "$run"     # a run parked by an earlier checkout continues here
    train_once "$run" "$agent seed $seed on track $track ${TRAIN_ARGS:-}" --agent "$agent" --track "$track" \
        --workers "$WORKERS" --seed "$seed" "${extra[@]}"
    echo "== curve $agent seed $seed ($(date -u +%F\ %H:%M))"
    hrc-bench curve "$run" --workers "$WORKERS" --no-progress
    [[ "${EVALS:-0}" == 1 ]] || continue
    [[ -f "$run/export.pt" ]] || export_policy "$run/checkpoint_last.pt" "$run/export.pt"
    for split in test-id test-ood train; do
        echo "== evaluate $agent seed $seed on $split ($(date -u +%F\ %H:%M))"
        hrc-bench evaluate --agent "$agent" --checkpoint "$run/export.pt" --track "$track" --train-seed "$seed" \
            --protocol v2 --split "$split" --workers "$WORKERS" --out "$run/eval/$split" --no-progress
    done
done
echo "== done ($(date -u +%F\ %H:%M))"
