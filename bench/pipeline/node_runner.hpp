#pragma once
// (d) end to end on 2 cores: mapfix-node's pipeline (apps/node: Node with the tracker as its pose
// source, no autopilot link) fed by a camera that hands out the preloaded frames, with its two
// threads (capture, processing; pinned to cores 0 and 1) and with one. Two runs per thread count:
//  - throughput: the camera delivers as fast as the ring takes frames (no drops), fps over the
//    sequence, and the heap allocations of the whole process after the first few frames;
//  - latency: the camera paced at `paced_hz` like a real one, dropping frames that find the ring full
//    (the node's default), frame in (capture time stamp) to pose out (the node's capture-to-done
//    histogram), p50 / p99 / max.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sequences.hpp"

namespace mapfix::bench {

struct NodeRun {
  int threads = 0;
  double paced_hz = 0;        // 0: unpaced (throughput)
  std::uint64_t frames = 0;   // processed
  std::uint64_t poses_out = 0;
  std::uint64_t dropped = 0;  // paced runs: frames that found the ring full (the node's default policy)
  double fps = 0;             // processed frames over the time from the first capture to the last done
  // Frames per second of the processing thread's own CPU time (frames 2..n): the rate the pipeline
  // would reach with that core to itself, whatever else the machine runs.
  double cpu_fps = 0;
  // Where the processing thread's wall time went between its first and last frame (the kernel's
  // /proc/thread-self/schedstat): running, runnable but waiting for a core that another process
  // held, and asleep (waiting for a frame from the capture thread). Shares of that span, in %.
  double running_pct = 0, waiting_for_cpu_pct = 0, asleep_pct = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_max_ms = 0;
  std::size_t steady_allocations = 0;  // operator new calls after the first kWarmupFrames processed frames
  static constexpr std::uint64_t kWarmupFrames = 5;
};

// False with *error when the node cannot be set up.
bool runNode(const Sequence& s, int threads, double paced_hz, NodeRun* out, std::string* error);

}  // namespace mapfix::bench
