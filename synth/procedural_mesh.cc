#include "synth/procedural_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>

namespace bopeval {
namespace {

// (e1, e2) spanning the plane orthogonal to coordinate axis `axis`, with e1 x e2 = e_axis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> RadialBasis(int axis) {
  const Eigen::Vector3d e[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                Eigen::Vector3d::UnitZ()};
  return {e[(axis + 1) % 3], e[(axis + 2) % 3]};
}

// cos and sin of 2 pi k / n, computed so that angles related by the symmetries of the n-gon
// (k -> n - k, k -> n/2 - k) give exactly related values.
std::pair<double, double> RingCosSin(int k, int n) {
  k %= n;
  if (2 * k > n) {
    const auto [c, s] = RingCosSin(n - k, n);
    return {c, -s};
  }
  if (n % 2 == 0 && 4 * k > n) {
    // angle = pi - 2 pi (n/2 - k) / n
    const auto [c, s] = RingCosSin(n / 2 - k, n);
    return {-c, s};
  }
  const double a = 2.0 * std::numbers::pi * k / n;
  return {std::cos(a), std::sin(a)};
}

}  // namespace

void TriMesh::Append(const TriMesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Eigen::Vector3i& f : other.faces) faces.emplace_back(f.array() + base);
}

void TriMesh::Quantize(double quantum) {
  for (Eigen::Vector3d& v : vertices) {
    for (int c = 0; c < 3; ++c) {
      // q / round(1 / quantum) is the double nearest to the decimal q * quantum for
      // quantum = 10^-n (10^n is exact), so the PLY text parses back to this value.
      const double q = std::round(v[c] / quantum);
      v[c] = q == 0.0 ? 0.0 : q / std::round(1.0 / quantum);  // no -0.0
    }
  }
}

ObjectModel TriMesh::ToModel(int obj_id) const {
  ObjectModel m;
  m.obj_id = obj_id;
  m.vertices.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (size_t i = 0; i < vertices.size(); ++i)
    m.vertices.col(static_cast<Eigen::Index>(i)) = vertices[i];
  m.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (size_t i = 0; i < faces.size(); ++i) m.faces.col(static_cast<Eigen::Index>(i)) = faces[i];
  return m;
}

TriMesh RevolveProfile(const std::vector<Eigen::Vector2d>& profile, int segments, int axis,
                       const Eigen::Vector3d& offset) {
  if (profile.size() < 2 || segments < 3 || axis < 0 || axis > 2)
    throw std::invalid_argument("RevolveProfile: need >= 2 profile points, >= 3 segments");
  const auto [e1, e2] = RadialBasis(axis);
  Eigen::Vector3d ea = Eigen::Vector3d::Zero();
  ea[axis] = 1.0;
  TriMesh mesh;
  // ring[i][k]: vertex index of profile point i at angle k (poles: the same index for all k).
  std::vector<std::vector<int>> ring(profile.size());
  for (size_t i = 0; i < profile.size(); ++i) {
    const double r = profile[i].x(), h = profile[i].y();
    if (r == 0.0) {
      ring[i].assign(segments, mesh.AddVertex(offset + h * ea));
      continue;
    }
    ring[i].resize(segments);
    for (int k = 0; k < segments; ++k) {
      const auto [c, s] = RingCosSin(k, segments);
      ring[i][k] = mesh.AddVertex(offset + r * (c * e1 + s * e2) + h * ea);
    }
  }
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const bool pole0 = profile[i].x() == 0.0, pole1 = profile[i + 1].x() == 0.0;
    if (pole0 && pole1) continue;
    for (int k = 0; k < segments; ++k) {
      const int k1 = (k + 1) % segments;
      const int a = ring[i][k], b = ring[i][k1], c = ring[i + 1][k1], d = ring[i + 1][k];
      if (pole0) {
        mesh.AddTriangle(a, c, d);
      } else if (pole1) {
        mesh.AddTriangle(a, b, c);
      } else {
        mesh.AddQuad(a, b, c, d);
      }
    }
  }
  return mesh;
}

