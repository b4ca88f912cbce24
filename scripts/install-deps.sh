#!/usr/bin/env bash
# Installs the Debian packages rayprobe needs that are missing (Debian 12). Idempotent; needs root
# (or sudo) only when something is missing. clang-14 and libclang-rt-14-dev: libFuzzer and its
# sanitizer runtimes, for scripts/fuzz.sh.
set -euo pipefail
packages=(g++ cmake make libglm-dev catch2 libbenchmark-dev libtinygltf-dev nlohmann-json3-dev libcli11-dev
          libstb-dev libembree-dev python3-matplotlib clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
