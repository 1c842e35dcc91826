#!/usr/bin/python3
"""Starts of a large or secure fleet: R launches of an N-vehicle mission (lockstep_rtf.py's: N
copies of the given plan, 6 m apart, coordination on), each timed from the launch to the
simulator's run_start (discovery_time.py) and then stopped; a start counts when run_start comes
within --deadline seconds. Prints per N: the starts within the deadline, the median and max
times, and why any failed.

Usage: fleet_starts.py [--vehicles 50] [--repeat 10] [--realtime] [--secure] [--discovery auto|simple|server]
                       [--deadline 20] [--work DIR] [--domain N]
--discovery: auto (default) leaves it to the launcher, which picks the Discovery Server by fleet size.
--secure makes a PKI for the mission (scripts/make_fleet_pki.sh) and launches with it.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from discovery_time import DISCOVERY_OPTIONS, fly_until_start  # noqa: E402
from lockstep_rtf import ROOT, make_mission  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", default="50")
    parser.add_argument("--repeat", type=int, default=10)
    parser.add_argument("--realtime", action="store_true")
    parser.add_argument("--secure", action="store_true")
    parser.add_argument("--discovery", choices=list(DISCOVERY_OPTIONS), default="auto")
    parser.add_argument("--deadline", type=float, default=20.0)
    parser.add_argument("--work", default=None)
    parser.add_argument("--domain", type=int, default=206)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="fleet_starts_")
    mode = "realtime" if args.realtime else "lockstep"
    print(f"starts: launch to run_start [s], {mode}, {'DDS-Security on' if args.secure else 'security off'}, "
          f"discovery {args.discovery}, {args.repeat} starts each, "
          f"deadline {args.deadline:g} s")
    print(f"{'vehicles':>8}  {'within':>8}  {'median':>7}  {'max':>7}")
    for n in [int(x) for x in args.vehicles.split(",")]:
        directory = os.path.join(work, f"n{n}")
        os.makedirs(directory, exist_ok=True)
        mission = make_mission(directory, n, 20.0, True)
        if args.realtime:
            with open(mission) as f:
                text = f.read().replace("mode: lockstep", "mode: realtime")
            with open(mission, "w") as f:
                f.write(text)
        extra = ["--realtime"] if args.realtime else []
        if args.secure:
            pki = os.path.join(directory, "pki")
            subprocess.run([os.path.join(ROOT, "scripts", "make_fleet_pki.sh"), pki, "--mission", mission],
                           check=True, stdout=subprocess.DEVNULL)
            extra += ["--secure", pki]
        times, failures = [], []
        for r in range(args.repeat):
            t, why = fly_until_start(mission, os.path.join(directory, f"run{r}"), args.domain, args.discovery,
                                     extra)
            if t is None or t > args.deadline:
                failures.append(why or f"run {r}: run_start after {t:.1f} s")
            if t is not None:
                times.append(t)
            print(f"  run {r}: {'%.2f s' % t if t is not None else why}", flush=True)
        within = sum(1 for t in times if t <= args.deadline)
        print(f"{n:>8}  {within:>4}/{args.repeat:<3}  {statistics.median(times) if times else float('nan'):>7.2f}  "
              f"{max(times) if times else float('nan'):>7.2f}", flush=True)
        for why in failures:
            print(f"          {why}")


if __name__ == "__main__":
    main()
