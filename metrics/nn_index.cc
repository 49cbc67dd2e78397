#include "metrics/nn_index.h"

#include <nanoflann.hpp>

namespace bopeval {
// A named namespace, not an anonymous one: ModelNnIndex::Impl holds these types, and in a
// unity build (where this file is included into another) GCC warns about a class with members
// of anonymous-namespace types (-Wsubobject-linkage).
namespace nn_index_internal {

struct Cloud {
  Eigen::Matrix<double, 3, Eigen::Dynamic> pts;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(pts.cols()); }
  double kdtree_get_pt(size_t i, size_t d) const {
    return pts(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

}  // namespace nn_index_internal
using nn_index_internal::Cloud;
using nn_index_internal::Tree;

struct ModelNnIndex::Impl {
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

ModelNnIndex::ModelNnIndex(const Eigen::Matrix<double, 3, Eigen::Dynamic>& vertices)
    : impl_(std::make_unique<Impl>()) {
  impl_->cloud.pts = vertices;
  impl_->tree =
      std::make_unique<Tree>(3, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  impl_->tree->buildIndex();
}

ModelNnIndex::~ModelNnIndex() = default;

Eigen::Index ModelNnIndex::Nearest(const Eigen::Vector3d& q) const {
  size_t idx = 0;
  double dist_sq = 0;
  nanoflann::KNNResultSet<double> rs(1);
  rs.init(&idx, &dist_sq);
  const double qq[3] = {q.x(), q.y(), q.z()};
  impl_->tree->findNeighbors(rs, qq, nanoflann::SearchParams(10));
  return static_cast<Eigen::Index>(idx);
}

}  // namespace bopeval
