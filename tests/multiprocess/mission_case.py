#!/usr/bin/python3
"""Multi-process test cases: fly a mission with scripts/run_mission.sh and check its run directory.

Usage: mission_case.py CASE --root SRC --work DIR --domain N
Cases: fly_one, fly_three, determinism, kill_vehicle. Exit 0 on pass; on failure print why.
"""
import argparse
import csv
import filecmp
import json
import os
import shutil
import signal
import subprocess
import sys
import time

WALL_TIMEOUT_S = 240          # catches hangs only; a run takes seconds
PATH_ERROR_LIMIT_M = 0.3      # issue 2: path-following error below 0.3 m after 4 s
COORDINATION_ERROR_LIMIT = 0.05   # issue 4: final coordination error (Eq. 26) [s]
ARRIVAL_SPREAD_LIMIT_S = 0.2      # issue 4: all arrive together


def fly(args, mission, name, expect_rc=(0,), on_running=None):
    out = os.path.join(args.work, name)
    shutil.rmtree(out, ignore_errors=True)  # no stale states.csv / pids.txt from an earlier run
    cmd = [os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
           "--domain", str(args.domain), "--wall-timeout", str(WALL_TIMEOUT_S)]
    print("+", " ".join(cmd), flush=True)
    proc = subprocess.Popen(cmd)
    try:
        if on_running:
            on_running(out, proc)
        rc = proc.wait(timeout=WALL_TIMEOUT_S + 60)
    except BaseException:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        raise
    check(rc in expect_rc, f"run_mission.sh exited {rc}, expected {expect_rc}")
    with open(os.path.join(out, "summary.json")) as f:
        return out, json.load(f)


def check(condition, message):
    if not condition:
        print("FAIL:", message, flush=True)
        sys.exit(1)


def check_flew_well(summary, vehicles):
    v = summary["verdicts"]
    check(summary["completed"], "the run did not complete")
    check(v["all_arrived"], "not every vehicle arrived")
    check(v["separation_ok"], f"separation violated: {summary['min_inter_vehicle_distance']}")
    flown = [x for x in summary["vehicles"] if not x["lost"]]
    check(len(flown) == vehicles, f"expected {vehicles} vehicles flying, got {len(flown)}")
    for x in flown:
        e = x["max_path_error_after_settle"]
        print(f"vehicle {x['id']}: max path-following error after settle {e:.3f} m, arrival {x['arrival_time']}")
        check(e < PATH_ERROR_LIMIT_M, f"vehicle {x['id']}: path-following error {e:.3f} m >= {PATH_ERROR_LIMIT_M} m")


def check_coordinated(summary):
    e, spread = summary["final_coordination_error"], summary["arrival_spread"]
    print(f"coordination error max {summary['max_coordination_error']:.4f}, final {e:.4f}; arrival spread {spread}")
    check(e < COORDINATION_ERROR_LIMIT, f"final coordination error {e} >= {COORDINATION_ERROR_LIMIT}")
    check(spread is not None and spread < ARRIVAL_SPREAD_LIMIT_S, f"arrival spread {spread} s")


def case_coordination(args, name, expect_slowdown):
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", f"coord_{name}.yaml")
    out, summary = fly(args, mission, f"coord_{name}")
    check_flew_well(summary, vehicles=3)
    check_coordinated(summary)
    if expect_slowdown:
        # Vehicle 3 started behind: every target waited for it (Fig. 5), so all arrive late.
        delays = [x["arrival_delay"] for x in summary["vehicles"]]
        print("arrival delays", delays)
        check(all(d is not None and d > 0.05 for d in delays), f"no vehicle waited: delays {delays}")
        with open(os.path.join(out, "guidance.csv")) as f:
            slowest = {}
            for row in csv.DictReader(f):
                slowest[row["id"]] = min(slowest.get(row["id"], 9.0), float(row["gamma_dot"]))
        print("min gamma_dot per vehicle", slowest)
        check(all(v < 0.98 for v in slowest.values()), f"not every virtual target slowed: {slowest}")


