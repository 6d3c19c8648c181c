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
  libembree-dev libosmium2-dev libprotozero-dev libexpat1-dev libbz2-dev zlib1g-dev
  clang libclang-rt-14-dev nodejs
  python3 clang-format
  # Mapping (issue 6): nanoflann for ICP's neighbour search; OpenBLAS under CHOLMOD
  # (1.4-1.6x over the reference BLAS on the 3D pose graphs); Ceres and Open3D are the
  # benchmarks' anchors only.
  libnanoflann-dev libopenblas-dev libceres-dev libopen3d-dev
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

# The reference MCAP reader (@mcap/core) for the mcap_js_check test, pinned by
# tests/log/js/package-lock.json. Offline-safe: when the installed packages already
# satisfy the lock (`npm ls` checks without the network), nothing is fetched.
js_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/log/js"
if (cd "$js_dir" && npm ls --all > /dev/null 2>&1); then
  echo "scripts/setup.sh: the npm packages of $js_dir are installed"
else
  (cd "$js_dir" && npm ci --no-audit --no-fund)
fi
