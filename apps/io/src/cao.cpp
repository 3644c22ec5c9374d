#include "mapfix/io/cao.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::io {

namespace {

constexpr std::uint64_t kMaxCount = 10000000;  // per section; far above any real model
constexpr int kMaxIncludeDepth = 32;

struct Line {
  int number;
  std::string text;  // without the comment
  std::vector<std::string> tokens;
};

std::vector<Line> splitLines(const std::string& text) {
  std::vector<Line> lines;
  std::size_t start = 0;
  int number = 1;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string body = text.substr(start, end - start);
    const std::size_t hash = body.find('#');
    if (hash != std::string::npos) body.resize(hash);
    Line line{number++, body, {}};
    std::size_t i = 0;
    while (i < body.size()) {
      while (i < body.size() && std::isspace(static_cast<unsigned char>(body[i]))) ++i;
      std::size_t j = i;
      while (j < body.size() && !std::isspace(static_cast<unsigned char>(body[j]))) ++j;
      if (j > i) line.tokens.push_back(body.substr(i, j - i));
      i = j;
    }
    if (!line.tokens.empty()) lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

// Everything one file's parse needs; include recursion creates a new one per file.
class CaoParser {
 public:
  CaoParser(const std::string& path, FileSource& source, const Eigen::Matrix4d& model_T_file,
            std::vector<std::string>* open_files, SceneBuilder* builder, LoadError* error)
      : path_(path), source_(source), placement_(model_T_file), open_files_(open_files), builder_(builder),
        error_(error) {}

  bool parse(const std::string& text);

 private:
  bool fail(const std::string& message) {
    *error_ = LoadError{SourceRef{path_, currentLine()}, message};
    return false;
  }
  int currentLine() const {
    if (lines_.empty()) return 0;
    return line_ < lines_.size() ? lines_[line_].number : lines_.back().number;
  }
  bool atEnd() const { return line_ >= lines_.size(); }
  bool next(std::string* token, const char* what);
  bool nextCount(std::uint64_t* n, const char* what);
  bool nextIndex(std::uint64_t limit, std::uint32_t* index, const char* what);
  bool nextDouble(double* v, const char* what);
  std::string restOfRecordName();
  bool parseHeader();
  bool parseIncludes();
  bool parseInclude(const std::string& text);
  bool parsePoints();
  bool parseSegments();
  bool parseFaceSegments();
  bool parseFacePoints();
  bool parseUnsupported(const char* kind, int numbers);
  bool addFace(std::vector<std::uint32_t> loop, const std::string& name, int line);

  std::string path_;
  FileSource& source_;
  Eigen::Matrix4d placement_;
  std::vector<std::string>* open_files_;
  SceneBuilder* builder_;
  LoadError* error_;
  std::vector<Line> lines_;
  std::size_t line_ = 0, token_ = 0;
  std::uint32_t first_vertex_ = 0;
  std::uint32_t point_count_ = 0;
  bool version_two_ = false;
  std::vector<std::uint32_t> segments_;  // pairs of local point indices
};

bool CaoParser::next(std::string* token, const char* what) {
  if (atEnd()) return fail(std::string("unexpected end of file, expected ") + what);
  *token = lines_[line_].tokens[token_];
  if (++token_ == lines_[line_].tokens.size()) {
    token_ = 0;
    ++line_;
  }
  return true;
}

bool CaoParser::nextCount(std::uint64_t* n, const char* what) {
  const int line = currentLine();
  std::string t;
  if (!next(&t, what)) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), *n);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || *n > kMaxCount) {
    *error_ = LoadError{SourceRef{path_, line}, std::string("expected ") + what + ", got '" + t + "'"};
    return false;
  }
  return true;
}

bool CaoParser::nextIndex(std::uint64_t limit, std::uint32_t* index, const char* what) {
  const int line = currentLine();
  std::uint64_t v = 0;
  if (!nextCount(&v, what)) return false;
  if (v >= limit) {
    *error_ = LoadError{SourceRef{path_, line}, std::string(what) + " " + std::to_string(v) +
                                                    " out of range (" + std::to_string(limit) + " defined)"};
    return false;
  }
  *index = std::uint32_t(v);
  return true;
}

