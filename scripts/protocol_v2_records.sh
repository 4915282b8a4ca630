#!/usr/bin/env bash
# The protocol-v2 records of issue 14's item 9, one evaluation after another, each resumable:
#
#   scripts/protocol_v2_records.sh                      # the default list below
#   scripts/protocol_v2_records.sh robot-script:oracle:test-id privileged:oracle:test-id
#
# Each entry AGENT:ANCHORS:SPLIT runs `hrc-bench evaluate --protocol v2` on all nine scenarios (567 episodes)
# into ${OUT_ROOT:-runs/v2}/AGENT-ANCHORS-SPLIT/, resuming from its episode log. Interrupt it at any point and
# run the same line again: finished episodes are kept (a finished folder costs the ~10 s of loading the agent). Cost on a 2-core AMD EPYC: ~15 episodes/min on 2
# workers, ~40 min per entry (failures end early, so an easy partner costs more). Submit each finished
# record with `hrc-bench submit runs/v2/AGENT-ANCHORS-SPLIT`.
set -euo pipefail
cd "$(dirname "$0")/.."
WORKERS="${WORKERS:-2}"
OUT_ROOT="${OUT_ROOT:-runs/v2}"
entries=("$@")
[[ ${#entries[@]} -gt 0 ]] || entries=(robot-script:oracle:test-id privileged:oracle:test-id
    robot-script:oracle:test-ood privileged:oracle:test-ood robot-script:straight:test-id)
for entry in "${entries[@]}"; do
    IFS=: read -r agent anchors split <<<"$entry"
    out="$OUT_ROOT/${agent}-${anchors}-${split}"
    echo "== $entry → $out ($(date -u +%H:%M))"
    # --amend: a folder made under an earlier calibration keeps the episodes the new manifest did not change
    hrc-bench evaluate --agent "$agent" --anchors "$anchors" --protocol v2 --split "$split" --workers "$WORKERS" \
        --out "$out" --no-progress --amend
done
