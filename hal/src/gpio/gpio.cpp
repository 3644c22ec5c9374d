// GPIO: configuration checks, the factory, and the libgpiod 1.6 backend (compiled only when
// CMake found libgpiod; MAPFIX_HAVE_GPIOD).
#include "mapfix/hal/gpio.hpp"

#include <errno.h>
#include <time.h>

#if MAPFIX_HAVE_GPIOD
#include <gpiod.h>
#endif

namespace mapfix::hal {

static_assert(ENODEV == 19, "NullGpio hard-codes ENODEV");

int validateGpioConfig(const GpioConfig& c) {
  if (c.chip == nullptr || c.chip[0] == '\0') return 0;  // null backend: nothing to check
  if (c.trigger_line < 0 && c.strobe_line < 0) return -EINVAL;
  if (c.trigger_line >= 0 && c.trigger_line == c.strobe_line) return -EINVAL;
  if (c.trigger_line >= 0 && (c.pulse_us == 0 || c.pulse_us > 1000000)) return -EINVAL;
  return 0;
}

#if MAPFIX_HAVE_GPIOD
namespace {

std::int64_t toNs(const timespec& ts) { return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec; }

class GpiodGpio final : public Gpio {
 public:
  ~GpiodGpio() override {
    if (trigger_) gpiod_line_release(trigger_);
    if (strobe_) gpiod_line_release(strobe_);
    if (chip_) gpiod_chip_close(chip_);
  }

  int open(const GpioConfig& c) {
    config_ = c;
    chip_ = gpiod_chip_open_lookup(c.chip);
    if (chip_ == nullptr) return errno ? -errno : -ENOENT;
    if (c.trigger_line >= 0) {
      trigger_ = gpiod_chip_get_line(chip_, static_cast<unsigned>(c.trigger_line));
      if (trigger_ == nullptr) return -errno;
      const int flags = c.trigger_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
      if (gpiod_line_request_output_flags(trigger_, c.consumer, flags, 0) < 0) return failLine(&trigger_);
    }
    if (c.strobe_line >= 0) {
      strobe_ = gpiod_chip_get_line(chip_, static_cast<unsigned>(c.strobe_line));
      if (strobe_ == nullptr) return -errno;
      if (gpiod_line_request_both_edges_events(strobe_, c.consumer) < 0) return failLine(&strobe_);
    }
    return 0;
  }

  int trigger() override {
    if (trigger_ == nullptr) return 0;
    if (gpiod_line_set_value(trigger_, 1) < 0) return -errno;
    timespec pulse{0, static_cast<long>(config_.pulse_us) * 1000};  // NOLINT: timespec's type
    nanosleep(&pulse, nullptr);
    if (gpiod_line_set_value(trigger_, 0) < 0) return -errno;
    return 0;
  }

  bool hasStrobe() const override { return strobe_ != nullptr; }

  // A rising edge starts an exposure, the next falling edge ends it; a falling edge first (we
  // started mid-exposure) is skipped.
  int waitExposure(int timeout_ms, Exposure* out) override {
    if (strobe_ == nullptr) return -ENODEV;
    bool started = false;
    for (;;) {
      const timespec to{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1000000};  // NOLINT
      const int w = gpiod_line_event_wait(strobe_, &to);
      if (w < 0) return -errno;
      if (w == 0) return 0;
      gpiod_line_event ev{};
      if (gpiod_line_event_read(strobe_, &ev) < 0) return -errno;
      if (ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE) {
        out->start_ns = toNs(ev.ts);
        started = true;
      } else if (started) {
        out->end_ns = toNs(ev.ts);
        return 1;
      }
    }
  }

  const char* backendName() const override { return "libgpiod"; }

 private:
  int failLine(gpiod_line** line) {
    const int e = errno ? -errno : -EIO;
    *line = nullptr;  // never requested: must not be released
    return e;
  }
  GpioConfig config_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* trigger_ = nullptr;
  gpiod_line* strobe_ = nullptr;
};

}  // namespace
#endif

int openGpio(const GpioConfig& config, std::unique_ptr<Gpio>* out) {
  if (const int r = validateGpioConfig(config); r < 0) return r;
  if (config.chip == nullptr || config.chip[0] == '\0') {
    *out = std::make_unique<NullGpio>();
    return 0;
  }
#if MAPFIX_HAVE_GPIOD
  auto g = std::make_unique<GpiodGpio>();
  errno = 0;
  if (const int r = g->open(config); r < 0) return r;
  *out = std::move(g);
  return 0;
#else
  return -ENOTSUP;
#endif
}

}  // namespace mapfix::hal
