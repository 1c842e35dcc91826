#!/usr/bin/env bash
# Flies a mission: starts the recorder, the simulator, one process per vehicle and the planner
# (all children of this script), shows progress, waits for the end, prints the summary and
# draws the plots.
#
# Usage: scripts/run_mission.sh MISSION.yaml --out RUNDIR [--realtime] [--no-plot]
#                               [--domain N] [--log-level LEVEL] [--wall-timeout SECONDS]
#                               [--ground-netns NAME] [--vehicle-netns PREFIX] [--radio world|dds]
#                               [--dds-profile NAME] [--discovery-server] [--secure PKI_DIR]
# --radio: how coordination messages travel (default: world in lockstep, with the simulator's
# ticks; dds in realtime, peer to peer). --stall ID AT SECONDS (a test fault): vehicle ID's tick
# handler sleeps SECONDS at simulation time AT, as on an overloaded machine. --drop-tick K and
# --drop-command K (test faults, repeatable): the first copy of lockstep tick K, or of every
# vehicle's answer to it, is lost, as a packet on the wire would be.
# --late-vehicle ID SECONDS (a test fault): vehicle ID's process starts SECONDS after the others
# (it gets its plan late from the planner's TRANSIENT_LOCAL writer; the simulator waits for it up
# to simulation.startup_timeout).
# --vehicle-netns runs vehicle I in network namespace PREFIX<I>, --ground-netns the simulator,
# planner and recorder in NAME (needs root; set FLEET_TRANSPORT=udp so traffic crosses them).
# --dds-profile NAME: the Fast DDS profile set of config/dds/fleet.xml every process uses (sets
# FLEET_DDS_PROFILE; e.g. shm); FLEET_DDS_PROFILES_FILE names another profile file.
# --discovery-server: discovery through a Fast DDS Discovery Server (fast-discovery-server, the
# program behind `fastdds discovery`) on 127.0.0.1, UDP port $FLEET_DISCOVERY_PORT or
# 5100 + domain; every process is its client (ROS_DISCOVERY_SERVER). Stopped with the rest.
# --secure PKI_DIR: DDS-Security (authentication, access control, encryption), every process with
# its own identity from PKI_DIR (scripts/make_fleet_pki.sh; sets FLEET_SECURITY_DIR); a mission
# file's security: {pki: DIR} does the same; an identity's missing file stops the run, named.
# Exit: 0 mission ok; 1 failed (a process failed, or a verdict in summary.json is false);
#       3 completed, but a vehicle was lost; 130 interrupted.
# Ctrl-C or SIGTERM stops every process this script started. RUNDIR/pids.txt lists them.
set -uo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${FLEET_BIN:-$ROOT/build/bin}"
PYTHON=/usr/bin/python3

usage() { sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "run_mission: $*" >&2; exit 1; }

MISSION="" OUT="" MODE_ARGS=() VEHICLE_ARGS=() RADIO_ARGS=() STALL_ID="" STALL_ARGS=() LATE_ID="" LATE_S=0 SIM_FAULT_ARGS=() PLOT=1 LOG_LEVEL=info WALL_TIMEOUT=0 DOMAIN="${FLEET_DOMAIN:-0}"
GROUND_NS="" VEHICLE_NS="" DISCOVERY_SERVER=0 SECURE=""
while (($#)); do
  case "$1" in
    --out) OUT="${2:-}"; shift 2 ;;
    --realtime) MODE_ARGS=(--mode realtime); VEHICLE_ARGS=(--realtime); shift ;;
    --lockstep) MODE_ARGS=(--mode lockstep); VEHICLE_ARGS=(--lockstep); shift ;;
    --radio) RADIO_ARGS=(--radio "${2:-}"); shift 2 ;;
    --stall) STALL_ID="${2:-}"; STALL_ARGS=(--stall "${3:-}" "${4:-}"); shift 4 ;;
    --late-vehicle) LATE_ID="${2:-}"; LATE_S="${3:-}"; shift 3 ;;
    --drop-tick|--drop-command) SIM_FAULT_ARGS+=("$1" "${2:-}"); shift 2 ;;
    --no-plot) PLOT=0; shift ;;
    --domain) DOMAIN="${2:-}"; shift 2 ;;
    --log-level) LOG_LEVEL="${2:-}"; shift 2 ;;
    --wall-timeout) WALL_TIMEOUT="${2:-}"; shift 2 ;;
    --ground-netns) GROUND_NS="${2:-}"; shift 2 ;;
    --vehicle-netns) VEHICLE_NS="${2:-}"; shift 2 ;;
    --dds-profile) [ -n "${2:-}" ] || die "--dds-profile needs a profile set name"; export FLEET_DDS_PROFILE="$2"; shift 2 ;;
    --discovery-server) DISCOVERY_SERVER=1; shift ;;
    --secure) [ -n "${2:-}" ] || die "--secure needs a PKI directory (scripts/make_fleet_pki.sh)"; SECURE="$2"; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "run_mission: unknown option $1" >&2; usage ;;
    *) [ -z "$MISSION" ] || die "one mission file only (got $MISSION and $1)"; MISSION="$1"; shift ;;
  esac
