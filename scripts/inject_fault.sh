#!/usr/bin/env bash
# Changes the communication faults of a running mission (applied by every vehicle at a tick and
# logged in events.csv). Examples:
#   scripts/inject_fault.sh loss 0.5                 # 50 % loss on every link
#   scripts/inject_fault.sh loss 0.3 --links 1-2     # 30 % loss between vehicles 1 and 2
#   scripts/inject_fault.sh cut 1-2 --at 8.0         # cut the link 1-2 at t = 8 s
#   scripts/inject_fault.sh restore 1-2
#   scripts/inject_fault.sh topology ring            # or line, all_to_all, edges 1-2,2-3
#   scripts/inject_fault.sh delay 3                  # 3 control ticks of delay
# Options: --at SECONDS, --one-way, --domain N (default $FLEET_DOMAIN, else 0), --secure DIR (a
# mission flown with DDS-Security: the fault tool's identity fault_tool in the PKI DIR; else
# $FLEET_SECURITY_DIR)
set -euo pipefail
ROOT="$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)"
BIN="${FLEET_BIN:-$ROOT/build/bin}"
# Installed (ROOT is PREFIX/share/fleet): the programs are in PREFIX/bin.
[ -n "${FLEET_BIN:-}" ] || [ -x "$BIN/fleet_fault" ] || ! [ -x "$ROOT/../../bin/fleet_fault" ] || BIN="$(cd "$ROOT/../../bin" && pwd)"
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
(($#)) || usage
kind="$1"; shift
args=()
case "$kind" in
  loss) (($#)) || usage; args+=(--loss "$1"); shift ;;
  cut|restore) (($#)) || usage; args+=(--links "$1"); shift ;;
  topology) (($#)) || usage; args+=(--topology "$1"); shift
            if [ "${args[1]}" = edges ]; then (($#)) || usage; args+=(--links "$1"); shift; fi ;;
  delay) (($#)) || usage; args+=(--delay-ticks "$1"); shift ;;
  -h|--help) usage ;;
  *) echo "inject_fault: unknown fault '$kind' (loss | cut | restore | topology | delay)" >&2; exit 2 ;;
esac
rest=()
while (($#)); do
  if [ "$1" = --secure ]; then
    [ -d "${2:-}" ] || { echo "inject_fault: --secure needs a PKI directory (scripts/make_fleet_pki.sh)" >&2; exit 2; }
    export FLEET_SECURITY_DIR="$(cd "$2" && pwd)"; shift 2
  else
    rest+=("$1"); shift
  fi
done
exec "$BIN/fleet_fault" "$kind" "${args[@]}" "${rest[@]}"
