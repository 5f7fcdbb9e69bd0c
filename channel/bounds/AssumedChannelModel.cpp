#include "channel/bounds/AssumedChannelModel.h"

#include <cmath>
#include <stdexcept>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

namespace canyon::bounds {
namespace {

using cd = std::complex<double>;
constexpr cd kJ{0.0, 1.0};

/// Beam responses f_b^H a(v, u) = (h_b^H a_h(v)) (v_b^H a_v(u)) over every beam b and their
/// first and second derivatives with respect to (az, el), in the order value, az, el, az az,
/// az el, el el (chain rule through v = cos el sin az, u = sin el; d a / dv = -j pi n a).
std::array<Eigen::VectorXcd, 6> responses(const Eigen::MatrixXcd& horizontal,
                                          const Eigen::MatrixXcd& vertical,
                                          const radio::Direction& d) {
  const double ca = std::cos(d.az_rad), sa = std::sin(d.az_rad);
  const double ce = std::cos(d.el_rad), se = std::sin(d.el_rad);
  const double v = ce * sa, u = se;
  const double v_az = ce * ca, v_el = -se * sa, u_el = ce;
  const double v_azaz = -ce * sa, v_azel = -se * ca, v_elel = -ce * sa, u_elel = -se;
  const auto derivatives = [](const Eigen::VectorXcd& a, Eigen::VectorXcd* da,
                              Eigen::VectorXcd* dda) {
    da->resize(a.size());
    dda->resize(a.size());
    for (Eigen::Index n = 0; n < a.size(); ++n) {
      const cd f = -kJ * kPi * static_cast<double>(n);
      (*da)[n] = f * a[n];
      (*dda)[n] = f * f * a[n];
    }
  };
  const Eigen::VectorXcd a_h = radio::steeringVector1d(v, static_cast<int>(horizontal.rows()));
  const Eigen::VectorXcd a_v = radio::steeringVector1d(u, static_cast<int>(vertical.rows()));
  Eigen::VectorXcd da_h, dda_h, da_v, dda_v;
  derivatives(a_h, &da_h, &dda_h);
  derivatives(a_v, &da_v, &dda_v);
  const Eigen::VectorXcd h = horizontal.adjoint() * a_h, dh = horizontal.adjoint() * da_h,
                         ddh = horizontal.adjoint() * dda_h;
  const Eigen::VectorXcd w = vertical.adjoint() * a_v, dw = vertical.adjoint() * da_v,
                         ddw = vertical.adjoint() * dda_v;
  const Eigen::VectorXcd r_v = dh.cwiseProduct(w), r_u = h.cwiseProduct(dw);
  const Eigen::VectorXcd r_vv = ddh.cwiseProduct(w), r_vu = dh.cwiseProduct(dw),
                         r_uu = h.cwiseProduct(ddw);
  std::array<Eigen::VectorXcd, 6> out;
  out[0] = h.cwiseProduct(w);
  out[1] = v_az * r_v;
  out[2] = v_el * r_v + u_el * r_u;
  out[3] = (v_az * v_az) * r_vv + v_azaz * r_v;
  out[4] = (v_az * v_el) * r_vv + (v_az * u_el) * r_vu + v_azel * r_v;
  out[5] = (v_el * v_el) * r_vv + (2.0 * v_el * u_el) * r_vu + (u_el * u_el) * r_uu + v_elel * r_v +
           u_elel * r_u;
  return out;
}

/// Index of the derivative orders (n_az, n_el) in the order of responses().
int angleOrder(int n_az, int n_el) {
  static constexpr int kIndex[3][3] = {{0, 2, 5}, {1, 4, -1}, {3, -1, -1}};
  return kIndex[n_az][n_el];
}

}  // namespace

AssumedChannelModel::AssumedChannelModel(const radio::RadioOptions& radio)
    : pulse_(radio.sample_period_s, radio.rolloff), num_taps_(radio.num_taps) {}

void AssumedChannelModel::atomOf(int i, int j, int* ra, int* tb, int* zc) {
  int aoa_az = 0, aoa_el = 0, aod_az = 0, aod_el = 0, tau = 0;
  for (int p : {i, j}) {
    switch (p) {
      case kDelay:
        ++tau;
        break;
      case kAoaAz:
        ++aoa_az;
        break;
      case kAoaEl:
        ++aoa_el;
        break;
      case kAodAz:
        ++aod_az;
        break;
      case kAodEl:
        ++aod_el;
        break;
      default:
        break;
    }
  }
  *ra = angleOrder(aoa_az, aoa_el);
  *tb = angleOrder(aod_az, aod_el);
  *zc = tau;
}

void AssumedChannelModel::evaluate(const std::vector<LocalPath>& paths,
                                   const radio::ArrayMeasurements& m,
                                   const radio::Measurements& all) {
  num_pairs_ = m.num_measurements;
  ns_ = m.num_streams;
  nq_ = m.num_pilots;
  sqrt_tx_power_ = all.sqrt_tx_power;
  paths_ = paths;
  factors_.resize(paths.size());
  const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs_) * ns_;
  if (num_pairs_ > 0 &&
      (m.combiners_horizontal.cols() != pair_cols || m.precoders_horizontal.cols() != pair_cols))
    throw std::invalid_argument("AssumedChannelModel: the measurements carry no Kronecker factors");
  const double ts = pulse_.samplePeriod_s();
  // f_p'' by central differences of the analytic f_p' (smooth; error ~ h^2 f'''' / 6).
  const double h = 1e-5 * ts;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const LocalPath& p = paths[k];
    PathFactors& f = factors_[k];
    f.rx.resize(kAngleOrders, pair_cols);
    f.tx.resize(kAngleOrders, pair_cols);
    const std::array<Eigen::VectorXcd, 6> r =
        responses(m.combiners_horizontal, m.combiners_vertical, p.aoa_local);
    const std::array<Eigen::VectorXcd, 6> t =
        responses(m.precoders_horizontal, m.precoders_vertical, p.aod_local);
    Eigen::MatrixXcd rx(pair_cols, kAngleOrders);
    for (int o = 0; o < kAngleOrders; ++o) {
      rx.col(o) = r[static_cast<std::size_t>(o)];
      f.tx.row(o) = t[static_cast<std::size_t>(o)].conjugate().transpose();  // a_t^H F_m
    }
    for (int pm = 0; pm < num_pairs_; ++pm) {
      const Eigen::Index c = static_cast<Eigen::Index>(pm) * ns_;
      f.rx.middleCols(c, ns_) = (m.whiteningInverse(pm) * rx.middleRows(c, ns_)).transpose();
    }
    for (Eigen::MatrixXcd& z : f.z) z.setZero(ns_, nq_);
    for (int d = 0; d < num_taps_; ++d) {
      const double td = d * ts - p.delay_in_window_s;
      const auto s_d = all.delayed_pilots.middleRows(static_cast<Eigen::Index>(d) * ns_, ns_);
      f.z[0] += pulse_.value(td) * s_d;
      f.z[1] -= pulse_.derivative(td) * s_d;  // d/dtau of f_p(d T_s - tau)
      f.z[2] += ((pulse_.derivative(td + h) - pulse_.derivative(td - h)) / (2.0 * h)) * s_d;
    }
  }
}

