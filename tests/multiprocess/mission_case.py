#!/usr/bin/python3
"""Multi-process test cases: fly a mission with scripts/run_mission.sh and check its run directory.

Usage: mission_case.py CASE --root SRC --work DIR --domain N
Exit 0 on pass; on failure print why. Every figure comes from the run's summary.json, which the
recorder computes from the true states (states.csv) where the figure is about what the vehicles
did; a check that something works runs a control without it (coordination off, no offset) and
compares, so that the check fails when the thing it checks is removed.
"""
import argparse
import csv
import filecmp
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

WALL_TIMEOUT_S = 240          # catches hangs only; a run takes seconds
PATH_ERROR_LIMIT_M = 0.3      # issue 2: path-following error below 0.3 m after 4 s (any plan)
TABLE1_PATH_ERROR_LIMIT_M = 0.15  # issue 7: on the Table I transition (top speed 6.7 m/s), noise and delay on
COORDINATION_ERROR_LIMIT = 0.05   # issue 4: final coordination error (Eq. 26) [s]
ARRIVAL_SPREAD_LIMIT_S = 0.2      # issue 4: all arrive together
CONTROL_RATIO = 5.0           # issue 7: coordinated figures at least 5x smaller than the control's
ARRIVAL_DELAY_LIMIT_S = 0.05  # issue 7: on its path, perfect network: arrival on time
PACE_LIMIT = 0.005            # issue 7: |gamma_dot - 1| after convergence (the settle time) to the plan's end
MISMATCH_PACE_LIMIT = 0.01    # the same with the vehicle's model of itself 30 % off
OFFSET_DELAY_MIN_S = 0.03     # Fig. 5: the offset vehicle makes everybody arrive later than the control
OFFSET_SLOWDOWN_MIN = 0.02    # ... and every target slows down more than in the control


# The console logs of the flights so far, newest last. A flight's console goes to a file, not to
# this test's output, so that a failure is the first thing a reader of the (truncated) ctest
# output sees; check() prints the newest consoles' tails after it.
CONSOLES = []
CONSOLE_TAIL_LINES = 20


