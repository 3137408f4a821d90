#!/usr/bin/env bash
# Runs the examples (`garmentsketch demo`, and the mannequin as .glb and .gltf) and checks every
# glTF they write with Khronos's glTF Validator (scripts/install-gltf-validator.sh installs it
# from the npm registry into build-tools/npm). Fails on any error.
# Usage: scripts/validate-gltf.sh [BUILD_DIR]   (default build; needs garmentsketch built there)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
exe=$build/cli/garmentsketch
modules=${GLTF_VALIDATOR_DIR:-build-tools/npm}
if [ ! -x "$exe" ]; then
  echo "validate-gltf: $exe is not built" >&2
  exit 2
fi
bash scripts/install-gltf-validator.sh
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# The CPU path and a coarse field keep this to a few seconds; the garments are the same files
# the demo always writes.
"$exe" demo --cpu --res 32 --out-dir "$out/demo" >"$out/demo.log"
"$exe" mannequin --out "$out/mannequin.gltf" >/dev/null
"$exe" mannequin --preset male --pose apose --out "$out/mannequin_apose.glb" >/dev/null
mapfile -t files < <(find "$out" -name '*.glb' -o -name '*.gltf' | sort)
if [ "${#files[@]}" -lt 10 ]; then
  echo "validate-gltf: only ${#files[@]} glTF files were written (see the demo output):" >&2
  cat "$out/demo.log" >&2
  exit 1
fi
node scripts/validate_gltf.mjs "$modules" "${files[@]}"
