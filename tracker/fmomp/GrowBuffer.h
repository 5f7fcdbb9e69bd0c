#pragma once

#include <Eigen/Core>

// Grow-only storage for workspace matrices. Views are Eigen::Maps over the storage, so once the
// storage has reached its working size (warm-up) taking views never allocates. Reserving more
// invalidates earlier views.
namespace canyon::tracker {

template <typename Scalar>
class GrowBuffer {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  void reserve(Eigen::Index size) {
    if (data_.size() < size) data_.resize(size);
  }
  /// rows x cols view of the first rows * cols entries; reserves them first.
  Eigen::Map<Matrix> view(Eigen::Index rows, Eigen::Index cols) {
    reserve(rows * cols);
    return Eigen::Map<Matrix>(data_.data(), rows, cols);
  }
  /// rows x cols view starting at entry `offset` (no reserve: the caller reserved enough).
  Eigen::Map<Matrix> viewAt(Eigen::Index offset, Eigen::Index rows, Eigen::Index cols) {
    return Eigen::Map<Matrix>(data_.data() + offset, rows, cols);
  }
  Scalar* data() { return data_.data(); }
  const Scalar* data() const { return data_.data(); }
  Eigen::Index capacity() const { return data_.size(); }

 private:
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> data_;
};

}  // namespace canyon::tracker
