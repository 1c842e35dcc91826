#!/usr/bin/python3
"""Realtime with a large fleet on this host: N vehicles (lockstep_rtf.py's mission: N copies of the
given plan, 6 m apart, coordination on, all-to-all) flown in realtime on the DDS radio, in the
variants given, one run each. Prints per variant the simulator's real-time factor, the overrun
episodes and held vehicle-ticks, the applied commands' age (p50/p99/max), the max path-following
error after settle and mission_ok, from sim_stats.json and summary.json.

Variants: every   every vehicle sends its coordination state every control tick (the defaults:
                  run_mission.sh turns realtime priorities off past 5 vehicles per core);
          every_rt  the same with FLEET_RT_PRIORITY=1 (SCHED_FIFO whatever the fleet's size);
          send50  network.send_period 0.05 s;
          world   the world radio (the simulator relays the states), every tick.

Usage: realtime_fleet.py [--vehicles 25] [--variants every,every_rt,send50,world] [--discovery auto|simple|server] [--work DIR] [--domain N]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lockstep_rtf  # noqa: E402  (the benchmark mission)
from discovery_time import DISCOVERY_OPTIONS  # noqa: E402

ROOT = lockstep_rtf.ROOT
VARIANTS = {
    "every": ("dds", "", {}),
    "every_rt": ("dds", "", {"FLEET_RT_PRIORITY": "1"}),
    "send50": ("dds", "network: {topology: all_to_all, send_period: 0.05}\n", {}),
    "world": ("world", "", {}),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--vehicles", type=int, default=25)
    parser.add_argument("--variants", default="every,every_rt,send50,world")
    parser.add_argument("--work", default=None)
    parser.add_argument("--domain", type=int, default=77)
    parser.add_argument("--discovery", choices=list(DISCOVERY_OPTIONS), default="auto",
                        help="auto: the launcher's choice by fleet size")
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="fleet_realtime_")
    os.makedirs(work, exist_ok=True)
    base = lockstep_rtf.make_mission(work, args.vehicles, 20.0, True)
    with open(base) as f:
        text = f.read().replace("mode: lockstep", "mode: realtime")
    print(f"realtime, {args.vehicles} vehicles, coordination on (all-to-all), 20 s missions, one run each"
          + f", discovery {args.discovery}")
    print(f"{'variant':>12}  {'RTF':>5}  {'overruns':>8}  {'held ticks':>10}  {'command age p50/p99/max [s]':>28}"
          f"  {'path error [m]':>14}  mission_ok")
    for name in args.variants.split(","):
        radio, network, env = VARIANTS[name]
        mission = os.path.join(work, f"{name}.yaml")
        with open(mission, "w") as f:
            f.write(text + network)
        out = os.path.join(work, name)
        subprocess.run([os.path.join(ROOT, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
                        "--domain", str(args.domain), "--radio", radio, "--log-level", "warn"]
                       + DISCOVERY_OPTIONS[args.discovery],
                       env={**os.environ, **env}, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            with open(os.path.join(out, "sim_stats.json")) as f:
                stats = json.load(f)
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
        except OSError:
            print(f"{name:>12}  the run left no sim_stats.json/summary.json: see {out}/logs")
            continue
        age = stats.get("command_age") or {}
        ages = "/".join(f"{age.get(q, float('nan')):.2f}" for q in ("p50", "p99", "max"))
        print(f"{name:>12}  {stats['real_time_factor']:5.2f}  {stats['overruns']:8d}  {stats['held_vehicle_ticks']:10d}"
              f"  {ages:>28}  {summary['max_path_error_after_settle']:14.2f}  {summary['verdicts']['mission_ok']}")


if __name__ == "__main__":
    main()
