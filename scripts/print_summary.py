#!/usr/bin/python3
"""Prints a run's summary.json for a person; exit 0 mission ok, 3 completed with a vehicle lost, 1 failed."""
import json
import sys


def fmt(x, unit="", digits=3):
    return "n/a" if x is None else f"{x:.{digits}f}{unit}"


def main(path):
    with open(path) as f:
        s = json.load(f)
    v = s["verdicts"]
    print(f"mission {s['mission']}: {'completed' if s['completed'] else 'NOT completed'}")
    print(f"  min inter-vehicle distance {fmt(s['min_inter_vehicle_distance'], ' m')}"
          f" (required {s['required_separation']} m)")
    print(f"  max path-following error after {s['settle_time']} s: {fmt(s['max_path_error_after_settle'], ' m')}")
    w = s.get("figures_window", {})
    print(f"  coordination error (Eq. 26, gamma) max {fmt(s['max_coordination_error'])},"
          f" final {fmt(s['final_coordination_error'])} over {s.get('coordination_ticks_used', 'n/a')} ticks")
    print(f"  progress error (true states) max {fmt(s.get('max_progress_error'))},"
          f" final {fmt(s.get('final_progress_error'))} over {s.get('progress_ticks_used', 'n/a')} ticks")
    print(f"  arrival spread {fmt(s['arrival_spread'], ' s')} (vehicles within {fmt(s.get('arrival_radius'), ' m', 2)}"
          f" of their final point), gamma arrival spread {fmt(s.get('gamma_arrival_spread'), ' s')}")
    n = s.get("network", {})
    if "pe_mu" in n:
        print(f"  network: loss {n['loss']}, delay {n['delay_ticks']} ticks; PE-like mu over"
              f" T = {fmt(n['pe_window_T'], ' s')}: configured {fmt(n['pe_mu'], '', 4)},"
              f" measured {fmt(n.get('measured_mu'), '', 4)} (over {fmt(n.get('measured_interval'), ' s', 2)});"
              f" coordination rate guaranteed {fmt(n['guaranteed_rate'], ' 1/s', 4)},"
              f" measured {fmt(n['measured_rate'], ' 1/s', 4)}")
    print(f"  max speed {fmt(s['max_speed'], ' m/s', 2)}, max acceleration {fmt(s['max_acceleration'], ' m/s2', 2)}"
          f" (simulation time {fmt(w.get('from'), '', 2)} to {fmt(w.get('to'), ' s', 2)})")
    if s.get("obstacles"):
        at = s.get("min_obstacle_distance_at") or {}
        where = (f" (UAV {at['vehicle']}, obstacle {at['obstacle']}, t = {at['t']:.2f} s)" if at else "")
        counted = "" if s.get("avoidance_enabled", True) else "; avoidance off: a control run, not in mission_ok"
        print(f"  min obstacle clearance (to the surface) {fmt(s.get('min_obstacle_distance'), ' m')}{where}"
              f" (d_safe {s.get('d_safe')} m{counted})")
        for o in s["obstacles"]:
            per = ", ".join(f"UAV {b['vehicle']} {fmt(b['min_clearance'], ' m', 2)}" for b in o["by_vehicle"])
            print(f"    obstacle {o['id']} (radius {o['radius']} m): {per or 'never present'}")
    print("  vehicle  arrival[s]  delay[s]  gamma arrival[s]  gamma delay[s]  closest[m]  max e_p[s>settle]  final e_p  lost")
    for x in s["vehicles"]:
        print(f"  {x['id']:>7}  {fmt(x['arrival_time'], '', 2):>10}  {fmt(x['arrival_delay'], '', 2):>8}"
              f"  {fmt(x.get('gamma_arrival_time'), '', 2):>16}  {fmt(x.get('gamma_arrival_delay'), '', 2):>14}"
              f"  {fmt(x.get('closest_to_final_point'), '', 2):>10}"
              f"  {fmt(x['max_path_error_after_settle']):>17}  {fmt(x['final_path_error']):>9}"
              f"  {'at %.2f s' % x['lost_at'] if x['lost'] else '-'}")
    print("  verdicts: " + ", ".join(f"{k}={'n/a' if ok is None else 'yes' if ok else 'NO'}" for k, ok in v.items()))
    if v["mission_ok"]:
        return 0
    # obstacle_clearance_ok: None without obstacles; counted only with avoidance on (summary.json)
    clearance_ok = v.get("obstacle_clearance_ok") is not False or not s.get("avoidance_enabled", True)
    only_loss = (v["completed"] and v["separation_ok"] and v["all_arrived"] and clearance_ok
                 and not v["no_vehicle_lost"])
    return 3 if only_loss else 1


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: print_summary.py RUNDIR/summary.json")
    sys.exit(main(sys.argv[1]))
