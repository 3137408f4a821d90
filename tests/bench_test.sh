#!/usr/bin/env bash
# Smoke test of garmentsketch-bench: every case runs end to end at a tiny size and writes JSON
# that parses, and usage faults exit 2 naming the option. Times nothing (speed is the bench's
# own business, never a test's). Usage: bench_test.sh PATH/TO/garmentsketch-bench
set -u
exe=$1
. "$(dirname "$0")/expect.sh"

# json FILE KEY: the file is a JSON array whose first object has KEY.
json() {
  if python3 -c "import json,sys; rows=json.load(open(sys.argv[1])); assert rows and sys.argv[2] in rows[0]" "$1" "$2"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $1 is not a JSON array of rows with '$2'"
  fi
}

expect 2 "usage: garmentsketch-bench" -- "$exe"
expect 2 "unknown case 'frobnicate'" -- "$exe" frobnicate
for case in sdf outline marching_cubes profile viewer layers; do
  expect 0 "usage: garmentsketch-bench $case" -- "$exe" "$case" --help
done
expect 2 "sdf: --runs: 'x' is not an integer" -- "$exe" sdf --runs x
expect 2 "sdf: --sizes: '' is not an integer" -- "$exe" sdf --sizes 64,,128
expect 2 "unknown option '--bogus' \(see garmentsketch-bench profile --help\)" -- "$exe" profile --bogus
expect 2 "profile: --voxels-mm: 1 is outside \[2.5, 100\]" -- "$exe" profile --voxels-mm 1
expect 2 "viewer: --window: '80' is not WIDTHxHEIGHT" -- "$exe" viewer --window 80
expect 2 "viewer: --cpu and --gpu exclude each other" -- "$exe" viewer --cpu --gpu
# A --json the run could not write is refused before the benchmark, not after it.
expect 1 "x.json: folder .*/no does not exist" -- "$exe" outline --examples skirt --pixels-mm 4 --runs 1 --json "$tmp/no/x.json"
expect 1 "x.txt: unsupported JSON extension '.txt'" -- "$exe" viewer --json "$tmp/x.txt"
expect 2 "marching_cubes: --runs is given twice" -- "$exe" marching_cubes --runs 1 --runs 2
expect 1 "nothing.glb" -- "$exe" sdf --body "$tmp/nothing.glb" --sizes 24 --no-gpu --no-peer

expect 0 "sdf benchmark" -- "$exe" sdf --sizes 24 --runs 1 --accuracy-samples 200 --no-gpu \
  --no-peer --json "$tmp/sdf.json"
json "$tmp/sdf.json" path
expect 0 "marching_cubes benchmark" -- "$exe" marching_cubes --sizes 24 --runs 1 --no-gpu \
  --no-peer --json "$tmp/mc.json"
json "$tmp/mc.json" path
expect 0 "profile benchmark" -- "$exe" profile --examples t_shirt --voxels-mm 20 --runs 1 \
  --no-gpu --no-peer --json "$tmp/profile.json"
json "$tmp/profile.json" path
expect 0 "skirt" -- "$exe" outline --examples skirt --pixels-mm 4 --runs 1 --no-gpu \
  --no-jacobi --json "$tmp/outline.json"
json "$tmp/outline.json" path
expect 0 "solid .* by the tree" -- "$exe" layers --examples skirt --pixels-mm 8 --runs 1 \
  --json "$tmp/layers.json"
json "$tmp/layers.json" solid_tree_ms

echo "bench_test: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
