#!/usr/bin/env bash
# One part of a lumen render per array task: lumen reads K and N from the array itself.
#
#   sbatch --array=0-3 tools/slurm/render-array.sbatch scenes/showcase.ron -o out/part_%k.exr
#   sbatch --array=0-3 tools/slurm/render-array.sbatch scenes/spheres.rhai -o out/ring.png --frames 1..24
#
# The arguments are those of `lumen render` (the scene first); `%k` in them becomes the task's
# part number (0-based), so every shard gets its own file. With --frames each task renders
# its share of whole frames, named as --frames names them. `--skip-existing` makes a rerun of
# the whole array after a failure render only the parts that are missing. $LUMEN is the
# binary (default: `lumen` on the PATH).
#SBATCH --job-name=lumen-render
#SBATCH --cpus-per-task=1
set -euo pipefail
k=$(( ${SLURM_ARRAY_TASK_ID:?not an array task} - ${SLURM_ARRAY_TASK_MIN:-0} ))
args=()
for a in "$@"; do
    args+=("${a//%k/$k}")
done
exec "${LUMEN:-lumen}" render "${args[@]}" --shard auto --skip-existing --quiet
