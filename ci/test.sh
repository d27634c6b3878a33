#!/usr/bin/env bash
# The project's test command (README.md; .ci/run calls exactly this).
# On a fresh Debian machine it installs lavapipe (Mesa's software Vulkan
# driver) when missing, puts a current lavapipe (Mesa >= 25, from Debian's
# bookworm-backports, unpacked under target/ and selected through
# VK_ICD_FILENAMES for these test processes only) in front of it when the
# system's is older (ci/current_lavapipe.sh), then runs every test with
# LIAR_REQUIRE_GPU=1, so a missing GPU adapter is a failure here instead of
# a skip. The GPU tests then run once more on the system's lavapipe, so both
# drivers stay tested (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "ci/test.sh: installing lavapipe (mesa-vulkan-drivers)"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi

# shellcheck source=ci/current_lavapipe.sh
source ci/current_lavapipe.sh

export LIAR_REQUIRE_GPU=1
cargo test --locked

if [ -n "$LIAR_CURRENT_ICD" ] && [ -n "$LIAR_SYSTEM_ICD" ] && [ "$LIAR_CURRENT_ICD" != "$LIAR_SYSTEM_ICD" ]; then
  echo "ci/test.sh: the suite once more on the system's lavapipe ($LIAR_SYSTEM_ICD)"
  VK_ICD_FILENAMES="$LIAR_SYSTEM_ICD" cargo test --locked --test suite
fi
