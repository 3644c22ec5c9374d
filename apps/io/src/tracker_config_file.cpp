#include "mapfix/io/tracker_config_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>

#include "mapfix/track/tracker_config.hpp"

namespace mapfix::io {
namespace {

const char* const kLossNames[] = {"none", "huber", "tukey"};
const char* const kLocatePrefix = "locate.";

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

bool parseValue(const TrackerConfigKey& key, const std::string& text, double* value) {
  if (key.kind == ConfigValueKind::kBool) {
    if (text == "true" || text == "on" || text == "yes" || text == "1") *value = 1;
    else if (text == "false" || text == "off" || text == "no" || text == "0") *value = 0;
    else return false;
    return true;
  }
  if (key.kind == ConfigValueKind::kLoss) {
    for (int i = 0; i < 3; ++i) {
      if (text == kLossNames[i]) *value = i;
    }
    return text == "none" || text == "huber" || text == "tukey";
  }
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && end != text.c_str() && *end == '\0' && errno == 0;
}

std::string expected(const TrackerConfigKey& key) {
  char buf[160];
  switch (key.kind) {
    case ConfigValueKind::kBool: return "true or false";
    case ConfigValueKind::kLoss: return "none, huber or tukey";
    case ConfigValueKind::kReal:
      std::snprintf(buf, sizeof buf, "a number in [%g, %g]", key.min, key.max);
      break;
    default: std::snprintf(buf, sizeof buf, "a whole number in [%.0f, %.0f]", key.min, key.max); break;
  }
  return buf;
}

std::string formatValue(const TrackerConfigKey& key, double v) {
  if (key.kind == ConfigValueKind::kBool) return v != 0 ? "true" : "false";
  if (key.kind == ConfigValueKind::kLoss) return kLossNames[int(v)];
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A `locate.KEY = number` line of mapfix-track's file: the automatic start's localizer (auto_start.hpp).
bool setLocateKey(const std::string& name, const std::string& text, AutoStartOptions* locate,
                  std::string* error) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno != 0)
    return *error = name + ": bad value '" + text + "', want a number", false;
  std::string why;
  if (!setAutoStartOption(name.substr(std::string(kLocatePrefix).size()), value, locate, &why))
    return *error = kLocatePrefix + why, false;
  return true;
}

}  // namespace

bool loadTrackerConfig(const std::string& path, TrackerConfig* config, std::string* error) {
  return loadTrackerConfig(path, config, nullptr, error);
}

bool loadTrackerConfig(const std::string& path, TrackerConfig* config, AutoStartOptions* locate,
                       std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::set<std::string> seen;
  std::string raw;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string where = path + ":" + std::to_string(line) + ": ";
    const std::string text = trim(raw.substr(0, raw.find('#')));
    if (text.empty()) continue;
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos) {
      *error = where + "want `key = value`, got '" + text + "'";
      return false;
    }
    const std::string name = trim(text.substr(0, eq)), value_text = trim(text.substr(eq + 1));
    if (locate != nullptr && name.rfind(kLocatePrefix, 0) == 0) {
      if (!seen.insert(name).second) return *error = where + "'" + name + "' is given twice", false;
      if (!setLocateKey(name, value_text, locate, error)) return *error = where + *error, false;
      continue;
    }
    const TrackerConfigKey* key = findTrackerConfigKey(name.c_str());
    if (key == nullptr) {
      *error = where + "unknown key '" + name + "' (mapfix-track --config-keys lists them)";
      return false;
    }
    if (!seen.insert(name).second) {
      *error = where + "'" + name + "' is given twice";
      return false;
    }
    double value = 0;
    if (!parseValue(*key, value_text, &value) || !ok(setTrackerConfigValue(config, *key, value))) {
      *error = where + name + ": bad value '" + value_text + "', want " + expected(*key);
      return false;
    }
  }
  const char* which = nullptr;
  if (!ok(validateTrackerConfig(*config, &which))) {
    *error = path + ": " + which + " is inconsistent with the other settings (docs/TRACKER.md)";
    return false;
  }
  return true;
}

std::string describeTrackerConfig(const TrackerConfig& defaults) {
  std::string out;
  for (const TrackerConfigKey& key : trackerConfigKeys()) {
    out += std::string(key.name) + " = " + formatValue(key, trackerConfigValue(defaults, key)) + "  # " +
           key.help + "; " + expected(key) + "\n";
  }
  return out;
}

}  // namespace mapfix::io
