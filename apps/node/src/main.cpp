// mapfix-node: the companion-board program between a camera and a PX4 / ArduPilot autopilot.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstring>

#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/sim_camera.hpp"
#include "node.hpp"
#include "node_config.hpp"
#include "pose_source.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop.store(true); }

// Until core/sim's rasterizer is wired in (docs/HAL.md), `--camera sim` draws a moving test
// pattern: it exercises capture, the ring, the link and the health reporting, and has no pose,
// so --gt-out has nothing to write and says so.
class TestPatternRenderer final : public mapfix::hal::FrameRenderer {
 public:
  TestPatternRenderer(int w, int h, std::uint64_t frames) : w_(w), h_(h), frames_(frames) {}
  bool hasTruth() const override { return false; }
  int width() const override { return w_; }
  int height() const override { return h_; }
  std::uint64_t frameCount() const override { return frames_; }
  int render(std::uint64_t index, double, mapfix::ImageU8 out, mapfix::Pose*) override {
    for (int y = 0; y < out.height; ++y) {
      std::uint8_t* row = out.row(y);
      for (int x = 0; x < out.width; ++x) row[x] = std::uint8_t(((x + int(index) * 4) / 32 + y / 32) % 2 ? 200 : 40);
    }
    return 0;
  }

 private:
  int w_, h_;
  std::uint64_t frames_;
};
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
  node::OutputFrames frames;
  if (!node::makeOutputFrames(cfg.mount_rpy_deg, cfg.lever_arm_m, cfg.model_up, &frames)) {
    std::fprintf(stderr, "mapfix-node: model.up '%s' is not supported (use -z or +z)\n", cfg.model_up.c_str());
    return 2;
  }
  std::unique_ptr<hal::CameraSource> camera;
  std::unique_ptr<TestPatternRenderer> pattern;
  if (cfg.camera == "sim") {
    pattern = std::make_unique<TestPatternRenderer>(cfg.capture.width, cfg.capture.height, 0);
    camera = std::make_unique<hal::SimCameraSource>(pattern.get());
    if (!cfg.gt_out.empty()) {
      std::fprintf(stderr, "mapfix-node: --gt-out: the simulator scene is not wired yet (test pattern only), no ground truth\n");
      return 2;
    }
  } else if (const int r = hal::makeCameraSource(cfg.camera, &camera); r < 0) {
    std::fprintf(stderr, "mapfix-node: --camera %s: %s\n", cfg.camera.c_str(), std::strerror(-r));
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;  // no SA_RESTART: poll() and sleeps return early on a signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  node::Node n(cfg, std::move(camera), std::make_unique<node::NoPoseSource>(), &g_stop);
  return n.run();
}
