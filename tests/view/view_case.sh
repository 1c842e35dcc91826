#!/usr/bin/env bash
# mp_view: the browser view in a real headless Chromium (tests/view/check_view.mjs, puppeteer-core
# pinned in simulator/viewer/web/package-lock.json, installed into BUILD/npm_view by scripts/test.sh).
#  1. LIVE: fleet_view joins DOMAIN; once the page holds its first frame, Fig. 10 flies in realtime
#     (an obstacle and a replanned detour); the page must see the vehicles move and the gamma plot grow.
#  2. REPLAY: fleet_view replays that run's directory; the same checks.
#  3. Clear errors: the port in use, not a run directory, the page not built.
# Screenshots: BUILD/mp_runs/view/live.png and replay.png. Readiness comes from the processes'
# own output (fleet_view's "serving http://...", the page's "page ready"), never from a sleep.
# Usage: view_case.sh ROOT BUILD DOMAIN. Exit 77 (skipped) without Node.js, Chromium or the npm packages.
set -euo pipefail
root="$1" build="$2" domain="$3"
npm_dir="$build/npm_view"
chromium="${CHROMIUM:-/usr/bin/chromium}"
skip() { echo "mp_view: skipped: $*"; exit 77; }
command -v node >/dev/null || skip "no Node.js"
[ -x "$chromium" ] || skip "no Chromium at $chromium (scripts/setup.sh installs Debian's chromium)"
[ -d "$npm_dir/node_modules/puppeteer-core" ] ||
  skip "no npm packages in $npm_dir (scripts/test.sh installs them: npm ci)"
cmp -s "$root/simulator/viewer/web/package-lock.json" "$npm_dir/package-lock.json" ||
  { echo "mp_view: $npm_dir holds other packages than simulator/viewer/web/package-lock.json: run scripts/test.sh" >&2; exit 1; }
fail() { echo "FAIL: $*" >&2; exit 1; }
bash "$root/simulator/viewer/web/build_page.sh" "$build" --no-install
cp "$root/tests/view/check_view.mjs" "$npm_dir/"  # beside node_modules: its imports resolve there
view="$build/bin/fleet_view"
out="$build/mp_runs/view"
rm -rf "$out"
mkdir -p "$out"

pids=()
cleanup() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done; }
trap cleanup EXIT
# Waits until FILE holds a line matching PATTERN, while process PID lives.
wait_line() {
  until grep -q "$2" "$1" 2>/dev/null; do
    kill -0 "$3" 2>/dev/null || { cat "$1" >&2 || true; fail "$4 ended before printing '$2'"; }
    sleep 0.05
  done
}
# Starts fleet_view ARGS... with its output in $out/NAME.out (stdout) and .log; sets view_pid and url.
start_view() {
  local name="$1"
  shift
  "$view" "$@" --port 0 >"$out/$name.out" 2>"$out/$name.log" &
  view_pid=$!
  pids+=("$view_pid")
  wait_line "$out/$name.out" "^serving http://" "$view_pid" "fleet_view ($name)"
  url="$(sed -n 's/^serving //p' "$out/$name.out")"
  echo "mp_view: $name: fleet_view serves $url"
}
stop_view() {
  kill -TERM "$view_pid"
  local rc=0
  wait "$view_pid" || rc=$?
  [ "$rc" = 0 ] || { tail -5 "$out/$1.log" >&2; fail "fleet_view ($1) exited $rc on SIGTERM, not 0"; }
  grep -q "browser connected" "$out/$1.log" || fail "fleet_view ($1) never saw the browser"
}
begin=$SECONDS

# 1. Live: the page first, then the flight (the page watches it from its first tick).
start_view live --mission "$root/config/fig10_static_obstacle.yaml" --domain "$domain"
node "$npm_dir/check_view.mjs" "$url" "$out/live.png" live 10 >"$out/check_live.log" 2>&1 &
node_pid=$!
pids+=("$node_pid")
wait_line "$out/check_live.log" "page ready" "$node_pid" "the browser (live)"
"$root/scripts/run_mission.sh" "$root/config/fig10_static_obstacle.yaml" --realtime --out "$out/run" --no-plot \
  --domain "$domain" >"$out/run.console.log" 2>&1 &
run_pid=$!
pids+=("$run_pid")
# The page's checks end it; a flight that fails first ends the case at once (not at the page's timeout).
run_rc=""
while kill -0 "$node_pid" 2>/dev/null; do
  if [ -z "$run_rc" ] && ! kill -0 "$run_pid" 2>/dev/null; then
    run_rc=0
    wait "$run_pid" || run_rc=$?
    [ "$run_rc" = 0 ] || { tail -20 "$out/run.console.log" >&2; fail "the realtime flight watched live failed (exit $run_rc)"; }
  fi
  sleep 0.1
done
rc=0
wait "$node_pid" || rc=$?
cat "$out/check_live.log"
[ "$rc" = 0 ] || fail "the live page failed its checks"
rc="${run_rc:-0}"
[ -n "$run_rc" ] || wait "$run_pid" || rc=$?
[ "$rc" = 0 ] || { tail -20 "$out/run.console.log" >&2; fail "the realtime flight watched live failed (exit $rc)"; }
grep -q '"mission_ok": true' "$out/run/summary.json" || fail "the flight watched live: mission_ok is not true"
stop_view live
# How the watched realtime flight kept its clock (reported; the verdicts above are the test).
clock="$(/usr/bin/python3 -c 'import json, sys
print("real-time factor {real_time_factor:.4f}, {overruns} overruns, {late_ticks} late ticks".format(**json.load(open(sys.argv[1]))))' \
  "$out/run/sim_stats.json")"
echo "mp_view: live: the page saw Fig. 10 fly in realtime (mission ok; $clock), $(( SECONDS - begin )) s"

# 2. Replay of that run directory, at 2x.
begin=$SECONDS
start_view replay --replay "$out/run" --speed 2
replay_port="${url##*:}"
replay_port="${replay_port%/}"
node "$npm_dir/check_view.mjs" "$url" "$out/replay.png" replay 12 >"$out/check_replay.log" 2>&1 || rc=$?
cat "$out/check_replay.log"
[ "$rc" = 0 ] || fail "the replay page failed its checks"

# 3. Clear errors, each exit 1 with a message that names the problem.
expect_error() {
  local what="$1" message="$2"
  shift 2
  local rc=0
  "$view" "$@" >"$out/error.out" 2>"$out/error.log" || rc=$?
  [ "$rc" = 1 ] || fail "$what: exit $rc, not 1"
  grep -q "$message" "$out/error.log" || { cat "$out/error.log" >&2; fail "$what: no '$message' in its message"; }
  echo "mp_view: $what: exit 1, '$(grep -o "$message.*" "$out/error.log" | head -1)'"
}
expect_error "port in use" "is in use" --replay "$out/run" --port "$replay_port"
stop_view replay
echo "mp_view: replay: $(( SECONDS - begin )) s"
expect_error "not a run directory" "is not a run directory" --replay "$out"
mkdir -p "$out/no_page"
expect_error "page not built" "the page is not built" --replay "$out/run" --www "$out/no_page"
expect_error "unknown mission" "File does not exist" --mission "$out/nowhere.yaml"
echo "mp_view: OK: screenshots $out/live.png and $out/replay.png"