def fly(args, mission, name, expect_rc=(0,), on_running=None, extra=()):
    out = os.path.join(args.work, name)
    shutil.rmtree(out, ignore_errors=True)  # no stale states.csv / pids.txt from an earlier run
    cmd = [os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
           "--domain", str(args.domain), "--wall-timeout", str(WALL_TIMEOUT_S), *extra]
    console = out + ".console.log"
    print("+", " ".join(cmd), ">", console, flush=True)
    CONSOLES.append(console)
    with open(console, "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    try:
        if on_running:
            on_running(out, proc)
        rc = proc.wait(timeout=WALL_TIMEOUT_S + 60)
    except BaseException:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        raise
    with open(console, errors="replace") as f:
        overall = [line.strip() for line in f if line.lstrip().startswith(("overall:", "mission "))]
    print(f"  {name}: exit {rc}; " + ("; ".join(overall) or "no verdict"), flush=True)
    check(rc in expect_rc, f"run_mission.sh exited {rc}, expected {expect_rc}")
    with open(os.path.join(out, "summary.json")) as f:
        return out, json.load(f)


def wait_for_run_id(out, proc, timeout=60):
    """The run identity the launcher of `out` chose (RUNDIR/run_id, written before any process
    starts), once it is there."""
    path = os.path.join(out, "run_id")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(path):
            with open(path) as f:
                text = f.read().strip()
            if text:
                return text
        check(proc.poll() is None, f"the launcher of {out} ended before it wrote run_id")
        time.sleep(0.02)
    check(False, f"no {path} within {timeout} s")


def check(condition, message, code=1):
    """Exit `code` (printing why, then the newest flights' console tails) unless `condition`."""
    if not condition:
        print("FAIL:", message, flush=True)
        for console in CONSOLES[-2:]:  # what went wrong in the newest flights: warnings, errors, verdicts
            try:
                with open(console, errors="replace") as f:
                    lines = f.read().splitlines()
            except OSError:
                continue
            worse = [line for line in lines if "[warning]" in line or "[error]" in line or "FAIL" in line]
            tail = worse[-CONSOLE_TAIL_LINES:] + [line for line in lines[-8:] if line not in worse]
            print(f"--- {console} (its warnings and errors, and its last lines):\n  " + "\n  ".join(tail),
                  flush=True)
        sys.exit(code)


def check_flew_well(summary, vehicles, path_limit=PATH_ERROR_LIMIT_M):
    v = summary["verdicts"]
    check(summary["completed"], "the run did not complete")
    check(v["all_arrived"], "not every vehicle arrived")
    check(v["separation_ok"], f"separation violated: {summary['min_inter_vehicle_distance']}")
    flown = [x for x in summary["vehicles"] if not x["lost"]]
    check(len(flown) == vehicles, f"expected {vehicles} vehicles flying, got {len(flown)}")
    for x in flown:
        e = x["max_path_error_after_settle"]
        print(f"vehicle {x['id']}: max path-following error after settle {e:.3f} m, arrival {x['arrival_time']}")
        check(e < path_limit, f"vehicle {x['id']}: path-following error {e:.3f} m >= {path_limit} m")


def variant(args, mission, name, append="", remove=(), replace=()):
    """A copy of `mission` in the work folder named `name`: `plan:` made absolute, the strings in
    `remove` taken out and the (old, new) pairs of `replace` replaced (each must be there),
    `append` (top-level YAML sections) added."""
    with open(mission) as f:
        text = f.read()
    for r in remove:
        check(r in text, f"{mission}: cannot make the {name} variant, no {r!r}")
        text = text.replace(r, "")
    for old, new in replace:
        check(old in text, f"{mission}: cannot make the {name} variant, no {old!r}")
        text = text.replace(old, new)
    lines = []
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("plan:"):
            plan = stripped[len("plan:"):].split("#")[0].strip()
            line = line[:line.index("plan:")] + "plan: " + os.path.abspath(os.path.join(os.path.dirname(mission), plan))
        lines.append(line)
    path = os.path.join(args.work, name + ".yaml")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n" + append)
    return path


def fly_control(args, mission, name, **kwargs):
    """The same mission with coordination off: every target keeps its own pace."""
    return fly(args, variant(args, mission, name + "_control", append="coordination: {enabled: false}\n"),
               name + "_control", **kwargs)


def check_coordinated(summary, control=None):
    """The fleet is in step at the end, from the true states: the progress error (Eq. 26 on each
    vehicle's planning time along its path) and the arrival spread; with a control run
    (coordination off) both must be at least CONTROL_RATIO times smaller than the control's."""
    e, spread, e_gamma = summary["final_progress_error"], summary["arrival_spread"], summary["final_coordination_error"]
    print(f"progress error (true states) max {summary['max_progress_error']:.4f}, final {e:.4f}; "
          f"coordination error (gamma) final {e_gamma:.4f}; arrival spread {spread}")
    check(e < COORDINATION_ERROR_LIMIT, f"final progress error {e} >= {COORDINATION_ERROR_LIMIT}")
    check(e_gamma < COORDINATION_ERROR_LIMIT, f"final coordination error {e_gamma} >= {COORDINATION_ERROR_LIMIT}")
    check(spread is not None and spread < ARRIVAL_SPREAD_LIMIT_S, f"arrival spread {spread} s")
    if control is None:
        return
    ce, cspread = control["final_progress_error"], control["arrival_spread"]
    print(f"control (coordination off): progress error final {ce:.4f}, arrival spread {cspread}")
    check(cspread is not None, "control run: not every vehicle arrived")
    check(ce >= CONTROL_RATIO * e, f"progress error {e:.4f} not {CONTROL_RATIO}x below the control's {ce:.4f}")
    check(cspread >= CONTROL_RATIO * spread, f"arrival spread {spread:.4f} not {CONTROL_RATIO}x below the control's {cspread:.4f}")


def gamma_dots(out, since, until):
    """gamma_dot per vehicle from guidance.csv over mission time [since, until]."""
    series = {}
    with open(os.path.join(out, "guidance.csv")) as f:
        for row in csv.DictReader(f):
            series.setdefault(row["id"], [])
            series[row["id"]].append((float(row["t"]), float(row["gamma_dot"])))
    return {i: [g for t, g in rows if since <= t <= until] for i, rows in series.items()}


def check_slowed_by_offset(summary, control, out, control_out):
    """Fig. 5: the vehicle off its path makes every target wait, so everybody arrives later and
    every target slows more than in the control run without the offset."""
    start = summary["mission_start"]
    for x, c in zip(summary["vehicles"], control["vehicles"]):
        d, dc = x["arrival_delay"], c["arrival_delay"]
        print(f"vehicle {x['id']}: arrival delay {d:+.3f} s with the offset, {dc:+.3f} s without: "
              f"{d - dc:+.3f} s caused by the offset (the article: about 0.4 s)")
        check(d is not None and dc is not None and d - dc > OFFSET_DELAY_MIN_S,
              f"vehicle {x['id']}: the offset did not delay it: {d} vs {dc}")
    slow, slow_c = gamma_dots(out, start, start + 1e9), gamma_dots(control_out, start, start + 1e9)
    for i in sorted(slow):
        m, mc = min(slow[i]), min(slow_c[i])
        print(f"vehicle {i}: min gamma_dot {m:.4f} with the offset, {mc:.4f} without")
        check(m < mc - OFFSET_SLOWDOWN_MIN, f"vehicle {i}: its target did not slow down more than the control's")
    return {x["id"]: x["arrival_delay"] - c["arrival_delay"] for x, c in zip(summary["vehicles"], control["vehicles"])}


def check_on_time(summary, out, pace_limit, path_limit):
    """On its path with a perfect network the fleet keeps the planned pace: every vehicle
    arrives on time (true states) and every gamma_dot stays within pace_limit of 1 from the
    settle time to the plan's end."""
    start, settle = summary["mission_start"], summary["settle_time"]
    end = start + max(x["planned_duration"] for x in summary["vehicles"])
    for x in summary["vehicles"]:
        d = x["arrival_delay"]
        print(f"vehicle {x['id']}: arrival delay {d} s (gamma: {x['gamma_arrival_delay']} s), "
              f"path error after settle {x['max_path_error_after_settle']:.3f} m")
        check(d is not None and abs(d) <= ARRIVAL_DELAY_LIMIT_S, f"vehicle {x['id']}: arrival delay {d} s")
        check(x["max_path_error_after_settle"] <= path_limit,
              f"vehicle {x['id']}: path error {x['max_path_error_after_settle']:.3f} m > {path_limit} m")
    for i, g in sorted(gamma_dots(out, start + settle, end).items()):
        worst = max(abs(v - 1.0) for v in g)
        print(f"vehicle {i}: gamma_dot in [{min(g):.4f}, {max(g):.4f}] from {settle} s to the plan's end")
        check(worst <= pace_limit, f"vehicle {i}: |gamma_dot - 1| = {worst:.4f} > {pace_limit}")


def case_coordination(args, name):
    """Coordination against its control: the same mission with coordination off."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", f"coord_{name}.yaml")
    out, summary = fly(args, mission, f"coord_{name}")
    check_flew_well(summary, vehicles=3)
    _, control = fly_control(args, mission, f"coord_{name}")
    check_coordinated(summary, control)
    return out, summary


def case_offset(args):
    """Fig. 5 on the given plan: vehicle 3 spawned 4 m behind; against the run without the offset."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "coord_offset.yaml")
    out, summary = fly(args, mission, "coord_offset")
    check_flew_well(summary, vehicles=3)
    check_coordinated(summary)
    control_out, control = fly(args, variant(args, mission, "coord_offset_none", remove=[", initial_position: [-4, 12, 2]"]),
                               "coord_offset_none")
    check_slowed_by_offset(summary, control, out, control_out)


def case_switching(args):
    """Switching graphs, each disconnected, with a connected union (Eq. 23); the measured mu from
    the deliveries the vehicles used, beside the configured one."""
    out, summary = case_coordination(args, "switching")
    net = summary["network"]
    print(f"PE-like connectivity (Eq. 23) over T = {net['pe_window_T']:.3f} s: configured mu {net['pe_mu']:.4f}, "
          f"measured mu {net['measured_mu']} (from the deliveries the vehicles used)")
    check(net["pe_mu"] > 0.0, "the configured switching network is not PE-like connected")
    check(net["measured_mu"] is not None and net["measured_mu"] > 0.0, f"measured mu {net['measured_mu']}")
    # Disconnected at every instant: at no tick did the links used join all three vehicles.
    edges_at = {}
    with open(os.path.join(out, "guidance.csv")) as f:
        for row in csv.DictReader(f):
            if float(row["t"]) < summary["mission_start"]:
                continue
            for j in filter(None, row["neighbours"].split(";")):
                edges_at.setdefault(row["t"], set()).add(tuple(sorted((int(row["id"]), int(j)))))
    connected = [t for t, edges in edges_at.items() if len(edges) >= 2]  # 3 vehicles: 2 distinct links span them
    check(edges_at, "no vehicle used any neighbour")
    check(not connected, f"the graph used was connected at {len(connected)} ticks, e.g. t = {sorted(connected)[:3]}")
    print(f"links used at {len(edges_at)} ticks, never more than one at a time")


def case_table1(args):
    """The planner solves the article's Table I mission, and the fleet flies it at the planned
    pace: noise and sensor delay on, every vehicle on its path, perfect network."""
    out, summary = fly(args, os.path.join(args.root, "config", "table1_transition.yaml"), "table1")
    with open(os.path.join(out, "plan.json")) as f:
        plan = json.load(f)
    print(f"plan: {plan['status']} in {plan['solve_time_s']:.3f} s, min separation {plan['min_separation']:.3f} m")
    check(plan["status"] in ("optimal", "feasible"), f"plan status {plan['status']}: {plan['message']}")
    check(plan["min_separation"] >= 2.0 - 1e-9, f"plan separation {plan['min_separation']} < E_d")
    check_flew_well(summary, vehicles=3, path_limit=TABLE1_PATH_ERROR_LIMIT_M)
    check_on_time(summary, out, PACE_LIMIT, TABLE1_PATH_ERROR_LIMIT_M)


# The vehicle's belief of its own airframe 30 % off the simulated one, both ways (mass, thrust
# coefficient, drag of the default airframe: 1.5 kg, 8.5e-6 N/(rad/s)^2, [0.1, 0.1, 0.15] N s/m).
MODEL_MISMATCHES = {
    "low": "vehicle_model: {mass: 1.05, thrust_coefficient: 5.95e-6, linear_drag: [0.07, 0.07, 0.105]}\n",
    "high": "vehicle_model: {mass: 1.95, thrust_coefficient: 1.105e-5, linear_drag: [0.13, 0.13, 0.195]}\n",
}


def case_model_mismatch(args):
    """Table I flown by vehicles whose model of themselves is 30 % too low, then 30 % too high:
    the integral action and the mass it finds keep them on time and on their paths."""
    mission = os.path.join(args.root, "config", "table1_transition.yaml")
    for name, model in MODEL_MISMATCHES.items():
        out, summary = fly(args, variant(args, mission, f"mismatch_{name}", append=model), f"mismatch_{name}")
        print(f"model 30 % {name}:")
        check_flew_well(summary, vehicles=3, path_limit=TABLE1_PATH_ERROR_LIMIT_M)
        check_on_time(summary, out, MISMATCH_PACE_LIMIT, TABLE1_PATH_ERROR_LIMIT_M)


def case_fig5(args):
    """Fig. 5: UAV 3 spawned 6 m from its path; everybody waits, against the run without the
    offset (the delay UAV 3 causes); all-to-all against line (Fig. 5d)."""
    mission = os.path.join(args.root, "config", "fig5_coordination.yaml")
    out_all, summary_all = fly(args, mission, "fig5_all_to_all")
    out_none, summary_none = fly(args, variant(args, mission, "fig5_no_offset",
                                               remove=["initial_position: [3, -5, 1]"]), "fig5_no_offset")
    with open(mission) as f:
        check("topology: all_to_all" in f.read(), "fig5_coordination.yaml has no all_to_all topology to vary")
    line_mission = variant(args, mission, "fig5_line", append="")
    with open(line_mission) as f:
        text = f.read().replace("topology: all_to_all", "topology: line").replace("name: fig5_coordination",
                                                                                "name: fig5_coordination_line")
    with open(line_mission, "w") as f:
        f.write(text)
    out_line, summary_line = fly(args, line_mission, "fig5_line")
    for summary in (summary_all, summary_line):
        check_flew_well(summary, vehicles=3)
        check_coordinated(summary)
    caused = check_slowed_by_offset(summary_all, summary_none, out_all, out_none)
    with open(os.path.join(args.work, "fig5_delay.json"), "w") as f:
        json.dump({"arrival_delay_with_offset": {x["id"]: x["arrival_delay"] for x in summary_all["vehicles"]},
                   "arrival_delay_without_offset": {x["id"]: x["arrival_delay"] for x in summary_none["vehicles"]},
                   "caused_by_the_offset": caused, "article": 0.4}, f, indent=2)
    # Fig. 5d: the line topology coordinates worse than all-to-all.
    e_all, e_line = summary_all["max_coordination_error"], summary_line["max_coordination_error"]
    print(f"max coordination error: all-to-all {e_all:.4f}, line {e_line:.4f}")
    check(e_line > e_all, "the line topology did not coordinate worse than all-to-all")
    subprocess.run(["/usr/bin/python3", os.path.join(args.root, "scripts", "compare_coordination.py"),
                    f"{out_none}=no-offset", f"{out_all}=all-to-all", f"{out_line}=line",
                    "--out", os.path.join(args.work, "fig5d.png")], check=True)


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
        # Each must be acknowledged by every vehicle of the mission (--mission), else it exits 3.
        tools = []
        for fault, at in FAULTS:
            cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), *fault, "--at", str(at), "--mission", mission]
            print("+", " ".join(cmd), flush=True)
            tools.append(subprocess.Popen(cmd, env=env))
        for tool in tools:
            check(tool.wait(timeout=120) == 0, f"inject_fault.sh exited {tool.returncode}")
        # A fleet list with a vehicle 4 that does not fly: the tool names it and exits 3.
        ghost = variant(args, mission, "inject_faults_ghost",
                        replace=(("start_delay: 1.5}\n", "start_delay: 1.5}\n"
                                  "  - {id: 4, start: {position: [0, 18, 2]}, goal: {position: [30, 40, 6], speed: 2}}\n"),))
        run_id = wait_for_run_id(out, proc)  # another mission file: its run by identity
        # At the next tick: vehicles 1-3 acknowledge at once, and vehicle 4 never.
        cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), "loss", "0.0", "--mission", ghost,
               "--ack-timeout", "3", "--run", run_id]
        print("+", " ".join(cmd), flush=True)
        tool = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        print(tool.stdout + tool.stderr)
        check(tool.returncode == 3, f"inject_fault.sh exited {tool.returncode} with vehicle 4 missing, expected 3")
        check("not acknowledged" in tool.stdout + tool.stderr and "vehicles 4" in tool.stdout + tool.stderr,
              "the tool did not name vehicle 4 as not acknowledging")

    out, summary = fly(args, mission, "inject_faults", on_running=inject)
    with open(os.path.join(out, "events.csv")) as f:
        applied = [e for e in csv.DictReader(f) if e["event"] == "fault_applied"]
    for e in applied:
        print(f"  {e['t']:>7} {e['source']:<9} {e['detail']}")
    check(len(applied) == 3 * (len(FAULTS) + 1), f"{len(applied)} fault_applied events, expected {3 * (len(FAULTS) + 1)}")
    for (fault, at), source in [(f, s) for f in FAULTS for s in ("vehicle1", "vehicle2", "vehicle3")]:
        times = [float(e["t"]) for e in applied if e["source"] == source and fault[0] in e["detail"]]
        check(times and min(times) >= at - 1e-6, f"{source}: {fault} applied at {times}, due at {at}")
    check_flew_well(summary, vehicles=3)
    # The control: coordination off (no links, so no faults to inject either).
    _, control = fly_control(args, mission, "inject_faults")
    check_coordinated(summary, control)


