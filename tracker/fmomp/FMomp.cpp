// Eigen's allocation guard: with it defined, Eigen::internal::set_is_malloc_allowed(false)
// makes any heap allocation by Eigen in this file fail an assertion (the no-allocation test of
// a tracking step relies on it). Allocation stays allowed by default.
#define EIGEN_RUNTIME_NO_MALLOC

// F-MOMP (Alg. 1): construction, the measurements of a step, the atoms of one support and
// their least squares, the algorithm itself and its output. The tracking sweeps are in
// FMompSweeps.cpp, the full-dictionary search in FMompSearch.cpp.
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

/// Cell centres of a grid spaced about 2 / (n oversampling) covering [lo, hi] in spatial
/// frequency (the initial-access beams' grid of BeamPlan, oversampled).
std::vector<double> coarseGrid(double lo, double hi, int num_elements, double oversampling) {
  const double spacing = 2.0 / (static_cast<double>(num_elements) * oversampling);
  const int count = std::max(1, static_cast<int>(std::ceil((hi - lo) / spacing - 1e-9)));
  std::vector<double> grid(count);
  for (int k = 0; k < count; ++k) grid[k] = lo + (hi - lo) * (k + 0.5) / count;
  return grid;
}

Eigen::MatrixXcd steeringMatrix(const std::vector<double>& grid, int num_elements, bool conj) {
  Eigen::MatrixXcd a(num_elements, static_cast<Eigen::Index>(grid.size()));
  for (std::size_t i = 0; i < grid.size(); ++i)
    steer1d(grid[i], conj, a.col(i).data(), num_elements);
  return a;
}

}  // namespace

FMomp::FMomp(const FMompOptions& options, const radio::RadioOptions& radio,
             const radio::UraShape& bs_shape, const radio::UraShape& ego_shape)
    : options_(options),
      grid_(options, radio),
      bs_shape_(bs_shape),
      ego_shape_(ego_shape),
      ns_(radio.num_streams),
      nq_(radio.num_pilots),
      nd_(radio.num_taps),
      nt_(bs_shape.size()),
      nr_(ego_shape.size()),
      num_delays_(grid_.size(kDelay)),
      pulse_(radio.sample_period_s, radio.rolloff),
      pilots_(radio) {
  detail::requireValid(options, "FMomp");
  detail::requireValid(radio, "FMomp");
  if (radio.num_streams > kMaxStreams)
    throw std::invalid_argument(
        "FMomp: RadioOptions::num_streams = " + std::to_string(radio.num_streams) +
        " must be <= " + std::to_string(kMaxStreams));

  // Xi^S_{j_1} for every fine delay atom (Alg. 1 line 12), without sqrt(P_t):
  // row q of Xi^S is zeta^S_q^T = (sum_d p_d(t_{j_1}) s[q - d])^T.
  xis_unit_.resize(nq_, static_cast<Eigen::Index>(ns_) * num_delays_);
  k_unit_.resize(ns_, static_cast<Eigen::Index>(ns_) * num_delays_);
  kic_unit_.resize(ns_, static_cast<Eigen::Index>(ns_) * num_delays_);
  Eigen::VectorXd taps(nd_);
  Eigen::MatrixXcd delayed(ns_, nq_);
  for (int i = 0; i < num_delays_; ++i) {
    delayAtom(grid_.lo(kDelay) + i, taps);
    pilots_.delayedSum(taps, delayed);
    const Eigen::Index col = static_cast<Eigen::Index>(i) * ns_;
    xis_unit_.middleCols(col, ns_) = delayed.transpose();
    const Eigen::MatrixXcd k =
        xis_unit_.middleCols(col, ns_).adjoint() * xis_unit_.middleCols(col, ns_);
    k_unit_.middleCols(col, ns_) = k;
    kic_unit_.middleCols(col, ns_) = k.conjugate().inverse();
  }

  const radio::InitialAccessBeamOptions& s = options_.sector;
  const double ovs = options_.acquisition_oversampling;
  coarse_bs_v_ =
      coarseGrid(-std::sin(s.bs_az_max_rad), std::sin(s.bs_az_max_rad), bs_shape_.columns, ovs);
  coarse_bs_u_ =
      coarseGrid(std::sin(s.bs_el_min_rad), std::sin(s.bs_el_max_rad), bs_shape_.rows, ovs);
  coarse_ego_v_ =
      coarseGrid(-std::sin(s.ego_az_max_rad), std::sin(s.ego_az_max_rad), ego_shape_.columns, ovs);
  coarse_ego_u_ =
      coarseGrid(std::sin(s.ego_el_min_rad), std::sin(s.ego_el_max_rad), ego_shape_.rows, ovs);
  coarse_bs_v_conj_ = steeringMatrix(coarse_bs_v_, bs_shape_.columns, true);
  coarse_bs_u_conj_ = steeringMatrix(coarse_bs_u_, bs_shape_.rows, true);
  coarse_ego_v_steer_ = steeringMatrix(coarse_ego_v_, ego_shape_.columns, false);
  coarse_ego_u_steer_ = steeringMatrix(coarse_ego_u_, ego_shape_.rows, false);
  coarse_ego_u_conj_ = coarse_ego_u_steer_.conjugate();

  const int max_elements =
      std::max({bs_shape_.rows, bs_shape_.columns, ego_shape_.rows, ego_shape_.columns});
  steer_1d_.resize(max_elements);
  a_t_.resize(nt_);
  a_r_.resize(nr_);
  const int delay_stride =
      static_cast<int>(std::lround(options_.acquisition_delay_step_s / options_.delay_step_s));
  for (int j1 = grid_.lo(kDelay); j1 <= grid_.hi(kDelay); j1 += delay_stride)
    coarse_delays_.push_back(j1);
  delay_scores_.resize(coarse_delays_.size());
  xis_coarse_conj_unit_.resize(nq_, static_cast<Eigen::Index>(ns_) * coarse_delays_.size());
  for (std::size_t i = 0; i < coarse_delays_.size(); ++i) {
    xis_coarse_conj_unit_.middleCols(static_cast<Eigen::Index>(i) * ns_, ns_) =
        xis_unit_
            .middleCols(static_cast<Eigen::Index>(coarse_delays_[i] - grid_.lo(kDelay)) * ns_, ns_)
            .conjugate();
  }
  pair_scores_.resize(coarse_bs_v_.size() * coarse_bs_u_.size() * coarse_ego_v_.size() *
                      coarse_ego_u_.size());
  r_.resize(options_.num_paths, options_.num_paths);
}

