#!/usr/bin/env bash
# Profiles a lavapipe render by the addresses of llvmpipe's JIT code (which
# has no symbols): perf samples the whole render; from WAIT seconds in,
# when the kernel is compiled, its code is copied out of the process every
# two seconds (llvmpipe maps copies of it at new addresses while it runs);
# then scripts/jit_profile.py folds the samples onto the kernel's loops and
# instruction kinds (docs/performance.md, lavapipe section, has a reading).
#
#   bash scripts/lavapipe_profile.sh SCENE [SPP] [WAIT] [RENDER ARGS...]
#
# e.g. `bash scripts/lavapipe_profile.sh scenes/cornell_glass.toml 256 6
# --integrator photon` profiles the photon mapper (mostly its gather).
#
# Needs perf, objdump and a release build (cargo build --release). Choose
# SPP so that the render runs well past WAIT (default 4 s).
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1
spp=${2:-128}
wait=${3:-4}
shift $(( $# < 3 ? $# : 3 ))
bin=$(realpath target/release/liar-gpu)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
perf record -q -F 2000 -o "$tmp/perf.data" -- "$bin" render "$scene" --backend gpu --spp "$spp" "$@" -o "$tmp/out.exr" >"$tmp/render.log" 2>&1 &
perf_pid=$!
sleep "$wait"
pid=$(pgrep -P "$perf_pid" | head -n1 || true)
if [ -z "$pid" ]; then
    echo "the render ended before ${wait} s: raise SPP" >&2
    exit 1
fi
while kill -0 "$pid" 2>/dev/null; do
    python3 scripts/jit_profile.py dump "$pid" "$tmp/code" >/dev/null 2>&1 || true
    sleep 2
done
wait "$perf_pid"
tail -n1 "$tmp/render.log"
perf script -i "$tmp/perf.data" -F ip 2>/dev/null >"$tmp/ips.txt"
python3 scripts/jit_profile.py report "$tmp/code" "$tmp/ips.txt"