HOLD_SPEED_LIMIT = 0.5         # issue 8: a vehicle held on its autopilot's failsafe comes to rest [m/s]
HOLD_DRIFT_LIMIT_M = 1.0       # ... near where its commands went stale (it brakes from ~1.2 m/s)
PATH_LIMIT_REALTIME_M = 5.0    # issue 8: never a vehicle leaving its path by more than 5 m


def case_realtime_overrun(args):
    """Realtime: vehicle 2's tick handler stalls 0.5 s (an overloaded machine). The simulator
    sees its commands go stale past the budget, reports an overrun and holds it on the
    autopilot's failsafe; the vehicle reports acting on an old tick; then it flies on."""
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    out = os.path.join(args.work, "realtime_overrun")
    shutil.rmtree(out, ignore_errors=True)
    cmd = [os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot", "--realtime",
           "--domain", str(args.domain), "--wall-timeout", str(WALL_TIMEOUT_S), "--stall", "2", "5.0", "0.5"]
    print("+", " ".join(cmd), flush=True)
    rc = subprocess.run(cmd, timeout=WALL_TIMEOUT_S + 60).returncode
    check(rc == 0, f"run_mission.sh exited {rc}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "sim_stats.json")) as f:
        stats = json.load(f)
    with open(os.path.join(out, "events.csv")) as f:
        events = list(csv.DictReader(f))
    for e in events:
        if "overrun" in e["event"]:
            print(f"  {e['t']:>7} {e['source']:<9} {e['event']:<14} {e['detail']}")
    held = [e for e in events if e["source"] == "sim" and e["event"] == "overrun" and e["detail"].startswith("vehicle 2:")]
    ended = [e for e in events if e["source"] == "sim" and e["event"] == "overrun_ended" and e["detail"].startswith("vehicle 2:")]
    own = [e for e in events if e["source"] == "vehicle2" and e["event"] == "overrun"]
    check(held and ended, "the simulator reported no overrun of vehicle 2 (or it never ended)")
    check(own, "vehicle 2 did not report acting on an old tick")
    t0, t1 = float(held[0]["t"]), float(ended[0]["t"])
    with open(os.path.join(out, "states.csv")) as f:
        track = [(float(r["t"]), float(r["px"]), float(r["py"]), float(r["pz"]),
                  (float(r["vx"]) ** 2 + float(r["vy"]) ** 2 + float(r["vz"]) ** 2) ** 0.5)
                 for r in csv.DictReader(f) if r["id"] == "2" and t0 <= float(r["t"]) <= t1]
    check(track, "no states of vehicle 2 while it was held")
    drift = max(((x - track[0][1]) ** 2 + (y - track[0][2]) ** 2 + (z - track[0][3]) ** 2) ** 0.5
                for _, x, y, z, _ in track)
    speed = track[-1][4]
    print(f"vehicle 2 held from {t0:.2f} s to {t1:.2f} s: speed {track[0][4]:.2f} -> {speed:.2f} m/s, drift {drift:.3f} m; "
          f"command age {stats['command_age']}; overruns {stats['overruns_by_vehicle']}, late ticks {stats['late_ticks']}")
    # Flown on its stale command instead, it keeps its speed (1.2 m/s here) and drifts 0.6 m.
    check(speed < HOLD_SPEED_LIMIT, f"vehicle 2 still at {speed:.2f} m/s at the end of its hold")
    check(drift < HOLD_DRIFT_LIMIT_M, f"vehicle 2 drifted {drift:.3f} m while held on the failsafe")
    check(stats["overruns_by_vehicle"]["2"] >= 1 and stats["command_age"]["max"] >= 0.4, f"sim_stats.json: {stats}")
    check(summary["completed"] and not summary["vehicles_lost"], "the run did not complete with every vehicle")
    for x in summary["vehicles"]:
        check(x["max_path_error"] < PATH_LIMIT_REALTIME_M, f"vehicle {x['id']}: path error {x['max_path_error']} m")


def case_lockstep_loss(args):
    """Packets lost on the best-effort lockstep topics (a tick, and every vehicle's answer to
    another, twice each): the simulator writes the tick again, the vehicles answer with the
    commands they had computed, and the run is byte for byte the run without losses."""
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    clean, _ = fly(args, mission, "lockstep_loss_control")
    lossy, summary = fly(args, mission, "lockstep_loss", extra=["--drop-tick", "0", "--drop-tick", "350",
                                                                "--drop-command", "3", "--drop-command", "700"])
    with open(os.path.join(lossy, "sim_stats.json")) as f:
        stats = json.load(f)
    check(stats["resent_ticks"] >= 4, f"resent_ticks = {stats['resent_ticks']}, expected >= 4 (4 losses)")
    check(summary["vehicles_lost"] == [], f"vehicles lost: {summary['vehicles_lost']}")
    same = filecmp.cmp(os.path.join(clean, "states.csv"), os.path.join(lossy, "states.csv"), shallow=False)
    check(same, "states.csv differs from the run without losses")
    print(f"4 losses, {stats['resent_ticks']} ticks written again, states.csv byte-identical to the control")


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
    # Vehicle 3 set off 1.5 s late: the survivors arrive together only by coordinating (without it
    # vehicle 3 arrives 1.5 s after vehicle 1, far above the limits checked here).
    check_coordinated(summary)


def case_all_lost(args):
    """Every vehicle's process killed mid-mission (lockstep): the simulator says the fleet is lost
    and ends the run within a vehicle_timeout or two, instead of advancing one vehicle_timeout
    per tick for the rest of the mission; the recorder still writes its summary (not completed);
    run_mission.sh exits 3 and leaves no process."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "kill_vehicle.yaml")
    killed = {}

    def kill_all(out, proc):
        check(wait_for_run_start(out, proc), "the run did not start")
        deadline = time.time() + WALL_TIMEOUT_S
        while time.time() < deadline and proc.poll() is None and last_time(os.path.join(out, "states.csv")) < 3.0:
            time.sleep(0.02)
        pids = read_pids(out)
        for name in ("vehicle1", "vehicle2", "vehicle3"):
            os.kill(pids[name], signal.SIGKILL)
        killed["at"] = time.time()
        print("killed every vehicle", flush=True)

    out, summary = fly(args, mission, "all_lost", expect_rc=(1, 3), on_running=kill_all)
    ended_after = time.time() - killed["at"]
    print(f"the run ended {ended_after:.1f} s after the kill")
    # vehicle_timeout 1.5 s declares them lost, then the run ends; the rest is the shutdown.
    check(ended_after < 20.0, f"the run took {ended_after:.1f} s to end after the fleet was lost")
    with open(os.path.join(out, "events.csv")) as f:
        events = list(csv.DictReader(f))
    check(any(e["event"] == "fleet_lost" and e["source"] == "sim" for e in events), "no fleet_lost event")
    check(sorted(x["id"] for x in summary["vehicles_lost"]) == [1, 2, 3], f"vehicles_lost: {summary['vehicles_lost']}")
    check(summary["verdicts"]["completed"] is False, "the summary says the run completed")
    check(not any(pid_alive(p) for p in read_pids(out).values()), "a process outlived run_mission.sh")


def pid_alive(pid):
    """The process runs (a zombie — exited, not yet reaped by its parent — does not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def case_discovery_server(args):
    """run_mission.sh --discovery-server: every process a client of a Fast DDS Discovery Server
    the script starts; the mission flies as with simple discovery (byte-identical states.csv,
    lockstep) and the server is gone at the end."""
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    out, summary = fly(args, mission, "discovery_server", extra=["--discovery-server"])
    check_flew_well(summary, vehicles=3)
    with open(os.path.join(out, "logs", "discovery_server.log")) as f:
        check("Server is running" in f.read(), "the discovery server log does not say it ran")
    with open(os.path.join(out, "pids.txt")) as f:
        pids = dict(line.split() for line in f if line.strip())
    check("discovery_server" in pids, "pids.txt names no discovery server")
    check(not pid_alive(int(pids["discovery_server"])), "the discovery server still runs after the mission")
    reference, _ = fly(args, mission, "discovery_server_simple")
    check(filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(reference, "states.csv"), shallow=False),
          "states.csv differs between the Discovery Server and simple discovery")
    print("flew through the discovery server, which stopped with the run; states.csv as with simple discovery")


LARGE_FLEET = 20   # vehicles: from launch.DISCOVERY_SERVER_FROM on the launcher picks the Discovery Server


def case_large_fleet(args):
    """A fleet large enough that the launcher discovers through a Discovery Server by itself, with a
    participant id per process: it starts, and a tool that joins it while it flies (inject_fault.sh,
    given only the domain and the mission) finds it through the server, and every vehicle applies
    the fault. The control, with --simple-discovery and the same fault: states.csv byte-identical."""
    sys.path.insert(0, os.path.join(args.root, "tests", "bench"))
    from lockstep_rtf import make_mission  # noqa: E402  (N copies of the given plan, 6 m apart)
    directory = os.path.join(args.work, "large_fleet_mission")
    os.makedirs(directory, exist_ok=True)
    mission = make_mission(directory, LARGE_FLEET, 20, True, pace=2)
    env = dict(os.environ, FLEET_DOMAIN=str(args.domain))
    env.pop("ROS_DISCOVERY_SERVER", None)
    fault_at = 10.0

    def inject(out, proc):
        wait_for_run_id(out, proc)
        cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), "loss", "0.2", "--at", str(fault_at),
               "--mission", mission]
        print("+", " ".join(cmd), flush=True)
        tool = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        print(tool.stdout + tool.stderr)
        check(tool.returncode == 0, f"inject_fault.sh exited {tool.returncode}: not every vehicle acknowledged")

    runs = {}
    for name, extra in (("large_fleet", []), ("large_fleet_simple", ["--simple-discovery"])):
        out, summary = fly(args, mission, name, on_running=inject, extra=extra)
        check_flew_well(summary, vehicles=LARGE_FLEET)
        with open(out + ".console.log") as f:
            chose = "discovery through a Discovery Server" in f.read()
        with open(os.path.join(out, "pids.txt")) as f:
            served = "discovery_server" in dict(line.split() for line in f if line.strip())
        check(chose == served == (not extra), f"{name}: the launcher chose the Discovery Server: {chose}, "
              f"started it: {served}")
        with open(os.path.join(out, "events.csv")) as f:
            applied = {e["source"] for e in csv.DictReader(f) if e["event"] == "fault_applied"}
        check(len(applied) == LARGE_FLEET, f"{name}: {len(applied)} vehicles applied the fault, expected {LARGE_FLEET}")
        runs[name] = out
    check(filecmp.cmp(os.path.join(runs["large_fleet"], "states.csv"),
                      os.path.join(runs["large_fleet_simple"], "states.csv"), shallow=False),
          "states.csv differs between the Discovery Server and simple discovery")
    print(f"{LARGE_FLEET} vehicles: the launcher chose the Discovery Server, the fault tool found the run through it, "
          "every vehicle applied the fault; states.csv as with simple discovery")


