// Eigen's allocation guard: with it defined, Eigen::internal::set_is_malloc_allowed(false)
// makes any heap allocation by Eigen in this file fail an assertion (the no-allocation test of
// a tracking step relies on it). Allocation stays allowed by default.
#define EIGEN_RUNTIME_NO_MALLOC

// F-MOMP's tracking sweeps: the reduced dictionaries around the priors with their factor
// tables (Alg. 1 lines 4-14) and the alternating maximisation over them (lines 15-21).
#include "tracker/fmomp/FMomp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "channel/radio/Ura.h"
#include "tracker/common/OptionCheck.h"
#include "tracker/fmomp/FMompKernels.h"

namespace canyon::tracker {
using namespace fmomp_kernels;  // NOLINT: the shared kernels and types

// ---------------------------------------------------------------------------------------------
// Reduced dictionaries and their factor tables (Alg. 1 lines 4-14)

void FMomp::setWindows(const Support& centre, const std::array<int, kNumDims>& stride,
                       const std::array<int, kNumDims>& half) {
  for (int k = 0; k < kNumDims; ++k) {
    int n = 0;
    for (int i = -half[k]; i <= half[k]; ++i) {
      const int j = centre[k] + stride[k] * i;
      if (j < grid_.lo(k) || j > grid_.hi(k)) continue;
      if (i == 0) centre_pos_[k] = n;
      cand_[k][n++] = j;
    }
    ncand_[k] = n;
    pos_[k] = centre_pos_[k];
  }
  stride_ = stride;
  // Window steering matrices: conj(a(v)), conj(a(u)) at the BS (zeta^F = F^T conj(a_t)),
  // a(v), a(u) at the ego array (zeta^W = breve W^H a_r).
  const int elements[kNumDims] = {0, bs_shape_.columns, bs_shape_.rows, ego_shape_.columns,
                                  ego_shape_.rows};
  for (int k = 1; k < kNumDims; ++k) {
    cd* a = steer_[k].data();
    for (int p = 0; p < ncand_[k]; ++p) {
      steer1d(grid_.spatialFrequency(cand_[k][p]), k <= kAodEl, a + p * elements[k], elements[k]);
    }
  }
  ++generation_;
  for (auto& v : resp1d_valid_) v.fill(false);
  std::fill_n(zf_valid_.begin(), ncand_[kAodAz] * ncand_[kAodEl], false);
  std::fill_n(zw_valid_.begin(), ncand_[kAoaAz] * ncand_[kAoaEl], false);
}

bool FMomp::onWindowEdge() const {
  for (int k = 0; k < kNumDims; ++k) {
    const int n = ncand_[k];
    if (n <= 1) continue;
    if (pos_[k] == 0 && cand_[k][0] - stride_[k] >= grid_.lo(k)) return true;
    if (pos_[k] == n - 1 && cand_[k][n - 1] + stride_[k] <= grid_.hi(k)) return true;
  }
  return false;
}

const cd* FMomp::zfEntry(int p2, int p3) const {
  return zf_table_.data() + static_cast<Eigen::Index>(p3 * ncand_[kAodAz] + p2) * mns_;
}

const double* FMomp::zwSqEntry(int p4, int p5) const {
  return zw_sq_table_.data() + static_cast<Eigen::Index>(p5 * ncand_[kAoaAz] + p4) * m_;
}

const cd* FMomp::zwEntry(int p4, int p5) const {
  return zw_table_.data() + static_cast<Eigen::Index>(p5 * ncand_[kAoaAz] + p4) * mns_;
}

void FMomp::storeZwNorms(int e) {
  const ConstMapC zw(zw_table_.data() + static_cast<Eigen::Index>(e) * mns_, ns_, m_);
  Eigen::Map<Eigen::VectorXd>(zw_sq_table_.data() + static_cast<Eigen::Index>(e) * m_, m_) =
      zw.colwise().squaredNorm().transpose();
}

void FMomp::ensureLine(int dim, int p) {
  // The table line of one fixed window atom p of `dim`: every atom of the other dimension of
  // the same side (zeta^F: AoD az / el at the BS, zeta^W: AoA az / el at the ego array).
  const bool bs_side = dim == kAodAz || dim == kAodEl;
  const int az = bs_side ? kAodAz : kAoaAz;
  const int el = bs_side ? kAodEl : kAoaEl;
  const int other = dim == az ? el : az;
  const int n_az = ncand_[az];
  const int n_other = ncand_[other];
  std::array<bool, kMaxWindow* kMaxWindow>& valid = bs_side ? zf_valid_ : zw_valid_;
  const auto entry = [&](int q) { return dim == az ? q * n_az + p : p * n_az + q; };
  bool all_valid = true;
  for (int q = 0; q < n_other; ++q) all_valid &= valid[entry(q)];
  if (all_valid) return;
  ++stats_.line_fills;
  if (separable_) {
    for (int q = 0; q < n_other; ++q) {
      const int p_az = dim == az ? p : q;
      const int p_el = dim == az ? q : p;
      if (bs_side) {
        separableZf(p_az, p_el);
      } else {
        separableZw(p_az, p_el);
      }
    }
    return;
  }
  // Full matrices: L[mn n_other + i] = sum_k X(i n_fixed + k, mn) s_k (X = F, or breve W
  // conjugated), s the fixed atom's 1-D steering vector; element (c, r) of column mn sits at
  // c rows + r in X, at r cols + c in its permuted copy (lines of fixed horizontal atom). Then
  // entry (fixed, q) = sum_i L[mn n_other + i] s'_{q, i} for the window atoms s'_q of `other`.
  const radio::UraShape& shape = bs_side ? bs_shape_ : ego_shape_;
  const int n_fixed = dim == az ? shape.columns : shape.rows;
  const int n_free = dim == az ? shape.rows : shape.columns;
  const cd* x = dim == az ? (bs_side ? ft_.data() : wt_.data()) : (bs_side ? f_ : w_);
  steer1d(grid_.spatialFrequency(cand_[dim][p]), bs_side, steer_1d_.data(), n_fixed);
  const ConstMapC xm(x, n_fixed, static_cast<Eigen::Index>(n_free) * mns_);
  MapC line = line_.viewAt(0, static_cast<Eigen::Index>(n_free) * mns_, 1);
  if (bs_side) {
    line.noalias() = xm.transpose() * steer_1d_.head(n_fixed);  // zeta^F = F^T conj(a_t)
  } else {
    line.noalias() = xm.adjoint() * steer_1d_.head(n_fixed);  // zeta^W = breve W^H a_r
  }
  const ConstMapC l(line.data(), n_free, mns_);
  MapC tmp = entries_.viewAt(0, mns_, n_other);
  transposedProduct(l, steer_[other].viewAt(0, n_free, n_other), &tmp);
  GrowBuffer<cd>& table = bs_side ? zf_table_ : zw_table_;
  for (int q = 0; q < n_other; ++q) {
    const int e = entry(q);
    if (valid[e]) continue;
    table.viewAt(static_cast<Eigen::Index>(e) * mns_, mns_, 1) = tmp.col(q);
    if (bs_side) {
      zf_q_key_[e] = -1;
    } else {
      storeZwNorms(e);
    }
    valid[e] = true;
  }
}

const cd* FMomp::response1d(int dim, int p) {
  cd* out = resp1d_[dim].data() + static_cast<Eigen::Index>(p) * mns_;
  if (resp1d_valid_[dim][p]) return out;
  // Every atom of the window at once (one product instead of a matrix-vector product each):
  // h = F_h^T conj(a(v)), v = F_v^T conj(a(u)) at the BS, W_h^H a(v), W_v^H a(u) at the ego.
  const int n = ncand_[dim];
  MapC all = resp1d_[dim].viewAt(0, mns_, n);
  // Per dimension: its factor matrix and the elements along it (steer_'s atom length).
  const cd* factor[kNumDims] = {nullptr, fh_, fv_, wh_, wv_};
  const int elements[kNumDims] = {0, bs_shape_.columns, bs_shape_.rows, ego_shape_.columns,
                                  ego_shape_.rows};
  const ConstMapC x(factor[dim], elements[dim], mns_);
  if (dim <= kAodEl) {
    blockedProduct<false>(x, steer_[dim].viewAt(0, elements[dim], n), &all);
  } else {
    blockedProduct<true>(x, steer_[dim].viewAt(0, elements[dim], n), &all);
  }
  std::fill_n(resp1d_valid_[dim].begin(), n, true);
  return out;
}

void FMomp::separableZf(int p2, int p3) {
  const int e = p3 * ncand_[kAodAz] + p2;
  if (zf_valid_[e]) return;
  const Eigen::Map<const Eigen::VectorXcd> h(response1d(kAodAz, p2), mns_);
  const Eigen::Map<const Eigen::VectorXcd> v(response1d(kAodEl, p3), mns_);
  zf_table_.viewAt(static_cast<Eigen::Index>(e) * mns_, mns_, 1) = h.cwiseProduct(v);
  zf_valid_[e] = true;
  zf_q_key_[e] = -1;
}

void FMomp::separableZw(int p4, int p5) {
  const int e = p5 * ncand_[kAoaAz] + p4;
  if (zw_valid_[e]) return;
  const Eigen::Map<const Eigen::VectorXcd> h(response1d(kAoaAz, p4), mns_);
  const Eigen::Map<const Eigen::VectorXcd> v(response1d(kAoaEl, p5), mns_);
  cd* out = zw_table_.data() + static_cast<Eigen::Index>(e) * mns_;
  Eigen::Map<Eigen::VectorXcd>(out, mns_) = h.cwiseProduct(v);
  whiten(out, out);
  storeZwNorms(e);
  zw_valid_[e] = true;
}

void FMomp::whiten(const cd* x, cd* out) const {
  // L_m^{-1} is lower triangular: row n only needs x_m[0..n], so in place works bottom-up.
  for (int m = 0; m < m_; ++m) {
    const Eigen::Index c = static_cast<Eigen::Index>(m) * ns_;
    const cd* l = l_inv_ + c * ns_;  // column-major N_s x N_s block
    for (int n = ns_ - 1; n >= 0; --n) {
      cd sum(0.0, 0.0);
      for (int k = 0; k <= n; ++k) sum += l[static_cast<Eigen::Index>(k) * ns_ + n] * x[c + k];
      out[c + n] = sum;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Alternating maximisation (Alg. 1 lines 15-21) of |xi_j^H gamma_res| / ||xi_j||, where
//   xi_j^H gamma_res = sum_m sum_q conj(c_{q,m}) zeta^W_m^H r_m[q],   c_m = Xi^S zeta^F_m,
//   ||xi_j||^2      = sum_m ||c_m||^2 ||zeta^W_m||^2 = sum_m (zeta^F_m^H K zeta^F_m) beta_m,
// K = Xi^S^H Xi^S, beta_m = ||zeta^W_m||^2, r_m[q] the residual's column (q, m).

bool FMomp::excluded(const Support& j) const {
  for (int s = 0; s < num_selected_; ++s) {
    if (selected_[s] == j) return true;
  }
  return false;
}

template <int NS>
void FMomp::computeUt(const cd* zw_ptr) {
  // Cached per (generation, j_4, j_5): the delay sweep and both AoD sweeps of a round share it.
  const std::array<int, 3> key{generation_, cand_[kAoaAz][pos_[kAoaAz]],
                               cand_[kAoaEl][pos_[kAoaEl]]};
  if (key == ut_key_) return;
  ut_key_ = key;
  // ut(:, m) = R_m^T conj(zeta^W_m): ut(q, m) = zeta^W_m^H r_m[q]; beta_m = ||zeta^W_m||^2.
  const Eigen::Map<const ColsNS<NS>> zw(zw_ptr, ns_, m_);
  const Eigen::Map<const ColsNS<NS>> res(res_.data(), ns_, mq_);
  MapC ut = ut_.viewAt(0, nq_, m_);
  Eigen::Map<Eigen::VectorXd> beta(beta_.data(), m_);
  for (int m = 0; m < m_; ++m) {
    ut.col(m).noalias() =
        res.middleCols(static_cast<Eigen::Index>(m) * nq_, nq_).transpose() * zw.col(m).conjugate();
  }
  beta = Eigen::Map<const Eigen::VectorXd>(zwSqEntry(pos_[kAoaAz], pos_[kAoaEl]), m_);
}

double FMomp::alternate(Support* j, int max_rounds) {
  double score = 0.0;
  for (int round = 0; round < max_rounds; ++round) {
    ++stats_.rounds;
    bool changed = false;
    for (int k = 0; k < kNumDims; ++k) {  // Alg. 1 line 16: k = 1..5
      double s = 0.0;
      const int p = sweep(k, &s);
      if (p < 0) continue;
      if (p != pos_[k]) changed = true;
      pos_[k] = p;
      score = s;
    }
    // An unchanged round is a fixed point: the remaining rounds would repeat it exactly.
    if (!changed) break;
  }
  for (int k = 0; k < kNumDims; ++k) (*j)[k] = cand_[k][pos_[k]];
  return score;
}

template <int NS>
int FMomp::sweepNs(int dim, double* best_score) {
  switch (dim) {
    case kDelay:
      return sweepDelay<NS>(best_score);
    case kAodAz:
    case kAodEl:
      return sweepAod<NS>(dim, best_score);
    default:
      return sweepAoa<NS>(dim, best_score);
  }
}

int FMomp::sweep(int dim, double* best_score) {
  ++stats_.sweeps;
  // The current zeta^F and zeta^W entries must exist.
  if (!zf_valid_[pos_[kAodEl] * ncand_[kAodAz] + pos_[kAodAz]]) ensureLine(kAodEl, pos_[kAodEl]);
  if (!zw_valid_[pos_[kAoaEl] * ncand_[kAoaAz] + pos_[kAoaAz]]) ensureLine(kAoaEl, pos_[kAoaEl]);
  switch (ns_) {
    case 4:
      return sweepNs<4>(dim, best_score);
    case 2:
      return sweepNs<2>(dim, best_score);
    default:
      return sweepNs<Eigen::Dynamic>(dim, best_score);
  }
}

template <int NS>
int FMomp::sweepDelay(double* best_score) {
  const Eigen::Map<const ColsNS<NS>> zf(zfEntry(pos_[kAodAz], pos_[kAodEl]), ns_, m_);
  computeUt<NS>(zwEntry(pos_[kAoaAz], pos_[kAoaEl]));
  const ConstMapC ut(ut_.data(), nq_, m_);
  const Eigen::Map<const Eigen::VectorXd> beta(beta_.data(), m_);
  // E = U^T conj(Xi^F)^T (Q x N_s): corr(j_1) = sum_{q,n} conj(Xi^S_{j_1}(q, n)) E(q, n).
  Eigen::Map<RowsNS<NS>> e(e_.data(), nq_, ns_);
  e.noalias() = ut * zf.adjoint();
  // Sigma = conj(Xi^F) diag(beta) Xi^F^T: ||xi||^2 = sum_{n,n'} K_{j_1}(n, n') Sigma(n, n').
  SquareNS<NS> sigma = SquareNS<NS>::Zero(ns_, ns_);
  for (int m = 0; m < m_; ++m)
    sigma.noalias() += beta[m] * (zf.col(m).conjugate() * zf.col(m).transpose());

  Support c{};
  for (int k = 0; k < kNumDims; ++k) c[k] = cand_[k][pos_[k]];
  int best = -1;
  double best_value = -1.0;
  // The values at the optimum's grid neighbours, for the sub-grid delay (-1: not evaluated).
  double before_best = -1.0, previous_value = -1.0, after_best = -1.0;
  int previous_atom = std::numeric_limits<int>::min();
  for (int p = 0; p < ncand_[kDelay]; ++p) {
    c[kDelay] = cand_[kDelay][p];
    if (excluded(c)) {
      previous_value = -1.0;
      continue;
    }
    const int d = c[kDelay] - grid_.lo(kDelay);
    const Eigen::Map<const RowsNS<NS>> xs(xisOf(d).data(), nq_, ns_);
    const Eigen::Map<const SquareNS<NS>> k(kOf(d).data(), ns_, ns_);
    const cd corr = xs.conjugate().cwiseProduct(e).sum();
    const double norm2 = k.cwiseProduct(sigma).sum().real();
    // Alg. 1 line 19 on the square: |xi^H gamma_res|^2 / ||xi||^2.
    const double value = norm2 > 0.0 ? std::norm(corr) / norm2 : 0.0;
    const bool adjacent = c[kDelay] == previous_atom + 1;
    if (best >= 0 && p == best + 1) after_best = adjacent ? value : -1.0;
    if (value > best_value) {
      best_value = value;
      best = p;
      before_best = adjacent ? previous_value : -1.0;
      after_best = -1.0;
    }
    previous_value = value;
    previous_atom = c[kDelay];
  }
  *best_score = best_value > 0.0 ? std::sqrt(best_value) : 0.0;
  // Vertex of the parabola through (-1, before), (0, best), (1, after).
  last_delay_offset_ = 0.0;
  const double curvature = before_best - 2.0 * best_value + after_best;
  if (before_best >= 0.0 && after_best >= 0.0 && curvature < 0.0)
    last_delay_offset_ = std::clamp(0.5 * (before_best - after_best) / curvature, -0.5, 0.5);
  return best;
}

template <int NS>
int FMomp::sweepAod(int dim, double* best_score) {
  const int d = cand_[kDelay][pos_[kDelay]] - grid_.lo(kDelay);
  const Eigen::Map<const RowsNS<NS>> xs(xisOf(d).data(), nq_, ns_);
  const Eigen::Map<const SquareNS<NS>> k(kOf(d).data(), ns_, ns_);
  computeUt<NS>(zwEntry(pos_[kAoaAz], pos_[kAoaEl]));
  const ConstMapC ut(ut_.data(), nq_, m_);
  const Eigen::Map<const Eigen::VectorXd> beta(beta_.data(), m_);
  // Wt = conj(Xi^S)^T U^T (N_s x M): corr = sum_{m,n} conj(zeta^F_mn) Wt(n, m).
  Eigen::Map<ColsNS<NS>> wt(wtm_.data(), ns_, m_);
  const std::array<int, 4> key{generation_, cand_[kDelay][pos_[kDelay]],
                               cand_[kAoaAz][pos_[kAoaAz]], cand_[kAoaEl][pos_[kAoaEl]]};
  if (key != wt_key_) {  // shared by the two AoD sweeps of a round
    wt.noalias() = xs.adjoint() * ut;
    wt_key_ = key;
  }
  if (dim == kAodAz) {
    ensureLine(kAodEl, pos_[kAodEl]);
  } else {
    ensureLine(kAodAz, pos_[kAodAz]);
  }

  Support c{};
  for (int i = 0; i < kNumDims; ++i) c[i] = cand_[i][pos_[i]];
  int best = -1;
  double best_value = -1.0;
  for (int p = 0; p < ncand_[dim]; ++p) {
    c[dim] = cand_[dim][p];
    if (excluded(c)) continue;
    const Eigen::Map<const ColsNS<NS>> zf(
        dim == kAodAz ? zfEntry(p, pos_[kAodEl]) : zfEntry(pos_[kAodAz], p), ns_, m_);
    const cd corr = zf.conjugate().cwiseProduct(wt).sum();
    // ||xi||^2 = sum_m beta_m q_m, q_m = zeta^F_m^H K_{j_1} zeta^F_m, cached per entry and j_1.
    const int e =
        dim == kAodAz ? pos_[kAodEl] * ncand_[kAodAz] + p : p * ncand_[kAodAz] + pos_[kAodAz];
    double* q = zf_q_table_.data() + static_cast<Eigen::Index>(e) * m_;
    if (zf_q_key_[e] != c[kDelay]) {
      for (int m = 0; m < m_; ++m) {
        const VectorNS<NS> kz = k * zf.col(m);
        q[m] = zf.col(m).dot(kz).real();
      }
      zf_q_key_[e] = c[kDelay];
    }
    const double norm2 = Eigen::Map<const Eigen::VectorXd>(q, m_).dot(beta);
    // Alg. 1 line 19 on the square: |xi^H gamma_res|^2 / ||xi||^2.
    const double value = norm2 > 0.0 ? std::norm(corr) / norm2 : 0.0;
    if (value > best_value) {
      best_value = value;
      best = p;
    }
  }
  *best_score = best_value > 0.0 ? std::sqrt(best_value) : 0.0;
  return best;
}

template <int NS>
int FMomp::sweepAoa(int dim, double* best_score) {
  const Eigen::Map<const RowsNS<NS>> xs(
      xisOf(cand_[kDelay][pos_[kDelay]] - grid_.lo(kDelay)).data(), nq_, ns_);
  const Eigen::Map<const ColsNS<NS>> zf(zfEntry(pos_[kAodAz], pos_[kAodEl]), ns_, m_);
  const Eigen::Map<const ColsNS<NS>> res(res_.data(), ns_, mq_);
  // c_m = Xi^S zeta^F_m, kappa_m = ||c_m||^2, h_m = R_m conj(c_m):
  // corr = sum_m zeta^W_m^H h_m, ||xi||^2 = sum_m kappa_m ||zeta^W_m||^2.
  MapC c = c_.viewAt(0, nq_, m_);
  Eigen::Map<Eigen::VectorXd> kappa(kappa_.data(), m_);
  Eigen::Map<ColsNS<NS>> h(h_.data(), ns_, m_);
  const std::array<int, 4> key{generation_, cand_[kDelay][pos_[kDelay]],
                               cand_[kAodAz][pos_[kAodAz]], cand_[kAodEl][pos_[kAodEl]]};
  if (key != aoa_key_) {  // shared by the two AoA sweeps of a round
    c.noalias() = xs * zf;
    for (int m = 0; m < m_; ++m) {
      kappa[m] = c.col(m).squaredNorm();
      h.col(m).noalias() =
          res.middleCols(static_cast<Eigen::Index>(m) * nq_, nq_) * c.col(m).conjugate();
    }
    aoa_key_ = key;
  }
  if (dim == kAoaAz) {
    ensureLine(kAoaEl, pos_[kAoaEl]);
  } else {
    ensureLine(kAoaAz, pos_[kAoaAz]);
  }

  Support s{};
  for (int i = 0; i < kNumDims; ++i) s[i] = cand_[i][pos_[i]];
  int best = -1;
  double best_value = -1.0;
  for (int p = 0; p < ncand_[dim]; ++p) {
    s[dim] = cand_[dim][p];
    if (excluded(s)) continue;
    const Eigen::Map<const ColsNS<NS>> zw(
        dim == kAoaAz ? zwEntry(p, pos_[kAoaEl]) : zwEntry(pos_[kAoaAz], p), ns_, m_);
    const cd corr = zw.conjugate().cwiseProduct(h).sum();
    const double norm2 =
        Eigen::Map<const Eigen::VectorXd>(
            dim == kAoaAz ? zwSqEntry(p, pos_[kAoaEl]) : zwSqEntry(pos_[kAoaAz], p), m_)
            .dot(kappa);
    // Alg. 1 line 19 on the square: |xi^H gamma_res|^2 / ||xi||^2.
    const double value = norm2 > 0.0 ? std::norm(corr) / norm2 : 0.0;
    if (value > best_value) {
      best_value = value;
      best = p;
    }
  }
  *best_score = best_value > 0.0 ? std::sqrt(best_value) : 0.0;
  return best;
}

}  // namespace canyon::tracker
