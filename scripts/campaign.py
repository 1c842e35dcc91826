#!/usr/bin/python3
"""Seeded avoidance campaign: generates encounters, flies each with avoidance on and off, tabulates.

Usage:
  scripts/campaign.py --seeds N [--first-seed S] [--families F,...] [--jobs J] [--out DIR]
                      [--domain-base D] [--one-domain] [--min-encounters K]
  scripts/campaign.py --mission M.yaml --seeds N ...    (one mission file, seeded noise/network)

Every encounter is three vehicles sweeping straight parallel lanes 4-8 m apart at 2-6 m/s
(a `road:` mission: the planner's transition, then constant speed), detection range 15 or 25 m,
d_safe 1 m, the limits of the article's Figs. 9/10, and obstacles of one family:

  static_on_lane   a static obstacle on a lane (offset 0-1.2 m, radius 0.3-1 m)
  crossing         a moving obstacle crossing a lane (across or vertically), timed to hit
  head_on          an obstacle moving along a lane towards its vehicle
  static_between   a static obstacle between two lanes, in conflict with both
  two_at_once      a crossing moving obstacle and a static one on another lane
  overtaken        a slow or oblique obstacle a vehicle catches up with

A draw is kept only if it is physically avoidable, and no obstacle comes near the points the
vehicles hover at (their starts before the sweep, their lanes' ends after it). Avoidable: for
every vehicle and obstacle, braking at a_d_max along the lane from the moment of detection, or a
sidestep from that moment within the mission's detour bounds (|dv| <= 2 m/s, |da| <= 2 m/s^2)
to half the gap to a neighbouring lane less E and the fleet margin (3.5 m outwards), keeps
d_safe (a kinematic check of the generator, point masses).

Each encounter flies twice through scripts/run_mission.sh in lockstep (avoidance on, and the same
file with avoidance off as its control), J runs at a time, each on a DDS domain of its own (or, with
--one-domain, all on domain D, kept apart by their run identities). The results do not depend on J
(ctest campaign_jobs). The
figures come from the true states (states.csv) and the obstacles' own motion (the mission file):
  collision      a vehicle's centre inside an obstacle (clearance to the surface < 0)
  inside d_safe  clearance to an obstacle's surface < d_safe
  separation < E two vehicles closer than E (separation.required)
  closer on      the encounter's least clearance with avoidance on below the control's (-0.01 m)
  all arrived / mission_ok from the run's summary.json.
Writes DIR/campaign.csv (one row per encounter), DIR/campaign.md (the table, with Wilson 95 %
intervals) and DIR/clearance_histogram.png. Exit 0 when the safety targets hold (no collision,
nothing inside d_safe, no separation < E, never closer with avoidance on, all arrived in >= 95 %)
and the encounters are real (at least 75 % of the control runs come within d_safe), 1 otherwise,
2 on bad usage.
"""
import argparse
import concurrent.futures
import copy
import csv
import json
import math
import os
import random
import shutil
import subprocess
import sys

import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FAMILIES = ["static_on_lane", "crossing", "head_on", "static_between", "two_at_once", "overtaken"]

# The encounter world (the article's Figs. 9/10 limits and separations).
LIMITS = {"v_d_max": 6.76, "a_d_max": 4.28, "v_max": 10, "a_max": 12}
A_BRAKE = LIMITS["a_d_max"]      # the avoidability check's deceleration [m/s^2]
E_REQUIRED = 1.0                  # E [m]
E_PLANNING = 2.8                  # E_d = E + dp
DETOUR_DV, DETOUR_DA = 2.0, 2.0   # max_deviation.velocity, .acceleration [m/s, m/s^2]
DP_WITH_PLANS = 3.5               # max_deviation.position_with_plans [m]
FLEET_MARGIN = 0.6                # the detours' margin beyond E between vehicles [m]
D_SAFE = 1.0
ROAD_X0, ROAD_Y, ALTITUDE = 45.0, 63.0, 10.0
START_TIME = 1.0                  # simulation.start_time (gamma = 0)
AVOIDABLE_MARGIN = 0.1            # [m] beyond d_safe, for the generator's check
CLOSER_TOLERANCE = 0.01           # [m]
ARRIVED_TARGET = 0.95
CONTROL_CONFLICT_FRACTION = 0.75  # of the encounters whose control run comes within d_safe
WALL_TIMEOUT_S = 300
END_MARGIN_S = 12.0               # simulated past the plan's end
LANE_AFTER_M = 50.0               # lane flown past the encounter [m]
HOVER_MARGIN = 0.5                # [m] beyond d_safe: obstacles keep off the points vehicles hover at


