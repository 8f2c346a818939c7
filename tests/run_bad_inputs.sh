#!/usr/bin/env bash
# Runs `grasplab inspect` on every malformed URDF in a folder and `grasplab validate` on every
# malformed descriptor in its descriptors/ folder. Each must exit with code 2 within
# a few seconds and print a message naming the file and the text its first line expects
# (<!-- expect: TEXT --> or # expect: TEXT). Prints "N passed, N failed".
set -u
grasplab=$1
dir=$2
pass=0 fail=0

# check SUBCOMMAND FILE EXPECTED_TEXT: exit code 2 and a message with the file and the text.
check() {
  local out rc
  out=$(timeout 10 "$grasplab" "$1" "$2" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -eq 2 ] && [[ "$out" == *"$2"* ]] && [[ "$out" == *"$3"* ]]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $(basename "$2"): exit $rc, expected '$3' and the file name in: $out"
  fi
}

for f in "$dir"/*.urdf; do
  check inspect "$f" "$(head -n 1 "$f" | sed -n 's/.*<!-- expect: \(.*\) -->.*/\1/p')"
done
for f in "$dir"/descriptors/*.toml; do
  check validate "$f" "$(head -n 1 "$f" | sed -n 's/^# expect: \(.*\)$/\1/p')"
done
# A file that does not exist is bad input too.
check validate "$dir/descriptors/does_not_exist.toml" ""
check inspect "$dir/does_not_exist.urdf" ""
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