Eigen::Map<const Eigen::MatrixXcd> FMomp::xisOf(int d) const {
  return {xis_.data() + static_cast<Eigen::Index>(d) * ns_ * nq_, nq_, ns_};
}

Eigen::Map<const Eigen::MatrixXcd> FMomp::kOf(int d) const {
  return {k_.data() + static_cast<Eigen::Index>(d) * ns_ * ns_, ns_, ns_};
}

Eigen::Map<const Eigen::MatrixXcd> FMomp::kicOf(int d) const {
  return {kic_.data() + static_cast<Eigen::Index>(d) * ns_ * ns_, ns_, ns_};
}

void FMomp::delayAtom(int j1, Eigen::Ref<Eigen::VectorXd> out) const {
  pulse_.taps(grid_.delay_s(j1), out);
}

std::array<int, 4> FMomp::coarseGridSizes() const {
  return {static_cast<int>(coarse_bs_v_.size()), static_cast<int>(coarse_bs_u_.size()),
          static_cast<int>(coarse_ego_v_.size()), static_cast<int>(coarse_ego_u_.size())};
}

void FMomp::setPower(double sqrt_tx_power) {
  if (sqrt_tx_power == scaled_sqrt_pt_) return;
  const double p = sqrt_tx_power * sqrt_tx_power;
  xis_ = sqrt_tx_power * xis_unit_;  // zeta^S carries sqrt(P_t)
  k_ = p * k_unit_;
  kic_ = kic_unit_ / p;
  xis_coarse_conj_ = sqrt_tx_power * xis_coarse_conj_unit_;
  scaled_sqrt_pt_ = sqrt_tx_power;
}