def wilson(k, n, z=1.96):
    """Wilson score 95 % interval of k successes in n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


# ---------------------------------------------------------------------------------------------
# Encounter generation


class Lanes:
    """Three lanes along +x from ROAD_X0: lane k at y = ROAD_Y + (k - 1) spacing (file order)."""

    def __init__(self, spacing, speed, length):
        self.spacing, self.speed, self.length = spacing, speed, length

    def y(self, k):
        return ROAD_Y + (k - 1) * self.spacing


def start_lead(lanes):
    """How far before the lanes the vehicles start hovering: room to reach the sweep speed [m]."""
    return max(20.0, 2.5 * lanes.speed * lanes.speed / LIMITS["a_d_max"] + 10.0)


def base_mission(name, lanes, detection_range, seed):
    vehicles = []
    lead = start_lead(lanes)
    for k in range(3):
        vehicles.append({"id": k + 1,
                         "start": {"position": [ROAD_X0 - lead, round(lanes.y(k), 3), ALTITUDE], "speed": 0},
                         "limits": dict(LIMITS)})
    return {
        "mission": {"name": name, "deconfliction": "temporal",
                    "separation": {"planning": E_PLANNING, "required": E_REQUIRED}, "cost": "length"},
        "vehicles": vehicles,
        "road": {"centreline": [[ROAD_X0, ROAD_Y], [ROAD_X0 + lanes.length, ROAD_Y]], "altitude": ALTITUDE,
                 "speed": round(lanes.speed, 3), "lateral_spacing": round(lanes.spacing, 3),
                 "footprint_width": round(lanes.spacing + 4.0, 3)},
        "network": {"topology": "all_to_all", "loss": 0.0, "delay_ticks": 0, "seed": seed},
        "avoidance": {"detection_range": detection_range, "d_safe": D_SAFE, "t_sep": 2.0,
                      "max_deviation": {"position": E_PLANNING - E_REQUIRED, "position_with_plans": DP_WITH_PLANS,
                                        "velocity": DETOUR_DV, "acceleration": DETOUR_DA}},
        # A fleet stopped for an obstacle arrives late: it is given END_MARGIN_S past the plan.
        "simulation": {"mode": "lockstep", "seed": seed, "start_time": START_TIME, "end_margin": END_MARGIN_S,
                       "noise": {"position": 0.02, "velocity": 0.05, "attitude_deg": 0.5, "rate": 0.01},
                       "delay": 0.02},
    }


def obstacle(oid, radius, position, velocity=(0.0, 0.0, 0.0), appear_at=0.0):
    return {"id": oid, "radius": round(radius, 3), "position": [round(float(c), 3) for c in position],
            "velocity": [round(float(c), 3) for c in velocity], "appear_at": round(max(0.0, appear_at), 3)}


def moving_towards(oid, radius, hit_point, direction, speed, t_hit, lead_distance):
    """An obstacle at hit_point at t_hit, moving along unit `direction` at `speed`, appearing
    lead_distance before it (or at 0)."""
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    appear = max(0.0, t_hit - lead_distance / speed)
    start = np.asarray(hit_point) - direction * speed * (t_hit - appear)
    return obstacle(oid, radius, start, direction * speed, appear)


def generate(family, rng, sweep_start):
    """One encounter's obstacles and lanes for `family` (before the avoidability filter).
    sweep_start(lanes) gives the simulation time the sweep starts (after the planned transition)."""
    spacing = rng.uniform(4.0, 8.0)
    speed = rng.uniform(2.0, 6.0)
    detection = rng.choice([15.0, 25.0])
    along = rng.uniform(35.0, 55.0)           # where along the lanes the encounter is [m]
    lanes = Lanes(spacing, speed, along + LANE_AFTER_M)
    t0 = sweep_start(lanes)

    def t_at(x):  # when the lane vehicles are at distance x along the road
        return t0 + x / speed

    k = rng.randrange(3)
    x_hit = ROAD_X0 + along
    t_hit = t_at(along)
    lead = detection + 15.0
    obstacles = []
    if family == "static_on_lane":
        offset = rng.uniform(0.0, 1.2) * rng.choice([-1, 1])
        obstacles.append(obstacle(1, rng.uniform(0.3, 1.0), (x_hit, lanes.y(k) + offset, ALTITUDE)))
    elif family == "crossing":
        u = rng.uniform(0.5, 2.0)
        if rng.random() < 0.5:
            direction = (0.0, rng.choice([-1.0, 1.0]), 0.0)
        else:
            direction = (0.0, 0.0, rng.choice([-1.0, 1.0]))
        hit = (x_hit, lanes.y(k), ALTITUDE)
        obstacles.append(moving_towards(1, rng.uniform(0.3, 0.8), hit, direction, u,
                                        t_hit + rng.uniform(-0.5, 0.5), min(12.0, u * (t_hit - 1.0))))
    elif family == "head_on":
        u = rng.uniform(0.5, 2.0)
        hit = (x_hit, lanes.y(k) + rng.uniform(-0.8, 0.8), ALTITUDE)
        obstacles.append(moving_towards(1, rng.uniform(0.3, 0.8), hit, (-1.0, 0.0, 0.0), u, t_hit, 10.0))
    elif family == "static_between":
        k = rng.randrange(2)
        y = 0.5 * (lanes.y(k) + lanes.y(k + 1)) + rng.uniform(-0.3, 0.3)
        radius = spacing / 2.0 - D_SAFE + rng.uniform(0.3, 0.9)
        obstacles.append(obstacle(1, radius, (x_hit, y, ALTITUDE)))
    elif family == "two_at_once":
        u = rng.uniform(0.5, 2.0)
        direction = (0.0, 0.0, rng.choice([-1.0, 1.0]))
        obstacles.append(moving_towards(1, rng.uniform(0.3, 0.8), (x_hit, lanes.y(k), ALTITUDE), direction, u,
                                        t_hit + rng.uniform(-0.5, 0.5), min(12.0, u * (t_hit - 1.0))))
        j = rng.choice([i for i in range(3) if i != k])
        x2 = along + rng.uniform(-8.0, 8.0)
        obstacles.append(obstacle(2, rng.uniform(0.3, 1.0),
                                  (ROAD_X0 + x2, lanes.y(j) + rng.uniform(-1.0, 1.0), ALTITUDE)))
    elif family == "overtaken":
        if rng.random() < 0.5:  # slow, along the lane
            u = rng.uniform(0.3, 0.5) * speed
            direction = (1.0, 0.0, 0.0)
        else:                   # oblique, 20-45 degrees off the lane
            u = rng.uniform(0.3, 0.6) * speed
            angle = math.radians(rng.uniform(20.0, 45.0)) * rng.choice([-1, 1])
            direction = (math.cos(angle), math.sin(angle), 0.0)
        hit = (x_hit, lanes.y(k) + rng.uniform(-0.5, 0.5), ALTITUDE)
        obstacles.append(moving_towards(1, rng.uniform(0.3, 0.8), hit, direction, u, t_hit, 8.0))
    else:
        raise ValueError(family)
    return lanes, detection, obstacles


def sidestep(tau, room, accel, speed):
    """Lateral offset at times tau of a rest-to-rest move to `room` at |a| <= accel, |v| <= speed."""
    t_ramp = min(speed / accel, math.sqrt(room / accel))
    v_top = accel * t_ramp
    d_ramp = 0.5 * accel * t_ramp * t_ramp
    t_cruise = max(0.0, (room - 2.0 * d_ramp) / v_top)
    t_total = 2.0 * t_ramp + t_cruise
    tau = np.asarray(tau, float)
    out = np.where(tau < t_ramp, 0.5 * accel * tau * tau,
                   np.where(tau < t_ramp + t_cruise, d_ramp + v_top * (tau - t_ramp),
                            room - 0.5 * accel * np.clip(t_total - tau, 0.0, None) ** 2))
    return np.where(tau >= t_total, room, out)


def obstacle_at(o, t):
    """True centre of obstacle o at times t (array), NaN before it appears."""
    p = np.asarray(o["position"], float)
    v = np.asarray(o["velocity"], float)
    t = np.asarray(t, float)
    out = p[None, :] + (t - o["appear_at"])[:, None] * v[None, :]
    out[t < o["appear_at"]] = np.nan
    return out


def keeps_off_hover_points(lanes, obstacles, sweep_start_time, lead, dt=0.05):
    """Whether no obstacle comes near the points the vehicles hover at — their start points before
    the sweep, their lanes' ends after it, until the run ends: an encounter is about the flight."""
    t_end = sweep_start_time + lanes.length / lanes.speed
    before = np.arange(0.0, sweep_start_time, dt)
    after = np.arange(t_end, t_end + END_MARGIN_S + 1.0, dt)
    for k in range(3):
        for t, point in ((before, (ROAD_X0 - lead, lanes.y(k), ALTITUDE)),
                         (after, (ROAD_X0 + lanes.length, lanes.y(k), ALTITUDE))):
            for o in obstacles:
                d = np.linalg.norm(obstacle_at(o, t) - np.asarray(point), axis=1)
                if np.nanmin(d, initial=np.inf) < D_SAFE + o["radius"] + HOVER_MARGIN:
                    return False
    return True


