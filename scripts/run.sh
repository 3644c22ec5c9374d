#!/usr/bin/env bash
# The README's main job on the embedded default (no hardware): build the release preset, then
#  1. the geometry self-checks,
#  2. mapfix-track on ViSP's Castle-simu from its frame-1 ground truth, scored by mapfix-eval,
#  3. a corridor flight made by mapfix-sim (clutter, noise, a map off by 3 cm), tracked on the
#     perturbed map from the first true pose, scored by mapfix-eval.
# Prints accuracy and per-frame latency; results and plots land in build/release/main-job/.
# Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}
scripts/deps.sh build io data
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
bin=build/release/bin
out=build/release/main-job
mkdir -p "$out"

echo "=== geometry self-checks"
"$bin/mapfix-selfcheck"

# A 4x4 camera_T_model text file from the first data row of a frame,r11..tz CSV.
first_pose() {
  awk -F, 'NR == 2 { printf "%s %s %s %s\n%s %s %s %s\n%s %s %s %s\n0 0 0 1\n", $2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13 }' "$1"
}

echo "=== Castle-simu (ViSP visp-images-data), 40 frames from the frame-1 truth"
castle=/usr/share/visp-images-data/ViSP-images/mbt-depth/Castle-simu
"$bin/mapfix-track" --model "$castle/Models/chateau.cao" --model "$castle/Models/cube.cao" \
  --place tests/data/castle_simu/cube_placement.txt --intrinsics 700,700,320,240 \
  --frames "$castle/Images/Image_%04d.pgm" --first 1 --init-pose "$castle/CameraPose/Camera_001.txt" \
  --up +y --preload --quiet --out "$out/castle.csv"
"$bin/mapfix-eval" --poses "$out/castle.csv" --truth tests/data/castle_simu/gt.csv --up +y \
  --plot "$out/castle.svg" --json "$out/castle.json"

echo "=== simulated corridor flight (mapfix-sim), tracked on the perturbed map"
"$bin/mapfix-sim" --scene corridor --frames 60 --size 640x480 --intrinsics 600,600,319.5,239.5 \
  --supersample 2 --quiet --out "$out/corridor"
first_pose "$out/corridor/gt.csv" >"$out/corridor/init_pose.txt"
"$bin/mapfix-track" --model "$out/corridor/model_perturbed.obj" --intrinsics 600,600,319.5,239.5 \
  --frames "$out/corridor/frame_%04d.pgm" --first 0 --init-pose "$out/corridor/init_pose.txt" \
  --up +z --preload --quiet --out "$out/corridor.csv"
"$bin/mapfix-eval" --poses "$out/corridor.csv" --truth "$out/corridor/gt.csv" --up +z \
  --plot "$out/corridor.svg" --json "$out/corridor.json"
echo "=== poses (CSV), summaries (JSON) and plots (SVG) in $out/"