void AssumedChannelModel::setGains(const std::vector<std::complex<double>>& gains) {
  if (gains.size() != paths_.size())
    throw std::invalid_argument("AssumedChannelModel::setGains: one gain per path");
  for (std::size_t k = 0; k < gains.size(); ++k) paths_[k].gain = gains[k];
}

Eigen::MatrixXcd AssumedChannelModel::mean() const {
  Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(ns_, static_cast<Eigen::Index>(num_pairs_) * nq_);
  for (std::size_t k = 0; k < paths_.size(); ++k) {
    const cd c = sqrt_tx_power_ * paths_[k].gain;
    const PathFactors& f = factors_[k];
    for (int pm = 0; pm < num_pairs_; ++pm) {
      const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns_;
      out.middleCols(static_cast<Eigen::Index>(pm) * nq_, nq_).noalias() +=
          c * f.rx.block(0, col, 1, ns_).transpose() * (f.tx.block(0, col, 1, ns_) * f.z[0]);
    }
  }
  return out;
}

Eigen::MatrixXcd AssumedChannelModel::basisGram() const {
  const int n = numPaths();
  Eigen::MatrixXcd g = Eigen::MatrixXcd::Zero(n, n);
  Eigen::MatrixXcd r(n, ns_), y(n, nq_);
  for (int pm = 0; pm < num_pairs_; ++pm) {
    const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns_;
    for (int k = 0; k < n; ++k) {
      const PathFactors& f = factors_[static_cast<std::size_t>(k)];
      r.row(k) = f.rx.block(0, col, 1, ns_);
      y.row(k) = f.tx.block(0, col, 1, ns_) * f.z[0];
    }
    // b_k^H b_l over pair m: (r_k^H r_l)(y_k^H y_l), r and y as rows.
    g += (r.conjugate() * r.transpose()).cwiseProduct(y.conjugate() * y.transpose());
  }
  return g;
}

Eigen::VectorXcd AssumedChannelModel::basisProjection(const Eigen::MatrixXcd& e) const {
  const int n = numPaths();
  Eigen::VectorXcd out = Eigen::VectorXcd::Zero(n);
  for (int pm = 0; pm < num_pairs_; ++pm) {
    const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns_;
    const auto e_m = e.middleCols(static_cast<Eigen::Index>(pm) * nq_, nq_);
    for (int k = 0; k < n; ++k) {
      const PathFactors& f = factors_[static_cast<std::size_t>(k)];
      const Eigen::RowVectorXcd y = f.tx.block(0, col, 1, ns_) * f.z[0];
      out[k] += (f.rx.block(0, col, 1, ns_).conjugate() * e_m * y.adjoint())(0, 0);
    }
  }
  return out;
}

