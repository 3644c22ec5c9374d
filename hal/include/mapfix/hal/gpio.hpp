#pragma once
// Camera trigger and strobe lines. A trigger pulse per frame (output line), and optionally the
// camera's strobe (exposure) output read as edge events, whose timestamps bracket the exposure.
// Backends: libgpiod 1.6 (Debian bookworm's API) when a chip is configured, a null backend
// otherwise (free-running camera, capture time from the camera driver). Codes: 0 / -errno.
#include <cstdint>
#include <memory>

namespace mapfix::hal {

struct GpioConfig {
  const char* chip = nullptr;  // "gpiochip0", "/dev/gpiochip0", a chip label or number; null = no GPIO
  int trigger_line = -1;       // output offset on the chip, -1 = no trigger
  int strobe_line = -1;        // input offset, -1 = no strobe
  bool trigger_active_low = false;
  std::uint32_t pulse_us = 100;  // trigger pulse width
  const char* consumer = "mapfix";
};

// One exposure seen on the strobe line (CLOCK_MONOTONIC on kernels >= 5.7; see docs/HAL.md).
struct Exposure {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  std::int64_t midNs() const { return start_ns + (end_ns - start_ns) / 2; }
  std::int64_t durationNs() const { return end_ns - start_ns; }
};

class Gpio {
 public:
  virtual ~Gpio() = default;
  // Fires one trigger pulse (blocks for pulse_us); 0 when there is no trigger line.
  virtual int trigger() = 0;
  virtual bool hasStrobe() const = 0;
  // Waits at most timeout_ms for one exposure (rising then falling edge): 1 with *out filled,
  // 0 on timeout, -ENODEV without a strobe line, or -errno.
  virtual int waitExposure(int timeout_ms, Exposure* out) = 0;
  virtual const char* backendName() const = 0;
};

class NullGpio final : public Gpio {
 public:
  int trigger() override { return 0; }
  bool hasStrobe() const override { return false; }
  int waitExposure(int, Exposure*) override { return -kNoDevice; }
  const char* backendName() const override { return "null"; }

 private:
  static constexpr int kNoDevice = 19;  // ENODEV on Linux (static_assert in gpio.cpp)
};

// Checks a configuration without touching hardware: 0 or -EINVAL (lines negative when a chip is
// given and nothing to do, the same line twice, a zero pulse).
int validateGpioConfig(const GpioConfig& config);
// Opens the backend the configuration asks for: the null backend when config.chip is null or
// empty; -ENOTSUP when libgpiod was not built in; -errno from the chip / line requests.
int openGpio(const GpioConfig& config, std::unique_ptr<Gpio>* out);

}  // namespace mapfix::hal