def case_shm_profile(args):
    """run_mission.sh --dds-profile shm (shared memory and data-sharing on the lockstep topics):
    the mission flies, byte-identical to the default UDP profile (lockstep)."""
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    out, summary = fly(args, mission, "shm_profile", extra=["--dds-profile", "shm"])
    check_flew_well(summary, vehicles=3)
    reference, _ = fly(args, mission, "shm_profile_udp")
    check(filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(reference, "states.csv"), shallow=False),
          "states.csv differs between the shm and the default profile")
    print("shm profile: flew, states.csv byte-identical to the default (UDP) profile")


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def obstacle_clearances(out):
    """Per vehicle id, the smallest clearance to any obstacle's surface over the run, from the true
    states (states.csv) against the true obstacles (obstacles.csv) at the same t — computed here,
    independently of the recorder's summary."""
    obstacles = {}
    for r in read_rows(os.path.join(out, "obstacles.csv")):
        obstacles.setdefault(round(float(r["t"]), 6), []).append(
            (float(r["px"]), float(r["py"]), float(r["pz"]), float(r["radius"])))
    check(obstacles, f"{out}: obstacles.csv has no rows")
    best = {}
    for r in read_rows(os.path.join(out, "states.csv")):
        at = obstacles.get(round(float(r["t"]), 6))
        if not at:
            continue
        p = (float(r["px"]), float(r["py"]), float(r["pz"]))
        for (x, y, z, radius) in at:
            d = ((p[0] - x) ** 2 + (p[1] - y) ** 2 + (p[2] - z) ** 2) ** 0.5 - radius
            vid = int(r["id"])
            best[vid] = min(best.get(vid, float("inf")), d)
    return best


def events(out, name=None):
    rows = read_rows(os.path.join(out, "events.csv"))
    return [r for r in rows if name is None or r["event"] == name]


def fly_avoidance_control(args, mission, name):
    """The same mission with collision avoidance off: it shows the collision that was avoided."""
    return fly(args, variant(args, mission, name + "_control",
                             replace=(("\navoidance:\n", "\navoidance:\n  enabled: false\n"),)), name + "_control")


def check_obstacle_avoided(out, control_out, vehicle, d_safe):
    clear, control = obstacle_clearances(out), obstacle_clearances(control_out)
    print("obstacle clearance with avoidance:", {k: round(v, 3) for k, v in sorted(clear.items())},
          "without:", {k: round(v, 3) for k, v in sorted(control.items())})
    check(control[vehicle] < d_safe, f"control run: vehicle {vehicle} kept {control[vehicle]:.3f} m from the "
                                     f"obstacle without avoidance, so the case shows no collision course")
    for vid, c in clear.items():
        check(c > d_safe, f"vehicle {vid}: clearance {c:.3f} m to an obstacle, not more than d_safe = {d_safe} m")


def case_fig9(args):
    mission = os.path.join(args.root, "config", "fig9_moving_obstacle.yaml")
    out, summary = fly(args, mission, "fig9")
    control_out, _ = fly_avoidance_control(args, mission, "fig9")
    check_obstacle_avoided(out, control_out, vehicle=2, d_safe=1.0)
    started = events(out, "avoidance_started")
    print("avoidance_started:", [(e["t"], e["source"], e["detail"][:80]) for e in started])
    # Obstacles 2 (crosses UAV 1's lane t_sep after it) and 3 (out of range) are no threat.
    for e in events(out):
        if e["event"].startswith("avoidance") or e["event"].startswith("replan"):
            check(not e["detail"].startswith(("obstacle 2", "obstacle 3")),
                  f"an obstacle that is never a threat triggered {e['event']}: {e['detail'][:100]}")
    check(any(e["source"] == "vehicle2" and "speed_adjustment asked by vehicle 2" in e["detail"] for e in started),
          "vehicle 2 did not ask for a speed adjustment")
    check(not events(out, "replan"), "a vehicle replanned: the moving obstacle should be avoided by speed adjustment")
    adopted = {e["source"] for e in events(out, "pace_adopted")}
    check({"vehicle1", "vehicle3"} <= adopted, f"the request did not reach every vehicle: adopted by {adopted}")
    # Every vehicle flew the changed pace (guidance.csv), and the fleet stayed coordinated.
    top = {}
    for r in read_rows(os.path.join(out, "guidance.csv")):
        top[r["id"]] = max(top.get(r["id"], 0.0), float(r["gamma_dot_d"]))
    print("max gamma_dot_d per vehicle:", top)
    check(all(v > 1.05 for v in top.values()) and len(top) == 3, f"gamma_dot_d did not change everywhere: {top}")
    check(summary["verdicts"]["separation_ok"], "inter-vehicle separation violated during the manoeuvre")
    check(summary["max_coordination_error"] < 0.1,
          f"coordination error {summary['max_coordination_error']} during the speed adjustment")
    check(summary["final_coordination_error"] < COORDINATION_ERROR_LIMIT, "final coordination error too large")


def case_fig9_loss(args):
    """Fig. 9 under 30 % coordination loss, vehicle 3 hearing vehicle 2 only through vehicle 1
    (edges 1-2, 1-3): the request is relayed and reaches everybody in time."""
    mission = variant(args, os.path.join(args.root, "config", "fig9_moving_obstacle.yaml"), "fig9_loss",
                      replace=(("network: {topology: all_to_all, loss: 0.0, delay_ticks: 0, seed: 1}",
                                "network: {topology: {edges: [[1, 2], [1, 3]]}, loss: 0.3, delay_ticks: 0, seed: 7}"),))
    out, summary = fly(args, mission, "fig9_loss")
    clear = obstacle_clearances(out)
    print("obstacle clearance:", {k: round(v, 3) for k, v in sorted(clear.items())})
    for vid, c in clear.items():
        check(c > 1.0, f"vehicle {vid}: clearance {c:.3f} m, not more than d_safe")
    asked = [float(e["t"]) for e in events(out, "avoidance_started") if "speed_adjustment asked by vehicle 2" in e["detail"]]
    check(asked, "vehicle 2 did not ask for a speed adjustment")
    adopted = {e["source"]: float(e["t"]) for e in reversed(events(out, "pace_adopted"))}
    print(f"asked at {asked[0]:.2f} s; adopted: {adopted}")
    check({"vehicle1", "vehicle3"} <= set(adopted), f"the request did not reach every vehicle: {adopted}")
    late = max(adopted[v] for v in ("vehicle1", "vehicle3")) - asked[0]
    check(late < 0.5, f"the request took {late:.2f} s to reach every vehicle")
    check(not events(out, "replan"), "a vehicle replanned")
    check(summary["verdicts"]["separation_ok"], "inter-vehicle separation violated")
    check(summary["final_coordination_error"] < COORDINATION_ERROR_LIMIT, "final coordination error too large")


def case_fig10_hold(args):
    """Fig. 10 with a detour bound too small to clear the obstacle (0.5 m, with or without the
    others' plans): no detour exists, so UAV 3's last-resort layer stops the fleet on its paths
    before the obstacle — the safe state — and keeps looking for a way on. Nobody reaches the
    obstacle, the fleet stays separated, and the run reports that it did not arrive (exit 1)."""
    mission = variant(args, os.path.join(args.root, "config", "fig10_static_obstacle.yaml"), "fig10_hold",
                      replace=(("max_deviation: {position: 1.8,", "max_deviation: {position: 0.5, position_with_plans: 0.5,"),))
    out, summary = fly(args, mission, "fig10_hold", expect_rc=(1,))
    check(events(out, "replan_failed"), "the detour was expected to be refused")
    held = [e for e in events(out, "avoidance_stop") if e["source"] == "vehicle3"]
    check(held, "vehicle 3 did not stop the fleet")
    adopted = {e["source"] for e in events(out, "pace_adopted")}
    check({"vehicle1", "vehicle2"} <= adopted, f"the stop did not reach every vehicle: {adopted}")
    clear = obstacle_clearances(out)
    print("obstacle clearance:", {k: round(v, 3) for k, v in sorted(clear.items())})
    for vid, c in clear.items():
        check(c > 1.0, f"vehicle {vid}: clearance {c:.3f} m, not more than d_safe")
    check(summary["verdicts"]["separation_ok"], "inter-vehicle separation violated while holding")
    check(not summary["verdicts"]["all_arrived"], "the fleet arrived: it did not hold")