def case_table1(args):
    """The planner solves the article's Table I mission, and the fleet flies it."""
    out, summary = fly(args, os.path.join(args.root, "config", "table1_transition.yaml"), "table1")
    with open(os.path.join(out, "plan.json")) as f:
        plan = json.load(f)
    print(f"plan: {plan['status']} in {plan['solve_time_s']:.3f} s, min separation {plan['min_separation']:.3f} m")
    check(plan["status"] in ("optimal", "feasible"), f"plan status {plan['status']}: {plan['message']}")
    check(plan["min_separation"] >= 2.0 - 1e-9, f"plan separation {plan['min_separation']} < E_d")
    check_flew_well(summary, vehicles=3)
    check_coordinated(summary)


def case_fig5(args):
    """Fig. 5: UAV 3 spawned far from its path; everybody waits; all-to-all against line (Fig. 5d)."""
    mission = os.path.join(args.root, "config", "fig5_coordination.yaml")
    out_all, summary_all = fly(args, mission, "fig5_all_to_all")
    line_mission = os.path.join(args.work, "fig5_line.yaml")
    with open(mission) as f:
        text = f.read().replace("topology: all_to_all", "topology: line")
    check("topology: line" in text, "could not make the line-topology variant of fig5_coordination.yaml")
    with open(line_mission, "w") as f:
        f.write(text.replace("name: fig5_coordination", "name: fig5_coordination_line"))
    out_line, summary_line = fly(args, line_mission, "fig5_line")
    for summary in (summary_all, summary_line):
        check_flew_well(summary, vehicles=3)
        check_coordinated(summary)
        delays = [x["arrival_delay"] for x in summary["vehicles"]]
        print(f"{summary['mission']}: arrival delays {delays} s (the article: about 0.4 s)")
        check(all(d is not None and d > 0.0 for d in delays), f"no delay against the plan: {delays}")
    # Fig. 5d: the line topology coordinates worse than all-to-all.
    e_all, e_line = summary_all["max_coordination_error"], summary_line["max_coordination_error"]
    print(f"max coordination error: all-to-all {e_all:.4f}, line {e_line:.4f}")
    check(e_line > e_all, "the line topology did not coordinate worse than all-to-all")
    subprocess.run(["/usr/bin/python3", os.path.join(args.root, "scripts", "compare_coordination.py"),
                    f"{out_all}=all-to-all", f"{out_line}=line", "--out", os.path.join(args.work, "fig5d.png")],
                   check=True)


def case_infeasible(args):
    """Goals 1 m apart with E_d = 2 m: the planner says infeasible, names the pair, nothing flies."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "infeasible.yaml")
    out = os.path.join(args.work, "infeasible")
    shutil.rmtree(out, ignore_errors=True)
    rc = subprocess.run([os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
                         "--domain", str(args.domain), "--wall-timeout", "120"], timeout=300).returncode
    check(rc == 1, f"run_mission.sh exited {rc} for an infeasible mission (expected 1)")
    with open(os.path.join(out, "logs", "planner.log")) as f:
        log = f.read()
    check("infeasible" in log and "vehicles 1-2" in log, "the planner log does not name the infeasible pair")
    with open(os.path.join(out, "plan.json")) as f:
        plan = json.load(f)
    check(plan["status"] == "infeasible" and not plan["vehicles"], f"plan.json: {plan['status']}")
    check(not os.path.exists(os.path.join(out, "summary.json")) or
          json.load(open(os.path.join(out, "summary.json")))["completed"] is False, "a run completed")


FAULTS = [  # (inject_fault.sh arguments, when [s of simulation time])
    (["topology", "line"], 6.0),
    (["cut", "1-2"], 8.0),
    (["loss", "0.5"], 10.0),
    (["restore", "1-2"], 12.0),
]


def case_inject_faults(args):
    """Faults changed while the mission flies (scripts/inject_fault.sh): applied by every vehicle
    at their tick, logged in events.csv; the fleet still coordinates."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "inject_faults.yaml")
    env = dict(os.environ, FLEET_DOMAIN=str(args.domain))

    def inject(out, proc):
        # All at once: each waits for the three vehicles and names its tick (--at).
        tools = []
        for fault, at in FAULTS:
            cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), *fault, "--at", str(at), "--expect", "3"]
            print("+", " ".join(cmd), flush=True)
            tools.append(subprocess.Popen(cmd, env=env))
        for tool in tools:
            check(tool.wait(timeout=120) == 0, f"inject_fault.sh exited {tool.returncode}")

    out, summary = fly(args, mission, "inject_faults", on_running=inject)
    with open(os.path.join(out, "events.csv")) as f:
        applied = [e for e in csv.DictReader(f) if e["event"] == "fault_applied"]
    for e in applied:
        print(f"  {e['t']:>7} {e['source']:<9} {e['detail']}")
    check(len(applied) == 3 * len(FAULTS), f"{len(applied)} fault_applied events, expected {3 * len(FAULTS)}")
    for (fault, at), source in [(f, s) for f in FAULTS for s in ("vehicle1", "vehicle2", "vehicle3")]:
        times = [float(e["t"]) for e in applied if e["source"] == source and fault[0] in e["detail"]]
        check(times and min(times) >= at - 1e-6, f"{source}: {fault} applied at {times}, due at {at}")
    check_flew_well(summary, vehicles=3)
    check_coordinated(summary)


