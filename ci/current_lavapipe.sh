#!/usr/bin/env bash
# Sourced by ci/test.sh (and usable by hand: `source ci/current_lavapipe.sh`).
#
# Puts a current lavapipe (Mesa >= 25) in front of the Vulkan loader for the
# processes started from this shell only, without touching the system's
# drivers: when the system's lavapipe is older (Debian bookworm ships Mesa
# 22.3), Debian's bookworm-backports `mesa-vulkan-drivers` is fetched with
# apt into a private cache (its own package lists, no change to
# /etc/apt or /var/lib/apt), unpacked with `dpkg -x` under
# target/mesa-backport/VERSION/, and selected through VK_ICD_FILENAMES.
# When the backport cannot be had it says why and leaves the system's
# lavapipe in force.
#
# Sets, for the caller:
#   LIAR_SYSTEM_ICD   the system's lavapipe ICD file (empty if none)
#   LIAR_CURRENT_ICD  the ICD file of the current lavapipe (empty if none)
#   VK_ICD_FILENAMES  = LIAR_CURRENT_ICD when there is one
# Needs: the system's lavapipe installed first (its shared-library
# dependencies are the backport's, apart from the driver itself).

# The ICD manifest of the driver unpacked in $1 (API version $2). The
# Vulkan loader reads a library_path with a slash as relative to the
# manifest's folder, so the cache stays valid when it is moved or copied.
liar_write_icd() {
  cat >"$1/lvp_icd.json" <<EOF
{
    "ICD": {
        "api_version": "${2:-1.3.0}",
        "library_path": "./libvulkan_lvp.so"
    },
    "file_format_version": "1.0.0"
}
EOF
}

