#!/usr/bin/env bash
# Builds fleet_view's page into BUILD/view_page (index.html, app.js, app.css): the npm packages
# pinned by package-lock.json beside this script go into BUILD/npm_view (npm ci, only when that
# lock differs from the one installed there), then esbuild bundles src/main.js.
# Usage: build_page.sh BUILD_DIR [--no-install]
#   --no-install: bundle only; exit 3 when the packages are not installed (the tests: no registry).
set -euo pipefail
web="$(cd "$(dirname "$0")" && pwd)"
build="$(mkdir -p "$1" && cd "$1" && pwd)"
install=1
[ "${2:-}" = "--no-install" ] && install=0
npm_dir="$build/npm_view"
out="$build/view_page"
command -v node >/dev/null || { echo "build_page: no Node.js here (Debian: apt-get install nodejs npm)" >&2; exit 3; }
if ! cmp -s "$web/package-lock.json" "$npm_dir/package-lock.json" || ! [ -x "$npm_dir/node_modules/.bin/esbuild" ]; then
  if [ "$install" = 0 ]; then
    echo "build_page: $npm_dir does not hold the packages of $web/package-lock.json (scripts/test.sh or" \
         "scripts/view.sh --build installs them)" >&2
    exit 3
  fi
  command -v npm >/dev/null || { echo "build_page: no npm here (Debian: apt-get install npm)" >&2; exit 3; }
  mkdir -p "$npm_dir"
  rm -f "$npm_dir/package-lock.json"  # a failed npm ci must not look installed
  cp "$web/package.json" "$npm_dir/"
  cp "$web/package-lock.json" "$npm_dir/package-lock.tmp"
  mv "$npm_dir/package-lock.tmp" "$npm_dir/package-lock.json"
  echo "build_page: npm ci into $npm_dir" >&2
  (cd "$npm_dir" && npm ci --no-audit --no-fund --loglevel=error) >"$build/npm_view-install.log" 2>&1 ||
    { cat "$build/npm_view-install.log" >&2; rm -f "$npm_dir/package-lock.json";
      echo "build_page: npm ci failed (is the npm registry reachable?)" >&2; exit 1; }
fi
# esbuild resolves the packages through NODE_PATH (they live in the build tree, not beside src/).
rm -rf "$out.new"
mkdir -p "$out.new"
NODE_PATH="$npm_dir/node_modules" "$npm_dir/node_modules/.bin/esbuild" "$web/src/main.js" --bundle --format=esm \
  --target=es2020 --minify --log-level=warning --outfile="$out.new/app.js"
cp "$web/index.html" "$out.new/"
rm -rf "$out"
mv "$out.new" "$out"
echo "build_page: $out (app.js $(( $(stat -c %s "$out/app.js") / 1024 )) KiB)" >&2
