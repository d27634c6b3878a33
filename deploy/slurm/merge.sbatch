#!/bin/bash
# Merges the parts of deploy/slurm/render.sbatch into one image; submitted
# by submit.sh with --dependency=afterok on the array job.
#SBATCH --job-name=liar-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=liar-merge-%j.log
set -euo pipefail
PARTS=${PARTS:-parts}
OUT=${OUT:-image.exr}
exec liar-gpu merge "$PARTS"/*.part -o "$OUT"
