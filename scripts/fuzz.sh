#!/usr/bin/env bash
# Builds one libFuzzer target with clang in ./build-fuzz and runs it for SECONDS.
# Usage: scripts/fuzz.sh TARGET SECONDS [extra libFuzzer flags]
#   TARGET: sketch, design, gltf or obj (tests/fuzz/fuzz_TARGET.cpp)
# The corpus grows in build-fuzz/corpus/TARGET (never committed), seeded from the small files in
# tests/fuzz/corpus/TARGET, the regression inputs in tests/data/fuzz/TARGET, examples/ and, when
# present, ../shared/bodies (read in place, never copied into the repository). Findings
# (crash-*, leak-*, timeout-*, oom-*) are written to build-fuzz/findings/TARGET. Each input gets
# at most 10 s and 2 GiB; exit status is libFuzzer's (0 = ran clean for SECONDS).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
  echo "usage: scripts/fuzz.sh sketch|design|gltf|obj SECONDS [libFuzzer flags]" >&2
  exit 2
fi
target=$1
seconds=$2
shift 2
case "$target" in
sketch | design | gltf | obj) ;;
*)
  echo "fuzz.sh: unknown target '$target' (sketch, design, gltf, obj)" >&2
  exit 2
  ;;
esac
if [ ! -d build-fuzz ] || ! grep -q "GARMENTSKETCH_FUZZ:BOOL=ON" build-fuzz/CMakeCache.txt 2>/dev/null; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DGARMENTSKETCH_FUZZ=ON -DGARMENTSKETCH_BUILD_TESTS=OFF -DGARMENTSKETCH_BUILD_BENCH=OFF >/dev/null
fi
cmake --build build-fuzz -j"$(nproc)" --target "fuzz_$target"

corpus=build-fuzz/corpus/$target
findings=build-fuzz/findings/$target
mkdir -p "$corpus" "$findings"
seeds=()
for dir in "tests/fuzz/corpus/$target" "tests/data/fuzz/$target"; do
  [ -d "$dir" ] && seeds+=("$dir")
done
case "$target" in
sketch) seeds+=(examples) ;;
design) seeds+=(examples/profile) ;;
gltf) [ -d ../shared/bodies ] && seeds+=(../shared/bodies) ;;
esac
# max_len: 128 KiB keeps mutations fast (a test body of a few hundred KiB is cut) while still reaching
# every part of the formats.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
exec "build-fuzz/tests/fuzz/fuzz_$target" "$corpus" "${seeds[@]}" -max_total_time="$seconds" \
  -timeout=10 -rss_limit_mb=2048 -max_len=131072 -artifact_prefix="$findings/" -print_final_stats=1 "$@"
