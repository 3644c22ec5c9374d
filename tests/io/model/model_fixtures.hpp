#pragma once
// OBJ texts for the loader and TIN tests: a box whose every face is tessellated into a grid of
// triangles, an L-shaped building, a plate with a square hole.
#include <sstream>
#include <string>

namespace mapfix::test {

// Axis-aligned box [0,sx] x [0,sy] x [0,sz], each face an n x n grid of quads split in two.
inline std::string tessellatedBoxObj(double sx, double sy, double sz, int n) {
  std::ostringstream out;
  int base = 0;
  // Each face: origin, two in-face axes (u x v points outward).
  const double f[6][9] = {{0, 0, 0, 0, sy, 0, sx, 0, 0},    {0, 0, sz, sx, 0, 0, 0, sy, 0},
                          {0, 0, 0, sx, 0, 0, 0, 0, sz},    {0, sy, 0, 0, 0, sz, sx, 0, 0},
                          {0, 0, 0, 0, 0, sz, 0, sy, 0},    {sx, 0, 0, 0, sy, 0, 0, 0, sz}};
  for (const auto& face : f) {
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        const double a = double(i) / n, b = double(j) / n;
        out << "v " << face[0] + a * face[3] + b * face[6] << " " << face[1] + a * face[4] + b * face[7] << " "
            << face[2] + a * face[5] + b * face[8] << "\n";
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const int v00 = base + j * (n + 1) + i + 1, v10 = v00 + 1, v01 = v00 + n + 1, v11 = v01 + 1;
        out << "f " << v00 << " " << v10 << " " << v11 << "\nf " << v00 << " " << v11 << " " << v01 << "\n";
      }
    }
    base += (n + 1) * (n + 1);
  }
  return out.str();
}

// An L-shaped footprint (6 corners) extruded to height h, every face triangulated.
inline std::string lShapedBuildingObj(double h) {
  const double xy[6][2] = {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 20}, {0, 20}};
  std::ostringstream out;
  for (const auto& p : xy) out << "v " << p[0] << " " << p[1] << " 0\n";
  for (const auto& p : xy) out << "v " << p[0] << " " << p[1] << " " << h << "\n";
  // Roof (counter-clockwise from above) and floor (clockwise from above), as triangles.
  out << "f 7 8 9\nf 7 9 10\nf 7 10 11\nf 7 11 12\n";
  out << "f 1 3 2\nf 1 4 3\nf 1 5 4\nf 1 6 5\n";
  for (int i = 0; i < 6; ++i) {
    const int a = i + 1, b = (i + 1) % 6 + 1;
    out << "f " << a << " " << b << " " << b + 6 << "\nf " << a << " " << b + 6 << " " << a + 6 << "\n";
  }
  return out.str();
}

// A 3 x 3 grid of unit squares in z = 0 without the centre one: a plate with a square hole.
inline std::string plateWithHoleObj() {
  std::ostringstream out;
  for (int j = 0; j <= 3; ++j) {
    for (int i = 0; i <= 3; ++i) out << "v " << i << " " << j << " 0\n";
  }
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      if (i == 1 && j == 1) continue;
      const int v00 = j * 4 + i + 1, v10 = v00 + 1, v01 = v00 + 4, v11 = v01 + 1;
      out << "f " << v00 << " " << v10 << " " << v11 << "\nf " << v00 << " " << v11 << " " << v01 << "\n";
    }
  }
  return out.str();
}

}  // namespace mapfix::test
