#!/usr/bin/env python3
"""Joins scripts/edge_check_audit.sh's runs: per set and mode the located / right / wrong counts, every
frame the edge check weighed (its ratio, share, control points, and the error of its resected best
when every checked rival is dropped), and every frame whose decision --edge-check 1 changes.
usage: scripts/edge_check_table.py OUTDIR [--ratio R --share S]  (R, S: a threshold to try, from 'all')"""
import argparse
import glob
import os
import re

TRACE = re.compile(r"^trace (castle|single) (\d+): ([^|]*)\|")
SUPPORT = re.compile(r"edge support best ([\d.]+) \((\d+) of (\d+), (\d+) pieces\) "
                     r"rival ([\d.]+) \((\d+) of (\d+), (\d+) pieces\)")
POINTS = re.compile(r"rival resected (\d+) lines rms [\d.]+ px( MOVED)? points (\d+) best resected "
                    r"\d+ lines rms [\d.]+ px points (\d+)")
FROM_TRUTH = re.compile(r"best from truth ([\d.]+) m \|(?: rival from truth ([\d.]+) m)?")
CASTLE = re.compile(r"^frame +(\d+) (located|rejected) .* err ([\d.]+) m ([\d.]+) deg")
BLOCK_LOCATED = re.compile(r"^block located: worst frame ([\d.]+) m / ([\d.]+) deg off")
BLOCK_SINGLE = re.compile(r"^single (\d+): .*: (.*)$")


def outcomes(out_path):
    """frame -> (located, error m, error deg, right) from an eval's stdout."""
    frames, pending = {}, None
    castle = os.path.basename(out_path).startswith("castle")
    for line in open(out_path):
        if castle:
            m = CASTLE.match(line)
            if m:
                e, d = float(m[3]), float(m[4])
                located = m[2] == "located"
                frames[int(m[1])] = (located, e, d, located and e <= 0.02 and d <= 2.0)
            continue
        m = BLOCK_LOCATED.match(line)
        if m:
            pending = (float(m[1]), float(m[2]))
            continue
        m = BLOCK_SINGLE.match(line)
        if m:
            e, d = pending if pending else (0.0, 0.0)
            frames[int(m[1])] = (pending is not None, e, d, pending is not None and e <= 0.5 and d <= 2.0)
            pending = None
    return frames


def traces(err_path):
    """frame -> (reason, support or None, points or None, (best, rival) hypothesis centres' distance
    from the truth in m) from an eval's trace."""
    frames = {}
    for line in open(err_path):
        m = TRACE.match(line)
        if not m:
            continue
        s, p = SUPPORT.search(line), POINTS.search(line)
        sup = (float(s[1]), int(s[2]), int(s[4]), float(s[5]), int(s[6]), int(s[8])) if s else None
        pts = (int(p[4]), int(p[3]), bool(p[2])) if p else None  # best, rival, rival moved
        t = FROM_TRUTH.search(line)
        frames[int(m[2])] = (m[3].strip(), sup, pts, (t[1], t[2] or "-") if t else ("-", "-"))
    return frames


def load(outdir, label, mode):
    base = os.path.join(outdir, f"{label}.{mode}")
    if not os.path.exists(base + ".out"):
        return None
    return outcomes(base + ".out"), traces(base + ".err")


def family(label):
    """Sets summed together: a Castle label without a seed is the AHRS draw 7 it was set on."""
    m = re.match(r"(.*)-s(\d+)$", label)
    if label.startswith("castle") and (m is None or m[2] == "7"):
        return (m[1] if m else label) + " (AHRS seed 7)"
    return m[1] if m else label


def fmt_support(sup, pts):
    if sup is None:
        return "not scored"
    ratio = sup[1] / sup[4] if sup[4] else float("inf")
    p = f"points {pts[0]}/{pts[1]}{' MOVED' if pts[2] else ''}" if pts else "points -"
    return (f"ratio {ratio:.2f} share {sup[0]:.3f} ({sup[1]} hits, {sup[2]} pieces) rival {sup[3]:.3f} "
            f"({sup[4]}, {sup[5]}) {p}")