TriMesh VoxelSurface(const std::vector<double>& xs, const std::vector<double>& ys,
                     const std::vector<double>& zs,
                     const std::function<bool(int, int, int)>& filled) {
  const int n[3] = {static_cast<int>(xs.size()) - 1, static_cast<int>(ys.size()) - 1,
                    static_cast<int>(zs.size()) - 1};
  if (n[0] < 1 || n[1] < 1 || n[2] < 1) throw std::invalid_argument("VoxelSurface: empty grid");
  auto solid = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
    return filled(i, j, k);
  };
  TriMesh mesh;
  std::map<std::tuple<int, int, int>, int> lattice;
  auto vertex = [&](int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    auto it = lattice.find(key);
    if (it != lattice.end()) return it->second;
    const int id = mesh.AddVertex(Eigen::Vector3d(xs[i], ys[j], zs[k]));
    lattice.emplace(key, id);
    return id;
  };
  // Faces orthogonal to axis a at lattice plane p, between cells p-1 and p.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int p = 0; p <= n[a]; ++p) {
      for (int u = 0; u < n[b]; ++u) {
        for (int w = 0; w < n[c]; ++w) {
          int lo[3], hi[3];
          lo[a] = p - 1;
          hi[a] = p;
          lo[b] = hi[b] = u;
          lo[c] = hi[c] = w;
          const bool s_lo = solid(lo[0], lo[1], lo[2]), s_hi = solid(hi[0], hi[1], hi[2]);
          if (s_lo == s_hi) continue;
          // Corners (u, w), (u+1, w), (u+1, w+1), (u, w+1) in the (b, c) plane: e_b x e_c = e_a.
          int ids[4];
          const int du[4] = {0, 1, 1, 0}, dw[4] = {0, 0, 1, 1};
          for (int q = 0; q < 4; ++q) {
            int idx[3];
            idx[a] = p;
            idx[b] = u + du[q];
            idx[c] = w + dw[q];
            ids[q] = vertex(idx[0], idx[1], idx[2]);
          }
          if (s_lo) {  // outward normal +e_a
            mesh.AddQuad(ids[0], ids[1], ids[2], ids[3]);
          } else {
            mesh.AddQuad(ids[0], ids[3], ids[2], ids[1]);
          }
        }
      }
    }
  }
  return mesh;
}

TriMesh IcoSphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh mesh;
  const double base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                              {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                              {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& v : base) mesh.AddVertex(Eigen::Vector3d(v[0], v[1], v[2]).normalized());
  std::vector<Eigen::Vector3i> faces = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int id = mesh.AddVertex((mesh.vertices[a] + mesh.vertices[b]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(faces.size() * 4);
    for (const Eigen::Vector3i& f : faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.emplace_back(f[0], ab, ca);
      next.emplace_back(f[1], bc, ab);
      next.emplace_back(f[2], ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    faces = std::move(next);
  }
  mesh.faces = faces;
  return mesh;
}

TriMesh Tube(const std::vector<Eigen::Vector3d>& path, double radius, int sides) {
  if (path.size() < 2 || sides < 3) throw std::invalid_argument("Tube: need >= 2 path points");
  TriMesh mesh;
  const int m = static_cast<int>(path.size());
  // Parallel-transported frame along the path.
  Eigen::Vector3d tangent = (path[1] - path[0]).normalized();
  Eigen::Vector3d normal = tangent.unitOrthogonal();
  std::vector<std::vector<int>> rings(m);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d t_new = i == 0       ? tangent
                                  : i == m - 1 ? (path[i] - path[i - 1]).normalized()
                                               : (path[i + 1] - path[i - 1]).normalized();
    const Eigen::Vector3d axis = tangent.cross(t_new);
    if (axis.norm() > 1e-12) {
      const double angle = std::atan2(axis.norm(), tangent.dot(t_new));
      normal = Eigen::AngleAxisd(angle, axis.normalized()) * normal;
    }
    tangent = t_new;
    const Eigen::Vector3d binormal = tangent.cross(normal);
    rings[i].resize(sides);
    for (int k = 0; k < sides; ++k) {
      const auto [c, s] = RingCosSin(k, sides);
      rings[i][k] = mesh.AddVertex(path[i] + radius * (c * normal + s * binormal));
    }
  }
  // Side quads: the angle increases about +tangent ((e_r, e_phi, t) right-handed), so
  // (k, k+1, next k+1, next k) has the outward normal e_phi x t = e_r.
  for (int i = 0; i + 1 < m; ++i) {
    for (int k = 0; k < sides; ++k) {
      const int k1 = (k + 1) % sides;
      mesh.AddQuad(rings[i][k], rings[i][k1], rings[i + 1][k1], rings[i + 1][k]);
    }
  }
  const int p0 = mesh.AddVertex(path.front());
  const int p1 = mesh.AddVertex(path.back());
  for (int k = 0; k < sides; ++k) {
    const int k1 = (k + 1) % sides;
    mesh.AddTriangle(p0, rings[0][k1], rings[0][k]);
    mesh.AddTriangle(p1, rings[m - 1][k], rings[m - 1][k1]);
  }
  return mesh;
}

ModelInfo ComputeModelGeometry(const ObjectModel& model) {
  ModelInfo info;
  const auto& v = model.vertices;
  if (v.cols() == 0) throw std::invalid_argument("ComputeModelGeometry: no vertices");
  const Eigen::Vector3d mn = v.rowwise().minCoeff(), mx = v.rowwise().maxCoeff();
  info.min = mn;
  info.size = mx - mn;
  double best = 0.0;
  const Eigen::Index n = v.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double xi = v(0, i), yi = v(1, i), zi = v(2, i);
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double dx = xi - v(0, j), dy = yi - v(1, j), dz = zi - v(2, j);
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > best) best = d2;
    }
  }
  info.diameter = std::sqrt(best);
  return info;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> VertexNormals(const ObjectModel& model) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> n =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, model.vertices.cols());
  for (Eigen::Index f = 0; f < model.faces.cols(); ++f) {
    const Eigen::Vector3i idx = model.faces.col(f);
    const Eigen::Vector3d a = model.vertices.col(idx[0]), b = model.vertices.col(idx[1]),
                          c = model.vertices.col(idx[2]);
    const Eigen::Vector3d fn = (b - a).cross(c - a);  // |fn| = 2 * area
    for (int k = 0; k < 3; ++k) n.col(idx[k]) += fn;
  }
  for (Eigen::Index i = 0; i < n.cols(); ++i) {
    const double len = n.col(i).norm();
    if (len > 0) n.col(i) /= len;
  }
  return n;
}

