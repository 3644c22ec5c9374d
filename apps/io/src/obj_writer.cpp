#include "mapfix/io/obj_writer.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace mapfix::io {
namespace {

// OBJ separates several group names by blanks: one block is one name.
std::string groupName(const SimMesh& mesh, std::uint32_t group) {
  std::string name =
      group < mesh.group_names.size() ? mesh.group_names[group] : "group_" + std::to_string(group);
  for (char& c : name) {
    if (c == ' ' || c == '\t') c = '_';
  }
  return name.empty() ? "group_" + std::to_string(group) : name;
}

}  // namespace

std::string formatObj(const SimMesh& mesh, const std::string& comment) {
  std::string out;
  std::stringstream lines(comment);
  std::string line;
  while (std::getline(lines, line)) out += "# " + line + "\n";
  char buf[128];
  for (const Eigen::Vector3d& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    out += buf;
  }
  std::uint32_t group = ~0u;
  for (std::size_t p = 0; p < mesh.polygons.size(); ++p) {
    if (mesh.polygon_group[p] != group) {
      group = mesh.polygon_group[p];
      out += "g " + groupName(mesh, group) + "\n";
    }
    out += "f";
    for (std::uint32_t v : mesh.polygons[p]) out += " " + std::to_string(v + 1);
    out += "\n";
  }
  return out;
}

bool writeObj(const std::string& path, const SimMesh& mesh, const std::string& comment, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  const std::string text = formatObj(mesh, comment);
  f.write(text.data(), std::streamsize(text.size()));
  f.close();
  if (!f) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace mapfix::io
