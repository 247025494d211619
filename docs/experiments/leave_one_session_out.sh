#!/usr/bin/env bash
# Leave-one-session-out action accuracy on Bandai dataset-2 (an experiment, not shipped).
#
# Dataset-2's styles were captured in three sessions (MANIFEST.md): A = energetic, old, tired;
# B = feminine, young; C = masculine, neutral. Training on the walk and run takes of two
# sessions and classifying the action of every walk and run take of the third measures how
# well the action models carry to another capture session, on dataset-2 alone: nothing of
# dataset-1, where the cross-session figures of docs/RESULTS.md are measured, is looked at.
# It chose config/train/cross-session.toml's `action_joints`.
#
# The config is config/train/cross-session.toml with its nearest-neighbour and forest parts
# left out (HMMs only) and its styles set to the two training sessions'. Variants:
#   bash docs/experiments/leave_one_session_out.sh              # as shipped: actions on the lower 7
#   bash docs/experiments/leave_one_session_out.sh all-joints   # action models on every column
#   bash docs/experiments/leave_one_session_out.sh lower7       # every model on the lower 7
# Measured 2026-12-13 (of 156 + 114 + 117 takes): as shipped 138 + 114 + 117 = 369/387 (95.3%),
# all-joints 126 + 78 + 117 = 321/387 (82.9%), lower7 135 + 114 + 117 = 366/387 (94.6%).
# Run from the repository root after `cargo build --release`, with ../shared beside it.
set -euo pipefail
variant=${1:-shipped}
D2=../shared/data/bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data
motif=./target/release/motif
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case $variant in
  shipped) edit=() ;;
  all-joints) edit=(-e '/^action_joints/d') ;;
  lower7) edit=(-e '/^action_joints/d' -e 's/joints = "all"/joints = "lower7"/') ;;
  *) echo "unknown variant $variant (shipped, all-joints, lower7)" >&2; exit 2 ;;
esac
declare -A train=(
  [A]='"feminine", "young", "masculine", "neutral"'
  [B]='"energetic", "old", "tired", "masculine", "neutral"'
  [C]='"energetic", "old", "tired", "feminine", "young"')
declare -A test=([A]="active elderly exhausted" [B]="feminine youthful" [C]="masculine normal")
right=0 total=0
for session in A B C; do
  config=$work/$session.toml
  sed -n '/^\[knn\]/q;/^# The thesis.s other classifiers/q;p' config/train/cross-session.toml \
    | sed -e "s/^styles = .*/styles = [${train[$session]}]/" ${edit[@]+"${edit[@]}"} > "$config"
  "$motif" train --config "$config" -o "$work/$session.motif" --quiet > /dev/null
  files=()
  for style in ${test[$session]}; do
    files+=("$D2"/dataset-2_walk_"$style"_*.bvh.gz "$D2"/dataset-2_run_"$style"_*.bvh.gz)
  done
  read -r r n < <("$motif" classify --model "$work/$session.motif" --json "${files[@]}" \
    | python3 -c '
import json, sys
lines = [json.loads(l) for l in sys.stdin]
right = sum(v["action"] == ("walk" if "_walk_" in v["file"] else "run") for v in lines)
print(right, len(lines))')
  echo "session $session left out: $r/$n actions right"
  right=$((right + r)) total=$((total + n))
done
echo "$variant: $right/$total"
