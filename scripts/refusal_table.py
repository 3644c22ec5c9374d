#!/usr/bin/env python3
"""Sums scripts/edge_check_audit.sh's refusal modes (def, vis, tilt, vt, or any given): per set family
and mode the located / right / wrong counts (Castle within 2 cm / 2 deg, block 0.5 m / 2 deg), and
every frame whose verdict a mode changes from the defaults.
usage: scripts/refusal_table.py OUTDIR [MODE ...]"""
import glob
import os
import sys

from edge_check_table import family, load, verdict


def main():
    outdir = sys.argv[1]
    modes = sys.argv[2:] or ["def", "vis", "tilt", "vt"]
    labels = sorted({os.path.basename(p).rsplit(".", 2)[0] for p in glob.glob(os.path.join(outdir, "*.out"))})
    totals, changed = {}, []
    for label in labels:
        runs = {m: load(outdir, label, m) for m in modes}
        if any(r is None for r in runs.values()):
            continue  # compare only sets every mode has run
        for m, r in runs.items():
            o = r[0].values()
            t = totals.setdefault((family(label), m), [0, 0, 0, 0, 0])
            t[0] += sum(x[0] for x in o)
            t[1] += sum(x[3] for x in o)
            t[2] += sum(x[0] and not x[3] for x in o)
            t[3] += 1
            t[4] += len(o)
        base = runs[modes[0]][0]
        for f in sorted(base):
            vs = [verdict(runs[m][0].get(f)) for m in modes]
            if len(set(vs)) > 1:
                changed.append(f"{label} f{f}: " + " | ".join(f"{m} {v}" for m, v in zip(modes, vs)))
    print("family | mode | sets | frames | located | right | wrong")
    for (fam, m), t in sorted(totals.items(), key=lambda kv: (kv[0][0], modes.index(kv[0][1]))):
        print(f"{fam} | {m} | {t[3]} | {t[4]} | {t[0]} | {t[1]} | {t[2]}")
    print(f"\nframes whose verdict differs between the modes ({' | '.join(modes)}):")
    print("\n".join(changed))


if __name__ == "__main__":
    main()
