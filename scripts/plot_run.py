#!/usr/bin/python3
"""Draws a run directory's plots as PNG files in RUNDIR/plots/.

Usage: /usr/bin/python3 scripts/plot_run.py RUNDIR [--control CONTROL_RUNDIR]

  paths_3d.png         planned paths (plan.json) and flown paths (states.csv), 3D and top view,
                       with the obstacles (obstacles.csv): a sphere / circle where each was first,
                       its track when it moves
  path_error.png       path-following error |p_c - p| per vehicle over time
  speeds.png           commanded (virtual target) and actual speed per vehicle
  coordination.png     gamma_dot per vehicle against gamma_dot_d and the coordination error (Eq. 26)
  replan.png           each replan (plan_<k>.json): the replanned vehicle's original and new path
                       (its Bezier detour, Eq. 31) from above and from the side, with the obstacles
  separation_curve.png the separation curve d(t) = p_d(t) - p_o(t) of each replan before and after,
                       against the collision disc (the article's Fig. 6)
  separation.png       minimum inter-vehicle distance over time against the required E
  obstacle_distance.png  when obstacles.csv has rows: each vehicle's clearance to each obstacle's
                       surface (|p - p_o| - r, at the same t) over time against d_safe (the
                       article's Figs. 9a, 10a); --control adds the clearance of a control run
                       (e.g. avoidance off) dashed
"""
import argparse
import json
import os
from math import comb

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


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
    axes[0].set_title("trajectory replanning: original and replanned paths (top, side)")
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
        ax.set_title("separation curve d(t) = p_d(t) - p_o(t) (Eq. 31, top view)")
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
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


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


def draw_obstacles(ax3, ax2, obstacles):
    """Each obstacle: a wire sphere (3D) and a circle (top view) where it first was; a moving one's track."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    for k, (oid, o) in enumerate(obstacles.items()):
        r = o["radius"][0]
        c = np.array([o["px"][0], o["py"][0], o["pz"][0]])
        color = "dimgray"
        ax3.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                           color=color, lw=0.5, alpha=0.6)
        label = f"obstacle {oid} (r {r:g} m)"
        ax2.add_patch(plt.Circle((c[0], c[1]), r, color=color, alpha=0.35, label=label))
        moved = np.ptp(o["px"]) + np.ptp(o["py"]) + np.ptp(o["pz"]) > 1e-9
        if moved:
            ax3.plot(o["px"], o["py"], o["pz"], ":", color=color, lw=1.2)
            ax2.plot(o["px"], o["py"], ":", color=color, lw=1.2)
            ax2.add_patch(plt.Circle((o["px"][-1], o["py"][-1]), r, color=color, fill=False, ls="--"))
        ax3.text(c[0], c[1], c[2] + r, f"O{oid}", color=color, fontsize=8)
        ax2.annotate(f"O{oid} t={o['t'][0]:.1f}s", (c[0], c[1]), fontsize=7, color=color)


def plot_obstacle_distance(out_dir, states, obstacles, summary, start, colors, control=None):
    """Clearance to each obstacle's surface per vehicle (one panel per obstacle), d_safe as a line."""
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
        ax.set_ylabel("clearance [m]")
        ax.set_title(f"obstacle {oid}: distance to its surface |p - p_o| - r")
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=2)
    axes[-1, 0].set_xlabel("mission time [s]")
    save(fig, out_dir, "obstacle_distance.png")


