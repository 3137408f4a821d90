#!/usr/bin/env bash
# End-to-end checks of the garmentsketch command line: exit codes (0 ok, 1 bad input, 2 usage),
# one-line errors naming the fault, the path report, and that no output is left on failure.
# Usage: cli_test.sh PATH/TO/garmentsketch
set -u
exe=$1
src=$2
. "$(dirname "$0")/expect.sh"

expect 2 "usage: garmentsketch" -- "$exe"
expect 0 "commands:" -- "$exe" --help
expect 2 "unknown command 'frobnicate'" -- "$exe" frobnicate
expect 0 "usage: garmentsketch sdf" -- "$exe" sdf --help
expect 0 "usage: garmentsketch mannequin" -- "$exe" mannequin --help
expect 0 "usage: garmentsketch info" -- "$exe" info --help
expect 0 "usage: garmentsketch demo" -- "$exe" demo --help
expect 2 "unknown option '--bogus'" -- "$exe" sdf --bogus --out "$tmp/x.nrrd"
expect 2 "--res: 'abc' is not an integer" -- "$exe" sdf --res abc --out "$tmp/x.nrrd"
expect 2 "--res: 1 is outside" -- "$exe" sdf --res 1 --out "$tmp/x.nrrd"
expect 2 "--out FIELD.nrrd is required" -- "$exe" sdf
expect 2 "cannot be combined" -- "$exe" sdf --cpu --gpu --out "$tmp/x.nrrd"
expect 1 "missing.glb" -- "$exe" sdf --body "$tmp/missing.glb" --out "$tmp/x.nrrd"
printf 'v 0 0 0\nv 1 0 0\nf 1 2 9\n' >"$tmp/bad.obj"
expect 1 "bad.obj: line 3" -- "$exe" sdf --body "$tmp/bad.obj" --out "$tmp/x.nrrd"
[ ! -e "$tmp/x.nrrd" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: output left after errors"; }
expect 0 "default path:" -- "$exe" info
expect 0 "path: CPU \(--cpu\)" -- "$exe" sdf --res 24 --cpu --out "$tmp/cpu.nrrd"
[ -s "$tmp/cpu.nrrd" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: no cpu.nrrd"; }
expect 0 "path: GPU, Vulkan on" -- "$exe" sdf --res 24 --gpu --out "$tmp/gpu.nrrd"
expect 1 "mannequin: waist" -- "$exe" mannequin --waist 9 --out "$tmp/m.glb"
expect 2 "--pose: 'sitting'" -- "$exe" mannequin --pose sitting --out "$tmp/m.glb"
expect 0 "closed" -- "$exe" mannequin --preset female --out "$tmp/m.glb"
expect 0 "closed" -- "$exe" info --body "$tmp/m.glb"
demo=$("$exe" demo --res 32 --out-dir "$tmp/demo" 2>&1)
if [ $? -eq 0 ] && grep -q "GPU vs CPU field" <<<"$demo"; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: demo, output:"
  echo "$demo" | head -20
fi
# The demo's files read back with our own loader: every garment file holds the garment's
# triangles as the demo reported them plus the mannequin's, and mannequin.glb the mannequin's.
triangles_of() { "$exe" info --body "$1" 2>&1 | sed -nE 's/^body: [^,]*, ([0-9,]+) triangles.*/\1/p' | tr -d ,; }
body_tris=$(sed -nE '0,/^body: mannequin, ([0-9,]+) triangles.*/s//\1/p' <<<"$demo" | tr -d ,)
checked=0
if [ -n "$body_tris" ] && [ "$(triangles_of "$tmp/demo/mannequin.glb")" = "$body_tris" ]; then
  checked=$((checked + 1))
else
  echo "FAIL: mannequin.glb reads back with $(triangles_of "$tmp/demo/mannequin.glb") triangles, the demo made $body_tris"
  failed=$((failed + 1))
fi
while read -r file tris; do
  got=$(triangles_of "$file")
  if [ "$got" = "$((tris + body_tris))" ]; then
    checked=$((checked + 1))
  else
    echo "FAIL: $file reads back with $got triangles, want $tris (garment) + $body_tris (body)"
    failed=$((failed + 1))
  fi
done < <(awk '$NF ~ /\.png$/ && $(NF-1) ~ /\.glb,$/ { f = $(NF-1); sub(/,$/, "", f); t = $2; gsub(/,/, "", t); print f, t }' <<<"$demo")
# 1 mannequin + 8 outline + 8 profile examples
[ "$checked" -ge 17 ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: only $checked demo files read back"; }
expect 0 "usage: garmentsketch outline" -- "$exe" outline --help
expect 2 "--sketch FILE.json is required" -- "$exe" outline --out "$tmp/g.glb"
printf '{"format": "garmentsketch-sketch", "version": 1, "front": {"strokes": [[[0, 1], [0.1, nan]]]}}' >"$tmp/bad.json"
expect 1 "bad.json" -- "$exe" outline --sketch "$tmp/bad.json" --out "$tmp/g.glb"
[ ! -e "$tmp/g.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: g.glb left after an error"; }
expect 0 "garment 'skirt': .* 2 open boundary loops" -- "$exe" outline --sketch "$src/examples/skirt.json" --pixel 0.004 --voxel 0.015 --out "$tmp/skirt.glb" --obj "$tmp/skirt.obj" --png "$tmp/skirt.png"
[ -s "$tmp/skirt.glb" ] && [ -s "$tmp/skirt.obj" ] && [ -s "$tmp/skirt.png" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: outline outputs missing"; }
# Layering: a pullover fitted over the skirt (glTF and OBJ outputs of the command above).
expect 0 "over 1 garment .* 3.0 mm gap: ground built" -- "$exe" outline --sketch "$src/examples/pullover.json" --pixel 0.004 --voxel 0.015 --over "$tmp/skirt.glb" --out "$tmp/over.glb"
[ -s "$tmp/over.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: outline --over output missing"; }
expect 0 "over 2 garments .* 5.0 mm gap" -- "$exe" outline --sketch "$src/examples/pullover.json" --pixel 0.006 --voxel 0.02 --over "$tmp/skirt.glb" --over "$tmp/skirt.obj" --gap 0.005 --out "$tmp/over2.glb"
expect 1 "nothere.glb: cannot open" -- "$exe" outline --sketch "$src/examples/pullover.json" --over "$tmp/nothere.glb" --out "$tmp/over-bad.glb"
printf 'hello\n' >"$tmp/notmesh.obj"
expect 1 "notmesh.obj: .*triangles" -- "$exe" outline --sketch "$src/examples/pullover.json" --over "$tmp/notmesh.obj" --out "$tmp/over-bad.glb"
printf 'not a glb' >"$tmp/notmesh.glb"
expect 1 "notmesh.glb: " -- "$exe" outline --sketch "$src/examples/pullover.json" --over "$tmp/notmesh.glb" --out "$tmp/over-bad.glb"
[ ! -e "$tmp/over-bad.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: over-bad.glb left after an error"; }
expect 1 "skirt.glb: is the input file .*skirt.glb; refusing to overwrite an input" -- "$exe" outline --sketch "$src/examples/pullover.json" --over "$tmp/skirt.glb" --out "$tmp/skirt.glb"
expect 2 "--gap needs --over" -- "$exe" outline --sketch "$src/examples/pullover.json" --gap 0.01 --out "$tmp/over-bad.glb"
expect 2 "--gap: 0.2 is outside" -- "$exe" outline --sketch "$src/examples/pullover.json" --over "$tmp/skirt.glb" --gap 0.2 --out "$tmp/over-bad.glb"
# A profile t-shirt over the outline pullover fitted above (and bad --over input).
expect 0 "over 1 garment, 3.0 mm gap \(the design's\): ground built" -- "$exe" profile --cpu --design "$src/examples/profile/t_shirt.json" --voxel 0.02 --over "$tmp/over.glb" --out "$tmp/p-over.glb"
[ -s "$tmp/p-over.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: profile --over output missing"; }
expect 1 "nothere.glb: cannot open" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --over "$tmp/nothere.glb" --out "$tmp/p-bad.glb"
expect 1 "notmesh.obj: .*triangles" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --over "$tmp/notmesh.obj" --out "$tmp/p-bad.glb"
expect 1 "over.glb: is the input file .*over.glb; refusing to overwrite an input" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --over "$tmp/over.glb" --out "$tmp/over.glb"
[ ! -e "$tmp/p-bad.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: p-bad.glb left after an error"; }
expect 2 "--sketch is given twice" -- "$exe" outline --sketch "$src/examples/pullover.json" --sketch "$src/examples/skirt.json" --out "$tmp/over-bad.glb"
# The GPU path end to end (lavapipe here; skipped where there is no Vulkan device at all).
out=$("$exe" outline --sketch "$src/examples/skirt.json" --gpu --pixel 0.006 --voxel 0.03 --out "$tmp/skirt-gpu.glb" 2>&1)
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: outline --gpu (no Vulkan device)"
elif grep -q "^path: GPU" <<<"$out" && grep -qE "garment 'skirt': .* 2 open boundary loops" <<<"$out" && [ -s "$tmp/skirt-gpu.glb" ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: outline --gpu, output:"
  echo "$out" | head -20
fi
# A design over a garment file on the GPU path: the ground is taken there too. Its distance field
# is the GPU's (within 0.1 voxel of the CPU's, not bit for bit), so the garment is the CPU run's to
# within 2% of its triangles, with the same openings (tests/test_profile_gpu.cpp compares the
# stages on one field index for index).
out=$("$exe" profile --gpu --design "$src/examples/profile/t_shirt.json" --voxel 0.02 --over "$tmp/over.glb" --out "$tmp/p-over-gpu.glb" 2>&1)
cpu_out=$("$exe" profile --cpu --design "$src/examples/profile/t_shirt.json" --voxel 0.02 --over "$tmp/over.glb" --out "$tmp/p-over-cpu.glb" 2>&1)
shirt() { sed -nE "s/^garment 't-shirt': ([0-9,]+) triangles, ([0-9]+) openings.*/\1 \2/p" <<<"$1" | tr -d ,; }
read -r gpu_tris gpu_open <<<"$(shirt "$out")"
read -r cpu_tris cpu_open <<<"$(shirt "$cpu_out")"
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: profile --gpu --over (no Vulkan device)"
elif grep -q "ground built" <<<"$out" && grep -q "time on the gpu" <<<"$out" && [ -n "$gpu_tris" ] &&
  [ -n "$cpu_tris" ] && [ "$gpu_open" = "$cpu_open" ] &&
  [ $((100 * (gpu_tris - cpu_tris) / cpu_tris)) -le 2 ] && [ $((100 * (cpu_tris - gpu_tris) / cpu_tris)) -le 2 ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: profile --gpu --over ($gpu_tris triangles, $gpu_open openings; CPU $cpu_tris, $cpu_open), output:"
  echo "$out" | head -20
fi

expect 0 "usage: garmentsketch profile" -- "$exe" profile --help
expect 0 "usage: garmentsketch axes" -- "$exe" axes --help
expect 0 "left arm .* 0.0 degrees from horizontal" -- "$exe" axes
expect 2 "--design FILE.json is required" -- "$exe" profile --out "$tmp/p.glb"
printf '{"format": "garmentsketch-design", "version": 1, "garments": [{"name": "g", "strokes": {"body": [[[0.2, 0.01], [1.5, 0.01]]]}}]}' >"$tmp/badt.json"
expect 1 "badt.json: garment 0 'g': body stroke 0, point 1: t = 1.5 is outside" -- "$exe" profile --design "$tmp/badt.json" --out "$tmp/p.glb"
printf '{"format": "garmentsketch-design", "version": 1, "garments": [{"name": "g", "mode": "kilt", "strokes": {"body": [[[0.2, 0.01], [0.5, 0.01]]]}}]}' >"$tmp/badm.json"
expect 1 "unknown mode \"kilt\"" -- "$exe" profile --design "$tmp/badm.json" --out "$tmp/p.glb" --png "$tmp/p.png"
[ ! -e "$tmp/p.glb" ] && [ ! -e "$tmp/p.png" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: profile output left after an error"; }
if [ -e "$src/../shared/bodies/makehuman_female_apose.glb" ]; then
  expect 1 "the left arm is [0-9.]+ degrees from horizontal" -- "$exe" axes --body "$src/../shared/bodies/makehuman_female_apose.glb"
  expect 1 "arm is [0-9.]+ degrees" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --body "$src/../shared/bodies/makehuman_female_apose.glb" --out "$tmp/p.glb"
  [ ! -e "$tmp/p.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: profile output left after an A-pose error"; }
fi
if [ -e "$src/../shared/bodies/kenney_platformer_character.glb" ]; then
  expect 1 "garment 0 't-shirt' has arm strokes, but the body has no arm axes" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --body "$src/../shared/bodies/kenney_platformer_character.glb" --out "$tmp/p.glb"
  [ ! -e "$tmp/p.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: profile output left for an armless body"; }
fi
expect 0 "garment 't-shirt': .* 4 openings, manifold" -- "$exe" profile --cpu --design "$src/examples/profile/t_shirt.json" --voxel 0.03 --out "$tmp/p.glb" --obj "$tmp/p.obj" --png "$tmp/p.png"
[ -s "$tmp/p.glb" ] && [ -s "$tmp/p.obj" ] && [ -s "$tmp/p.png" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: profile outputs missing"; }
# profile on the GPU path (lavapipe here; skipped where there is no Vulkan device at all).
out=$("$exe" profile --gpu --design "$src/examples/profile/t_shirt.json" --voxel 0.03 --out "$tmp/p-gpu.glb" 2>&1)
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: profile --gpu (no Vulkan device)"
elif grep -q "^path: GPU" <<<"$out" && grep -q "^time on the gpu: threshold" <<<"$out" && grep -qE "garment 't-shirt': .* 4 openings, manifold" <<<"$out" && [ -s "$tmp/p-gpu.glb" ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: profile --gpu, output:"
  echo "$out" | head -20
fi

# Outputs never overwrite an input, and no file is written twice.
cp "$src/examples/skirt.json" "$tmp/in.json"
expect 1 "in.json: is the input file .*in.json; refusing to overwrite an input" -- "$exe" outline --sketch "$tmp/in.json" --out "$tmp/in.json"
expect 1 "refusing to overwrite an input" -- "$exe" outline --sketch "$tmp/in.json" --out "$tmp/g.glb" --png "$tmp/./in.json"
ln -s "$tmp/m.glb" "$tmp/link.glb"
expect 1 "link.glb: is the input file .*m.glb; refusing to overwrite an input" -- "$exe" sdf --body "$tmp/m.glb" --out "$tmp/link.glb"
expect 1 "refusing to overwrite an input" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --body "$tmp/m.glb" --out "$tmp/m.glb"
expect 1 "names the same file as the output .*p2.glb; each output needs its own path" -- "$exe" profile --design "$src/examples/profile/t_shirt.json" --out "$tmp/p2.glb" --obj "$tmp/p2.glb"
expect 1 "x.txt: unsupported NRRD extension '.txt' \(need .nrrd for the NRRD file\)" -- "$exe" sdf --res 24 --cpu --out "$tmp/x.txt"
expect 1 "x.nrrd: folder .*/no does not exist" -- "$exe" sdf --res 24 --cpu --out "$tmp/no/x.nrrd"
# Output paths the savers cannot take are refused before any work (no body report, no garment).
mkdir "$tmp/folder.glb"
for bad in "--out $tmp/g.md:g.md: unsupported glTF extension '.md' \(need .glb or .gltf for the glTF file\)" \
  "--out $tmp/no/g.glb:g.glb: folder .*/no does not exist" \
  "--out $tmp/folder.glb:folder.glb: is a folder, not a file" \
  "--out $tmp/g.glb --obj $tmp/g.stl:g.stl: unsupported OBJ extension '.stl' \(need .obj for the OBJ file\)" \
  "--out $tmp/g.glb --png $tmp/g:/g: no file extension \(need .png for the PNG file\)"; do
  for command in "outline --sketch $src/examples/skirt.json" "profile --design $src/examples/profile/t_shirt.json"; do
    # shellcheck disable=SC2086 # the options split at spaces on purpose
    out=$("$exe" $command ${bad%%:*} 2>&1)
    rc=$?
    if [ "$rc" -eq 1 ] && grep -qE -- "${bad#*:}" <<<"$out" && ! grep -q "^body:" <<<"$out"; then
      passed=$((passed + 1))
    else
      failed=$((failed + 1))
      echo "FAIL: $command ${bad%%:*} -> exit $rc (want 1, refused before the work), output:"
      echo "$out" | head -5
    fi
  done
done
cmp -s "$src/examples/skirt.json" "$tmp/in.json" && [ ! -e "$tmp/g.glb" ] && [ ! -e "$tmp/p2.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: an input changed or an output was written after a refusal"; }

# Sizes whose buffers cannot fit are refused before allocation, naming the memory and what fits.
expect 1 "grid: a [0-9]+ x [0-9]+ x [0-9]+ grid \(.* samples\) needs .* of host memory \(9 bytes a sample\), but .* is available; the finest grid that fits is --res [0-9]+" -- "$exe" sdf --res 100000 --cpu --out "$tmp/huge.nrrd"
expect 1 "grid: .* needs .* of host memory .* --voxel [0-9.e-]+ or larger fits" -- "$exe" sdf --voxel 1e-5 --cpu --out "$tmp/huge.nrrd"
expect 1 "grid: a [0-9]+ x [0-9]+ x [0-9]+ grid .* needs .* of host memory .* --voxel [0-9.e-]+ or larger fits" -- "$exe" profile --cpu --design "$src/examples/profile/t_shirt.json" --voxel 1e-5 --out "$tmp/huge.glb"
expect 1 "sketch plane: [0-9]+ x [0-9]+ pixels .* is more than the limit of [0-9]+ pixels; --pixel [0-9.e-]+ or larger fits" -- "$exe" outline --cpu --sketch "$src/examples/skirt.json" --pixel 1e-6 --out "$tmp/huge.glb"
expect 1 "grid: a [0-9]+ x [0-9]+ x [0-9]+ grid .* needs .* --voxel [0-9.e-]+ or larger fits" -- "$exe" outline --cpu --sketch "$src/examples/skirt.json" --voxel 1e-5 --out "$tmp/huge.glb"
[ ! -e "$tmp/huge.nrrd" ] && [ ! -e "$tmp/huge.glb" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: output left after a size refusal"; }

# A device lost or out of device memory in a GPU stage falls back to the CPU with one warning
# (forced with the test hook GARMENTSKETCH_FAKE_GPU_ERROR; skipped without a Vulkan device).
out=$(GARMENTSKETCH_FAKE_GPU_ERROR=device-lost "$exe" sdf --res 24 --gpu --out "$tmp/lost.nrrd" 2>&1)
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: GPU fallback (no Vulkan device)"
elif [ "$(grep -c "^warning: the GPU stage 'sdf' failed (VK_ERROR_DEVICE_LOST.*); running it on the CPU instead" <<<"$out")" = 1 ] && grep -q "range:" <<<"$out" && cmp -s "$tmp/lost.nrrd" "$tmp/cpu.nrrd"; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: sdf GPU fallback, output:"
  echo "$out" | head -20
fi
out=$(GARMENTSKETCH_FAKE_GPU_ERROR=out-of-device-memory "$exe" profile --gpu --design "$src/examples/profile/t_shirt.json" --voxel 0.03 --out "$tmp/p-lost.glb" 2>&1)
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: profile GPU fallback (no Vulkan device)"
elif [ "$(grep -c "^warning: the GPU stage" <<<"$out")" = 1 ] && grep -q "VK_ERROR_OUT_OF_DEVICE_MEMORY" <<<"$out" && grep -qE "garment 't-shirt': .* 4 openings, manifold" <<<"$out" && [ -s "$tmp/p-lost.glb" ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: profile GPU fallback, output:"
  echo "$out" | head -20
fi
out=$(GARMENTSKETCH_FAKE_GPU_ERROR=device-lost "$exe" outline --gpu --sketch "$src/examples/skirt.json" --pixel 0.006 --voxel 0.03 --out "$tmp/o-lost.glb" 2>&1)
if grep -q "no Vulkan" <<<"$out"; then
  echo "skipped: outline GPU fallback (no Vulkan device)"
elif [ "$(grep -c "^warning: the GPU stage" <<<"$out")" = 1 ] && grep -qE "garment 'skirt': .* 2 open boundary loops" <<<"$out" && [ -s "$tmp/o-lost.glb" ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
  echo "FAIL: outline GPU fallback, output:"
  echo "$out" | head -20
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
