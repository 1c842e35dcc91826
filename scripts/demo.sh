#!/usr/bin/env bash
# The main job: installs what is missing, builds, flies the default mission — the article's road
# search (config/road_search.yaml) — prints its summary with verdicts and draws its plots into
# runs/road_search/plots/. It first flies the same mission with collision avoidance off
# (runs/road_search_control: the collisions that avoidance prevents), which the obstacle-distance
# plots (Figs. 9a, 10a) overlay. Exit status: the road search's (0: every verdict holds).
# Usage: scripts/demo.sh [run_mission.sh options, e.g. --realtime]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mission=config/road_search.yaml
control=runs/road_search_control
mkdir -p "$control"
# The control: the same file with `avoidance: enabled: false` (its summary shows the collisions).
sed 's/^avoidance:$/avoidance:\n  enabled: false/' "$mission" > "$control/mission_avoidance_off.yaml"
echo "demo: the control run (collision avoidance off) -> $control"
scripts/run_mission.sh "$control/mission_avoidance_off.yaml" --out "$control" --no-plot --domain 1 "$@" > "$control/run.log" 2>&1 || true
echo "demo: the road search -> runs/road_search"
status=0
scripts/run_mission.sh "$mission" --out runs/road_search --no-plot "$@" || status=$?
/usr/bin/python3 scripts/plot_run.py runs/road_search --control "$control" || echo "demo: plotting failed" >&2
echo "demo: plots in runs/road_search/plots/"
exit "$status"
