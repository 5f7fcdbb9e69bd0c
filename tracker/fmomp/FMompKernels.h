#pragma once

// Internal to tracker/fmomp/FMomp*.cpp (not installed): the fixed-size types and the
// allocation-free kernels the F-MOMP translation units share.
#include <algorithm>
#include <complex>

#include <Eigen/Core>

#include "channel/radio/Constants.h"

namespace canyon::tracker::fmomp_kernels {

using cd = std::complex<double>;
using MapC = Eigen::Map<Eigen::MatrixXcd>;
using ConstMapC = Eigen::Map<const Eigen::MatrixXcd>;
/// N_s x M, Q x N_s, N_s x N_s and N_s x 1 with N_s fixed at compile time when NS > 0.
template <int NS>
using ColsNS = Eigen::Matrix<cd, NS, Eigen::Dynamic>;
template <int NS>
using RowsNS = Eigen::Matrix<cd, Eigen::Dynamic, NS>;
/// Largest N_s of the dynamic-size kernels (stack storage, no heap).
inline constexpr int kMaxStreams = 16;
template <int NS>
using SquareNS = Eigen::Matrix<cd, NS, NS, 0, NS == Eigen::Dynamic ? kMaxStreams : NS,
                               NS == Eigen::Dynamic ? kMaxStreams : NS>;
template <int NS>
using VectorNS = Eigen::Matrix<cd, NS, 1, 0, NS == Eigen::Dynamic ? kMaxStreams : NS, 1>;

/// [a(f)]_n = exp(-j pi n f) into `out` (conjugated when `conj`).
inline void steer1d(double spatial_frequency, bool conj, cd* out, int n) {
  // By recurrence, [a]_i = [a]_{i-1} exp(-j pi f): relative error ~ i eps for the <= 24
  // elements of an array dimension, without a sincos per element.
  const double sign = conj ? 1.0 : -1.0;
  const cd step = std::polar(1.0, sign * kPi * spatial_frequency);
  cd value(1.0, 0.0);
  for (int i = 0; i < n; ++i) {
    out[i] = value;
    value *= step;
  }
}

/// out = l^T a as blocked matrix products over chunks of at most 256 rows of `out`, so that
/// Eigen's packing buffers stay small enough for the stack (no heap allocation).
template <typename Rhs>
void transposedProduct(const ConstMapC& l, const Rhs& a, MapC* out) {
  constexpr Eigen::Index kChunk = 256;
  const Eigen::Index total = l.cols();
  for (Eigen::Index start = 0; start < total; start += kChunk) {
    const Eigen::Index n = std::min(kChunk, total - start);
    out->middleRows(start, n).noalias() = l.middleCols(start, n).transpose().lazyProduct(a);
  }
}

/// out = a^H b (Adjoint; for real scalars the transpose) or a^T b, computed as coefficient-wise
/// (lazy) products of column blocks of a and b that fit in the L2 cache. Never Eigen's GEMM:
/// that one may parallelise itself with OpenMP when called outside a parallel region
/// (nondeterministic blocking, thread spin-up per call) and allocates its packing buffers on
/// the heap for large sizes.
template <bool Adjoint, typename A, typename B, typename Out>
void blockedProduct(const A& a, const B& b, Out* out) {
  constexpr Eigen::Index kBlock = 16;
  for (Eigen::Index c = 0; c < out->cols(); c += kBlock) {
    const Eigen::Index nc = std::min(kBlock, out->cols() - c);
    for (Eigen::Index r = 0; r < out->rows(); r += kBlock) {
      const Eigen::Index nr = std::min(kBlock, out->rows() - r);
      if constexpr (Adjoint) {
        out->block(r, c, nr, nc).noalias() =
            a.middleCols(r, nr).adjoint().lazyProduct(b.middleCols(c, nc));
      } else {
        out->block(r, c, nr, nc).noalias() =
            a.middleCols(r, nr).transpose().lazyProduct(b.middleCols(c, nc));
      }
    }
  }
}

}  // namespace canyon::tracker::fmomp_kernels