AssumedChannelModel::Contraction AssumedChannelModel::contract(int path,
                                                               const Eigen::MatrixXcd& e) const {
  Contraction t{};
  const PathFactors& f = factors_[static_cast<std::size_t>(path)];
  Eigen::MatrixXcd w(ns_, ns_), rw(kAngleOrders, ns_), rwt(kAngleOrders, kAngleOrders);
  for (int pm = 0; pm < num_pairs_; ++pm) {
    const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns_;
    const auto e_m = e.middleCols(static_cast<Eigen::Index>(pm) * nq_, nq_);
    for (int zc = 0; zc < kDelayOrders; ++zc) {
      w.noalias() = e_m.conjugate() * f.z[static_cast<std::size_t>(zc)].transpose();
      rw.noalias() = f.rx.middleCols(col, ns_) * w;
      rwt.noalias() = rw * f.tx.middleCols(col, ns_).transpose();
      for (int ra = 0; ra < kAngleOrders; ++ra)
        for (int tb = 0; tb < kAngleOrders; ++tb)
          t[static_cast<std::size_t>(ra)][static_cast<std::size_t>(tb)]
           [static_cast<std::size_t>(zc)] += rwt(ra, tb);
    }
  }
  return t;
}

Eigen::VectorXd AssumedChannelModel::gradient(const Eigen::MatrixXcd& e) const {
  const int n = numPaths();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(7 * n);
  for (int k = 0; k < n; ++k) {
    const Contraction t = contract(k, e);
    const auto at = [&](int ra, int tb, int zc) {
      return t[static_cast<std::size_t>(ra)][static_cast<std::size_t>(tb)]
              [static_cast<std::size_t>(zc)];
    };
    const cd c = sqrt_tx_power_ * paths_[static_cast<std::size_t>(k)].gain;
    for (int i = 0; i < kNumPathParameters; ++i) {
      int ra, tb, zc;
      atomOf(i, -1, &ra, &tb, &zc);
      g[7 * k + i] = std::real(c * at(ra, tb, zc));
    }
    g[7 * k + 5] = std::real(sqrt_tx_power_ * at(0, 0, 0));
    g[7 * k + 6] = std::real(kJ * sqrt_tx_power_ * at(0, 0, 0));
  }
  return g;
}

Eigen::MatrixXd AssumedChannelModel::curvature(const Eigen::MatrixXcd& e) const {
  const int n = numPaths();
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(7 * n, 7 * n);
  for (int k = 0; k < n; ++k) {
    const Contraction t = contract(k, e);
    const auto at = [&](int ra, int tb, int zc) {
      return t[static_cast<std::size_t>(ra)][static_cast<std::size_t>(tb)]
              [static_cast<std::size_t>(zc)];
    };
    const cd c = sqrt_tx_power_ * paths_[static_cast<std::size_t>(k)].gain;
    for (int i = 0; i < kNumPathParameters; ++i) {
      for (int j = 0; j <= i; ++j) {
        int ra, tb, zc;
        atomOf(i, j, &ra, &tb, &zc);
        h(7 * k + i, 7 * k + j) = h(7 * k + j, 7 * k + i) = std::real(c * at(ra, tb, zc));
      }
      // The gains enter linearly: d2 mu / d Re alpha d theta_i = sqrt(P_t) d b / d theta_i.
      int ra, tb, zc;
      atomOf(i, -1, &ra, &tb, &zc);
      const cd d = sqrt_tx_power_ * at(ra, tb, zc);
      h(7 * k + 5, 7 * k + i) = h(7 * k + i, 7 * k + 5) = std::real(d);
      h(7 * k + 6, 7 * k + i) = h(7 * k + i, 7 * k + 6) = std::real(kJ * d);
    }
  }
  return h;
}

Eigen::MatrixXcd AssumedChannelModel::jacobian() const {
  const int n = numPaths();
  const Eigen::Index rows = static_cast<Eigen::Index>(ns_) * num_pairs_ * nq_;
  Eigen::MatrixXcd d(rows, 7 * n);
  Eigen::MatrixXcd block(ns_, static_cast<Eigen::Index>(num_pairs_) * nq_);
  for (int k = 0; k < n; ++k) {
    const PathFactors& f = factors_[static_cast<std::size_t>(k)];
    const cd c = sqrt_tx_power_ * paths_[static_cast<std::size_t>(k)].gain;
    for (int i = 0; i < 7; ++i) {
      int ra = 0, tb = 0, zc = 0;
      cd coef = c;
      if (i < kNumPathParameters)
        atomOf(i, -1, &ra, &tb, &zc);
      else
        coef = i == 5 ? cd(sqrt_tx_power_, 0.0) : kJ * sqrt_tx_power_;
      for (int pm = 0; pm < num_pairs_; ++pm) {
        const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns_;
        block.middleCols(static_cast<Eigen::Index>(pm) * nq_, nq_) =
            coef * f.rx.block(ra, col, 1, ns_).transpose() *
            (f.tx.block(tb, col, 1, ns_) * f.z[static_cast<std::size_t>(zc)]);
      }
      d.col(7 * k + i) = Eigen::Map<const Eigen::VectorXcd>(block.data(), rows);
    }
  }
  return d;
}

}  // namespace canyon::bounds