done
[ -n "$MISSION" ] || usage
[ -n "$OUT" ] || die "--out RUNDIR is required"
[ -f "$MISSION" ] || die "mission file $MISSION does not exist"
for exe in fleet_planner fleet_sim fleet_vehicle fleet_recorder; do
  [ -x "$BIN/$exe" ] || die "$BIN/$exe is missing: build first (scripts/setup.sh)"
done
[[ "$DOMAIN" =~ ^[0-9]+$ ]] && ((DOMAIN <= 232)) || die "--domain / FLEET_DOMAIN = '$DOMAIN' (must be an integer in [0, 232])"
export FLEET_DOMAIN="$DOMAIN"

# Validate the mission before anything starts; the planner names the bad field.
IDS="$("$BIN/fleet_planner" --mission "$MISSION" --list-vehicles --log-level error)" || die "invalid mission $MISSION"

# DDS-Security: --secure DIR, else the mission's security.pki, else $FLEET_SECURITY_DIR (the
# processes read it; each loads its own identity's credentials and checks them itself).
[ -n "$SECURE" ] || SECURE="$("$BIN/fleet_planner" --mission "$MISSION" --print-security-pki --log-level error)" ||
  die "invalid mission $MISSION"
[ -n "$SECURE" ] || SECURE="${FLEET_SECURITY_DIR:-}"
if [ -n "$SECURE" ]; then
  [ -d "$SECURE" ] || die "DDS-Security: PKI directory $SECURE does not exist (make one: scripts/make_fleet_pki.sh $SECURE --mission $MISSION)"
  SECURE="$(cd "$SECURE" && pwd)"
  for f in ca.pem governance.p7s; do [ -f "$SECURE/$f" ] || die "DDS-Security: $SECURE/$f is missing"; done
  for name in planner sim recorder $(for id in $IDS; do echo "vehicle_$id"; done); do
    for f in cert.pem key.pem permissions.p7s; do
      [ -f "$SECURE/$name/$f" ] || die "DDS-Security: $SECURE/$name/$f is missing (identity $name; scripts/make_fleet_pki.sh $SECURE --mission $MISSION adds it)"
    done
  done
  ((DISCOVERY_SERVER == 0)) || die "--discovery-server with DDS-Security is not supported (the server has no identity)"
  export FLEET_SECURITY_DIR="$SECURE"
else
  unset FLEET_SECURITY_DIR
fi
mkdir -p "$OUT/logs" || die "cannot create $OUT"
rm -f "$OUT"/{states,guidance,events,obstacles}.csv "$OUT"/summary.json "$OUT"/plan.json "$OUT"/plan_*.json "$OUT"/pids.txt
# The mission flown, for the tools that read the run (plot_run.py: the road, the points of interest,
# the vehicles' file order). Paths inside it (mission.plan) stay relative to the original's folder.
if ! [ "$MISSION" -ef "$OUT/mission.yaml" ]; then
  cp "$MISSION" "$OUT/mission.yaml" || die "cannot copy $MISSION into $OUT"
fi

