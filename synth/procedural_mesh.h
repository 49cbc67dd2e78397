// Procedural triangle meshes with known symmetries, for the synthetic BOP dataset
// (synth/synth.h): a cup, an off-centre box, a cylinder and asymmetric shapes, plus the
// models_info.json quantities computed from a mesh.
//
// All meshes are in mm, closed where the shape is closed, with counter-clockwise (outward)
// face winding. Coordinates are rounded to kSynthVertexQuantum so that the ASCII PLY text
// (which prints them exactly) reads back to the same doubles.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "dataset/model.h"

namespace bopeval {

// Vertex coordinates are multiples of this (mm). A declared symmetry maps the rounded vertex
// set onto itself within sqrt(3) * kSynthVertexQuantum.
inline constexpr double kSynthVertexQuantum = 1e-7;

// An indexed triangle mesh under construction.
struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;

  int AddVertex(const Eigen::Vector3d& v) {
    vertices.push_back(v);
    return static_cast<int>(vertices.size()) - 1;
  }
  void AddTriangle(int a, int b, int c) { faces.emplace_back(a, b, c); }
  // a, b, c, d counter-clockwise seen from outside.
  void AddQuad(int a, int b, int c, int d) {
    AddTriangle(a, b, c);
    AddTriangle(a, c, d);
  }
  // Appends another mesh (its vertices get new indices).
  void Append(const TriMesh& other);
  // Rounds every coordinate to a multiple of quantum (mm).
  void Quantize(double quantum = kSynthVertexQuantum);
  ObjectModel ToModel(int obj_id) const;
};

// Surface of revolution of a profile polyline (r_i, h_i), r >= 0, about the axis through
// `offset` with direction `axis` (a unit coordinate axis: 0 = x, 1 = y, 2 = z). Ring vertices
// sit at angles 2 pi k / segments; profile ends with r = 0 become a single pole vertex. The
// profile should run so that the solid lies on its left in the (r, h) half-plane (bottom
// centre -> outside -> top for a closed solid): the winding is then outward.
TriMesh RevolveProfile(const std::vector<Eigen::Vector2d>& profile, int segments, int axis,
                       const Eigen::Vector3d& offset);

// The surface of a union of grid cells: cell (i, j, k) spans [xs[i], xs[i+1]] x [ys[j],
// ys[j+1]] x [zs[k], zs[k+1]] and is solid when filled(i, j, k). Lattice vertices are shared.
TriMesh VoxelSurface(const std::vector<double>& xs, const std::vector<double>& ys,
                     const std::vector<double>& zs,
                     const std::function<bool(int, int, int)>& filled);

// Unit sphere subdivided from an icosahedron (`subdivisions` times; 4 gives 2562 vertices).
TriMesh IcoSphere(int subdivisions);

// A tube of radius `radius` along the polyline `path` (at least 2 points), `sides` vertices
// per ring, ends closed by a pole vertex each.
TriMesh Tube(const std::vector<Eigen::Vector3d>& path, double radius, int sides);

// models_info.json values of a mesh: bbox and diameter = max distance between two vertices
// (brute force over all pairs, exact). Symmetries are left empty.
ModelInfo ComputeModelGeometry(const ObjectModel& model);

// Area-weighted vertex normals (unit; zero for isolated vertices), 3 x N.
Eigen::Matrix<double, 3, Eigen::Dynamic> VertexNormals(const ObjectModel& model);

// The kinds of synthetic objects.
enum class SynthShape {
  kCup,       // revolution, continuous symmetry about z through an off-origin axis
  kBox,       // off-centre box with 3 distinct sizes: 3 discrete symmetries (180 deg turns)
  kBracket,   // asymmetric: L-shaped voxel bracket with a hole and a step
  kStone,     // asymmetric: flat deformed ellipsoid
  kMug,       // asymmetric: cup with a handle (a mirror plane only, no rotation symmetry)
  kCylinder,  // continuous symmetry about y + flip (180 deg about z)
};
std::string SynthShapeName(SynthShape s);

// One synthetic object model.
struct SynthObject {
  int obj_id = 0;
  SynthShape shape = SynthShape::kCup;
  ObjectModel model;  // quantised vertices, faces
  Eigen::Matrix<double, 3, Eigen::Dynamic> normals;
  ModelInfo info;  // geometry + the declared symmetries
  // Angular resolution of a continuous symmetry (2 pi / segments), 0 when there is none: the
  // rotations by multiples of it map the vertex set onto itself.
  double continuous_step = 0.0;
  Eigen::Vector3d colour = Eigen::Vector3d::Ones();  // RGB in [0, 1], for the rgb images
  // Centre and radius of a bounding sphere (model frame), for placing objects.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// Object obj_id (1-based) of the synthetic set: the kinds cycle through cup, box, bracket,
// stone, mug, cylinder (ids 1..6); ids 7+ repeat the cycle with other proportions. The objects
// do not depend on any seed.
SynthShape SynthShapeOf(int obj_id);
SynthObject MakeSynthObject(int obj_id);

}  // namespace bopeval
