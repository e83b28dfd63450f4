#!/usr/bin/env bash
# The sun passing by at 0.5c (Weiskopf, Kraus, Ruder 1999, Figs. 8 and 9): a 5762 K blackbody
# sphere, the only light source, over a grey ground. Renders the view at rest, Fig. 8 (Doppler
# shift only) and Fig. 9 (Doppler and searchlight, Eq. 14) under one exposure, and probes the
# disc centre. Writes out/sun/.
# Usage: bash examples/sun/run.sh [--images]   (--images also re-renders the small PNGs
# committed in examples/sun/images/). Works from any directory; builds build/relrad if missing.
set -euo pipefail
source "$(dirname "$0")/../example_setup.sh" sun if-missing "$@"

"$relrad" check "$here/sun.json" > "$out/check.txt"
"$relrad" solve "$here/sun.json" -o "$out/sun.vtp" --quiet

# The observer at (0, 1, 0) m, the sun's centre at (0, 3, -8) m: the line of sight is
# perpendicular (in the scene frame) to the velocity, beta = 0.5 along +x, so the observer is
# passing the sun and sees its centre with D = 1 / gamma = 0.866 (blueshifted, T / D = 6654 K).
# --look-at centres the sun wherever the observer sees it (aberration moves it 30 deg forward).
pose=(--position 0,1,0 --look-at 0,3,-8 --up 0,1,0 --fov 60)
moving=(--beta 0.5,0,0)
# One exposure (display value per cd m^-2) for all three: the sun at rest, 1.83e9 cd m^-2,
# maps to 0.29, so the brighter, bluer sun of Fig. 9 is not clipped at its centre.
exposure=(--exposure 1.6e-10)

# figures DIR SIZE SPP EXR: rest, Fig. 8 and Fig. 9 into DIR (EXRs too if EXR = 1).
figures() {
  local dir=$1 size=$2 spp=$3 exr=$4 m n
  local cam=("${pose[@]}" --size "$size" --spp "$spp" "${exposure[@]}")
  local extra=()
  ((exr)) && extra=(-o "$dir/rest.exr")
  "$relrad" view "$out/sun.vtp" "${cam[@]}" -o "$dir/rest.png" "${extra[@]}" --quiet
  for m in doppler full; do
    case $m in doppler) n=fig8;; full) n=fig9;; esac
    ((exr)) && extra=(-o "$dir/${m}_beta0.5.exr")
    "$relrad" view "$out/sun.vtp" "${cam[@]}" "${moving[@]}" --mode $m \
      -o "$dir/${n}_${m}.png" "${extra[@]}" --quiet
  done
}
figures "$out" 960x540 4 1
if ((update_images)); then
  mkdir -p "$here/images"
  figures "$here/images" 400x225 4 0
fi

# The disc centre, probed where each observer sees it (--look-at aberrates the scene-frame line
# of sight into the observer's frame).
nm=400,500,600,700
"$relrad" probe "$out/sun.vtp" --position 0,1,0 --look-at 0,3,-8 --wavelengths $nm \
  > "$out/probe_rest.json"
for m in doppler full; do
  "$relrad" probe "$out/sun.vtp" --position 0,1,0 "${moving[@]}" --mode $m \
    --look-at 0,3,-8 --wavelengths $nm > "$out/probe_$m.json"
done
python3 - "$out" <<'EOF'
import json, math, sys
p = {m: json.load(open(f"{sys.argv[1]}/probe_{m}.json")) for m in ("rest", "doppler", "full")}
d = p["full"]["doppler"]
h, c, k = 6.62607015e-34, 299792458.0, 1.380649e-23
planck = lambda nm, t: 2 * h * c**2 / (nm * 1e-9)**5 / math.expm1(h * c / (nm * 1e-9 * k * t)) * 1e-9
print(f"disc centre: D = {d:.6f} (1/gamma = {math.sqrt(0.75):.6f}); seen as a {5762 / d:.0f} K blackbody")
for m in p:
    print(f"  {m:8s} luminance {p[m]['luminance_cd_m2']:.4g} cd m^-2, total {p[m]['total_radiance']:.4g} W m^-2 sr^-1")
for s in p["full"]["spectral_radiance"]:
    nm, v = s["wavelength_nm"], s["radiance"]
    print(f"  full at {nm:.0f} nm: {v:.6g} W m^-2 sr^-1 nm^-1; Planck({nm:.0f} nm, 5762 K / D) = "
          f"{planck(nm, 5762 / d):.6g} (ratio {v / planck(nm, 5762 / d):.6f})")
print(f"full / rest total = {p['full']['total_radiance'] / p['rest']['total_radiance']:.6f} "
      f"(D^-4 = {d ** -4:.6f}); doppler / rest total = "
      f"{p['doppler']['total_radiance'] / p['rest']['total_radiance']:.6f}")
EOF
echo "relrad: sun results in $out"
