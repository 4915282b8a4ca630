#!/usr/bin/env bash
# Land a finished, evaluated track run on the board, from main (issue #17; docs/TRAINING.md):
#
#   scripts/land_run.sh /work/fresh7/runs/track100k/happo-mix-s2
#
# RUN is a folder that `EVALS=1 scripts/track_runs.sh` finished in a clean clone: RUN/config.json,
# RUN/export.pt, RUN/curve/ and RUN/eval/{test-id,test-ood,train}. This script, run in main's root with the
# venv active,
#   1. copies RUN/export.pt byte for byte to agents/checkpoints/TRACK/AGENT-sSEED.pt (and RUN/config.json beside
#      it as AGENT-sSEED.config.json), refusing when its SHA-256 is not the one every evaluation record names;
#   2. `hrc-bench submit`s the three evaluation records (submit validates them: complete, eval profile, clean
#      checkout);
#   3. gathers the learning curve into docs/curves/trackTRACK-NAME/ (curve.json and each checkpoint's
#      result.json as iter_NNNNNN.json), which `hrc-bench curve` and the figures read without evaluating;
#   4. keeps the training log in its training/ subfolder (RUN/config.json and RUN/tb/, ~0.3 MB; not beside
#      curve.json, where a config.json would make `hrc-bench curve` read the folder as a run), so the
#      per-iteration training figures (return, success beside scripted and learned partners, perf/*,
#      perf/host_probe_us) outlive the run folder:
#      `python scripts/plot_learning_curves.py docs/curves/trackTRACK-NAME/training --table`.
# It commits nothing: look at `git status`, run `hrc-bench leaderboard`, then commit.
set -euo pipefail
run="${1:?usage: scripts/land_run.sh RUN_FOLDER}"
run="${run%/}"
name="$(basename "$run")"
trackdir="$(basename "$(dirname "$run")")"               # track100k
track="${trackdir#track}"
[[ "$trackdir" == track* && -n "$track" ]] || { echo "land_run: $run is not under a runs/trackTRACK folder" >&2; exit 2; }
for f in config.json export.pt curve/curve.json eval/test-id/result.json eval/test-ood/result.json \
         eval/train/result.json; do
    [[ -f "$run/$f" ]] || { echo "land_run: $run/$f is missing (finish the run with EVALS=1 scripts/track_runs.sh)" >&2; exit 2; }
done
read -r agent seed < <(python -c 'import json,sys; c=json.load(open(sys.argv[1])); print(c["agent"], c["seed"])' \
    "$run/config.json")
sha="$(sha256sum "$run/export.pt" | cut -d' ' -f1)"
for split in test-id test-ood train; do
    rec_sha="$(python -c 'import json,sys; print(json.load(open(sys.argv[1]))["agent"]["checkpoint_sha256"])' \
        "$run/eval/$split/result.json")"
    [[ "$rec_sha" == "$sha" ]] || { echo "land_run: $run/eval/$split names checkpoint ${rec_sha:0:12}…, export.pt is ${sha:0:12}…" >&2; exit 2; }
done

dest="agents/checkpoints/$track/$agent-s$seed"
mkdir -p "agents/checkpoints/$track"
cp "$run/export.pt" "$dest.pt"
cp "$run/config.json" "$dest.config.json"
echo "checkpoint  $dest.pt  (SHA-256 ${sha:0:12}…)"
for split in test-id test-ood train; do
    hrc-bench submit "$run/eval/$split"
done
curves="docs/curves/$trackdir-$name"
mkdir -p "$curves"
cp "$run/curve/curve.json" "$curves/curve.json"
for it in "$run"/curve/iter_*/; do
    it="${it%/}"
    [[ -f "$it/result.json" ]] && cp "$it/result.json" "$curves/$(basename "$it").json"
done
echo "curve       $curves/ ($(ls "$curves"/*.json | wc -l) files)"
if [[ -d "$run/tb" ]]; then
    rm -rf "$curves/training"
    mkdir -p "$curves/training"
    cp "$run/config.json" "$curves/training/config.json"
    cp -r "$run/tb" "$curves/training/tb"
    echo "training    $curves/training/ (config.json, $(ls "$curves/training/tb" | wc -l) event files)"
else
    echo "training    no $run/tb: the training log is not kept" >&2
fi