PIDS=() DS_PID=""
start() {  # start NAME COMMAND... : a child process with its log in RUNDIR/logs/NAME.log
  local name="$1"; shift
  "$@" --log-level "$LOG_LEVEL" >"$OUT/logs/$name.log" 2>&1 &
  PIDS+=("$!")
  echo "$name $!" >>"$OUT/pids.txt"
}
alive() { kill -0 "$1" 2>/dev/null; }
stop_all() {  # TERM every child still running, KILL after 5 s
  local pid deadline=$((SECONDS + 5))
  for pid in "${PIDS[@]}"; do alive "$pid" && kill -TERM "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do
    while alive "$pid" && ((SECONDS < deadline)); do sleep 0.1; done
    alive "$pid" && kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  PIDS=()
}
stop_discovery_server() {  # its own process group (setsid): TERM the group, KILL after 5 s
  [ -n "$DS_PID" ] || return 0
  local deadline=$((SECONDS + 5))
  kill -TERM -- "-$DS_PID" 2>/dev/null
  while kill -0 -- "-$DS_PID" 2>/dev/null && ((SECONDS < deadline)); do sleep 0.1; done
  kill -KILL -- "-$DS_PID" 2>/dev/null
  wait "$DS_PID" 2>/dev/null
  DS_PID=""
}
trap 'echo "run_mission: interrupted, stopping every process" >&2; stop_all; stop_discovery_server; exit 130' INT TERM
trap 'stop_all; stop_discovery_server' EXIT

# Realtime priorities (SCHED_FIFO, realtime mode only) help the latency of a few vehicles per core
# and starve everything once there are many: FIFO threads do not share a core by time slices. On
# this 2-core host, 10 vehicles fly cleanly with them, 15 and 20 leave their paths by 4-5 m, 25 fly
# at 0.35x real time; without them 15 and 20 fly cleanly and 25 completes (tests/bench/realtime_fleet.py).
# So they stay off when more than 5 vehicles per core run here, unless FLEET_RT_PRIORITY says.
VEHICLE_COUNT=$(echo $IDS | wc -w)
CORES=$(nproc 2>/dev/null || echo 1)
if [ -z "${FLEET_RT_PRIORITY+set}" ] && ((VEHICLE_COUNT > 5 * CORES)); then
  export FLEET_RT_PRIORITY=0
  echo "run_mission: $VEHICLE_COUNT vehicles on $CORES cores: realtime priorities off (more than 5 per core starve each other; FLEET_RT_PRIORITY=1 keeps them)"
fi
echo "run_mission: $MISSION -> $OUT (domain $DOMAIN, vehicles: $(echo $IDS))${FLEET_DDS_PROFILE:+, DDS profile set $FLEET_DDS_PROFILE}${SECURE:+, DDS-Security on (PKI $SECURE)}"
if ((DISCOVERY_SERVER)); then
  DS_PORT="${FLEET_DISCOVERY_PORT:-$((5100 + DOMAIN))}"
  DS_EXE="$(command -v fast-discovery-server || true)"
  [ -n "$DS_EXE" ] || die "--discovery-server: fast-discovery-server (Debian fastdds-tools) is not installed"
  # setsid: its own process group, so stopping it stops everything it started; pdeathsig: it
  # also stops when this script dies, even by SIGKILL.
  [ -z "$GROUND_NS$VEHICLE_NS" ] || die "--discovery-server with network namespaces is not supported (it listens on 127.0.0.1)"
  setsid setpriv --pdeathsig TERM "$DS_EXE" -i 0 -l 127.0.0.1 -p "$DS_PORT" \
    >"$OUT/logs/discovery_server.log" 2>&1 &
  DS_PID=$!
  echo "discovery_server $DS_PID" >>"$OUT/pids.txt"
  for _ in $(seq 1 100); do
    grep -q "Server is running" "$OUT/logs/discovery_server.log" 2>/dev/null && break
    kill -0 "$DS_PID" 2>/dev/null || die "the discovery server failed: $(tail -n 5 "$OUT/logs/discovery_server.log")"
    sleep 0.05
  done
  export ROS_DISCOVERY_SERVER="127.0.0.1:$DS_PORT"
  echo "  discovery server on 127.0.0.1:$DS_PORT (pid $DS_PID)"
fi
# `ip netns exec` execs the program, so the pid stays the program's (a child of this script).
GROUND=() VEHICLE_PREFIX=()
[ -z "$GROUND_NS" ] || GROUND=(ip netns exec "$GROUND_NS")
start recorder "${GROUND[@]}" "$BIN/fleet_recorder" --mission "$MISSION" --out "$OUT"
RECORDER_PID="${PIDS[-1]}"
for id in $IDS; do
  [ -z "$VEHICLE_NS" ] || VEHICLE_PREFIX=(ip netns exec "$VEHICLE_NS$id")
  stall=()
  [ "$id" != "$STALL_ID" ] || stall=("${STALL_ARGS[@]}")
  late=()
  # exec keeps the pid: the one in pids.txt is the vehicle's once it starts.
  [ "$id" != "$LATE_ID" ] || late=(bash -c 'sleep "$1"; shift; exec "$@"' late_vehicle "$LATE_S")
  start "vehicle$id" "${late[@]}" "${VEHICLE_PREFIX[@]}" "$BIN/fleet_vehicle" --mission "$MISSION" --id "$id" \
    "${VEHICLE_ARGS[@]}" "${RADIO_ARGS[@]}" "${stall[@]}"
