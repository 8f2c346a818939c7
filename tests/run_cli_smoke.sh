#!/usr/bin/env bash
# The program's own front door: --help, --version, inspect (text and JSON) on every asset, and the
# physics smoke run. Prints "N passed, N failed".
set -u
grasplab=$1
assets=$2
pass=0 fail=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@" >/tmp/grasplab_cli_smoke.$$ 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $name"; cat /tmp/grasplab_cli_smoke.$$; fi
}
check help "$grasplab" --help
check version sh -c "'$grasplab' --version | grep -q '^grasplab [0-9]'"
check inspect-help "$grasplab" inspect --help
for f in "$assets"/robots/*.urdf "$assets"/scenes/*.urdf "$assets"/objects/*.urdf; do
  check "inspect $(basename "$f")" "$grasplab" inspect "$f"
  check "inspect --json $(basename "$f")" sh -c "'$grasplab' inspect --json '$f' | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); assert all(k in d for k in (\"links\",\"joints\",\"dof\",\"total_mass_kg\"))'"
done
# An articulated body as an object (--as-object): its grasp site and resting poses at joints 0;
# without the flag a body with joints (a robot) shows none.
check inspect-as-object sh -c "'$grasplab' inspect --json --as-object '$assets/robots/bh280.urdf' | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"dof\"] > 0 and len(d[\"computed_resting_poses\"]) > 0 and d[\"grasp_site\"] is not None'"
# A body whose root link has no mass cannot be an object: --as-object refuses it (exit 2, file and line).
massless="$(dirname "$0")/bad_inputs/descriptors/objects_beside/massless_root.urdf"
check inspect-as-object-massless-root sh -c "'$grasplab' inspect --as-object '$massless' 2>&1; [ \$? -eq 2 ]"
check inspect-as-object-massless-root-message sh -c "'$grasplab' inspect --as-object '$massless' 2>&1 | grep -q 'massless_root.urdf:4: link .base_link.: an object is a free body'"
check inspect-robot-no-rests sh -c "'$grasplab' inspect --json '$assets/robots/bh280.urdf' | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"computed_resting_poses\"] == [] and d[\"grasp_site\"] is None'"
check smoke "$grasplab" smoke --assets "$assets" --seconds 2
check plugins sh -c "'$grasplab' plugins | grep -q '^compliant_landing '"
check plugins-json sh -c "'$grasplab' plugins --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); p=[x for x in d[\"plugins\"] if x[\"name\"]==\"compliant_landing\"][0]; assert any(q[\"name\"]==\"strain_threshold_counts\" and q[\"default\"]==50 for q in p[\"parameters\"])'"
# The benchmark's figures as fields (issue 8), on a quick landing study: every field present and
# positive, and the per-primitive real-time factor for the one primitive the study runs.
bench_study="$(cd "$(dirname "$0")" && pwd)/data/studies/kill_resume.toml"
check bench-json sh -c "'$grasplab' bench --json --assets '$assets' --descriptor '$bench_study' --study-trials 1 | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); keys=(\"raw_bullet_steps_per_s\",\"grasplab_steps_per_s\",\"trial_rtf\",\"trials_per_min_j1\",\"trials_per_min_j2\",\"parallel_efficiency\",\"world_peak_rss_mb\",\"study_startup_s\"); assert all(d[k] > 0 for k in keys), d; assert d[\"overhead_ratio\"] > -1; assert d[\"phase_rtf\"][\"compliant_landing\"] > 0; s=d[\"phase_solver\"][\"compliant_landing\"]; assert s[\"iterations_per_step\"] > 0 and s[\"contact_rows_per_step\"] > 0 and s[\"rows_per_step\"] >= s[\"contact_rows_per_step\"] + s[\"friction_rows_per_step\"], s; assert all(t[\"steps\"][0][\"step\"] == \"compliant_landing\" for t in d[\"trials\"])'"
# A relative --assets is relative to the working directory, not to the descriptor's folder.
check assets-relative-to-cwd sh -c "cd '$assets/..' && '$grasplab' validate --assets '$(basename "$assets")' '$bench_study'"
# A bad whole-number option is refused with exit 2 and a message naming the rule (not a range up
# to the largest double).
check trial-negative-index sh -c "'$grasplab' trial --assets '$assets' '$bench_study' --condition 0 --trial -1 2>&1; [ \$? -eq 2 ]"
check trial-negative-index-message sh -c "'$grasplab' trial --assets '$assets' '$bench_study' --condition 0 --trial -1 2>&1 | grep -q -- '--trial: must be a whole number >= 0, got -1'"
check seed-not-a-number sh -c "'$grasplab' run --assets '$assets' '$bench_study' --seed 3x 2>&1 | grep -q -- \"--seed: '3x' is not a whole number\""
rm -f /tmp/grasplab_cli_smoke.$$
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