bool CaoParser::nextDouble(double* v, const char* what) {
  const int line = currentLine();
  std::string t;
  if (!next(&t, what)) return false;
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(*v)) {
    *error_ =
        LoadError{SourceRef{path_, line}, std::string("expected a finite ") + what + ", got '" + t + "'"};
    return false;
  }
  return true;
}

// The key=value parameters that may end a record's line; returns name= (ViSP ignores others
// we have no use for: useLod, minLineLengthThreshold, minPolygonAreaThreshold).
std::string CaoParser::restOfRecordName() {
  std::string name;
  if (token_ == 0) return name;  // the record ended its line
  const Line& line = lines_[line_];
  for (; token_ < line.tokens.size(); ++token_) {
    const std::string& t = line.tokens[token_];
    if (t.compare(0, 5, "name=") == 0) name = t.substr(5);
  }
  token_ = 0;
  ++line_;
  return name;
}

bool CaoParser::parseHeader() {
  if (atEnd() || lines_[line_].tokens[0].size() < 2 || lines_[line_].tokens[0][0] != 'V') {
    return fail("missing version header (V1)");
  }
  const std::string v = lines_[line_].tokens[0].substr(1);
  if (v != "1" && v != "2") return fail("unsupported .cao version '" + lines_[line_].tokens[0] + "'");
  version_two_ = v == "2";
  ++line_;
  return true;
}

bool CaoParser::parse(const std::string& text) {
  lines_ = splitLines(text);
  first_vertex_ = builder_->vertexCount();
  if (!parseHeader() || !parseIncludes() || !parsePoints() || !parseSegments() || !parseFaceSegments() ||
      !parseFacePoints()) {
    return false;
  }
  // Old files stop after the face points.
  if (!atEnd() && !parseUnsupported("cylinder", 3)) return false;
  if (!atEnd() && !parseUnsupported("circle", 4)) return false;
  if (!atEnd()) return fail("unexpected content after the circles section");
  return true;
}

bool CaoParser::parseIncludes() {
  while (!atEnd() && (lines_[line_].tokens[0][0] == 'l' || lines_[line_].tokens[0][0] == 'L')) {
    const std::string text = lines_[line_].text;
    if (text.find("load") == std::string::npos) return fail("expected load(\"...\") or the point count");
    if (!parseInclude(text)) return false;
    ++line_;
    token_ = 0;
  }
  return true;
}

// Parses "a;b;c" (optionally with deg/rad suffixes, degrees converted) into v.
bool parseTriple(const std::string& text, bool angles, Eigen::Vector3d* v) {
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    std::size_t end = text.find(';', start);
    if ((end == std::string::npos) != (i == 2)) return false;
    if (end == std::string::npos) end = text.size();
    std::string item = text.substr(start, end - start);
    double scale = 1.0;
    if (angles && item.find("deg") != std::string::npos) {
      item.resize(item.find("deg"));
      scale = 3.14159265358979323846 / 180.0;
    } else if (angles && item.find("rad") != std::string::npos) {
      item.resize(item.find("rad"));
    }
    char* stop = nullptr;
    (*v)[i] = std::strtod(item.c_str(), &stop) * scale;
    while (stop != nullptr && *stop == ' ') ++stop;
    if (stop == item.c_str() || *stop != '\0' || !std::isfinite((*v)[i])) return false;
    start = end + 1;
  }
  return true;
}

