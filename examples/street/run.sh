#!/usr/bin/env bash
# The street of Weiskopf, Kraus, Ruder 1999, Figs. 4-7 (after Chang et al.'s STREET): solve the
# night street once, then show it at rest and to an observer rushing into it along +z at 0.8c,
# as grey-scale total radiance under ONE exposure (rest, geometry only, Chang et al. 1996, the
# correct Eq. 15), in colour (Eq. 14), and probed straight ahead. Writes out/street/.
# Usage: bash examples/street/run.sh [--images]   (--images also re-renders the small PNGs
# committed in examples/street/images/). Works from any directory; builds build/relrad if missing.
set -euo pipefail
source "$(dirname "$0")/../example_setup.sh" street if-missing "$@"

"$relrad" check "$here/street.json" > "$out/check.txt"
"$relrad" solve "$here/street.json" -o "$out/street.vtp" --quiet

# The observer: eye height 1.7 m on the street's axis, 2 m before the first houses, looking
# along the street (+z). Moving: beta = 0.8 along +z, so D = 1/3 straight ahead.
pose=(--position 0,1.7,-2 --forward 0,0,1 --up 0,1,0 --fov 60)
moving=(--beta 0,0,0.8)
# One exposure for all four grey pictures (display value per W m^-2 sr^-1, Reinhard curve): it
# puts the rest view's lit walls (a few W m^-2 sr^-1) in the dark half of the range, so that the
# correct view is not all white: each pixel shows D^-4 times the scene-frame radiance of what it
# sees, with D = gamma (1 - beta cos a), a the angle off the motion in the observer frame: 1/3 at
# the centre (81x), 0.51 at the top and bottom edges (15x), 0.80 in the corners (2.4x).
grey=(--quantity total --tone reinhard --exposure 0.02)

# figures DIR SIZE SPP EXR: the grey figures and the colour views into DIR (EXRs too if EXR = 1).
figures() {
  local dir=$1 size=$2 spp=$3 exr=$4 m n
  local cam=("${pose[@]}" --size "$size" --spp "$spp")
  local extra=()
  ((exr)) && extra=(-o "$dir/rest.exr")
  "$relrad" view "$out/street.vtp" "${cam[@]}" "${grey[@]}" -o "$dir/fig4_rest_total.png" \
    "${extra[@]}" --quiet
  for m in geometry chang1996 full; do
    case $m in geometry) n=fig5;; chang1996) n=fig6;; full) n=fig7;; esac
    ((exr)) && extra=(-o "$dir/${m}_beta0.8.exr")
    "$relrad" view "$out/street.vtp" "${cam[@]}" "${moving[@]}" --mode $m "${grey[@]}" \
      -o "$dir/${n}_${m}_total.png" "${extra[@]}" --quiet
  done
  # Colour: the rest view at its own exposure; the full spectral view (Eq. 14) once at the rest
  # view's exposure (the brightening shows) and once at its own (its colours show).
  "$relrad" view "$out/street.vtp" "${cam[@]}" -o "$dir/rest_colour.png" --quiet
  "$relrad" view "$out/street.vtp" "${cam[@]}" "${moving[@]}" -o "$dir/full_colour.png" --quiet
  "$relrad" view "$out/street.vtp" "${cam[@]}" "${moving[@]}" --auto-exposure self --tone reinhard \
    -o "$dir/full_colour_own_exposure.png" --quiet
}
figures "$out" 960x540 4 1
if ((update_images)); then
  mkdir -p "$here/images"
  figures "$here/images" 400x225 4 0
fi

# Straight ahead: the front of the house closing the street, 66 m away, lit by the lamps.
for m in rest full chang1996; do
  if [[ $m == rest ]]; then obs=(--beta 0,0,0); else obs=("${moving[@]}" --mode $m); fi
  "$relrad" probe "$out/street.vtp" --position 0,1.7,-2 --direction 0,0,1 "${obs[@]}" \
    > "$out/probe_$m.json"
done
python3 - "$out" <<'EOF'
import json, sys
p = {m: json.load(open(f"{sys.argv[1]}/probe_{m}.json")) for m in ("rest", "full", "chang1996")}
d = p["full"]["doppler"]
t = {m: p[m]["total_radiance"] for m in p}
print(f"straight ahead: D = {d:.6f}, hit {p['full']['hit']['material']} at "
      f"{p['full']['hit']['distance_m']:.1f} m; total radiance (W m^-2 sr^-1): "
      f"rest {t['rest']:.5g}, chang1996 {t['chang1996']:.5g}, full {t['full']:.5g}")
print(f"full / rest = {t['full'] / t['rest']:.6f} (D^-4 = {d ** -4:.6f}); "
      f"full / chang1996 = {t['full'] / t['chang1996']:.6f} (D^-3 = {d ** -3:.6f})")
print(f"luminance (cd m^-2): rest {p['rest']['luminance_cd_m2']:.5g}, "
      f"full {p['full']['luminance_cd_m2']:.5g}")
EOF
echo "relrad: street results in $out"
