#include "render/model_scene.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace bopeval {
namespace {

void ThrowOnDeviceError(RTCDevice device, const char* what) {
  const RTCError err = rtcGetDeviceError(device);
  if (err != RTC_ERROR_NONE) {
    throw std::runtime_error(fmt::format("Embree error {} during {}", static_cast<int>(err), what));
  }
}

// One device for the whole process. Embree devices are thread-safe; scenes keep a reference.
RTCDevice SharedDevice() {
  static std::once_flag once;
  static RTCDevice device = nullptr;
  std::call_once(once, [] {
    device = rtcNewDevice(nullptr);
    if (device == nullptr) throw std::runtime_error("cannot create an Embree device");
  });
  return device;
}

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

struct ModelScene::EmbreeHandles {
  RTCScene scene = nullptr;
  ~EmbreeHandles() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }
};

ModelScene::ModelScene(const ObjectModel& model)
    : obj_id_(model.obj_id), vertices_(model.vertices), faces_(model.faces) {
  const long n = vertices_.cols();
  if (n == 0) {
    throw std::invalid_argument(fmt::format("model of object {} has no vertices", obj_id_));
  }
  if (faces_.cols() == 0) {
    throw std::invalid_argument(fmt::format("model of object {} has no faces", obj_id_));
  }
  if (!vertices_.allFinite()) {
    throw std::invalid_argument(fmt::format("model of object {} has non-finite vertices", obj_id_));
  }
  if (faces_.minCoeff() < 0 || faces_.maxCoeff() >= n) {
    throw std::invalid_argument(
        fmt::format("model of object {} has a face index outside [0, {})", obj_id_, n));
  }
  face_normals_.resize(3, faces_.cols());
  face_offsets_.resize(faces_.cols());
  face_norms_.resize(faces_.cols());
  for (long f = 0; f < faces_.cols(); ++f) {
    const Eigen::Vector3d v0 = vertices_.col(faces_(0, f));
    const Eigen::Vector3d v1 = vertices_.col(faces_(1, f));
    const Eigen::Vector3d v2 = vertices_.col(faces_(2, f));
    face_normals_.col(f) = (v1 - v0).cross(v2 - v0);
    face_offsets_[f] = face_normals_.col(f).dot(v0);
    const Eigen::Vector3d n = face_normals_.col(f);  // as RefineDistance computes |n|
    face_norms_[f] = n.norm();
  }
  box_min_ = vertices_.rowwise().minCoeff();
  box_max_ = vertices_.rowwise().maxCoeff();

  RTCDevice device = SharedDevice();
  embree_ = std::make_unique<EmbreeHandles>();
  embree_->scene = rtcNewScene(device);
  ThrowOnDeviceError(device, "rtcNewScene");
  rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);

  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  ThrowOnDeviceError(device, "rtcNewGeometry");
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float), n));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), faces_.cols()));
  if (vb == nullptr || ib == nullptr) {
    rtcReleaseGeometry(geom);
    ThrowOnDeviceError(device, "rtcSetNewGeometryBuffer");
    throw std::runtime_error("Embree returned no geometry buffer");
  }
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(vertices_(k, i));
  }
  for (long f = 0; f < faces_.cols(); ++f) {
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(faces_(k, f));
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(embree_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(embree_->scene);
  ThrowOnDeviceError(device, "rtcCommitScene");
}

ModelScene::~ModelScene() = default;

std::array<Eigen::Vector3d, 8> ModelScene::BoxCorners() const {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] = Eigen::Vector3d((i & 1) ? box_max_.x() : box_min_.x(),
                           (i & 2) ? box_max_.y() : box_min_.y(),
                           (i & 4) ? box_max_.z() : box_min_.z());
  }
  return c;
}

double ModelScene::RefineDistance(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  int face, float embree_s) const {
  const Eigen::Vector3d n = face_normals_.col(face);
  const double denom = n.dot(direction);
  const double s = (face_offsets_[face] - n.dot(origin)) / denom;
  // Grazing rays: the plane solution is ill-conditioned; Embree's value is as good.
  if (!std::isfinite(s) || std::abs(denom) <= 1e-9 * face_norms_[face] * direction.norm() ||
      std::abs(s - embree_s) > 1e-3 * std::max(1.0, std::abs(s))) {
    return embree_s;
  }
  return s;
}

bool ModelScene::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           RayHit* hit) const {
  hit->face = -1;
  hit->s = 0.0;
  if (!AllFinite(origin) || !AllFinite(direction)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit->face = static_cast<int>(rh.hit.primID);
  hit->s = RefineDistance(origin, direction, hit->face, rh.ray.tfar);
  return true;
}

void ModelScene::IntersectPacket(const Eigen::Vector3d& origin, const Eigen::Vector3d* directions,
                                 int count, RayHit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;          // Embree requires 64-byte alignment of the packet
  alignas(64) int valid[kPacketSize];  // ... and of the valid mask
  const bool origin_ok = AllFinite(origin);
  for (int i = 0; i < kPacketSize; ++i) {
    const bool active = i < count && origin_ok && AllFinite(directions[i]);
    valid[i] = active ? -1 : 0;
    const Eigen::Vector3d d = active ? directions[i] : Eigen::Vector3d::UnitZ();
    rh.ray.org_x[i] = static_cast<float>(origin.x());
    rh.ray.org_y[i] = static_cast<float>(origin.y());
    rh.ray.org_z[i] = static_cast<float>(origin.z());
    rh.ray.dir_x[i] = static_cast<float>(d.x());
    rh.ray.dir_y[i] = static_cast<float>(d.y());
    rh.ray.dir_z[i] = static_cast<float>(d.z());
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, embree_->scene, &context, &rh);
  for (int i = 0; i < count; ++i) {
    if (valid[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hits[i].face = -1;
      hits[i].s = 0.0;
      continue;
    }
    hits[i].face = static_cast<int>(rh.hit.primID[i]);
    hits[i].s = RefineDistance(origin, directions[i], hits[i].face, rh.ray.tfar[i]);
  }
}

}  // namespace bopeval