def avoidable(lanes, detection, obstacles, sweep_start_time, dt=0.01):
    """Whether each lane vehicle can keep d_safe from each obstacle by braking at a_d_max from
    detection, or by a sidestep at a_d_max within the room its neighbours leave."""
    t_end = sweep_start_time + lanes.length / lanes.speed
    t = np.arange(sweep_start_time, t_end, dt)
    for k in range(3):
        nominal = np.stack([ROAD_X0 + lanes.speed * (t - sweep_start_time), np.full_like(t, lanes.y(k)),
                            np.full_like(t, ALTITUDE)], axis=1)
        for o in obstacles:
            po = obstacle_at(o, t)
            d = np.linalg.norm(nominal - po, axis=1)
            need = D_SAFE + o["radius"] + AVOIDABLE_MARGIN
            if not np.nanmin(d) < need:
                continue  # never in conflict
            seen = np.where(d <= detection)[0]
            if len(seen) == 0:
                return False  # in conflict without ever being sensed
            i0 = seen[0]
            tau = np.clip(t - t[i0], 0.0, None)
            # Brake along the lane to a stop.
            t_stop = lanes.speed / A_BRAKE
            s = np.where(tau < t_stop, lanes.speed * tau - 0.5 * A_BRAKE * tau * tau,
                         0.5 * lanes.speed * t_stop)
            braked = nominal.copy()
            braked[:, 0] = nominal[i0, 0] + np.where(t >= t[i0], s, lanes.speed * (t - t[i0]))
            if np.nanmin(np.linalg.norm(braked - po, axis=1)) >= need:
                continue
            # Sidestep within the mission's detour bounds (dv, da: max_deviation) to a lateral
            # offset within the room: half the gap to a neighbour's lane less E and the fleet
            # margin, or DP_WITH_PLANS outwards.
            ok = False
            for sign in (-1.0, 1.0):
                neighbour = k + int(sign)
                room = DP_WITH_PLANS if neighbour < 0 or neighbour > 2 else \
                    0.5 * (lanes.spacing - E_REQUIRED - FLEET_MARGIN)
                if room <= 0.0:
                    continue
                lateral = sidestep(tau, room, DETOUR_DA, DETOUR_DV)
                stepped = nominal.copy()
                stepped[:, 1] += sign * lateral
                if np.nanmin(np.linalg.norm(stepped - po, axis=1)) >= need:
                    ok = True
                    break
            if not ok:
                return False
    return True


