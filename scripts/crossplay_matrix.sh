#!/usr/bin/env bash
# The cross-play matrix of finished MARL track runs (issue #17 item 3; docs/TRAINING.md, "Cross-play").
#
#   nohup scripts/crossplay_matrix.sh 100k happo:0 ippo:0 mappo:0 > runs/track100k/log-xp.txt 2>&1 &
#
# For every ordered pair (G, H) of the AGENT:SEED entries, G's learned G1 beside H's learned human (G = H is
# self-play): `hrc-bench evaluate --agent crossplay --checkpoint G/export.pt,H/export.pt` on one block of
# the protocol-v2 test-id manifest (EPISODES per scenario, default 7: the curve's 63 episodes) into
# runs/trackTRACK/xp/G__H, each resumable; a finished cell is skipped by the evaluation itself, and a cell
# whose record leaderboard/results already holds for these two very exports (SHA-256) is not evaluated again. The exports are
# those scripts/track_runs.sh EVALS=1 wrote (byte copies of them are what gets committed under
# agents/checkpoints/TRACK/), so the records' SHA-256s name the committed checkpoints. The board's last column
# (the G1 source against the scripted test partners) is that run's own test-id record. Run it in the clean
# clone the runs trained in, and `hrc-bench submit` the cells from main. N entries cost N² cells of ~2.5 min
# each on 2 workers here (a curve point's measured time; computed for cross-play).
set -euo pipefail
cd "$(dirname "$0")/.."
track="$1"; shift
WORKERS="${WORKERS:-2}"
EPISODES="${EPISODES:-7}"
# Whether leaderboard/results holds a test-id cross-play record of this track whose two sides are these very
# files (SHA-256), e.g. a cell submitted from a checkout whose runs/ folder is gone.
on_board() {
    python - "$track" "$1" "$2" <<'PY'
import hashlib, json, sys
from pathlib import Path
track, g, h = sys.argv[1], *(hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in sys.argv[2:])
for f in Path("leaderboard/results").glob(f"xp-*__test-id__track{track}.json"):
    xp = json.loads(f.read_text())["agent"]["config"]["crossplay"]
    if (xp["g1"]["checkpoint_sha256"], xp["human"]["checkpoint_sha256"]) == (g, h):
        sys.exit(0)
sys.exit(1)
PY
}

for g in "$@"; do
    for h in "$@"; do
        gr="runs/track${track}/${g%%:*}-s${g##*:}" hr="runs/track${track}/${h%%:*}-s${h##*:}"
        for r in "$gr" "$hr"; do
            [[ -f "$r/export.pt" ]] || { echo "$r/export.pt is missing: run scripts/track_runs.sh with EVALS=1 first" >&2; exit 2; }
        done
        out="runs/track${track}/xp/$(basename "$gr")__$(basename "$hr")"
        if on_board "$gr/export.pt" "$hr/export.pt"; then
            echo "== cross-play G1 $(basename "$gr") × human $(basename "$hr"): on the board already (same checkpoints), skipped"
            continue
        fi
        echo "== cross-play G1 $(basename "$gr") × human $(basename "$hr") ($(date -u +%F\ %H:%M))"
        hrc-bench evaluate --agent crossplay --checkpoint "$gr/export.pt,$hr/export.pt" --protocol v2 \
            --split test-id --episodes "$EPISODES" --workers "$WORKERS" --out "$out" --no-progress
    done
done
echo "== done ($(date -u +%F\ %H:%M))"
