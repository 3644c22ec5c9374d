#include <errno.h>

#include "mapfix/hal/gpio.hpp"
#include "mapfix_test.hpp"

using namespace mapfix::hal;

TEST_CASE("no chip: the null backend, which triggers nothing and has no strobe") {
  std::unique_ptr<Gpio> g;
  REQUIRE(openGpio(GpioConfig{}, &g) == 0);
  REQUIRE(g != nullptr);
  CHECK(std::string(g->backendName()) == "null");
  CHECK(g->trigger() == 0);
  CHECK(!g->hasStrobe());
  Exposure e;
  CHECK(g->waitExposure(10, &e) == -ENODEV);
  GpioConfig empty;
  empty.chip = "";
  REQUIRE(openGpio(empty, &g) == 0);
  CHECK(std::string(g->backendName()) == "null");
}

TEST_CASE("argument errors are -EINVAL before any hardware is touched") {
  GpioConfig c;
  c.chip = "gpiochip0";
  CHECK(validateGpioConfig(c) == -EINVAL);  // a chip but no line
  c.trigger_line = 3;
  c.strobe_line = 3;
  CHECK(validateGpioConfig(c) == -EINVAL);  // same line twice
  c.strobe_line = 4;
  c.pulse_us = 0;
  CHECK(validateGpioConfig(c) == -EINVAL);
  c.pulse_us = 100;
  CHECK(validateGpioConfig(c) == 0);
  std::unique_ptr<Gpio> g;
  c.pulse_us = 0;
  CHECK(openGpio(c, &g) == -EINVAL);
  CHECK(g == nullptr);
}

TEST_CASE("a chip that does not exist gives a clear -errno, not a crash") {
  GpioConfig c;
  c.chip = "/dev/gpiochip-mapfix-does-not-exist";
  c.trigger_line = 1;
  std::unique_ptr<Gpio> g;
  const int r = openGpio(c, &g);
#if MAPFIX_HAVE_GPIOD
  CHECK(r == -ENOENT);
#else
  CHECK(r == -ENOTSUP);
#endif
  CHECK(g == nullptr);
  c.chip = "gpiochip-by-label-mapfix-none";
  CHECK(openGpio(c, &g) < 0);
}
