#!/usr/bin/env bash
# Gives a vehicle of a running mission a task, as the ground station, and waits for its answer:
#   scripts/task.sh inspect --vehicle 1 --point 110 54 8 [--radius 0.5]
#   scripts/task.sh road --vehicle 3 --polyline 97 68 112 76 [X Y ...]
# The vehicle plans the leg onboard (a point inspected within the radius, or the secondary road
# swept with the camera's footprint, then back on its lane at the same virtual time), certifies
# it and applies it at a stated tick; docs/tasks.md.
# Options: --at SECONDS (the tick it is planned at; default the next one: give it for a
# reproducible lockstep run), --mission M.yaml (its vehicles and PKI), --timeout S, --domain N
# (default $FLEET_DOMAIN, else 0), --secure DIR (the ground identity in the PKI DIR; else
# $FLEET_SECURITY_DIR).
# Exit status: 0 accepted, 2 unheard, 3 refused (with the reason), 1 error, 64 bad arguments.
set -euo pipefail
ROOT="$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)"
BIN="${FLEET_BIN:-$ROOT/build/bin}"
# Installed (ROOT is PREFIX/share/fleet): the programs are in PREFIX/bin.
[ -n "${FLEET_BIN:-}" ] || [ -x "$BIN/fleet_task" ] || ! [ -x "$ROOT/../../bin/fleet_task" ] || BIN="$(cd "$ROOT/../../bin" && pwd)"
usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-64}"; }
(($#)) || usage
case "$1" in
  inspect|road) ;;
  -h|--help) usage 0 ;;
  *) echo "task: unknown task '$1' (inspect | road)" >&2; exit 64 ;;
esac
args=()
while (($#)); do
  if [ "$1" = --secure ]; then
    [ -d "${2:-}" ] || { echo "task: --secure needs a PKI directory (scripts/make_fleet_pki.sh)" >&2; exit 64; }
    export FLEET_SECURITY_DIR="$(cd "$2" && pwd)"; shift 2
  else
    args+=("$1"); shift
  fi
done
exec "$BIN/fleet_task" "${args[@]}"
