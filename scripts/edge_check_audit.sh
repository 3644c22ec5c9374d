#!/bin/sh
# The edge check (--edge-check 1) out of sample (docs/LOCALIZATION.md section 7, session 12):
# every set below run in one MODE, trace and output kept per set, resumable (a set already run is
# skipped). scripts/edge_check_table.py joins the modes into the frames the check changes.
#   MODE def: the defaults; chk: --edge-check 1 (ratio 1.5, share 0.5);
#   all: every rival the check can weigh dropped (ratio 1e-6, share 0), so each checked frame's
#        resected best is located and scored against the truth whatever its ratio and share.
#   The two refusal tests (session 13; scripts/refusal_table.py sums them): vis: --min-visible 0.5;
#   tilt: --refit-tilt 1; vt: both; ll4 / ll180: --leave-line-out-deg 4 / 180; vtl4 / vtl180: all.
#   The outline tests (session 14): es: --min-edge-share 0.5 --outline-rival 1; tes: and --refit-tilt 1;
#   esc: es and --outline-climb 0.5 (session 15); escm: esc and --max-climb-turn 1 (session 17).
# usage: scripts/edge_check_audit.sh BIN OUTDIR MODE [castle|castlemore|draws|blocklocated|block|segments|more|other]...
set -eu
bin=$1 out=$2 mode=$3
shift 3
case $mode in
  def) extra="" ;;
  chk) extra="--edge-check 1" ;;
  all) extra="--edge-check-ratio 1e-6 --edge-check-min-share 0" ;;
  vis) extra="--min-visible 0.5" ;;
  tilt) extra="--refit-tilt 1" ;;
  vt) extra="--refit-tilt 1 --min-visible 0.5" ;;
  ll4) extra="--leave-line-out-deg 4" ;;  # the leave-line-out test (session 13); 180: only
  ll180) extra="--leave-line-out-deg 180" ;;  # a line whose removal leaves < 4 points refuses
  vtl4) extra="--refit-tilt 1 --min-visible 0.5 --leave-line-out-deg 4" ;;
  vtl180) extra="--refit-tilt 1 --min-visible 0.5 --leave-line-out-deg 180" ;;
  es) extra="--min-edge-share 0.5 --outline-rival 1" ;;
  tes) extra="--refit-tilt 1 --min-edge-share 0.5 --outline-rival 1" ;;
  esc) extra="--min-edge-share 0.5 --outline-rival 1 --outline-climb 0.5" ;;
  escm) extra="--min-edge-share 0.5 --outline-rival 1 --outline-climb 0.5 --max-climb-turn 1" ;;
  *) echo "mode: def|chk|all|vis|tilt|vt|ll4|ll180|vtl4|vtl180|es|tes|esc|escm" >&2; exit 2 ;;
esac
mkdir -p "$out"

run() {  # run LABEL ARGS...: one eval, its UTC and load in OUTDIR/log
  label=$1
  shift
  [ -s "$out/$label.$mode.out" ] && return 0
  echo "$(date -u +%H:%M:%S) $(cut -d' ' -f1 /proc/loadavg) $mode $label: $*" >>"$out/log"
  # shellcheck disable=SC2086  # $extra is a list of flags
  MAPFIX_LOCATE_DEBUG=1 MAPFIX_LOCATE_TRACE=1 nice "$bin" "$@" $extra \
    >"$out/$label.$mode.out.tmp" 2>"$out/$label.$mode.err"
  mv "$out/$label.$mode.out.tmp" "$out/$label.$mode.out"
}

for group in "$@"; do
  case $group in
    castle)  # seed 7 is the AHRS draw every Castle figure was set on; the others are unseen
      run castle-s7 castle
      run castle-n0 castle --noise-deg 0
      run castle-both-s7 castle --lines both --classify 0
      run castle-dil castle --dilated-votes 1
      for s in $(seq 1 20); do
        run "castle-s$s" castle --ahrs-seed "$s"
        run "castle-both-s$s" castle --lines both --classify 0 --ahrs-seed "$s"
      done
      for n in 0.5 2; do
        for s in 1 2 3 7; do run "castle-n$n-s$s" castle --noise-deg "$n" --ahrs-seed "$s"; done
      done ;;
    castlemore)  # more unseen AHRS draws
      for s in $(seq 21 50); do
        run "castle-s$s" castle --ahrs-seed "$s"
        run "castle-both-s$s" castle --lines both --classify 0 --ahrs-seed "$s"
      done ;;
    draws)  # every AHRS draw 1-50 (7 the one Castle was set on), default lines and both classes
      for s in $(seq 1 50); do
        run "castle-s$s" castle --ahrs-seed "$s"
        run "castle-both-s$s" castle --lines both --classify 0 --ahrs-seed "$s"
      done ;;
    other)  # the sets compared line by line (no per-frame truth summed)
      run rooms rooms
      run block-sweeps block --sweeps 12 ;;
    blocklocated)  # the only block seeds 6-60 whose defaults locate a frame (the session-11 audit)
      for s in 16 31 44; do run "block-s$s" block --frames 48 --sweeps 0 --seed "$s"; done ;;
    block)
      for s in $(seq 6 60); do run "block-s$s" block --frames 48 --sweeps 0 --seed "$s"; done ;;
    segments)
      for s in $(seq 6 30); do run "seg-s$s" block --lines segments --frames 48 --sweeps 0 --seed "$s"; done ;;
    more)  # segments beyond the audit's seeds (session 11 edge share ran 32-60 for its share)
      for s in $(seq 32 60); do run "seg-s$s" block --lines segments --frames 48 --sweeps 0 --seed "$s"; done ;;
    *) echo "group: castle|castlemore|draws|blocklocated|block|segments|more|other" >&2; exit 2 ;;
  esac
done
