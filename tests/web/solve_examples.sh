#!/usr/bin/env bash
# Fixture of the browser tests: solve the example scenes they use and export each as a viewer,
# afresh, into OUT (tests/web/browser.cpp: solved_example reads them there).
# Usage: solve_examples.sh RELRAD EXAMPLES_DIR OUT
set -euo pipefail
relrad=$1 examples=$2 out=$3
mkdir -p "$out"
for scene in cornell_box/cornell_box cornell_box/cornell_box_blackbody street/street; do
  name=$(basename "$scene")
  rm -rf "${out:?}/$name.vtp" "${out:?}/${name}_web"
  "$relrad" solve "$examples/$scene.json" -o "$out/$name.vtp" --quiet
  "$relrad" export "$out/$name.vtp" -o "$out/${name}_web/" --quiet
done
