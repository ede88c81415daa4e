#!/usr/bin/env bash
# Install the Debian packages the project needs; fast and silent when they are present.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config libgtest-dev libbenchmark-dev
  libvtk9-dev python3-vtk9 python3-numpy nlohmann-json3-dev libcli11-dev xvfb xauth time python3 python3-matplotlib
  libinsighttoolkit5-dev zlib1g-dev libgdcm-tools insighttoolkit5-examples mricron-data
  qtbase5-dev libvtk9-qt-dev clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi
  echo "Installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi
