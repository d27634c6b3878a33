#!/usr/bin/env bash
# The project's test command (README.md; .ci/run calls exactly this).
# On a fresh Debian machine it installs lavapipe (Mesa's software Vulkan
# driver) when missing, then runs every test with LIAR_REQUIRE_GPU=1, so a
# missing GPU adapter is a failure here instead of a skip.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "ci/test.sh: installing lavapipe (mesa-vulkan-drivers)"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi

export LIAR_REQUIRE_GPU=1
cargo test --locked
