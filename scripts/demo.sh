#!/usr/bin/env bash
# The main job: installs what is missing, builds, flies the default mission — the article's road
# search (config/road_search.yaml) — prints its summary with verdicts and draws its plots into
# runs/road_search/plots/. It first flies the same mission with collision avoidance off
# (runs/road_search_control: the collisions that avoidance prevents), which the obstacle-distance
# plots (Figs. 9a, 10a) overlay. While each flies, the ground station tasks two vehicles
# (scripts/task.sh, docs/tasks.md; the article's Fig. 2): UAV 1 inspects a new point of interest
# off the road's right edge, UAV 3 sweeps a secondary road branching off to the left; each is
# planned onboard, certified, applied at the tick of t = 30 s and rejoins its lane in time with
# the fleet. Exit status: the road search's (0: every verdict holds, both tasks accepted).
# Usage: scripts/demo.sh [run_mission.sh options, e.g. --realtime]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mission=config/road_search.yaml
control=runs/road_search_control
mkdir -p "$control"
# The control: the same file with `avoidance: enabled: false` (its summary shows the collisions).
sed 's/^avoidance:$/avoidance:\n  enabled: false/' "$mission" > "$control/mission_avoidance_off.yaml"
# The tasks, sent as the mission starts and planned by the vehicles at the tick of t = 30 s.
TASKS=("inspect --vehicle 1 --point 110 54 8 --radius 0.5" "road --vehicle 3 --polyline 88 68 106 77")
# fly MISSION OUT DOMAIN [run_mission.sh options]: the mission, and the tasks while it flies.
fly() {
  local file="$1" out="$2" domain="$3" pids=() task rc=0
  shift 3
  mkdir -p "$out"
  : > "$out/tasks.log"
  scripts/run_mission.sh "$file" --out "$out" --no-plot --domain "$domain" "$@" &
  local run=$!
  for task in "${TASKS[@]}"; do
    # shellcheck disable=SC2086
    scripts/task.sh $task --at 30 --domain "$domain" --mission "$file" >> "$out/tasks.log" 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid" || rc=$?; done
  wait "$run" || return $?
  return "$rc"
}
echo "demo: the control run (collision avoidance off) -> $control"
fly "$control/mission_avoidance_off.yaml" "$control" 1 "$@" > "$control/run.log" 2>&1 || true
echo "demo: the road search -> runs/road_search (tasks: runs/road_search/tasks.log)"
status=0
fly "$mission" runs/road_search 2 "$@" || status=$?
grep -h "accepted:\|refused:\|unheard" runs/road_search/tasks.log || true
/usr/bin/python3 scripts/plot_run.py runs/road_search --control "$control" || echo "demo: plotting failed" >&2
echo "demo: plots in runs/road_search/plots/"
exit "$status"
