#!/usr/bin/python3
"""Draws a run directory's plots as PNG files in RUNDIR/plots/ (figure numbers: the article's).

Usage: /usr/bin/python3 scripts/plot_run.py RUNDIR [--control CONTROL_RUNDIR]

  paths_3d.png         Fig. 7a: planned paths (plan.json) and flown paths (states.csv), 3D and top view,
                       with the obstacles (obstacles.csv): a sphere / circle where each appeared and
                       where it came closest to a vehicle, its track when it moves. For a road search
                       (RUNDIR/mission.yaml has road:): the centreline and its edges on the ground and
                       at sweep altitude, each vehicle's transition (thin) and sweep (thick), the
                       cameras' footprints as translucent strips on the ground along the flown sweep,
                       the points of interest. The ground station's tasks (events.csv task_sent ...
                       task_done): each point to inspect with its radius, each secondary road with its
                       footprint band, the tasked vehicle's track while the leg was active highlighted
  footprint_overlap.png  road search only: overlap w - |p_k - p_k+1|_xy of each pair of lane-adjacent
                       vehicles over the sweep (true states) against 0, the points-of-interest detour
                       windows shaded, the along-road station spread; --control adds the control run's
                       overlap dashed
  separation.png       Fig. 7b: distance between every pair of vehicles over time against E (and E_d)
  path_error.png       Fig. 7c: path-following error |p_c - p| per vehicle over time
  speeds.png           Fig. 7d: actual and virtual-target speed per vehicle against v_max and v_d,max
  acceleration.png     Fig. 7e: actual acceleration per vehicle against a_max and a_d,max
  coordination.png     Figs. 8a/8b (9b-c, 10c-d): the coordination error (Eq. 26) and gamma_dot per
                       vehicle against gamma_dot_d
  replan.png           Fig. 10b: each replan (plan_<k>.json): the replanned vehicle's original and new
                       path (its Bezier detour, Eq. 31) from above and from the side, with the obstacles
  separation_curve.png Fig. 6: the separation curve d(t) = p_d(t) - p_o(t) of each replan before and
                       after, against the collision disc
  obstacle_distance.png  Figs. 9a/10a, when obstacles.csv has rows: each vehicle's clearance to each
                       obstacle's surface (|p - p_o| - r, at the same t) over time against d_safe;
                       --control adds the clearance of a control run (e.g. avoidance off) dashed

On coordination.png, path_error.png, speeds.png and footprint_overlap.png each task's times: dotted
where it was sent (when for a given time), solid where accepted, dashed where done, a red x where refused.

The road, the points of interest and the vehicles' file order come from RUNDIR/mission.yaml (the copy
scripts/run_mission.sh leaves there; needs python3-yaml); the limits from summary.json and plan.json.
"""
import argparse
import csv
import json
import os
import re
import sys
from math import comb

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def read_csv(path):
    """Columns of a CSV file with a header row as a dict of numpy arrays (text columns kept as str)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    columns = {}
    for i, name in enumerate(header):
        values = [r[i] if i < len(r) else "" for r in rows]
        try:
            columns[name] = np.array([float(v) for v in values])
        except ValueError:
            columns[name] = np.array(values)
    return columns


def by_vehicle(columns):
    ids = sorted(set(columns["id"].astype(int))) if len(columns.get("id", [])) else []
    return {i: {k: v[columns["id"].astype(int) == i] for k, v in columns.items()} for i in ids}


def bezier(points, s):
    points = np.asarray(points, dtype=float)
    n = len(points) - 1
    basis = np.array([comb(n, k) * (1 - s) ** (n - k) * s ** k for k in range(n + 1)])
    return basis.T @ points


def planned_paths(plan_path):
    if not os.path.exists(plan_path):
        return {}
    with open(plan_path) as f:
        plan = json.load(f)
    s = np.linspace(0.0, 1.0, 200)
    return {v["id"]: np.vstack([bezier(seg["spatial"], s) for seg in v["segments"]]) for v in plan.get("vehicles", [])}


def sample_in_time(vehicle, per_segment=400):
    """A plan entry sampled in trajectory time: its segments through their timing laws
    (zeta(tau) = T/3 (0, th0, th0+th1, th0+th1+th2) in cubic Bernstein form) plus its detours."""
    times, points = [], []
    start = 0.0
    for seg in vehicle["segments"]:
        T, th = seg["duration"], seg["timing"]
        tau = np.linspace(0.0, 1.0, per_segment)
        zeta = np.clip(bezier(np.array([[0.0], [th[0]], [th[0] + th[1]], [th[0] + th[1] + th[2]]]) * T / 3.0, tau)[:, 0],
                       0.0, 1.0)
        times.append(start + tau * T)
        points.append(bezier(seg["spatial"], zeta))
        start += T
    t, p = np.concatenate(times), np.vstack(points)
    for d in vehicle.get("detours", []):
        inside = (t > d["start"]) & (t < d["start"] + d["duration"])
        p[inside] += bezier(d["offset"], (t[inside] - d["start"]) / d["duration"])
    return t, p


def plot_replans(run_dir, out_dir, obstacles, colors):
    """Fig. 10b: original against replanned path of each vehicle that replanned."""
    original = os.path.join(run_dir, "plan.json")
    replans = sorted(f for f in os.listdir(run_dir) if f.startswith("plan_") and f.endswith(".json"))
    if not replans or not os.path.exists(original):
        return
    with open(original) as f:
        before = {v["id"]: v for v in json.load(f)["vehicles"]}
    changed = {}
    for name in replans:
        with open(os.path.join(run_dir, name)) as f:
            for v in json.load(f)["vehicles"]:
                if v.get("detours"):
                    changed[v["id"]] = (name, v)
    if not changed:
        return
    fig, axes = plt.subplots(2, 1, figsize=(10, 7))
    for vid, (name, v) in sorted(changed.items()):
        _, p0 = sample_in_time(before[vid])
        _, p1 = sample_in_time(v)
        color = colors.get(vid, "k")
        for ax, (i, j) in zip(axes, ((0, 1), (0, 2))):
            ax.plot(p0[:, i], p0[:, j], "--", color=color, lw=1, label=f"UAV {vid} original")
            ax.plot(p1[:, i], p1[:, j], color=color, lw=1.8, label=f"UAV {vid} replanned ({name})")
    for oid, o in obstacles.items():
        for ax, (i, j) in zip(axes, ((0, 1), (0, 2))):
            keys = ("px", "py", "pz")
            ax.plot(o[keys[i]], o[keys[j]], color="0.4", lw=0.8)
            ax.add_patch(plt.Circle((o[keys[i]][0], o[keys[j]][0]), o["radius"][0], color="0.4", alpha=0.5))
    axes[0].set_ylabel("y [m]"), axes[1].set_ylabel("z [m]"), axes[1].set_xlabel("x [m]")
    for ax in axes:
        ax.set_aspect("equal", adjustable="datalim"), ax.grid(True, alpha=0.3), ax.legend(fontsize=8)
    axes[0].set_title("trajectory replanning (Eq. 31): original (dashed) and replanned (solid) paths, from above")
    axes[1].set_title("the same from the side (Fig. 10b)")
    save(fig, out_dir, "replan.png")

    # The article's Fig. 6: the separation curve d(t) = p_d(t) - p_o(t) (Eq. 31), at gamma_dot = 1,
    # before and after the detour, against the collision disc of radius d_safe + r.
    summary = read_summary(run_dir)
    start, d_safe = summary.get("mission_start", 0.0), summary.get("d_safe", 0.0) or 0.0
    fig, ax = plt.subplots(figsize=(7, 7))
    drawn = False
    for vid, (name, v) in sorted(changed.items()):
        for oid, o in obstacles.items():
            for plan, style, label in ((before[vid], "--", "original"), (v, "-", "replanned")):
                t, p = sample_in_time(plan)
                t_sim = t + start
                inside = (t_sim >= o["t"][0]) & (t_sim <= o["t"][-1])
                if not inside.any():
                    continue
                p_o = np.column_stack([np.interp(t_sim[inside], o["t"], o[k]) for k in ("px", "py", "pz")])
                d = p[inside] - p_o
                ax.plot(d[:, 0], d[:, 1], style, color=colors.get(vid, "k"), lw=1.5,
                        label=f"UAV {vid} - obstacle {oid}, {label}")
                drawn = True
            ax.add_patch(plt.Circle((0, 0), o["radius"][0] + d_safe, color="r", alpha=0.25))
    if drawn:
        ax.plot([], [], color="r", alpha=0.4, lw=6, label="collision disc d_safe + r")
        ax.set_xlabel("d_x [m]"), ax.set_ylabel("d_y [m]"), ax.set_aspect("equal", adjustable="datalim")
        lim = 12.0
        ax.set_xlim(-lim, lim), ax.set_ylim(-lim, lim)
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8)
        ax.set_title("separation curve d(t) = p_d(t) - p_o(t) of each replan, before and after (Eq. 31, Fig. 6; top view)",
                     fontsize=9)
        save(fig, out_dir, "separation_curve.png")
    else:
        plt.close(fig)


def save(fig, out_dir, name):
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"plot_run: wrote {path}")


def read_summary(run_dir):
    return read_json(os.path.join(run_dir, "summary.json"))


def read_obstacles(run_dir):
    """obstacles.csv by obstacle id, or {} when the file is absent or has no rows."""
    path = os.path.join(run_dir, "obstacles.csv")
    if not os.path.exists(path):
        return {}
    columns = read_csv(path)
    if not len(columns.get("t", [])):
        return {}
    return by_vehicle(columns)  # keyed by its id column: the obstacle's


def clearances(states, obstacles):
    """{(vehicle, obstacle): (t, |p - p_o| - r)} at the times both were recorded."""
    out = {}
    for oid, o in obstacles.items():
        at = {round(t, 3): k for k, t in enumerate(o["t"])}
        for vid, s in states.items():
            pairs = [(k, at[round(t, 3)]) for k, t in enumerate(s["t"]) if round(t, 3) in at]
            if not pairs:
                continue
            i = np.array([a for a, _ in pairs])
            j = np.array([b for _, b in pairs])
            p = np.column_stack([s["px"][i], s["py"][i], s["pz"][i]])
            q = np.column_stack([o["px"][j], o["py"][j], o["pz"][j]])
            out[(vid, oid)] = (s["t"][i], np.linalg.norm(p - q, axis=1) - o["radius"][j])
    return out


def draw_obstacles(ax3, ax2, obstacles, closest=None, start=0.0, view=None):
    """Each obstacle: a wire sphere (3D) and a circle (top view) where it appeared, and (red) where
    it came closest to a vehicle (closest: {id: (t, row index)}); a moving one's track dotted.
    With view = (lo, hi) corners, an obstacle wholly outside it is not drawn: returns their names."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    closest = closest or {}
    outside, drew_closest = [], False

    def sphere(c, r, color, alpha):
        ax3.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                           color=color, lw=0.5, alpha=alpha)

    for oid, o in obstacles.items():
        r = o["radius"][0]
        c = np.array([o["px"][0], o["py"][0], o["pz"][0]])
        track = np.column_stack([o["px"], o["py"], o["pz"]])
        if view is not None and not np.any(np.all((track >= view[0] - r) & (track <= view[1] + r), axis=1)):
            outside.append(f"O{oid} at ({c[0]:g}, {c[1]:g}, {c[2]:g})")
            continue
        color = "dimgray"
        sphere(c, r, color, 0.6)
        ax2.add_patch(plt.Circle((c[0], c[1]), r, color=color, alpha=0.35))
        moved = np.ptp(o["px"]) + np.ptp(o["py"]) + np.ptp(o["pz"]) > 1e-9
        if moved:
            ax3.plot(o["px"], o["py"], o["pz"], ":", color=color, lw=1.2)
            ax2.plot(o["px"], o["py"], ":", color=color, lw=1.2)
        ax3.text(c[0], c[1], c[2] + r, f"O{oid}", color=color, fontsize=8)
        appears = o["t"][0] - start
        ax2.annotate(f"O{oid}" + (f" from t={appears:.1f} s" if appears > 0 else ""), (c[0], c[1]), xytext=(4, -10),
                     textcoords="offset points", fontsize=7, color=color)
        if oid in closest and moved:
            t, k = closest[oid]
            q = np.array([o["px"][k], o["py"][k], o["pz"][k]])
            sphere(q, r, "r", 0.7)
            drew_closest = True
            ax2.add_patch(plt.Circle((q[0], q[1]), r, fill=False, color="r"))
            ax2.annotate(f"O{oid} t={t - start:.1f} s", (q[0], q[1]), xytext=(4, 4), textcoords="offset points",
                         fontsize=7, color="r")
    return outside, drew_closest