std::string SynthShapeName(SynthShape s) {
  switch (s) {
    case SynthShape::kCup:
      return "cup";
    case SynthShape::kBox:
      return "box";
    case SynthShape::kBracket:
      return "bracket";
    case SynthShape::kStone:
      return "stone";
    case SynthShape::kMug:
      return "mug";
    case SynthShape::kCylinder:
      return "cylinder";
  }
  return "?";
}

SynthShape SynthShapeOf(int obj_id) {
  if (obj_id < 1) throw std::invalid_argument("SynthShapeOf: obj_id must be >= 1");
  static const SynthShape kCycle[6] = {SynthShape::kCup,   SynthShape::kBox, SynthShape::kBracket,
                                       SynthShape::kStone, SynthShape::kMug, SynthShape::kCylinder};
  return kCycle[(obj_id - 1) % 6];
}

namespace {

// Points from a to b (excluding a, including b), n steps.
void AppendSegment(std::vector<Eigen::Vector2d>* prof, const Eigen::Vector2d& b, int n) {
  const Eigen::Vector2d a = prof->back();
  for (int i = 1; i <= n; ++i) prof->push_back(a + (b - a) * (static_cast<double>(i) / n));
}

// Closed cup profile about the axis: bottom centre -> outer bottom edge -> outer wall -> rim
// -> inner wall -> inner floor centre.
std::vector<Eigen::Vector2d> CupProfile(double r_bottom, double r_top, double z0, double height,
                                        double wall, double floor) {
  std::vector<Eigen::Vector2d> p = {{0.0, z0}};
  AppendSegment(&p, {r_bottom, z0}, 4);
  AppendSegment(&p, {r_top, z0 + height}, 12);
  AppendSegment(&p, {r_top - wall, z0 + height}, 2);
  AppendSegment(&p, {r_bottom - wall, z0 + floor}, 11);
  AppendSegment(&p, {0.0, z0 + floor}, 4);
  return p;
}

std::vector<double> Lattice(double lo, double hi, int cells) {
  std::vector<double> v(cells + 1);
  const double c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  // c + h * (2 i - cells) / cells: symmetric about c up to rounding.
  for (int i = 0; i <= cells; ++i) v[i] = c + h * (2.0 * i - cells) / cells;
  return v;
}

Eigen::Matrix4d HalfTurn(int axis, const Eigen::Vector3d& centre) {
  // Rotation by pi about the coordinate axis through centre: x -> R x + (c - R c).
  Eigen::Matrix3d R = -Eigen::Matrix3d::Identity();
  R(axis, axis) = 1.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = centre - R * centre;
  return T;
}

}  // namespace

