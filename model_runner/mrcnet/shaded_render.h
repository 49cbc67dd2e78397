// The stage-2 input render of MRC-Net (spec §7): PyTorch3D's HardPhongShader as configured by
// the official SyntheticRenderer, reproduced by Embree ray casting through pixel centres:
//  * pixel (col, row) samples image point (col + 0.5, row + 0.5) of the pinhole K (PyTorch3D's
//    screen convention; with K_roi unchanged this is the official half-pixel offset);
//  * nearest face, both sides (no culling);
//  * vertex normals = normalised sums of the area-weighted face normals (file normals are not
//    used), interpolated with the hit's barycentrics and re-normalised;
//  * one directional light from the camera, L = -t / |t| (camera frame):
//      grey = 0.48 + 0.18 max(0, n.L) + 0.06 [n.L > 0] max(0, v.rho)^10,
//    v the unit vector to the camera centre, rho = 2 (n.L) n - L; background 0.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <vector>

#include "core/pose.h"
#include "dataset/model.h"
#include "render/renderer.h"

namespace bopeval {

struct ShadedRender {
  int size = 0;                    // square canvas side
  std::vector<float> grey;         // size^2, row-major; R = G = B = grey
  std::vector<std::uint8_t> mask;  // 1 where a face was hit
};

struct PhongParams {
  double ambient = 0.8 * 1.0 * 0.6;  // light ambient x material ambient x vertex colour
  double diffuse = 0.5 * 0.6 * 0.6;  // light diffuse x material diffuse x vertex colour
  double specular = 0.1 * 0.6;       // light specular x material specular
  double shininess = 10.0;
};

class ShadedRenderer {
 public:
  // Builds the Embree scene and the vertex normals. Not thread-safe.
  void AddModel(const ObjectModel& model);
  bool HasModel(int obj_id) const { return normals_.count(obj_id) > 0; }

  // Renders object obj_id at cam_from_model with intrinsics K on a size x size canvas.
  // Throws std::out_of_range for an unknown object.
  ShadedRender Render(int obj_id, const Pose& cam_from_model, const Eigen::Matrix3d& K, int size,
                      const PhongParams& phong = {}) const;

 private:
  struct Mesh {
    Eigen::Matrix<double, 3, Eigen::Dynamic> vertices;
    Eigen::Matrix<int, 3, Eigen::Dynamic> faces;
    Eigen::Matrix<double, 3, Eigen::Dynamic> normals;  // per vertex, unit (zero if degenerate)
  };
  Renderer renderer_;
  std::map<int, Mesh> normals_;
};

// PyTorch3D's vertex normals: per vertex, the normalised sum of (v1 - v0) x (v2 - v0) over
// its faces (each face adds its normal to its three vertices).
Eigen::Matrix<double, 3, Eigen::Dynamic> AreaWeightedVertexNormals(const ObjectModel& model);

}  // namespace bopeval
