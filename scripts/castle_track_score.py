#!/usr/bin/env python3
"""A mapfix-track CSV of Castle-simu frames scored against the truth: frames tracked, and of them
those off by more than 2 cm or 2 deg (docs/TRACKER.md "Automatic start"). One line:
`tracked N off M started F first_off W` (F: the first tracked frame, 0 when none; W 1 when that
frame is off: the run started on a wrong pose).
usage: scripts/castle_track_score.py TRACK.csv [GT.csv]"""
import csv, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from castle_locate_score import errors, read_truth  # noqa: E402
truth = read_truth(sys.argv[2] if len(sys.argv) > 2 else 'tests/data/castle_simu/gt.csv')
tracked = off = first = first_off = 0
with open(sys.argv[1]) as f:
    rd = csv.reader(f); next(rd)
    for r in rd:
        if r[1] != 'tracked': continue
        tracked += 1
        e_pos, e_rot = errors(r, truth)
        is_off = e_pos > 0.02 or e_rot > 2.0
        if not first:
            first, first_off = int(r[0]), int(is_off)
        off += is_off
print(f'tracked {tracked} off {off} started {first} first_off {first_off}')
