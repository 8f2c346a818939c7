#!/usr/bin/env bash
# Every descriptor in experiments/ validates and runs one trial per condition; `grasplab trial`
# reproduces a row; the C++ twin of quickstart.toml gives the same trials as the TOML file.
set -u
grasplab=$1
experiments=$2
cpp_twin=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for f in "$experiments"/*.toml; do
  name=$(basename "$f" .toml)
  if ! "$grasplab" validate "$f" >/dev/null; then echo "FAIL: $name does not validate"; fail=1; continue; fi
  if "$grasplab" run "$f" --trials 1 -j 2 --out "$tmp/$name" >"$tmp/$name.out" 2>&1 && [ -s "$tmp/$name/summary.json" ] \
     && [ -s "$tmp/$name/trials.csv" ] && [ -s "$tmp/$name/results.sqlite" ]; then
    echo "ok: $name ($(($(wc -l <"$tmp/$name/trials.csv") - 1)) trials)"
  else
    echo "FAIL: $name did not run:"; cat "$tmp/$name.out"; fail=1
  fi
done
# `grasplab trial` re-runs one trial of a study with its own seed: the same outcome as its row.
row_outcome=$(/usr/bin/python3 -c "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if x['trial']=='0']; print(r[0]['outcome'])" "$tmp/quickstart/trials.csv")
"$grasplab" trial "$experiments/quickstart.toml" --condition 0 --trial 0 --trace "$tmp/trial0.csv" \
  --contacts "$tmp/contacts0.csv" --contacts-period 0.1 >"$tmp/trial.out" 2>&1
if grep -q ": $row_outcome" "$tmp/trial.out" && [ -s "$tmp/trial0.csv" ]; then
  echo "ok: grasplab trial reproduces trial 0 ($row_outcome) and writes its trace"
else
  echo "FAIL: grasplab trial gave: $(head -1 "$tmp/trial.out"), the study row says $row_outcome"; fail=1
fi
# The trace carries Bullet's solver work per physics step: iterations within the default cap of
# 50, at least one while anything touches, and rows.
if /usr/bin/python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); it=[float(x['solver_iterations']) for x in r]; rows=[float(x['solver_rows']) for x in r]; assert 0 < max(it) <= 50 and min(it) >= 0 and max(rows) > 0, (max(it), max(rows))" "$tmp/trial0.csv"; then
  echo "ok: the trace's solver columns"
else
  echo "FAIL: the trace's solver columns"; fail=1
fi
# Each finger's contact force from the object alone is part of its total (table and object), and
# the quickstart's trial 0 grasps, so some finger touches the object.
if /usr/bin/python3 -c "
import csv,sys
r=list(csv.DictReader(open(sys.argv[1])))
k=(1,2,3)
assert all(float(x[f'finger_object_force_{i}']) <= float(x[f'finger_force_{i}']) + 1e-9 for x in r for i in k)
assert max(float(x[f'finger_object_force_{i}']) for x in r for i in k) > 0.05
" "$tmp/trial0.csv"; then
  echo "ok: the trace's finger_object_force columns"
else
  echo "FAIL: the trace's finger_object_force columns"; fail=1
fi
# The outer link's force is part of its finger's; the contact file's points on the finger links
# (against anything outside the robot) add up to the trace's finger forces at the same instants.
if /usr/bin/python3 -c "
import csv,sys,collections
r=list(csv.DictReader(open(sys.argv[1])))
k=(1,2,3)
assert all(float(x[f'finger_outer_force_{i}']) <= float(x[f'finger_force_{i}']) + 1e-9 for x in r for i in k)
assert max(float(x[f'finger_outer_force_{i}']) for x in r for i in k) > 0.05
finger=collections.defaultdict(float); outer=collections.defaultdict(float)
for c in csv.DictReader(open(sys.argv[2])):
    if (c['body_a']=='robot')==(c['body_b']=='robot'): continue
    link=c['link_a'] if c['body_a']=='robot' else c['link_b']
    if '_finger' in link and (link.endswith('_inner') or link.endswith('_outer')):
        finger[c['t']]+=float(c['normal_force_n'])
        if link.endswith('_outer'): outer[c['t']]+=float(c['normal_force_n'])
rows={x['t']:x for x in r}
assert len(finger) > 10, len(finger)
for t,f in finger.items():
    x=rows[t]
    assert abs(f-sum(float(x[f'finger_force_{i}']) for i in k)) < 1e-3*max(1,f), (t,f)
    assert abs(outer[t]-sum(float(x[f'finger_outer_force_{i}']) for i in k)) < 1e-3*max(1,f), (t,outer[t])
" "$tmp/trial0.csv" "$tmp/contacts0.csv"; then
  echo "ok: the trace's finger_outer_force columns and the contact file agree"
else
  echo "FAIL: the trace's finger_outer_force columns or the contact file"; fail=1
fi
# The plotting scripts draw the quickstart's results and trace, and refuse bad input with exit 2.
scripts=$(cd "$experiments/../scripts" && pwd)
for plot in "plot_study.py $tmp/quickstart --out $tmp/rates.png:$tmp/rates.png" \
            "plot_turn.py $tmp/quickstart --out $tmp/turn.png:$tmp/turn.png" \
            "plot_error.py $tmp/quickstart --out $tmp/error.png:$tmp/error.png" \
            "plot_trace.py $tmp/trial0.csv --out $tmp/trace.png:$tmp/trace_grasp.png"; do
  args=${plot%%:*}; png=${plot##*:}
  if /usr/bin/python3 $scripts/$args >"$tmp/plot.out" 2>&1 && [ -s "$png" ]; then
    echo "ok: ${args%% *} draws $(basename "$png")"
  else
    echo "FAIL: ${args%% *}:"; cat "$tmp/plot.out"; fail=1
  fi
done
for bad in "plot_study.py $tmp/nothing" "plot_turn.py $tmp/nothing" "plot_error.py $tmp/nothing" "plot_error.py $tmp/quickstart --dead-zone-cm -1" "plot_trace.py $tmp/quickstart/summary.json" "plot_turn.py $tmp/quickstart --bins 30,10"; do
  /usr/bin/python3 $scripts/$bad >/dev/null 2>"$tmp/plot.err"; rc=$?
  if [ $rc -eq 2 ] && [ -s "$tmp/plot.err" ]; then echo "ok: ${bad%% *} refuses bad input (exit 2)"; else echo "FAIL: ${bad%% *} on bad input: exit $rc"; cat "$tmp/plot.err"; fail=1; fi
done
# The C++ twin: the same rows as quickstart.toml, but for the wall-clock column.
"$cpp_twin" "$tmp/cpp" 1 2 >/dev/null || { echo "FAIL: the C++ twin did not run"; fail=1; }
strip() { /usr/bin/python3 -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    r.pop('wall_time_s')
    print(sorted(r.items()))" "$1"; }
if [ -s "$tmp/cpp/trials.csv" ] && [ "$(strip "$tmp/quickstart/trials.csv")" == "$(strip "$tmp/cpp/trials.csv")" ]; then
  echo "ok: the C++ twin's trials equal quickstart.toml's"
else
  echo "FAIL: the C++ twin's trials differ from quickstart.toml's"; diff <(strip "$tmp/quickstart/trials.csv") <(strip "$tmp/cpp/trials.csv") | head; fail=1
fi
exit $fail
