#!/usr/bin/env bash
# Real network faults: every vehicle process in its own network namespace, the simulator,
# planner and recorder in another, all joined by veth pairs to a bridge in a hub namespace that
# this test creates and removes. nftables in each vehicle namespace drops a share of the UDP
# packets that come from the other vehicles (their coordination link); DDS runs on UDP only.
# The fleet must still coordinate. Realtime clock: a lossy network must not stall a lockstep.
#
# Usage: netns_coordination.sh ROOT WORKDIR DOMAIN     Exit 77 (skip) without namespaces.
set -uo pipefail
ROOT="$1" WORK="$2" DOMAIN="$3"
LOSS_PERCENT=30
TAG="fl$$"
HUB="${TAG}hub" GROUND="${TAG}g" VEH="${TAG}v"
SUBNET="10.231.$((DOMAIN % 250))"
# Vehicle 3 sets off 2 s late: without coordination it arrives 2 s after the others, so the
# checks below fail unless the coordination traffic crosses the lossy network.
MISSION="$ROOT/tests/multiprocess/missions/coord_delayed_start.yaml"
IDS=(1 2 3)

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null || skip "iproute2 (ip) is not installed"
command -v nft >/dev/null || skip "nftables (nft) is not installed"
ip netns add "$HUB" 2>/dev/null || skip "network namespaces are unavailable here (ip netns add failed)"

namespaces=("$HUB")
cleanup() { for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null; done; }
trap cleanup EXIT

set -e
ip -n "$HUB" link add br0 type bridge
ip -n "$HUB" link set br0 up
attach() {  # attach NS ADDRESS: a veth from NS to the hub bridge
  local ns="$1" address="$2" short="$3"
  ip netns add "$ns"
  namespaces+=("$ns")
  ip link add "${TAG}${short}a" type veth peer name "${TAG}${short}b"
  ip link set "${TAG}${short}a" netns "$ns"
  ip link set "${TAG}${short}b" netns "$HUB"
  ip -n "$HUB" link set "${TAG}${short}b" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "$address/24" dev "${TAG}${short}a"
  ip -n "$ns" link set "${TAG}${short}a" up multicast on
  ip -n "$ns" route add 224.0.0.0/4 dev "${TAG}${short}a"   # DDS discovery is multicast
}
attach "$GROUND" "$SUBNET.1" g
vehicle_addresses=()
for id in "${IDS[@]}"; do vehicle_addresses+=("$SUBNET.$((10 + id))"); done
for id in "${IDS[@]}"; do
  attach "$VEH$id" "$SUBNET.$((10 + id))" "v$id"
  others=$(printf '%s, ' "${vehicle_addresses[@]}"); others="${others%, }"
  ip netns exec "$VEH$id" nft -f - <<NFT
table inet fleet_loss {
  chain input {
    type filter hook input priority 0; policy accept;
    ip saddr { $others } meta l4proto udp numgen random mod 100 < $LOSS_PERCENT counter drop
  }
}
NFT
done
set +e

echo "namespaces up: ground $SUBNET.1, vehicles ${vehicle_addresses[*]}; ${LOSS_PERCENT}% of vehicle-to-vehicle UDP dropped"
OUT="$WORK/netns_coordination"
rm -rf "$OUT"
FLEET_TRANSPORT=udp FLEET_BIN="${FLEET_BIN:-$ROOT/build/bin}" "$ROOT/scripts/run_mission.sh" "$MISSION" --out "$OUT" \
  --no-plot --realtime --domain "$DOMAIN" --wall-timeout 180 --ground-netns "$GROUND" --vehicle-netns "$VEH"
rc=$?
dropped=0
for id in "${IDS[@]}"; do
  n=$(ip netns exec "$VEH$id" nft list ruleset | sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | head -1)
  echo "vehicle $id: nftables dropped ${n:-0} packets"
  dropped=$((dropped + ${n:-0}))
done
[ "$rc" -eq 0 ] || fail "run_mission.sh exited $rc"
((dropped > 0)) || fail "nftables dropped no packet: the coordination traffic did not cross the network"
/usr/bin/python3 - "$OUT/summary.json" <<'PY' || exit 1
import json, sys
s = json.load(open(sys.argv[1]))
e, spread = s["final_progress_error"], s["arrival_spread"]
print(f"progress error (true states) max {s['max_progress_error']:.4f}, final {e:.4f}; arrival spread {spread}; "
      f"coordination error (gamma) final {s['final_coordination_error']:.4f}")
ok = s["verdicts"]["all_arrived"] and e < 0.05 and spread is not None and spread < 0.2
print("PASS netns_coordination" if ok else "FAIL: not coordinated over the lossy network")
sys.exit(0 if ok else 1)
PY
