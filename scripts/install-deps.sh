#!/usr/bin/env bash
# Installs everything radsim needs to build and test, from Debian 12's packages.
# Idempotent and non-interactive; safe to run again. Needs root (or sudo).
set -euo pipefail

pkgs=(build-essential cmake ninja-build ccache pkg-config
      libcgal-dev libgmp-dev libmpfr-dev libembree-dev libopenmesh-dev libeigen3-dev
      libvtk9-dev libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
      libtinyobjloader-dev libtbb-dev libnova-dev libopenexr-dev xvfb xauth clang-format
      pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-matplotlib
      python3-distributed python3-dask
      python3-pip python3-shapely python3-lark python3-isodate python3-dateutil python3-pyparsing
      python3-typing-extensions)

missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "install-deps: all packages present"; exit 0; }

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: installed ${missing[*]}"
