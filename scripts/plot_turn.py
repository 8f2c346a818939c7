#!/usr/bin/python3
"""Success rate against how far the object turned in the grip over the lift, from study folders.

  scripts/plot_turn.py RESULTS_DIR [RESULTS_DIR ...] [--out PNG] [--bins 0,10,20,30,45,180]

Reads each folder's trials.csv (its `in_hand_rotation_deg` column: the angle, in degrees, that the
object's frame turned in the palm frame from the start of the lift to the end of its hold; ground
truth, empty for trials that ended before it). One panel per method (and folder, when several are
given), one line per object and one for all objects: the success rate of the trials in each bin of
the turn, with Wilson 95% intervals and the trial counts. Trials without a turn are left out.
Runs with Debian's /usr/bin/python3 and python3-matplotlib.
"""
import argparse
import csv
import os

from plot_common import bad_input, wilson  # also selects matplotlib's Agg backend
import matplotlib.pyplot as plt  # after plot_common: the backend is chosen first


def load(dirs):
    """(panel, object, turn_deg, success) for every trial with a measured turn."""
    rows = []
    for d in dirs:
        path = os.path.join(d, "trials.csv")
        try:
            with open(path, newline="") as f:
                reader = csv.DictReader(f)
                if "in_hand_rotation_deg" not in (reader.fieldnames or []):
                    bad_input(f"{path}: no in_hand_rotation_deg column (written before GraspLab recorded it; "
                             "resume the study into the folder to add it to new trials)")
                for r in reader:
                    if r["in_hand_rotation_deg"] == "":
                        continue
                    panel = r["method"] if len(dirs) == 1 else f"{os.path.basename(os.path.normpath(d))}: {r['method']}"
                    rows.append((panel, r["object"], float(r["in_hand_rotation_deg"]), r["outcome"] == "success"))
        except OSError as e:
            bad_input(f"{path}: {e}")
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+")
    p.add_argument("--out", default=None, help="PNG path (default: DIR/success_by_turn.png)")
    p.add_argument("--bins", default="0,10,20,30,45,180", help="bin edges in deg, increasing (default 0,10,20,30,45,180)")
    a = p.parse_args()
    try:
        edges = [float(x) for x in a.bins.split(",")]
    except ValueError:
        bad_input(f"--bins: '{a.bins}' is not a comma-separated list of numbers")
    if len(edges) < 2 or any(b <= a_ for a_, b in zip(edges, edges[1:])):
        bad_input(f"--bins: '{a.bins}' needs at least two increasing edges")
    rows = load(a.dirs)
    if not rows:
        bad_input("no trial with a measured turn in the grip (none reached the end of a lift)")
    out = a.out or os.path.join(a.dirs[0], "success_by_turn.png")

    panels = sorted({r[0] for r in rows})
    objects = sorted({r[1] for r in rows})
    labels = [f"{lo:g}-{hi:g}" for lo, hi in zip(edges, edges[1:])]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), sharey=True, squeeze=False)
    for ax, panel in zip(axes[0], panels):
        for obj in objects + ["all"]:
            xs, ys, lo_err, hi_err, counts = [], [], [], [], []
            for i, (lo, hi) in enumerate(zip(edges, edges[1:])):
                sel = [r for r in rows if r[0] == panel and (obj == "all" or r[1] == obj) and lo <= r[2] < hi]
                if not sel:
                    continue
                k = sum(1 for r in sel if r[3])
                rate = k / len(sel)
                ci = wilson(k, len(sel))
                xs.append(i)
                ys.append(100 * rate)
                lo_err.append(100 * (rate - ci[0]))
                hi_err.append(100 * (ci[1] - rate))
                counts.append(f"{k}/{len(sel)}")
            if not xs:
                continue
            style = {"color": "black", "linewidth": 2} if obj == "all" else {}
            ax.errorbar(xs, ys, yerr=[lo_err, hi_err], marker="o", capsize=3, label=obj, **style)
            if obj == "all":
                for x, y, c in zip(xs, ys, counts):
                    ax.annotate(c, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_title(panel, fontsize=9)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_xlabel("turn in the grip over the lift (deg)")
        ax.set_ylim(-5, 105)
    axes[0][0].set_ylabel("success rate (%), Wilson 95% CI")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
