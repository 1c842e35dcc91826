#!/usr/bin/env bash
# A flight in the browser (docs/view.md): fleet_view serves the page and streams the flight to it.
#
# Usage: scripts/view.sh --mission MISSION.yaml --domain N [--port P]   live: join a run's DDS domain
#        scripts/view.sh RUNDIR [--speed X] [--port P]                  replay a finished run directory
#        scripts/view.sh --build                                        build the page only
# Other options go to fleet_view (--host, --rate, --log-level; fleet_view --help). It prints
# "serving http://127.0.0.1:P/" (default port 8780, on 127.0.0.1 only): open that in a browser.
# The first use builds the page into the build tree: npm ci of the packages pinned by
# simulator/viewer/web/package-lock.json (into BUILD/npm_view), then esbuild (into BUILD/view_page).
# The programs come from $FLEET_BIN, else build/bin, else (installed) PREFIX/bin.
# Exit: fleet_view's (0 stopped by Ctrl-C or SIGTERM; 1 bad input or error); 2 usage.
set -euo pipefail
here="$(dirname "$(readlink -f "$0")")"
root="$(dirname "$here")"
if [ -n "${FLEET_BIN:-}" ]; then
  bin="$FLEET_BIN"
elif [ -x "$root/build/bin/fleet_view" ] || ! [ -x "$root/../../bin/fleet_view" ]; then
  bin="$root/build/bin"
else
  bin="$(cd "$root/../../bin" && pwd)"  # installed: PREFIX/share/fleet/scripts -> PREFIX/bin
fi
build="$(dirname "$bin")"

args=()
build_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build_only=1 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --*) args+=("$1") ;;
    *)
      # The one positional argument is a run directory to replay (an option's value follows its option).
      if [ ${#args[@]} -gt 0 ] && [[ "${args[-1]}" == --* ]] && [[ "${args[-1]}" != --*=* ]]; then
        args+=("$1")
      else
        args+=(--replay "$1")
      fi ;;
  esac
  shift
done

# The page: built beside the programs (BUILD/view_page), or installed (PREFIX/share/fleet/view).
web="$root/simulator/viewer/web"
if [ -d "$web" ]; then
  if [ "$build_only" = 1 ] || ! [ -f "$build/view_page/app.js" ] ||
     ! cmp -s "$web/package-lock.json" "$build/npm_view/package-lock.json" ||
     [ -n "$(find "$web/src" "$web/index.html" -newer "$build/view_page/app.js" 2>/dev/null | head -1)" ]; then
    bash "$web/build_page.sh" "$build"
  fi
fi
[ "$build_only" = 1 ] && exit 0
[ ${#args[@]} -gt 0 ] || { sed -n '4,6p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ -x "$bin/fleet_view" ] || { echo "view: no $bin/fleet_view: build it (cmake --build build --target fleet_view)" >&2; exit 1; }
exec "$bin/fleet_view" "${args[@]}"