def case_fig10(args):
    mission = os.path.join(args.root, "config", "fig10_static_obstacle.yaml")
    out, summary = fly(args, mission, "fig10")
    control_out, control = fly_avoidance_control(args, mission, "fig10")
    check_obstacle_avoided(out, control_out, vehicle=3, d_safe=1.0)
    replans = events(out, "replan")
    print("replan:", [(e["t"], e["source"], e["detail"][:120]) for e in replans])
    check([e["source"] for e in replans] == ["vehicle3"], f"expected one replan, by vehicle 3: {replans}")
    replan_files = sorted(f for f in os.listdir(out) if f.startswith("plan_") and f.endswith(".json"))
    check(len(replan_files) == 1, f"expected one plan_<tick>.json for the replan, got {replan_files}")
    check(not events(out, "pace_adopted"), "a speed adjustment for a static obstacle")
    check(summary["verdicts"]["separation_ok"], "inter-vehicle separation violated")
    check(summary["final_coordination_error"] < COORDINATION_ERROR_LIMIT, "final coordination error too large")
    spread, cspread = summary["arrival_spread"], control["arrival_spread"]
    print(f"arrival spread {spread} s (control without avoidance {cspread} s)")
    check(spread is not None and spread < ARRIVAL_SPREAD_LIMIT_S, f"arrival spread {spread} s: not on schedule")
    # The detour is computed on a worker thread; lockstep applies it at its stated tick, so a
    # second run of the seed is the same, byte for byte, detour included.
    again, _ = fly(args, mission, "fig10_again")
    check(filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(again, "states.csv"), shallow=False),
          "two lockstep runs of fig10 gave different states.csv")
    check(filecmp.cmp(os.path.join(out, replan_files[0]), os.path.join(again, replan_files[0]), shallow=False),
          "two lockstep runs of fig10 replanned differently")
    print(f"fig10 flown twice: states.csv and {replan_files[0]} byte-identical")


def road_figures(out, footprint_width, lanes):
    """From the true states (states.csv), each vehicle's virtual time (guidance.csv) and the flown
    plan (plan.json): per lane-adjacent pair the min footprint overlap (footprint_width − horizontal
    distance) over the sweep (both vehicles' gamma past the transition), outside the inspection
    detours (gamma inside a detour's window: a speed adjustment shifts plan time against
    simulation time); the min inter-vehicle distance; the max speed — computed here,
    independently of the recorder's summary."""
    with open(os.path.join(out, "plan.json")) as f:
        plan = json.load(f)
    sweep_start = plan["vehicles"][0]["segments"][0]["duration"]
    sweep_end = sum(s["duration"] for s in plan["vehicles"][0]["segments"])
    detours = {v["id"]: [(d["start"], d["start"] + d["duration"]) for d in v.get("detours", [])]
               for v in plan["vehicles"]}
    for vehicle, window in task_leg_windows(out).items():  # legs of tasks given in flight, as planned ones
        detours.setdefault(vehicle, []).extend(window)
    gamma = {}
    for r in read_rows(os.path.join(out, "guidance.csv")):
        gamma[(round(float(r["t"]), 6), int(r["id"]))] = float(r["gamma"])
    at = {}
    max_speed = 0.0
    for r in read_rows(os.path.join(out, "states.csv")):
        t = round(float(r["t"]), 6)
        at.setdefault(t, {})[int(r["id"])] = (float(r["px"]), float(r["py"]), float(r["pz"]))
        max_speed = max(max_speed, (float(r["vx"]) ** 2 + float(r["vy"]) ** 2 + float(r["vz"]) ** 2) ** 0.5)
    overlap = {}
    counted = 0
    min_distance = float("inf")
    for t, p in at.items():
        ids = sorted(p)
        for a in range(len(ids)):
            for b in range(a + 1, len(ids)):
                d = sum((p[ids[a]][k] - p[ids[b]][k]) ** 2 for k in range(3)) ** 0.5
                min_distance = min(min_distance, d)
        for a, b in zip(lanes, lanes[1:]):
            g = [gamma.get((t, v)) for v in (a, b)]
            if None in g or not all(sweep_start <= x <= sweep_end for x in g):
                continue
            if any(s0 <= x <= s1 for v, x in zip((a, b), g) for (s0, s1) in detours.get(v, [])):
                continue
            horizontal = ((p[a][0] - p[b][0]) ** 2 + (p[a][1] - p[b][1]) ** 2) ** 0.5
            overlap[(a, b)] = min(overlap.get((a, b), float("inf")), footprint_width - horizontal)
            counted += 1
    check(counted > 0, "no sweep time was counted for the footprint overlap")
    return {"overlap": overlap, "min_distance": min_distance, "max_speed": max_speed,
            "sweep": (sweep_start, sweep_end), "plan": plan}


def obstacle_clearance(out, vehicle, obstacle):
    """The smallest clearance of one vehicle to one obstacle's surface, from the true states."""
    where = {}
    for r in read_rows(os.path.join(out, "obstacles.csv")):
        if int(r["id"]) == obstacle:
            where[round(float(r["t"]), 6)] = (float(r["px"]), float(r["py"]), float(r["pz"]), float(r["radius"]))
    best = float("inf")
    for r in read_rows(os.path.join(out, "states.csv")):
        o = where.get(round(float(r["t"]), 6))
        if o is None or int(r["id"]) != vehicle:
            continue
        d = ((float(r["px"]) - o[0]) ** 2 + (float(r["py"]) - o[1]) ** 2 + (float(r["pz"]) - o[2]) ** 2) ** 0.5
        best = min(best, d - o[3])
    return best


def check_road_verdicts(summary, figures, required=1.0, v_max=10.0, a_max=12.0):
    """The issue's figures for a road search, each from the true states."""
    print(f"min inter-vehicle distance {figures['min_distance']:.3f} m, max speed {figures['max_speed']:.2f} m/s, "
          f"max acceleration {summary['max_acceleration']:.2f} m/s2, final coordination error "
          f"{summary['final_coordination_error']}, footprint overlap (min per pair) "
          f"{ {k: round(v, 3) for k, v in figures['overlap'].items()} }")
    check(figures["min_distance"] >= required, f"vehicles came {figures['min_distance']:.3f} m close (< E = {required})")
    check(figures["max_speed"] <= v_max, f"max speed {figures['max_speed']:.2f} m/s > v_max {v_max}")
    check(summary["max_acceleration"] <= a_max, f"max acceleration {summary['max_acceleration']} > a_max {a_max}")
    check(summary["final_coordination_error"] < COORDINATION_ERROR_LIMIT, "final coordination error too large")
    check(figures["overlap"] and all(v > 0.0 for v in figures["overlap"].values()),
          f"the footprints did not overlap along the whole sweep: {figures['overlap']}")
    check(summary["verdicts"].get("footprint_overlap_ok") is True, "the summary's footprint verdict is not true")
    check(summary["verdicts"]["mission_ok"], "mission_ok is false")


# The default mission's tasks given in flight (scripts/demo.sh sends the same): UAV 1 inspects a
# point 6 m off the road's right edge, UAV 3 sweeps a secondary road branching off to the left.
POI = (110.0, 54.0, 8.0)
POI_RADIUS = 0.5
SECONDARY_ROAD = [(88.0, 68.0), (106.0, 77.0)]
TASK_AT = 30.0
ROAD_TASKS = [
    ["inspect", "--vehicle", "1", "--point", *map(str, POI), "--radius", str(POI_RADIUS)],
    ["road", "--vehicle", "3", "--polyline", *[str(c) for q in SECONDARY_ROAD for c in q]],
]
FOOTPRINT_WIDTH_M = 6.0
ROAD_COVERAGE_REQUIRED = 0.95   # issue 24: the centreline within the footprint for >= 95 % of its length
REJOIN_TIME_S = 4.0             # after its leg ends a tasked vehicle is back on its lane within this
REJOIN_LIMIT_M = 0.5            # ... within this of where it flies without the task
UNDISTURBED_LIMIT_M = 0.5       # the vehicles not tasked fly within this of their no-task flight


def task_leg_windows(out):
    """Per vehicle, the trajectory-time windows of its accepted tasks' legs (events.csv)."""
    windows = {}
    for e in events(out, "task_accepted"):
        m = re.search(r"over trajectory time \[([-\d.e+]+), ([-\d.e+]+)\] s", e["detail"])
        if m and e["source"].startswith("vehicle"):
            windows.setdefault(int(e["source"][7:]), []).append((float(m.group(1)), float(m.group(2))))
    return windows


