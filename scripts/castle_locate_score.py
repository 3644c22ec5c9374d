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
def read_truth(path):
    truth = {}
    with open(path) as f:
        rd = csv.reader(f); next(rd)
        for r in rd: truth[int(r[0])] = pose(r, 1)
    return truth
def errors(row, truth):
    """A CSV row's pose (columns 2-13) against the truth: camera centre (m), rotation (deg)."""
    R, t = pose(row, 2); Rt, tt = truth[int(row[0])]
    tr = sum(R[i][j] * Rt[i][j] for i in range(3) for j in range(3))  # trace(R Rt^T)
    return math.dist(centre(R, t), centre(Rt, tt)), math.degrees(math.acos(max(-1, min(1, (tr - 1) / 2))))
def main():
    truth = read_truth(sys.argv[2] if len(sys.argv) > 2 else 'tests/data/castle_simu/gt.csv')
    loc = good = wrong = 0
    rows = []
    with open(sys.argv[1]) as f:
        rd = csv.reader(f); next(rd)
        for r in rd:
            if r[1] != 'located': continue
            loc += 1
            e_pos, e_rot = errors(r, truth)
            ok = e_pos <= 0.02 and e_rot <= 2.0
            good += ok; wrong += not ok
            if not ok: rows.append(f"frame {r[0]} {e_pos:.3f} m {e_rot:.1f} deg")
    print(f"located {loc} right {good} wrong {wrong}", "; ".join(rows))
if __name__ == '__main__':
    main()