done
start planner "${GROUND[@]}" "$BIN/fleet_planner" --mission "$MISSION" --export "$OUT/plan.json"
PLANNER_PID="${PIDS[-1]}"
start sim "${GROUND[@]}" "$BIN/fleet_sim" --mission "$MISSION" --wait-for-recorder --stats "$OUT/sim_stats.json" "${MODE_ARGS[@]}" "${SIM_FAULT_ARGS[@]}"
SIM_PID="${PIDS[-1]}"

# The network's connectivity report (Eq. 23), from the recorder, as soon as it is logged.
for _ in $(seq 1 40); do
  line="$(grep -m1 "network: PE-like" "$OUT/logs/recorder.log" 2>/dev/null || true)"
  [ -n "$line" ] && { echo "  ${line#*\] \[info\] }"; break; }
  sleep 0.05
done

# Progress: the simulator's progress lines and warnings, as they come.
shown=0
show_new_sim_lines() {
  local n
  n=$(wc -l <"$OUT/logs/sim.log" 2>/dev/null || echo 0)
  if ((n > shown)); then
    sed -n "$((shown + 1)),${n}p" "$OUT/logs/sim.log" | grep -E "progress|lost|error|warn|run |waiting" | sed 's/^/  /'
    shown=$n
  fi
}
started_at=$SECONDS
planner_failed=0
planner_gone=0
while alive "$SIM_PID"; do
  sleep 0.5
  show_new_sim_lines
  if ((planner_failed == 0)) && ((planner_gone == 0)) && ! alive "$PLANNER_PID"; then
    wait "$PLANNER_PID"; rc=$?
    planner_gone=1
    if ((rc != 0)) && grep -q "run starts" "$OUT/logs/sim.log" 2>/dev/null; then
      # The hybrid architecture: once every vehicle holds its plan the mission needs no ground.
      echo "run_mission: the planner stopped (exit $rc) after the plans were out; the mission goes on" >&2
    elif ((rc != 0)); then
      planner_failed=1
      echo "run_mission: the planner failed (exit $rc):" >&2
      grep -E "error|\[E\]" "$OUT/logs/planner.log" | tail -n 20 | sed 's/^/  /' >&2
      break
    fi
  fi
  if ((WALL_TIMEOUT > 0 && SECONDS - started_at > WALL_TIMEOUT)); then
    echo "run_mission: wall-clock timeout of $WALL_TIMEOUT s, stopping" >&2
    break
  fi
done
if alive "$SIM_PID"; then kill -TERM "$SIM_PID" 2>/dev/null; fi
wait "$SIM_PID"; SIM_RC=$?
show_new_sim_lines

# The recorder ends by itself after the simulator's run_end; the planner and vehicles are told.
deadline=$((SECONDS + 20))
while alive "$RECORDER_PID" && ((SECONDS < deadline)); do sleep 0.2; done
alive "$RECORDER_PID" && kill -TERM "$RECORDER_PID" 2>/dev/null
wait "$RECORDER_PID" 2>/dev/null
stop_all
stop_discovery_server

if grep -qE "\] \[error\]" "$OUT"/logs/*.log 2>/dev/null; then
  echo "run_mission: errors logged:"
  grep -hE "\] \[error\]" "$OUT"/logs/*.log | head -n 20 | sed 's/^/  /'
fi
[ -f "$OUT/summary.json" ] || die "no summary.json was written (simulator exit $SIM_RC); see $OUT/logs/"
"$PYTHON" "$ROOT/scripts/print_summary.py" "$OUT/summary.json"
VERDICT=$?
if ((PLOT)); then
  "$PYTHON" "$ROOT/scripts/plot_run.py" "$OUT" || echo "run_mission: plotting failed" >&2
  [ -f "$OUT/plan.json" ] && { "$PYTHON" "$ROOT/scripts/plot_plan.py" "$OUT/plan.json" --out "$OUT/plots" ||
                               echo "run_mission: plan plotting failed" >&2; }
fi
((SIM_RC == 0 && planner_failed == 0)) || exit 1
exit "$VERDICT"
