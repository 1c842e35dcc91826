#!/usr/bin/env bash
# mp_package: the Debian package users install. Builds it with cpack from the build tree, checks
# its control fields and contents, then unpacks it (dpkg-deb -x, nothing installed on the host)
# and flies the default mission from the unpacked PREFIX/bin, with the programs, scripts,
# missions and DDS profiles of the package alone. As root it also lets dpkg check that the
# package would install here (--dry-run: its dependencies are met).
# Usage: package_case.sh BUILD_DIR WORK_DIR DOMAIN VERSION
set -euo pipefail
build="$1" work="$2" domain="$3" version="$4"
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
(cd "$build" && cpack -G DEB -B "$work/pkg" > "$work/cpack.log" 2>&1) || { tail -20 "$work/cpack.log"; fail "cpack failed"; }
deb="$(ls "$work"/pkg/fleet_*.deb)"
echo "package: $deb ($(du -h "$deb" | cut -f1))"
dpkg-deb -I "$deb" > "$work/control.txt"
grep -q "^ Package: fleet$" "$work/control.txt" || fail "not package fleet"
grep -q "^ Version: $version$" "$work/control.txt" || fail "not version $version: $(grep Version "$work/control.txt")"
grep -q "^ Depends:.*libfastrtps" "$work/control.txt" || fail "Depends does not name Fast DDS: $(grep Depends "$work/control.txt")"
grep "^ Depends:" "$work/control.txt"
dpkg-deb -c "$deb" | awk '{print $NF}' > "$work/contents.txt"
for path in ./usr/bin/fleet_planner ./usr/bin/fleet_sim ./usr/bin/fleet_recorder ./usr/bin/fleet_vehicle \
            ./usr/bin/fleet_fault ./usr/bin/fleet_task ./usr/bin/fleet-run-mission ./usr/bin/fleet-task \
            ./usr/share/fleet/scripts/launch.py ./usr/share/fleet/config/road_search.yaml \
            ./usr/share/fleet/config/dds/fleet.xml ./usr/share/fleet/config/security/permissions/ground.xml \
            ./usr/share/fleet/idl/task.idl ./usr/share/fleet/ros2/fleet_msgs/package.xml \
            ./usr/share/fleet/ros2/fleet_msgs/msg/SimTruth.msg ./usr/share/doc/fleet/LICENSE ./usr/share/doc/fleet/CHANGELOG.md \
            ./usr/share/doc/fleet/docs/tasks.md; do
  grep -qx "$path" "$work/contents.txt" || fail "the package lacks $path"
done
if grep -q "fleet_intruder\|_test$\|/loader/\|\.cpp$" "$work/contents.txt"; then
  fail "the package holds test tools or sources: $(grep "fleet_intruder\|_test$\|/loader/\|\.cpp$" "$work/contents.txt" | head -3)"
fi
if [ "$(id -u)" = 0 ]; then
  dpkg --dry-run -i "$deb" > "$work/dry_run.log" 2>&1 || { cat "$work/dry_run.log"; fail "dpkg would not install it"; }
  echo "dpkg --dry-run -i: installs here"
fi
root="$work/root"
dpkg-deb -x "$deb" "$root"
got="$("$root/usr/bin/fleet_planner" --version)"
[ "$got" = "fleet_planner $version" ] || fail "--version printed '$got'"
# Nothing of the build tree: the unpacked entry point finds its programs and profiles itself.
unset FLEET_BIN FLEET_DDS_PROFILES_FILE
cd "$work"
"$root/usr/bin/fleet-run-mission" "$root/usr/share/fleet/config/road_search.yaml" --out "$work/run" --no-plot \
  --domain "$domain" > "$work/run.log" 2>&1 || { tail -30 "$work/run.log"; fail "the default mission failed from the package"; }
grep -q '"mission_ok": true' "$work/run/summary.json" || fail "mission_ok is not true"
grep -qx "  programs: $root/usr/bin" "$work/run.log" || fail "the programs did not run from the package: $(grep programs: "$work/run.log")"
echo "the default mission flew from the unpacked package: mission_ok"
