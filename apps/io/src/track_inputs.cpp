#include "mapfix/io/track_inputs.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::io {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool readFile(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

// Every number in a comma separated list; false on anything that is not a finite number.
bool parseNumberList(const std::string& text, std::vector<double>* out) {
  out->clear();
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return true;
}

// The number after `key` in a YAML/JSON/XML-ish text: `key: 1.5`, `"key": 1.5` or `<key>1.5</key>`.
bool findNumber(const std::string& text, const std::string& key, double* value) {
  for (const std::string& pattern : {"<" + key + ">", "\"" + key + "\"", key + ":", key + " :"}) {
    std::size_t pos = 0;
    while ((pos = text.find(pattern, pos)) != std::string::npos) {
      // A key must start a word: "px" must not match inside "ppx".
      const bool starts_word = pos == 0 || !(std::isalnum(static_cast<unsigned char>(text[pos - 1])) ||
                                             text[pos - 1] == '_');
      std::size_t p = pos + pattern.size();
      pos = p;
      if (!starts_word) continue;
      while (p < text.size() && (text[p] == ' ' || text[p] == ':' || text[p] == '\t' || text[p] == '\n')) ++p;
      char* end = nullptr;
      const double v = std::strtod(text.c_str() + p, &end);
      if (end != text.c_str() + p && std::isfinite(v)) {
        *value = v;
        return true;
      }
    }
  }
  return false;
}

bool hasExtension(const std::string& path, const char* ext) {
  const std::size_t n = std::strlen(ext);
  if (path.size() < n) return false;
  std::string tail = path.substr(path.size() - n);
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return tail == ext;
}

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool isDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// A pattern holds exactly one integer conversion (%d, %04d, %i ...) and no other % but %%.
bool validPattern(const std::string& pattern) {
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < pattern.size() && (std::isdigit(static_cast<unsigned char>(pattern[j])) || pattern[j] == '0'))
      ++j;
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i')) return false;
    ++conversions;
    i = j;
  }
  return conversions == 1;
}

std::string fillPattern(const std::string& pattern, int n) {
  std::vector<char> buf(pattern.size() + 32);
  std::snprintf(buf.data(), buf.size(), pattern.c_str(), n);
  return buf.data();
}

bool listDirectory(const std::string& dir, std::vector<FrameRef>* out, std::string* error) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) {
    *error = dir + ": cannot open directory: " + std::strerror(errno);
    return false;
  }
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (hasExtension(name, ".pgm") || hasExtension(name, ".png")) names.push_back(name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  for (std::size_t i = 0; i < names.size(); ++i) out->push_back(FrameRef{int(i), dir + "/" + names[i]});
  if (out->empty()) *error = dir + ": no .pgm or .png files";
  return !out->empty();
}

}  // namespace

bool parseIntrinsics(const std::string& text, Intrinsics* out, std::string* error) {
  std::vector<double> v;
  if (!parseNumberList(text, &v) || (v.size() != 4 && v.size() != 8 && v.size() != 9)) {
    *error = "--intrinsics wants fx,fy,cx,cy[,k1,k2,p1,p2[,k3]] (numbers), got '" + text + "'";
    return false;
  }
  Intrinsics k;
  k.fx = v[0], k.fy = v[1], k.cx = v[2], k.cy = v[3];
  if (v.size() >= 8) k.distortion = Distortion{v[4], v[5], v.size() == 9 ? v[8] : 0.0, v[6], v[7]};
  if (!(k.fx > 0 && k.fy > 0)) {
    *error = "--intrinsics: focal lengths must be positive, got '" + text + "'";
    return false;
  }
  *out = k;
  return true;
}

bool loadCameraFile(const std::string& path, Intrinsics* out, std::string* error) {
  std::string text;
  if (!readFile(path, &text, error)) return false;
  Intrinsics k;
  const bool visp = findNumber(text, "px", &k.fx) && findNumber(text, "py", &k.fy) &&
                    findNumber(text, "u0", &k.cx) && findNumber(text, "v0", &k.cy);
  if (visp) {
    (void)findNumber(text, "kud", &k.distortion.k1);
  } else if (!(findNumber(text, "fx", &k.fx) && findNumber(text, "fy", &k.fy) &&
               findNumber(text, "cx", &k.cx) && findNumber(text, "cy", &k.cy))) {
    *error = path + ": no camera found (want ViSP <px> <py> <u0> <v0>, or fx, fy, cx, cy keys)";
    return false;
  }
  (void)findNumber(text, "k1", &k.distortion.k1);
  (void)findNumber(text, "k2", &k.distortion.k2);
  (void)findNumber(text, "k3", &k.distortion.k3);
  (void)findNumber(text, "p1", &k.distortion.p1);
  (void)findNumber(text, "p2", &k.distortion.p2);
  double w = 0, h = 0;
  if (findNumber(text, "width", &w) && findNumber(text, "height", &h)) k.width = int(w), k.height = int(h);
  if (!(k.fx > 0 && k.fy > 0)) {
    *error = path + ": focal lengths must be positive";
    return false;
  }
  *out = k;
  return true;
}

