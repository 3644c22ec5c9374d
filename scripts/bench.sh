#!/usr/bin/env bash
# Issue 9's one command: build the bench preset (Release + bench/), make the simulator's outdoor and
# indoor flights, run every bench program with --json into build/bench/results/, and write
# docs/BENCHMARKS.md from those files (scripts/bench_report.py) with the machine it ran on.
#
#   scripts/bench.sh [--quick]     (--quick: fewer runs and frames, to check the plumbing)
#
# Environment: MAPFIX_JOBS (build jobs, default 2), MAPFIX_BENCH_OUT (default docs/BENCHMARKS.md).
# Timings taken while the machine is busy are noisy: every comparison is a ratio measured in the
# same run, and the load average at the start is written into the report.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-2}
doc=${MAPFIX_BENCH_OUT:-docs/BENCHMARKS.md}
quick=0
[[ "${1:-}" == "--quick" ]] && quick=1
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)

cmake --preset bench >/dev/null
# Only the benches and the programs they drive, not every test of the tree.
targets=$(cmake --build --preset bench --target help | sed -n 's/^\.\.\. \(mapfix-bench-[a-z0-9-]*\).*/\1/p')
cmake --build --preset bench -j "$jobs" --target mapfix-sim >/dev/null
built=()
for t in $targets; do  # one at a time: a bench that does not build is reported, not fatal
  if cmake --build --preset bench -j "$jobs" --target "$t" >"build/bench/$t.build.log" 2>&1; then
    built+=("$t")
  else
    echo "=== $t does not build (build/bench/$t.build.log); skipped"
  fi
done
bin=build/bench/bin
out=build/bench/results
flights=build/bench/flights
rm -rf "$out"
mkdir -p "$out" "$flights"

# The simulator's flights (docs/SIMULATOR.md), 640x480 (the pipeline bench reads camera.txt).
sim_k=600,600,319.5,239.5
frames=90
[[ $quick == 1 ]] && frames=10
# Each is tracked on its perturbed map told the survey's accuracy, as the main job (scripts/run.sh) does:
# tracker.cfg beside the frames, read by the pipeline bench and the node it runs.
for f in outdoor:campus:0.25 indoor:corridor:0.05; do
  IFS=: read -r name scene map_sigma_m <<<"$f"
  "$bin/mapfix-sim" --scene "$scene" --frames "$frames" --size 640x480 --intrinsics "$sim_k" --quiet \
    --out "$flights/$name" >/dev/null
  printf 'map.sigma_m = %s\n' "$map_sigma_m" >"$flights/$name/tracker.cfg"
done

run() {  # run NAME ARGS...: one bench, its table on stdout into NAME.txt, its JSON into NAME.json
  local name=$1
  shift
  echo "=== $name: $*"
  if ! timeout 600 "$@" --json "$out/$name.json" >"$out/$name.txt" 2>"$out/$name.err"; then
    echo "    FAILED (see $out/$name.err)"
    tail -3 "$out/$name.err" | sed 's/^/    /'
  fi
}

reps=3 runs=101 extra=()
[[ $quick == 1 ]] && reps=1 runs=11 extra=(--max-frames 20)
for exe in "${built[@]}"; do
  name=${exe#mapfix-bench-}
  case $name in
    pipeline)
      run pipeline "$bin/$exe" --sequences "castle,cube,outdoor=$flights/outdoor,indoor=$flights/indoor" \
        --reps "$reps" "${extra[@]}" ;;
    line-features) run line_features "$bin/$exe" --runs "$runs" ;;
    visp) run visp_baseline "$bin/$exe" --quiet ;;
    # Needs a tile set of a large map (the district of docs/LOCALIZATION.md section 3, built by
    # mapfix-sim + mapfix-db in minutes) and prints text, not the report's JSON: run by hand.
    tile-reload) echo "=== tile_reload: not run here (a district tile set; docs/LOCALIZATION.md section 3)" ;;
    *) run "${name//-/_}" "$bin/$exe" ;;
  esac
done

# The aarch64 functional check (issue 9: times under qemu mean nothing), when a cross build of the
# pipeline bench exists (MAPFIX_AARCH64_BUILD, default build/aarch64-full).
a64=${MAPFIX_AARCH64_BUILD:-build/aarch64-full}/bin/mapfix-bench-pipeline
if [[ -x "$a64" ]] && command -v qemu-aarch64 >/dev/null; then
  run pipeline_qemu_aarch64 scripts/qemu-aarch64.sh "$a64" --sequences castle --max-frames 5 \
    --reps 1 --no-node --check --name pipeline_qemu_aarch64
else
  echo "=== no aarch64 build at $a64: the qemu functional check is skipped"
fi

python3 scripts/bench_report.py --results "$out" --load-start "$load_start" --started "$started" \
  --load-end "$(cut -d' ' -f1-3 /proc/loadavg)" --command "scripts/bench.sh${1:+ $1}" --out "$doc"
echo "=== wrote $doc (results in $out)"
