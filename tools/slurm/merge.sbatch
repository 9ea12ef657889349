#!/usr/bin/env bash
# Joins the shards of an array job into the whole image (submit it with
# --dependency=afterok:ARRAY_JOB_ID so that it runs once every part is there).
#
#   sbatch --dependency=afterok:1234 tools/slurm/merge.sbatch out/showcase.png out/part_*.exr
#SBATCH --job-name=lumen-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
out=${1:?usage: merge.sbatch OUT.png|OUT.exr SHARD.exr...}
shift
exec "${LUMEN:-lumen}" merge --quiet -o "$out" "$@"
