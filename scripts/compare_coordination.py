#!/usr/bin/python3
"""Overlays the coordination error (Eq. 26) of several runs, e.g. all-to-all against line (Fig. 5d),
and prints each run's arrival delays (from the true states, summary.json) against the first run's:
with the first run the control (e.g. Fig. 5 without UAV 3's offset), the difference is what the
other runs' condition costs.

Usage: /usr/bin/python3 scripts/compare_coordination.py RUNDIR[=LABEL] ... --out FILE.png
"""
import argparse
import csv
import json
import os
from collections import defaultdict
from itertools import combinations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def coordination_error(run_dir):
    start = 0.0
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            start = json.load(f).get("mission_start", 0.0)
    gammas = defaultdict(dict)
    with open(os.path.join(run_dir, "guidance.csv")) as f:
        for row in csv.DictReader(f):
            if row["mode"] != "waiting":
                gammas[float(row["t"])][row["id"]] = float(row["gamma"])
    ids = set().union(*gammas.values()) if gammas else set()
    times, errors = [], []
    for t in sorted(gammas):
        g = gammas[t]
        if set(g) != ids:
            continue
        times.append(t - start)
        errors.append(sum((g[a] - g[b]) ** 2 for a, b in combinations(sorted(g), 2)) ** 0.5)
    return times, errors


def arrival_delays(run_dir):
    """{vehicle id: arrival delay [s]} from summary.json (None where it did not arrive)."""
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {v["id"]: v["arrival_delay"] for v in json.load(f)["vehicles"]}


def print_delays(runs):
    """Arrival delay per vehicle and run, and the difference to the first run."""
    base_label, base = runs[0]
    ids = sorted(set().union(*(set(d) for _, d in runs)))
    print("arrival delay [s] (vehicle at its final point), and its difference to " + base_label)
    print("  run" + "".join(f"{'vehicle ' + str(i):>18}" for i in ids))
    for label, delays in runs:
        cells = []
        for i in ids:
            d, d0 = delays.get(i), base.get(i)
            cells.append("n/a" if d is None else f"{d:+.3f}" if label == base_label or d0 is None
                         else f"{d:+.3f} ({d - d0:+.3f})")
        print(f"  {label:<12}" + "".join(f"{c:>18}" for c in cells))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(10, 4.5))
    delays = []
    for spec in args.runs:
        run_dir, _, label = spec.partition("=")
        label = label or os.path.basename(run_dir.rstrip("/"))
        t, e = coordination_error(run_dir)
        ax.plot(t, e, label=label)
        delays.append((label, arrival_delays(run_dir)))
    print_delays(delays)
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("coordination error (Eq. 26) [s]")
    ax.set_title("time-coordination error"), ax.grid(True, alpha=0.3), ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"compare_coordination: wrote {args.out}")


if __name__ == "__main__":
    main()
