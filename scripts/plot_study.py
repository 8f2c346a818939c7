#!/usr/bin/python3
"""Success rates with their Wilson 95% intervals, from one or more study folders.

  scripts/plot_study.py RESULTS_DIR [RESULTS_DIR ...] [--out PNG] [--x FACTOR]

Default: one bar per condition. With --x perception (or another factor): success rate against
that factor, one line per method, one panel per object (the comparison figure).
Runs with Debian's /usr/bin/python3 and python3-matplotlib.
"""
import argparse
import json
import os

from plot_common import bad_input  # also selects matplotlib's Agg backend
import matplotlib.pyplot as plt  # after plot_common: the backend is chosen first


def load(dirs):
    conditions = []
    for d in dirs:
        path = os.path.join(d, "summary.json")
        try:
            with open(path) as f:
                s = json.load(f)
        except (OSError, ValueError) as e:
            bad_input(f"{path}: {e}")
        for c in s["conditions"]:
            c["study"] = s["study"]
            c["folder"] = os.path.basename(os.path.normpath(d))
            conditions.append(c)
    return conditions


def label(c, varying, with_folder):
    text = "\n".join(f"{k}={c['factors'][k]}" for k in varying) or c["id"]
    return f"{c['folder']}\n{text}" if with_folder else text


def bars(conditions, out):
    keys = list(conditions[0]["factors"].keys())
    varying = [k for k in keys if len({c["factors"][k] for c in conditions}) > 1]
    fig, ax = plt.subplots(figsize=(max(5, 1.7 * len(conditions)), 4.5))
    xs = range(len(conditions))
    rates = [100 * c["success_rate"] for c in conditions]
    lo = [max(0.0, 100 * (c["success_rate"] - c["ci95"][0])) for c in conditions]
    hi = [max(0.0, 100 * (c["ci95"][1] - c["success_rate"])) for c in conditions]
    ax.bar(xs, rates, yerr=[lo, hi], capsize=4, color="#4c72b0")
    for x, c in zip(xs, conditions):
        ax.text(x, 100 * c["ci95"][1] + 2, f"{c['successes']}/{c['trials']}", ha="center", fontsize=8)
    ax.set_xticks(list(xs))
    with_folder = len({c["folder"] for c in conditions}) > 1
    ax.set_xticklabels([label(c, varying, with_folder) for c in conditions], fontsize=8)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate (%) with Wilson 95% CI")
    ax.set_title(", ".join(sorted({c["study"] for c in conditions})))
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def lines(conditions, factor, out):
    objects = sorted({c["factors"]["object"] for c in conditions})
    levels = []
    for c in conditions:  # the order the study lists them
        if c["factors"][factor] not in levels:
            levels.append(c["factors"][factor])
    methods = sorted({c["factors"].get("method", "") for c in conditions})
    fig, axes = plt.subplots(1, len(objects), figsize=(3.2 * len(objects), 3.6), sharey=True, squeeze=False)
    for ax, obj in zip(axes[0], objects):
        for m in methods:
            pts = []
            for i, level in enumerate(levels):
                for c in conditions:
                    if c["factors"]["object"] == obj and c["factors"].get("method", "") == m and c["factors"][factor] == level:
                        pts.append((i, c))
            if not pts:
                continue
            xs = [i for i, _ in pts]
            ys = [100 * c["success_rate"] for _, c in pts]
            err = [[max(0.0, 100 * (c["success_rate"] - c["ci95"][0])) for _, c in pts],
                   [max(0.0, 100 * (c["ci95"][1] - c["success_rate"])) for _, c in pts]]
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=m)
        ax.set_title(obj)
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels(levels, rotation=30, fontsize=8)
        ax.set_ylim(-5, 105)
        ax.set_xlabel(factor)
    axes[0][0].set_ylabel("success rate (%)")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+")
    p.add_argument("--out", default=None, help="PNG path (default: DIR/success_rates.png)")
    p.add_argument("--x", default=None, help="factor on the x axis (one panel per object, one line per method)")
    a = p.parse_args()
    conditions = load(a.dirs)
    if not conditions:
        bad_input("no conditions")
    out = a.out or os.path.join(a.dirs[0], "success_rates.png")
    if a.x:
        if a.x not in conditions[0]["factors"]:
            bad_input(f"no factor '{a.x}' (factors: {', '.join(conditions[0]['factors'])})")
        lines(conditions, a.x, out)
    else:
        bars(conditions, out)
    print(out)


if __name__ == "__main__":
    main()
