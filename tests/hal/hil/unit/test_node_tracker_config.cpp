// pose.tracker_config / --tracker-config: the node's tracker reads the same --config files as
// mapfix-track (a map that is not an exact CAD model needs map.sigma_m), with clear errors.
#include <cstdio>
#include <string>
#include <vector>

#include "mapfix_test.hpp"
#include "node_config.hpp"
#include "node_setup.hpp"
#include "temp_file.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {
std::string writeTemp(const std::string& text) { return test::writeTempFile(text); }

bool parse(std::vector<std::string> args, NodeConfig* cfg, std::string* error) {
  args.insert(args.begin(), "mapfix-node");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(&a[0]);
  bool help = false;
  return parseCommandLine(int(argv.size()), argv.data(), cfg, error, &help);
}
}  // namespace

TEST_CASE("pose.tracker_config: the JSON key and --tracker-config name the file, the command line wins") {
  const std::string json = writeTemp("{ \"pose\": { \"tracker_config\": \"/from/json.cfg\" } }");
  NodeConfig cfg;
  std::string error;
  REQUIRE_MESSAGE(parse({"--config", json}, &cfg, &error), error);
  CHECK(cfg.tracker_config_file == "/from/json.cfg");
  NodeConfig cli;
  REQUIRE_MESSAGE(parse({"--config", json, "--tracker-config", "/from/cli.cfg"}, &cli, &error), error);
  CHECK(cli.tracker_config_file == "/from/cli.cfg");
}

TEST_CASE("pose.tracker_config: the tracker runs with the file's keys; bad files are refused with the reason") {
  NodeConfig cfg;  // the embedded default: simulator camera, corridor, tracker
  cfg.uart.clear();
  std::string error;
  SUBCASE("applied") {
    cfg.tracker_config_file = writeTemp("map.sigma_m = 0.05\nklt.enabled = false\n");
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
    const auto* source = dynamic_cast<const TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    CHECK(source->trackerConfig().map_sigma_m == doctest::Approx(0.05));
    CHECK(!source->trackerConfig().texture.enabled);
  }
  SUBCASE("defaults without a file") {
    NodeParts parts;
    REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
    const auto* source = dynamic_cast<const TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source != nullptr);
    CHECK(source->trackerConfig().map_sigma_m == 0.0);
  }
  SUBCASE("missing file") {
    cfg.tracker_config_file = "/nonexistent/tracker.cfg";
    NodeParts parts;
    CHECK(!makeNodeParts(cfg, &parts, &error));
    CHECK(error.find("pose.tracker_config /nonexistent/tracker.cfg: cannot open") != std::string::npos);
  }
  SUBCASE("unknown key, bad value") {
    cfg.tracker_config_file = writeTemp("map.sigma_m = 0.05\nno.such = 1\n");
    NodeParts parts;
    CHECK(!makeNodeParts(cfg, &parts, &error));
    CHECK(error.find(":2: unknown key 'no.such'") != std::string::npos);
    cfg.tracker_config_file = writeTemp("map.sigma_m = -3\n");
    NodeParts again;
    CHECK(!makeNodeParts(cfg, &again, &error));
    CHECK(error.find("map.sigma_m: bad value '-3'") != std::string::npos);
  }
}
