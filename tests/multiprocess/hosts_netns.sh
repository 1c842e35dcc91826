#!/usr/bin/env bash
# mp_hosts_netns: the road search with every vehicle, the simulator and the ground on hosts of
# their own (run_mission.sh --hosts netns: a network namespace each, veth links to a bridge, DDS
# over real UDP between them), in realtime with the DDS radio on those links (10 % of every
# vehicle-to-vehicle link's packets dropped by nftables), and the link between vehicles 1 and 2 cut
# while it flies (scripts/link_fault.py). Realtime: in lockstep the DDS radio waits inside each
# tick for the neighbours' messages, and a lossy link makes every tick wait out its timeout. The mission must still pass; the links' counters show the traffic and
# the drops were real; every namespace is gone afterwards.
# Usage: hosts_netns.sh ROOT WORK DOMAIN     Exit 77 (skipped) without root or namespaces.
set -uo pipefail
root="$1" work="$2" domain="$3"
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null && command -v nft >/dev/null || skip "iproute2 and nftables are needed"
ip netns add "flprobe$$" 2>/dev/null || skip "network namespaces are unavailable here"
ip netns del "flprobe$$"
out="$work/hosts_netns"
rm -rf "$out" "$out.console.log"
mkdir -p "$work"
"$root/scripts/run_mission.sh" "$root/config/road_search.yaml" --out "$out" --no-plot --domain "$domain" \
  --hosts netns --link-loss 0.1 --realtime --wall-timeout 240 > "$out.console.log" 2>&1 &
launcher=$!
for _ in $(seq 1 600); do [ -s "$out/hosts.json" ] && break; sleep 0.1; done
[ -s "$out/hosts.json" ] || { kill $launcher; cat "$out.console.log"; fail "no hosts.json"; }
# Cut 1-2 once the clock runs (the simulator's run_start).
for _ in $(seq 1 600); do grep -q ",sim,run_start," "$out/events.csv" 2>/dev/null && break; sleep 0.1; done
/usr/bin/python3 "$root/scripts/link_fault.py" "$out" --links 1-2 --loss 1 || { kill $launcher; fail "link_fault.py failed"; }
wait $launcher
rc=$?
tail -25 "$out.console.log"
[ "$rc" -eq 0 ] || fail "run_mission.sh exited $rc"
left=$(ip netns list | grep -c "^fl$launcher" || true)
[ "$left" -eq 0 ] || fail "$left namespaces of the run are left"
/usr/bin/python3 - "$out" <<'PY' || exit 1
import json, os, sys
out = sys.argv[1]
hosts = json.load(open(os.path.join(out, "hosts.json")))
links = json.load(open(os.path.join(out, "links.json")))
names = {h["netns"] for h in hosts["hosts"].values()}
assert len(names) == len(hosts["hosts"]) == len(hosts["vehicles"]) + 2, f"not a namespace per host: {hosts['hosts']}"
for link, c in sorted(links.items()):
    total = c["drop"] + c["pass"]
    print(f"  {link}: {c['pass']} passed, {c['drop']} dropped ({100 * c['drop'] / max(total, 1):.1f} %)")
    assert total > 0, f"no packet on {link}: the radio did not cross the network"
    assert c["drop"] > 0, f"nothing dropped on {link}"
cut = [links["vehicle1->vehicle2"], links["vehicle2->vehicle1"]]
others = [c for l, c in links.items() if l not in ("vehicle1->vehicle2", "vehicle2->vehicle1")]
share = lambda c: c["drop"] / (c["drop"] + c["pass"])
assert min(share(c) for c in cut) > max(share(c) for c in others), "the cut link dropped no more than the others"
assert hosts["links"]["vehicle1->vehicle2"] == 1.0, "hosts.json does not record the cut"
summary = json.load(open(os.path.join(out, "summary.json")))
assert summary["verdicts"]["mission_ok"], "mission_ok is false"
print("mp_hosts_netns: OK: a namespace per host, DDS over the veth links; every link carried and dropped packets, "
      "the cut link most; the road search passed")
PY