bool FMomp::load(const radio::ArrayMeasurements& meas, double sqrt_tx_power) {
  if (meas.num_streams != ns_ || meas.num_pilots != nq_ || meas.num_measurements < 1) return false;
  m_ = meas.num_measurements;
  mns_ = m_ * ns_;
  mq_ = m_ * nq_;
  if (meas.precoders.rows() != nt_ || meas.precoders.cols() != mns_) return false;
  if (meas.combiners_whitened.rows() != nr_ || meas.combiners_whitened.cols() != mns_) return false;
  if (meas.y_whitened.rows() != ns_ || meas.y_whitened.cols() != mq_) return false;
  if (!(std::isfinite(sqrt_tx_power) && sqrt_tx_power > 0.0)) return false;
  f_ = meas.precoders.data();
  w_ = meas.combiners_whitened.data();
  gamma_ = meas.y_whitened.data();
  const bool has_factors = meas.precoders_horizontal.size() > 0;
  if (has_factors) {
    const auto fits = [&](const Eigen::MatrixXcd& m, int rows) {
      return m.rows() == rows && m.cols() == mns_;
    };
    if (!fits(meas.precoders_horizontal, bs_shape_.columns) ||
        !fits(meas.precoders_vertical, bs_shape_.rows) ||
        !fits(meas.combiners_horizontal, ego_shape_.columns) ||
        !fits(meas.combiners_vertical, ego_shape_.rows) || !fits(meas.whitening, ns_))
      return false;
  }
  separable_ = has_factors;
  fh_ = has_factors ? meas.precoders_horizontal.data() : nullptr;
  fv_ = has_factors ? meas.precoders_vertical.data() : nullptr;
  wh_ = has_factors ? meas.combiners_horizontal.data() : nullptr;
  wv_ = has_factors ? meas.combiners_vertical.data() : nullptr;
  l_inv_ = has_factors ? meas.whitening.data() : nullptr;

  // Reserve every workspace for this M (the only place that may allocate, at warm-up).
  const int window =
      2 * std::max(options_.angle_neighbours, options_.acquisition_refine_neighbours) + 1;
  const int max_elements =
      std::max({bs_shape_.rows, bs_shape_.columns, ego_shape_.rows, ego_shape_.columns});
  if (!separable_) {
    ft_.reserve(static_cast<Eigen::Index>(nt_) * mns_);
    wt_.reserve(static_cast<Eigen::Index>(nr_) * mns_);
  }
  for (GrowBuffer<cd>& r : resp1d_) r.reserve(static_cast<Eigen::Index>(window) * mns_);
  resp_tmp_.reserve(mns_);
  res_.reserve(static_cast<Eigen::Index>(ns_) * mq_);
  zf_table_.reserve(static_cast<Eigen::Index>(window) * window * mns_);
  zw_table_.reserve(static_cast<Eigen::Index>(window) * window * mns_);
  zw_sq_table_.reserve(static_cast<Eigen::Index>(window) * window * m_);
  zf_q_table_.reserve(static_cast<Eigen::Index>(window) * window * m_);
  line_.reserve(static_cast<Eigen::Index>(max_elements) * mns_);
  entries_.reserve(static_cast<Eigen::Index>(window) * mns_);
  for (GrowBuffer<cd>& s : steer_) s.reserve(static_cast<Eigen::Index>(max_elements) * window);
  ut_.reserve(static_cast<Eigen::Index>(nq_) * m_);
  e_.reserve(static_cast<Eigen::Index>(nq_) * ns_);
  wtm_.reserve(mns_);
  c_.reserve(static_cast<Eigen::Index>(nq_) * m_);
  cx_.reserve(static_cast<Eigen::Index>(nq_) * m_);
  h_.reserve(mns_);
  kz_.reserve(mns_);
  zb_.reserve(mns_);
  beta_.reserve(m_);
  kappa_.reserve(m_);
  basis_.reserve(static_cast<Eigen::Index>(ns_) * mq_ * options_.num_paths);
  xi_.reserve(static_cast<Eigen::Index>(ns_) * mq_);
  zf_direct_.reserve(mns_);
  zw_direct_.reserve(mns_);

  // Permuted copies for the lines of fixed horizontal atom: element (c, r) of column mn at
  // (mn rows + r) cols + c.
  const auto permute = [&](const cd* src, const radio::UraShape& shape, GrowBuffer<cd>* dst) {
    const int rows = shape.rows;
    const int cols = shape.columns;
    const int n = shape.size();
    cd* out = dst->data();
    for (int mn = 0; mn < mns_; ++mn) {
      const cd* col = src + static_cast<Eigen::Index>(mn) * n;
      cd* o = out + static_cast<Eigen::Index>(mn) * n;
      for (int c = 0; c < cols; ++c) {
        for (int r = 0; r < rows; ++r) o[r * cols + c] = col[c * rows + r];
      }
    }
  };
  if (!separable_) {
    permute(f_, bs_shape_, &ft_);
    permute(w_, ego_shape_, &wt_);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Factors of one support, xi_j, least squares

void FMomp::zetaF(int j2, int j3, cd* out) {
  // conj(a_t) = conj(a(v) (x) a(u)), element c rows + r; zeta^F = F^T conj(a_t).
  const int rows = bs_shape_.rows;
  const int cols = bs_shape_.columns;
  const double v = grid_.spatialFrequency(j2);
  const double u = grid_.spatialFrequency(j3);
  if (separable_) {
    Eigen::Map<Eigen::VectorXcd> zf(out, mns_);
    Eigen::Map<Eigen::VectorXcd> tmp(resp_tmp_.data(), mns_);
    steer1d(v, true, a_t_.data(), cols);
    zf.noalias() = ConstMapC(fh_, cols, mns_).transpose() * a_t_.head(cols);
    steer1d(u, true, a_t_.data(), rows);
    tmp.noalias() = ConstMapC(fv_, rows, mns_).transpose() * a_t_.head(rows);
    zf.array() *= tmp.array();
    return;
  }
  steer1d(u, true, a_t_.data(), rows);
  const cd step = std::polar(1.0, kPi * v);
  cd phase = step;
  for (int col = 1; col < cols; ++col, phase *= step) {
    for (int r = 0; r < rows; ++r) a_t_[col * rows + r] = phase * a_t_[r];
  }
  const ConstMapC f(f_, nt_, mns_);
  Eigen::Map<Eigen::VectorXcd> zf(out, mns_);
  zf.noalias() = f.transpose() * a_t_;
}

void FMomp::zetaW(int j4, int j5, cd* out) {
  const int rows = ego_shape_.rows;
  const int cols = ego_shape_.columns;
  const double v = grid_.spatialFrequency(j4);
  const double u = grid_.spatialFrequency(j5);
  if (separable_) {
    Eigen::Map<Eigen::VectorXcd> zw(out, mns_);
    Eigen::Map<Eigen::VectorXcd> tmp(resp_tmp_.data(), mns_);
    steer1d(v, false, a_r_.data(), cols);
    zw.noalias() = ConstMapC(wh_, cols, mns_).adjoint() * a_r_.head(cols);
    steer1d(u, false, a_r_.data(), rows);
    tmp.noalias() = ConstMapC(wv_, rows, mns_).adjoint() * a_r_.head(rows);
    zw.array() *= tmp.array();
    whiten(out, out);
    return;
  }
  steer1d(u, false, a_r_.data(), rows);
  const cd step = std::polar(1.0, -kPi * v);
  cd phase = step;
  for (int col = 1; col < cols; ++col, phase *= step) {
    for (int r = 0; r < rows; ++r) a_r_[col * rows + r] = phase * a_r_[r];
  }
  const ConstMapC w(w_, nr_, mns_);
  Eigen::Map<Eigen::VectorXcd> zw(out, mns_);
  zw.noalias() = w.adjoint() * a_r_;
}

void FMomp::buildXi(const Support& j, cd* out, const cd* zf_table_entry, const cd* zw_table_entry) {
  // The factors: from the current windows' tables when given, else computed directly.
  const cd* zf_ptr = zf_table_entry;
  const cd* zw_ptr = zw_table_entry;
  if (zf_ptr == nullptr) {
    zetaF(j[kAodAz], j[kAodEl], zf_direct_.data());
    zf_ptr = zf_direct_.data();
  }
  if (zw_ptr == nullptr) {
    zetaW(j[kAoaAz], j[kAoaEl], zw_direct_.data());
    zw_ptr = zw_direct_.data();
  }
  switch (ns_) {
    case 4:
      return buildXiT<4>(j[kDelay], zf_ptr, zw_ptr, out);
    case 2:
      return buildXiT<2>(j[kDelay], zf_ptr, zw_ptr, out);
    default:
      return buildXiT<Eigen::Dynamic>(j[kDelay], zf_ptr, zw_ptr, out);
  }
}

template <int NS>
void FMomp::buildXiT(int j1, const cd* zf_ptr, const cd* zw_ptr, cd* out) {
  const Eigen::Map<const RowsNS<NS>> xs(xisOf(j1 - grid_.lo(kDelay)).data(), nq_, ns_);
  const Eigen::Map<const ColsNS<NS>> zf(zf_ptr, ns_, m_);
  const Eigen::Map<const ColsNS<NS>> zw(zw_ptr, ns_, m_);
  MapC c = cx_.viewAt(0, nq_, m_);
  c.noalias() = xs * zf;  // column m: Xi^S zeta^F_m = [zeta^S_q^T zeta^F_m]_q
  Eigen::Map<ColsNS<NS>> x(out, ns_, mq_);
  for (int m = 0; m < m_; ++m) {
    // Khatri-Rao column m: (Xi^S Xi^F)_{:, m} (x) zeta^W_m, as the N_s x Q block of pair m.
    x.middleCols(static_cast<Eigen::Index>(m) * nq_, nq_).noalias() =
        zw.col(m) * c.col(m).transpose();
  }
}

bool FMomp::xi(const radio::ArrayMeasurements& measurements, double sqrt_tx_power, const Support& j,
               Eigen::MatrixXcd* out) {
  if (!load(measurements, sqrt_tx_power) || !grid_.contains(j)) return false;
  setPower(sqrt_tx_power);
  out->resize(ns_, mq_);
  buildXi(j, out->data());
  return true;
}

bool FMomp::addAtom(const Support& j, Slot* slot, bool from_tables) {
  // Modified Gram-Schmidt, twice, against the basis of the atoms kept so far; then the new
  // basis vector's coefficient <b, gamma> and the residual update (Alg. 1 lines 25-26: the
  // projection of gamma on the span of the selected xi, and gamma_res = gamma - projection).
  const int nb = num_basis_;
  const Eigen::Index size = static_cast<Eigen::Index>(ns_) * mq_;
  MapC v = basis_.viewAt(static_cast<Eigen::Index>(nb) * size, size, 1);
  if (from_tables) {
    // The alternating maximisation ended on j: its entries are in the windows' tables.
    buildXi(j, v.data(), zfEntry(pos_[kAodAz], pos_[kAodEl]), zwEntry(pos_[kAoaAz], pos_[kAoaEl]));
  } else {
    buildXi(j, v.data());
  }
  const double norm2 = v.squaredNorm();
  for (int k = 0; k < options_.num_paths; ++k) r_(k, nb) = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < nb; ++k) {
      const MapC b = basis_.viewAt(static_cast<Eigen::Index>(k) * size, size, 1);
      const cd rk = b.col(0).dot(v.col(0));
      v -= rk * b;
      r_(k, nb) += rk;
    }
  }
  const double rest2 = v.squaredNorm();
  const double c = options_.max_atom_coherence;
  if (!(norm2 > 0.0) || rest2 < (1.0 - c * c) * norm2) {
    slot->duplicate = true;
    slot->basis = -1;
    return false;
  }
  const double rnn = std::sqrt(rest2);
  r_(nb, nb) = rnn;
  v /= rnn;
  MapC res(res_.data(), size, 1);
  const cd y = v.col(0).dot(res.col(0));  // <b_n, gamma_res> = <b_n, gamma>
  res -= y * v;
  ++generation_;
  y_[nb] = y;
  slot->energy = std::norm(y);
  slot->basis = nb;
  slot->duplicate = false;
  ++num_basis_;
  return true;
}

