#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (only those missing; quiet when all are
# there), then configures and builds into build/ (executables in build/bin/).
# Usage: scripts/setup.sh            (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev coinor-libipopt-dev libspdlog-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libzstd-dev liblz4-dev zlib1g-dev
  clang libclang-rt-14-dev
  python3-matplotlib python3-numpy python3-yaml
  iproute2 nftables procps
  libwebsockets-dev chromium
)

missing=()
for package in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

JOBS="${FLEET_JOBS:-2}"
mkdir -p build
if ! cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >build/cmake-configure.log 2>&1; then
  cat build/cmake-configure.log >&2
  exit 1
fi
cmake --build build -j "$JOBS"
