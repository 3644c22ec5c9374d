#include "mapfix/io/obj.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace mapfix::io {

namespace {

struct ObjFace {
  std::vector<std::uint32_t> loop;  // builder vertex indices
  std::string name;
  int line;
};

class ObjParser {
 public:
  ObjParser(const std::string& path, const Eigen::Matrix4d& placement, SceneBuilder* builder,
            LoadError* error)
      : path_(path),
        placement_(placement),
        builder_(builder),
        error_(error),
        first_vertex_(builder->vertexCount()) {}

  bool parse(const std::string& text);
  std::vector<ObjFace>& faces() { return faces_; }

 private:
  bool fail(const std::string& message) {
    *error_ = LoadError{SourceRef{path_, line_}, message};
    return false;
  }
  bool parseLine(const std::vector<std::string>& tokens);
  bool parseVertex(const std::vector<std::string>& tokens);
  bool parseReferences(const std::vector<std::string>& tokens, std::size_t min_count,
                       std::vector<std::uint32_t>* out);

  std::string path_;
  Eigen::Matrix4d placement_;
  SceneBuilder* builder_;
  LoadError* error_;
  std::uint32_t first_vertex_;
  std::uint32_t vertex_count_ = 0;
  int line_ = 0;
  std::string name_;
  std::vector<ObjFace> faces_;
};

std::vector<std::string> tokenize(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  std::string t;
  while (in >> t) tokens.push_back(t);
  return tokens;
}

bool ObjParser::parse(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line_;
    std::string body = text.substr(start, end - start);
    start = end + 1;
    const std::size_t hash = body.find('#');
    if (hash != std::string::npos) body.resize(hash);
    const std::vector<std::string> tokens = tokenize(body);
    if (!tokens.empty() && !parseLine(tokens)) return false;
  }
  return true;
}

bool ObjParser::parseLine(const std::vector<std::string>& tokens) {
  const std::string& key = tokens[0];
  if (key == "v") return parseVertex(tokens);
  if (key == "f") {
    ObjFace face{{}, name_, line_};
    if (!parseReferences(tokens, 3, &face.loop)) return false;
    faces_.push_back(std::move(face));
    return true;
  }
  if (key == "l") {
    std::vector<std::uint32_t> refs;
    if (!parseReferences(tokens, 2, &refs)) return false;
    for (std::size_t i = 0; i + 1 < refs.size(); ++i) builder_->addSegment(refs[i], refs[i + 1]);
    return true;
  }
  if (key == "g" || key == "o") {
    name_.clear();
    for (std::size_t i = 1; i < tokens.size(); ++i) name_ += (i > 1 ? " " : "") + tokens[i];
    return true;
  }
  static const char* const kSkipped[] = {"vt",     "vn",     "vp",     "s",  "usemtl",
                                         "mtllib", "maplib", "usemap", "lod"};
  for (const char* k : kSkipped) {
    if (key == k) return true;
  }
  static const char* const kFreeForm[] = {"p", "cstype", "deg", "bmat", "step", "curv", "curv2", "surf",
                                          "parm", "trim", "hole", "scrv", "sp", "end", "con"};
  for (const char* k : kFreeForm) {
    if (key == k) {
      builder_->addUnsupported(UnsupportedPrimitive{key, name_, SourceRef{path_, line_}});
      return true;
    }
  }
  return fail("unknown statement '" + key + "'");
}

bool ObjParser::parseVertex(const std::vector<std::string>& tokens) {
  if (tokens.size() < 4 || tokens.size() > 5) return fail("a vertex needs x y z [w]");
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    const std::string& t = tokens[std::size_t(i) + 1];
    p[i] = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !std::isfinite(p[i]))
      return fail("vertex coordinate '" + t + "' is not a finite number");
  }
  builder_->addVertex(placement_.topLeftCorner<3, 3>() * p + placement_.topRightCorner<3, 1>());
  ++vertex_count_;
  return true;
}

bool ObjParser::parseReferences(const std::vector<std::string>& tokens, std::size_t min_count,
                                std::vector<std::uint32_t>* out) {
  if (tokens.size() < min_count + 1)
    return fail("'" + tokens[0] + "' needs at least " + std::to_string(min_count) + " vertices");
  for (std::size_t i = 1; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    const std::size_t slash = std::min(t.find('/'), t.size());
    std::int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + slash, v);
    if (r.ec != std::errc() || r.ptr != t.data() + slash || v == 0)
      return fail("bad vertex reference '" + t + "'");
    // Negative references count back from the most recent vertex (-1 is the last one).
    const std::int64_t index = v > 0 ? v - 1 : std::int64_t(vertex_count_) + v;
    if (index < 0 || index >= std::int64_t(vertex_count_)) {
      return fail("vertex reference " + std::to_string(v) + " out of range (" +
                  std::to_string(vertex_count_) + " vertices so far)");
    }
    out->push_back(first_vertex_ + std::uint32_t(index));
  }
  return true;
}

// Triangulates every face and regroups the triangles into planar polygons.
bool addMerged(const std::vector<ObjFace>& faces, const std::string& path, const TinOptions& options,
               SceneBuilder* builder, LoadError* error) {
  std::vector<Eigen::Vector3d> vertices(builder->vertexCount());
  for (std::uint32_t i = 0; i < vertices.size(); ++i) vertices[i] = builder->vertex(i);
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::size_t> tri_face;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3d area = loopAreaVector(vertices, faces[f].loop);
    if (!(area.norm() > 0)) {
      *error = LoadError{SourceRef{path, faces[f].line}, "degenerate face (zero area)"};
      return false;
    }
    std::vector<std::uint32_t> t;
    triangulatePolygon(vertices, faces[f].loop, area.normalized(), &t);
    for (std::size_t i = 0; i + 2 < t.size(); i += 3) {
      tris.push_back({t[i], t[i + 1], t[i + 2]});
      tri_face.push_back(f);
    }
  }
  for (const TinPolygon& p : tinToPolygons(vertices, tris, options).polygons) {
    std::vector<std::uint32_t> flat;
    for (std::uint32_t t : p.triangles) flat.insert(flat.end(), tris[t].begin(), tris[t].end());
    const ObjFace& first = faces[tri_face[p.triangles[0]]];
    if (!builder->addFaceWithTriangles(p.loops, flat, p.normal, first.name, SourceRef{path, first.line},
                                       error)) {
      return false;
    }
  }
  return true;
}

}  // namespace

bool parseObj(const std::string& text, const std::string& path, const Eigen::Matrix4d& model_T_file,
              const ObjOptions& options, SceneBuilder* builder, LoadError* error) {
  if (!model_T_file.allFinite()) {
    *error = LoadError{SourceRef{path, 0}, "placement is not finite"};
    return false;
  }
  ObjParser parser(path, model_T_file, builder, error);
  if (!parser.parse(text)) return false;
  // A mirroring placement turns counter-clockwise loops clockwise: restore outward normals.
  const bool mirror = model_T_file.topLeftCorner<3, 3>().determinant() < 0;
  for (ObjFace& f : parser.faces()) {
    if (mirror) std::reverse(f.loop.begin(), f.loop.end());
  }
  if (options.merge_coplanar) return addMerged(parser.faces(), path, options.tin, builder, error);
  for (const ObjFace& f : parser.faces()) {
    if (!builder->addPolygon(f.loop, f.name, SourceRef{path, f.line}, error)) return false;
  }
  return true;
}

}  // namespace mapfix::io
