#!/usr/bin/env bash
# Photon importance and portals, A/B on the CPU: each scene photon-mapped at
# its defaults with importance off and on (and, for window_room, without
# its portal), path-traced for about the same seconds, all against a long
# path-traced reference (REF_SPP, default 1024, another seed). Prints relMSE
# (the reference's own variance removed, as `liar-gpu converge` does) and
# seconds.
# Usage: [BACKEND=gpu] scripts/importance_ab.sh [scene ...]   (from the
# repository root; BACKEND=gpu renders the rows on the GPU adapter, e.g.
# lavapipe through VK_ICD_FILENAMES; the reference is always the CPU's)
set -euo pipefail
bin=target/release/liar-gpu
backend=${BACKEND:-cpu}
if [ "$backend" = cpu ]; then echo "rows on: CPU"; else echo "rows on: $($bin info 2>/dev/null | sed -n 's/^driver: //p' | head -1)"; fi

out=${OUT:-/tmp/importance_ab}
mkdir -p "$out"
for name in "${@:-window_room sunrise_glass cornell_glass}"; do
  for scene in $name; do
    s=scenes/$scene.toml
    ref=$out/${scene}_ref.exr
    # Independent samples: the reference's variance, which the errors take
    # out, is then exact (docs/testing.md).
    [ -f "$ref" ] || $bin render "$s" --backend cpu --spp "${REF_SPP:-1024}" --seed 99 --sampler independent -o "$ref" > /dev/null
    row() {
      local label=$1; shift
      local secs
      secs=$( { /usr/bin/time -f %e $bin render "$@" --backend "$backend" -o "$out/x.exr" > /dev/null; } 2>&1 | tail -1)
      local err
      # The render against the reference, the reference's own noise removed.
      err=$($bin compare "$out/x.exr" "$ref" 2>&1 | sed -n "s/relMSE of A against B, B's variance removed: //p" || true)
      printf '%-14s %-34s %8s s  relMSE %s\n' "$scene" "$label" "$secs" "$err"
    }
    row "photon, uniform" "$s" --integrator photon --photon-importance off
    row "photon, importance" "$s" --integrator photon --photon-importance on
    if grep -q '^\[\[portals\]\]' "$s"; then
      sed '/^\[\[portals\]\]/,+1d' "$s" > "$out/${scene}_noportal.toml"
      cp -r scenes/maps "$out/" 2>/dev/null || true
      row "photon, importance, no portal" "$out/${scene}_noportal.toml" --integrator photon --photon-importance on
      row "path 64 spp, no portal" "$out/${scene}_noportal.toml" --integrator path --spp 64
    fi
    row "path 64 spp" "$s" --integrator path --spp 64
    # A long path-traced row: at 64 spp a few caustic fireflies decide the
    # error, so its time to an error is better read from here.
    row "path ${LONG_SPP:-1024} spp" "$s" --integrator path --spp "${LONG_SPP:-1024}"
  done
done
