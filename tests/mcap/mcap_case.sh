#!/usr/bin/env bash
# mp_mcap: a run's run.mcap read by Foxglove's own npm packages (tests/mcap/package-lock.json,
# installed into BUILD/npm by scripts/test.sh with npm ci): flies Fig. 10 (an obstacle and a
# replan among the topics), then check_mcap.mjs decodes every channel and compares with the CSVs.
# Usage: mcap_case.sh ROOT BUILD DOMAIN. Exit 77 (skipped) without the npm packages.
set -euo pipefail
root="$1" build="$2" domain="$3"
npm_dir="$build/npm"
if ! [ -d "$npm_dir/node_modules/@mcap/core" ] || ! command -v node >/dev/null; then
  echo "mp_mcap: skipped: no Node.js or no npm packages in $npm_dir (scripts/test.sh installs them: npm ci)"
  exit 77
fi
cmp -s "$root/tests/mcap/package-lock.json" "$npm_dir/package-lock.json" ||
  { echo "mp_mcap: $npm_dir holds other packages than tests/mcap/package-lock.json: run scripts/test.sh" >&2; exit 1; }
cp "$root/tests/mcap/check_mcap.mjs" "$npm_dir/"
out="$build/mp_runs/mcap"
rm -rf "$out"
"$root/scripts/run_mission.sh" "$root/config/fig10_static_obstacle.yaml" --out "$out" --no-plot --domain "$domain" \
  > "$out.console.log" 2>&1 || { tail -20 "$out.console.log"; echo "FAIL: the flight failed" >&2; exit 1; }
node "$npm_dir/check_mcap.mjs" "$out"