bool loadInitPose(const std::string& path, Pose* camera_T_model, std::string* error) {
  std::string text;
  if (!readFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  if (!in.eof()) {
    *error = path + ": not a list of numbers";
    return false;
  }
  const bool pos = hasExtension(path, ".pos");
  if (pos && v.size() == 6) {
    *camera_T_model = Pose::fromTranslationRotationVector({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
  } else if (!pos && (v.size() == 16 || v.size() == 12)) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (std::size_t i = 0; i < v.size(); ++i) m(int(i / 4), int(i % 4)) = v[i];
    if (v.size() == 16 && (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
      *error = path + ": last row of the 4x4 pose is not 0 0 0 1";
      return false;
    }
    camera_T_model->rotation = orthonormalize(m.topLeftCorner<3, 3>());
    camera_T_model->translation = m.topRightCorner<3, 1>();
    if ((camera_T_model->rotation - m.topLeftCorner<3, 3>()).norm() > 1e-4) {
      *error = path + ": the rotation part is not a rotation matrix";
      return false;
    }
  } else {
    *error = path +
             (pos ? ": a .pos file holds 6 numbers (tx ty tz, theta-u)"
                  : ": want 16 numbers (a 4x4 camera_T_model)") +
             ", found " + std::to_string(v.size());
    return false;
  }
  if (!camera_T_model->isFinite()) {
    *error = path + ": pose is not finite";
    return false;
  }
  return true;
}

namespace {

struct CsvRow {
  int line = 0;
  std::vector<double> values;  // empty: the line is not a list of finite numbers
};

// The data rows of a numeric CSV: a header line (containing `frame`), blank and '#' lines skipped.
bool readCsvRows(const std::string& path, std::vector<CsvRow>* rows, std::string* error) {
  std::string text;
  if (!readFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  rows->clear();
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line == "\r" ||
        (line_no == 1 && line.find("frame") != std::string::npos))
      continue;
    CsvRow row;
    row.line = line_no;
    if (!parseNumberList(line, &row.values)) row.values.clear();
    rows->push_back(row);
  }
  return true;
}

std::string where(const std::string& path, const CsvRow& row) {
  return path + ":" + std::to_string(row.line) + ": ";
}

}  // namespace

bool loadAhrsCsv(const std::string& path, std::vector<AhrsSample>* out, std::string* error) {
  std::vector<CsvRow> rows;
  if (!readCsvRows(path, &rows, error)) return false;
  out->clear();
  for (const CsvRow& r : rows) {
    const std::vector<double>& v = r.values;
    if (v.size() < 4) {
      *error = where(path, r) + "want frame,roll_deg,pitch_deg,yaw_deg";
      return false;
    }
    out->push_back(AhrsSample{int(v[0]), RollPitchYaw{v[1] * kDegToRad, v[2] * kDegToRad, v[3] * kDegToRad}});
  }
  return true;
}

IncrementScatter ahrsIncrementScatter(const std::vector<AhrsSample>& samples, int first, int last) {
  IncrementScatter out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const int frame = samples[i].frame;
    if (frame < first || frame > last) {
      out.breakChain();
      continue;
    }
    if (i > 0 && frame != samples[i - 1].frame + 1) out.breakChain();
    out.addAttitude(cameraRLevel(samples[i].rpy_rad).transpose());  // level_R_camera
  }
  return out;
}

bool loadGpsCsv(const std::string& path, std::vector<GpsSample>* out, std::string* error) {
  std::vector<CsvRow> rows;
  if (!readCsvRows(path, &rows, error)) return false;
  out->clear();
  for (const CsvRow& r : rows) {
    const std::vector<double>& v = r.values;
    if (v.size() != 6) {
      *error = where(path, r) + "want frame,north_m,east_m,down_m,sigma_h_m,sigma_v_m (6 numbers)";
      return false;
    }
    if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 1e8) {
      *error = where(path, r) + "the frame must be a whole number >= 0";
      return false;
    }
    if (!(v[4] > 0 && v[5] > 0)) {
      *error = where(path, r) +
               "sigma_h_m and sigma_v_m must be positive (a fix without a sigma cannot be weighed)";
      return false;
    }
    if (!out->empty() && int(v[0]) <= out->back().frame) {
      *error = where(path, r) + "frames must increase (frame " + std::to_string(int(v[0])) + " after " +
               std::to_string(out->back().frame) + ")";
      return false;
    }
    out->push_back(GpsSample{int(v[0]), Eigen::Vector3d(v[1], v[2], v[3]), v[4], v[5]});
  }
  return true;
}

bool listFrames(const std::string& pattern, int first, int last, std::vector<FrameRef>* out,
                std::string* error) {
  out->clear();
  if (isDirectory(pattern)) {
    if (!listDirectory(pattern, out, error)) return false;
    std::vector<FrameRef> kept;
    for (const FrameRef& f : *out) {
      if (f.number >= first && (last < 0 || f.number <= last)) kept.push_back(f);
    }
    *out = kept;
    return !out->empty() || (*error = pattern + ": no frames in the requested range", false);
  }
  if (!validPattern(pattern)) {
    *error = "--frames '" + pattern +
             "' is neither a directory nor a pattern with one integer conversion (e.g. Image_%04d.pgm)";
    return false;
  }
  for (int n = first; last < 0 || n <= last; ++n) {
    const std::string path = fillPattern(pattern, n);
    if (!fileExists(path)) {
      if (last >= 0) {
        *error = path + ": missing frame";
        return false;
      }
      break;
    }
    out->push_back(FrameRef{n, path});
  }
  if (out->empty()) *error = fillPattern(pattern, first) + ": no such file (first frame)";
  return !out->empty();
}

}  // namespace mapfix::io