def fleet_stops(run_dir):
    """(t_from, t_to, vehicle) of each fleet stop the last-resort layer asked (events.csv):
    from `avoidance_stop` to that vehicle's `avoidance_stop_released` (or the run's end)."""
    path = os.path.join(run_dir, "events.csv")
    if not os.path.exists(path):
        return []
    stops, open_at = [], {}
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for e in rows:
        source = e.get("source", "")
        if e.get("event") == "avoidance_stop" and source not in open_at:
            open_at[source] = float(e["t"])
        elif e.get("event") == "avoidance_stop_released" and source in open_at:
            stops.append((open_at.pop(source), float(e["t"]), source))
    stops += [(t, None, source) for source, t in open_at.items()]
    return stops


NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
TASK_SENT = re.compile(r"^task (\d+) for vehicle (\d+): (inspect|road)\b(.*)$")
TASK_POINT = re.compile(rf"point \(\s*({NUMBER}),\s*({NUMBER}),\s*({NUMBER})\s*\)(?:\s*radius\s+({NUMBER}))?")
TASK_VERTEX = re.compile(rf"\(\s*({NUMBER}),\s*({NUMBER})\s*\)")
TASK_ANSWER = re.compile(r"^task (\d+)(?::\s*(.*))?$")


def read_tasks(run_dir):
    """The ground station's tasks (events.csv) in the order they were sent, each a dict: id, short
    (its last digits, unique in the run), vehicle, kind (inspect | road | None when the task_sent
    row is missing), point (x, y, z) and radius (inspect), polyline (road, [[x, y], ...]), and the
    simulation times sent (None for "the next tick"), accepted, refused (with reason), done (None
    when it did not happen). Rows whose detail does not parse are skipped."""
    path = os.path.join(run_dir, "events.csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    tasks = {}

    def task(tid):
        return tasks.setdefault(tid, {"id": tid, "vehicle": None, "kind": None, "point": None, "radius": None,
                                      "polyline": None, "sent": None, "accepted": None, "refused": None,
                                      "reason": "", "done": None})

    for e in rows:
        event, detail = e.get("event") or "", (e.get("detail") or "").strip()
        if not event.startswith("task_"):
            continue
        try:
            t = float(e.get("t"))
        except (TypeError, ValueError):
            continue
        if event == "task_sent":
            m = TASK_SENT.match(detail)
            if not m:
                continue
            what = re.sub(r"\s+at\s+(the next tick|t\s*=.*)$", "", m.group(4))
            geometry = {}
            if m.group(3) == "inspect":
                p = TASK_POINT.search(what)
                if not p:
                    continue
                geometry = {"point": tuple(float(p.group(k)) for k in (1, 2, 3)),
                            "radius": float(p.group(4)) if p.group(4) else 1.0}
            else:
                vertices = [(float(x), float(y)) for x, y in TASK_VERTEX.findall(what)]
                if len(vertices) < 2:
                    continue
                geometry = {"polyline": np.array(vertices)}
            x = task(int(m.group(1)))
            if x["kind"] is not None:  # sent again: the first one stands
                continue
            x.update(geometry, kind=m.group(3), vehicle=int(m.group(2)), sent=t if t >= 0 else None)
        elif event in ("task_accepted", "task_refused", "task_done"):
            m = TASK_ANSWER.match(detail)
            source = re.match(r"^vehicle(\d+)$", e.get("source") or "")
            if not m or not np.isfinite(t):
                continue
            x = task(int(m.group(1)))
            key = event[len("task_"):]
            if x[key] is None:
                x[key] = t
            if x["vehicle"] is None and source:
                x["vehicle"] = int(source.group(1))
            if event == "task_refused":
                x["reason"] = m.group(2) or ""
    out = sorted(tasks.values(), key=lambda x: min(v for v in (x["sent"], x["accepted"], x["refused"], x["done"], np.inf)
                                                      if v is not None))
    digits = 4
    while len({str(x["id"])[-digits:] for x in out}) < len(out):
        digits += 1
    for x in out:
        x["short"] = str(x["id"])[-digits:]
    return out


def task_leg_rows(s, x):
    """The rows of a vehicle's states over which its task leg was active: from the task's
    acceptance to its done (or the end of the states)."""
    if x["accepted"] is None:
        return np.zeros(len(s["t"]), dtype=bool)
    end = x["done"] if x["done"] is not None else np.inf
    return (s["t"] >= x["accepted"] - 1e-9) & (s["t"] <= end + 1e-9)


def draw_tasks_top(ax3, ax2, tasks, states, colors, footprint):
    """The ground station's tasks on the 3D and top views: each point to inspect (a marker and its
    radius), each secondary road (a thick dashed grey polyline with its footprint band shaded on
    the ground) and the tasked vehicle's true track while the leg was active (highlighted).
    Returns the legend handles (none without tasks)."""
    handles, drew = [], set()
    for x in tasks:
        vid, refused = x["vehicle"], x["refused"] is not None and x["accepted"] is None
        who = f" (UAV {vid})" if vid is not None else ""
        alpha = 0.45 if refused else 1.0
        tag = ", refused" if refused else ""
        if x["kind"] == "inspect":
            px, py, pz = x["point"]
            ax3.scatter([px], [py], [pz], marker="P", s=90, color="crimson", edgecolor="k", alpha=alpha,
                        depthshade=False, zorder=6)
            ax3.plot([px, px], [py, py], [0.0, pz], ":", color="crimson", lw=0.8, alpha=alpha)
            ax2.plot(px, py, "P", ms=10, color="crimson", mec="k", alpha=alpha, zorder=6)
            ax2.add_patch(plt.Circle((px, py), x["radius"], fill=False, color="crimson", lw=1.2, alpha=alpha, zorder=6))
            ax2.annotate(f"task {x['short']}: inspect{who}{tag}", (px, py), xytext=(6, -12), textcoords="offset points",
                         fontsize=8, color="crimson", alpha=alpha, zorder=7)
            drew.add("inspect")
        elif x["kind"] == "road":
            c = x["polyline"]
            if np.all(np.linalg.norm(np.diff(c, axis=0), axis=1) > 1e-9):
                band = Road({"centreline": c, "footprint_width": footprint}, 1)
                left, right = band.offset(0.5 * footprint), band.offset(-0.5 * footprint)
                ax2.fill(np.r_[left[:, 0], right[::-1, 0]], np.r_[left[:, 1], right[::-1, 1]], color="0.5",
                         alpha=0.15 * alpha, lw=0)
                ax3.add_collection3d(Poly3DCollection(
                    [[(*left[k], 0.0), (*left[k + 1], 0.0), (*right[k + 1], 0.0), (*right[k], 0.0)]
                     for k in range(len(c) - 1)], facecolor="0.5", alpha=0.15 * alpha, edgecolor="none"))
            ax2.plot(c[:, 0], c[:, 1], "--", color="0.35", lw=3, alpha=alpha, zorder=5)
            ax3.plot(c[:, 0], c[:, 1], np.zeros(len(c)), "--", color="0.35", lw=2.5, alpha=alpha)
            ax2.annotate(f"task {x['short']}: road{who}{tag}", (c[-1, 0], c[-1, 1]), xytext=(6, 4),
                         textcoords="offset points", fontsize=8, color="0.2", alpha=alpha, zorder=7)
            drew.add("road")
        s = states.get(vid)
        if s is None:
            continue
        rows = task_leg_rows(s, x)
        if rows.sum() < 2:
            continue
        ax3.plot(s["px"][rows], s["py"][rows], s["pz"][rows], color="magenta", lw=3.6, alpha=0.85)
        ax2.plot(s["px"][rows], s["py"][rows], color="magenta", lw=3.6, alpha=0.85, zorder=4)
        k = np.flatnonzero(rows)[rows.sum() // 2]
        ax2.annotate(f"UAV {vid} task leg", (s["px"][k], s["py"][k]), xytext=(0, 9 if x["kind"] == "road" else -14),
                     textcoords="offset points", ha="center", fontsize=8, color="darkmagenta", zorder=7)
        drew.add("leg")
    if "inspect" in drew:
        handles.append(Line2D([], [], marker="P", ls="", ms=9, color="crimson", mec="k",
                              label="task: point to inspect (circle: its radius)"))
    if "road" in drew:
        handles.append(Line2D([], [], ls="--", lw=3, color="0.35",
                              label=f"task: secondary road (shaded: {footprint:g} m footprint)"))
    if "leg" in drew:
        handles.append(Line2D([], [], lw=3.6, color="magenta", alpha=0.85, label="task leg flown (accepted to done)"))
    return handles


def task_corners(tasks):
    """Points the view must hold to show the tasks' points and roads ([x, y, z] rows)."""
    corners = []
    for x in tasks:
        if x["kind"] == "inspect":
            corners.append(np.array([x["point"]], dtype=float))
        elif x["kind"] == "road":
            corners.append(np.column_stack([x["polyline"], np.zeros(len(x["polyline"]))]))
    return corners


def draw_task_times(ax, tasks, start, colors, vehicles=None, labels=True):
    """Each task on a mission-time axis: a dotted line where it was sent (when at a given time),
    solid where accepted, dashed where done (the tasked vehicle's colour), a red x where refused;
    with small labels when `labels`. Only the tasks of `vehicles` (all when None) and only within
    the axis's present x range (it is kept)."""
    marks = []
    for x in tasks:
        if vehicles is not None and x["vehicle"] not in vehicles:
            continue
        color = colors.get(x["vehicle"], "k")
        for key, style in (("sent", ":"), ("accepted", "-"), ("done", "--"), ("refused", None)):
            if x[key] is not None:
                marks.append((x[key] - start, key, style, color, x["short"]))
    if not marks:
        return
    lo, hi = ax.get_xlim()
    marks = [m for m in marks if lo <= m[0] <= hi]
    near = 0.012 * (hi - lo)
    groups = []  # labels of marks of one kind at about the same time are joined
    for t, key, style, color, short in sorted(marks):
        if style is None:
            ax.plot([t], [0.95], "x", color="r", ms=8, mew=2, transform=ax.get_xaxis_transform(), zorder=6)
        else:
            ax.axvline(t, color=color, ls=style, lw=1.1, alpha=0.9, zorder=1)
        if groups and groups[-1][1] == key and t - groups[-1][0] <= near:
            groups[-1][2].append(short)
            groups[-1][3].add(color)
        else:
            groups.append((t, key, [short], {color}))
    if labels:
        # Beside its line: a task's sent label before it (the acceptance follows closely), the others after.
        before = offset_copy(ax.get_xaxis_transform(), fig=ax.figure, x=-2, units="points")
        after = offset_copy(ax.get_xaxis_transform(), fig=ax.figure, x=2, units="points")
        for t, key, shorts, cs in groups:
            color = "r" if key == "refused" else (cs.pop() if len(cs) == 1 else "k")
            y, va = {"sent": (0.98, "top"), "accepted": (0.02, "bottom"), "done": (0.98, "top"),
                     "refused": (0.90, "top")}[key]
            ax.text(t, y, f"task {', '.join(shorts)} {key}", transform=before if key == "sent" else after, rotation=90,
                    ha="right" if key == "sent" else "left", va=va, fontsize=7, color=color, zorder=6)
    ax.set_xlim(lo, hi)


def plot_obstacle_distance(out_dir, states, obstacles, summary, start, colors, control=None, stops=()):
    """Clearance to each obstacle's surface per vehicle (one panel per obstacle), d_safe as a line,
    the fleet stops of the last-resort layer shaded."""
    pairs = clearances(states, obstacles)
    if not pairs:
        return
    control_pairs, control_start = {}, 0.0
    if control is not None:
        control_states = by_vehicle(read_csv(os.path.join(control, "states.csv")))
        control_pairs = clearances(control_states, read_obstacles(control))
        control_start = read_summary(control).get("mission_start", 0.0)
    ids = list(obstacles)
    fig, axes = plt.subplots(len(ids), 1, figsize=(10, 3.6 * len(ids) + 0.6), sharex=True, squeeze=False)
    d_safe = summary.get("d_safe")
    for ax, oid in zip(axes[:, 0], ids):
        lowest = []
        for (vid, o), (t, c) in sorted(pairs.items()):
            if o != oid:
                continue
            ax.plot(t - start, c, color=colors.get(vid, "k"), lw=1.5, label=f"UAV {vid}")
            lowest.append(c.min())
        for (vid, o), (t, c) in sorted(control_pairs.items()):
            if o != oid:
                continue
            ax.plot(t - control_start, c, "--", color=colors.get(vid, "k"), lw=1, label=f"UAV {vid} (control)")
            lowest.append(c.min())
        if d_safe is not None:
            ax.axhline(d_safe, color="r", ls=":", label="d_safe")
        ax.axhline(0.0, color="k", lw=0.6)
        # Close range is what matters: the axis stops at 20 m above the nearest approach.
        if lowest:
            low = min(lowest)
            ax.set_ylim(min(-0.5, low - 0.5), max(low, d_safe or 0.0) + 20.0)
        end = max((t.max() for (t, _) in pairs.values()), default=start)
        for k, (t_from, t_to, source) in enumerate(stops):
            ax.axvspan(t_from - start, (t_to if t_to is not None else end) - start, color="0.85", zorder=0,
                       label="fleet stopped (last-resort layer)" if k == 0 else None)
            ax.text(t_from - start, ax.get_ylim()[1], f" stop: {source}", fontsize=7, va="top")
        ax.set_ylabel("clearance [m]")
        ax.set_title(f"obstacle {oid}: each UAV's clearance to its surface |p - p_o| - r"
                     + (" (solid: this run, dashed: the control run)" if control_pairs else ""), fontsize=10)
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=2)
    axes[-1, 0].set_xlabel("mission time [s]")
    fig.suptitle("distance of the UAVs from the obstacles against d_safe (Figs. 9a, 10a)")
    save(fig, out_dir, "obstacle_distance.png")


def read_json(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def read_mission(run_dir):
    """RUNDIR/mission.yaml (the copy run_mission.sh leaves) as a dict, or {} when absent."""
    path = os.path.join(run_dir, "mission.yaml")
    if not os.path.exists(path):
        return {}
    try:
        import yaml
    except ImportError:
        print("plot_run: python3-yaml is not installed: the mission's road is not drawn", file=sys.stderr)
        return {}
    with open(path) as f:
        return yaml.safe_load(f) or {}


class Road:
    """The mission's road: section (config/loader/mission.hpp RoadSpec; the same defaults)."""

    def __init__(self, spec, count):
        self.centreline = np.array(spec["centreline"], dtype=float)
        self.altitude = float(spec.get("altitude", 10.0))
        self.spacing = float(spec.get("lateral_spacing", 3.0))
        self.footprint = float(spec.get("footprint_width", 6.0))
        self.width = float(spec.get("width", 0.0))
        self.count = count
        d = np.diff(self.centreline, axis=0)
        self.lengths = np.linalg.norm(d, axis=1)
        self.directions = d / self.lengths[:, None]

    def half_width(self):
        """Half the road's width, or of the lanes' extent when no width is given [m]."""
        if self.width > 0:
            return 0.5 * self.width, "road edges"
        if self.count > 1:
            return 0.5 * (self.count - 1) * self.spacing, "outermost lanes (road width not given)"
        return 0.5 * self.footprint, "footprint edges"

    def offset(self, d):
        """The centreline moved d to the left (mitred at the corners) [m]."""
        normals = np.column_stack([-self.directions[:, 1], self.directions[:, 0]])
        points = [self.centreline[0] + d * normals[0]]
        for k in range(1, len(self.centreline) - 1):
            m = normals[k - 1] + normals[k]
            m /= np.linalg.norm(m)
            points.append(self.centreline[k] + d * m / max(m @ normals[k], 0.2))
        points.append(self.centreline[-1] + d * normals[-1])
        return np.array(points)

    def station(self, xy):
        """Along-road station of ground points [m]: as run_summary's RoadStation (the nearest leg,
        the first extended backwards, the last forwards)."""
        xy = np.atleast_2d(xy)
        best = np.full(len(xy), np.inf)
        station = np.zeros(len(xy))
        along = 0.0
        legs = len(self.lengths)
        for k in range(legs):
            u = (xy - self.centreline[k]) @ self.directions[k]
            if k > 0:
                u = np.maximum(u, 0.0)
            if k + 1 < legs:
                u = np.minimum(u, self.lengths[k])
            dist = np.linalg.norm(self.centreline[k] + u[:, None] * self.directions[k] - xy, axis=1)
            closer = dist < best
            best[closer], station[closer] = dist[closer], along + u[closer]
            along += self.lengths[k]
        return station


def sweep_plan_time(plan):
    """The road sweep in planning time: from the end of the transition (every vehicle's first
    segment) to the plan's end; None when the plan has no sweep (one segment only)."""
    vehicles = [v for v in plan.get("vehicles", []) if len(v["segments"]) >= 2]
    if not vehicles:
        return None
    first = max(v["segments"][0]["duration"] for v in vehicles)
    end = min(sum(seg["duration"] for seg in v["segments"]) for v in vehicles)
    return (first, end) if end > first else None


def detour_windows(plan):
    """{vehicle id: [(from, to)]}: the planner's detours (points of interest), planning time."""
    return {v["id"]: [(d["start"], d["start"] + d["duration"]) for d in v.get("detours", [])]
            for v in plan.get("vehicles", [])}


TASK_LEG = re.compile(r"over trajectory time \[([-+\d.eE]+), ([-+\d.eE]+)\] s")


def excused_windows(run_dir, plan):
    """detour_windows(plan) and the legs of the tasks accepted in flight (events.csv,
    task_accepted), planning time: the windows the footprint overlap excuses, as run_summary does."""
    out = detour_windows(plan)
    path = os.path.join(run_dir, "events.csv")
    if not os.path.exists(path):
        return out
    with open(path, newline="") as f:
        for e in csv.DictReader(f):
            source = re.match(r"^vehicle(\d+)$", e.get("source") or "")
            leg = TASK_LEG.search(e.get("detail") or "")
            if e.get("event") == "task_accepted" and source and leg:
                out.setdefault(int(source.group(1)), []).append((float(leg.group(1)), float(leg.group(2))))
    return out


def plan_times(states, guidance, start):
    """{vehicle id: planning time at each of its states.csv rows}: its virtual time gamma from
    guidance.csv at the same t (a speed adjustment moves the plan in time), else t - start.
    As run_summary does for the footprint overlap."""
    out = {}
    for vid, s in states.items():
        g = guidance.get(vid)
        if g is not None and len(g["t"]):
            at = dict(zip(np.round(g["t"], 3), g["gamma"]))
            out[vid] = np.array([at.get(round(t, 3), t - start) for t in s["t"]])
        else:
            out[vid] = s["t"] - start
    return out


def in_windows(tau, windows):
    inside = np.zeros(len(tau), dtype=bool)
    for a, b in windows:
        inside |= (tau >= a - 1e-9) & (tau <= b + 1e-9)
    return inside


def alive_of(s):
    return s["alive"] > 0 if "alive" in s else np.ones(len(s["t"]), dtype=bool)


def common_rows(states, a, b):
    """Indices into vehicle a's and b's rows at the times both were recorded."""
    at_b = {round(t, 3): k for k, t in enumerate(states[b]["t"])}
    pairs = [(k, at_b[round(t, 3)]) for k, t in enumerate(states[a]["t"]) if round(t, 3) in at_b]
    return np.array([p[0] for p in pairs], dtype=int), np.array([p[1] for p in pairs], dtype=int)


def footprint_overlaps(states, taus, order, road, sweep, windows):
    """{(a, b): (t, overlap, counted)} for lane-adjacent vehicles at the rows where both are in the
    sweep (planning time); counted: both alive and neither in a points-of-interest window."""
    out = {}
    for a, b in zip(order, order[1:]):
        if a not in states or b not in states or sweep is None:
            continue
        i, j = common_rows(states, a, b)
        if not len(i):
            continue
        ta, tb = taus[a][i], taus[b][j]
        keep = (ta >= sweep[0] - 1e-9) & (ta <= sweep[1] + 1e-9) & (tb >= sweep[0] - 1e-9) & (tb <= sweep[1] + 1e-9)
        i, j, ta, tb = i[keep], j[keep], ta[keep], tb[keep]
        sa, sb = states[a], states[b]
        d = np.hypot(sa["px"][i] - sb["px"][j], sa["py"][i] - sb["py"][j])
        counted = (alive_of(sa)[i] & alive_of(sb)[j] & ~in_windows(ta, windows.get(a, []))
                   & ~in_windows(tb, windows.get(b, [])))
        out[(a, b)] = (sa["t"][i], road.footprint - d, counted)
    return out


def flown_windows(states, taus, windows, vid):
    """The simulation-time spans over which vehicle vid flew its points-of-interest windows."""
    spans = []
    if vid not in states:
        return spans
    for w in windows.get(vid, []):
        inside = in_windows(taus[vid], [w])
        if inside.any():
            spans.append((states[vid]["t"][inside].min(), states[vid]["t"][inside].max()))
    return spans


def vehicle_order(mission, states):
    """Vehicle ids in the mission file's order (lane order on a road), else sorted."""
    ids = [v["id"] for v in mission.get("vehicles", []) if "id" in v]
    return ids or sorted(states)


def draw_road(ax3, ax2, road):
    """Centreline and edges on the ground (z = 0) and at sweep altitude; the road surface shaded."""
    half, what = road.half_width()
    left, right, c = road.offset(half), road.offset(-half), road.centreline
    surface = [[(*left[k], 0.0), (*left[k + 1], 0.0), (*right[k + 1], 0.0), (*right[k], 0.0)] for k in range(len(c) - 1)]
    ax3.add_collection3d(Poly3DCollection(surface, facecolor="0.55", alpha=0.18, edgecolor="none"))
    for z, alpha in ((0.0, 0.9), (road.altitude, 0.45)):
        ax3.plot(c[:, 0], c[:, 1], np.full(len(c), z), "-.", color="0.25", lw=1, alpha=alpha)
        for e in (left, right):
            ax3.plot(e[:, 0], e[:, 1], np.full(len(e), z), "-", color="0.35", lw=1, alpha=alpha)
    ax2.fill(np.r_[left[:, 0], right[::-1, 0]], np.r_[left[:, 1], right[::-1, 1]], color="0.55", alpha=0.18, lw=0)
    ax2.plot(c[:, 0], c[:, 1], "-.", color="0.25", lw=1)
    for e in (left, right):
        ax2.plot(e[:, 0], e[:, 1], "-", color="0.35", lw=1)
    return [Line2D([], [], ls="-.", color="0.25", label="road centreline (ground and sweep altitude)"),
            Line2D([], [], ls="-", color="0.35", label=f"{what}, ±{half:g} m"),
            Patch(color="0.55", alpha=0.3, label="road surface")]


def footprint_strip(x, y, width):
    """Left and right borders of a strip of the given width along the track (x, y) [m]."""
    keep = [0]
    for k in range(1, len(x)):  # one point every 0.5 m: the tangent is not the noise's
        if np.hypot(x[k] - x[keep[-1]], y[k] - y[keep[-1]]) >= 0.5:
            keep.append(k)
    x, y = x[keep], y[keep]
    if len(x) < 2:
        return None
    tx, ty = np.gradient(x), np.gradient(y)
    n = np.hypot(tx, ty)
    nx, ny = -ty / n, tx / n
    h = 0.5 * width
    return np.column_stack([x + h * nx, y + h * ny]), np.column_stack([x - h * nx, y - h * ny])


def draw_footprints(ax3, ax2, states, taus, sweep, road, colors):
    for vid, s in states.items():
        inside = in_windows(taus[vid], [sweep]) & alive_of(s)
        strip = footprint_strip(s["px"][inside], s["py"][inside], road.footprint)
        if strip is None:
            continue
        left, right = strip
        quads = [[(*left[k], 0.0), (*left[k + 1], 0.0), (*right[k + 1], 0.0), (*right[k], 0.0)] for k in range(len(left) - 1)]
        ax3.add_collection3d(Poly3DCollection(quads, facecolor=colors[vid], alpha=0.12, edgecolor="none"))
        ax2.fill(np.r_[left[:, 0], right[::-1, 0]], np.r_[left[:, 1], right[::-1, 1]], color=colors[vid], alpha=0.13, lw=0)


def draw_points_of_interest(ax3, ax2, mission):
    handles = []
    for poi in mission.get("points_of_interest") or []:
        x, y, z = (float(c) for c in poi["position"])
        r = float(poi.get("radius", 1.0))
        ax3.scatter([x], [y], [z], marker="*", s=160, color="gold", edgecolor="k", depthshade=False, zorder=5)
        ax3.text(x, y, z + 1.0, f"POI {poi['id']}", fontsize=8)
        ax2.plot(x, y, "*", ms=13, color="gold", mec="k", zorder=5)
        ax2.add_patch(plt.Circle((x, y), r, fill=False, color="goldenrod", ls="--"))
        ax2.annotate(f"POI {poi['id']} (UAV {poi['vehicle']})", (x, y), xytext=(4, 4), textcoords="offset points",
                     fontsize=8)
        if not handles:
            handles.append(Line2D([], [], marker="*", ls="", ms=12, color="gold", mec="k",
                                  label="point of interest (dashed: its radius)"))
    return handles


def closest_approaches(states, obstacles):
    """{obstacle id: (t, index into its rows)} where it came closest to any vehicle (surface)."""
    out = {}
    for (vid, oid), (t, c) in clearances(states, obstacles).items():
        k = int(np.argmin(c))
        if oid not in out or c[k] < out[oid][2]:
            j = int(np.argmin(np.abs(obstacles[oid]["t"] - t[k])))
            out[oid] = (t[k], j, c[k])
    return {oid: (t, j) for oid, (t, j, _) in out.items()}


def plot_paths(out_dir, states, taus, planned, obstacles, colors, mission, road, sweep, start, tasks=()):
    """Fig. 7a: 3D paths and the top view; for a road search the road, lanes, footprints, POIs;
    the ground station's tasks (points, secondary roads, the legs flown for them)."""
    fig = plt.figure(figsize=(15, 7.5) if road else (13, 6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    handles = []
    if road:
        handles += draw_road(ax3, ax2, road)
        if sweep:
            draw_footprints(ax3, ax2, states, taus, sweep, road, colors)
            handles.append(Patch(color="0.4", alpha=0.3, label=f"camera footprint along the flown sweep ({road.footprint:g} m)"))
    for vid, path in planned.items():
        ax3.plot(path[:, 0], path[:, 1], path[:, 2], "--", color=colors[vid], lw=1, alpha=0.7)
        ax2.plot(path[:, 0], path[:, 1], "--", color=colors[vid], lw=1, alpha=0.7)
    for vid, s in states.items():
        handles.append(Line2D([], [], color=colors[vid], lw=2, label=f"UAV {vid}"))
        if road and sweep:
            # The phases by the vehicle's own planning time (gamma): transition, sweep, after the plan.
            tau = taus[vid]
            first = int(np.argmax(tau >= sweep[0])) if (tau >= sweep[0]).any() else len(tau) - 1
            last = int(np.argmax(tau > sweep[1])) if (tau > sweep[1]).any() else len(tau) - 1
            for lo, hi, lw, ls in ((0, first, 1.0, "-"), (first, last, 2.6, "-"), (last, len(tau) - 1, 1.0, ":")):
                rows = slice(lo, hi + 1)
                ax3.plot(s["px"][rows], s["py"][rows], s["pz"][rows], ls, color=colors[vid], lw=lw)
                ax2.plot(s["px"][rows], s["py"][rows], ls, color=colors[vid], lw=lw)
            k = first
            ax3.scatter([s["px"][k]], [s["py"][k]], [s["pz"][k]], marker="D", s=30, color=colors[vid], edgecolor="k",
                        depthshade=False)
            ax2.plot(s["px"][k], s["py"][k], "D", color=colors[vid], mec="k", ms=6)
        else:
            ax3.plot(s["px"], s["py"], s["pz"], color=colors[vid], lw=1.5)
            ax2.plot(s["px"], s["py"], color=colors[vid], lw=1.5)
        ax3.scatter([s["px"][0]], [s["py"][0]], [s["pz"][0]], marker="o", s=20, color=colors[vid], depthshade=False)
        ax2.plot(s["px"][0], s["py"][0], "o", color=colors[vid])
    handles.append(Line2D([], [], color="k", ls="--", lw=1, label="planned (plan.json)"))
    if road and sweep:
        handles += [Line2D([], [], color="k", lw=1, label="flown transition"),
                    Line2D([], [], color="k", lw=2.6, label="flown sweep"),
                    Line2D([], [], color="k", ls=":", lw=1, label="after the plan's end"),
                    Line2D([], [], marker="D", ls="", color="w", mec="k", label="sweep start (transition end)")]
    else:
        handles.append(Line2D([], [], color="k", lw=1.5, label="flown (states.csv)"))
    handles.append(Line2D([], [], marker="o", ls="", color="k", label="spawn point"))
    # The view: the flown and planned paths, the road and the points of interest, 5 m around;
    # obstacles far outside it (never near anybody) are listed, not drawn.
    corners = [np.column_stack([s["px"], s["py"], s["pz"]]) for s in states.values()] + list(planned.values())
    if road:
        half, _ = road.half_width()
        for e in (road.offset(half), road.offset(-half)):
            corners.append(np.column_stack([e, np.zeros(len(e))]))
    corners += [np.array([poi["position"]], dtype=float) for poi in mission.get("points_of_interest") or []]
    corners += task_corners(tasks)
    box = np.vstack(corners)
    lo, hi = box.min(axis=0) - 5.0, box.max(axis=0) + 5.0
    lo[2] = 0.0
    for o in obstacles.values():  # the height of the obstacles that pass over the scene
        over = (o["px"] >= lo[0]) & (o["px"] <= hi[0]) & (o["py"] >= lo[1]) & (o["py"] <= hi[1])
        if over.any():
            hi[2] = max(hi[2], o["pz"][over].max() + o["radius"][0] + 1.0)
    closest = closest_approaches(states, obstacles) if obstacles else {}
    outside, drew_closest = draw_obstacles(ax3, ax2, obstacles, closest, start, view=(lo, hi))
    if outside:
        ax2.text(0.01, 0.99, "outside the view: " + ", ".join(outside), transform=ax2.transAxes, va="top", fontsize=7,
                 color="dimgray")
    if obstacles:
        handles.append(Patch(color="dimgray", alpha=0.35, label="obstacle where it appeared (dotted: its track)"))
        if drew_closest:
            handles.append(Patch(facecolor="none", edgecolor="r", label="obstacle at its closest approach to a UAV"))
    handles += draw_points_of_interest(ax3, ax2, mission)
    handles += draw_tasks_top(ax3, ax2, tasks, states, colors, road.footprint if road else 6.0)
    ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
    # A long, narrow, flat scene is unreadable to scale in 3D: the shorter axes are stretched to at
    # least 45 % (horizontal) and 35 % (height) of the longest (the top view is to scale).
    span = hi - lo
    longest = max(span[0], span[1])
    aspect = [max(span[0], 0.45 * longest), max(span[1], 0.45 * longest), max(span[2], 0.35 * longest)]
    stretched = any(a > 1.01 * b for a, b in zip(aspect, span))
    ax3.set_xlim(lo[0], hi[0]), ax3.set_ylim(lo[1], hi[1]), ax3.set_zlim(0.0, hi[2])
    ax3.set_box_aspect(aspect)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax3.view_init(elev=24, azim=-62)
    ax3.set_title("3D: flown (solid) and planned (dashed) paths" + ("\nroad on the ground and at sweep altitude" if road else "")
                  + (" (axes not to scale)" if stretched else ""), fontsize=10)
    ax2.set_xlabel("x [m]"), ax2.set_ylabel("y [m]")
    ax2.set_xlim(lo[0], hi[0]), ax2.set_ylim(lo[1], hi[1]), ax2.set_aspect("equal", adjustable="datalim")
    ax2.grid(True, alpha=0.3)
    ax2.set_title("top view" + (": lanes, footprints and points of interest" if road else ""))
    fig.suptitle(("road search: transition and coordinated sweep (Fig. 7a)" if road else "flight paths (Fig. 7a)")
                 + f" — {mission.get('mission', {}).get('name', '') or os.path.basename(out_dir.rstrip('/'))}")
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05 + 0.022 * ((len(handles) + 3) // 4), 1, 1))
    path = os.path.join(out_dir, "paths_3d.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"plot_run: wrote {path}")


def plot_footprint_overlap(out_dir, states, taus, order, road, sweep, windows, start, colors, control=None, tasks=()):
    """Overlap of each lane-adjacent pair over the sweep (true states), the points-of-interest
    windows shaded (when each vehicle flew them), the pair's tasks' times; the along-road station
    spread below."""
    overlaps = footprint_overlaps(states, taus, order, road, sweep, windows)
    if not overlaps:
        return
    control_overlaps, control_start, control_flown = {}, 0.0, {}
    if control is not None:
        control_states = by_vehicle(read_csv(os.path.join(control, "states.csv")))
        control_guidance = by_vehicle(read_csv(os.path.join(control, "guidance.csv")))
        control_start = read_summary(control).get("mission_start", 0.0)
        control_plan = read_json(os.path.join(control, "plan.json"))
        control_taus = plan_times(control_states, control_guidance, control_start)
        control_windows = excused_windows(control, control_plan)
        control_overlaps = footprint_overlaps(control_states, control_taus, order, road, sweep_plan_time(control_plan),
                                              control_windows)
        control_flown = {vid: flown_windows(control_states, control_taus, control_windows, vid) for vid in order}
    pairs = list(overlaps)
    fig, axes = plt.subplots(len(pairs) + 1, 1, figsize=(12.5, 2.7 * (len(pairs) + 1) + 1.0), sharex=True, squeeze=False)
    axes = axes[:, 0]
    nominal = road.footprint - road.spacing
    for ax, (a, b) in zip(axes, pairs):
        t, o, counted = overlaps[(a, b)]
        ax.plot(t - start, o, color=colors.get(a, "k"), lw=1.5, label=f"UAV {a}-{b}")
        if (a, b) in control_overlaps:
            tc, oc, _ = control_overlaps[(a, b)]
            ax.plot(tc - control_start, oc, "--", color=colors.get(a, "k"), lw=1, label=f"UAV {a}-{b} (control run)")
        ax.axhline(0.0, color="r", lw=1, label="0: the footprints just touch")
        ax.axhline(nominal, color="0.4", ls=":", lw=1, label=f"side by side on a straight: {nominal:g} m")
        shaded = False
        for vid in (a, b):
            for lo, hi in flown_windows(states, taus, windows, vid):
                ax.axvspan(lo - start, hi - start, color="gold", alpha=0.35,
                           label=None if shaded else f"excused: UAV {vid}'s point-of-interest or task leg")
                shaded = True
        hatched = False
        for vid in (a, b) if control_overlaps else ():
            for lo, hi in control_flown.get(vid, []):
                ax.axvspan(lo - control_start, hi - control_start, fill=False, hatch="//", edgecolor=(0.85, 0.65, 0.1, 0.35), lw=0,
                           label=None if hatched else f"excused in the control run (UAV {vid})")
                hatched = True
        if counted.any():
            k = int(np.argmin(np.where(counted, o, np.inf)))
            ax.plot(t[k] - start, o[k], "v", color="k", label="min over the counted sweep")
            ax.annotate(f"{o[k]:.2f} m", (t[k] - start, o[k]), xytext=(5, -12), textcoords="offset points", fontsize=8)
            share = 100.0 * np.mean(o[counted] > 0)
            ax.set_title(f"UAV {a}-{b}: footprint overlap w - |p_{a} - p_{b}|_xy; > 0 for {share:.1f} % of the counted sweep",
                         fontsize=10)
        else:
            ax.set_title(f"UAV {a}-{b}: footprint overlap w - |p_{a} - p_{b}|_xy (nothing counted)", fontsize=10)
        ax.set_ylabel("overlap [m]")
        low = min(0.0, float(o.min()), min((float(x[1].min()) for x in control_overlaps.values()), default=0.0))
        high = max(nominal, float(o.max()), max((float(x[1].max()) for x in control_overlaps.values()), default=0.0))
        ax.set_ylim(low - 0.5, high + 0.8)
        draw_task_times(ax, tasks, start, colors, vehicles=(a, b))
        ax.grid(True, alpha=0.3), ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    # Along-road station spread of the vehicles that sweep (alive, not excused) at common times.
    ax = axes[-1]
    ids = [v for v in order if v in states]
    times = sorted(set.intersection(*[set(np.round(states[v]["t"], 3)) for v in ids])) if len(ids) > 1 else []
    if times:
        times = np.array(times)
        stations = []
        for vid in ids:
            s = states[vid]
            index = {round(t, 3): k for k, t in enumerate(s["t"])}
            k = np.array([index[t] for t in times])
            tau = taus[vid][k]
            st = road.station(np.column_stack([s["px"][k], s["py"][k]]))
            keep = in_windows(tau, [sweep]) & ~in_windows(tau, windows.get(vid, [])) & alive_of(s)[k]
            stations.append(np.where(keep, st, np.nan))
        stations = np.array(stations)
        enough = np.sum(~np.isnan(stations), axis=0) >= 2
        spread = np.full(len(times), np.nan)
        spread[enough] = np.nanmax(stations[:, enough], axis=0) - np.nanmin(stations[:, enough], axis=0)
        ax.plot(times - start, spread, "k", lw=1.5, label="max - min over the sweeping vehicles")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_ylabel("spread [m]"), ax.set_xlabel("mission time [s]"), ax.grid(True, alpha=0.3)
    ax.set_title("along-road station spread: how far apart along the road the vehicles sweep", fontsize=10)
    fig.suptitle(f"road search: camera footprint overlap of lane-adjacent UAVs over the sweep\n(true states;"
                 f" footprint {road.footprint:g} m, lanes {road.spacing:g} m apart; unshaded time counts)")
    save(fig, out_dir, "footprint_overlap.png")


def limit_of(summary, mission, plan, name):
    """The fleet's tightest limit `name` (v_max, a_max: summary.json or the mission file;
    v_d_max, a_d_max: plan.json), or None."""
    values = [x["limits"][name] for x in summary.get("vehicles", []) if x.get("limits")]
    if not values and name in ("v_d_max", "a_d_max"):
        values = [v["limits"][name] for v in plan.get("vehicles", []) if name in v.get("limits", {})]
    if not values:
        values = [v["limits"][name] for v in mission.get("vehicles", []) if name in (v.get("limits") or {})]
        if not values and mission.get("vehicles"):
            values = [{"v_d_max": 6.76, "a_d_max": 4.28, "v_max": 10.0, "a_max": 12.0}[name]]  # the loader's defaults
    return min(values) if values else None


def main(run_dir, control=None):
    out_dir = os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    states = by_vehicle(read_csv(os.path.join(run_dir, "states.csv")))
    guidance = by_vehicle(read_csv(os.path.join(run_dir, "guidance.csv")))
    summary = read_summary(run_dir)
    obstacles = read_obstacles(run_dir)
    start = summary.get("mission_start", 0.0)
    plan = read_json(os.path.join(run_dir, "plan.json"))
    mission = read_mission(run_dir)
    planned = planned_paths(os.path.join(run_dir, "plan.json"))
    order = vehicle_order(mission, states)
    colors = {vid: f"C{k % 10}" for k, vid in enumerate(order + sorted((set(states) | set(planned)) - set(order)))}
    road = Road(mission["road"], len(order)) if mission.get("road") else None
    sweep = sweep_plan_time(plan) if road else None
    if road and sweep is None:
        print("plot_run: the plan has no sweep (only the transition): no footprint overlap", file=sys.stderr)
    taus = plan_times(states, guidance, start)
    tasks = read_tasks(run_dir)

    plot_paths(out_dir, states, taus, planned, obstacles, colors, mission, road, sweep, start, tasks)
    if road and sweep:
        plot_footprint_overlap(out_dir, states, taus, order, road, sweep, excused_windows(run_dir, plan), start, colors, control,
                               tasks)

    # Path-following error from the truth joined with the virtual target at the same time.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for vid, g in guidance.items():
        s = states.get(vid)
        if s is None or not len(g["t"]):
            continue
        following = g["mode"] != "waiting"
        index = {round(t, 3): k for k, t in enumerate(s["t"])}
        rows = [(t, index.get(round(t, 3))) for t in g["t"][following]]
        keep = [k for k, (_, j) in enumerate(rows) if j is not None]
        if not keep:
            continue
        t = np.array([rows[k][0] for k in keep])
        j = np.array([rows[k][1] for k in keep])
        pc = np.column_stack([g["pcx"][following], g["pcy"][following], g["pcz"][following]])[keep]
        p = np.column_stack([s["px"][j], s["py"][j], s["pz"][j]])
        ax.plot(t - start, np.linalg.norm(pc - p, axis=1), color=colors[vid], label=f"UAV {vid}")
    draw_task_times(ax, tasks, start, colors)
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("|p_c - p| [m]")
    ax.set_title("path-following error: virtual target to true position, per vehicle (Fig. 7c)")
    ax.grid(True, alpha=0.3), ax.legend()
    save(fig, out_dir, "path_error.png")

    # Speeds: commanded (virtual target) and actual, against the limits.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for vid, s in states.items():
        ax.plot(s["t"] - start, np.linalg.norm(np.column_stack([s["vx"], s["vy"], s["vz"]]), axis=1),
                color=colors[vid], label=f"UAV {vid} actual")
    for vid, g in guidance.items():
        ax.plot(g["t"] - start, np.linalg.norm(np.column_stack([g["vcx"], g["vcy"], g["vcz"]]), axis=1), "--",
                color=colors.get(vid, "k"), lw=1, label=f"UAV {vid} virtual target")
    for name, style, label in (("v_max", "-", "v_max (controllers, Eq. 17)"), ("v_d_max", ":", "v_d,max (planning, Eq. 8)")):
        value = limit_of(summary, mission, plan, name)
        if value is not None:
            ax.axhline(value, color="r", ls=style, label=f"{label} = {value:g} m/s")
    draw_task_times(ax, tasks, start, colors)
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("speed [m/s]")
    ax.set_title("speed of each vehicle (true) and of its virtual target, against the limits (Fig. 7d)")
    ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=2)
    save(fig, out_dir, "speeds.png")

    # Accelerations (true) against the limits.
    if states and all("ax" in s for s in states.values()):
        fig, ax = plt.subplots(figsize=(10, 4.5))
        for vid, s in states.items():
            ax.plot(s["t"] - start, np.linalg.norm(np.column_stack([s["ax"], s["ay"], s["az"]]), axis=1),
                    color=colors[vid], lw=1, label=f"UAV {vid}")
        for name, style, label in (("a_max", "-", "a_max (controllers, Eq. 19)"),
                                   ("a_d_max", ":", "a_d,max (planning, Eq. 8)")):
            value = limit_of(summary, mission, plan, name)
            if value is not None:
                ax.axhline(value, color="r", ls=style, label=f"{label} = {value:g} m/s²")
        ax.set_xlabel("mission time [s]"), ax.set_ylabel("|a| [m/s²]")
        ax.set_title("acceleration of each vehicle (true states) against the limits (Fig. 7e)")
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=2)
        save(fig, out_dir, "acceleration.png")

    # Coordination: the error of Eq. 26 over common times and gamma_dot per vehicle.
    fig, (a2, a1) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    gammas = {}
    for vid, g in guidance.items():
        a1.plot(g["t"] - start, g["gamma_dot"], color=colors.get(vid, "k"), label=fr"UAV {vid} $\dot\gamma_{{{vid}}}$")
        gammas[vid] = dict(zip(np.round(g["t"], 3), g["gamma"]))
    for k, (vid, g) in enumerate(guidance.items()):
        # gamma_dot_d is shared state (Eq. 30): one curve per vehicle, drawn on top of each other when they agree.
        a1.plot(g["t"] - start, g["gamma_dot_d"], "--", color="k" if k == 0 else colors.get(vid, "k"),
                lw=1.2 if k == 0 else 0.8, label=r"$\dot\gamma_d$" + f" (UAV {vid})")
    common = sorted(set.intersection(*[set(v) for v in gammas.values()])) if len(gammas) > 1 else []
    if common:
        ids = list(gammas)
        err = [np.sqrt(sum((gammas[a][t] - gammas[b][t]) ** 2 for i, a in enumerate(ids) for b in ids[i + 1:]))
               for t in common]
        a2.plot(np.array(common) - start, err, "k")
    draw_task_times(a2, tasks, start, colors)
    draw_task_times(a1, tasks, start, colors, labels=False)
    a1.set_ylabel(r"$\dot\gamma$ [-]"), a1.grid(True, alpha=0.3), a1.legend(fontsize=8, ncol=2)
    a1.set_xlabel("mission time [s]")
    a1.set_title(r"rates of progression $\dot\gamma_i$ against the desired $\dot\gamma_d$ (Figs. 8b, 9c, 10d)")
    a2.set_ylabel("coordination error [s]"), a2.grid(True, alpha=0.3)
    a2.set_title(r"time-coordination error $\sqrt{\sum_{i<j} (\gamma_i - \gamma_j)^2}$ (Eq. 26; Figs. 8a, 9b, 10c)")
    save(fig, out_dir, "coordination.png")

    # Separation: every pair's distance over time, and the minimum, against E (and E_d).
    if len(states) > 1:
        fig, ax = plt.subplots(figsize=(10, 4.5))
        positions = {vid: dict(zip(np.round(s["t"], 3), np.column_stack([s["px"], s["py"], s["pz"]])))
                     for vid, s in states.items()}
        times = sorted(set.intersection(*[set(v) for v in positions.values()]))
        ids = [v for v in order if v in positions] + sorted(set(positions) - set(order))
        pairs = [(a, b) for i, a in enumerate(ids) for b in ids[i + 1:]]
        t = np.array(times) - start
        distances = {(a, b): np.array([np.linalg.norm(positions[a][x] - positions[b][x]) for x in times])
                     for a, b in pairs}
        if len(pairs) <= 10:
            for k, (a, b) in enumerate(pairs):
                ax.plot(t, distances[(a, b)], color=f"C{k % 10}", lw=1.2, label=f"UAV {a}-{b}")
        ax.plot(t, np.min(np.array(list(distances.values())), axis=0), "k", lw=2 if len(pairs) > 10 else 0.8,
                alpha=1.0 if len(pairs) > 10 else 0.6, label="min over pairs")
        if "required_separation" in summary:
            ax.axhline(summary["required_separation"], color="r", ls="-", label=f"required E = {summary['required_separation']:g} m")
        e_d = (mission.get("mission", {}).get("separation") or {}).get("planning")
        if e_d is not None:
            ax.axhline(e_d, color="r", ls=":", label=f"planning E_d = {e_d:g} m")
        ax.set_ylim(0.0, None)
        ax.set_xlabel("mission time [s]"), ax.set_ylabel("distance [m]")
        ax.set_title("inter-vehicle separation of every pair (true states) against E (Fig. 7b)")
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=3)
        save(fig, out_dir, "separation.png")

    if obstacles:
        plot_obstacle_distance(out_dir, states, obstacles, summary, start, colors, control, fleet_stops(run_dir))
    plot_replans(run_dir, out_dir, obstacles, colors)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUNDIR")
    parser.add_argument("--control", metavar="CONTROL_RUNDIR",
                        help="a control run of the same mission (e.g. avoidance off): its obstacle clearance and"
                             " footprint overlap drawn dashed")
    args = parser.parse_args()
    main(args.run_dir, args.control)