def last_time(states_csv):
    try:
        with open(states_csv) as f:
            lines = f.readlines()
        return float(lines[-1].split(",")[0]) if len(lines) > 1 else -1.0
    except (OSError, ValueError, IndexError):
        return -1.0


def case_kill_vehicle(args):
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "kill_vehicle.yaml")
    killed = {}

    def kill_vehicle_2(out, proc):
        deadline = time.time() + WALL_TIMEOUT_S
        while time.time() < deadline and proc.poll() is None:
            if last_time(os.path.join(out, "states.csv")) >= 3.0:
                with open(os.path.join(out, "pids.txt")) as f:
                    pids = dict(line.split() for line in f if line.strip())
                os.kill(int(pids["vehicle2"]), signal.SIGKILL)
                killed["at"] = time.time()
                print("killed vehicle 2 (pid %s)" % pids["vehicle2"], flush=True)
                return
            time.sleep(0.02)

    out, summary = fly(args, mission, "kill_vehicle", expect_rc=(3,), on_running=kill_vehicle_2)
    check("at" in killed, "the run ended before vehicle 2 could be killed")
    with open(os.path.join(out, "events.csv")) as f:
        events = list(csv.DictReader(f))
    lost = [e for e in events if e["event"] == "vehicle_lost"]
    check(len(lost) == 1 and lost[0]["detail"].startswith("vehicle 2"), f"vehicle_lost events: {lost}")
    check([x["id"] for x in summary["vehicles_lost"]] == [2], f"summary vehicles_lost: {summary['vehicles_lost']}")
    check_flew_well(summary, vehicles=2)
    check_coordinated(summary)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case")
    parser.add_argument("--root", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    config = os.path.join(args.root, "config")
    if args.case == "fly_one":
        _, summary = fly(args, os.path.join(config, "given_plan_one.yaml"), "fly_one")
        check_flew_well(summary, vehicles=1)
    elif args.case == "fly_three":
        _, summary = fly(args, os.path.join(config, "given_plan_three.yaml"), "fly_three")
        check_flew_well(summary, vehicles=3)
    elif args.case == "determinism":
        mission = os.path.join(config, "given_plan_three.yaml")
        a, _ = fly(args, mission, "determinism_a")
        b, _ = fly(args, mission, "determinism_b")
        same = filecmp.cmp(os.path.join(a, "states.csv"), os.path.join(b, "states.csv"), shallow=False)
        check(same, "two lockstep runs of the same seed gave different states.csv")
        print("states.csv byte-identical across two runs")
    elif args.case == "kill_vehicle":
        case_kill_vehicle(args)
    elif args.case == "table1":
        case_table1(args)
    elif args.case == "fig5":
        case_fig5(args)
    elif args.case == "inject_faults":
        case_inject_faults(args)
    elif args.case == "infeasible":
        case_infeasible(args)
    elif args.case.startswith("coord_"):
        case_coordination(args, args.case[len("coord_"):], expect_slowdown=True)
    else:
        sys.exit(f"unknown case {args.case}")
    print("PASS", args.case)


if __name__ == "__main__":
    main()
