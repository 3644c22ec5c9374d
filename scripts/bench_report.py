#!/usr/bin/env python3
"""Render the bench JSON reports (build/bench/results/*.json, convention in bench/common/include/
mapfix/bench/report.hpp) into docs/BENCHMARKS.md: the machine, the targets of issue 9 met or not,
one markdown table per result group, and the 200 fps / Cortex-A72 arithmetic from the measured
figures. Standard library only."""
import argparse
import glob
import json
import os
import platform
import subprocess


def fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if unit == "count" or (isinstance(v, (int, float)) and float(v).is_integer() and abs(v) >= 100):
        return "%d" % round(v)
    a = abs(v)
    if a >= 100:
        return "%.0f" % v
    if a >= 10:
        return "%.1f" % v
    if a >= 1:
        return "%.2f" % v
    return "%.3f" % v


def central(r):
    return r.get("median", r.get("value"))


def load(results_dir):
    reports = []
    for txt in sorted(glob.glob(os.path.join(results_dir, "*.txt"))):
        if not os.path.exists(txt[:-4] + ".json"):
            reports.append({"bench": os.path.basename(txt)[:-4], "results": [],
                            "error": "it wrote no JSON report (it may not take --json yet); its output is in %s" % txt})
    for path in sorted(glob.glob(os.path.join(results_dir, "*.json"))):
        try:
            with open(path) as f:
                reports.append(json.load(f))
        except (OSError, ValueError) as e:
            reports.append({"bench": os.path.basename(path), "error": str(e), "results": []})
    return reports


def machine_section(reports, args):
    m = next((r["machine"] for r in reports if "machine" in r), {})
    cc = m.get("compiler", "?")
    lines = [
        "## Machine", "",
        "| | |", "|---|---|",
        "| CPU | %s |" % m.get("cpu", "?"),
        "| cores | %s (%s) |" % (m.get("cores", "?"), m.get("arch", platform.machine())),
        "| load average at start (1, 5, 15 min) | %s |" % args.load_start,
        "| load average at the end | %s |" % args.load_end,
        "| compiler | %s, %s |" % (cc, m.get("build_type", "?")),
        "| kernel | %s |" % platform.release(),
        "| started | %s |" % args.started,
        "",
        "The machine is shared (2 cores, up to seven people compiling): absolute times vary with the load;",
        "every comparison is a ratio of two methods measured in the same process, interleaved, which the",
        "load hits alike. Per-row load averages are in each bench's JSON (`machine.loadavg`).", "",
    ]
    return lines


def by_name(reports):
    out = {}
    for rep in reports:
        for r in rep.get("results", []):
            out[(rep["bench"], r["name"])] = r
    return out


def targets_section(reports):
    lines = ["## Targets of issue 9", "",
             "| bench | target | row | measured | met |", "|---|---|---|---|---|"]
    n = 0
    for rep in reports:
        for r in rep.get("results", []):
            if "target" not in r:
                continue
            n += 1
            of = r["target"].split(" ")[0]
            measured = r.get("ratio") if of == "ratio" else r.get(of, central(r))
            unit = "" if of == "ratio" else r.get("unit", "")
            lines.append("| %s | %s | %s | %s %s | **%s** |" % (
                rep["bench"], r["target"], r.get("method", r["name"]) + " (" + r.get("group", "") + ")",
                fmt(measured, unit), "" if of == "ratio" else unit, "met" if r.get("met") else "NOT met"))
    if n == 0:
        lines.append("| - | no bench reported a target | | | |")
    return lines + [""]


