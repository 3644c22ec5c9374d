// mapfix-node: the companion-board program between a camera and a PX4 / ArduPilot autopilot.
#include <signal.h>

#include <atomic>
#include <cstdio>

#include "node.hpp"
#include "node_config.hpp"
#include "node_setup.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace mapfix;
  node::NodeConfig cfg;
  std::string error;
  bool help = false;
  if (!node::parseCommandLine(argc, argv, &cfg, &error, &help)) {
    if (help) return std::fputs(node::usage(), stdout), 0;
    std::fprintf(stderr, "mapfix-node: %s\n%s", error.c_str(), node::usage());
    return 2;
  }
  node::NodeParts parts;
  if (!node::makeNodeParts(cfg, &parts, &error)) {
    std::fprintf(stderr, "mapfix-node: %s\n", error.c_str());
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;  // no SA_RESTART: poll() and sleeps return early on a signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  node::Node n(cfg, std::move(parts.camera), std::move(parts.poses), parts.frames, &g_stop);
  return n.run();
}
