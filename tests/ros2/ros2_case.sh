#!/usr/bin/env bash
# mp_ros2: the fleet as ROS 2 tools see it. Flies Fig. 10 twice on DOMAIN:
#   1. the control, without the ros2 profile set: a ROS 2 reader (ros2_probe) sees no ROS 2 topic;
#   2. with the mission's dds: {profile: ros2}: two ROS 2 readers, one with ROS 2's default QoS and
#      one with rosbag2's, receive the fleet's topics under rt/ names and fleet_msgs types; decoded
#      by Foxglove's ROS 2 packages with the generated .msg definitions (check_ros2.mjs), they
#      equal states.csv and events.csv; and the flight is byte-identical to the control's.
# Usage: ros2_case.sh ROOT BUILD DOMAIN. Exit 77 (skipped) without Node.js or the npm packages.
set -euo pipefail
root="$1" build="$2" domain="$3"
npm_dir="$build/npm"
if ! [ -d "$npm_dir/node_modules/@foxglove/rosmsg2-serialization" ] || ! command -v node >/dev/null; then
  echo "mp_ros2: skipped: no Node.js or no npm packages in $npm_dir (scripts/test.sh installs them: npm ci)"
  exit 77
fi
cmp -s "$root/tests/mcap/package-lock.json" "$npm_dir/package-lock.json" ||
  { echo "mp_ros2: $npm_dir holds other packages than tests/mcap/package-lock.json: run scripts/test.sh" >&2; exit 1; }
cp "$root/tests/ros2/check_ros2.mjs" "$npm_dir/"
out="$build/mp_runs/ros2"
rm -rf "$out"
mkdir -p "$out"
probes=()
cleanup() { for p in "${probes[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# start_probe NAME QOS: a ROS 2 reader in the background, once it says it listens.
start_probe() {
  "$build/tests/ros2_probe" --domain "$domain" --schemas "$build/ros2/schemas" --out "$out/$1.mcap" --qos "$2" \
    >"$out/$1.out" 2>&1 &
  probes+=("$!")
  for _ in $(seq 1 300); do
    grep -q "ros2_probe: ready" "$out/$1.out" && return 0
    kill -0 "$!" 2>/dev/null || { cat "$out/$1.out"; echo "FAIL: ros2_probe $1 died" >&2; exit 1; }
    sleep 0.1
  done
  echo "FAIL: ros2_probe $1 never became ready" >&2
  exit 1
}
# stop_probes: SIGTERM, and what each saw (its topic list: `ros2 topic list -t` with counts).
stop_probes() {
  for p in "${probes[@]}"; do kill -TERM "$p"; done
  for p in "${probes[@]}"; do wait "$p" || { echo "FAIL: a ros2_probe failed" >&2; exit 1; }; done
  probes=()
}
fly() {
  "$root/scripts/run_mission.sh" "$1" --out "$out/$2" --no-plot --domain "$domain" >"$out/$2.console.log" 2>&1 ||
    { tail -20 "$out/$2.console.log"; echo "FAIL: the flight $2 failed" >&2; exit 1; }
}

start_probe control default
fly "$root/config/fig10_static_obstacle.yaml" control
stop_probes
node "$npm_dir/check_ros2.mjs" "$out/control" "$out/control.mcap" control

# The mission's own dds: entry (Fig. 10 names no other file), paced at 4x: discovery of the
# planner's writers by a reader that joins (its EDP) can take a second or two, and unpaced the
# whole flight takes one. Pacing leaves the lockstep flight as it is.
mission="$out/fig10_ros2.yaml"
{ sed 's/^simulation:$/simulation:\n  max_real_time_factor: 4/' "$root/config/fig10_static_obstacle.yaml"
  printf '\ndds: {profile: ros2}\n'; } >"$mission"
grep -q "max_real_time_factor: 4" "$mission" || { echo "FAIL: cannot pace $mission" >&2; exit 1; }
start_probe default default
start_probe rosbag adaptive
fly "$mission" ros2
stop_probes
grep -q "DDS profile set ros2" "$out/ros2.console.log" ||
  { echo "FAIL: the launcher did not apply the mission's dds.profile" >&2; exit 1; }
echo "mp_ros2: what the ROS 2 reader with rosbag2's QoS saw (topic [type] samples):"
sed 1d "$out/rosbag.out"
node "$npm_dir/check_ros2.mjs" "$out/ros2" "$out/default.mcap" default
node "$npm_dir/check_ros2.mjs" "$out/ros2" "$out/rosbag.mcap" adaptive
cmp "$out/control/states.csv" "$out/ros2/states.csv" ||
  { echo "FAIL: the flight under the ros2 profile set differs from the control's" >&2; exit 1; }
echo "mp_ros2: OK: the flight under ros2 is byte-identical to the control's (states.csv)"