def table(rows, methods):
    lines = ["| method | unit | n | median | p99 | max | ratio | to | target |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        u = r.get("unit", "")
        if "median" in r:
            stats = [str(r.get("n", "")), fmt(r["median"], u), fmt(r.get("p99"), u), fmt(r.get("max"), u)]
        else:
            stats = ["", fmt(r.get("value"), u), "", ""]
        ratio = fmt(r["ratio"]) if "ratio" in r else ""
        to = methods.get(r.get("ratio_to", ""), r.get("ratio_to", ""))
        target = ""
        if "target" in r:
            target = "%s: **%s**" % (r["target"], "met" if r.get("met") else "not met")
        lines.append("| %s | %s | %s | %s | %s | %s |" % (
            r.get("method", r["name"]), u, " | ".join(stats), ratio, to, target))
    return lines


def bench_sections(reports):
    lines = []
    for rep in reports:
        lines += ["## %s" % rep["bench"], ""]
        if "error" in rep:
            lines += ["Could not read its report: %s" % rep["error"], ""]
            continue
        lines += ["`%s`" % rep.get("command", "?"), ""]
        if "qemu" in rep["bench"]:
            lines += ["Run under qemu-aarch64 (user-mode emulation of the aarch64 cross build, no ViSP, no node): a "
                      "**functional check** (it tracks, it allocates nothing in track()); its times mean nothing.", ""]
        methods = {r["name"]: r.get("method", r["name"]) for r in rep["results"]}
        groups = []
        for r in rep["results"]:
            g = r.get("group", "")
            if g not in groups:
                groups.append(g)
        for g in groups:
            lines += ["**%s**" % g, ""] + table([r for r in rep["results"] if r.get("group", "") == g], methods) + [""]
        for note in rep.get("notes", []):
            lines.append("- " + note)
        lines.append("")
    return lines


def cpu_mhz():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("cpu MHz"):
                    return float(line.split(":")[1])
    except (OSError, ValueError):
        pass
    return None


# Cortex-A72 planning factor: time on one A72 core at 1.5 GHz (Raspberry Pi 4 class) over time on one
# core of this machine = (this clock / 1.5 GHz) x A72_PER_CLOCK. Assumed, not measured: A72 retires
# roughly half of what a recent x86 core does per clock on integer and branchy code (published
# SPECint-per-GHz comparisons), and our x86 build uses AVX2 clones of two image kernels that the
# A72 runs with 128-bit NEON at best and has smaller caches: 2 x 1.25 = 2.5 per clock. The clock
# ratio is taken as at least 1.5 (a VM's "cpu MHz" is often the base, not the boost clock).
A72_PER_CLOCK = 2.5
A72_MHZ = 1500.0


def a72_section(reports):
    res = by_name(reports)
    seqs = []
    for (bench, name), r in res.items():
        if bench == "pipeline" and name.endswith("/track_cpu"):
            seqs.append((name.split("/")[0], r))
    mhz = cpu_mhz()
    clock = max(1.5, (mhz or 0.0) / A72_MHZ)
    factor = clock * A72_PER_CLOCK
    high = factor * 1.6
    lines = ["## 200 fps here, 30 Hz on a 2-core Cortex-A72: the arithmetic", "",
             "Tracking is one thread (the node's second core captures and publishes); a frame's cost is "
             "one `Tracker::track()` call, so per-core time sets the frame rate. Measured here "
             "(thread CPU time, pipeline bench, frames preloaded); the A72 columns multiply by an "
             "**assumed** factor of %.1f = %.2f for the clock (1.5 GHz against this core's %s, taken as at "
             "least 1.5x because a VM reports its base clock) x %.1f for work per clock (A72 is a 3-wide core; "
             "published SPECint-per-GHz figures put it near half of a recent x86 core; x1.25 for AVX2 against "
             "128-bit NEON and smaller caches). A pessimistic column uses %.1f. It is a planning figure, not a "
             "measurement: the qemu run checks that the aarch64 build works, and its times mean nothing." % (
                 factor, clock, "%.0f MHz" % mhz if mhz else "unknown clock", A72_PER_CLOCK, high), "",
             "| sequence | x86 median ms | x86 p99 ms | x86 fps at the median | A72 median ms (x%.1f) | A72 fps | "
             "A72 fps (x%.1f) | margin over 30 Hz (x%.1f) |" % (factor, high, factor),
             "|---|---|---|---|---|---|---|---|"]
    for seq, r in sorted(seqs):
        med, p99 = r["median"], r["p99"]
        if med <= 0:
            continue
        a72 = med * factor
        lines.append("| %s | %s | %s | %.0f | %s | %.0f | %.0f | %.1fx |" % (
            seq, fmt(med), fmt(p99), 1000.0 / med, fmt(a72), 1000.0 / a72, 1000.0 / (med * high),
            (1000.0 / a72) / 30.0))
    if not seqs:
        lines.append("| - | the pipeline bench did not report | | | | | | |")
    lines += ["", "The issue's 200 fps on x86 is this arithmetic run backwards: 5 ms per frame here, times %.1f, "
              "is %.0f ms on the A72, %.0f fps against 30 Hz, with the second core free for capture and MAVLink "
              "(times %.1f: %.0f ms, %.0f fps). A p99 above %.1f ms here means the A72 would miss some 30 Hz "
              "deadlines; PX4 then fuses the late pose with its delay (EKF2_EV_DELAY) or skips it." % (
                  factor, 5 * factor, 1000 / (5 * factor), high, 5 * high, 1000 / (5 * high), 33.3 / factor), ""]
    return lines


METHOD = """## How the numbers are taken

- **Clocks.** Per-call times are thread CPU time (`CLOCK_THREAD_CPUTIME_ID`) unless a row says wall:
  on a shared machine a preempted call keeps its CPU time, so medians and ratios survive other
  people's compiles; wall rows show what the load did. Node throughput is wall time (frames from the
  first capture to the last pose), plus the processing thread's CPU time as the load-free figure.
- **Same run.** Every ratio compares two methods in one process on the same frames, interleaved
  (call by call or frame by frame), never against a figure from another day.
- **pipeline** (`bench/pipeline`): frames preloaded. (a) *Stage breakdown*: every stage of
  `Tracker::track()` timed once per frame by calling the core component the tracker calls, with the
  tracker's configuration, on the inputs the tracker has at that frame (its filter's prediction, its
  visible lines, its segments); the tracker has no timing hook and core has no clock. track() runs
  matching and P2L three to six times (shrinking distances, a retry from the prediction), so the
  stages do not add up to track(). Blur and Sobel are fused with NMS in row bands (IMAGE_PIPELINE.md),
  so "blur + gradients" is the detector with both thresholds at the largest possible gradient (no
  edge survives, no hysteresis runs). P2P and the fusion update run only on frames where the P2L from
  the prediction converged. (b) *End to end*: `Tracker::track()` per frame over `--reps` passes,
  ViSP 3.5's `vpMbGenericTracker` (edge, the data set's own XML settings) called on the same frame right
  after ours. (c) *Heap*: `operator new` counted around every `track()` (apps/track/alloc_count.cpp,
  reused); peak RSS by `getrusage`. (d) *Node*: apps/node's `Node` with the tracker as its pose
  source and no autopilot link, fed by a camera that hands out the preloaded frames; 1 thread
  (capture and processing in one loop) and 2 threads (pinned to cores 0 and 1, SPSC ring, no
  drops); unpaced for throughput, paced at 30 Hz for latency (dropping frames that find the ring full, the node default; capture time stamp to pose out, the
  node's own histogram); heap allocations of the whole process after the first 5 frames. Where the
  processing thread's wall time went in the throughput runs (first to last frame) comes from the
  kernel's `/proc/thread-self/schedstat`: running, runnable but waiting for a core that another
  process held, and asleep (waiting for the capture thread's next frame: the hand-off).
- **line_features**: our complete extraction against `cv::Canny` alone (same thresholds), FLD and
  LSD, one thread, medians of interleaved runs; **visp_baseline**: every `vpMbGenericTracker::track()`
  call on Castle-simu and mbt/cube, edge and edge+KLT, frames read from disk outside the timing;
  **resection**, **visible_lines**: see their own notes below.
"""


LIMITS = """## Limits of these measurements

- The stage breakdown times each stage once on the tracker's inputs, outside `track()` (no timing
  hook in core/track); the end-to-end rows are `track()` itself.
- The node's 2-thread wall-clock throughput depends on two free cores: both threads are pinned
  (cores 0 and 1), so on this shared machine, with a load average near 10 on 2 cores, a pinned thread
  waits for its core and the 2-thread run can be slower than the 1-thread one. The rows "waiting
  for a core" measure it: the share of the processing thread's wall time it was runnable while
  another process held its core. On an idle board that share is ~0 and the wall rate approaches the
  processing thread's CPU-time rate, minus the "asleep" share (the hand-off between the threads).
- ViSP's edge+KLT mode is timed in `visp_baseline` only (all frames, every call), not interleaved
  with ours; the same-run ratio is against the edge tracker, as issue 9's target asks.
- In the node runs the tracker's filter sees the bench camera's capture times (frames back to back in
  the throughput runs), not the 30 Hz of the tracker-only rows, so its predictions differ a little.
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--results", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--load-start", default="?")
    ap.add_argument("--load-end", default="?")
    ap.add_argument("--started", default="?")
    ap.add_argument("--command", default="scripts/bench.sh")
    ap.add_argument("--extra", action="append", default=[], help="markdown file appended at the end")
    args = ap.parse_args()
    reports = load(args.results)
    lines = ["# Benchmarks", "",
             "Generated by `%s` (scripts/bench_report.py from the JSON files in `%s`); do not edit by hand: "
             "run the command again. Each bench's own table is also in `%s/<bench>.txt`." % (
                 args.command, args.results, args.results), ""]
    lines += machine_section(reports, args)
    lines += targets_section(reports)
    lines += METHOD.splitlines() + [""]
    lines += a72_section(reports)
    lines += bench_sections(reports)
    lines += LIMITS.splitlines() + [""]
    for path in args.extra:
        with open(path) as f:
            lines += f.read().splitlines() + [""]
    with open(args.out, "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")


if __name__ == "__main__":
    main()