// The optional t=[...] and tu=[...] of a load(): the included file's placement in this file.
bool parseIncludePlacement(const std::string& args, Eigen::Matrix4d* file_T_included) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), tu = Eigen::Vector3d::Zero();
  std::size_t start = 0;
  while (start < args.size()) {
    std::size_t end = args.find(',', start);
    if (end == std::string::npos) end = args.size();
    std::string item = args.substr(start, end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    const bool is_tu = item.compare(0, 4, "tu=[") == 0, is_t = item.compare(0, 3, "t=[") == 0;
    if (is_t || is_tu) {
      const std::size_t open = is_tu ? 4 : 3, close = item.find(']');
      if (close == std::string::npos ||
          !parseTriple(item.substr(open, close - open), is_tu, is_tu ? &tu : &t)) {
        return false;
      }
    }
    start = end + 1;
  }
  *file_T_included = Pose(expSO3(tu), t).matrix();
  return true;
}

bool CaoParser::parseInclude(const std::string& text) {
  const std::size_t q0 = text.find('"');
  const std::size_t q1 = q0 == std::string::npos ? q0 : text.find('"', q0 + 1);
  if (q1 == std::string::npos || q1 == q0 + 1) return fail("malformed load(\"...\")");
  Eigen::Matrix4d file_T_included;
  if (!parseIncludePlacement(text.substr(q1 + 1), &file_T_included))
    return fail("malformed t=[] or tu=[] in load()");
  const std::string path = resolveIncludePath(path_, text.substr(q0 + 1, q1 - q0 - 1));
  if (std::find(open_files_->begin(), open_files_->end(), path) != open_files_->end()) {
    return fail("include cycle: " + path + " is already being loaded");
  }
  if (open_files_->size() >= std::size_t(kMaxIncludeDepth)) return fail("includes nested too deeply");
  std::string contents;
  if (!source_.read(path, &contents)) return fail("cannot read included file " + path);
  open_files_->push_back(path);
  CaoParser child(path, source_, placement_ * file_T_included, open_files_, builder_, error_);
  const bool ok = child.parse(contents);
  open_files_->pop_back();
  return ok;
}

bool CaoParser::parsePoints() {
  std::uint64_t n = 0;
  if (!nextCount(&n, "the number of points")) return false;
  restOfRecordName();
  const Eigen::Matrix3d r = placement_.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = placement_.topRightCorner<3, 1>();
  for (std::uint64_t k = 0; k < n; ++k) {
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) {
      if (!nextDouble(&p[i], "point coordinate")) return false;
    }
    if (version_two_) {  // V2 adds the point's image coordinates (ignored)
      double ignored = 0;
      if (!nextDouble(&ignored, "image coordinate") || !nextDouble(&ignored, "image coordinate"))
        return false;
    }
    restOfRecordName();
    builder_->addVertex(r * p + t);
  }
  point_count_ = std::uint32_t(n);
  return true;
}

bool CaoParser::parseSegments() {
  std::uint64_t n = 0;
  if (!nextCount(&n, "the number of segments")) return false;
  restOfRecordName();
  for (std::uint64_t k = 0; k < n; ++k) {
    std::uint32_t a = 0, b = 0;
    if (!nextIndex(point_count_, &a, "segment point index") ||
        !nextIndex(point_count_, &b, "segment point index")) {
      return false;
    }
    restOfRecordName();
    segments_.push_back(a);
    segments_.push_back(b);
    builder_->addSegment(first_vertex_ + a, first_vertex_ + b);
  }
  return true;
}

// Orders the segments of a face into a closed loop of point indices.
bool chainSegments(const std::vector<std::uint32_t>& pairs, std::vector<std::uint32_t>* loop) {
  loop->assign({pairs[0], pairs[1]});
  for (std::size_t k = 2; k + 1 < pairs.size(); k += 2) {
    const std::uint32_t a = pairs[k], b = pairs[k + 1];
    if (k == 2 && a != loop->back() && b != loop->back() && (a == loop->front() || b == loop->front())) {
      std::reverse(loop->begin(), loop->end());
    }
    if (a == loop->back()) loop->push_back(b);
    else if (b == loop->back()) loop->push_back(a);
    else return false;
  }
  if (loop->size() < 4 || loop->back() != loop->front()) return false;
  loop->pop_back();
  return true;
}

