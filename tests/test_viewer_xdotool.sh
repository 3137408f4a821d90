#!/usr/bin/env bash
# Drives the real garmentsketch-viewer window under Xvfb with xdotool, the way a person would:
# three mouse drags draw a skirt outline (a waist, then each side running into half the hem) over
# the front view, Ctrl+E exports it and Ctrl+Q quits. Checks that GLFW's callbacks took the strokes
# (the third closes the outline and a garment is regenerated), that the validation layer said
# nothing (exit 0, not 3), and that the exported .glb reads back through the project's loader
# (`garmentsketch info --body`) with triangles and passes Khronos's glTF Validator (when
# scripts/install-gltf-validator.sh has installed it into $GS_GLTF_VALIDATOR_DIR; otherwise that
# check alone is skipped, with a message). Exits 77 (skipped) without xvfb-run or xdotool.
# With --gpu the viewer regenerates on the Vulkan path (lavapipe here): on its worker, with a
# compute context of its own, while the window draws, and the field at the asked-for voxel builds
# behind the window as on the CPU path.
# Usage: test_viewer_xdotool.sh PATH/TO/garmentsketch-viewer PATH/TO/garmentsketch [--gpu]
set -u
viewer=$1
cli=$2
path=${3:-}
if [ -z "${GS_XDOTOOL_INNER:-}" ]; then
  for tool in xvfb-run xdotool; do
    if ! command -v "$tool" > /dev/null; then
      echo "skipped: $tool is not installed"
      exit 77
    fi
  done
  GS_XDOTOOL_INNER=1 exec xvfb-run -a -s '-screen 0 1024x768x24' bash "$0" "$@"
fi

tmp=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null; then
    kill "$pid"
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  echo "--- viewer output:"
  cat "$tmp/log"
  exit 1
}

# Leak checking off for the viewer under AddressSanitizer: see test_viewer.cpp.
ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" \
  "$viewer" --validation --window 640x480 --export "$tmp/skirt.glb" \
  --autosave "$tmp/autosave.json" ${path:+"$path"} > "$tmp/log" 2>&1 &
pid=$!
wid=""
for _ in $(seq 1 300); do
  if grep -q "^front view:" "$tmp/log"; then
    wid=$(xdotool search --name garmentsketch-viewer 2> /dev/null | head -1)
    [ -n "$wid" ] && break
  fi
  kill -0 "$pid" 2> /dev/null || fail "the viewer exited before its window was ready"
  sleep 0.2
done
[ -n "$wid" ] || fail "no viewer window after 60 s"
if grep -q "cannot draw: no Vulkan" "$tmp/log"; then
  echo "skipped: no Vulkan device to draw on"
  exit 77
fi
# "front view: window 640x480, pixel (0, 0) at X Y m, S m per pixel"
read -r ox oy scale < <(awk '/^front view:/ { print $9, $10, $12; exit }' "$tmp/log")
awk -v s="$scale" 'BEGIN { exit !(s > 0 && s < 1) }' || fail "cannot read the front view's scale"

# drag X0 Y0 X1 Y1 ...: a left-button drag through these sketch points (metres), moving the
# cursor in steps of at most 4 pixels as a hand would.
drag() {
  local points
  points=$(awk -v ox="$ox" -v oy="$oy" -v s="$scale" 'BEGIN {
    n = split(ARGV[1], v, " ");
    for (i = 1; i + 1 <= n; i += 2) { x[++k] = (v[i] - ox) / s; y[k] = (oy - v[i + 1]) / s; }
    printf "%d %d\n", x[1], y[1];
    for (j = 2; j <= k; ++j) {
      d = sqrt((x[j] - x[j-1])^2 + (y[j] - y[j-1])^2); steps = int(d / 4) + 1;
      for (t = 1; t <= steps; ++t)
        printf "%d %d\n", x[j-1] + (x[j] - x[j-1]) * t / steps, y[j-1] + (y[j] - y[j-1]) * t / steps;
    }
    exit }' "$*")
  local first=1
  while read -r px py; do
    xdotool mousemove --window "$wid" "$px" "$py"
    if [ $first = 1 ]; then
      xdotool mousedown 1
      first=0
    fi
  done <<< "$points"
  xdotool mouseup 1
}

drag -0.15 1.05 -0.05 1.045 0.05 1.045 0.15 1.05
drag -0.152 1.052 -0.18 0.85 -0.21 0.62 -0.1 0.605 0.0 0.60
drag 0.152 1.052 0.18 0.85 0.21 0.62 0.1 0.605 0.002 0.602
xdotool key --window "$wid" ctrl+e
for _ in $(seq 1 300); do
  grep -q "^wrote $tmp/skirt.glb" "$tmp/log" && break
  grep -q "^export" "$tmp/log" && fail "the export was refused"
  sleep 0.2
done
xdotool key --window "$wid" ctrl+q
status=0
wait "$pid" || status=$?
pid=""
[ "$status" -eq 0 ] || fail "the viewer exited with $status (3: validation messages)"
grep -q "^stroke 3: add segment" "$tmp/log" || fail "the third drag was not an added segment"
if [ "$path" = --gpu ]; then
  grep -q "regeneration on the GPU" "$tmp/log" || fail "--gpu did not regenerate on the GPU"
fi
grep -q "^garment on screen" "$tmp/log" || fail "no garment was shown"
[ -f "$tmp/skirt.glb" ] || fail "no export"
info=$("$cli" info --body "$tmp/skirt.glb" 2>&1) || fail "the loader refused the export: $info"
triangles=$(sed -n 's/^body: [^,]*, \([0-9,]*\) triangles.*/\1/p' <<< "$info" | tr -d ,)
[ -n "$triangles" ] && [ "$triangles" -gt 1000 ] || fail "export has '$triangles' triangles"
validated="not validated: the glTF Validator is not installed (scripts/install-gltf-validator.sh)"
modules=${GLTF_VALIDATOR_DIR:-${GS_GLTF_VALIDATOR_DIR:-}}
if [ -n "$modules" ] && [ -f "$modules/node_modules/gltf-validator/package.json" ] &&
  command -v node > /dev/null; then
  report=$(node "${GS_SOURCE_DIR:-.}/scripts/validate_gltf.mjs" "$modules" "$tmp/skirt.glb" 2>&1) ||
    fail "the glTF Validator found errors: $report"
  validated="glTF Validator: $(head -1 <<< "$report" | sed 's/^[^:]*: //')"
fi
echo "viewer_xdotool: passed (exported garment with $triangles triangles; $validated)"
