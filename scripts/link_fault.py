#!/usr/bin/python3
"""Changes the loss of vehicle-to-vehicle links of a run flown with run_mission.sh --hosts netns,
while it flies: the nftables rules in the receiving vehicles' namespaces (scripts/netns_hosts.py).
Real packets are dropped, by the kernel, not by the fleet's software.

Usage: scripts/link_fault.py RUNDIR --links FROM-TO[,FROM-TO...] --loss P [--one-way]
  --links 1-2,2-3   vehicle ids; both directions unless --one-way
  --loss P          the share of the link's UDP packets dropped, 0 (restore) to 1 (cut)
Exit: 0 applied; 1 error (no such run or link, not root); 2 usage.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import netns_hosts  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--links", required=True)
    parser.add_argument("--loss", type=float, required=True)
    parser.add_argument("--one-way", action="store_true")
    args = parser.parse_args()
    if not 0.0 <= args.loss <= 1.0:
        parser.error(f"--loss {args.loss}: must be in [0, 1]")
    links = []
    for item in args.links.split(","):
        ends = item.split("-")
        if len(ends) != 2 or not all(e.isdigit() for e in ends):
            parser.error(f"--links {item}: expected FROM-TO (vehicle ids)")
        links.append((f"vehicle{ends[0]}", f"vehicle{ends[1]}"))
        if not args.one_way:
            links.append((f"vehicle{ends[1]}", f"vehicle{ends[0]}"))
    try:
        changed = netns_hosts.change_links(args.run_dir, links, args.loss)
    except netns_hosts.HostsError as e:
        print(f"link_fault: {e}", file=sys.stderr)
        return 1
    print(f"link_fault: loss {args.loss:g} on {', '.join(changed)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
