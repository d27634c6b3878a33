#!/bin/bash
# Submits a sharded render and its merge:
#   deploy/slurm/submit.sh SCENE SHARDS [PARTS_DIR] [OUT]
# e.g. deploy/slurm/submit.sh scenes/cornell_box.toml 4 parts image.exr
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
scene=${1:?usage: submit.sh SCENE SHARDS [PARTS_DIR] [OUT]}
shards=${2:?usage: submit.sh SCENE SHARDS [PARTS_DIR] [OUT]}
parts=${3:-parts}
out=${4:-image.exr}
array=$(sbatch --parsable --array=0-$((shards - 1)) --export=ALL,SCENE="$scene",PARTS="$parts" "$here/render.sbatch")
merge=$(sbatch --parsable --dependency=afterok:"$array" --export=ALL,PARTS="$parts",OUT="$out" "$here/merge.sbatch")
echo "render array job $array ($shards shards), merge job $merge -> $out"
