// Exact nearest-neighbour search over a model's vertices (nanoflann k-d tree),
// built once per model in model coordinates and shared by all threads.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace bopeval {

class ModelNnIndex {
 public:
  explicit ModelNnIndex(const Eigen::Matrix<double, 3, Eigen::Dynamic>& vertices);
  ~ModelNnIndex();
  ModelNnIndex(const ModelNnIndex&) = delete;
  ModelNnIndex& operator=(const ModelNnIndex&) = delete;

  // Index of the vertex nearest to q (model frame). Thread-safe.
  Eigen::Index Nearest(const Eigen::Vector3d& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bopeval