def verdict(o):
    if o is None:
        return "not run"
    if not o[0]:
        return "refused"
    return f"{'right' if o[3] else 'WRONG'} {o[1]:.3f} m {o[2]:.2f} deg"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("--ratio", type=float, default=1.5)
    ap.add_argument("--share", type=float, default=0.5)
    a = ap.parse_args()
    labels = sorted({os.path.basename(p).rsplit(".", 2)[0] for p in glob.glob(os.path.join(a.outdir, "*.out"))})
    print("set | def located/right/wrong | chk | all")
    changed, weighed, margins, totals = [], [], {}, {}
    for label in labels:
        runs = {m: load(a.outdir, label, m) for m in ("def", "chk", "all")}
        counts = []
        for m in ("def", "chk", "all"):
            r = runs[m]
            if r is None:
                counts.append("-")
                continue
            o = r[0].values()
            c = (sum(x[0] for x in o), sum(x[3] for x in o), sum(x[0] and not x[3] for x in o))
            counts.append("%d/%d/%d" % c)
            t = totals.setdefault((family(label), m), [0, 0, 0, 0, 0])
            for i in range(3):
                t[i] += c[i]
            t[3] += 1
            t[4] += len(o)
        print(f"{label} | " + " | ".join(counts))
        ref = runs["all"] or runs["chk"]
        if ref is None:
            continue
        for f, (reason, sup, pts, dist) in sorted(ref[1].items()):
            if sup is None and pts is None:
                continue
            all_o = runs["all"][0].get(f) if runs["all"] else None
            chk_o = runs["chk"][0].get(f) if runs["chk"] else None
            def_o = runs["def"][0].get(f) if runs["def"] else None
            passes = (sup is not None and sup[4] > 0 and sup[1] >= a.ratio * sup[4] and sup[0] >= a.share)
            weighed.append((label, f, verdict(all_o), passes, verdict(chk_o),
                            fmt_support(sup, pts) + f" | from truth best {dist[0]} rival {dist[1]} m"))
            if all_o is not None and all_o[0] and sup is not None and sup[4] > 0:
                key = (re.sub(r"-s\d+$", "", label), "right" if all_o[3] else "wrong", sup[0] >= a.share)
                margins.setdefault(key, []).append((sup[1] / sup[4], sup[0], f"{label} f{f}"))
            if chk_o is not None and def_o is not None and chk_o[0] != def_o[0]:
                changed.append((label, f, verdict(def_o), verdict(chk_o), fmt_support(sup, pts)))
    print("\nfamily | mode | sets | frames | located | right | wrong")
    for (fam, m), t in sorted(totals.items()):
        print(f"{fam} | {m} | {t[3]} | {t[4]} | {t[0]} | {t[1]} | {t[2]}")
    print(f"\nweighed by the check (best as located when every rival is dropped; passes {a.ratio}/{a.share}):")
    for w in weighed:
        print(f"{w[0]} f{w[1]}: all {w[2]} | passes {int(w[3])} | chk {w[4]} | {w[5]}")
    print(f"\nlocated when every rival is dropped: ratio range by set family, verdict, share >= {a.share}:")
    for key in sorted(margins):
        v = sorted(margins[key])
        print(f"{key[0]} {key[1]} share {'>=' if key[2] else '<'} {a.share}: {len(v)} frames, ratio "
              f"{v[0][0]:.2f} ({v[0][2]}) - {v[-1][0]:.2f} ({v[-1][2]}), share {min(x[1] for x in v):.3f}-"
              f"{max(x[1] for x in v):.3f}")
    print("\nchanged by --edge-check 1 (def -> chk):")
    for c in changed:
        print(f"{c[0]} f{c[1]}: {c[2]} -> {c[3]} | {c[4]}")


if __name__ == "__main__":
    main()
