#pragma once
// An exact k-d tree (nanoflann) over a vector of float points, for every k-NN search of the
// project (the k-NN change classifier, the pass registration). The vector must outlive the
// tree and stay unchanged while it is used.

#include <Eigen/Core>
#include <cstdint>
#include <nanoflann.hpp>
#include <vector>

namespace changemon {

struct PointCloudAdaptor {
  const std::vector<Eigen::Vector3f>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*pts)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using PointKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloudAdaptor>,
                                        PointCloudAdaptor, 3, uint32_t>;

}  // namespace changemon
