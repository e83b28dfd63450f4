#!/usr/bin/env bash
# The README's first command: install what is missing, build, then solve the Cornell box once and
# render it for observers at rest and flying into the box at 0.5c and 0.9c, with fields for
# ParaView and a short fly-through. Writes out/cornell_box/.
# Usage: bash examples/cornell_box/run.sh [--images]   (--images also re-renders the small PNGs
# committed in examples/cornell_box/images/).
set -euo pipefail
source "$(dirname "$0")/../example_setup.sh" cornell_box always "$@"

# The official camera: (278, 273, -800) mm looking along +z; 35 mm lens on 25 mm film gives a
# vertical field of view of 2 atan(12.5 / 35) = 39.3 degrees.
pose=(--position 0.278,0.273,-0.8 --forward 0,0,1 --up 0,1,0 --fov 39.3)
camera=("${pose[@]}" --size 512x512 --spp 4)

# The scene's 1000 patches and 3 element subdivision rounds: elements go to the shadow edges,
# the blocks' contacts and the lamp's surroundings (about 14k elements; against the path-traced
# reference the error of what view shows is 0.012, README Accuracy).
# Each command's report and "wrote" lines go to $out/log.txt; the progress bars (on a terminal)
# and warnings to the terminal.
log=$out/log.txt
: > "$log"
for scene in cornell_box cornell_box_blackbody; do
  step "checking $scene.json (summary in $out/$scene.check.txt)"
  "$relrad" check "$here/$scene.json" > "$out/$scene.check.txt"
  step "solving $scene.json (report in $log)"
  "$relrad" solve "$here/$scene.json" -o "$out/$scene.vtp" >> "$log"
done

step "rendering the views at rest, 0.5c and 0.9c"
# At rest: the measured box.
"$relrad" view "$out/cornell_box.vtp" "${camera[@]}" -o "$out/rest.png" -o "$out/rest.exr" >> "$log"
# Flying in along +z: the blackbody lamp is defined at every wavelength the Doppler shift brings
# into view. PNG exposure is taken from the same view at rest, so the brightening shows.
# A second PNG per speed takes its exposure from the moving view itself, to show its colours.
for beta in 0.5 0.9; do
  "$relrad" view "$out/cornell_box_blackbody.vtp" "${camera[@]}" --beta 0,0,$beta \
    -o "$out/blackbody_beta$beta.png" -o "$out/blackbody_beta$beta.exr" >> "$log"
  "$relrad" view "$out/cornell_box_blackbody.vtp" "${camera[@]}" --beta 0,0,$beta \
    --auto-exposure self -o "$out/blackbody_beta${beta}_own_exposure.png" >> "$log"
done
# Per-patch observer fields for ParaView, at 0.9c.
"$relrad" view "$out/cornell_box_blackbody.vtp" "${pose[@]}" --beta 0,0,0.9 --size 64x64 \
  -o "$out/fields_beta0.9.exr" --fields "$out/fields_beta0.9.vtp" >> "$log"
"$relrad" view "$out/cornell_box_blackbody.vtp" "${camera[@]}" -o "$out/blackbody_rest.png" >> "$log"
# A short fly-through: from rest, accelerating into the box up to 0.9c (examples/cornell_box/
# fly_in.json), 48 frames with their fields for ParaView's time slider, and an mp4 (ffmpeg).
# One exposure for all frames, 1/30 of the rest view's automatic one (4.65e-3 per cd m^-2), with
# a filmic curve: the searchlight brightens the box about 300x by the end (D^-4 at the centre).
# Rendered afresh each time: relrad fly refuses to mix frames of an earlier solution into it.
rm -rf "$out/fly_in"
step "rendering the 48-frame fly-through into $out/fly_in"
"$relrad" fly "$out/cornell_box_blackbody.vtp" "$here/fly_in.json" -o "$out/fly_in" \
  --fov 39.3 --size 256x256 --tone filmic --exposure 1.5e-4 --fields --mp4 --fps 12 >> "$log"
# The interactive viewer in the browser (open out/cornell_box/viewer/index.html), starting at the
# official camera, and the lit mesh for Blender, three.js or game engines.
step "exporting the browser viewer into $out/viewer and the lit mesh $out/cornell_box.glb"
"$relrad" export "$out/cornell_box_blackbody.vtp" -o "$out/viewer/" "${pose[@]}" >> "$log"
"$relrad" export "$out/cornell_box.vtp" -o "$out/cornell_box.glb" >> "$log"
if ((update_images)); then
  step "re-rendering the README's pictures into $here/images"
  small=(--size 256x256 --spp 4 -q)
  mkdir -p "$here/images"
  "$relrad" view "$out/cornell_box.vtp" "${pose[@]}" "${small[@]}" -o "$here/images/rest.png"
  for beta in 0.5 0.9; do
    "$relrad" view "$out/cornell_box_blackbody.vtp" "${pose[@]}" "${small[@]}" --beta 0,0,$beta \
      -o "$here/images/blackbody_beta$beta.png"
    "$relrad" view "$out/cornell_box_blackbody.vtp" "${pose[@]}" "${small[@]}" --beta 0,0,$beta \
      --auto-exposure self -o "$here/images/blackbody_beta${beta}_own_exposure.png"
  done
  "$relrad" view "$out/cornell_box_blackbody.vtp" "${pose[@]}" "${small[@]}" \
    -o "$here/images/blackbody_rest.png"
  cp "$out/fly_in/frame_000024.png" "$here/images/fly_in_frame24.png"
  # The viewer inside the box at 0.5c, its own exposure, in headless Chromium (software GL).
  chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --user-data-dir="$(mktemp -d)" --force-device-scale-factor=1 --hide-scrollbars \
    --window-size=560,350 --virtual-time-budget=30000 --screenshot="$here/images/interactive.png" \
    "file://$out/viewer/index.html?pos=0.278,0.273,0.05&beta=0,0,0.5&forward=0,0,1&up=0,1,0&fov=90&exposure=self&size=560x350" \
    2>/dev/null
fi
step "done: Cornell box results in $out"
