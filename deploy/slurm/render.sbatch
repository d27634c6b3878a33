#!/bin/bash
# One shard of a liar-gpu render as a Slurm array task. Submit with
# deploy/slurm/submit.sh (which adds the dependent merge job), or by hand:
#
#   sbatch --array=0-3 --export=ALL,SCENE=scenes/cornell_box.toml,PARTS=parts deploy/slurm/render.sbatch
#
# The shard index comes from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN,
# so --array=1-4 works too) and the shard count from SLURM_ARRAY_TASK_COUNT.
# A task that fails is re-run alone (`sbatch --array=2 ...`): its part
# replaces nothing else.
#SBATCH --job-name=liar-render
#SBATCH --cpus-per-task=4
#SBATCH --output=liar-render-%A_%a.log
set -euo pipefail
: "${SCENE:?set SCENE to the scene file}"
PARTS=${PARTS:-parts}
BACKEND=${BACKEND:-cpu}
mkdir -p "$PARTS"
exec liar-gpu render "$SCENE" --backend "$BACKEND" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "auto/${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}" -o "$PARTS"
