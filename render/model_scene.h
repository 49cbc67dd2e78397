// An Embree 3 triangle scene of one object model, in model coordinates (mm).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "dataset/model.h"

namespace bopeval {

// Nearest intersection of a ray with the mesh.
struct RayHit {
  // Ray parameter s of the hit point origin + s * direction (double precision, recomputed
  // from the hit triangle's plane with the double vertices; Embree itself works in float).
  double s = 0.0;
  int face = -1;  // column of ObjectModel::faces
};

// Built once from an ObjectModel and immutable afterwards: Intersect may be called from any
// number of threads at the same time. Both triangle faces count (no culling). The Embree
// device is shared by all scenes of the process.
class ModelScene {
 public:
  // Throws std::invalid_argument for a model without vertices or faces, with a face index
  // out of range, or with non-finite vertex coordinates.
  explicit ModelScene(const ObjectModel& model);
  ~ModelScene();
  ModelScene(const ModelScene&) = delete;
  ModelScene& operator=(const ModelScene&) = delete;

  int obj_id() const { return obj_id_; }
  int num_faces() const { return static_cast<int>(faces_.cols()); }

  // Axis-aligned box of the mesh vertices (as bop_toolkit's renderer computes it).
  const Eigen::Vector3d& box_min() const { return box_min_; }
  const Eigen::Vector3d& box_max() const { return box_max_; }
  std::array<Eigen::Vector3d, 8> BoxCorners() const;

  // Nearest hit of the ray origin + s * direction with s in [0, +inf). Returns false when
  // the ray misses the mesh (or either vector is not finite).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                 RayHit* hit) const;

  // Up to 16 rays sharing one origin (a camera centre), tested as one Embree packet.
  // directions[i] for i < count; hits[i].face = -1 marks a miss.
  static constexpr int kPacketSize = 16;
  void IntersectPacket(const Eigen::Vector3d& origin, const Eigen::Vector3d* directions, int count,
                       RayHit* hits) const;

  // Geometric normal of a face, (v1 - v0) x (v2 - v0), not normalised, model frame.
  Eigen::Vector3d FaceNormal(int face) const { return face_normals_.col(face); }

 private:
  // Recomputes s in double on the plane of the hit face; keeps Embree's float value when
  // the ray is (numerically) parallel to the plane.
  double RefineDistance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, int face,
                        float embree_s) const;

  struct EmbreeHandles;
  int obj_id_ = 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> vertices_;
  Eigen::Matrix<int, 3, Eigen::Dynamic> faces_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> face_normals_;  // (v1 - v0) x (v2 - v0)
  Eigen::VectorXd face_offsets_;                           // normal . v0
  Eigen::VectorXd face_norms_;                             // |normal|
  Eigen::Vector3d box_min_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_max_ = Eigen::Vector3d::Zero();
  std::unique_ptr<EmbreeHandles> embree_;
};

}  // namespace bopeval
