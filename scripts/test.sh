#!/usr/bin/env bash
# The test command: installs what is missing, builds into build/, runs every test with ctest.
# Usage: scripts/test.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The cores once more with FLEET_BUILD_DDS=OFF (no Fast DDS, no processes): "the cores are
# DDS-free" is checked by a build, not only claimed.
cmake -S . -B build/nodds -DCMAKE_BUILD_TYPE=Release -DFLEET_BUILD_DDS=OFF -DFLEET_BUILD_TESTS=OFF \
  >build/nodds-configure.log 2>&1 || { cat build/nodds-configure.log >&2; exit 1; }
cmake --build build/nodds -j "${FLEET_JOBS:-2}" >build/nodds-build.log 2>&1 ||
  { tail -50 build/nodds-build.log >&2; echo "test: the cores do not build without DDS" >&2; exit 1; }
# The npm packages of the independent MCAP reader (mp_mcap), pinned by tests/mcap/package-lock.json.
if command -v npm >/dev/null; then
  mkdir -p build/npm
  if ! cmp -s tests/mcap/package-lock.json build/npm/package-lock.json || ! [ -d build/npm/node_modules/@mcap/core ]; then
    cp tests/mcap/package.json tests/mcap/package-lock.json build/npm/
    (cd build/npm && npm ci --no-audit --no-fund --loglevel=error) >build/npm-install.log 2>&1 ||
      { cat build/npm-install.log >&2; echo "test: npm ci failed for tests/mcap (the npm registry?)" >&2; exit 1; }
  fi
  # The browser view's page and its browser test (mp_view), pinned by simulator/viewer/web/package-lock.json:
  # npm ci into build/npm_view, esbuild into build/view_page.
  simulator/viewer/web/build_page.sh build >build/view-page.log 2>&1 ||
    { cat build/view-page.log >&2; echo "test: the view's page did not build (npm ci or esbuild)" >&2; exit 1; }
else
  echo "test: no npm on this machine: mp_mcap and mp_view are skipped" >&2
fi
# Leftover shared-memory segments of killed Fast DDS processes only cause warnings; clear them.
fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir build --output-on-failure -j "${FLEET_JOBS:-2}" "$@"