def task_tools(args, mission, tasks, at=TASK_AT, extra=()):
    """scripts/task.sh for each task, all at once (each waits for its vehicle's answer)."""
    env = dict(os.environ, FLEET_DOMAIN=str(args.domain))
    tools = []
    for task in tasks:
        cmd = [os.path.join(args.root, "scripts", "task.sh"), *task, *(["--at", str(at)] if at is not None else []),
               "--mission", mission, *extra]
        print("+", " ".join(cmd), flush=True)
        tools.append(subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
    return tools


def finish_tools(tools, expect):
    """Waits for each tool; its exit status must be expect[i]; returns their outputs."""
    outputs = []
    for tool, rc in zip(tools, expect):
        output, _ = tool.communicate(timeout=180)
        print(output.strip())
        check(tool.returncode == rc, f"task.sh exited {tool.returncode}, expected {rc}")
        outputs.append(output)
    return outputs


def tracks(out):
    """Per vehicle, its true positions by time (states.csv)."""
    at = {}
    for r in read_rows(os.path.join(out, "states.csv")):
        at.setdefault(int(r["id"]), {})[round(float(r["t"]), 6)] = (float(r["px"]), float(r["py"]), float(r["pz"]))
    return at


def road_coverage(track, road, half_width):
    """The fraction of the polyline's length within half_width (horizontally) of the track."""
    xs = [q[0] for q in road]
    ys = [q[1] for q in road]
    near = [p for p in track.values()
            if min(xs) - half_width <= p[0] <= max(xs) + half_width and min(ys) - half_width <= p[1] <= max(ys) + half_width]
    total = covered = 0.0
    for (x0, y0), (x1, y1) in zip(road, road[1:]):
        length = math.hypot(x1 - x0, y1 - y0)
        n = max(1, int(length / 0.05))
        for k in range(n):
            qx, qy = x0 + (x1 - x0) * (k + 0.5) / n, y0 + (y1 - y0) * (k + 0.5) / n
            total += length / n
            if any((p[0] - qx) ** 2 + (p[1] - qy) ** 2 <= half_width ** 2 for p in near):
                covered += length / n
    return covered / total


def largest_gap(a, b, since=-math.inf):
    """max |a(t) − b(t)| over the common times >= since."""
    return max((math.dist(a[t], b[t]) for t in a if t in b and t >= since), default=0.0)


def coordination_error_after(out, since):
    """max over t >= since of max_ij |γ_i − γ_j| (guidance.csv)."""
    gammas = {}
    for r in read_rows(os.path.join(out, "guidance.csv")):
        t = round(float(r["t"]), 6)
        if t >= since:
            gammas.setdefault(t, []).append(float(r["gamma"]))
    return max((max(g) - min(g) for g in gammas.values() if len(g) > 1), default=0.0)


def case_road_search(args):
    """The default mission: the road search end to end (transition, sweep, a moving obstacle for
    UAV 2, a static one for UAV 3, 10 % loss), with two tasks given in flight by the ground
    station (scripts/task.sh): UAV 1 inspects a new point of interest, UAV 3 sweeps a secondary
    road; a second task for UAV 3 while its leg is flown is refused. Against two controls: the
    same flight without the tasks (the point not inspected, the road not swept; the other vehicle
    flies the same), and with avoidance off (where both obstacles are hit)."""
    mission = os.path.join(args.root, "config", "road_search.yaml")

    def send(out, proc):
        # All at once (a tool takes a second or two to join the domain). The third reaches UAV 3
        # while it flies its leg (planned at t = 40 s; the leg ends at about t = 48 s): refused.
        tools = task_tools(args, mission, ROAD_TASKS)
        tools += task_tools(args, mission, [["inspect", "--vehicle", "3", "--point", "130", "72", "10"]], at=40.0)
        outputs = finish_tools(tools, [0, 0, 3])
        check(all("accepted:" in o for o in outputs[:2]), "a task was not accepted")
        check("in progress" in outputs[2], "the second task for UAV 3 was not refused as one in progress")

    out, summary = fly(args, mission, "road_search", on_running=send)
    figures = road_figures(out, footprint_width=FOOTPRINT_WIDTH_M, lanes=[1, 2, 3])
    check_road_verdicts(summary, figures)
    plain_out, plain = fly(args, mission, "road_search_no_tasks")
    control_out, _ = fly_avoidance_control(args, mission, "road_search")
    for vehicle, obstacle in ((2, 1), (3, 2)):
        flown, control = obstacle_clearance(out, vehicle, obstacle), obstacle_clearance(control_out, vehicle, obstacle)
        print(f"UAV {vehicle} to obstacle {obstacle}: {flown:.3f} m with avoidance, {control:.3f} m without")
        check(control < 1.0, f"control: UAV {vehicle} kept {control:.3f} m from obstacle {obstacle}: no collision course")
        check(flown > 1.0, f"UAV {vehicle}: clearance {flown:.3f} m to obstacle {obstacle}, not more than d_safe")
    started = events(out, "avoidance_started")
    check(any("speed_adjustment asked by vehicle 2" in e["detail"] for e in started), "UAV 2 did not adjust the speed")
    check([e["source"] for e in events(out, "replan")] == ["vehicle3"], "expected one replan, by UAV 3")
    # The tasks, from the true states, each against the flight without them.
    flown, plain_tracks = tracks(out), tracks(plain_out)
    nearest = {v: min(math.dist(p, POI) for p in t.values()) for v, t in flown.items()}
    plain_nearest = min(math.dist(p, POI) for p in plain_tracks[1].values())
    print(f"closest approach to the point of interest: {nearest} (UAV 1 without the task: {plain_nearest:.2f} m)")
    check(nearest[1] <= POI_RADIUS, f"UAV 1 passed {nearest[1]:.2f} m from the point (radius {POI_RADIUS} m)")
    check(plain_nearest > POI_RADIUS, "without the task UAV 1 passes the point anyway: the check proves nothing")
    check(min(nearest[2], nearest[3]) > 5.0, "another vehicle went to the point of interest")
    coverage = road_coverage(flown[3], SECONDARY_ROAD, FOOTPRINT_WIDTH_M / 2)
    plain_coverage = road_coverage(plain_tracks[3], SECONDARY_ROAD, FOOTPRINT_WIDTH_M / 2)
    print(f"secondary road under UAV 3's footprint: {100 * coverage:.1f} % (without the task {100 * plain_coverage:.1f} %)")
    check(coverage >= ROAD_COVERAGE_REQUIRED, f"UAV 3's footprint covered {100 * coverage:.1f} % of the secondary road")
    check(plain_coverage < ROAD_COVERAGE_REQUIRED, "without the task the road is covered anyway: the check proves nothing")
    done = {int(e["source"][7:]): float(e["t"]) for e in events(out, "task_done")}
    check(sorted(done) == [1, 3], f"task_done from {sorted(done)}, expected vehicles 1 and 3")
    for vehicle in (1, 3):
        # Back on its lane: where it flies without the task (UAV 3's obstacle detour is the same in both).
        gap = largest_gap(flown[vehicle], plain_tracks[vehicle], since=done[vehicle] + REJOIN_TIME_S)
        print(f"UAV {vehicle}: leg done at t = {done[vehicle]:.2f} s; {REJOIN_TIME_S} s later within {gap:.3f} m "
              f"of its flight without the task")
        check(gap <= REJOIN_LIMIT_M, f"UAV {vehicle} did not rejoin its lane: {gap:.3f} m off its no-task flight")
    undisturbed = largest_gap(flown[2], plain_tracks[2])
    print(f"UAV 2 (not tasked): within {undisturbed:.3f} m of its flight without the tasks")
    check(undisturbed <= UNDISTURBED_LIMIT_M, f"UAV 2 was disturbed by the others' tasks: {undisturbed:.3f} m")
    after = coordination_error_after(out, max(done.values()) + REJOIN_TIME_S)
    print(f"coordination error from {REJOIN_TIME_S} s after the legs: {after:.4f} s")
    check(after < COORDINATION_ERROR_LIMIT, f"coordination error {after:.4f} s after the legs")
    check(summary["arrival_spread"] is not None and summary["arrival_spread"] < ARRIVAL_SPREAD_LIMIT_S,
          f"arrival spread {summary['arrival_spread']} s after the tasks")
    check(plain["verdicts"]["mission_ok"], "the flight without the tasks failed")


def case_task_refusals(args):
    """Tasks the vehicles must refuse, each with its reason and exit status 3 (2: nobody heard it),
    and nothing changes: the flight is byte-identical to the one without any task."""
    mission = os.path.join(args.root, "config", "road_search.yaml")
    refusals = [  # (task.sh arguments, extra options, exit status, words of the reason)
        (["inspect", "--vehicle", "7", "--point", "110", "54", "8"], (), 3, "not in the mission"),
        (["inspect", "--vehicle", "1", "--point", "110", "10", "8"], (), 3, "out of reach"),
        (["inspect", "--vehicle", "2", "--point", "110", "60.2", "10", "--radius", "0.3"], (), 3, "break separation"),
        (["road", "--vehicle", "3", "--polyline", "88", "68", "106", "77"], ("--identity", "fault_tool"), 3,
         "not from the ground station"),
    ]

    def send(out, proc):
        tools = []
        for task, extra, _, _ in refusals:
            tools += task_tools(args, mission, [task], extra=extra)
        for tool, (task, _, rc, words) in zip(tools, refusals):
            output, _ = tool.communicate(timeout=180)
            print(output.strip())
            check(tool.returncode == rc, f"task.sh {' '.join(task)} exited {tool.returncode}, expected {rc}")
            check(words in output, f"task.sh {' '.join(task)}: the reason does not say '{words}'")
        # Too late: its tick has passed by now (refused, so the run stays reproducible).
        wait_for_event(out, "task_refused", "vehicle2", proc, timeout=120)
        late = finish_tools(task_tools(args, mission, [["inspect", "--vehicle", "2", "--point", "110", "66", "12"]],
                                       at=1.0), [3])[0]
        check("after its tick" in late, "a late task was not refused as late")
        # Nobody on the domain to hear it.
        unheard = finish_tools(task_tools(args, mission, [["inspect", "--vehicle", "1", "--point", "110", "54", "8"]],
                                          extra=("--domain", "229", "--timeout", "3")), [2])[0]
        check("unheard" in unheard, "a task nobody heard did not say unheard")

    out, _ = fly(args, mission, "task_refusals", on_running=send)
    check(not events(out, "task_accepted"), "a task was accepted")
    refused = events(out, "task_refused")
    print("refused:", [(e["source"], e["detail"]) for e in refused])
    check(len(refused) == 4, f"{len(refused)} task_refused events, expected 4 (the unknown vehicle is refused by the tool)")
    plain_out, _ = fly(args, mission, "task_refusals_no_tasks")
    same = filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(plain_out, "states.csv"), shallow=False)
    check(same, "refused tasks changed the flight (states.csv differs from the flight without them)")
    print("states.csv byte-identical to the flight without tasks")


def case_task_reproducible(args):
    """A task applied at its stated tick: two lockstep flights with the same task at the same
    tick are byte-identical, the leg included."""
    mission = os.path.join(args.root, "config", "road_search.yaml")
    outs = []
    for name in ("task_repeat_a", "task_repeat_b"):
        out, _ = fly(args, mission, name, on_running=lambda o, p: finish_tools(task_tools(args, mission, ROAD_TASKS[1:]), [0]))
        outs.append(out)
    legs = [sorted(f for f in os.listdir(o) if f.startswith("plan_")) for o in outs]
    check(legs[0] and legs[0] == legs[1], f"the legs were applied at different ticks: {legs}")
    for name in ["states.csv", *legs[0]]:
        check(filecmp.cmp(os.path.join(outs[0], name), os.path.join(outs[1], name), shallow=False),
              f"two lockstep flights with the same task gave different {name}")
    print(f"states.csv and {legs[0]} byte-identical across two flights")


def case_road_l5(args):
    """A road the article never flew: an L-shaped road with a 90-degree turn and five vehicles."""
    out, summary = fly(args, os.path.join(args.root, "config", "road_search_l5.yaml"), "road_l5")
    figures = road_figures(out, footprint_width=6.0, lanes=[1, 2, 3, 4, 5])
    check_road_verdicts(summary, figures)
    turns = [s for s in figures["plan"]["vehicles"][0]["segments"]]
    print(f"sweep {figures['sweep'][0]:.2f}-{figures['sweep'][1]:.2f} s, {len(turns)} segments per vehicle")
    # The point of interest planned ahead (points_of_interest:): UAV 1 went there, nobody else.
    poi = (70.0, 28.0, 8.0)
    nearest = {v: min(math.dist(p, poi) for p in t.values()) for v, t in tracks(out).items()}
    print("closest approach to the planned point of interest:", {k: round(v, 2) for k, v in nearest.items()})
    check(nearest[1] < 0.5 + PATH_ERROR_LIMIT_M, f"UAV 1 passed {nearest[1]:.2f} m from the planned point of interest")
    check(min(v for k, v in nearest.items() if k != 1) > 3.0, "another vehicle went to the planned point of interest")


