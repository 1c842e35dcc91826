#!/usr/bin/env bash
# Prints the benchmark figures (never part of ctest). Builds first when needed.
# Usage: scripts/bench.sh [rtf|security|starts|latency|realtime|discovery|planner|min_distance|avoidance|tasks|road|campaign|all]   (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-all}"
[ -x build/bin/fleet_sim ] || scripts/setup.sh
cmake --build build -j "${FLEET_JOBS:-2}" >/dev/null

if [[ "$what" == all || "$what" == rtf ]]; then
  echo "== lockstep real-time factor (tests/bench/lockstep_rtf.py)"
  /usr/bin/python3 tests/bench/lockstep_rtf.py --vehicles 1,3,10,25 --repeat 3 --coordination off
  /usr/bin/python3 tests/bench/lockstep_rtf.py --vehicles 3,10,25 --repeat 3 --coordination on
fi
if [[ "$what" == all || "$what" == security ]]; then
  echo "== lockstep real-time factor, DDS-Security off | on (run_mission.sh --secure; tests/bench/lockstep_rtf.py --security both)"
  /usr/bin/python3 tests/bench/lockstep_rtf.py --vehicles 1,3,10 --repeat 3 --coordination on --security both
fi
if [[ "$what" == all || "$what" == starts ]]; then
  echo "== 20 starts of a 25-vehicle lockstep mission, coordination on (each must reach run_start and end)"
  /usr/bin/python3 tests/bench/lockstep_rtf.py --vehicles 25 --repeat 20 --duration 2 --coordination on
  echo "== 10 realtime starts of 50 vehicles (launch to run_start within 20 s; tests/bench/fleet_starts.py)"
  /usr/bin/python3 tests/bench/fleet_starts.py --vehicles 50 --repeat 10 --realtime --deadline 20
  echo "== DDS-Security starts: 10 of a 10-vehicle mission, 3 of a 25-vehicle one"
  /usr/bin/python3 tests/bench/fleet_starts.py --vehicles 10 --repeat 10 --secure --deadline 60
  /usr/bin/python3 tests/bench/fleet_starts.py --vehicles 25 --repeat 3 --secure --deadline 120
fi
if [[ "$what" == all || "$what" == realtime ]]; then
  echo "== realtime, 25 and 50 vehicles on the DDS radio: every tick (defaults, and with realtime priorities forced), network.send_period 0.05, the world radio (tests/bench/realtime_fleet.py)"
  /usr/bin/python3 tests/bench/realtime_fleet.py --vehicles 25 --variants every,every_rt,send50,world
  /usr/bin/python3 tests/bench/realtime_fleet.py --vehicles 50 --variants every,send50
fi
if [[ "$what" == all || "$what" == latency ]]; then
  echo "== coordination-message latency, realtime mode, 3 vehicles (one-way, per receiving vehicle)"
  out="$(mktemp -d)"
  scripts/run_mission.sh config/given_plan_three.yaml --out "$out" --realtime --no-plot --domain 231 >/dev/null || true
  grep -h "coordination latency" "$out"/logs/vehicle*.log | sed 's/.*\] \[\(vehicle[0-9]*\)\] \[info\] /  \1: /'
fi
if [[ "$what" == all || "$what" == discovery ]]; then
  echo "== discovery time: launch to run_start, simple discovery vs Discovery Server (tests/bench/discovery_time.py)"
  /usr/bin/python3 tests/bench/discovery_time.py --vehicles 10,25,50 --repeat 3
fi
if [[ "$what" == all || "$what" == planner ]] && [ -x build/bench/planner_bench ]; then
  echo "== planner solve times and success rates (tests/bench/planner_bench.cpp)"
  build/bench/planner_bench
fi
if [[ "$what" == all || "$what" == min_distance ]]; then
  echo "== certified minimum distance vs dense sampling (tests/bench/min_distance_bench.cpp)"
  build/bench/min_distance_bench --benchmark_min_time=0.2
fi
if [[ "$what" == all || "$what" == avoidance ]]; then
  echo "== collision avoidance: detection per obstacle per tick, one certified detour (tests/bench/collision_avoidance_bench.cpp)"
  out="$(mktemp -d)"
  build/bin/fleet_planner --mission config/fig10_static_obstacle.yaml --export "$out/plan.json" --no-publish \
    --log-level warn
  FLEET_FIG10_MISSION=config/fig10_static_obstacle.yaml FLEET_FIG10_PLAN="$out/plan.json" \
    build/bench/collision_avoidance_bench --benchmark_min_time=0.2
fi
if [[ "$what" == all || "$what" == tasks ]]; then
  echo "== a task's leg planned onboard: inspect a point, sweep a secondary road (tests/bench/task_leg_bench.cpp; target median <= 5 ms)"
  build/bench/task_leg_bench --benchmark_min_time=0.2
fi
if [[ "$what" == all || "$what" == road ]]; then
  echo "== road search: planner solve time, and the whole run's wall time (launch to summary, no plots)"
  out="$(mktemp -d)"
  for mission in road_search road_search_l5; do
    for k in 1 2 3; do
      solve="$(build/bin/fleet_planner --mission "config/$mission.yaml" --export "$out/plan.json" --no-publish 2>&1 |
               sed -n 's/.*solve: status \([a-z]*\) in \([0-9.]*\) s.*/\1 in \2 s/p')"
      start="$(date +%s%N)"
      rc=0
      scripts/run_mission.sh "config/$mission.yaml" --out "$out/$mission" --no-plot --domain 205 >/dev/null 2>&1 || rc=$?
      wall_ms=$(( ($(date +%s%N) - start) / 1000000 ))
      printf '  %-15s run %d: planner %s; run %d.%03d s wall (exit %d)\n' "$mission" "$k" "$solve" \
        $((wall_ms / 1000)) $((wall_ms % 1000)) "$rc"
    done
  done
fi
if [[ "$what" == all || "$what" == campaign ]]; then
  echo "== avoidance campaign: 204 seeded encounters (34 per family, seeds 10001-10034, never used by the tests), on vs off (scripts/campaign.py)"
  /usr/bin/python3 scripts/campaign.py --seeds 34 --first-seed 10001 --jobs 2 --domain-base 206 --out runs/campaign_bench || true
fi
