#!/usr/bin/env bash
# Renders a scene on Slurm in N parts and merges them, or an animation in N shares of frames.
#
#   tools/slurm/submit.sh [--wait] N SCENE OUT.png|OUT.exr [lumen render options...]
#
# Submits `render-array.sbatch` as an array of N tasks writing OUT's folder/.shards/NAME_%k.exr,
# then `merge.sbatch` with --dependency=afterok on the array, which writes OUT. With
# --frames A..B among the options, each task renders whole frames (OUT_0001.png, ...) and
# there is nothing to merge. Prints the job ids; with --wait, returns when all is done,
# with a non-zero status if any task failed. $LUMEN is passed on to the jobs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
wait=()
if [[ ${1:-} == --wait ]]; then
    wait=(--wait)
    shift
fi
if [[ $# -lt 3 ]]; then
    echo "usage: $0 [--wait] N SCENE OUT.png|OUT.exr [lumen render options...]" >&2
    exit 2
fi
n=$1 scene=$2 out=$3
shift 3
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: N must be a whole number >= 1, got '$n'" >&2; exit 2; }
folder=$(dirname "$out")
name=$(basename "$out")
logs=$folder/.slurm-logs
mkdir -p "$logs"
frames=no
for a in "$@"; do
    [[ $a == --frames* ]] && frames=yes
done
if [[ $frames == yes ]]; then
    job=$(sbatch --parsable "${wait[@]}" --array=0-$((n - 1)) --output="$logs/%x-%A_%a.log" \
        "$here/render-array.sbatch" "$scene" -o "$out" "$@")
    echo "render array: job ${job%%;*} ($n tasks)"
    exit 0
fi
shards=$folder/.shards
mkdir -p "$shards"
parts=()
for ((k = 0; k < n; k++)); do
    parts+=("$shards/${name%.*}_$k.exr")
done
job=$(sbatch --parsable "${wait[@]}" --array=0-$((n - 1)) --output="$logs/%x-%A_%a.log" \
    "$here/render-array.sbatch" "$scene" -o "$shards/${name%.*}_%k.exr" "$@")
job=${job%%;*}
echo "render array: job $job ($n tasks)"
merge=$(sbatch --parsable "${wait[@]}" --dependency=afterok:"$job" --kill-on-invalid-dep=yes \
    --output="$logs/%x-%j.log" "$here/merge.sbatch" "$out" "${parts[@]}")
echo "merge: job ${merge%%;*} (after $job)"
