#!/usr/bin/env bash
# Whole processes, alternated: Mitsuba 3 (llvm_ad_rgb) against liar-gpu's CPU
# backend, 512 spp, on the Cornell box and on the throughput bench's bunny
# scene (the box without its two boxes, with the Stanford bunny).
#
#   DRJIT_LIBLLVM_PATH=/path/to/libLLVM.so.19.1 bash scripts/vs_mitsuba.sh [ROUNDS]
#
# Needs `pip install mitsuba`, a release build (cargo build --release) and
# ../shared/assets. Dr.Jit needs LLVM >= 16: on Debian bookworm
# `apt-get download libllvm19 && dpkg -x libllvm19_*.deb /tmp/llvm19` gives
# /tmp/llvm19/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 without installing it. Prints one line per process: scene, renderer, seconds.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
bin=target/release/liar-gpu
ply=$(realpath ../shared/assets/meshes/stanford_bunny/bun_zipper.ply)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The bench's bunny scene (benches/throughput.rs, bunny_scene).
python3 - "$ply" "$tmp/bunny.toml" <<'PY'
import sys
s = open("scenes/cornell_box.toml").read()
cut = s.index("[[shapes]] # small box")
open(sys.argv[2], "w").write(s[:cut] + '[[shapes]]\ntype = "mesh"\nfile = "%s"\nmaterial = "white"\ntransform = { scale = 9, translate = [0.1, -1.3, 0] }\n' % sys.argv[1])
PY
t() {
  local label=$1; shift
  local s; s=$(date +%s.%N)
  if "$@" > "$tmp/log" 2>&1; then
    printf "%s %.2f s\n" "$label" "$(echo "$(date +%s.%N) - $s" | bc)"
  else
    echo "$label failed: $(tail -1 "$tmp/log")"
  fi
}
for _ in $(seq "$rounds"); do
  t "cornell mitsuba" python3 scripts/mitsuba_cornell_time.py 512
  t "cornell liar-gpu" "$bin" render scenes/cornell_box.toml --backend cpu --spp 512 -o "$tmp/c.exr"
  t "bunny mitsuba" python3 scripts/mitsuba_cornell_time.py 512 llvm_ad_rgb --bunny "$ply"
  t "bunny liar-gpu" "$bin" render "$tmp/bunny.toml" --backend cpu --spp 512 -o "$tmp/b.exr"
done
