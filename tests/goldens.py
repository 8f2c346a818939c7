#!/usr/bin/python3
"""Physics regression goldens: a few seeded trials whose outcomes and key figures are stored in
tests/goldens/expected.json and compared with stated tolerances.

  tests/goldens.py check GRASPLAB [--goldens DIR]    # exit 1 with an expected-vs-got table on change
  tests/goldens.py update GRASPLAB [--goldens DIR]   # rewrite expected.json (scripts/update-goldens)

Each *.toml in the goldens folder is run with `grasplab run` into a scratch folder; the figures of
every trial are read from its results.sqlite.
"""
import argparse
import json
import math
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile

# figure -> (absolute tolerance, relative tolerance); a figure passes when
# |got - expected| <= max(abs, rel * |expected|). Text figures must match exactly.
TOLERANCES = {
    "landing_duration_s": (0.05, 0.0),
    "touch_time_f1_s": (0.05, 0.0),
    "touch_time_f2_s": (0.05, 0.0),
    "touch_time_f3_s": (0.05, 0.0),
    "peak_fingertip_force_n": (1.0, 0.15),
    "peak_wrist_force_n": (1.0, 0.15),
    "object_rise_m": (0.005, 0.0),
    "placement_error_m": (0.005, 0.0),
}
EXACT = ("outcome", "touch_order")


def run_study(grasplab, descriptor, out):
    r = subprocess.run([grasplab, "run", descriptor, "--out", out, "-j", "2"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{descriptor}: grasplab run failed ({r.returncode}):\n{r.stderr}")


def figures(results_dir):
    c = sqlite3.connect(os.path.join(results_dir, "results.sqlite"))
    out = {}
    for row in c.execute("select condition_id, trial_index, outcome, touch_order, peak_fingertip_force_n, "
                         "peak_wrist_force_n, object_rise_m, placement_error_m, metrics_json from trials"):
        cond, trial, outcome, order, tip, wrist, rise, placement, metrics = row
        m = dict(json.loads(metrics))
        f = {"outcome": outcome, "touch_order": order, "peak_fingertip_force_n": tip, "peak_wrist_force_n": wrist,
             "object_rise_m": rise, "placement_error_m": placement}
        for k in ("landing_duration_s", "touch_time_f1_s", "touch_time_f2_s", "touch_time_f3_s"):
            f[k] = m.get("compliant_landing." + k)
        out[f"{cond}#{trial}"] = f
    return out


def collect(grasplab, goldens):
    tmp = tempfile.mkdtemp(prefix="grasplab_goldens_")
    try:
        result = {}
        for name in sorted(os.listdir(goldens)):
            if not name.endswith(".toml"):
                continue
            out = os.path.join(tmp, name[:-5])
            run_study(grasplab, os.path.join(goldens, name), out)
            for key, f in figures(out).items():
                result[f"{name[:-5]}:{key}"] = f
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def compare(expected, got):
    problems = []
    for trial in sorted(set(expected) | set(got)):
        if trial not in got:
            problems.append((trial, "(trial)", "present", "missing", ""))
            continue
        if trial not in expected:
            problems.append((trial, "(trial)", "absent", "new", "run scripts/update-goldens if intended"))
            continue
        e, g = expected[trial], got[trial]
        for k in EXACT:
            if e.get(k) != g.get(k):
                problems.append((trial, k, str(e.get(k)), str(g.get(k)), "must match"))
        for k, (abs_tol, rel_tol) in TOLERANCES.items():
            ev, gv = e.get(k), g.get(k)
            if ev is None and gv is None:
                continue
            if ev is None or gv is None or not math.isfinite(gv):
                problems.append((trial, k, str(ev), str(gv), "present in one only"))
                continue
            tol = max(abs_tol, rel_tol * abs(ev))
            if abs(gv - ev) > tol:
                problems.append((trial, k, f"{ev:.4g}", f"{gv:.4g}", f"tolerance {tol:.3g}"))
    return problems


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=["check", "update"])
    p.add_argument("grasplab")
    p.add_argument("--goldens", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "goldens"))
    a = p.parse_args()
    path = os.path.join(a.goldens, "expected.json")
    got = collect(a.grasplab, a.goldens)
    if a.mode == "update":
        with open(path, "w") as f:
            json.dump(got, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"wrote {path}: {len(got)} trials; review the diff like code")
        return 0
    with open(path) as f:
        expected = json.load(f)
    problems = compare(expected, got)
    if not problems:
        print(f"goldens: {len(got)} trials match {path}")
        return 0
    width = max(len(t) for t, *_ in problems)
    print(f"goldens: {len(problems)} figure(s) moved (expected vs got); if the change is intended, run "
          "scripts/update-goldens and review the diff")
    print(f"{'trial':<{width}}  {'figure':<24} {'expected':>12} {'got':>12}  note")
    for trial, k, e, g, note in problems:
        print(f"{trial:<{width}}  {k:<24} {e:>12} {g:>12}  {note}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