# ---------------------------------------------------------------------------------------------
# Flying and measuring


def run(cmd, log_path, timeout):
    with open(log_path, "w") as log:
        try:
            return subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return 124


def transition_time(mission, work, domain):
    """The planned transition's duration (plan.json), for timing the obstacles."""
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, "probe.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(mission, f, sort_keys=False)
    plan = os.path.join(work, "probe_plan.json")
    bin_dir = os.environ.get("FLEET_BIN", os.path.join(ROOT, "build", "bin"))
    rc = run([os.path.join(bin_dir, "fleet_planner"), "--mission", path, "--export", plan, "--no-publish",
              "--log-level", "error"], os.path.join(work, "probe.log"), 120)
    if rc != 0 or not os.path.exists(plan):
        return None
    with open(plan) as f:
        data = json.load(f)
    return float(data["vehicles"][0]["segments"][0]["duration"])


def measure(run_dir, mission):
    """Figures of one flown run from its true states."""
    out = {"ok": False}
    states = os.path.join(run_dir, "states.csv")
    summary_path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(states) or not os.path.exists(summary_path):
        return out
    data = np.genfromtxt(states, delimiter=",", names=True)
    if data.size == 0:
        return out
    with open(summary_path) as f:
        summary = json.load(f)
    t, ids = data["t"], data["id"].astype(int)
    p = np.stack([data["px"], data["py"], data["pz"]], axis=1)
    clearance = math.inf
    where = None
    for o in mission.get("obstacles", []):
        d = np.linalg.norm(p - obstacle_at(o, t), axis=1) - o["radius"]
        if np.all(np.isnan(d)):
            continue
        i = int(np.nanargmin(d))
        if d[i] < clearance:
            clearance, where = float(d[i]), (int(ids[i]), o["id"], float(t[i]))
    # Pairwise separation, tick by tick (rows of one tick share t).
    separation = math.inf
    vehicles = sorted(set(ids.tolist()))
    by_id = {v: (t[ids == v], p[ids == v]) for v in vehicles}
    for a in range(len(vehicles)):
        for b in range(a + 1, len(vehicles)):
            ta, pa = by_id[vehicles[a]]
            tb, pb = by_id[vehicles[b]]
            common, ia, ib = np.intersect1d(ta, tb, return_indices=True)
            if len(common):
                separation = min(separation, float(np.min(np.linalg.norm(pa[ia] - pb[ib], axis=1))))
    verdicts = summary.get("verdicts", summary)
    out.update(ok=True, clearance=clearance, where=where, separation=separation,
               all_arrived=bool(find_key(summary, "all_arrived")), mission_ok=bool(find_key(summary, "mission_ok")))
    return out


