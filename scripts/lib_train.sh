# Sourced by scripts/track_runs.sh and scripts/reference_agents.sh.
#
#   train_once RUN LABEL ARGS...   `hrc-bench train ARGS... --out RUN`, resumed from RUN/checkpoint_last.pt when an
#                                  earlier call was interrupted; skipped once RUN/DONE marks it finished
train_once() {
    local run="$1" label="$2"; shift 2
    [[ -f "$run/DONE" ]] && return 0
    local resume=()
    [[ -f "$run/checkpoint_last.pt" ]] && resume=(--resume "$run/checkpoint_last.pt")
    echo "== train $label ($(date -u +%F\ %H:%M)) ${resume[*]}"
    hrc-bench train "$@" --out "$run" "${resume[@]}"
    touch "$run/DONE"
}
