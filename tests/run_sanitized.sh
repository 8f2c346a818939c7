#!/usr/bin/env bash
# The ASan + UBSan stage of `scripts/lab test`: builds GraspLab with clang and both sanitizers
# into build-asan/, runs the unit and bad-input tests and the descriptor tests there, then runs
# each libFuzzer target for a bounded time on a copy of its corpus (tests/fuzz/corpus_*).
# A sanitizer report or a fuzzer finding fails the stage.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${GRASPLAB_JOBS:-2}
fuzz_seconds=${GRASPLAB_FUZZ_SECONDS:-20}
build="$root/build-asan"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DGRASPLAB_SANITIZE=ON -DGRASPLAB_FUZZ=ON >/dev/null
cmake --build "$build" -j "$jobs"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export GRASPLAB_ASSETS="$root/assets"
echo "== sanitized: unit and bad-input tests"
ctest --test-dir "$build" --output-on-failure -j "$jobs" -L unit -E 'install\.'
echo "== sanitized: descriptor parsing and study set-up"
"$build/bin/test_study" --gtest_filter='Descriptor.*:Study.FactorsAreCrossedAndSeedsIgnoreTheMethod:Study.WilsonIntervalMatchesHandComputedValues:Study.NaturalPosesAreDrawnUniformlyOrByTheirChances'
echo "== sanitized: resting poses and default grasp sites (hull indexing)"
"$build/bin/test_resting_poses"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for target in descriptor urdf; do
  echo "== fuzz_$target for ${fuzz_seconds} s"
  cp -r "$root/tests/fuzz/corpus_$target" "$scratch/$target"
  "$build/bin/fuzz_$target" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$scratch/" "$scratch/$target" 2>"$scratch/$target.log" || {
    tail -40 "$scratch/$target.log"
    echo "fuzz_$target found a problem; the input is in the log above" >&2
    exit 1
  }
  tail -1 "$scratch/$target.log"
done
