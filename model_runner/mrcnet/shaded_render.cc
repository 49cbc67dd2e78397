#include "model_runner/mrcnet/shaded_render.h"

#include <Eigen/Geometry>
#include <cmath>

namespace bopeval {

Eigen::Matrix<double, 3, Eigen::Dynamic> AreaWeightedVertexNormals(const ObjectModel& model) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> n =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, model.vertices.cols());
  for (Eigen::Index f = 0; f < model.faces.cols(); ++f) {
    const Eigen::Vector3d v0 = model.vertices.col(model.faces(0, f));
    const Eigen::Vector3d v1 = model.vertices.col(model.faces(1, f));
    const Eigen::Vector3d v2 = model.vertices.col(model.faces(2, f));
    const Eigen::Vector3d fn = (v1 - v0).cross(v2 - v0);
    for (int k = 0; k < 3; ++k) n.col(model.faces(k, f)) += fn;
  }
  for (Eigen::Index v = 0; v < n.cols(); ++v) {
    // PyTorch3D normalises with an epsilon of 1e-6 on the norm.
    const double len = n.col(v).norm();
    n.col(v) /= std::max(len, 1e-6);
  }
  return n;
}

void ShadedRenderer::AddModel(const ObjectModel& model) {
  renderer_.AddModel(model);
  Mesh m;
  m.vertices = model.vertices;
  m.faces = model.faces;
  m.normals = AreaWeightedVertexNormals(model);
  normals_[model.obj_id] = std::move(m);
}

ShadedRender ShadedRenderer::Render(int obj_id, const Pose& cam_from_model,
                                    const Eigen::Matrix3d& K, int size,
                                    const PhongParams& phong) const {
  const Eigen::Matrix3d& R = cam_from_model.R;
  const Eigen::Vector3d& t = cam_from_model.t;
  const Mesh& mesh = normals_.at(obj_id);
  const ModelScene& scene = renderer_.Scene(obj_id);
  ShadedRender out;
  out.size = size;
  out.grey.assign(static_cast<size_t>(size) * size, 0.0f);
  out.mask.assign(static_cast<size_t>(size) * size, 0);
  if (!R.allFinite() || !t.allFinite() || t.norm() == 0.0) return out;

  const PinholeCamera camera = PinholeCamera::FromK(K, size, size);
  const PixelBox box = renderer_.CastBox(obj_id, cam_from_model, camera);
  if (box.empty()) return out;
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d origin = -Rt * t;  // camera centre in the model frame
  const Eigen::Vector3d L = -t.normalized();

  constexpr int kPacket = ModelScene::kPacketSize;
  Eigen::Vector3d dirs_cam[kPacket], dirs_model[kPacket];
  RayHit hits[kPacket];
  for (int row = box.y0; row < box.y1; ++row) {
    for (int col0 = box.x0; col0 < box.x1; col0 += kPacket) {
      const int count = std::min(kPacket, box.x1 - col0);
      for (int i = 0; i < count; ++i) {
        dirs_cam[i] = Eigen::Vector3d((col0 + i + 0.5 - camera.cx) / camera.fx,
                                      (row + 0.5 - camera.cy) / camera.fy, 1.0);
        dirs_model[i] = Rt * dirs_cam[i];
      }
      scene.IntersectPacket(origin, dirs_model, count, hits);
      for (int i = 0; i < count; ++i) {
        if (hits[i].face < 0 || !(hits[i].s > 0.0)) continue;
        const int f = hits[i].face;
        const Eigen::Vector3d p = origin + hits[i].s * dirs_model[i];  // model frame
        const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f));
        const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f));
        const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f));
        // Barycentrics of p in the face (areas of the sub-triangles).
        const Eigen::Vector3d nf = (b - a).cross(c - a);
        const double denom = nf.squaredNorm();
        double w1 = 1.0 / 3, w2 = 1.0 / 3;
        if (denom > 0) {
          w1 = (p - a).cross(c - a).dot(nf) / denom;  // weight of b
          w2 = (b - a).cross(p - a).dot(nf) / denom;  // weight of c
        }
        const double w0 = 1.0 - w1 - w2;
        Eigen::Vector3d n = w0 * mesh.normals.col(mesh.faces(0, f)) +
                            w1 * mesh.normals.col(mesh.faces(1, f)) +
                            w2 * mesh.normals.col(mesh.faces(2, f));
        n = R * n;
        n /= std::max(n.norm(), 1e-6);
        const Eigen::Vector3d p_cam = hits[i].s * dirs_cam[i];
        const Eigen::Vector3d v = -p_cam / std::max(p_cam.norm(), 1e-6);
        const double nl = n.dot(L);
        double grey = phong.ambient + phong.diffuse * std::max(0.0, nl);
        if (nl > 0) {
          const Eigen::Vector3d rho = 2.0 * nl * n - L;
          grey += phong.specular * std::pow(std::max(0.0, v.dot(rho)), phong.shininess);
        }
        const size_t idx = static_cast<size_t>(row) * size + col0 + i;
        out.grey[idx] = static_cast<float>(grey);
        out.mask[idx] = 1;
      }
    }
  }
  return out;
}

}  // namespace bopeval