bool CaoParser::parseFaceSegments() {
  std::uint64_t n = 0;
  if (!nextCount(&n, "the number of face segments")) return false;
  restOfRecordName();
  for (std::uint64_t k = 0; k < n; ++k) {
    const int line = currentLine();
    std::uint64_t m = 0;
    if (!nextCount(&m, "the number of segments of a face")) return false;
    std::vector<std::uint32_t> pairs;
    for (std::uint64_t i = 0; i < m; ++i) {
      std::uint32_t s = 0;
      if (!nextIndex(segments_.size() / 2, &s, "face segment index")) return false;
      pairs.push_back(segments_[2 * s]);
      pairs.push_back(segments_[2 * s + 1]);
    }
    const std::string name = restOfRecordName();
    std::vector<std::uint32_t> loop;
    if (m < 3 || !chainSegments(pairs, &loop)) {
      *error_ = LoadError{SourceRef{path_, line}, "face segments do not form a closed loop of 3 or more"};
      return false;
    }
    if (!addFace(loop, name, line)) return false;
  }
  return true;
}

bool CaoParser::parseFacePoints() {
  std::uint64_t n = 0;
  if (!nextCount(&n, "the number of face points")) return false;
  restOfRecordName();
  for (std::uint64_t k = 0; k < n; ++k) {
    const int line = currentLine();
    std::uint64_t m = 0;
    if (!nextCount(&m, "the number of points of a face")) return false;
    std::vector<std::uint32_t> loop;
    for (std::uint64_t i = 0; i < m; ++i) {
      std::uint32_t p = 0;
      if (!nextIndex(point_count_, &p, "face point index")) return false;
      loop.push_back(p);
    }
    const std::string name = restOfRecordName();
    if (!addFace(loop, name, line)) return false;
  }
  return true;
}

bool CaoParser::addFace(std::vector<std::uint32_t> loop, const std::string& name, int line) {
  for (std::uint32_t& i : loop) i += first_vertex_;
  // A mirroring placement turns counter-clockwise loops clockwise: restore outward normals.
  if (placement_.topLeftCorner<3, 3>().determinant() < 0) std::reverse(loop.begin(), loop.end());
  return builder_->addPolygon(loop, name, SourceRef{path_, line}, error_);
}

bool CaoParser::parseUnsupported(const char* kind, int numbers) {
  std::uint64_t n = 0;
  if (!nextCount(&n, kind == std::string("cylinder") ? "the number of cylinders" : "the number of circles")) {
    return false;
  }
  restOfRecordName();
  for (std::uint64_t k = 0; k < n; ++k) {
    const int line = currentLine();
    for (int i = 0; i < numbers; ++i) {
      double v = 0;
      if (!nextDouble(&v, "cylinder or circle parameter")) return false;
    }
    const std::string name = restOfRecordName();
    builder_->addUnsupported(UnsupportedPrimitive{kind, name, SourceRef{path_, line}});
  }
  return true;
}

}  // namespace

bool parseCao(const std::string& text, const std::string& path, FileSource& source,
              const Eigen::Matrix4d& model_T_file, SceneBuilder* builder, LoadError* error) {
  if (!model_T_file.allFinite()) {
    *error = LoadError{SourceRef{path, 0}, "placement is not finite"};
    return false;
  }
  std::vector<std::string> open_files{normalizePath(path)};
  CaoParser parser(normalizePath(path), source, model_T_file, &open_files, builder, error);
  return parser.parse(text);
}

bool loadCao(const std::string& path, FileSource& source, const Eigen::Matrix4d& model_T_file,
             SceneBuilder* builder, LoadError* error) {
  std::string text;
  if (!source.read(normalizePath(path), &text)) {
    *error = LoadError{SourceRef{path, 0}, "cannot read file"};
    return false;
  }
  return parseCao(text, path, source, model_T_file, builder, error);
}

}  // namespace mapfix::io
