#!/usr/bin/env bash
# Installs dependencies, builds, and runs the whole test suite. GPU tests run on whatever Vulkan
# device exists (lavapipe on machines without a GPU) with the Khronos validation layer on.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# The viewer's xdotool test checks its export with the glTF Validator (from npm); without it that
# one check is skipped with a message.
bash scripts/install-gltf-validator.sh ||
  echo "test.sh: the glTF Validator could not be installed; its check in viewer_xdotool is skipped" >&2
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
