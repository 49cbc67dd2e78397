// The PLY reader behind LoadPlyModel (dataset/model.h).
#pragma once

#include <Eigen/Core>
#include <filesystem>

namespace bopeval {

struct PlyMesh {
  Eigen::Matrix<double, 3, Eigen::Dynamic> vertices;  // file order; ASCII text read as float64
  Eigen::Matrix<int, 3, Eigen::Dynamic> faces;        // triangles, indices checked
};

// ASCII, binary little- or big-endian PLY. Throws InputError (file, header line, element) for
// anything malformed: unknown header lines or types, counts the file cannot hold, short or
// long rows, non-numbers, non-finite coordinates, faces that are not triangles, indices out of
// range. Memory is bounded by a small multiple of the file's size.
PlyMesh ReadPlyMesh(const std::filesystem::path& path);

}  // namespace bopeval