void FMomp::solveGains(std::array<cd, kMaxFMompPaths>* gains) const {
  // R x = y by back substitution (x-hat = [xi ...]^dagger gamma, Alg. 1 line 25).
  for (int i = num_basis_ - 1; i >= 0; --i) {
    cd acc = y_[i];
    for (int k = i + 1; k < num_basis_; ++k) acc -= r_(i, k) * (*gains)[k];
    (*gains)[i] = acc / r_(i, i);
  }
}

// ---------------------------------------------------------------------------------------------
// Algorithm 1

FMompStatus FMomp::estimate(const radio::ArrayMeasurements& measurements, double sqrt_tx_power,
                            double noise_variance_w, std::span<const PathPrior> priors,
                            ArrayChannelEstimate* out) {
  const int n_est = options_.num_paths;
  if (static_cast<int>(out->paths.size()) != n_est) out->paths.resize(n_est);
  out->z.resize(n_est, kZColumns);
  out->gains.resize(n_est);
  out->window_start_rx_s = measurements.window_start_rx_s;
  out->acquisition = false;
  const auto clear = [&](FMompStatus status) {
    for (PathEstimate& p : out->paths) p = PathEstimate{};
    out->z.setZero();
    out->gains.setZero();
    out->num_detected = 0;
    out->measured_energy = out->residual_energy = out->noise_energy = 0.0;
    out->status = status;
    return status;
  };
  stats_ = FMompStats{};
  if (measurements.num_measurements == 0) return clear(FMompStatus::kNoMeasurements);
  if (!load(measurements, sqrt_tx_power) ||
      !(std::isfinite(noise_variance_w) && noise_variance_w > 0.0))
    return clear(FMompStatus::kBadInput);
  setPower(sqrt_tx_power);

  // Alg. 1 line 2: gamma_res <- gamma, J_sup <- {}.
  const Eigen::Index size = static_cast<Eigen::Index>(ns_) * mq_;
  MapC res(res_.data(), size, 1);
  res = ConstMapC(gamma_, size, 1);
  ++generation_;
  num_selected_ = 0;
  num_basis_ = 0;
  r_.setZero();
  coarse_ready_ = false;
  bool all_searched = true;
  const std::array<int, kNumDims> unit_stride{1, 1, 1, 1, 1};
  const std::array<int, kNumDims> half{options_.delay_neighbours, options_.angle_neighbours,
                                       options_.angle_neighbours, options_.angle_neighbours,
                                       options_.angle_neighbours};

  for (int n = 0; n < n_est; ++n) {  // Alg. 1 line 3
    Slot& slot = slots_[n];
    slot = Slot{};
    if (n < static_cast<int>(priors.size()) && priors[n].valid) {
      // Lines 4-8: initialise from the previous support, reduced dictionaries about it.
      Support j = grid_.clamp(priors[n].support);
      setWindows(j, unit_stride, half);
      slot.score = alternate(&j, options_.num_iterations);  // lines 15-21
      slot.delay_offset = last_delay_offset_;
      slot.support = j;
      slot.origin = PathOrigin::kTracked;
      all_searched = false;
      addAtom(j, &slot, true);  // lines 22-26
    } else {
      std::array<SearchCandidate, kMaxSearchCandidates> candidates;
      const int count = searchCandidates(&candidates);
      slot.origin = PathOrigin::kSearched;
      bool accepted = false;
      for (int c = 0; c < count && !accepted; ++c) {
        // Fine level (stride 1) of the candidate, then add it unless it duplicates.
        slot.support = candidates[c].support;
        last_delay_offset_ = 0.0;
        slot.score =
            options_.acquisition_refine_stride > 1 ? refine(&slot.support, 1) : candidates[c].score;
        slot.delay_offset = last_delay_offset_;
        accepted = addAtom(slot.support, &slot, true);
      }
      if (!accepted && count > 0) {
        slot.support = candidates[0].support;
        slot.score = candidates[0].score;
        slot.duplicate = true;
      }
    }
    selected_[num_selected_++] = slot.support;  // line 24
  }
  out->acquisition = all_searched;
  writeOutput(measurements, noise_variance_w, out);
  return out->status;
}

