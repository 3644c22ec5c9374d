#!/bin/sh
# Castle-simu with the map off: mapfix-locate-eval castle under map errors M (perturbMesh, seeds
# 1-10) and AHRS draws 7 and 51-54, every frame alone. Per M: frames located, within 2 cm / 2 deg,
# wrong, and of the wrong those beyond 5 cm or 5 deg ("far"). Extra arguments go to the eval (the
# exact-map checks, --facade-bins on-axes, ...). MAPS overrides the list of M (metres), MAP_SEEDS
# and AHRS_SEEDS the seeds (out-of-sample runs).
# docs/LOCALIZATION.md section 7, "Session 20 (a map off by a little)".
# usage: scripts/castle_map_error.sh BINDIR [EVAL OPTION...]
set -eu
[ $# -ge 1 ] || { echo "usage: $0 BINDIR [EVAL OPTION...]" >&2; exit 2; }
eval_bin=$1/mapfix-locate-eval
shift
[ -x "$eval_bin" ] || { echo "$0: no $eval_bin (build with -DMAPFIX_BUILD_BENCH=ON)" >&2; exit 2; }
for m in ${MAPS:-1e-9 0.0005 0.001 0.002 0.005}; do
  for s in ${MAP_SEEDS:-1 2 3 4 5 6 7 8 9 10}; do
    for a in ${AHRS_SEEDS:-7 51 52 53 54}; do
      "$eval_bin" castle --map-error "$m" --map-seed "$s" --ahrs-seed "$a" "$@" | awk -v m="$m" '
        $1 == "frame" && $3 == "located" {
          for (i = 1; i < NF; i++) if ($i == "err") { p = $(i + 1); r = $(i + 3) }
          n++
          if (p > 0.02 || r > 2) { w++; if (p > 0.05 || r > 5) f++ }
        }
        END { printf "%s %d %d %d\n", m, n, w, f }'
    done
  done
done | awk -v frames=$((40 * $(echo ${MAP_SEEDS:-1 2 3 4 5 6 7 8 9 10} | wc -w) * $(echo ${AHRS_SEEDS:-7 51 52 53 54} | wc -w))) '{ n[$1] += $2; w[$1] += $3; f[$1] += $4; if (!($1 in seen)) { seen[$1] = 1; order[++k] = $1 } }
  END { for (i = 1; i <= k; i++) { m = order[i]
          printf "map error %s m: %d frames, located %d, within 2 cm / 2 deg %d, wrong %d (far %d)\n",
                 m, frames, n[m], n[m] - w[m], w[m], f[m] } }'
