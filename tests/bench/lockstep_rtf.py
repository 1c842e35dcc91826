#!/usr/bin/python3
"""Lockstep real-time factor for N vehicles: flies a generated mission (N copies of the given
curved plan, 6 m apart) through scripts/run_mission.sh with the recorder on, and reads the
simulator's steady-state real-time factor (sim_stats.json: start-up and the first second of the
mission excluded).

Usage: lockstep_rtf.py [--vehicles 1,3,10,25] [--duration 20] [--repeat 3] [--work DIR] [--coordination off|on]
                      [--security off|on|both]
--security on flies with DDS-Security (run_mission.sh --secure, a PKI made for the run by
scripts/make_fleet_pki.sh); both prints the two figures side by side, the runs interleaved.
"""
import argparse
import copy
import itertools
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPACING_M = 6.0


def make_mission(directory, n, duration, coordination, pace=None):
    """Writes mission.yaml and plan.json into `directory` and returns the mission's path; `pace`
    is its max_real_time_factor (none: as fast as it goes)."""
    with open(os.path.join(ROOT, "config", "plans", "given_plan_three.json")) as f:
        template = json.load(f)
    base = template["vehicles"][0]
    plan = copy.deepcopy(template)
    plan["vehicles"] = []
    lines = ["mission: {name: bench_%d, plan: plan.json}" % n, "vehicles:"]
    for i in range(n):
        vehicle = copy.deepcopy(base)
        vehicle["id"] = i + 1
        for segment in vehicle["segments"]:
            segment["spatial"] = [[x, y + SPACING_M * i, z] for x, y, z in segment["spatial"]]
        plan["vehicles"].append(vehicle)
        start = vehicle["segments"][0]["spatial"][0]
        goal = vehicle["segments"][-1]["spatial"][-1]
        lines.append(f"  - {{id: {i + 1}, start: {{position: {start}}}, goal: {{position: {goal}, speed: 2}}}}")
    lines += [f"coordination: {{enabled: {'true' if coordination else 'false'}}}", "simulation:", "  mode: lockstep", "  dt_ctrl: 0.01", "  dt_phys: 0.001", f"  duration: {duration}",
              "  startup_timeout: 60", "  vehicle_timeout: 10"] + ([f"  max_real_time_factor: {pace}"] if pace else []) + [
              "  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}"]
    with open(os.path.join(directory, "plan.json"), "w") as f:
        json.dump(plan, f)
    path = os.path.join(directory, "mission.yaml")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", default="1,3,10,25")
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--work", default=None)
    parser.add_argument("--domain-base", type=int, default=60, help="DDS domain = base + N %% 30 (tests use 100-140)")
    parser.add_argument("--coordination", choices=["on", "off"], default="off",
                        help="time coordination (Eq. 24) and its vehicle-to-vehicle traffic")
    parser.add_argument("--security", choices=["off", "on", "both"], default="off",
                        help="DDS-Security (authentication, access control, encryption)")
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="fleet_bench_")
    modes = {"off": [False], "on": [True], "both": [False, True]}[args.security]
    print(f"lockstep real-time factor, dt_ctrl 10 ms, dt_phys 1 ms, recorder on, coordination {args.coordination}, "
          f"{args.duration:.0f} s missions, median of {args.repeat}"
          + {"off": "", "on": ", DDS-Security on", "both": ", DDS-Security off | on"}[args.security])
    print(f"{'vehicles':>8}  {'RTF median':>10}  {'runs':>20}")
    for n in [int(x) for x in args.vehicles.split(",")]:
        directory = os.path.join(work, f"n{n}_{args.coordination}")
        os.makedirs(directory, exist_ok=True)
        mission = make_mission(directory, n, args.duration, args.coordination == "on")
        pki = None
        if True in modes:
            pki = os.path.join(directory, "pki")
            subprocess.run([os.path.join(ROOT, "scripts", "make_fleet_pki.sh"), pki, "--vehicles",
                            ",".join(str(i + 1) for i in range(n))], stdout=subprocess.DEVNULL, check=True)
        factors = {False: [], True: []}
        for r, secure in itertools.product(range(args.repeat), modes):
            out = os.path.join(directory, f"run{r}{'_secure' if secure else ''}")
            rc = subprocess.run([os.path.join(ROOT, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
                                 "--domain", str(args.domain_base + n % 30), "--log-level", "warn"]
                                + (["--secure", pki] if secure else []),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
            stats_path = os.path.join(out, "sim_stats.json")
            if args.repeat > 3:  # start reliability: the clock started and ran to its end
                started = completed = False
                if os.path.exists(os.path.join(out, "events.csv")):
                    with open(os.path.join(out, "events.csv")) as f:
                        text = f.read()
                    started, completed = ",sim,run_start," in text, ",sim,run_end,completed" in text
                if started and completed:
                    factors[secure].append(0.0)
                else:
                    print(f"{n:>8}  run {r} did not start or complete; see {out}/logs", file=sys.stderr)
                continue
            if rc != 0 or not os.path.exists(stats_path):
                print(f"{n:>8}  run {r} failed (exit {rc}); see {out}/logs", file=sys.stderr)
                continue
            with open(stats_path) as f:
                factors[secure].append(json.load(f)["real_time_factor"])
        cells = []
        for secure in modes:
            f = factors[secure]
            if args.repeat > 3:
                cells.append(f"{len(f)} of {args.repeat} runs started and completed")
            elif f:
                cells.append(f"{statistics.median(f):>9.1f}x  {' '.join(f'{x:.1f}' for x in f):>20}")
            else:
                cells.append("no run completed")
        print(f"{n:>8}  " + "  |  ".join(cells), flush=True)


if __name__ == "__main__":
    main()
