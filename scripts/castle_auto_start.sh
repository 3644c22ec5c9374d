#!/bin/sh
# mapfix-track on Castle-simu under simulated AHRS draws, started by the localizer (--init auto) and,
# for reference, from the ground-truth pose of frame 1 (--init-pose), both with the same --config
# file (default: docs/examples/exact_map_auto_start.cfg) and AHRS log. Per draw, then in all: frames
# tracked, and of them those off by more than 2 cm / 2 deg (scripts/castle_track_score.py). The
# AHRS logs are mapfix-locate-eval's (`castle --ahrs-seed S --ahrs-out`); draw 7 is the one every
# Castle figure was set on and is left out. Resumable: a draw already run is not run again. FIRST
# (default 1) starts both runs there instead of frame 1: a start within the sequence, as after a
# loss. MAPFIX_CASTLE_MAP=FILE.obj gives the database and the tracker that map instead of the model
# files (mapfix-locate-eval castle --map-error M --map-out FILE.obj: the map off as a survey's is;
# the images stay the exact model's). docs/TRACKER.md "Automatic start".
# usage: scripts/castle_auto_start.sh BINDIR OUTDIR FROM TO [CONFIG [FIRST]]
set -eu
[ $# -ge 4 ] || { echo "usage: $0 BINDIR OUTDIR FROM TO [CONFIG [FIRST]]" >&2; exit 2; }
bin=$1 out=$2 from=$3 to=$4 first=${6:-1}
case $first in [1-9] | [1-3][0-9] | 40) ;; *) echo "$0: FIRST $first: want a frame 1-40" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
config=${5:-$here/../docs/examples/exact_map_auto_start.cfg}
castle=${MAPFIX_CASTLE_DIR:-/usr/share/visp-images-data/ViSP-images/mbt-depth/Castle-simu}
data=$here/../tests/data/castle_simu
for p in mapfix-locate-eval mapfix-db mapfix-track; do
  [ -x "$bin/$p" ] || { echo "$0: no $bin/$p (build with -DMAPFIX_BUILD_BENCH=ON)" >&2; exit 2; }
done
[ -d "$castle/Images" ] || { echo "$0: no Castle-simu at $castle (scripts/deps.sh data)" >&2; exit 2; }
[ -r "$config" ] || { echo "$0: cannot read $config" >&2; exit 2; }
model="--model $castle/Models/chateau.cao --model $castle/Models/cube.cao --place $data/cube_placement.txt
  --up +y --intrinsics 700,700,320,240"
if [ -n "${MAPFIX_CASTLE_MAP:-}" ]; then
  [ -r "$MAPFIX_CASTLE_MAP" ] || { echo "$0: cannot read MAPFIX_CASTLE_MAP $MAPFIX_CASTLE_MAP" >&2; exit 2; }
  model="--model $MAPFIX_CASTLE_MAP --up +y --intrinsics 700,700,320,240"
fi
mkdir -p "$out"
# shellcheck disable=SC2086  # $model is a list of options
[ -s "$out/castle.mfxdb" ] || "$bin/mapfix-db" $model --size 640x480 --quiet --out "$out/castle.mfxdb"
# Frame FIRST's truth, its 12 pose columns (a 3x4 camera_T_model), as --init-pose reads them.
sed -n "$((first + 1))p" "$data/gt.csv" | cut -d, -f2-13 | tr ',' ' ' >"$out/gt$first.txt"
track() {  # track START S: one run, its score in OUTDIR/START-S.score
  [ -s "$out/$1-$2.score" ] && return 0
  if [ "$1" = auto ]; then start="--init auto --db $out/castle.mfxdb"; else start="--init-pose $out/gt$first.txt"; fi
  # shellcheck disable=SC2086
  nice "$bin/mapfix-track" $model --frames "$castle/Images/Image_%04d.pgm" --first "$first" --last 40 $start \
    --ahrs "$out/ahrs$2.csv" --config "$config" --quiet --out "$out/$1-$2.csv" >"$out/$1-$2.log" 2>&1 || {
    echo "$0: draw $2, $1 start: mapfix-track failed ($out/$1-$2.log)" >&2; exit 1; }
  python3 "$here/castle_track_score.py" "$out/$1-$2.csv" "$data/gt.csv" >"$out/$1-$2.score"
}
: >"$out/summary"
s=$from
while [ "$s" -le "$to" ]; do
  if [ "$s" != 7 ]; then
    [ -s "$out/ahrs$s.csv" ] ||
      nice "$bin/mapfix-locate-eval" castle --ahrs-seed "$s" --ahrs-out "$out/ahrs$s.csv" >/dev/null 2>&1
    track auto "$s"
    track gt "$s"
    line="draw $s: auto $(cat "$out/auto-$s.score"); gt-start $(cat "$out/gt-$s.score")"
    echo "$line" >>"$out/summary"
    echo "$line" >&2
  fi
  s=$((s + 1))
done
# By field name: "draw S: auto tracked N off M started F first_off W; gt-start tracked ..." (score
# files of older runs have no first_off, counted as 0).
awk -v frames=$((41 - first)) '{ n++; part = 1
    for (i = 1; i < NF; i++) {
      if ($i == "gt-start") part = 2
      if ($i == "tracked") t[part] += $(i + 1)
      if ($i == "off") o[part] += $(i + 1)
      if ($i == "first_off") w[part] += $(i + 1)
      if ($i == "started" && part == 1 && $(i + 1) + 0 > 0) started++
    } }
  END { printf "draws %d: --init auto started %d (on a wrong pose %d), tracked %d, off %d; ground-truth start tracked %d, off %d (of %d frames)\n",
        n, started, w[1], t[1], o[1], t[2], o[2], frames * n }' "$out/summary"
