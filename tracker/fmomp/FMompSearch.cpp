// Eigen's allocation guard: with it defined, Eigen::internal::set_is_malloc_allowed(false)
// makes any heap allocation by Eigen in this file fail an assertion (the no-allocation test of
// a tracking step relies on it). Allocation stays allowed by default.
#define EIGEN_RUNTIME_NO_MALLOC

// F-MOMP's full-dictionary coarse-to-fine search (initial access and re-acquisition).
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

namespace {

/// Top `count` local maxima of scores over a 1-D grid, suppressing +-radius about each pick.
int topPeaks1d(const std::vector<double>& scores, int size, int count, int radius,
               std::array<int, 8>* picks) {
  int found = 0;
  for (int c = 0; c < count; ++c) {
    int best = -1;
    for (int i = 0; i < size; ++i) {
      bool suppressed = false;
      for (int f = 0; f < found; ++f) suppressed |= std::abs(i - (*picks)[f]) <= radius;
      if (!suppressed && (best < 0 || scores[i] > scores[best])) best = i;
    }
    if (best < 0) break;
    (*picks)[found++] = best;
  }
  return found;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Full-dictionary coarse-to-fine search

void FMomp::ensureCoarseTables() {
  if (coarse_ready_) return;
  const int nvb = static_cast<int>(coarse_bs_v_.size());
  const int nub = static_cast<int>(coarse_bs_u_.size());
  const int nve = static_cast<int>(coarse_ego_v_.size());
  const int nue = static_cast<int>(coarse_ego_u_.size());
  const int ntc = nvb * nub;
  const int nrc = nve * nue;
  const int ncd = static_cast<int>(coarse_delays_.size());
  zfc_.reserve(static_cast<Eigen::Index>(mns_) * ntc);
  zwc_.reserve(static_cast<Eigen::Index>(mns_) * nrc);
  zwc_sq_.reserve(static_cast<Eigen::Index>(m_) * nrc);
  rp_.reserve(static_cast<Eigen::Index>(ns_) * mq_);
  g_.reserve(static_cast<Eigen::Index>(mns_) * ns_ * ncd);
  gk_.reserve(static_cast<Eigen::Index>(mns_) * ns_);
  hh_.reserve(static_cast<Eigen::Index>(mns_) * ntc);
  kap_.reserve(static_cast<Eigen::Index>(m_) * ntc);
  corr_.reserve(static_cast<Eigen::Index>(nrc) * ntc);
  wtr_.reserve(static_cast<Eigen::Index>(mns_) * nr_);
  gg_.reserve(static_cast<Eigen::Index>(nr_) * ntc);
  t1_.reserve(static_cast<Eigen::Index>(ego_shape_.columns) * nue);
  nrm_.reserve(static_cast<Eigen::Index>(nrc) * ntc);

  if (separable_) {
    // Products of the 1-D responses of the coarse grids (see separableZf / separableZw).
    coarse_h_.reserve(static_cast<Eigen::Index>(mns_) * std::max(nvb, nve));
    coarse_v_.reserve(static_cast<Eigen::Index>(mns_) * std::max(nub, nue));
    MapC h = coarse_h_.viewAt(0, mns_, nvb);
    MapC v = coarse_v_.viewAt(0, mns_, nub);
    blockedProduct<false>(ConstMapC(fh_, bs_shape_.columns, mns_), coarse_bs_v_conj_, &h);
    blockedProduct<false>(ConstMapC(fv_, bs_shape_.rows, mns_), coarse_bs_u_conj_, &v);
    for (int iu = 0; iu < nub; ++iu) {
      for (int iv = 0; iv < nvb; ++iv) {
        zfc_.viewAt(static_cast<Eigen::Index>(iu * nvb + iv) * mns_, mns_, 1) =
            h.col(iv).cwiseProduct(v.col(iu));
      }
    }
    MapC hr = coarse_h_.viewAt(0, mns_, nve);
    MapC vr = coarse_v_.viewAt(0, mns_, nue);
    blockedProduct<true>(ConstMapC(wh_, ego_shape_.columns, mns_), coarse_ego_v_steer_, &hr);
    blockedProduct<true>(ConstMapC(wv_, ego_shape_.rows, mns_), coarse_ego_u_steer_, &vr);
    for (int iu = 0; iu < nue; ++iu) {
      for (int iv = 0; iv < nve; ++iv) {
        cd* out = zwc_.data() + static_cast<Eigen::Index>(iu * nve + iv) * mns_;
        Eigen::Map<Eigen::VectorXcd>(out, mns_) = hr.col(iv).cwiseProduct(vr.col(iu));
        whiten(out, out);
      }
    }
  } else {
    // zeta^F of the coarse BS grid, entry t = iu nvb + iv, through the lines of fixed u.
    {
      const int rows = bs_shape_.rows;
      const int cols = bs_shape_.columns;
      const ConstMapC f(f_, rows, static_cast<Eigen::Index>(cols) * mns_);
      MapC line = line_.viewAt(0, static_cast<Eigen::Index>(cols) * mns_, 1);
      for (int iu = 0; iu < nub; ++iu) {
        line.noalias() = f.transpose() * coarse_bs_u_conj_.col(iu);
        const ConstMapC l(line.data(), cols, mns_);
        MapC block = zfc_.viewAt(static_cast<Eigen::Index>(iu) * nvb * mns_, mns_, nvb);
        transposedProduct(l, coarse_bs_v_conj_, &block);
      }
    }
    {
      const int rows = ego_shape_.rows;
      const int cols = ego_shape_.columns;
      const ConstMapC w(w_, rows, static_cast<Eigen::Index>(cols) * mns_);
      MapC line = line_.viewAt(0, static_cast<Eigen::Index>(cols) * mns_, 1);
      for (int iu = 0; iu < nue; ++iu) {
        line.noalias() = w.adjoint() * coarse_ego_u_steer_.col(iu);
        const ConstMapC l(line.data(), cols, mns_);
        MapC block = zwc_.viewAt(static_cast<Eigen::Index>(iu) * nve * mns_, mns_, nve);
        transposedProduct(l, coarse_ego_v_steer_, &block);
      }
    }
  }
  // breve W^T (M N_s x N_r), for g(t) = breve W h(t) as products of contiguous columns.
  MapC wtr = wtr_.viewAt(0, mns_, nr_);
  wtr = ConstMapC(w_, nr_, mns_).transpose();
  Eigen::Map<Eigen::MatrixXd> sq(zwc_sq_.data(), m_, nrc);
  for (int r = 0; r < nrc; ++r) {
    const ConstMapC zw(zwc_.data() + static_cast<Eigen::Index>(r) * mns_, ns_, m_);
    sq.col(r) = zw.colwise().squaredNorm().transpose();
  }
  coarse_ready_ = true;
}

int FMomp::searchCandidates(std::array<SearchCandidate, kMaxSearchCandidates>* out) {
  ++stats_.searches;
  switch (ns_) {
    case 4:
      return searchCandidatesT<4>(out);
    case 2:
      return searchCandidatesT<2>(out);
    default:
      return searchCandidatesT<Eigen::Dynamic>(out);
  }
}

template <int NS>
int FMomp::searchCandidatesT(std::array<SearchCandidate, kMaxSearchCandidates>* out) {
  ensureCoarseTables();
  const int nvb = static_cast<int>(coarse_bs_v_.size());
  const int nve = static_cast<int>(coarse_ego_v_.size());
  const int ntc = nvb * static_cast<int>(coarse_bs_u_.size());
  const int nrc = nve * static_cast<int>(coarse_ego_u_.size());
  const int ncd = static_cast<int>(coarse_delays_.size());

  // Residual columns (m, n): rpt(q, m N_s + n) = R_m(n, q), so that
  //   H_{j_1} = conj(Xi^S_{j_1})^T rpt   (N_s x M N_s),  H_{j_1}(:, m N_s + n) = G_m(n, :)^T,
  // stacks G_m(j_1) = R_m conj(Xi^S_{j_1}) (N_s x N_s) for every m.
  const ConstMapC res(res_.data(), ns_, mq_);
  MapC rpt = rp_.viewAt(0, nq_, mns_);
  for (int m = 0; m < m_; ++m) {
    rpt.middleCols(static_cast<Eigen::Index>(m) * ns_, ns_) =
        res.middleCols(static_cast<Eigen::Index>(m) * nq_, nq_).transpose();
  }
  // Stage 1, delay: generalised likelihood ratio with the beam responses left free,
  //   T(j_1) = sum_m tr(G_m conj(K)^{-1} G_m^H) = sum conj(H) (.) (conj(K)^{-1})^T H,
  // the energy of the residual in the span of the pulse-delayed pilots of t_{j_1}, on the
  // coarse delay grid; all coarse delays at once: [H_{j_1}; ...] = [conj(Xi^S_{j_1}), ...]^T rpt.
  MapC g = g_.viewAt(0, static_cast<Eigen::Index>(ns_) * ncd, mns_);
  {
    const ConstMapC xc(xis_coarse_conj_.data(), nq_, static_cast<Eigen::Index>(ns_) * ncd);
    constexpr Eigen::Index kBlock = 64;
    for (Eigen::Index c = 0; c < mns_; c += kBlock) {
      const Eigen::Index nc = std::min<Eigen::Index>(kBlock, mns_ - c);
      g.middleCols(c, nc).noalias() = xc.transpose().lazyProduct(rpt.middleCols(c, nc));
    }
  }
  MapC gk = gk_.viewAt(0, ns_, mns_);
  for (int i = 0; i < ncd; ++i) {
    const int d = coarse_delays_[i] - grid_.lo(kDelay);
    const Eigen::Map<const SquareNS<NS>> kic(kicOf(d).data(), ns_, ns_);
    const auto h = g.middleRows(static_cast<Eigen::Index>(i) * ns_, ns_);
    gk.noalias() = kic.transpose() * h;
    delay_scores_[i] = h.conjugate().cwiseProduct(gk).sum().real();
  }
  std::array<int, 8> delay_picks{};
  const int sd = coarse_delays_.size() > 1 ? coarse_delays_[1] - coarse_delays_[0] : 1;
  const int radius = std::max(1, grid_.delayStepsPerSample() / sd);  // +-1 sample
  const int num_delays =
      topPeaks1d(delay_scores_, ncd, options_.acquisition_delay_candidates, radius, &delay_picks);

  // Stage 2, per coarse delay: exhaustive normalised correlation over the coarse AoD x AoA
  // grids, through the factors:
  //   corr(t, r) = sum_m zeta^W_m(r)^H h_m(t),  h_m(t) = G_m conj(zeta^F_m(t)),
  //   ||xi||^2   = sum_m kappa_m(t) ||zeta^W_m(r)||^2,  kappa_m(t) = zeta^F_m^H K zeta^F_m,
  // i.e. two matrix products (n_rx x M N_s)(M N_s x n_tx) and (n_rx x M)(M x n_tx).
  const ConstMapC zfc(zfc_.data(), mns_, ntc);
  const ConstMapC zwc(zwc_.data(), mns_, nrc);
  const Eigen::Map<const Eigen::MatrixXd> zwc_sq(zwc_sq_.data(), m_, nrc);
  MapC hh = hh_.viewAt(0, mns_, ntc);
  Eigen::Map<Eigen::MatrixXd> kap(kap_.data(), m_, ntc);
  MapC corr = corr_.viewAt(0, nrc, ntc);
  Eigen::Map<Eigen::MatrixXd> nrm(nrm_.data(), nrc, ntc);
  int count = 0;
  for (int di = 0; di < num_delays; ++di) {
    const int i = delay_picks[di];
    const int j1 = coarse_delays_[i];
    const Eigen::Map<const SquareNS<NS>> k(kOf(j1 - grid_.lo(kDelay)).data(), ns_, ns_);
    // H_{j_1} rows i N_s .. i N_s + N_s - 1 of g; G_m = (H_{j_1}(:, m N_s .. m N_s + N_s - 1))^T.
    const Eigen::Map<const ColsNS<NS>, 0, Eigen::OuterStride<>> hd(
        g.data() + static_cast<Eigen::Index>(i) * ns_, ns_, mns_, Eigen::OuterStride<>(g.rows()));
    for (int t = 0; t < ntc; ++t) {
      const Eigen::Map<const ColsNS<NS>> zf(zfc.col(t).data(), ns_, m_);
      Eigen::Map<ColsNS<NS>> ht(hh.col(t).data(), ns_, m_);
      for (int m = 0; m < m_; ++m) {
        ht.col(m).noalias() = hd.middleCols(static_cast<Eigen::Index>(m) * ns_, ns_).transpose() *
                              zf.col(m).conjugate();
        const VectorNS<NS> kz = k * zf.col(m);
        kap(m, t) = zf.col(m).dot(kz).real();
      }
    }
    // corr(t, r) = a_r^H g(t), g(t) = sum_m breve W_m h_m(t) = breve W h(t) (N_r), then the
    // coarse receive atoms a_r = a(v) (x) a(u) through the Kronecker structure: with G_t the
    // rows x cols reshape of g(t), [corr(t, r)]_{r = iu n_v + iv} = (A_v^H G_t^T conj(A_u))^T.
    MapC gg = gg_.viewAt(0, nr_, ntc);
    blockedProduct<false>(ConstMapC(wtr_.data(), mns_, nr_), hh, &gg);
    const int rows = ego_shape_.rows;
    const int cols = ego_shape_.columns;
    const int nue = static_cast<int>(coarse_ego_u_.size());
    MapC t1 = t1_.viewAt(0, cols, nue);
    for (int t = 0; t < ntc; ++t) {
      const ConstMapC gt(gg.col(t).data(), rows, cols);
      t1.noalias() = gt.transpose().lazyProduct(coarse_ego_u_conj_);
      MapC x(corr.col(t).data(), nve, nue);
      x.noalias() = coarse_ego_v_steer_.adjoint().lazyProduct(t1);
    }
    blockedProduct<true>(zwc_sq, kap, &nrm);
    for (Eigen::Index e = 0; e < corr.size(); ++e) {
      pair_scores_[e] =
          nrm.data()[e] > 0.0 ? std::abs(corr.data()[e]) / std::sqrt(nrm.data()[e]) : 0.0;
    }
    // Top AoD x AoA pairs, suppressing the +-1 coarse cells about each pick in all four
    // coarse dimensions.
    std::array<std::array<int, 4>, 8> picked{};
    for (int c = 0; c < options_.acquisition_aod_candidates; ++c) {
      int best = -1;
      for (int e = 0; e < nrc * ntc; ++e) {
        if (best >= 0 && !(pair_scores_[e] > pair_scores_[best])) continue;
        const int r = e % nrc;
        const int t = e / nrc;
        const std::array<int, 4> cell{t % nvb, t / nvb, r % nve, r / nve};
        bool suppressed = false;
        for (int f = 0; f < c && !suppressed; ++f) {
          bool near = true;
          for (int a = 0; a < 4; ++a) near &= std::abs(cell[a] - picked[f][a]) <= 1;
          suppressed = near;
        }
        if (!suppressed) best = e;
      }
      if (best < 0) break;
      const int r = best % nrc;
      const int t = best / nrc;
      picked[c] = {t % nvb, t / nvb, r % nve, r / nve};
      Support j;
      j[kDelay] = j1;
      j[kAodAz] = grid_.nearestAngleIndex(coarse_bs_v_[t % nvb]);
      j[kAodEl] = grid_.nearestAngleIndex(coarse_bs_u_[t / nvb]);
      j[kAoaAz] = grid_.nearestAngleIndex(coarse_ego_v_[r % nve]);
      j[kAoaEl] = grid_.nearestAngleIndex(coarse_ego_u_[r / nve]);
      (*out)[count].support = grid_.clamp(j);
      (*out)[count].score = pair_scores_[best];
      ++count;
    }
  }

  // Stage 3: first refinement level (angle atoms every acquisition_refine_stride fine steps)
  // of every candidate; best first. The fine level is run by estimate() on the candidate it
  // tries to add.
  for (int c = 0; c < count; ++c) {
    (*out)[c].score = refine(&(*out)[c].support, options_.acquisition_refine_stride);
  }
  std::sort(out->begin(), out->begin() + count,
            [](const SearchCandidate& a, const SearchCandidate& b) { return a.score > b.score; });
  return count;
}

double FMomp::refine(Support* j, int angle_stride) {
  ++stats_.refinements;
  const int g = options_.acquisition_refine_neighbours;
  const std::array<int, kNumDims> half{g, g, g, g, g};
  const std::array<int, kNumDims> stride{1, angle_stride, angle_stride, angle_stride, angle_stride};
  double score = 0.0;
  // Re-centre while the optimum lies on the window's edge.
  for (int round = 0; round <= options_.acquisition_recentre_rounds; ++round) {
    setWindows(*j, stride, half);
    score = alternate(j, options_.acquisition_iterations);
    if (!onWindowEdge()) break;
  }
  return score;
}

}  // namespace canyon::tracker