def find_key(tree, key):
    if isinstance(tree, dict):
        if key in tree:
            return tree[key]
        for v in tree.values():
            found = find_key(v, key)
            if found is not None:
                return found
    return None


def fly(mission, run_dir, domain):
    shutil.rmtree(run_dir, ignore_errors=True)
    os.makedirs(run_dir)
    path = os.path.join(run_dir, "encounter.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(mission, f, sort_keys=False)
    cmd = [os.path.join(ROOT, "scripts", "run_mission.sh"), path, "--out", run_dir, "--no-plot", "--lockstep",
           "--domain", str(domain), "--wall-timeout", str(WALL_TIMEOUT_S), "--log-level", "warn"]
    rc = run(cmd, run_dir + ".console.log", WALL_TIMEOUT_S + 60)
    figures = measure(run_dir, mission)
    figures["rc"] = rc
    return figures


def encounter_missions(args, seed, family, work, domain):
    """The encounter of this seed and family: (mission on, mission off, description) or None."""
    rng = random.Random(f"{family}:{seed}")
    cache = {}

    def sweep_start(lanes):
        key = (round(lanes.spacing, 3), round(lanes.speed, 3), round(lanes.length, 3))
        if key not in cache:
            probe = base_mission("probe", lanes, 15.0, seed)
            cache[key] = transition_time(probe, work, domain)
        t1 = cache[key]
        return math.nan if t1 is None else START_TIME + t1

    for attempt in range(50):
        lanes, detection, obstacles = generate(family, rng, sweep_start)
        t0 = sweep_start(lanes)
        if math.isnan(t0):
            continue
        if not avoidable(lanes, detection, obstacles, t0):
            continue
        if not keeps_off_hover_points(lanes, obstacles, t0, start_lead(lanes)):
            continue
        name = f"{family}_{seed}"
        on = base_mission(name, lanes, detection, seed)
        on["obstacles"] = obstacles
        off = copy.deepcopy(on)
        off["avoidance"]["enabled"] = False
        return on, off, {"spacing": lanes.spacing, "speed": lanes.speed, "detection": detection, "attempts": attempt + 1}
    return None


def mission_file_runs(args, seed):
    with open(args.mission) as f:
        on = yaml.safe_load(f)
    base = os.path.dirname(os.path.abspath(args.mission))
    plan = on.get("mission", {}).get("plan")
    if plan and not os.path.isabs(plan):
        on["mission"]["plan"] = os.path.join(base, plan)
    on.setdefault("simulation", {})["seed"] = seed
    on.setdefault("network", {})["seed"] = seed
    on["simulation"]["mode"] = "lockstep"
    off = copy.deepcopy(on)
    off.setdefault("avoidance", {})["enabled"] = False
    return on, off, {}


def one_encounter(args, seed, family, slot):
    domain = args.domain_base + (0 if args.one_domain else slot)
    name = f"{family}_{seed}"
    work = os.path.join(args.out, "runs", name)
    os.makedirs(work, exist_ok=True)
    made = mission_file_runs(args, seed) if args.mission else encounter_missions(args, seed, family, work, domain)
    if made is None:
        return {"family": family, "seed": seed, "generated": False}
    on, off, info = made
    row = {"family": family, "seed": seed, "generated": True, **info}
    for label, mission in (("on", on), ("off", off)):
        figures = fly(mission, os.path.join(work, label), domain)
        for key, value in figures.items():
            row[f"{key}_{label}"] = value
    if not args.keep_runs and row.get("ok_on") and row.get("ok_off"):
        for label in ("on", "off"):
            for big in ("states.csv", "guidance.csv", "obstacles.csv"):
                try:
                    os.remove(os.path.join(work, label, big))
                except OSError:
                    pass
    return row


# ---------------------------------------------------------------------------------------------
# Report


def verdicts(row):
    ok = row.get("ok_on") and row.get("ok_off")
    if not ok:
        return None
    on, off = row["clearance_on"], row["clearance_off"]
    return {
        "collision_on": on < 0.0, "collision_off": off < 0.0,
        "inside_on": on < D_SAFE, "inside_off": off < D_SAFE,
        "sep_on": row["separation_on"] < E_REQUIRED, "sep_off": row["separation_off"] < E_REQUIRED,
        "closer_on": on < off - CLOSER_TOLERANCE,
        "arrived_on": row["all_arrived_on"], "mission_ok_on": row["mission_ok_on"],
    }


def report(rows, out_dir):
    flown = [(r, verdicts(r)) for r in rows if r.get("generated")]
    flown = [(r, v) for r, v in flown if v is not None]
    failed_runs = [r for r in rows if r.get("generated") and verdicts(r) is None]
    lines = ["| family | cases | collisions on / off | inside d_safe on / off | separation < E on / off | "
             "closer on | all arrived (on) | mission_ok (on) |", "|---|---|---|---|---|---|---|---|"]
    groups = sorted({r["family"] for r, _ in flown}, key=lambda f: FAMILIES.index(f) if f in FAMILIES else 99)

    def line(name, items):
        n = len(items)
        c = lambda key: sum(1 for _, v in items if v[key])
        return (f"| {name} | {n} | {c('collision_on')} / {c('collision_off')} | {c('inside_on')} / {c('inside_off')} | "
                f"{c('sep_on')} / {c('sep_off')} | {c('closer_on')} | {c('arrived_on')}/{n} | {c('mission_ok_on')}/{n} |")

    for g in groups:
        lines.append(line(g, [(r, v) for r, v in flown if r["family"] == g]))
    lines.append(line("**total**", flown))
    n = len(flown)
    summary = []
    for key, label in (("collision_on", "collisions (on)"), ("inside_on", "inside d_safe (on)"),
                       ("sep_on", "separation < E (on)"), ("closer_on", "closer on than off"),
                       ("arrived_on", "all arrived (on)"), ("mission_ok_on", "mission_ok (on)"),
                       ("inside_off", "inside d_safe (control, off)")):
        k = sum(1 for _, v in flown if v[key])
        lo, hi = wilson(k, n)
        summary.append(f"- {label}: {k}/{n} = {100.0 * k / max(n, 1):.1f} % (Wilson 95 %: {100 * lo:.1f}-{100 * hi:.1f} %)")
    text = "\n".join(lines) + "\n\n" + "\n".join(summary) + "\n"
    if failed_runs:
        text += f"\nRuns without figures (a process failed, see runs/*/*.console.log): " + \
                ", ".join(f"{r['family']}_{r['seed']}" for r in failed_runs) + "\n"
    not_generated = [r for r in rows if not r.get("generated")]
    if not_generated:
        text += f"\nEncounters not generated (no avoidable draw, or no plan): {len(not_generated)}\n"
    bad = [(r, v) for r, v in flown if v["inside_on"] or v["sep_on"] or v["closer_on"] or not v["arrived_on"]]
    if bad:
        text += "\nEncounters that miss a target (clearance on / off, separation on, arrived on):\n"
        for r, v in bad:
            text += (f"- {r['family']}_{r['seed']}: {r['clearance_on']:.3f} / {r['clearance_off']:.3f} m "
                     f"(vehicle, obstacle, t: {r.get('where_on')}), {r['separation_on']:.2f} m, "
                     f"{'arrived' if v['arrived_on'] else 'NOT all arrived'}\n")
    with open(os.path.join(out_dir, "campaign.md"), "w") as f:
        f.write(text)
    keys = sorted({k for r in rows for k in r})
    with open(os.path.join(out_dir, "campaign.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys)
        writer.writeheader()
        for r in rows:
            writer.writerow(r)
    histogram(flown, out_dir)
    # The encounters must be real: most control runs (avoidance off) come within d_safe.
    control_conflicts = sum(1 for _, v in flown if v["inside_off"])
    targets_met = n > 0 and control_conflicts >= CONTROL_CONFLICT_FRACTION * n and not failed_runs and all(
        not v["collision_on"] and not v["inside_on"] and not v["sep_on"] and not v["closer_on"] for _, v in flown) and \
        sum(1 for _, v in flown if v["arrived_on"]) >= ARRIVED_TARGET * n
    return text, targets_met, n


def histogram(flown, out_dir):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    on = [r["clearance_on"] for r, _ in flown]
    off = [r["clearance_off"] for r, _ in flown]
    if not on:
        return
    fig, ax = plt.subplots(figsize=(8, 4.5))
    lo = min(min(on), min(off), -1.0)
    hi = max(max(on), max(off), 3.0)
    bins = np.linspace(lo, hi, 40)
    ax.hist(off, bins=bins, alpha=0.5, label="avoidance off (control)", color="tab:red")
    ax.hist(on, bins=bins, alpha=0.6, label="avoidance on", color="tab:blue")
    ax.axvline(D_SAFE, color="k", linestyle="--", label="d_safe")
    ax.axvline(0.0, color="tab:red", linestyle=":", label="surface (collision)")
    ax.set_xlabel("least clearance to an obstacle's surface over the encounter [m] (true states)")
    ax.set_ylabel("encounters")
    ax.set_title(f"Avoidance campaign: {len(on)} encounters")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "clearance_histogram.png"), dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, required=True, help="encounters per family (or runs of --mission)")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--families", default=",".join(FAMILIES))
    parser.add_argument("--mission", help="fly this mission file with seeds instead of generated encounters")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default=os.path.join(ROOT, "runs", "campaign"))
    parser.add_argument("--domain-base", type=int, default=180, help="run j uses domain D + j (slot)")
    parser.add_argument("--keep-runs", action="store_true", help="keep every run's states.csv")
    parser.add_argument("--one-domain", action="store_true",
                        help="every job on domain D, kept apart by the runs' identities (leased for the campaign)")
    args = parser.parse_args()
    families = ["mission"] if args.mission else [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in FAMILIES and f != "mission"]
    if unknown or args.seeds < 1 or args.jobs < 1 or not (0 <= args.domain_base and args.domain_base + args.jobs <= 232):
        print(f"campaign: bad arguments (unknown families {unknown}, seeds >= 1, jobs >= 1, "
              f"domains {args.domain_base}..{args.domain_base + args.jobs - 1} within [0, 232])", file=sys.stderr)
        return 2
    if args.mission and not os.path.exists(args.mission):
        print(f"campaign: mission file {args.mission} does not exist", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    if args.one_domain:
        # Held for the campaign, whose launchers then share it (a launcher refuses a domain that
        # another run on this host holds, unless its own caller does).
        sys.path.insert(0, os.path.join(ROOT, "scripts"))
        import launch  # noqa: E402
        lease = launch.try_lease(args.domain_base, launch.lock_dir(os.environ))  # noqa: F841 (held until exit)
        if lease is None:
            print(f"campaign: domain {args.domain_base} is held by another run on this host", file=sys.stderr)
            return 2
    work = [(s, f) for s in range(args.first_seed, args.first_seed + args.seeds) for f in families]
    rows = []
    free_slots = list(range(args.jobs))
    print(f"campaign: {len(work)} encounters, each flown with avoidance on and off, {args.jobs} at a time -> {args.out}",
          flush=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        pending = {}
        queue = list(work)
        while queue or pending:
            while queue and free_slots:
                seed, family = queue.pop(0)
                slot = free_slots.pop(0)
                pending[pool.submit(one_encounter, args, seed, family, slot)] = (slot, seed, family)
            done, _ = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
            for future in done:
                slot, seed, family = pending.pop(future)
                free_slots.append(slot)
                row = future.result()
                rows.append(row)
                v = verdicts(row) if row.get("generated") else None
                status = "not generated" if not row.get("generated") else (
                    "no figures" if v is None else
                    f"clearance on {row['clearance_on']:.2f} m / off {row['clearance_off']:.2f} m, "
                    f"separation {row['separation_on']:.2f} m, {'arrived' if v['arrived_on'] else 'not all arrived'}")
                print(f"  [{len(rows)}/{len(work)}] {family}_{seed}: {status}", flush=True)
    rows.sort(key=lambda r: (FAMILIES.index(r["family"]) if r["family"] in FAMILIES else 99, r["seed"]))
    text, met, n = report(rows, args.out)
    print(text)
    print(f"campaign: {n} encounters flown; targets {'met' if met else 'NOT met'}; table in {args.out}/campaign.md")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
