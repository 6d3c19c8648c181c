#!/usr/bin/env bash
# Installs every Debian 12 package navgraph needs to build, test and benchmark.
# Run as root on a fresh machine; safe to run again (apt-get skips what is there).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libtbb-dev libeigen3-dev libpcl-dev libopencv-dev libsuitesparse-dev
  libyaml-cpp-dev libproj-dev libspdlog-dev libfmt-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libpcap-dev libzstd-dev liblz4-dev libtinyxml2-dev tcpdump
  clang libclang-rt-14-dev nodejs
  python3 clang-format
)

if [ "$(id -u)" -ne 0 ]; then
  echo "scripts/setup.sh: run as root (it installs Debian packages with apt-get)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
