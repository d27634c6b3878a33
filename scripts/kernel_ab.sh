#!/usr/bin/env bash
# A/B of two kernel variants on lavapipe that the machine's fast and slow
# phases do not swamp: each round starts both renders at once, each with
# one llvmpipe thread (LP_NUM_THREADS=1) and its own shaders
# (LIAR_SHADER_DIR), so both live through the same phase; rounds alternate
# which one starts first. Prints the pass phases' seconds side by side, the
# ratio B / A of each round and whether the EXRs are the same bytes
# (docs/performance.md, fourteenth session).
#
#   bash scripts/kernel_ab.sh SCENE DIR_A DIR_B [ROUNDS] [RENDER ARGS...]
#
# e.g. `bash scripts/kernel_ab.sh scenes/cornell_glass.toml /tmp/old
# shaders 6 --integrator photon --passes 2` (DIR_A, DIR_B: copies of
# shaders/). The figure compared is the photon mapper's gather seconds, or
# the path tracer's wall seconds. Needs a release build.
#
# BIN_A and BIN_B (paths to liar-gpu binaries; default the release build)
# compare two builds instead, e.g. a change to a buffer's layout: copy the
# old binary aside before rebuilding and give the same DIR (`shaders`) twice.
#
# ENV_A and ENV_B (space-separated VAR=value words) give each side its own
# environment, for a driver knob or a setting read from the environment,
# e.g. `ENV_B="LP_NATIVE_VECTOR_WIDTH=512"` with the same DIR twice.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 3 ] || { sed -n '2,23p' "$0"; exit 2; }
scene=$1 a=$2 b=$3
rounds=${4:-4}
shift $(( $# < 4 ? $# : 4 ))
bin_a=$(realpath "${BIN_A:-target/release/liar-gpu}")
bin_b=$(realpath "${BIN_B:-target/release/liar-gpu}")
env_a=${ENV_A:-} env_b=${ENV_B:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The figure of one log: the gather's seconds, else the wall seconds.
figure() {
  local g
  g=$(sed -n 's/^photon passes:.*gather \([0-9.]*\) s.*/\1/p' "$1")
  [ -n "$g" ] || g=$(sed -n 's/.* \([0-9.]*\) s wall on .*/\1/p' "$1")
  echo "${g:-?}"
}
one() {
  local bin=$bin_a envs=$env_a
  [ "$2" = b ] && bin=$bin_b envs=$env_b
  # $envs unquoted: one word per variable.
  env LP_NUM_THREADS=1 LIAR_SHADER_DIR="$1" $envs "$bin" render "$scene" --backend gpu "${@:3}" -o "$tmp/$2.exr" >"$tmp/$2.log" 2>&1
}
# Warm the shader caches of both variants first.
one "$a" a "$@" && one "$b" b "$@" || { tail -n 3 "$tmp/a.log" "$tmp/b.log"; exit 1; }
echo "round  A (s)    B (s)    B/A"
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) = 1 ]; then
    one "$a" a "$@" & one "$b" b "$@" & wait
  else
    one "$b" b "$@" & one "$a" a "$@" & wait
  fi
  fa=$(figure "$tmp/a.log") fb=$(figure "$tmp/b.log")
  printf '%5d  %-7s  %-7s  %s\n' "$r" "$fa" "$fb" "$(awk -v x="$fa" -v y="$fb" 'BEGIN { if (x > 0) printf "%.3f", y / x; else print "?" }')"
done
cmp -s "$tmp/a.exr" "$tmp/b.exr" && echo "EXRs: the same bytes" || echo "EXRs: differ"
