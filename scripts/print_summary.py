#!/usr/bin/python3
"""Prints a run's summary.json for a person; exit 0 mission ok, 3 completed with a vehicle lost, 1 failed.

Each figure ends with its verdict: PASS or FAIL, "n/a" where the run gives no verdict (e.g. no
obstacle ever present). Verdicts that mission_ok does not count (summary.json "mission_ok_counts":
the limits and the bounds of this stack's tests, a control run's clearance) say "informative".
"""
import json
import sys


def fmt(x, unit="", digits=3):
    return "n/a" if x is None else f"{x:.{digits}f}{unit}"


def verdict(ok, counted=True):
    """PASS / FAIL / n/a, marked informative when mission_ok does not count it."""
    word = "n/a" if ok is None else "PASS" if ok else "FAIL"
    return word if counted or ok is None else f"{word}, informative"


def worst_against_limit(vehicles, figure, limit):
    """The vehicle whose figure is the largest fraction of its own limit: (vehicle, limit)."""
    rated = [(x[figure] / x["limits"][limit], x) for x in vehicles
             if x.get("limits") and x.get(figure) is not None and x["limits"][limit] > 0]
    if not rated:
        return None, None
    _, x = max(rated, key=lambda r: r[0])
    return x, x["limits"][limit]


def main(path):
    with open(path) as f:
        s = json.load(f)
    v = s["verdicts"]
    # Older summaries have no "mission_ok_counts": then every verdict is shown as counted.
    counts = set(s.get("mission_ok_counts", v))

    def mark(name):
        return verdict(v.get(name), name in counts)

    print(f"mission {s['mission']}: {'completed' if s['completed'] else 'NOT completed'}: {mark('completed')}")
    at = s.get("min_inter_vehicle_distance_at") or {}
    where = (f" at t = {at['t']:.2f} s, UAV {at['pair'][0]}-{at['pair'][1]}"
             if at.get("pair") and s["min_inter_vehicle_distance"] is not None else "")
    print(f"  min inter-vehicle distance {fmt(s['min_inter_vehicle_distance'], ' m')}{where}"
          f" (required E = {s['required_separation']} m): {mark('separation_ok')}")
    bounds = s.get("bounds", {})
    bound = (lambda key, unit: f", bound {bounds[key]} {unit}" if key in bounds else "")
    print(f"  max path-following error after {s['settle_time']} s: {fmt(s['max_path_error_after_settle'], ' m')}"
          f"{bound('path_error_after_settle', 'm')}: {mark('path_following_ok')}")
    w = s.get("figures_window", {})
    print(f"  coordination error (Eq. 26, gamma) max {fmt(s['max_coordination_error'])},"
          f" final {fmt(s['final_coordination_error'])} over {s.get('coordination_ticks_used', 'n/a')} ticks"
          f"{bound('final_coordination_error', 's (final)')}: {mark('coordination_ok')}")
    print(f"  progress error (true states) max {fmt(s.get('max_progress_error'))},"
          f" final {fmt(s.get('final_progress_error'))} over {s.get('progress_ticks_used', 'n/a')} ticks")
    print(f"  arrival spread {fmt(s['arrival_spread'], ' s')} (vehicles within {fmt(s.get('arrival_radius'), ' m', 2)}"
          f" of their final point{bound('arrival_spread', 's')}): {mark('arrival_spread_ok')};"
          f" every vehicle arrived: {mark('all_arrived')}; gamma arrival spread {fmt(s.get('gamma_arrival_spread'), ' s')}")
    n = s.get("network", {})
    if "pe_mu" in n:
        print(f"  network: loss {n['loss']}, delay {n['delay_ticks']} ticks; PE-like mu over"
              f" T = {fmt(n['pe_window_T'], ' s')}: configured {fmt(n['pe_mu'], '', 4)},"
              f" measured {fmt(n.get('measured_mu'), '', 4)} (over {fmt(n.get('measured_interval'), ' s', 2)});"
              f" coordination rate guaranteed {fmt(n['guaranteed_rate'], ' 1/s', 4)},"
              f" measured {fmt(n['measured_rate'], ' 1/s', 4)}")
    window = f"simulation time {fmt(w.get('from'), '', 2)} to {fmt(w.get('to'), ' s', 2)}"
    for figure, limit, unit, name, verdict_name in (("max_speed", "v_max", "m/s", "speed", "speed_within_v_max"),
                                                    ("max_acceleration", "a_max", "m/s2", "acceleration",
                                                     "acceleration_within_a_max")):
        x, lim = worst_against_limit(s["vehicles"], figure, limit)
        against = f" (UAV {x['id']}: {fmt(x[figure], ' ' + unit, 2)} of its {limit} {lim:g} {unit})" if x else ""
        print(f"  max {name} {fmt(s[figure], ' ' + unit, 2)}{against}, {window}: {mark(verdict_name)}")
    if s.get("obstacles"):
        at = s.get("min_obstacle_distance_at") or {}
        where = (f" (UAV {at['vehicle']}, obstacle {at['obstacle']}, t = {at['t']:.2f} s)" if at else "")
        counted = "" if s.get("avoidance_enabled", True) else "; avoidance off: a control run, not in mission_ok"
        print(f"  min obstacle clearance (to the surface) {fmt(s.get('min_obstacle_distance'), ' m')}{where}"
              f" (d_safe {s.get('d_safe')} m{counted}): {mark('obstacle_clearance_ok')}")
        for o in s["obstacles"]:
            per = ", ".join(f"UAV {b['vehicle']} {fmt(b['min_clearance'], ' m', 2)}" for b in o["by_vehicle"])
            print(f"    obstacle {o['id']} (radius {o['radius']} m): {per or 'never present'}")
    f = s.get("footprint_overlap")
    if f:
        at = f.get("min_at") or {}
        where = f" (UAV {at['pair'][0]}-{at['pair'][1]}, t = {at['t']:.2f} s)" if at else ""
        sweep = f.get("sweep_window") or {}
        print(f"  footprint overlap (footprint {f['footprint_width']:g} m, lanes {f['lateral_spacing']:g} m apart;"
              f" sweep {fmt(sweep.get('from'), '', 2)} to {fmt(sweep.get('to'), ' s', 2)}):"
              f" min {fmt(f['min'], ' m')}{where}: {mark('footprint_overlap_ok')}")
        for p in f["pairs"]:
            share = fmt(None if p["fraction_positive"] is None else 100.0 * p["fraction_positive"], " %", 1)
            print(f"    UAV {p['pair'][0]}-{p['pair'][1]}: min {fmt(p['min'], ' m')}"
                  f"{'' if p['t'] is None else ' at t = %.2f s' % p['t']}, mean {fmt(p['mean'], ' m')},"
                  f" > 0 for {share} of {p['ticks_used']} ticks, excused (points of interest) {fmt(p['excused_s'], ' s', 2)}")
        spread = s.get("sweep_station_spread") or {}
        print(f"    along-road station spread max {fmt(spread.get('max'), ' m')}"
              f"{'' if spread.get('t') is None else ' at t = %.2f s' % spread['t']}")
    print("  vehicle  arrival[s]  delay[s]  gamma arrival[s]  gamma delay[s]  closest[m]  max e_p[s>settle]  final e_p  lost")
    for x in s["vehicles"]:
        print(f"  {x['id']:>7}  {fmt(x['arrival_time'], '', 2):>10}  {fmt(x['arrival_delay'], '', 2):>8}"
              f"  {fmt(x.get('gamma_arrival_time'), '', 2):>16}  {fmt(x.get('gamma_arrival_delay'), '', 2):>14}"
              f"  {fmt(x.get('closest_to_final_point'), '', 2):>10}"
              f"  {fmt(x['max_path_error_after_settle']):>17}  {fmt(x['final_path_error']):>9}"
              f"  {'at %.2f s' % x['lost_at'] if x['lost'] else '-'}")
    print("  verdicts: " + ", ".join(f"{k}={'n/a' if ok is None else 'yes' if ok else 'NO'}" for k, ok in v.items()))
    failed = [k for k in counts if k != "mission_ok" and v.get(k) is False]
    noted = [k for k in v if k not in counts and k != "mission_ok" and v[k] is False]
    print(f"  overall: {'PASS' if v['mission_ok'] else 'FAIL'} (mission_ok from {', '.join(sorted(counts - {'mission_ok'}))}"
          f"{'; failed: ' + ', '.join(sorted(failed)) if failed else ''})"
          f"{'; informative FAIL: ' + ', '.join(noted) if noted else ''}")
    if v["mission_ok"]:
        return 0
    # obstacle_clearance_ok: None without obstacles; counted only with avoidance on (summary.json)
    clearance_ok = v.get("obstacle_clearance_ok") is not False or not s.get("avoidance_enabled", True)
    footprint_ok = v.get("footprint_overlap_ok") is not False  # None without a road
    only_loss = (v["completed"] and v["separation_ok"] and v["all_arrived"] and clearance_ok and footprint_ok
                 and not v["no_vehicle_lost"])
    return 3 if only_loss else 1


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: print_summary.py RUNDIR/summary.json")
    sys.exit(main(sys.argv[1]))
