#!/usr/bin/env bash
# The README's main job on the embedded default (no hardware): build the programs it needs with
# the release preset, then
#  1. the geometry self-checks,
#  2. mapfix-track on ViSP's Castle-simu from its frame-1 ground truth, scored by mapfix-eval,
#  3. an indoor corridor walk made by mapfix-sim (1 m/s at 30 fps, clutter, noise, blur, a map
#     off by 3 cm per room and per wall), tracked on the perturbed map from the first true pose,
#     scored by mapfix-eval,
#  4. an outdoor campus flight (30-60 m from the buildings, 5 m/s, unstabilized roll, a map off by
#     20 cm), the same way; both flights are also tracked on their exact maps for reference.
# Prints accuracy and per-frame latency, then one summary table; results and plots land in
# build/release/main-job/. Installs missing Debian packages first. About 15 s of CPU after the
# build (the two flights are rendered in about 9 s of it); MAPFIX_FRAMES=N changes the flights' length.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}
frames=${MAPFIX_FRAMES:-60}
# MAPFIX_BIN=DIR uses programs built elsewhere (no deps, no build); MAPFIX_OUT=DIR moves the outputs.
if [[ -z "${MAPFIX_BIN:-}" ]]; then
  scripts/deps.sh build io data
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$jobs" --target mapfix-selfcheck mapfix-track mapfix-eval mapfix-sim
fi
bin=${MAPFIX_BIN:-build/release/bin}
out=${MAPFIX_OUT:-build/release/main-job}
mkdir -p "$out"
start_s=$(date +%s)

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

# A built-in mapfix-sim flight, tracked from the first true pose on its perturbed map (the main
# figure) and, for reference, on the exact map (what the tracker does when the map is right).
# On the perturbed map the tracker is told the map's accuracy, as a user knows how good the survey
# is (docs/TRACKER.md, map.sigma_m: the per-axis error of a model vertex): corridor 5 cm (the sim's
# 3 cm per room and wall plus 1.5 cm per plane: 3.4 cm per axis measured), campus 25 cm (0.2 m per
# building plus 0.1 m per plane: 25 cm per axis). The exact-map runs keep the defaults.
intrinsics=600,600,319.5,239.5
track_flight() {
  local scene=$1 model=$2 name=$3 config=${4:-} dir="$out/$1"
  local config_args=()
  [[ -n "$config" ]] && config_args=(--config "$config")
  "$bin/mapfix-track" --model "$dir/$model" --intrinsics "$intrinsics" \
    --frames "$dir/frame_%04d.pgm" --first 0 --init-pose "$dir/init_pose.txt" \
    --up +z --preload --quiet "${config_args[@]}" --out "$out/$name.csv"
  "$bin/mapfix-eval" --poses "$out/$name.csv" --truth "$dir/gt.csv" --up +z \
    --plot "$out/$name.svg" --json "$out/$name.json"
}
flight() {
  local scene=$1 map_sigma_m=$2 dir="$out/$1"
  echo "=== simulated $scene flight (mapfix-sim, $frames frames at 30 fps), tracked on the perturbed map"
  "$bin/mapfix-sim" --scene "$scene" --frames "$frames" --fps 30 --size 640x480 --intrinsics "$intrinsics" \
    --supersample 2 --quiet --out "$dir"
  first_pose "$dir/gt.csv" >"$dir/init_pose.txt"
  printf 'map.sigma_m = %s\n' "$map_sigma_m" >"$dir/tracker.cfg"
  track_flight "$scene" model_perturbed.obj "$scene" "$dir/tracker.cfg"
  echo "--- the same frames tracked on the exact map"
  track_flight "$scene" model.obj "${scene}_exact_map"
}
flight corridor 0.05
flight campus 0.25

# One line per data set from mapfix-eval's JSON summaries.
summary() {
  local name=$1 map=$2 json="$out/$1.json"
  awk -v name="$name" -v map="$map" '
    function field(obj, key,   s) { s = obj; sub(".*\"" key "\": ", "", s); sub("[,}].*", "", s); return s }
    /"status": {/ { st = $0 }
    /"position_error_m":/ { pos = $0 }
    /"rotation_error_deg":/ { rot = $0 }
    /"track_ms":/ { ms = $0 }
    END {
      printf "%-18s %-20s tracked %3s predicted %3s lost %3s | position median %8.1f mm rmse %8.1f mm max %8.1f mm | rotation median %6.3f deg | track_ms median %6.2f p99 %6.2f\n",
        name, map, field(st, "tracked"), field(st, "predicted"), field(st, "lost"),
        1000 * field(pos, "median"), 1000 * field(pos, "rmse"), 1000 * field(pos, "max"),
        field(rot, "median"), field(ms, "median"), field(ms, "p99")
    }' "$json"
}
echo "=== summary ($(($(date +%s) - start_s)) s after the build; poses CSV, JSON summaries and SVG plots in $out/)"
summary castle "exact (ViSP model)"
summary corridor "3 cm, map.sigma 5 cm"
summary campus "20 cm, map.sigma 25"
summary corridor_exact_map "exact (reference)"
summary campus_exact_map "exact (reference)"
