# Sourced by scripts/track_runs.sh and scripts/reference_agents.sh.
#
#   train_once RUN LABEL ARGS...   `hrc-bench train ARGS... --out RUN`, resumed from RUN/checkpoint_last.pt when an
#                                  earlier call was interrupted; skipped once RUN/DONE marks it finished
#   export_policy SRC DST          the evaluation-only copy of checkpoint SRC at DST (common/trainer.py export_policy)
train_once() {
    local run="$1" label="$2"; shift 2
    [[ -f "$run/DONE" ]] && return 0
    local resume=()
    [[ -f "$run/checkpoint_last.pt" ]] && resume=(--resume "$run/checkpoint_last.pt")
    echo "== train $label ($(date -u +%F\ %H:%M)) ${resume[*]}"
    hrc-bench train "$@" --out "$run" "${resume[@]}"
    touch "$run/DONE"
}

export_policy() {
    python -c "import sys; from hrc_bench_agents.common.trainer import export_policy; \
export_policy(sys.argv[1], sys.argv[2])" "$1" "$2"
}
