#!/usr/bin/python3
"""Plots a fleet-plan/1 file like the article's Figs. 3-4, as PNG files.

Usage: /usr/bin/python3 scripts/plot_plan.py PLAN.json [--out DIR] [--E-d METRES]
       (default DIR: beside the plan; E_d drawn as a limit line when given)

  plan_paths.png         the planned paths in 3D and from above, start and goal marked
  plan_separation.png    inter-vehicle distance over time per pair (temporal separation, Fig. 3b)
                         and the distance from each path to the closest point of the other path
                         (spatial separation, Figs. 3c-e), against E_d
  plan_speed_accel.png   speed and total acceleration over time against v_d,max and a_d,max (Fig. 4)

The curves are drawn from samples (a picture); the planner's constraints were certified exactly.
"""
import argparse
import json
import os
from math import comb

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SAMPLES_PER_SEGMENT = 400


def bernstein(n, s):
    s = np.asarray(s)[:, None]
    k = np.arange(n + 1)[None, :]
    return np.array([comb(n, j) for j in range(n + 1)])[None, :] * s ** k * (1 - s) ** (n - k)


def sample_segment(seg, count):
    """Position, velocity, acceleration (world frame, w.r.t. time) of one segment at `count` times."""
    P = np.asarray(seg["spatial"], dtype=float)
    th = np.asarray(seg["timing"], dtype=float)
    T = float(seg["duration"])
    tau = np.linspace(0.0, 1.0, count)
    zc = T / 3.0 * np.array([0.0, th[0], th[0] + th[1], th[0] + th[1] + th[2]])
    zeta = np.clip(bernstein(3, tau) @ zc, 0.0, 1.0)
    theta = bernstein(2, tau) @ th
    theta_dot = (bernstein(1, tau) @ (2.0 * np.diff(th))) / T
    dP = 5.0 * np.diff(P, axis=0)
    ddP = 4.0 * np.diff(dP, axis=0)
    p = bernstein(5, zeta) @ P
    p1 = bernstein(4, zeta) @ dP
    p2 = bernstein(3, zeta) @ ddP
    v = p1 * theta[:, None]
    a = p2 * (theta ** 2)[:, None] + p1 * theta_dot[:, None]
    return tau * T, p, v, a


def sample_vehicle(vehicle):
    t0, ts, ps, vs, as_ = 0.0, [], [], [], []
    for seg in vehicle["segments"]:
        t, p, v, a = sample_segment(seg, SAMPLES_PER_SEGMENT)
        ts.append(t + t0), ps.append(p), vs.append(v), as_.append(a)
        t0 += float(seg["duration"])
    return np.concatenate(ts), np.vstack(ps), np.vstack(vs), np.vstack(as_)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("plan")
    parser.add_argument("--out", default=None)
    parser.add_argument("--E-d", dest="E_d", type=float, default=None, help="planning separation to draw")
    args = parser.parse_args()
    with open(args.plan) as f:
        plan = json.load(f)
    out = args.out or os.path.dirname(os.path.abspath(args.plan))
    os.makedirs(out, exist_ok=True)
    if plan.get("status") in ("infeasible", "error") or not plan.get("vehicles"):
        print(f"plot_plan: plan status {plan.get('status')}: {plan.get('message', '')} — nothing to draw")
        return
    E_d = args.E_d
    vehicles = {v["id"]: (v, *sample_vehicle(v)) for v in plan["vehicles"]}
    colors = {vid: f"C{k % 10}" for k, vid in enumerate(vehicles)}

    fig = plt.figure(figsize=(13, 6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    for vid, (_, t, p, v, a) in vehicles.items():
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], color=colors[vid], label=f"UAV {vid}")
        ax2.plot(p[:, 0], p[:, 1], color=colors[vid], label=f"UAV {vid}")
        ax2.plot(*p[0, :2], "o", color=colors[vid]), ax2.plot(*p[-1, :2], "s", color=colors[vid])
    ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]"), ax3.set_title("planned paths")
    ax2.set_xlabel("x [m]"), ax2.set_ylabel("y [m]"), ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_title("top view (o start, s goal)"), ax2.grid(True, alpha=0.3), ax2.legend()
    fig.tight_layout(), fig.savefig(os.path.join(out, "plan_paths.png"), dpi=110), plt.close(fig)

    ids = list(vehicles)
    pairs = [(a, b) for i, a in enumerate(ids) for b in ids[i + 1:]]
    if pairs:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.5))
        for a, b in pairs:
            ta, pa = vehicles[a][1], vehicles[a][2]
            tb, pb = vehicles[b][1], vehicles[b][2]
            common = np.linspace(0, min(ta[-1], tb[-1]), 2000)
            qa = np.column_stack([np.interp(common, ta, pa[:, k]) for k in range(3)])
            qb = np.column_stack([np.interp(common, tb, pb[:, k]) for k in range(3)])
            a1.plot(common, np.linalg.norm(qa - qb, axis=1), label=f"{a}-{b}")
            d = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2).min(axis=1)
            a2.plot(np.linspace(0, 1, len(d)), d, label=f"path {a} to path {b}")
        for ax in (a1, a2):
            if E_d:
                ax.axhline(E_d, color="r", ls=":", label="E_d")
            ax.grid(True, alpha=0.3), ax.legend(fontsize=8), ax.set_ylabel("distance [m]")
        a1.set_xlabel("t_d [s]"), a1.set_title(f"temporal separation (deconfliction: {plan.get('deconfliction')})")
        a2.set_xlabel("position along the first path (normalised)"), a2.set_title("spatial separation of the paths")
        fig.tight_layout(), fig.savefig(os.path.join(out, "plan_separation.png"), dpi=110), plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.5))
    for vid, (veh, t, p, v, a) in vehicles.items():
        a1.plot(t, np.linalg.norm(v, axis=1), color=colors[vid], label=f"UAV {vid}")
        a2.plot(t, np.linalg.norm(a, axis=1), color=colors[vid], label=f"UAV {vid}")
    limits = plan["vehicles"][0]["limits"]
    a1.axhline(limits["v_d_max"], color="r", ls=":", label="v_d,max")
    a2.axhline(limits["a_d_max"], color="r", ls=":", label="a_d,max")
    a1.set_xlabel("t_d [s]"), a1.set_ylabel("speed [m/s]"), a1.set_title("speed profiles")
    a2.set_xlabel("t_d [s]"), a2.set_ylabel("acceleration [m/s²]"), a2.set_title("total acceleration")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8)
    fig.tight_layout(), fig.savefig(os.path.join(out, "plan_speed_accel.png"), dpi=110), plt.close(fig)
    print(f"plot_plan: wrote plan_paths.png, plan_separation.png, plan_speed_accel.png in {out}")


if __name__ == "__main__":
    main()