CLOCK_LOSS_BOUND_S = 5.0 + 5.0  # simulation.clock_timeout (5 s) + the 0.1 s poll + shutdown on a loaded machine


def read_pids(out):
    pids = {}
    with open(os.path.join(out, "pids.txt")) as f:
        for line in f:
            name, pid = line.split()
            pids[name] = int(pid)
    return pids


def wait_for_event(out, event, source, proc, timeout):
    """Waits until RUNDIR/events.csv (written by the recorder, flushed on every event) has `event`
    from `source`; False when the launcher `proc` ends first or after `timeout` seconds."""
    path = os.path.join(out, "events.csv")
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with open(path, newline="") as f:
                if any(e.get("source") == source and e.get("event") == event for e in csv.DictReader(f)):
                    return True
        except OSError:
            pass
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def wait_for_run_start(out, proc, timeout=60):
    """The simulator's run_start: the clock runs, every vehicle holds its plan."""
    return wait_for_event(out, "run_start", "sim", proc, timeout)


def fault_mission(args, name):
    """The inject_faults mission (80 s of flight at 8x real time, about 10 s of wall time): long
    enough to hurt a process mid-mission."""
    return os.path.join(args.root, "tests", "multiprocess", "missions", "inject_faults.yaml")


def case_planner_killed(args):
    """The hybrid architecture: the planner killed (SIGKILL) once the plans are out — the mission
    completes, and lockstep makes it the same flight as the run where the planner lives."""
    mission = fault_mission(args, "planner_killed")

    def kill_planner(out, proc):
        check(wait_for_run_start(out, proc), "the run did not start")
        time.sleep(1.0)
        os.kill(read_pids(out)["planner"], signal.SIGKILL)
        print("planner killed (SIGKILL) 1 s into the run", flush=True)

    out, summary = fly(args, mission, "planner_killed", on_running=kill_planner)
    check(summary["verdicts"]["mission_ok"] and summary["verdicts"]["all_arrived"], "the mission did not complete")
    control, _ = fly(args, mission, "planner_alive")
    check(filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(control, "states.csv"), shallow=False),
          "the flight without the planner differs from the flight with it")
    print("planner killed mid-run: mission ok, states.csv byte-identical to the run with the planner alive")


def case_sim_killed(args):
    """The simulator killed (SIGKILL) mid-mission: every vehicle and the recorder notice the lost
    clock and stop by themselves within the bound; the recorder still writes its summary (not
    completed); run_mission.sh exits 1 and leaves no process."""
    mission = fault_mission(args, "sim_killed")
    killed = {}

    def kill_sim(out, proc):
        check(wait_for_run_start(out, proc), "the run did not start")
        time.sleep(2.0)
        os.kill(read_pids(out)["sim"], signal.SIGKILL)
        killed["at"] = time.time()
        print("simulator killed (SIGKILL) 2 s into the run", flush=True)
        # Each vehicle stops by itself (run_mission.sh would stop them only after the recorder).
        pids = read_pids(out)
        while time.time() - killed["at"] < CLOCK_LOSS_BOUND_S + 5:
            if not any(pid_alive(pids[n]) for n in pids if n.startswith("vehicle") or n == "recorder"):
                break
            time.sleep(0.05)
        killed["stopped_after"] = time.time() - killed["at"]

    out, summary = fly(args, mission, "sim_killed", expect_rc=(1,), on_running=kill_sim)
    print(f"vehicles and recorder stopped {killed['stopped_after']:.2f} s after the kill")
    check(killed["stopped_after"] <= CLOCK_LOSS_BOUND_S,
          f"they took {killed['stopped_after']:.2f} s to stop (bound {CLOCK_LOSS_BOUND_S} s)")
    for name in ("vehicle1", "vehicle2", "vehicle3", "recorder"):
        check("lost the simulator's clock" in open(os.path.join(out, "logs", name + ".log")).read(),
              f"{name} did not report the lost clock")
    check(summary["verdicts"]["completed"] is False, "the summary says the run completed")
    check(not any(pid_alive(p) for p in read_pids(out).values()), "a process outlived run_mission.sh")


def case_launcher_killed(args):
    """run_mission.sh killed with SIGKILL mid-mission (no trap runs): every process it started
    stops by itself (PR_SET_PDEATHSIG), none is left."""
    mission = fault_mission(args, "launcher_killed")
    out = os.path.join(args.work, "launcher_killed")
    shutil.rmtree(out, ignore_errors=True)
    cmd = [os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot",
           "--domain", str(args.domain), "--wall-timeout", str(WALL_TIMEOUT_S)]
    print("+", " ".join(cmd), flush=True)
    proc = subprocess.Popen(cmd)
    try:
        check(wait_for_run_start(out, proc), "the run did not start")
        time.sleep(1.0)
        pids = read_pids(out)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        killed_at = time.time()
        while time.time() - killed_at < 10 and any(pid_alive(p) for p in pids.values()):
            time.sleep(0.05)
        left = [n for n, p in pids.items() if pid_alive(p)]
        print(f"run_mission.sh killed; after {time.time() - killed_at:.2f} s left: {left}")
        check(not left, f"processes left after run_mission.sh was killed: {left}")
    finally:
        if proc.poll() is None:
            proc.kill()


def case_late_vehicle(args):
    """Vehicle 2's process starts 4 s after the others: it gets its plan from the planner's
    TRANSIENT_LOCAL writer, the simulator waits for it, and (lockstep) the flight is the same as
    when every vehicle starts together."""
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    out, summary = fly(args, mission, "late_vehicle", extra=("--late-vehicle", "2", "4"))
    check_flew_well(summary, vehicles=3)
    log = open(os.path.join(out, "logs", "sim.log")).read()
    check("missing: 2" in log, "the simulator never waited for vehicle 2")
    control, _ = fly(args, mission, "late_vehicle_control")
    check(filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(control, "states.csv"), shallow=False),
          "the late start changed the flight")
    print("vehicle 2 started 4 s late: the fleet waited for it; states.csv byte-identical to the run without")


def received_counts(out):
    """Per vehicle, the coordination messages its DDS radio received ("coordination latency: n = N")."""
    counts = {}
    for name in sorted(os.listdir(os.path.join(out, "logs"))):
        if not re.fullmatch(r"vehicle\d+\.log", name):
            continue
        with open(os.path.join(out, "logs", name)) as f:
            found = re.search(r"coordination latency: n = (\d+)", f.read())
        check(found is not None, f"{name}: no coordination latency report")
        counts[name[:-len(".log")]] = int(found.group(1))
    return counts


def case_send_period(args):
    """network.send_period = 0.05 s (every 5th control tick): on the DDS radio in lockstep (the
    vehicles then wait for a neighbour's message only at the ticks it sends) and on the world
    radio the fleet still comes together against its control (coordination off), and each radio
    receives about a fifth of the messages of the run that sends every tick."""
    mission = os.path.join(args.root, "tests", "multiprocess", "missions", "coord_delayed_start.yaml")
    periodic = variant(args, mission, "send_period", append="network: {topology: all_to_all, send_period: 0.05}\n")
    out, summary = fly(args, periodic, "send_period_dds", extra=("--radio", "dds"))
    check_flew_well(summary, vehicles=3)
    _, control = fly(args, variant(args, periodic, "send_period_control", append="coordination: {enabled: false}\n"),
                     "send_period_control", extra=("--radio", "dds"))
    check_coordinated(summary, control)
    every_out, _ = fly(args, mission, "send_period_every_tick", extra=("--radio", "dds"))
    slow, every = received_counts(out), received_counts(every_out)
    for name in sorted(every):
        ratio = slow[name] / every[name]
        print(f"{name}: {slow[name]} messages received sending every 0.05 s, {every[name]} every tick: {ratio:.3f}")
        check(0.15 < ratio < 0.25, f"{name}: received {ratio:.3f} of the every-tick run's messages (expected ~0.2)")
    _, world = fly(args, periodic, "send_period_world")
    check_flew_well(world, vehicles=3)
    check_coordinated(world, control)


