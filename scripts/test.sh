#!/usr/bin/env bash
# Installs dependencies, builds, and runs the whole test suite. GPU tests run on whatever Vulkan
# device exists (lavapipe on machines without a GPU) with the Khronos validation layer on.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
