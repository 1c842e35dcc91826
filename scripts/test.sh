#!/usr/bin/env bash
# The test command: installs what is missing, builds into build/, runs every test with ctest.
# Usage: scripts/test.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Leftover shared-memory segments of killed Fast DDS processes only cause warnings; clear them.
fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir build --output-on-failure -j "${FLEET_JOBS:-2}" "$@"
