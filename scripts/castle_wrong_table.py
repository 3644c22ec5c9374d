#!/usr/bin/env python3
"""The Castle-simu defaults' wrong frames on unseen AHRS draws (docs/LOCALIZATION.md section 7
"Castle-simu", "Session 12 (unseen draws' wrong frames)"): per wrong frame the rule that let it
through (inliers, the runner-up's count and share against ambiguity_ratio 0.8), the rival and the
truth, the resection, the funnel's truth-labelled stages and the frame's AHRS tilt error this draw
against the same frame's error on the seeds where it is located right.
OUTDIR holds, per seed S: sS.out / sS.err (`MAPFIX_LOCATE_DEBUG=1 MAPFIX_LOCATE_TRACE=1
mapfix-locate-eval castle --ahrs-seed S --ahrs-out ahrsS.csv`), fS.out (the same with --funnel 1) and
ahrs-n0.csv (`castle --noise-deg 0 --ahrs-out ...`: the true roll / pitch).
usage: scripts/castle_wrong_table.py OUTDIR [SEEDS...] (default 1-50 but 7)"""
import math
import re
import sys

FRAME = re.compile(r"^frame +(\d+) (located|rejected) +lines +\d+ view +(\d+) inliers +(\d+)/ *(\d+) "
                   r"runner +(\d+) .* err ([\d.]+) m ([\d.]+) deg")
TRACE = re.compile(r"^trace castle (\d+): ")
RUNNER = re.compile(r"runner (\d+) \(view (\d+)\)")
RIVAL = re.compile(r"\| rival ([\d.]+) m (-?[\d.]+) deg")
FROM_TRUTH = re.compile(r"rival from truth ([\d.]+) m")
MOVED = re.compile(r"resection moved ([\d.]+) m ([\d.]+) deg kept \d+ wide \d+ std ([\d.]+)")
RMS = re.compile(r"rms (\S+)\s*$")
FUNNEL = re.compile(r"funnel (\S+) +true lines +(\d+), truth support +(\d+) .*true candidates +(\d+) in +(\d+) "
                    r"views, nearest verified (-?[\d.]+) m (-?[\d.]+) deg")


def frames(path):
    out = {}
    for line in open(path):
        m = FRAME.match(line)
        if m:
            e, d = float(m[7]), float(m[8])
            state = "refused" if m[2] == "rejected" else ("right" if e <= 0.02 and d <= 2.0 else "WRONG")
            out[int(m[1])] = (state, e, d, int(m[3]), int(m[4]), int(m[5]), int(m[6]))
    return out


def traces(path):
    out = {}
    for line in open(path):
        m = TRACE.match(line)
        if m:
            out[int(m[1])] = line
    return out


def funnels(path):
    out, frame = {}, None
    for line in open(path):
        m = FRAME.match(line)
        if m:
            frame = int(m[1])
            continue
        m = FUNNEL.search(line)
        if m and frame is not None:
            out[frame] = (m[1], int(m[3]), float(m[6]), float(m[7]))
    return out


def ahrs(path):
    rows = {}
    for line in open(path).readlines()[1:]:
        f, r, p, y = line.strip().split(",")
        rows[int(f)] = (float(r), float(p), float(y))
    return rows


def tilt_error(draw, truth, frame):
    dr, dp = draw[frame][0] - truth[frame][0], draw[frame][1] - truth[frame][1]
    return dr, dp, math.hypot(dr, dp)


def main():
    d = sys.argv[1]
    seeds = [int(s) for s in sys.argv[2:]] or [s for s in range(1, 51) if s != 7]
    truth = ahrs(f"{d}/ahrs-n0.csv")
    runs = {s: (frames(f"{d}/s{s}.out"), traces(f"{d}/s{s}.err"), funnels(f"{d}/f{s}.out"), ahrs(f"{d}/ahrs{s}.csv"))
            for s in seeds + [7]}
    print("| seed f | error | view, inliers | runner-up (view), share | rival from best / truth | resection moved, std, rms | funnel: stage, truth support, nearest verified | tilt error (roll, pitch) | same frame right: tilt error | draw's rank of 50 | seed 7 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in seeds:
        fr, tr, fu, dr = runs[s]
        for f, (state, e, deg, view, inl, exp, runner) in sorted(fr.items()):
            if state != "WRONG":
                continue
            t = tr.get(f, "")
            rv = RUNNER.search(t)
            rival, rt, mv, rms = RIVAL.search(t), FROM_TRUTH.search(t), MOVED.search(t), RMS.search(t)
            rival_s = f"{rival[1]} m {rival[2]} deg / {rt[1]} m" if rival and rt else "none"
            share = runner / inl
            rms_px = float.fromhex(rms[1]) if rms else float("nan")
            st, sup, nm, nd = fu.get(f, ("-", -1, -1.0, -1.0))
            r_, p_, mag = tilt_error(dr, truth, f)
            right = [tilt_error(runs[o][3], truth, f)[2] for o in seeds + [7] if runs[o][0].get(f, ("",))[0] == "right"]
            right_s = f"{min(right):.2f}-{max(right):.2f} ({len(right)} seeds)" if right else "none right"
            s7 = runs[7][0].get(f, ("-",))[0]
            every = [tilt_error(runs[o][3], truth, f)[2] for o in seeds + [7]]
            rank = 1 + sum(x > mag for x in every)  # 1: the largest tilt error of the draws
            print(f"| s{s} f{f} | {e:.3f} m / {deg:.1f} deg | {view}, {inl}/{exp} | {runner} (view {rv[2] if rv else '-'}), "
                  f"{share:.2f} | {rival_s} | {mv[1]} m {mv[2]} deg, {mv[3]}, {rms_px:.2f} px | {st}, {sup}, {nm:.3f} m {nd:.1f} deg | "
                  f"{r_:+.2f}, {p_:+.2f} ({mag:.2f}) | {right_s} | {rank} | {s7} |")


if __name__ == "__main__":
    main()
