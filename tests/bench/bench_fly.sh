#!/bin/sh
# Benchmark of `relrad fly`: 120 frames at 960x540 of a Cornell-box fly-through from a solved
# solution, PNGs written, on 2 threads. Prints the figures; run by hand (never a test):
#   tests/bench/bench_fly.sh BUILD_DIR [WORK_DIR]
# The solve is done once (cached in WORK_DIR) and not timed. Target: <= 120 s.
set -eu
build=${1:?usage: bench_fly.sh BUILD_DIR [WORK_DIR]}
work=${2:-/tmp/relrad_bench_fly}
src=$(cd "$(dirname "$0")/../.." && pwd)
relrad="$build/relrad"
mkdir -p "$work"
if [ ! -f "$work/cornell_box.vtp" ]; then
  echo "solving examples/cornell_box/cornell_box.json (not timed) ..."
  "$relrad" solve "$src/examples/cornell_box/cornell_box.json" -o "$work/cornell_box.vtp" > /dev/null
fi
# Into the box through its open side, accelerating from rest at a constant 1.5e16 m/s^2
# (c^2 / a = 6 m): after 1e-8 s of proper time beta = tanh(0.5) = 0.46, 0.38 m travelled.
cat > "$work/path.json" <<'JSON'
{
  "format_version": 1,
  "worldline": {"type": "hyperbolic", "start_m": [0.278, 0.273, -0.8], "direction": [0, 0, 1],
                "acceleration_m_s2": 1.5e16},
  "camera": {"orientation": "velocity"},
  "frames": {"count": 120, "duration_s": 1e-8}
}
JSON
rm -rf "$work/frames"
start=$(date +%s.%N)
"$relrad" fly "$work/cornell_box.vtp" "$work/path.json" -o "$work/frames" --size 960x540 \
  --fov 40 --threads 2 --spp 1 -q  # 1 sample per pixel, as the README figure (the default, 16, costs about 16x)
end=$(date +%s.%N)
frames=$(ls "$work/frames"/frame_*.png | wc -l)
bytes=$(du -sk "$work/frames" | cut -f1)
echo "$frames frames 960x540, $(nproc) cores (2 threads): " \
  "$(echo "$end - $start" | bc) s wall, $(echo "($end - $start) / $frames" | bc -l | cut -c1-5) s/frame," \
  "${bytes} KiB written"