SynthObject MakeSynthObject(int obj_id) {
  const SynthShape shape = SynthShapeOf(obj_id);
  const int variant = (obj_id - 1) / 6;
  const double s = 1.0 + 0.25 * variant;  // uniform scale of repeated kinds
  SynthObject obj;
  obj.obj_id = obj_id;
  obj.shape = shape;
  TriMesh mesh;
  std::vector<Eigen::Matrix4d> discrete;
  std::vector<ContinuousSymmetry> continuous;
  switch (shape) {
    case SynthShape::kCup: {
      const int segments = 48;
      const Eigen::Vector3d offset(9.0 * s, -3.75 * s, 0.0);
      mesh = RevolveProfile(CupProfile(26 * s, 34 * s, -38 * s, 74 * s, 3.5 * s, 6 * s), segments,
                            2, offset);
      continuous.push_back({Eigen::Vector3d::UnitZ(), offset});
      obj.continuous_step = 2.0 * std::numbers::pi / segments;
      obj.colour = {0.85, 0.25, 0.2};
      break;
    }
    case SynthShape::kBox: {
      const Eigen::Vector3d c(3.2 * s, -7.5 * s, 7.7 * s), h(48.5 * s, 30.5 * s, 19.5 * s);
      const int cells[3] = {20, 12, 8};
      mesh = VoxelSurface(Lattice(c.x() - h.x(), c.x() + h.x(), cells[0]),
                          Lattice(c.y() - h.y(), c.y() + h.y(), cells[1]),
                          Lattice(c.z() - h.z(), c.z() + h.z(), cells[2]),
                          [](int, int, int) { return true; });
      for (int a = 0; a < 3; ++a) discrete.push_back(HalfTurn(a, c));
      obj.colour = {0.2, 0.45, 0.85};
      break;
    }
    case SynthShape::kBracket: {
      // L-shaped plate: a long arm along x (7 cells thick), a shorter, thinner arm along y,
      // a square hole through the long arm and a notch at the end of the short arm.
      const double cell = 4.0 * s;
      std::vector<double> xs(25), ys(19), zs(8);
      for (int i = 0; i < 25; ++i) xs[i] = -44 * s + cell * i;
      for (int j = 0; j < 19; ++j) ys[j] = -30 * s + cell * j;
      for (int k = 0; k < 8; ++k) zs[k] = -12 * s + cell * k;
      mesh = VoxelSurface(xs, ys, zs, [](int i, int j, int k) {
        const bool arm_a = j < 5;
        const bool arm_b = i < 6 && k < 4;
        const bool hole = i >= 15 && i < 18 && j >= 1 && j < 4;
        const bool notch = i >= 3 && j >= 15 && k >= 2;
        return (arm_a || arm_b) && !hole && !notch;
      });
      obj.colour = {0.3, 0.75, 0.3};
      break;
    }
    case SynthShape::kStone: {
      mesh = IcoSphere(4);
      const Eigen::Vector3d semi(60 * s, 45 * s, 17 * s), shift(2.0 * s, -1.0 * s, 0.5 * s);
      for (Eigen::Vector3d& v : mesh.vertices) {
        const Eigen::Vector3d u = v;
        const double f = 0.10 * std::sin(3.1 * u.x() + 1.3 * u.y() + 0.4) +
                         0.07 * std::sin(-1.7 * u.x() + 2.9 * u.z() + 1.1) +
                         0.05 * std::sin(2.3 * u.y() - 3.7 * u.z() + 2.0) + 0.06 * u.x() * u.y();
        v = semi.cwiseProduct(u) * (1.0 + f) + shift;
      }
      obj.colour = {0.75, 0.7, 0.35};
      break;
    }
    case SynthShape::kMug: {
      const double r = 36 * s, z0 = -44 * s, height = 88 * s, wall = 4 * s;
      mesh =
          RevolveProfile(CupProfile(r, r, z0, height, wall, 6 * s), 40, 2, Eigen::Vector3d::Zero());
      // Handle: half an ellipse in the xz plane, its ends buried in the wall.
      std::vector<Eigen::Vector3d> path;
      const int n = 20;
      for (int i = 0; i <= n; ++i) {
        const double a = -std::numbers::pi / 2 + std::numbers::pi * i / n;
        path.emplace_back(r - 2 * s + 24 * s * std::cos(a), 0.0, -27 * s * std::sin(a));
      }
      mesh.Append(Tube(path, 6 * s, 14));
      obj.colour = {0.6, 0.35, 0.75};
      break;
    }
    case SynthShape::kCylinder: {
      const int segments = 64;
      const double r = 31 * s, hh = 35 * s;
      std::vector<Eigen::Vector2d> p = {{0.0, -hh}};
      AppendSegment(&p, {r, -hh}, 4);
      AppendSegment(&p, {r, hh}, 14);
      AppendSegment(&p, {0.0, hh}, 4);
      mesh = RevolveProfile(p, segments, 1, Eigen::Vector3d::Zero());
      continuous.push_back({Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()});
      discrete.push_back(HalfTurn(2, Eigen::Vector3d::Zero()));
      obj.continuous_step = 2.0 * std::numbers::pi / segments;
      obj.colour = {0.2, 0.75, 0.8};
      break;
    }
  }
  if (variant > 0) obj.colour *= 1.0 / (1.0 + 0.3 * variant);
  mesh.Quantize();
  obj.model = mesh.ToModel(obj_id);
  obj.normals = VertexNormals(obj.model);
  obj.info = ComputeModelGeometry(obj.model);
  obj.info.symmetries_discrete = discrete;
  obj.info.symmetries_continuous = continuous;
  obj.centre = obj.info.min + 0.5 * obj.info.size;
  obj.radius = (obj.model.vertices.colwise() - obj.centre).colwise().norm().maxCoeff();
  return obj;
}

}  // namespace bopeval
