#!/usr/bin/env bash
# One prepared check for a machine with a real GPU (issue 24, item 6): the
# GPU tests and the throughput and photon benches, printed in one go, within
# about 10 minutes. The machine need not reach crates.io or have a Rust
# toolchain: prepare a bundle here, carry it there, run it there.
#
#   scripts/device_check.sh --prepare      # here: builds target/device-bundle/
#   scripts/device_check.sh                # there: runs the bundle (or, with
#                                          # cargo and the crates at hand, builds first)
#
# The bundle holds the release CLI, the test suite and the three bench
# binaries, stripped of debug info (the `run` tool carries at most 64 MiB).
# Every step has its own time limit; a step that fails is reported and the
# rest still run. Figures name their device (the benches print it). The
# adapter is the first real GPU (LIAR_ADAPTER picks another, `liar-gpu info`
# lists them); lavapipe is refused here unless DEVICE_CHECK_ALLOW_SOFTWARE=1.
set -uo pipefail
cd "$(dirname "$0")/.."
bundle=target/device-bundle

if [ "${1:-}" = "--prepare" ]; then
  set -e
  cargo build --release --locked
  cargo test --release --locked --no-run --test suite 2>&1 | tail -n 3
  cargo bench --locked --no-run --bench throughput --bench photon --bench ray_query_probe 2>&1 | tail -n 3
  rm -rf "$bundle" && mkdir -p "$bundle"
  cp target/release/liar-gpu "$bundle/"
  for name in suite throughput photon ray_query_probe; do
    exe=$(ls -t target/release/deps/${name}-* 2>/dev/null | grep -v '\.d$' | head -n 1)
    [ -n "$exe" ] || { echo "no $name executable under target/release/deps" >&2; exit 1; }
    cp "$exe" "$bundle/$name"
  done
  for f in "$bundle"/*; do objcopy --strip-debug "$f" 2>/dev/null || strip --strip-debug "$f"; done
  du -sh "$bundle"
  echo "carry $bundle (and scenes/, tests/ come with the working tree); run: bash scripts/device_check.sh"
  exit 0
fi

if [ ! -x "$bundle/liar-gpu" ]; then
  if command -v cargo >/dev/null 2>&1; then
    echo "== no bundle: building one (needs the crates) =="
    bash "$0" --prepare || { echo "device_check: cannot build (no bundle, no crates)"; exit 1; }
  else
    echo "device_check: no $bundle and no cargo; run scripts/device_check.sh --prepare where cargo is" >&2
    exit 1
  fi
fi

step() {
  local limit=$1 name=$2; shift 2
  echo "== $name (limit ${limit}s) =="
  local t0=$SECONDS
  timeout "$limit" "$@"
  local rc=$?
  echo "== $name: exit $rc after $((SECONDS - t0)) s =="
  return 0
}

nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>/dev/null || echo "(no nvidia-smi)"
step 60 "adapters" "$bundle/liar-gpu" info
adapter=$("$bundle/liar-gpu" info 2>&1 | sed -n 's/^chosen: //p' | head -n 1)
echo "chosen adapter: ${adapter:-?}"
if echo "$adapter" | grep -qi llvmpipe && [ "${DEVICE_CHECK_ALLOW_SOFTWARE:-0}" != 1 ]; then
  echo "device_check: the chosen adapter is lavapipe, not a real GPU (set DEVICE_CHECK_ALLOW_SOFTWARE=1 to run anyway)"
  exit 1
fi
export LIAR_REQUIRE_GPU=1
# The GPU tests: every test that renders on a GPU, against the CPU twin.
# (A test filter is a substring: `gpu` takes the gpu module and every
# test with gpu in its name.)
step 240 "GPU tests" "$bundle/suite" gpu references:: binding_limit:: --test-threads 4
# Throughput: megakernel and wavefront, every scene of the bench, CPU rows beside.
step 180 "throughput bench" "$bundle/throughput" 32 256 --no-mitsuba
step 150 "photon bench" "$bundle/photon" 1000000
# The driver's own traversal (Vulkan ray queries, RT cores where the GPU
# has them) against our CWBVH kernel, rays/s (docs/performance.md,
# eighteenth session: on lavapipe 0.4-0.8x and 0.004x ours).
step 60 "ray query probe" "$bundle/ray_query_probe" 32
step 30 "one render" "$bundle/liar-gpu" render scenes/cornell_glass.toml --backend gpu --integrator photon -o target/device_check_cornell_glass.png
