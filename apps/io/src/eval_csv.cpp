// Reading mapfix-track's poses CSV and ground-truth CSVs for mapfix-eval (eval.hpp).
#include <Eigen/LU>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "mapfix/io/eval.hpp"

namespace mapfix::io {

namespace {

const char* const kPoseColumns[12] = {"r11", "r12", "r13", "tx",  "r21", "r22",
                                      "r23", "ty",  "r31", "r32", "r33", "tz"};

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string where(const std::string& name, int line) { return name + ":" + std::to_string(line) + ": "; }

bool parseInt(const std::string& s, std::int64_t* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = static_cast<std::int64_t>(v);
  return true;
}

// Empty fields are NaN (a lost frame may leave its pose blank); anything else must be a number.
bool parseDouble(const std::string& s, double* out) {
  if (s.empty()) {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return *end == '\0';
}

struct Table {
  std::map<std::string, std::size_t> column;  // header name -> index
  std::size_t width = 0;
};

// Calls `row(fields, line)` for each data line; the first non-blank, non-# line is the header.
bool forEachRow(const std::string& text, const std::string& name, const std::vector<std::string>& required,
                const std::function<bool(const std::vector<std::string>&, const Table&, int)>& row,
                std::string* error) {
  std::stringstream ss(text);
  std::string raw;
  Table table;
  bool have_header = false;
  for (int line = 1; std::getline(ss, raw); ++line) {
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> fields = splitFields(t);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) table.column[fields[i]] = i;
      table.width = fields.size();
      for (const std::string& col : required) {
        if (table.column.count(col) == 0) {
          *error = where(name, line) + "header has no column '" + col + "' (header: " + t + ")";
          return false;
        }
      }
      have_header = true;
      continue;
    }
    if (fields.size() != table.width) {
      *error = where(name, line) + "expected " + std::to_string(table.width) +
               " fields as in the header, found " + std::to_string(fields.size());
      return false;
    }
    if (!row(fields, table, line)) return false;
  }
  if (!have_header) *error = name + ":1: empty file (no header line)";
  return have_header;
}

bool readPose(const std::vector<std::string>& f, const Table& table, const std::string& name, int line,
              Pose* pose, std::string* error) {
  double v[12];
  for (int i = 0; i < 12; ++i) {
    if (!parseDouble(f[table.column.at(kPoseColumns[i])], &v[i])) {
      *error = where(name, line) + "column " + kPoseColumns[i] + " is not a number: '" +
               f[table.column.at(kPoseColumns[i])] + "'";
      return false;
    }
  }
  for (int r = 0; r < 3; ++r) {
    pose->rotation.row(r) << v[4 * r], v[4 * r + 1], v[4 * r + 2];
    pose->translation(r) = v[4 * r + 3];
  }
  if (!pose->isFinite()) return true;
  // Printed rotations carry ~6 digits; anything further off is not a rotation.
  const double off =
      (pose->rotation.transpose() * pose->rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-3 || pose->rotation.determinant() < 0.0) {
    *error = where(name, line) + "r11..r33 is not a rotation (|R^T R - I| = " + std::to_string(off) +
             ", det = " + std::to_string(pose->rotation.determinant()) + ")";
    return false;
  }
  return true;
}

bool readFrame(const std::vector<std::string>& f, const Table& table, const std::string& name, int line,
               std::map<std::int64_t, int>* seen, std::int64_t* frame, std::string* error) {
  const std::string& s = f[table.column.at("frame")];
  if (!parseInt(s, frame)) {
    *error = where(name, line) + "frame is not an integer: '" + s + "'";
    return false;
  }
  const auto inserted = seen->emplace(*frame, line);
  if (!inserted.second) {
    *error = where(name, line) + "frame " + s + " appears twice (first on line " +
             std::to_string(inserted.first->second) + ")";
    return false;
  }
  return true;
}

std::vector<std::string> withPoseColumns(std::vector<std::string> cols) {
  cols.insert(cols.end(), std::begin(kPoseColumns), std::end(kPoseColumns));
  return cols;
}

bool validStatus(const std::string& s) {
  return s == "tracked" || s == "predicted" || s == "lost" || s == "init";
}

bool readFile(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

}  // namespace

bool parsePosesCsv(const std::string& text, const std::string& name, std::vector<PoseRow>* rows,
                   std::string* error) {
  rows->clear();
  std::map<std::int64_t, int> seen;
  auto row = [&](const std::vector<std::string>& f, const Table& table, int line) {
    PoseRow r;
    r.line = line;
    if (!readFrame(f, table, name, line, &seen, &r.frame, error)) return false;
    r.status = f[table.column.at("status")];
    if (!validStatus(r.status)) {
      *error = where(name, line) + "status '" + r.status + "' is not one of tracked, predicted, lost, init";
      return false;
    }
    if (!readPose(f, table, name, line, &r.camera_T_model, error)) return false;
    const auto ms = table.column.find("track_ms");
    if (ms != table.column.end() && !f[ms->second].empty()) {
      if (!parseDouble(f[ms->second], &r.track_ms) || !(r.track_ms >= 0.0)) {
        *error = where(name, line) + "track_ms is not a non-negative number: '" + f[ms->second] + "'";
        return false;
      }
    }
    rows->push_back(r);
    return true;
  };
  return forEachRow(text, name, withPoseColumns({"frame", "status"}), row, error);
}

bool parseTruthCsv(const std::string& text, const std::string& name, std::vector<TruthRow>* rows,
                   std::string* error) {
  rows->clear();
  std::map<std::int64_t, int> seen;
  auto row = [&](const std::vector<std::string>& f, const Table& table, int line) {
    TruthRow r;
    r.line = line;
    if (!readFrame(f, table, name, line, &seen, &r.frame, error)) return false;
    if (!readPose(f, table, name, line, &r.camera_T_model, error)) return false;
    if (!r.camera_T_model.isFinite()) {
      *error = where(name, line) + "ground truth pose is empty or not finite";
      return false;
    }
    rows->push_back(r);
    return true;
  };
  return forEachRow(text, name, withPoseColumns({"frame"}), row, error);
}

bool readPosesCsv(const std::string& path, std::vector<PoseRow>* rows, std::string* error) {
  std::string text;
  return readFile(path, &text, error) && parsePosesCsv(text, path, rows, error);
}

bool readTruthCsv(const std::string& path, std::vector<TruthRow>* rows, std::string* error) {
  std::string text;
  return readFile(path, &text, error) && parseTruthCsv(text, path, rows, error);
}

}  // namespace mapfix::io
