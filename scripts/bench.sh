#!/usr/bin/env bash
# Runs every garmentsketch-bench case once, as bench/RESULTS.md reports them, with a JSON file
# per case in OUT (default out/bench): the SDF on the mannequin and the female body at 256^3 and
# 512^3 (CPU, GPU, OpenVDB), the outline skirt at 1 and 0.5 mm, the profile shirt and dress at 5
# and 2.5 mm (with VTK's flying edges), and the viewer's latency at 2 and 1 mm. About 8 minutes
# on 2 cores with lavapipe. Needs a build (scripts/build.sh); the peers need
# `scripts/install-deps.sh --peers`; the female body comes from ../shared/bodies when present.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/bench}"
mkdir -p "$out"
bench=./build/bench/garmentsketch-bench
body=()
if [ -f ../shared/bodies/makehuman_female_tpose.glb ]; then
  body=(--body ../shared/bodies/makehuman_female_tpose.glb)
fi
echo "bench: $(nproc) cores, output in $out"
"$bench" sdf "${body[@]}" --sizes 256,512 --runs 3 --accuracy-samples 4000 --json "$out/sdf.json"
"$bench" outline --examples skirt --pixels-mm 1,0.5 --runs 5 --json "$out/outline.json"
"$bench" profile --examples long_sleeved_shirt,dress --voxels-mm 5,2.5 --runs 3 \
  --json "$out/profile.json"
"$bench" viewer --pixels-mm 2,1 --edits 5 --json "$out/viewer.json"