def main(run_dir, control=None):
    out_dir = os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    states = by_vehicle(read_csv(os.path.join(run_dir, "states.csv")))
    guidance = by_vehicle(read_csv(os.path.join(run_dir, "guidance.csv")))
    summary = read_summary(run_dir)
    obstacles = read_obstacles(run_dir)
    start = summary.get("mission_start", 0.0)
    planned = planned_paths(os.path.join(run_dir, "plan.json"))
    colors = {vid: f"C{k % 10}" for k, vid in enumerate(sorted(set(states) | set(planned)))}

    # Paths: 3D and top view.
    fig = plt.figure(figsize=(13, 6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    for vid, path in planned.items():
        ax3.plot(path[:, 0], path[:, 1], path[:, 2], "--", color=colors[vid], lw=1, alpha=0.7)
        ax2.plot(path[:, 0], path[:, 1], "--", color=colors[vid], lw=1, alpha=0.7)
    for vid, s in states.items():
        ax3.plot(s["px"], s["py"], s["pz"], color=colors[vid], lw=1.5, label=f"UAV {vid}")
        ax2.plot(s["px"], s["py"], color=colors[vid], lw=1.5, label=f"UAV {vid}")
        ax2.plot(s["px"][0], s["py"][0], "o", color=colors[vid])
    draw_obstacles(ax3, ax2, obstacles)
    ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
    ax3.set_title("flown (solid) and planned (dashed) paths")
    ax2.set_xlabel("x [m]"), ax2.set_ylabel("y [m]"), ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_title("top view (o: spawn point)"), ax2.grid(True, alpha=0.3), ax2.legend()
    save(fig, out_dir, "paths_3d.png")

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
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("|p_c - p| [m]")
    ax.set_title("path-following error"), ax.grid(True, alpha=0.3), ax.legend()
    save(fig, out_dir, "path_error.png")

    # Speeds: commanded (virtual target) and actual.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for vid, s in states.items():
        ax.plot(s["t"] - start, np.linalg.norm(np.column_stack([s["vx"], s["vy"], s["vz"]]), axis=1),
                color=colors[vid], label=f"UAV {vid} actual")
    for vid, g in guidance.items():
        ax.plot(g["t"] - start, np.linalg.norm(np.column_stack([g["vcx"], g["vcy"], g["vcz"]]), axis=1), "--",
                color=colors.get(vid, "k"), lw=1, label=f"UAV {vid} virtual target")
    limits = [v["limits"]["v_d_max"] for v in json.load(open(os.path.join(run_dir, "plan.json")))["vehicles"]] \
        if os.path.exists(os.path.join(run_dir, "plan.json")) else []
    if limits:
        ax.axhline(min(limits), color="r", ls=":", label="v_d,max")
    ax.set_xlabel("mission time [s]"), ax.set_ylabel("speed [m/s]")
    ax.set_title("speed profiles"), ax.grid(True, alpha=0.3), ax.legend(fontsize=8, ncol=2)
    save(fig, out_dir, "speeds.png")

    # Coordination: gamma_dot per vehicle and the error of Eq. 26 over common times.
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    gammas = {}
    for vid, g in guidance.items():
        a1.plot(g["t"] - start, g["gamma_dot"], color=colors.get(vid, "k"), label=f"UAV {vid}")
        gammas[vid] = dict(zip(np.round(g["t"], 3), g["gamma"]))
    if guidance:
        first = next(iter(guidance.values()))
        a1.plot(first["t"] - start, first["gamma_dot_d"], "k--", lw=1, label="gamma_dot_d")
    common = sorted(set.intersection(*[set(v) for v in gammas.values()])) if len(gammas) > 1 else []
    if common:
        ids = list(gammas)
        err = [np.sqrt(sum((gammas[a][t] - gammas[b][t]) ** 2 for i, a in enumerate(ids) for b in ids[i + 1:]))
               for t in common]
        a2.plot(np.array(common) - start, err, "k")
    a1.set_ylabel("gamma_dot [-]"), a1.grid(True, alpha=0.3), a1.legend(fontsize=8)
    a2.set_ylabel("coordination error (Eq. 26) [s]"), a2.set_xlabel("mission time [s]"), a2.grid(True, alpha=0.3)
    a1.set_title("time coordination")
    save(fig, out_dir, "coordination.png")

    # Separation: minimum distance over all pairs at each time.
    if len(states) > 1:
        fig, ax = plt.subplots(figsize=(10, 4))
        positions = {vid: dict(zip(np.round(s["t"], 3), np.column_stack([s["px"], s["py"], s["pz"]])))
                     for vid, s in states.items()}
        times = sorted(set.intersection(*[set(v) for v in positions.values()]))
        ids = list(positions)
        dmin = [min(np.linalg.norm(positions[a][t] - positions[b][t]) for i, a in enumerate(ids) for b in ids[i + 1:])
                for t in times]
        ax.plot(np.array(times) - start, dmin, "k", label="min over pairs")
        if "required_separation" in summary:
            ax.axhline(summary["required_separation"], color="r", ls=":", label="required E")
        ax.set_xlabel("mission time [s]"), ax.set_ylabel("distance [m]")
        ax.set_title("inter-vehicle separation"), ax.grid(True, alpha=0.3), ax.legend()
        save(fig, out_dir, "separation.png")

    if obstacles:
        plot_obstacle_distance(out_dir, states, obstacles, summary, start, colors, control)
    plot_replans(run_dir, out_dir, obstacles, colors)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUNDIR")
    parser.add_argument("--control", metavar="CONTROL_RUNDIR",
                        help="a control run of the same mission (e.g. avoidance off): its clearance drawn dashed")
    args = parser.parse_args()
    main(args.run_dir, args.control)
