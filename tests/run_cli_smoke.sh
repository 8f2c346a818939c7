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
check smoke "$grasplab" smoke --assets "$assets" --seconds 2
check plugins sh -c "'$grasplab' plugins | grep -q '^compliant_landing '"
check plugins-json sh -c "'$grasplab' plugins --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); p=[x for x in d[\"plugins\"] if x[\"name\"]==\"compliant_landing\"][0]; assert any(q[\"name\"]==\"strain_threshold_counts\" and q[\"default\"]==50 for q in p[\"parameters\"])'"
rm -f /tmp/grasplab_cli_smoke.$$
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
