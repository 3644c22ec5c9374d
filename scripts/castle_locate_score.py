#!/usr/bin/env python3
"""A mapfix-locate CSV of Castle-simu frames scored as mapfix-locate-eval castle scores them: located,
right (camera centre within 2 cm and rotation within 2 deg of tests/data/castle_simu/gt.csv) and
wrong, each wrong frame with its errors (docs/LOCALIZATION.md section 5, --refit-tilt).
usage: scripts/castle_locate_score.py LOCATED.csv [GT.csv]"""
import csv, math, sys
def pose(r, off):
    v = [float(x) for x in r[off:off+12]]
    R = [v[0:3], v[4:7], v[8:11]]
    t = [v[3], v[7], v[11]]
    return R, t
def centre(R, t):  # -R^T t
    return [-sum(R[i][j] * t[i] for i in range(3)) for j in range(3)]
truth = {}
with open(sys.argv[2] if len(sys.argv) > 2 else 'tests/data/castle_simu/gt.csv') as f:
    rd = csv.reader(f); next(rd)
    for r in rd: truth[int(r[0])] = pose(r, 1)
loc = good = wrong = 0
rows = []
with open(sys.argv[1]) as f:
    rd = csv.reader(f); next(rd)
    for r in rd:
        if r[1] != 'located': continue
        loc += 1
        R, t = pose(r, 2); Rt, tt = truth[int(r[0])]
        a, b = centre(R, t), centre(Rt, tt)
        e_pos = math.dist(a, b)
        tr = sum(R[i][j] * Rt[i][j] for i in range(3) for j in range(3))  # trace(R Rt^T)
        e_rot = math.degrees(math.acos(max(-1, min(1, (tr - 1) / 2))))
        ok = e_pos <= 0.02 and e_rot <= 2.0
        good += ok; wrong += not ok
        if not ok: rows.append(f"frame {r[0]} {e_pos:.3f} m {e_rot:.1f} deg")
print(f"located {loc} right {good} wrong {wrong}", "; ".join(rows))
