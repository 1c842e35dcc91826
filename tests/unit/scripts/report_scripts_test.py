#!/usr/bin/python3
"""scripts/print_summary.py and scripts/plot_run.py on a small hand-made road-search run whose
figures are known by hand (no DDS, no build products): three vehicles side by side on lanes 4 m
apart with 6 m footprints (2 m of overlap), the middle one 5 m behind over part of the sweep
(6 - sqrt(4^2 + 5^2) = -0.403 m), the left one on a points-of-interest detour.

Usage: report_scripts_test.py --root REPO [--work DIR]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = None
WORK = None
PYTHON = "/usr/bin/python3"

START = 1.0       # mission start [s] (simulation time)
T1, T2 = 5.0, 10.0  # transition, sweep durations [s]
SPEED = 4.0       # [m/s]
LANE = 4.0        # lateral spacing [m]
FOOTPRINT = 6.0   # [m]
DT = 0.1          # row period [s]
LAG = (8.0, 9.0)  # mission time the middle vehicle is 5 m behind
DETOUR = (11.0, 13.0)  # planning time of vehicle 3's points-of-interest detour


def straight(p0, p1, T):
    return {"duration": T, "spatial": [[p0[i] + k / 5 * (p1[i] - p0[i]) for i in range(3)] for k in range(6)],
            "timing": [1 / T, 1 / T, 1 / T]}


def write_run(run_dir):
    """states.csv, guidance.csv, obstacles.csv, plan.json, mission.yaml, summary.json."""
    os.makedirs(run_dir, exist_ok=True)
    lanes = {1: -LANE, 2: 0.0, 3: LANE}
    plan = {"format": "fleet-plan/1", "status": "optimal", "vehicles": []}
    for vid, y in lanes.items():
        v = {"id": vid, "limits": {"v_d_max": 6.76, "a_d_max": 4.28},
             "segments": [straight((-20, y, 10), (0, y, 10), T1), straight((0, y, 10), (40, y, 10), T2)]}
        if vid == 3:
            v["detours"] = [{"start": DETOUR[0], "duration": DETOUR[1] - DETOUR[0],
                             "offset": [[0, 0, 0]] * 3 + [[0, 6, 0]] * 2 + [[0, 0, 0]] * 3}]
        plan["vehicles"].append(v)
    with open(os.path.join(run_dir, "plan.json"), "w") as f:
        json.dump(plan, f)
    with open(os.path.join(run_dir, "states.csv"), "w") as s, open(os.path.join(run_dir, "guidance.csv"), "w") as g:
        s.write("t,id,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,alive\n")
        g.write("t,id,gamma,gamma_dot,gamma_dot_d,pcx,pcy,pcz,vcx,vcy,vcz,mode,path_error,plan_id,gamma_ddot,neighbours\n")
        for k in range(int(18.0 / DT) + 1):
            m = k * DT
            for vid, y in lanes.items():
                x = -20 + SPEED * min(max(m, 0.0), T1 + T2)
                if vid == 2 and LAG[0] - 1e-9 <= m <= LAG[1] + 1e-9:
                    x -= 5.0
                py = y + (3.0 if vid == 3 and DETOUR[0] <= m <= DETOUR[1] else 0.0)
                s.write(f"{START + m:.3f},{vid},{x:.6f},{py:.6f},10,4,0,0,1,0,0,0,0,0,0,0,0,0.5,1\n")
                g.write(f"{START + m:.3f},{vid},{m:.6f},1,1,{x:.6f},{y:.6f},10,4,0,0,following,0,1,0,\n")
    with open(os.path.join(run_dir, "obstacles.csv"), "w") as f:
        f.write("t,id,px,py,pz,radius,vx,vy,vz\n")
        for k in range(int(18.0 / DT) + 1):
            f.write(f"{START + k * DT:.3f},1,20,{10 - k * DT:.6f},10,0.5,0,-1,0\n")
    with open(os.path.join(run_dir, "mission.yaml"), "w") as f:
        f.write("mission: {name: report_scripts_test, separation: {planning: 2.0, required: 1.0}}\n"
                "vehicles:\n" + "".join(f"  - id: {vid}\n" for vid in lanes) +
                f"road: {{centreline: [[0, 0], [60, 0]], altitude: 10, lateral_spacing: {LANE}, "
                f"footprint_width: {FOOTPRINT}}}\n"
                "points_of_interest:\n  - {id: 1, vehicle: 3, position: [26, 9, 10], radius: 1.0}\n")
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        json.dump(summary(), f)


def summary(footprint_ok=False):
    """A summary.json as run_summary writes it (the fields print_summary reads)."""
    gap = FOOTPRINT - math.hypot(LANE, 5.0)
    vehicles = [{"id": i, "lost": False, "arrival_time": 15.0, "arrival_delay": 0.0, "gamma_arrival_time": 15.0,
                 "gamma_arrival_delay": 0.0, "closest_to_final_point": 0.01, "max_path_error_after_settle": 0.02,
                 "final_path_error": 0.01, "max_speed": 4.0 + i, "max_acceleration": 1.0,
                 "limits": {"v_d_max": 6.76, "a_d_max": 4.28, "v_max": 6.5, "a_max": 12.0}} for i in (1, 2, 3)]
    pair = {"pair": [1, 2], "min": gap, "t": START + LAG[0], "mean": 1.9, "fraction_positive": 0.9, "ticks_used": 101,
            "excused_s": 0.0, "excused_windows": []}
    return {
        "mission": "report_scripts_test", "completed": True, "mission_start": START, "settle_time": 4.0,
        "figures_window": {"from": START, "to": 19.0}, "min_inter_vehicle_distance": 4.0,
        "min_inter_vehicle_distance_at": {"t": 3.0, "pair": [1, 2]}, "required_separation": 1.0,
        "max_coordination_error": 0.01, "final_coordination_error": 0.001, "coordination_ticks_used": 180,
        "max_progress_error": 0.01, "final_progress_error": 0.0, "progress_ticks_used": 150,
        "arrival_radius": 0.5, "arrival_spread": 0.0, "gamma_arrival_spread": 0.0,
        "max_path_error_after_settle": 0.02, "max_speed": 7.0, "max_acceleration": 1.0,
        "min_obstacle_distance": 2.0, "min_obstacle_distance_at": {"t": 6.0, "vehicle": 1, "obstacle": 1},
        "d_safe": 1.0, "avoidance_enabled": True,
        "obstacles": [{"id": 1, "radius": 0.5, "by_vehicle": [{"vehicle": 1, "min_clearance": 2.0, "t": 6.0}]}],
        "footprint_overlap": {"footprint_width": FOOTPRINT, "lateral_spacing": LANE,
                              "sweep_window": {"from": START + T1, "to": START + T1 + T2},
                              "min": gap, "min_at": {"t": START + LAG[0], "pair": [1, 2]}, "ticks_used": 181,
                              "pairs": [pair, dict(pair, pair=[2, 3], excused_s=2.0, ticks_used=80)]},
        "sweep_station_spread": {"max": 5.0, "t": START + LAG[0], "ticks_used": 101},
        "vehicles_lost": [], "vehicles": vehicles, "network": {},
        "bounds": {"path_error_after_settle": 0.3, "final_coordination_error": 0.05, "arrival_spread": 0.2},
        "mission_ok_counts": ["separation_ok", "all_arrived", "no_vehicle_lost", "completed", "obstacle_clearance_ok",
                              "footprint_overlap_ok"],
        "verdicts": {"separation_ok": True, "all_arrived": True, "no_vehicle_lost": True, "completed": True,
                     "obstacle_clearance_ok": True, "footprint_overlap_ok": footprint_ok, "speed_within_v_max": False,
                     "acceleration_within_a_max": True, "path_following_ok": True, "coordination_ok": True,
                     "arrival_spread_ok": True, "mission_ok": footprint_ok},
    }


def run(*args):
    return subprocess.run([PYTHON, *args], capture_output=True, text=True, timeout=300)


class PrintSummaryTest(unittest.TestCase):
    def print_summary(self, s):
        path = os.path.join(WORK, "summary_print.json")
        with open(path, "w") as f:
            json.dump(s, f)
        return run(os.path.join(ROOT, "scripts", "print_summary.py"), path)

    def test_every_figure_has_its_verdict(self):
        r = self.print_summary(summary(footprint_ok=False))
        out = r.stdout
        self.assertEqual(r.returncode, 1, out + r.stderr)
        lines = {key: next((line for line in out.splitlines() if key in line), "") for key in (
            "min inter-vehicle distance", "max path-following error", "coordination error (Eq. 26",
            "arrival spread", "max speed", "max acceleration", "min obstacle clearance", "footprint overlap (",
            "overall:")}
        for key, line in lines.items():
            self.assertTrue(line, f"no line with {key!r} in:\n{out}")
        self.assertTrue(lines["min inter-vehicle distance"].endswith("PASS"), lines)
        self.assertIn("FAIL", lines["footprint overlap ("])
        self.assertIn("-0.403 m", lines["footprint overlap ("])
        # Vehicle 3 at 7 m/s over its 6.5 m/s v_max: the worst against its own limit, informative.
        self.assertIn("UAV 3: 7.00 m/s of its v_max 6.5 m/s", lines["max speed"])
        self.assertTrue(lines["max speed"].endswith("FAIL, informative"), lines["max speed"])
        self.assertTrue(lines["max path-following error"].endswith("PASS, informative"))
        self.assertIn("UAV 2-3: min", out)
        self.assertIn("excused (points of interest) 2.00 s", out)
        self.assertIn("along-road station spread max 5.000 m", out)
        self.assertTrue(lines["overall:"].strip().startswith("overall: FAIL"), lines["overall:"])
        self.assertIn("failed: footprint_overlap_ok", lines["overall:"])
        self.assertIn("informative FAIL: speed_within_v_max", lines["overall:"])

    def test_a_passing_road_run_exits_0(self):
        r = self.print_summary(summary(footprint_ok=True))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("overall: PASS", r.stdout)

    def test_an_older_summary_still_prints(self):
        s = summary(footprint_ok=True)
        for key in ("footprint_overlap", "sweep_station_spread", "bounds", "mission_ok_counts"):
            del s[key]
        for key in ("footprint_overlap_ok", "speed_within_v_max", "acceleration_within_a_max", "path_following_ok",
                    "coordination_ok", "arrival_spread_ok"):
            del s["verdicts"][key]
        for x in s["vehicles"]:
            del x["limits"]
        r = self.print_summary(s)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertNotIn("footprint", r.stdout)
        self.assertIn("max speed 7.00 m/s", r.stdout)


class PlotRunTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.run_dir = os.path.join(WORK, "run")
        shutil.rmtree(cls.run_dir, ignore_errors=True)
        write_run(cls.run_dir)
        sys.path.insert(0, os.path.join(ROOT, "scripts"))
        import plot_run  # noqa: E402
        cls.plot_run = plot_run

    def test_overlap_from_the_true_states(self):
        p = self.plot_run
        states = p.by_vehicle(p.read_csv(os.path.join(self.run_dir, "states.csv")))
        guidance = p.by_vehicle(p.read_csv(os.path.join(self.run_dir, "guidance.csv")))
        plan = p.read_json(os.path.join(self.run_dir, "plan.json"))
        mission = p.read_mission(self.run_dir)
        order = p.vehicle_order(mission, states)
        self.assertEqual(order, [1, 2, 3])
        road = p.Road(mission["road"], len(order))
        sweep = p.sweep_plan_time(plan)
        self.assertEqual(sweep, (T1, T1 + T2))
        overlaps = p.footprint_overlaps(states, p.plan_times(states, guidance, START), order, road, sweep,
                                        p.detour_windows(plan))
        t, o, counted = overlaps[(1, 2)]
        self.assertEqual(len(t), 101)  # mission time 5.0 ... 15.0
        self.assertAlmostEqual(o[counted].min(), FOOTPRINT - math.hypot(LANE, 5.0), places=5)
        self.assertAlmostEqual(max(o), FOOTPRINT - LANE, places=5)
        t, o, counted = overlaps[(2, 3)]
        self.assertEqual(int((~counted).sum()), 21)  # vehicle 3 excused over planning time [11, 13]
        # The detour 3 m out (7 m from vehicle 2) is in the curve, shaded, not counted.
        self.assertTrue(all(abs(x - (FOOTPRINT - LANE - 3.0)) < 1e-5 for x in o[~counted]), o[~counted])
        self.assertAlmostEqual(o[counted].min(), FOOTPRINT - math.hypot(LANE, 5.0), places=5)
        self.assertAlmostEqual(float(road.station([[12.0, 3.0]])[0]), 12.0)

    def test_plots_are_written(self):
        plots = os.path.join(self.run_dir, "plots")
        shutil.rmtree(plots, ignore_errors=True)
        r = run(os.path.join(ROOT, "scripts", "plot_run.py"), self.run_dir, "--control", self.run_dir)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        for name in ("paths_3d.png", "footprint_overlap.png", "separation.png", "path_error.png", "speeds.png",
                     "acceleration.png", "coordination.png", "obstacle_distance.png"):
            path = os.path.join(plots, name)
            self.assertTrue(os.path.exists(path) and os.path.getsize(path) > 10000, f"{name}: {r.stdout}{r.stderr}")

    def test_ground_station_tasks_are_drawn(self):
        tasked = os.path.join(WORK, "tasked")
        shutil.rmtree(tasked, ignore_errors=True)
        shutil.copytree(self.run_dir, tasked, ignore=shutil.ignore_patterns("plots"))
        with open(os.path.join(tasked, "events.csv"), "w") as f:
            f.write('t,source,event,detail\n'
                    '6.000,ground,task_sent,"task 2319075387 for vehicle 1: inspect point (20, -7, 8) radius 0.5'
                    ' at t = 6.000000 s"\n'
                    '-1.000,ground,task_sent,"task 3533876573 for vehicle 3: road road (10, 6) (20, 9.5) (30, 6)'
                    ' at the next tick"\n'
                    '-1.000,ground,task_sent,"task 17 for vehicle 2: inspect point (1, 2) at the next tick"\n'
                    '6.200,vehicle1,task_accepted,"task 2319075387: inspect leg applied at tick 620 over trajectory'
                    ' time [8, 11] s; certified: passes 0 m from the point at 9.5 s"\n'
                    '6.300,vehicle3,task_accepted,"task 3533876573: road leg applied at tick 630 over trajectory'
                    ' time [7, 12] s; certified: footprint covers 100 % of the road"\n'
                    '7.000,vehicle2,task_refused,"task 4242: the target passed the leg\'s start"\n'
                    '7.500,vehicle2,task_accepted,no task id\n'
                    '12.000,vehicle1,task_done,"task 2319075387: inspect leg flown, back on the lane at gamma = 11 s"\n'
                    '13.000,vehicle3,task_done,"task 3533876573: road leg flown, back on the lane at gamma = 12 s"\n')
        tasks = {x["id"]: x for x in self.plot_run.read_tasks(tasked)}
        self.assertEqual(sorted(tasks), [4242, 2319075387, 3533876573])  # task 17 has no valid point
        self.assertEqual(tasks[2319075387]["point"], (20.0, -7.0, 8.0))
        self.assertEqual((tasks[3533876573]["sent"], tasks[3533876573]["accepted"]), (None, 6.3))
        self.assertEqual(tasks[3533876573]["polyline"].shape, (3, 2))
        self.assertEqual((tasks[4242]["vehicle"], tasks[4242]["refused"]), (2, 7.0))
        r = run(os.path.join(ROOT, "scripts", "plot_run.py"), tasked)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        for name in ("paths_3d.png", "coordination.png", "footprint_overlap.png"):
            self.assertTrue(os.path.exists(os.path.join(tasked, "plots", name)), name)

    def test_without_a_mission_file_no_road_figure(self):
        bare = os.path.join(WORK, "bare")
        shutil.rmtree(bare, ignore_errors=True)
        shutil.copytree(self.run_dir, bare, ignore=shutil.ignore_patterns("plots", "mission.yaml"))
        r = run(os.path.join(ROOT, "scripts", "plot_run.py"), bare)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertTrue(os.path.exists(os.path.join(bare, "plots", "paths_3d.png")))
        self.assertFalse(os.path.exists(os.path.join(bare, "plots", "footprint_overlap.png")))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    parser.add_argument("--work")
    args, rest = parser.parse_known_args()
    ROOT = os.path.abspath(args.root)
    WORK = args.work or tempfile.mkdtemp(prefix="report_scripts_")
    os.makedirs(WORK, exist_ok=True)
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
