#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, then configures, builds and runs an outside
# project that uses find_package(grasplab).
set -eu
build=$1
consumer=$2
work=$3
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
test -x "$work/prefix/bin/grasplab"
"$work/prefix/bin/grasplab" --version
"$work/build/consumer" "$work/prefix/share/grasplab/assets"
echo "1 passed, 0 failed"
