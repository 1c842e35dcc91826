#!/usr/bin/env bash
# The main job: installs what is missing, builds, flies the default mission, prints its summary
# and draws its plots into runs/default/plots/.
# Usage: scripts/demo.sh [run_mission.sh options, e.g. --realtime]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec scripts/run_mission.sh config/default.yaml --out runs/default "$@"
