#pragma once
// The simulator's scenes (allocating side of mapfix/sim): owning meshes with materials, the two
// built-in scenes, and the perturbed copy of a tracker model.
//
// Every scene has two meshes: `tracker_model`, what the tracker is given (buildings, walls; no
// clutter), and `rendered`, what the camera sees (the same surfaces plus clutter that is not in
// the model: trees, windows, furniture, door leaves, pictures, lights; floor tiles are texture).
// Both built-in scenes are z-up (x, y horizontal, z up; --up +z): level north = +x, east = -y.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/model/mesh.hpp"
#include "mapfix/sim/rasterizer.hpp"

namespace mapfix::io {

// A triangle mesh that also keeps the planar polygons it was built from (the OBJ writer writes
// those) and a block (group) per vertex and polygon: a building, a room, a tree.
struct SimMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::uint32_t> vertex_group;
  std::vector<Triangle> triangles;  // Triangle::face = index into polygons
  std::vector<std::uint16_t> triangle_material;
  std::vector<std::vector<std::uint32_t>> polygons;  // vertex loops, counter-clockwise from outside
  std::vector<std::uint32_t> polygon_group;
  std::vector<std::string> group_names;

  MeshView view() const;
  // Starts a new block; vertices and polygons added afterwards belong to it.
  std::uint32_t beginGroup(const std::string& name);
  std::uint32_t addVertex(const Eigen::Vector3d& p_model);
  // A simple planar polygon; triangulated by ear clipping. False (nothing added) when degenerate.
  bool addPolygon(const std::vector<std::uint32_t>& loop, std::uint16_t material);
  // Closed boxes: axis-aligned, or centred at `centre` with half-extents along unit axes.
  void addBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint16_t material);
  void addOrientedBox(const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes, const Eigen::Vector3d& half,
                      std::uint16_t material);
  // Extruded simple footprint (counter-clockwise seen from above, z-up), walls, roof and floor.
  void addPrism(const std::vector<Eigen::Vector2d>& footprint, double z0, double z1, std::uint16_t wall,
                std::uint16_t roof);
  // Each vertex's block = that of the first polygon through it (for meshes whose blocks share
  // vertices, as the corridor's rooms and corridor surfaces do).
  void groupVerticesByPolygons();
  // Appends another mesh (its groups become new groups of this one).
  void append(const SimMesh& other);
};

struct SimScene {
  std::string name;
  UpAxis up = UpAxis::kPosZ;
  std::vector<Material> materials;
  Lighting lighting;
  SimMesh tracker_model;
  SimMesh rendered;
  // Block sigma of the perturbed map: the default map error for this kind of scene (outdoor 10-40 cm,
  // indoor 2-5 cm).
  double map_sigma_m = 0.25;

  MaterialView materialView() const;
  std::uint16_t addMaterial(std::uint8_t albedo, TextureKind texture = TextureKind::kNone,
                            double scale_m = 1.0, std::uint8_t contrast = 30);
};

// A z-up scene with no meshes or materials yet: its name, default map error and light.
SimScene emptySimScene(const std::string& name, double map_sigma_m, const Eigen::Vector3d& to_light_model,
                       double ambient, double diffuse, std::uint8_t sky);

// Outdoor campus: six buildings 12-45 m tall (boxes, L-, T- and U-shapes) on a 400 m ground
// slab; clutter: windows on every facade, trees, parked cars. `seed` places trees and cars.
SimScene buildCampusScene(std::uint64_t seed);
// Indoor corridor 30 m x 2 m x 2.7 m with doors into rooms on both sides (the model is the inside
// surface of corridor, door reveals and rooms, in survey blocks: each corridor surface, each room
// with its door reveal); clutter: door leaves, furniture, pictures, ceiling
// lights, tiled floor.
SimScene buildCorridorScene(std::uint64_t seed);
// Model files (.cao / .obj, each with its placement) as a scene: the model is the tracker model
// and all that is rendered (no clutter), lit as the built-in scenes are whatever `up` is; default
// map error 5 cm. False with *error (file and line) when a file does not load or has no faces.
bool modelSimScene(const std::vector<ModelFile>& files, UpAxis up, SimScene* scene, std::string* error);
// "campus" or "corridor"; false for any other name.
bool buildSceneByName(const std::string& name, std::uint64_t seed, SimScene* scene);

// The map as surveyed, with the errors real maps have and flat faces kept flat: every block
// (group: a building; a room, a corridor wall) moved rigidly by a 3D offset of block_sigma_m and
// turned about its centroid by block_sigma_m / (2 radius) per axis; then every connected plane
// (coplanar polygons sharing edges; it moves with the block that has most of its area) shifted
// along its normal by plane_sigma_m and tilted by plane_sigma_m / (2 radius); each vertex moves
// to the nearest point where its planes meet (blocks that share vertices stay joined).
// Faces stay planar and the mesh closed, so the line model has the same edges as the exact one.
// Same seed, same map.
SimMesh perturbMesh(const SimMesh& model, double block_sigma_m, double plane_sigma_m, std::uint64_t seed);

// Mesh sanity for tests and the program: every edge used by exactly two triangles in opposite
// directions (vertices at one position counted as one), no degenerate triangle, finite vertices.
struct MeshCheck {
  bool closed = false;
  std::size_t boundary_edges = 0;     // used once
  std::size_t nonmanifold_edges = 0;  // used more than twice or twice the same way
  std::size_t degenerate_triangles = 0;
  bool finite = false;
};
MeshCheck checkMesh(const SimMesh& mesh);
// The same per group (each block of a scene is a closed solid on its own).
std::vector<MeshCheck> checkMeshPerGroup(const SimMesh& mesh);

}  // namespace mapfix::io