def case_late_vehicle_proceed(args):
    """simulation.late_vehicles: proceed. Vehicle 2's process starts 4 s after the others, past
    startup_timeout (2 s): the run starts without it, its autopilot holds it where it was spawned,
    and it joins when it is ready, flying its plan from its start; the others wait for it
    (coordination) and the fleet arrives together. The control is the same mission with the default
    `wait`: vehicle 2 is declared lost and vehicles 1 and 3 arrive on time without it."""
    base = os.path.join(args.root, "config", "given_plan_three.yaml")
    timing = "  mode: lockstep\n  startup_timeout: 2\n  duration: 30\n  max_real_time_factor: 2\n"
    mission = variant(args, base, "late_vehicle_proceed",
                      replace=(("  mode: lockstep\n", timing + "  late_vehicles: proceed\n"),))
    out, summary = fly(args, mission, "late_vehicle_proceed", extra=("--late-vehicle", "2", "4"))
    events = read_rows(os.path.join(out, "events.csv"))
    late = [e for e in events if e["event"] == "vehicle_late"]
    joined = [e for e in events if e["event"] == "vehicle_joined"]
    run_start = [e for e in events if e["event"] == "run_start"]
    check(len(late) == 1 and late[0]["detail"].startswith("vehicle 2:"), f"vehicle_late events: {late}")
    check(run_start and run_start[0]["detail"].startswith("2 vehicles"), f"the run did not start without vehicle 2: {run_start}")
    start = float(summary["mission_start"])
    check(len(joined) == 1 and joined[0]["detail"].startswith("vehicle 2 joins") and float(joined[0]["t"]) > start,
          f"vehicle 2 did not join after the mission's start: {joined}")
    check_flew_well(summary, vehicles=3)
    check(summary["verdicts"]["no_vehicle_lost"], "a vehicle was lost")
    # Together at the end, from the true states (the progress error counts only ticks at which
    # every plan is under way in mission time, and vehicle 2's is not: it set off late).
    spread = summary["arrival_spread"]
    check(spread is not None and spread < ARRIVAL_SPREAD_LIMIT_S, f"arrival spread {spread} s")
    check(summary["final_coordination_error"] < COORDINATION_ERROR_LIMIT,
          f"final coordination error {summary['final_coordination_error']}")
    # Until it joined, vehicle 2 hovered where it was spawned (its true states).
    t_join = float(joined[0]["t"])
    spawn = (0.0, 6.0, 2.0)
    drift = max(math.dist(spawn, (float(r["px"]), float(r["py"]), float(r["pz"])))
                for r in read_rows(os.path.join(out, "states.csv")) if r["id"] == "2" and float(r["t"]) < t_join)
    check(drift < 0.1, f"vehicle 2 moved {drift:.3f} m from its spawn point before it joined")

    control_mission = variant(args, base, "late_vehicle_wait", replace=(("  mode: lockstep\n", timing),))
    control_out, control = fly(args, control_mission, "late_vehicle_wait", extra=("--late-vehicle", "2", "4"),
                               expect_rc=(3,))
    lost = {x["id"]: x["lost"] for x in control["vehicles"]}
    check(lost.get(2) and not lost.get(1) and not lost.get(3), f"control (wait): expected vehicle 2 lost alone: {lost}")
    arrival = {x["id"]: x["arrival_time"] for x in summary["vehicles"]}
    control_arrival = {x["id"]: x["arrival_time"] for x in control["vehicles"]}
    for i in (1, 3):
        check(arrival[i] is not None and control_arrival[i] is not None and arrival[i] > control_arrival[i] + 0.5,
              f"vehicle {i} did not wait for vehicle 2: arrival {arrival[i]} s, {control_arrival[i]} s without it")
    print(f"late_vehicles: proceed: vehicle 2 joined at t = {t_join:.2f} s (hovering within {drift:.3f} m of its spawn "
          f"point until then); arrivals {arrival} against {control_arrival} with vehicle 2 lost (wait)")


def case_two_runs(args):
    """Two missions on one DDS domain at once (as from two hosts): each run's partitions are its
    own (idl/transport/run_identity.hpp), so both complete byte-identical to flying alone, each says
    that another run is there, and the fault tool finds its run by the mission's hash. And the
    launcher refuses a domain given explicitly that another run on this host holds."""
    config = os.path.join(args.root, "config")
    # A: Fig. 10 paced at 2x (about 9 s), long enough for B and the fault tool to fly alongside.
    a_mission = variant(args, os.path.join(config, "fig10_static_obstacle.yaml"), "two_runs_a",
                        replace=(("simulation:\n", "simulation:\n  max_real_time_factor: 2\n"),))
    b_mission = os.path.join(config, "given_plan_three.yaml")
    a_alone, _ = fly(args, a_mission, "two_runs_a_alone")
    b_alone, _ = fly(args, b_mission, "two_runs_b_alone")
    for out in (a_alone, b_alone):
        check(not re.search("another run is on this DDS domain", open(os.path.join(out, "logs", "sim.log")).read()),
              f"{out}: another run was reported with none there")
    env = dict(os.environ, FLEET_DOMAIN=str(args.domain))
    env.pop("FLEET_RUN_ID", None)

    def alongside(out, proc):
        # B flies while A does, then a fault meant for A (loss 0: the flight is unchanged) that the
        # tool sends to A's run, found by A's mission file.
        b_out, b_summary = fly(args, b_mission, "two_runs_b")
        check(b_summary["verdicts"]["mission_ok"], "B failed alongside A")
        result["b"] = b_out
        cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), "loss", "0.0", "--mission", a_mission]
        print("+", " ".join(cmd), flush=True)
        tool = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        print(tool.stdout + tool.stderr)
        check(tool.returncode == 0, f"inject_fault.sh --mission A exited {tool.returncode}")
        check(proc.poll() is None, "A ended before B and the fault tool were done: pace it slower")

    result = {}
    a_out, a_summary = fly(args, a_mission, "two_runs_a", on_running=alongside)
    check(a_summary["verdicts"]["mission_ok"], "A failed alongside B")
    b_out = result["b"]
    for alone, together, name in ((a_alone, a_out, "A"), (b_alone, b_out, "B")):
        for f in ("states.csv", "guidance.csv"):
            check(filecmp.cmp(os.path.join(alone, f), os.path.join(together, f), shallow=False),
                  f"{name}'s {f} alongside the other run differs from its flight alone")
    check(re.search("another run is on this DDS domain", open(os.path.join(b_out, "logs", "sim.log")).read()),
          "B's simulator did not say that another run was on the domain")
    applied = {e["source"] for e in events(a_out, "fault_applied")}
    check(applied == {"vehicle1", "vehicle2", "vehicle3"}, f"A's vehicles that applied the fault: {applied}")
    check(not events(b_out, "fault_applied"), "B's vehicles applied the fault meant for A")
    # A domain given explicitly that another run on this host holds (here: a process that leases
    # it in a lock folder of its own) is refused, naming the holder.
    locks = os.path.join(args.work, "two_runs_locks")
    os.makedirs(locks, exist_ok=True)
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; sys.path.insert(0, sys.argv[1]); "
                               "import launch; lease = launch.try_lease(int(sys.argv[2]), sys.argv[3]); "
                               "print('held' if lease else 'busy', flush=True); time.sleep(60)",
                               os.path.join(args.root, "scripts"), str(args.domain), locks],
                              stdout=subprocess.PIPE, text=True)
    try:
        check(holder.stdout.readline().strip() == "held", "the helper could not lease the domain")
        r = subprocess.run([os.path.join(args.root, "scripts", "run_mission.sh"), b_mission, "--out",
                            os.path.join(args.work, "two_runs_refused"), "--no-plot", "--domain", str(args.domain)],
                           env=dict(os.environ, FLEET_DOMAIN_LOCK_DIR=locks), capture_output=True, text=True, timeout=60)
        print(r.stdout + r.stderr)
        check(r.returncode == 1 and "is in use by another run on this host" in r.stdout + r.stderr,
              f"a busy domain given explicitly was not refused (exit {r.returncode})")
    finally:
        holder.kill()
        holder.wait()
    print("two_runs: A and B flew at once on one domain, each byte-identical to alone; the fault tool found A by its "
          "mission; a busy domain given explicitly is refused")


DOMAIN_LEASE = None  # held for the case's life: its runs, fault tools and intruders share it


def lease_case_domain(root, preferred):
    """The case's DDS domain, leased as scripts/launch.py leases one (an exclusive lock per domain,
    /tmp/fleet-domains): `preferred` (the one ctest gives) unless another run on this host holds
    it, then the highest free one. Every run of the case passes it with --domain; the launcher sees
    that its caller holds the lease."""
    global DOMAIN_LEASE
    sys.path.insert(0, os.path.join(root, "scripts"))
    import launch  # noqa: E402  (scripts/launch.py)
    directory = launch.lock_dir(os.environ)
    DOMAIN_LEASE = launch.try_lease(preferred, directory)
    if DOMAIN_LEASE is None:
        holder = launch.lease_holder(preferred, directory)
        DOMAIN_LEASE = launch.lease_free_domain(directory, range(launch.MAX_DOMAIN, 0, -1))
        print(f"domain {preferred} is held by another run on this host (pid {holder or '?'}): this case flies on "
              f"domain {DOMAIN_LEASE.domain}", flush=True)
    return DOMAIN_LEASE.domain


def case_arguments():
    """CASE --root SRC --work DIR --domain N, the command line of every case script; args.domain
    is the domain leased for the case (N when free)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("case")
    parser.add_argument("--root", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--domain", type=int, required=True)
    args = parser.parse_args()
    args.domain = lease_case_domain(args.root, args.domain)
    return args


def main():
    args = case_arguments()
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
    elif args.case == "two_runs":
        case_two_runs(args)
    elif args.case == "late_vehicle_proceed":
        case_late_vehicle_proceed(args)
    elif args.case == "lockstep_loss":
        case_lockstep_loss(args)
    elif args.case == "kill_vehicle":
        case_kill_vehicle(args)
    elif args.case == "all_lost":
        case_all_lost(args)
    elif args.case == "discovery_server":
        case_discovery_server(args)
    elif args.case == "large_fleet":
        case_large_fleet(args)
    elif args.case == "shm_profile":
        case_shm_profile(args)
    elif args.case == "table1":
        case_table1(args)
    elif args.case == "fig5":
        case_fig5(args)
    elif args.case == "fig9":
        case_fig9(args)
    elif args.case == "fig10":
        case_fig10(args)
    elif args.case == "fig9_loss":
        case_fig9_loss(args)
    elif args.case == "fig10_hold":
        case_fig10_hold(args)
    elif args.case == "planner_killed":
        case_planner_killed(args)
    elif args.case == "sim_killed":
        case_sim_killed(args)
    elif args.case == "launcher_killed":
        case_launcher_killed(args)
    elif args.case == "late_vehicle":
        case_late_vehicle(args)
    elif args.case == "road_search":
        case_road_search(args)
    elif args.case == "road_l5":
        case_road_l5(args)
    elif args.case == "task_refusals":
        case_task_refusals(args)
    elif args.case == "task_reproducible":
        case_task_reproducible(args)
    elif args.case == "inject_faults":
        case_inject_faults(args)
    elif args.case == "infeasible":
        case_infeasible(args)
    elif args.case == "realtime_overrun":
        case_realtime_overrun(args)
    elif args.case == "model_mismatch":
        case_model_mismatch(args)
    elif args.case == "send_period":
        case_send_period(args)
    elif args.case == "coord_offset":
        case_offset(args)
    elif args.case == "coord_switching":
        case_switching(args)
    elif args.case.startswith("coord_"):
        case_coordination(args, args.case[len("coord_"):])
    else:
        sys.exit(f"unknown case {args.case}")
    print("PASS", args.case)


if __name__ == "__main__":
    main()
