#!/usr/bin/env bash
# Installs garmentsketch's build and test dependencies from Debian 12 packages. Idempotent: does
# nothing when everything is present. Run as root (or with sudo available).
#   --peers  also the packages garmentsketch-bench runs its peers with (bench/peers/: VTK's flying
#            edges, OpenVDB's meshToVolume, both through Debian's /usr/bin/python3); optional,
#            the bench skips a peer whose package is missing and says so.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglm-dev libtinygltf-dev nlohmann-json3-dev libstb-dev
  catch2 libglfw3-dev libimgui-dev fonts-dejavu-core libmeshoptimizer-dev xvfb xauth xdotool
)
# Node.js and npm run Khronos's glTF Validator in CI (scripts/validate-gltf.sh); a machine that
# already has them (from Debian or elsewhere) keeps its own.
if ! command -v node > /dev/null 2>&1 || ! command -v npm > /dev/null 2>&1; then
  packages+=(nodejs npm)
fi
if [ "${1:-}" = "--peers" ]; then
  packages+=(python3 python3-numpy python3-vtk9 python3-openvdb)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
