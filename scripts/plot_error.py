#!/usr/bin/python3
"""Which way a perception error hurts: success against where the launch centred the grasp.

  scripts/plot_error.py RESULTS_DIR [RESULTS_DIR ...] [--out PNG] [--dead-zone-cm 0.8]

Reads each folder's results.sqlite: every trial's samples `grasp_error_along_m`,
`grasp_error_across_m` and `grasp_error_yaw_rad` (ground truth, recorded since 2026-12-24, session
38): the perceived grasp frame's origin less the true one's, along the true frame's x on the
support surface (the palm x the launch takes: the object's long axis, or its grasp site's x) and
across it (the surface normal cross along), and the perceived frame's turn about the normal
(right-handed). Trials without them (earlier runs) and trials at exact perception are left out.

Prints, per method and object (and per folder when several are given), the success rate with
Wilson 95% intervals in each cell of along (-, 0, +) by the turn's sign, and of across (-, 0, +),
where 0 means within --dead-zone-cm of zero; draws one panel per object and method: the trials'
(along, across) in cm, successes as circles and failures as crosses by outcome, the marker's
fill showing the turn's sign. Runs with Debian's /usr/bin/python3 and python3-matplotlib.
"""
import argparse
import json
import os
import sqlite3

from plot_common import bad_input, wilson  # also selects matplotlib's Agg backend
import matplotlib.pyplot as plt  # after plot_common: the backend is chosen first

KEYS = ("grasp_error_along_m", "grasp_error_across_m", "grasp_error_yaw_rad")


def factors(condition_id):
    """{factor: level} from a condition id 'object=maglite,preshape=cup,...'."""
    out = {}
    for part in condition_id.split(","):
        k, _, v = part.partition("=")
        out[k] = v
    return out


def load(dirs):
    """(panel, object, along_m, across_m, yaw_rad, outcome) for every trial with the samples."""
    rows = []
    for d in dirs:
        path = os.path.join(d, "results.sqlite")
        if not os.path.isfile(path):
            bad_input(f"{path}: no results database here")
        try:
            db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
            records = db.execute("SELECT condition_id, outcome, samples_json FROM trials").fetchall()
            db.close()
        except sqlite3.Error as e:
            bad_input(f"{path}: {e}")
        for condition_id, outcome, samples_json in records:
            try:
                samples = dict(json.loads(samples_json))
            except (ValueError, TypeError) as e:
                bad_input(f"{path}: condition '{condition_id}': samples_json: {e}")
            if any(k not in samples for k in KEYS):
                continue
            along, across, yaw = (float(samples[k]) for k in KEYS)
            if abs(along) < 1e-9 and abs(across) < 1e-9 and abs(yaw) < 1e-9:
                continue  # exact perception (to rounding): no direction to speak of
            f = factors(condition_id)
            method = f.get("method", "?")
            panel = method if len(dirs) == 1 else f"{os.path.basename(os.path.normpath(d))}: {method}"
            rows.append((panel, f.get("object", "?"), along, across, yaw, outcome))
    return rows


def sign_label(value, dead_zone):
    return "0" if abs(value) <= dead_zone else ("+" if value > 0 else "-")


def cell(sel):
    k = sum(1 for r in sel if r[5] == "success")
    lo, hi = wilson(k, len(sel))
    return f"{k}/{len(sel)} [{100 * lo:.0f}, {100 * hi:.0f}]"


def table(rows, dead_zone):
    lines = []
    for panel in sorted({r[0] for r in rows}):
        for obj in sorted({r[1] for r in rows if r[0] == panel}):
            sel = [r for r in rows if r[0] == panel and r[1] == obj]
            lines.append(f"{panel}, {obj}: {cell(sel)} succeed (successes/trials [Wilson 95% CI, %])")
            lines.append(f"  {'along':>6}  {'turn -':>16}  {'turn +':>16}  {'either':>16}")
            for a in "-0+":
                row = [r for r in sel if sign_label(r[2], dead_zone) == a]
                if not row:
                    continue
                turned = [[r for r in row if (r[4] > 0) == positive] for positive in (False, True)]
                by_turn = [cell(part) if part else "-" for part in turned]
                lines.append(f"  {a:>6}  {by_turn[0]:>16}  {by_turn[1]:>16}  {cell(row):>16}")
            across = []
            for b in "-0+":
                part = [r for r in sel if sign_label(r[3], dead_zone) == b]
                if part:
                    across.append(f"{b} {cell(part)}")
            lines.append("  across: " + ", ".join(across))
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+")
    p.add_argument("--out", default=None, help="PNG path (default: DIR/success_by_error.png)")
    p.add_argument("--dead-zone-cm", type=float, default=0.8,
                   help="|along| or |across| up to this counts as 0 in the table (cm, default 0.8)")
    a = p.parse_args()
    if not a.dead_zone_cm >= 0:
        bad_input(f"--dead-zone-cm: {a.dead_zone_cm} is not a length >= 0")
    rows = load(a.dirs)
    if not rows:
        bad_input("no trial with a recorded grasp-frame error (exact perception only, or a study run before "
                  "GraspLab recorded grasp_error_*: re-run it)")
    print(table(rows, a.dead_zone_cm / 100.0))

    out = a.out or os.path.join(a.dirs[0], "success_by_error.png")
    panels = sorted({(r[0], r[1]) for r in rows})
    cols = min(3, len(panels))
    nrows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 4.0 * nrows), squeeze=False)
    outcomes = sorted({r[5] for r in rows if r[5] != "success"})
    palette = [3, 0, 1, 4, 5, 6, 7, 8, 9]  # tab10 without its green, which marks the successes
    colours = {o: plt.cm.tab10(palette[i % len(palette)]) for i, o in enumerate(outcomes)}
    for ax, (panel, obj) in zip(axes.flat, panels):
        sel = [r for r in rows if r[0] == panel and r[1] == obj]
        for outcome in ["success"] + outcomes:
            for positive in (False, True):
                pts = [r for r in sel if r[5] == outcome and (r[4] > 0) == positive]
                if not pts:
                    continue
                xs = [100 * r[2] for r in pts]
                ys = [100 * r[3] for r in pts]
                label = f"{outcome}, turn {'+' if positive else '-'}"
                if outcome == "success":
                    ax.scatter(xs, ys, s=22, marker="o", edgecolors="tab:green",
                               facecolors="tab:green" if positive else "none", label=label)
                else:
                    ax.scatter(xs, ys, s=30, marker="x" if positive else "+", color=colours[outcome], label=label)
        k = sum(1 for r in sel if r[5] == "success")
        ax.set_title(f"{panel}, {obj}: {k}/{len(sel)}", fontsize=9)
        ax.axhline(0, color="grey", linewidth=0.5)
        ax.axvline(0, color="grey", linewidth=0.5)
        ax.set_xlabel("along the grasp axis (cm)")
        ax.set_ylabel("across (cm)")
        ax.set_aspect("equal", adjustable="datalim")
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    legend = {}
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    fig.legend(list(legend.values()), list(legend.keys()), fontsize=7, loc="center right")
    fig.suptitle("where the launch centred the grasp, from the true grasp frame (successes filled or crosses x: turned +; "
                 "open or +: turned -)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 0.85, 1))
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
