#!/usr/bin/env bash
# Installs Khronos's glTF Validator (npm package gltf-validator, a pinned version) into
# build-tools/npm (ignored by git; GLTF_VALIDATOR_DIR overrides the folder), unless that version
# is already there. Needs node and npm (scripts/install-deps.sh installs Debian's when missing).
# scripts/validate_gltf.mjs runs it; scripts/validate-gltf.sh and the viewer's xdotool test use it.
set -euo pipefail
cd "$(dirname "$0")/.."
modules=${GLTF_VALIDATOR_DIR:-build-tools/npm}
version=2.0.0-dev.3.10
if ! grep -qs "\"version\": \"$version\"" "$modules/node_modules/gltf-validator/package.json"; then
  mkdir -p "$modules"
  [ -f "$modules/package.json" ] || echo '{"private": true}' >"$modules/package.json"
  npm install --prefix "$modules" --no-audit --no-fund --silent "gltf-validator@$version"
fi