void FMomp::writeOutput(const radio::ArrayMeasurements& measurements, double noise_variance_w,
                        ArrayChannelEstimate* out) {
  const int n_est = options_.num_paths;
  std::array<cd, kMaxFMompPaths> gains{};
  solveGains(&gains);
  const double threshold = std::pow(10.0, options_.detection_snr_db / 10.0);
  const double ghost_ratio = std::pow(10.0, -options_.ghost_relative_db / 10.0);
  const double range_ratio = std::pow(10.0, -options_.dynamic_range_db / 10.0);
  double strongest = 0.0;
  for (int n = 0; n < n_est; ++n) strongest = std::max(strongest, slots_[n].energy);
  // Cosine of the atoms of slots a and b from the Gram-Schmidt R (xi_n = sum_k r(k, n) b_k).
  const auto cosine = [&](int ba, int bb) {
    const int top = std::max(ba, bb);
    const cd ip = r_.col(ba).head(top + 1).dot(r_.col(bb).head(top + 1));
    const double na = r_.col(ba).head(top + 1).norm();
    const double nb = r_.col(bb).head(top + 1).norm();
    return na > 0.0 && nb > 0.0 ? std::abs(ip) / (na * nb) : 0.0;
  };

  std::array<PathEstimate, kMaxFMompPaths> paths;
  std::array<int, kMaxFMompPaths> order{};
  for (int n = 0; n < n_est; ++n) {
    const Slot& s = slots_[n];
    PathEstimate& p = paths[n];
    p = PathEstimate{};
    p.gain = s.basis >= 0 ? gains[s.basis] : cd(0.0, 0.0);
    p.support = s.support;
    p.delay_in_window_s = grid_.delay_s(s.support[kDelay]) +
                          (options_.subgrid_delay ? s.delay_offset * grid_.delayStep_s() : 0.0);
    p.delay_rx_s = measurements.window_start_rx_s + p.delay_in_window_s;
    p.aoa_local = grid_.aoaDirection(s.support);
    p.aod_local = grid_.aodDirection(s.support);
    p.score = s.score;
    p.energy_snr = s.energy / noise_variance_w;
    p.duplicate = s.duplicate;
    if (s.basis >= 0) {
      for (int a = 0; a < n_est && !p.ghost; ++a) {
        const Slot& o = slots_[a];
        if (a == n || o.basis < 0 || !(o.energy > s.energy)) continue;
        p.ghost = s.energy < ghost_ratio * o.energy &&
                  cosine(o.basis, s.basis) >= options_.ghost_coherence;
      }
    }
    p.detected = s.basis >= 0 && !s.duplicate && !p.ghost && p.energy_snr >= threshold &&
                 s.energy >= range_ratio * strongest;
    p.origin = s.origin;
    p.slot = n;
    order[n] = n;
  }
  // Detected first, then by decreasing |alpha|, then slot order (a strict total order).
  std::sort(order.begin(), order.begin() + n_est, [&](int a, int b) {
    if (paths[a].detected != paths[b].detected) return paths[a].detected;
    const double pa = std::norm(paths[a].gain);
    const double pb = std::norm(paths[b].gain);
    if (pa != pb) return pa > pb;
    return a < b;
  });
  out->num_detected = 0;
  for (int i = 0; i < n_est; ++i) {
    const PathEstimate& p = paths[order[i]];
    out->paths[i] = p;
    out->gains[i] = p.gain;
    out->z(i, kZGainAbs) = std::abs(p.gain);
    out->z(i, kZDelay) = p.delay_rx_s;
    out->z(i, kZAoaAz) = p.aoa_local.az_rad;
    out->z(i, kZAoaEl) = p.aoa_local.el_rad;
    out->z(i, kZAodAz) = p.aod_local.az_rad;
    out->z(i, kZAodEl) = p.aod_local.el_rad;
    out->num_detected += p.detected ? 1 : 0;
  }
  const Eigen::Index size = static_cast<Eigen::Index>(ns_) * mq_;
  out->measured_energy = ConstMapC(gamma_, size, 1).squaredNorm();
  out->residual_energy = ConstMapC(res_.data(), size, 1).squaredNorm();
  out->noise_energy = static_cast<double>(size) * noise_variance_w;
  out->status = out->num_detected > 0 ? FMompStatus::kOk : FMompStatus::kNoPathDetected;
}

}  // namespace canyon::tracker
