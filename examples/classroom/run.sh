#!/usr/bin/env bash
# The classroom (examples/classroom/classroom.json, made by make_classroom.py): solve it once,
# then show it from the back of the room at rest and to an observer rushing along the aisle
# towards the blackboard (-x) at 0.5c. Writes out/classroom/.
# Usage: bash examples/classroom/run.sh [--images]   (--images also re-renders the small PNGs
# committed in examples/classroom/images/). Works from any directory; builds build/relrad if missing.
set -euo pipefail
source "$(dirname "$0")/../example_setup.sh" classroom if-missing "$@"

"$relrad" check "$here/classroom.json" > "$out/check.txt"
"$relrad" solve "$here/classroom.json" -o "$out/classroom.vtp" --quiet

# The observer: eye height 1.6 m in the aisle between the left and middle desk pairs, near the
# back wall, looking at the blackboard (65 deg vertical field of view). Moving: 0.5c along -x,
# towards the front wall (D = 0.58 straight ahead).
pose=(--position 8.3,1.6,2.35 --look-at 0,1.2,3.5 --up 0,1,0 --fov 65)
moving=(--beta -0.5,0,0)

# views DIR SIZE EXR: the rest view, and the 0.5c view at the rest view's exposure (the
# searchlight brightening shows) and at its own (the colours show).
views() {
  local dir=$1 size=$2 exr=$3
  local cam=("${pose[@]}" --size "$size" --spp 4)
  local extra=()
  ((exr)) && extra=(-o "$dir/rest.exr")
  "$relrad" view "$out/classroom.vtp" "${cam[@]}" -o "$dir/rest.png" "${extra[@]}" --quiet
  ((exr)) && extra=(-o "$dir/beta0.5.exr")
  "$relrad" view "$out/classroom.vtp" "${cam[@]}" "${moving[@]}" -o "$dir/beta0.5.png" \
    "${extra[@]}" --quiet
  "$relrad" view "$out/classroom.vtp" "${cam[@]}" "${moving[@]}" --auto-exposure self \
    -o "$dir/beta0.5_own_exposure.png" --quiet
}
views "$out" 960x600 1
if ((update_images)); then
  mkdir -p "$here/images"
  views "$here/images" 400x250 0
fi
echo "relrad: classroom results in $out"