liar_lavapipe_main() {
  local root here cache sys_icd sys_ver
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  cache="${LIAR_MESA_CACHE:-$here/target/mesa-backport}"
  LIAR_SYSTEM_ICD="$(ls /usr/share/vulkan/icd.d/lvp_icd*.json 2>/dev/null | head -n1 || true)"
  LIAR_CURRENT_ICD=""
  sys_ver="$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)"

  if [ "${LIAR_LAVAPIPE:-current}" = "system" ]; then
    echo "current_lavapipe: LIAR_LAVAPIPE=system, using the system's lavapipe (Mesa ${sys_ver:-unknown})"
    return 0
  fi
  if [ -n "$sys_ver" ] && dpkg --compare-versions "$sys_ver" ge 25; then
    echo "current_lavapipe: the system's lavapipe is Mesa $sys_ver (>= 25), using it"
    LIAR_CURRENT_ICD="$LIAR_SYSTEM_ICD"
    return 0
  fi

  # A copy unpacked earlier (any version >= 25) is used as it is.
  local found
  found="$(ls -d "$cache"/25.* "$cache"/2[6-9].* "$cache"/[3-9]?.* 2>/dev/null | sort -V | tail -n1 || true)"
  if [ -n "$found" ] && [ -f "$found/lvp_icd.json" ] && [ -f "$found/libvulkan_lvp.so" ]; then
    # Written again: a copy unpacked by an older version of this script
    # named the driver by absolute path, which breaks when the cache moves.
    liar_write_icd "$found" "$(sed -n 's/.*"api_version": *"\([^"]*\)".*/\1/p' "$found/lvp_icd.json" | head -n1)"
    LIAR_CURRENT_ICD="$found/lvp_icd.json"
    export VK_ICD_FILENAMES="$LIAR_CURRENT_ICD"
    echo "current_lavapipe: Mesa $(basename "$found") lavapipe from $found (cached), system has ${sys_ver:-none}"
    return 0
  fi

  # Debian bookworm only: the backport is built against its libraries.
  local codename
  codename="$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")"
  if [ "$codename" != "bookworm" ]; then
    echo "current_lavapipe: not Debian bookworm ($codename), no backport to fetch: using the system's lavapipe (Mesa ${sys_ver:-none})"
    return 0
  fi
  # The mirror the system already uses (its main Debian source), so no host
  # is named here; and the key that source is signed with.
  local uri key
  uri="$(awk '/^URIs:/ && $2 !~ /security/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)"
  key="$(awk -v u="$uri" '/^URIs:/{hit=($2==u)} hit && /^Signed-By:/{print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)"
  if [ -z "$uri" ]; then
    uri="$(awk '$1=="deb" && $0 !~ /security/ {for(i=2;i<=NF;i++) if ($i ~ /^[a-z]+:\/\//) {print $i; exit}}' /etc/apt/sources.list 2>/dev/null | head -n1 || true)"
  fi
  if [ -z "$uri" ]; then
    echo "current_lavapipe: found no Debian source in /etc/apt to fetch the backport from: using the system's lavapipe (Mesa ${sys_ver:-none})"
    return 0
  fi

  local apt="$cache/apt"
  mkdir -p "$apt/lists/partial" "$apt/cache/archives/partial" "$apt/sources" "$apt/deb"
  {
    echo "Types: deb"
    echo "URIs: $uri"
    echo "Suites: bookworm-backports"
    echo "Components: main"
    if [ -n "$key" ]; then echo "Signed-By: $key"; fi
  } >"$apt/sources/backports.sources"
  local -a o=(-o "Dir::Etc::SourceList=/dev/null" -o "Dir::Etc::SourceParts=$apt/sources"
    -o "Dir::State::Lists=$apt/lists" -o "Dir::Cache=$apt/cache" -o "Debug::NoLocking=1"
    -o "APT::Sandbox::User=$(id -un)" -o "Acquire::Retries=2")
  if ! apt-get "${o[@]}" -qq update >"$apt/update.log" 2>&1; then
    echo "current_lavapipe: apt-get update of bookworm-backports failed ($(tail -n1 "$apt/update.log")): using the system's lavapipe (Mesa ${sys_ver:-none})"
    return 0
  fi
  local ver
  ver="$(apt-cache "${o[@]}" madison mesa-vulkan-drivers 2>/dev/null | awk -F'|' '$3 ~ /backports/ {gsub(/ /,"",$2); print $2; exit}')"
  if [ -z "$ver" ] || ! dpkg --compare-versions "$ver" ge 25; then
    echo "current_lavapipe: bookworm-backports has no mesa-vulkan-drivers >= 25 (${ver:-none}): using the system's lavapipe (Mesa ${sys_ver:-none})"
    return 0
  fi
  rm -f "$apt/deb"/*.deb
  if ! (cd "$apt/deb" && apt-get "${o[@]}" -qq download "mesa-vulkan-drivers=$ver") >"$apt/download.log" 2>&1; then
    echo "current_lavapipe: downloading mesa-vulkan-drivers $ver failed ($(tail -n1 "$apt/download.log")): using the system's lavapipe (Mesa ${sys_ver:-none})"
    return 0
  fi
  local short="${ver%%-*}" dest tmp
  dest="$cache/$short"
  tmp="$cache/.unpack.$$"
  rm -rf "$tmp"
  mkdir -p "$tmp"
  if ! dpkg -x "$apt/deb"/mesa-vulkan-drivers_*.deb "$tmp/root"; then
    echo "current_lavapipe: dpkg -x of the backport failed: using the system's lavapipe (Mesa ${sys_ver:-none})"
    rm -rf "$tmp"
    return 0
  fi
  local lib
  lib="$(find "$tmp/root" -name libvulkan_lvp.so | head -n1)"
  if [ -z "$lib" ]; then
    echo "current_lavapipe: the package has no libvulkan_lvp.so: using the system's lavapipe (Mesa ${sys_ver:-none})"
    rm -rf "$tmp"
    return 0
  fi
  # The backport must load against this system's libraries (same LLVM 15,
  # same libc on bookworm); an unresolved symbol means it would not.
  if ldd -r "$lib" 2>&1 | grep -q -e 'undefined symbol' -e 'not found'; then
    echo "current_lavapipe: Mesa $short's lavapipe does not load against this system's libraries: using the system's lavapipe (Mesa ${sys_ver:-none})"
    ldd -r "$lib" 2>&1 | grep -e 'undefined symbol' -e 'not found' | head -n3
    rm -rf "$tmp"
    return 0
  fi
  cp "$lib" "$tmp/libvulkan_lvp.so" || return 0
  local api
  api="$(sed -n 's/.*"api_version": *"\([^"]*\)".*/\1/p' "$tmp"/root/usr/share/vulkan/icd.d/lvp_icd*.json | head -n1)"
  rm -rf "$tmp/root"
  rm -rf "$dest"
  mv "$tmp" "$dest" || return 0
  liar_write_icd "$dest" "$api"
  LIAR_CURRENT_ICD="$dest/lvp_icd.json"
  export VK_ICD_FILENAMES="$LIAR_CURRENT_ICD"
  echo "current_lavapipe: Mesa $ver lavapipe from bookworm-backports, unpacked in $dest (system's: ${sys_ver:-none}, untouched)"
}

liar_lavapipe_main
export LIAR_SYSTEM_ICD LIAR_CURRENT_ICD
