#!/usr/bin/python3
"""Draws a trial trace (grasplab run --trace) like the paper's figures.

  scripts/plot_trace.py TRACE.csv [--out PNG] [--phase landing|grasp|all]

landing (paper Fig. 10): touch states, strains, commanded hand linear and angular velocity during
compliant_landing. grasp (Fig. 12): finger positions and targets, reached/stuck flags, wrist force
and the compliant velocity during compliant_grasp. all: both figures (two PNG files).
Runs with Debian's /usr/bin/python3 and python3-matplotlib.
"""
import argparse
import csv
import os

from plot_common import bad_input  # also selects matplotlib's Agg backend
import matplotlib.pyplot as plt  # after plot_common: the backend is chosen first


def load(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        bad_input(f"{path}: {e}")
    if not rows:
        bad_input(f"{path}: empty trace")
    if "primitive" not in rows[0]:
        bad_input(f"{path}: not a GraspLab trace (no 'primitive' column)")
    cols = {}
    for line, r in enumerate(rows, start=2):
        for key, value in r.items():
            if key == "primitive":
                cols.setdefault(key, []).append(value)
                continue
            try:
                cols.setdefault(key, []).append(float(value))
            except (TypeError, ValueError):
                bad_input(f"{path}:{line}: column '{key}' holds '{value}', not a number")
    return cols


def select(cols, primitive):
    idx = [i for i, p in enumerate(cols["primitive"]) if p == primitive]
    if not idx:
        return None
    t0 = cols["t"][idx[0]]
    out = {k: [v[i] for i in idx] for k, v in cols.items()}
    out["t"] = [t - t0 for t in out["t"]]
    return out


def landing_figure(c, title, path):
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(7, 8))
    for f in range(1, 4):
        ax[0].step(c["t"], [v + 1.2 * (f - 1) for v in c[f"contact_{f}"]], where="post", label=f"finger {f}")
        ax[1].plot(c["t"], c[f"strain_{f}"], label=f"finger {f}")
    ax[0].set_ylabel("touch (ground truth)")
    ax[0].set_yticks([])
    ax[0].legend(loc="upper left", fontsize=8)
    ax[1].set_ylabel("strain (counts)")
    ax[2].plot(c["t"], c["hand_vz"], label="v_z (palm normal)")
    ax[2].plot(c["t"], c["hand_vx"], label="v_x", alpha=0.6)
    ax[2].plot(c["t"], c["hand_vy"], label="v_y", alpha=0.6)
    ax[2].set_ylabel("hand velocity (m/s)")
    ax[2].legend(fontsize=8)
    for k in ("wx", "wy", "wz"):
        ax[3].plot(c["t"], c[f"hand_{k}"], label=f"w_{k[1]}")
    ax[3].set_ylabel("hand angular\nvelocity (rad/s)")
    ax[3].set_xlabel("time since the landing started (s)")
    ax[3].legend(fontsize=8)
    fig.suptitle(f"Compliant landing (cf. paper Fig. 10)\n{title}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def grasp_figure(c, title, path):
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(7, 8))
    for f in range(1, 4):
        line, = ax[0].plot(c["t"], c[f"finger_q_{f}"], label=f"finger {f}")
        ax[0].plot(c["t"], c[f"finger_target_{f}"], "--", color=line.get_color(), alpha=0.6)
        ax[1].step(c["t"], [v + 2.4 * (f - 1) for v in c[f"reached_{f}"]], where="post", color=line.get_color(), label=f"reached {f}")
        ax[1].step(c["t"], [1.1 * v + 2.4 * (f - 1) for v in c[f"stuck_{f}"]], where="post", color=line.get_color(), linestyle=":",
                   label=f"stuck {f}")
    ax[0].set_ylabel("inner joint (rad)\n(dashed: waypoint)")
    ax[0].legend(fontsize=8)
    ax[1].set_ylabel("reached / stuck")
    ax[1].set_yticks([])
    ax[1].legend(fontsize=7, ncol=3)
    ax[2].plot(c["t"], c["wrist_fz"], label="F_z")
    ax[2].plot(c["t"], c["wrist_fx"], label="F_x", alpha=0.6)
    ax[2].plot(c["t"], c["wrist_fy"], label="F_y", alpha=0.6)
    ax[2].set_ylabel("wrist force (N)")
    ax[2].legend(fontsize=8)
    ax[3].plot(c["t"], c["hand_vz"])
    ax[3].set_ylabel("compliant velocity\nv_z (m/s)")
    ax[3].set_xlabel("time since the grasp started (s)")
    fig.suptitle(f"Compliant grasp (cf. paper Fig. 12)\n{title}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace")
    p.add_argument("--out", help="PNG path (default: beside the trace); with --phase all, a stem")
    p.add_argument("--phase", choices=["landing", "grasp", "all"], default="all")
    a = p.parse_args()
    cols = load(a.trace)
    stem = a.out[:-4] if a.out and a.out.endswith(".png") else (a.out or os.path.splitext(a.trace)[0])
    title = os.path.basename(a.trace)
    made = []
    if a.phase in ("landing", "all"):
        c = select(cols, "compliant_landing")
        if c:
            path = a.out if a.phase == "landing" and a.out else stem + "_landing.png"
            landing_figure(c, title, path)
            made.append(path)
    if a.phase in ("grasp", "all"):
        c = select(cols, "compliant_grasp")
        if c:
            path = a.out if a.phase == "grasp" and a.out else stem + "_grasp.png"
            grasp_figure(c, title, path)
            made.append(path)
    if not made:
        bad_input(f"{a.trace}: no {a.phase} phase in this trace")
    for m in made:
        print(m)


if __name__ == "__main__":
    main()
