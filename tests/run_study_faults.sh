#!/usr/bin/env bash
# Faults of a study run: kill -9 in the middle, then --resume, must lose and double nothing and
# end with the summary of an uninterrupted run; a second run on a folder in use must refuse
# (exit 3) while the first holds it; reusing a folder without --resume is refused (exit 2); two
# shards merged give the uninterrupted summary.
set -u
grasplab=$1
descriptor=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { if eval "$1"; then echo "ok: $2"; else echo "FAIL: $2"; fail=1; fi; }
rows() { /usr/bin/python3 -c "import sqlite3,sys; c=sqlite3.connect('file:'+sys.argv[1]+'?mode=ro', uri=True); print(c.execute('select count(*) from trials').fetchone()[0])" "$1/results.sqlite" 2>/dev/null || echo 0; }

"$grasplab" run "$descriptor" --out "$tmp/reference" -j 2 >/dev/null 2>&1
check "[ $? -eq 0 ]" "uninterrupted reference run"
total=$(rows "$tmp/reference")

"$grasplab" run "$descriptor" --out "$tmp/killed" -j 1 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ "$(rows "$tmp/killed")" -ge 3 ] && break
  sleep 0.1
done
"$grasplab" run "$descriptor" --out "$tmp/killed" --resume >"$tmp/busy.out" 2>&1
rc=$?
check "[ $rc -eq 3 ] && grep -q 'another grasplab run is writing' '$tmp/busy.out'" "a second run on a folder in use refuses (exit $rc)"
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
partial=$(rows "$tmp/killed")
check "[ $partial -ge 3 ] && [ $partial -lt $total ]" "killed in the middle ($partial of $total trials done)"

"$grasplab" run "$descriptor" --out "$tmp/killed" >/dev/null 2>"$tmp/reuse.err"
rc=$?
check "[ $rc -eq 2 ] && grep -q 'pass --resume' '$tmp/reuse.err'" "reusing the folder without --resume is refused (exit $rc)"

"$grasplab" run "$descriptor" --out "$tmp/killed" --resume -j 2 >"$tmp/resume.out" 2>&1
check "[ $? -eq 0 ]" "resume finishes"
check "[ $(rows "$tmp/killed") -eq $total ]" "every trial once after the resume ($(rows "$tmp/killed") of $total)"
check "grep -q 'from an earlier run' '$tmp/resume.out'" "the resume reports the trials it kept"
/usr/bin/python3 - "$tmp/killed/results.sqlite" "$total" <<'PY'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
assert c.execute("pragma integrity_check").fetchone()[0] == "ok"
n = c.execute("select count(distinct condition_id || '#' || trial_index) from trials").fetchone()[0]
assert n == int(sys.argv[2]), n
PY
check "[ $? -eq 0 ]" "the database is intact and holds no duplicates"
check "cmp -s '$tmp/reference/summary.json' '$tmp/killed/summary.json'" "the resumed summary equals the uninterrupted one"
if [ $fail -ne 0 ]; then diff "$tmp/reference/summary.json" "$tmp/killed/summary.json" | head -20; fi

# A batch array: two shards, merged, give the uninterrupted run's summary byte for byte.
"$grasplab" run "$descriptor" --shard 0/2 --out "$tmp/shard0" >/dev/null 2>&1
rc0=$?
"$grasplab" run "$descriptor" --shard 1/2 --out "$tmp/shard1" >/dev/null 2>&1
rc1=$?
check "[ $rc0 -eq 0 ] && [ $rc1 -eq 0 ] && [ $(( $(rows "$tmp/shard0") + $(rows "$tmp/shard1") )) -eq $total ]" "two shards run the study's trials between them"
"$grasplab" run "$descriptor" --out "$tmp/merged" --merge "$tmp/shard0" "$tmp/shard1" >"$tmp/merge.out" 2>&1
check "[ $? -eq 0 ] && grep -q '(0 trials run, $total merged)' '$tmp/merge.out'" "the merge runs nothing and takes all $total"
check "cmp -s '$tmp/reference/summary.json' '$tmp/merged/summary.json'" "the merged summary equals the uninterrupted one"
"$grasplab" run "$descriptor" --shard 2/2 --out "$tmp/bad_shard" >/dev/null 2>"$tmp/shard.err"
check "[ $? -eq 2 ] && grep -q -- '--shard: must be K/N' '$tmp/shard.err'" "a shard that does not exist is refused (exit 2)"
exit $fail
