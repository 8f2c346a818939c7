#!/usr/bin/env bash
# Runs `grasplab inspect` on every malformed URDF in a folder and `grasplab validate` on every
# malformed descriptor in its descriptors/ folder. Each must exit with code 2 within
# a few seconds and print a message naming the file and the text its first line expects
# (<!-- expect: TEXT -->). Prints "N passed, N failed".
set -u
grasplab=$1
dir=$2
pass=0 fail=0
for f in "$dir"/*.urdf; do
  expect=$(head -n 1 "$f" | sed -n 's/.*<!-- expect: \(.*\) -->.*/\1/p')
  out=$(timeout 10 "$grasplab" inspect "$f" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -eq 2 ] && [[ "$out" == *"$f"* ]] && [[ "$out" == *"$expect"* ]]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $(basename "$f"): exit $rc, expected '$expect' and the file name in: $out"
  fi
done
# Malformed experiment descriptors (first line: # expect: TEXT), checked by `grasplab validate`.
for f in "$dir"/descriptors/*.toml; do
  expect=$(head -n 1 "$f" | sed -n 's/^# expect: \(.*\)$/\1/p')
  out=$(timeout 10 "$grasplab" validate "$f" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -eq 2 ] && [[ "$out" == *"$f"* ]] && [[ "$out" == *"$expect"* ]]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $(basename "$f"): exit $rc, expected '$expect' and the file name in: $out"
  fi
done
out=$("$grasplab" validate "$dir/descriptors/does_not_exist.toml" 2>&1 >/dev/null); rc=$?
if [ "$rc" -eq 2 ] && [[ "$out" == *does_not_exist.toml* ]]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL missing descriptor: exit $rc: $out"; fi
# A file that does not exist is bad input too.
out=$("$grasplab" inspect "$dir/does_not_exist.urdf" 2>&1 >/dev/null); rc=$?
if [ "$rc" -eq 2 ] && [[ "$out" == *does_not_exist.urdf* ]]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL missing file: exit $rc: $out"; fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
