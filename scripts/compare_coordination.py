#!/usr/bin/python3
"""Overlays the coordination error (Eq. 26) of several runs, e.g. all-to-all against line (Fig. 5d).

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


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for spec in args.runs:
        run_dir, _, label = spec.partition("=")
        t, e = coordination_error(run_dir)
        ax.plot(t, e, label=label or os.path.basename(run_dir.rstrip("/")))
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("coordination error (Eq. 26) [s]")
    ax.set_title("time-coordination error"), ax.grid(True, alpha=0.3), ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"compare_coordination: wrote {args.out}")


if __name__ == "__main__":
    main()
