#include "channel/bounds/ChannelFisher.h"

#include <cmath>
#include <stdexcept>

#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/Constants.h"

namespace canyon::bounds {
namespace {

using cd = std::complex<double>;
constexpr cd kJ{0.0, 1.0};

/// d a(v) / dv = -j pi n a(v)_n: the element-wise factor.
void steeringDerivative1d(const Eigen::VectorXcd& a, Eigen::VectorXcd* da) {
  da->resize(a.size());
  for (Eigen::Index n = 0; n < a.size(); ++n) (*da)[n] = -kJ * kPi * static_cast<double>(n) * a[n];
}

/// Spatial frequencies v = cos el sin az, u = sin el of a local direction and their
/// derivatives with respect to (az, el).
struct SpatialChain {
  double v, u, dv_daz, dv_del, du_del;
};
SpatialChain spatialChain(const radio::Direction& d) {
  const double ca = std::cos(d.az_rad), sa = std::sin(d.az_rad);
  const double ce = std::cos(d.el_rad), se = std::sin(d.el_rad);
  return {ce * sa, se, ce * ca, -se * sa, ce};
}

/// Beam responses of one array end over every beam b: f_b^H a(v, u) = (h_b^H a_h)(v_b^H a_v) and
/// its derivatives with respect to az and el (chain through v, u).
struct Responses {
  Eigen::VectorXcd value, d_az, d_el;
};
Responses responses(const Eigen::MatrixXcd& horizontal, const Eigen::MatrixXcd& vertical,
                    const radio::Direction& local) {
  const SpatialChain s = spatialChain(local);
  const Eigen::VectorXcd a_h = radio::steeringVector1d(s.v, static_cast<int>(horizontal.rows()));
  const Eigen::VectorXcd a_v = radio::steeringVector1d(s.u, static_cast<int>(vertical.rows()));
  Eigen::VectorXcd da_h, da_v;
  steeringDerivative1d(a_h, &da_h);
  steeringDerivative1d(a_v, &da_v);
  const Eigen::VectorXcd h = horizontal.adjoint() * a_h, dh = horizontal.adjoint() * da_h;
  const Eigen::VectorXcd v = vertical.adjoint() * a_v, dv = vertical.adjoint() * da_v;
  Responses r;
  r.value = h.cwiseProduct(v);
  const Eigen::VectorXcd d_v = dh.cwiseProduct(v), d_u = h.cwiseProduct(dv);
  r.d_az = s.dv_daz * d_v;
  r.d_el = s.dv_del * d_v + s.du_del * d_u;
  return r;
}

}  // namespace

bool ChannelFisherOptions::IsValid(std::string* why) const {
  if (!(min_path_energy_snr >= 0.0) || !std::isfinite(min_path_energy_snr)) {
    if (why) *why = "min_path_energy_snr must be a finite number >= 0";
    return false;
  }
  return true;
}

ChannelFisher::ChannelFisher(const radio::RadioOptions& radio, const ChannelFisherOptions& options)
    : options_(options), pulse_(radio.sample_period_s, radio.rolloff), num_taps_(radio.num_taps) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ChannelFisherOptions: " + why);
}

std::vector<LocalPath> ChannelFisher::localPaths(const std::vector<channel::Path>& paths, int array,
                                                 double heading_rad, double t_off_s,
                                                 const radio::BsArray& bs,
                                                 const radio::EgoArrayLayout& layout) {
  std::vector<LocalPath> out;
  out.reserve(paths.size());
  for (const channel::Path& p : paths) {
    LocalPath l;
    l.gain = p.gain;
    l.delay_in_window_s = p.delay_s - t_off_s;
    l.aoa_local =
        radio::egoLocalFromGlobal(layout, array, heading_rad, {p.aoa_az_rad, p.aoa_el_rad});
    l.aod_local = radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad});
    out.push_back(l);
  }
  return out;
}

void ChannelFisher::atoms(const std::vector<LocalPath>& paths, const std::vector<int>& use,
                          const radio::ArrayMeasurements& m, const radio::Measurements& all,
                          Eigen::MatrixXcd* x, Eigen::MatrixXcd* y) const {
  const int num_pairs = m.num_measurements, ns = m.num_streams, nq = m.num_pilots;
  const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs) * ns;
  if (m.combiners_horizontal.cols() != pair_cols || m.precoders_horizontal.cols() != pair_cols)
    throw std::invalid_argument("ChannelFisher: the measurements carry no Kronecker factors");
  const int num_paths = static_cast<int>(use.size());
  x->resize(3 * num_paths, pair_cols);
  y->resize(4 * num_paths, static_cast<Eigen::Index>(num_pairs) * nq);
  const double ts = pulse_.samplePeriod_s();
  Eigen::MatrixXcd z(ns, nq), dz(ns, nq);
  Eigen::Matrix<cd, Eigen::Dynamic, 3> rx(pair_cols, 3);
  for (int k = 0; k < num_paths; ++k) {
    const LocalPath& p = paths[static_cast<std::size_t>(use[static_cast<std::size_t>(k)])];
    // Receive side: whitened L_m^{-1} W_m^H a_r and its angle derivatives.
    const Responses r = responses(m.combiners_horizontal, m.combiners_vertical, p.aoa_local);
    rx.col(0) = r.value;
    rx.col(1) = r.d_az;
    rx.col(2) = r.d_el;
    for (int pm = 0; pm < num_pairs; ++pm) {
      const Eigen::Index c = static_cast<Eigen::Index>(pm) * ns;
      x->block(3 * k, c, 3, ns).noalias() =
          (m.whiteningInverse(pm) * rx.middleRows(c, ns)).transpose();
    }
    // Transmit side: a_t^H F_m = conj(F_m^H a_t).
    const Responses t = responses(m.precoders_horizontal, m.precoders_vertical, p.aod_local);
    // Pulse-delayed pilots Z and dZ / d(tau / T_s) = -T_s sum_d f_p'(d T_s - tau) S_d.
    z.setZero();
    dz.setZero();
    for (int d = 0; d < num_taps_; ++d) {
      const double td = d * ts - p.delay_in_window_s;
      const auto s_d = all.delayed_pilots.middleRows(static_cast<Eigen::Index>(d) * ns, ns);
      z += pulse_.value(td) * s_d;
      dz -= (ts * pulse_.derivative(td)) * s_d;
    }
    for (int pm = 0; pm < num_pairs; ++pm) {
      const Eigen::Index c = static_cast<Eigen::Index>(pm) * ns;
      const Eigen::Index q = static_cast<Eigen::Index>(pm) * nq;
      const Eigen::RowVectorXcd t0 = t.value.segment(c, ns).conjugate().transpose();
      y->block(4 * k + 0, q, 1, nq).noalias() = t0 * z;
      y->block(4 * k + 1, q, 1, nq).noalias() = t0 * dz;
      y->block(4 * k + 2, q, 1, nq).noalias() = t.d_az.segment(c, ns).conjugate().transpose() * z;
      y->block(4 * k + 3, q, 1, nq).noalias() = t.d_el.segment(c, ns).conjugate().transpose() * z;
    }
  }
}

Eigen::MatrixXd ChannelFisher::information(const std::vector<LocalPath>& paths,
                                           const std::vector<int>& use, const Eigen::MatrixXcd& x,
                                           const Eigen::MatrixXcd& y,
                                           const radio::ArrayMeasurements& m,
                                           const radio::Measurements& all) const {
  const int num_paths = static_cast<int>(use.size());
  const int ns = m.num_streams, nq = m.num_pilots;
  // Six distinct derivative atoms per path (Im alpha is j times the Re alpha atom):
  // tau, aoa_az, aoa_el, aod_az, aod_el, gain; each = (receive atom) x (transmit-time atom).
  constexpr int kAtoms = 6;
  constexpr int kRx[kAtoms] = {0, 1, 2, 0, 0, 0};
  constexpr int kTx[kAtoms] = {1, 0, 0, 2, 3, 0};
  const int n = kAtoms * num_paths;
  std::vector<int> xr(static_cast<std::size_t>(n)), yr(static_cast<std::size_t>(n));
  for (int k = 0; k < num_paths; ++k)
    for (int a = 0; a < kAtoms; ++a) {
      xr[static_cast<std::size_t>(kAtoms * k + a)] = 3 * k + kRx[a];
      yr[static_cast<std::size_t>(kAtoms * k + a)] = 4 * k + kTx[a];
    }
  // H(i, j) = sum_m (x_i^H x_j)(y_i^H y_j) = <D_i, D_j> of the unit-coefficient derivatives.
  Eigen::MatrixXcd h = Eigen::MatrixXcd::Zero(n, n);
  Eigen::MatrixXcd xg(3 * num_paths, 3 * num_paths), yg(4 * num_paths, 4 * num_paths);
  for (int pm = 0; pm < m.num_measurements; ++pm) {
    const auto xm = x.middleCols(static_cast<Eigen::Index>(pm) * ns, ns);
    const auto ym = y.middleCols(static_cast<Eigen::Index>(pm) * nq, nq);
    xg.noalias() = xm.conjugate() * xm.transpose();
    yg.noalias() = ym.conjugate() * ym.transpose();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i)
        h(i, j) += xg(xr[static_cast<std::size_t>(i)], xr[static_cast<std::size_t>(j)]) *
                   yg(yr[static_cast<std::size_t>(i)], yr[static_cast<std::size_t>(j)]);
  }
  // J = (2 / sigma^2) Re{conj(a_i) a_j H_ij}: a = c_l = sqrt(P_t) alpha_l for the geometric
  // parameters, sqrt(P_t) for Re alpha and j sqrt(P_t) for Im alpha. Delay per second.
  const int np = 7 * num_paths;
  std::vector<int> atom(static_cast<std::size_t>(np));
  std::vector<cd> coef(static_cast<std::size_t>(np));
  std::vector<double> unit(static_cast<std::size_t>(np), 1.0);
  const double s = all.sqrt_tx_power;
  for (int k = 0; k < num_paths; ++k) {
    const cd c = s * paths[static_cast<std::size_t>(use[static_cast<std::size_t>(k)])].gain;
    for (int t = 0; t < 7; ++t) {
      const std::size_t i = static_cast<std::size_t>(7 * k + t);
      atom[i] = kAtoms * k + (t < 5 ? t : 5);
      coef[i] = t < 5 ? c : (t == 5 ? cd(s, 0.0) : cd(0.0, s));
    }
    unit[static_cast<std::size_t>(7 * k + kDelay)] = 1.0 / pulse_.samplePeriod_s();
  }
  const double scale = 2.0 / all.noise_variance_w;
  Eigen::MatrixXd j(np, np);
  for (int b = 0; b < np; ++b)
    for (int a = 0; a <= b; ++a) {
      const int ia = atom[static_cast<std::size_t>(a)], ib = atom[static_cast<std::size_t>(b)];
      const cd hab = ia <= ib ? h(ia, ib) : std::conj(h(ib, ia));
      const double v = scale *
                       std::real(std::conj(coef[static_cast<std::size_t>(a)]) *
                                 coef[static_cast<std::size_t>(b)] * hab) *
                       unit[static_cast<std::size_t>(a)] * unit[static_cast<std::size_t>(b)];
      j(a, b) = v;
      j(b, a) = v;
    }
  return j;
}

Eigen::MatrixXd ChannelFisher::fullInformation(const std::vector<LocalPath>& paths,
                                               const radio::ArrayMeasurements& m,
                                               const radio::Measurements& all) const {
  std::vector<int> use(paths.size());
  for (std::size_t k = 0; k < paths.size(); ++k) use[k] = static_cast<int>(k);
  if (m.num_measurements == 0 || paths.empty())
    return Eigen::MatrixXd::Zero(7 * static_cast<Eigen::Index>(paths.size()),
                                 7 * static_cast<Eigen::Index>(paths.size()));
  Eigen::MatrixXcd x, y;
  atoms(paths, use, m, all, &x, &y);
  return information(paths, use, x, y, m, all);
}

Eigen::MatrixXcd ChannelFisher::mean(const std::vector<LocalPath>& paths,
                                     const radio::ArrayMeasurements& m,
                                     const radio::Measurements& all) const {
  const int ns = m.num_streams, nq = m.num_pilots;
  Eigen::MatrixXcd out =
      Eigen::MatrixXcd::Zero(ns, static_cast<Eigen::Index>(m.num_measurements) * nq);
  if (m.num_measurements == 0 || paths.empty()) return out;
  std::vector<int> use(paths.size());
  for (std::size_t k = 0; k < paths.size(); ++k) use[k] = static_cast<int>(k);
  Eigen::MatrixXcd x, y;
  atoms(paths, use, m, all, &x, &y);
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const cd c = all.sqrt_tx_power * paths[k].gain;
    const Eigen::Index ki = static_cast<Eigen::Index>(k);
    for (int pm = 0; pm < m.num_measurements; ++pm)
      out.middleCols(static_cast<Eigen::Index>(pm) * nq, nq).noalias() +=
          c * x.block(3 * ki, static_cast<Eigen::Index>(pm) * ns, 1, ns).transpose() *
          y.block(4 * ki, static_cast<Eigen::Index>(pm) * nq, 1, nq);
  }
  return out;
}

ArrayChannelFisher ChannelFisher::compute(const std::vector<LocalPath>& paths,
                                          const radio::ArrayMeasurements& m,
                                          const radio::Measurements& all) const {
  ArrayChannelFisher out;
  out.bounds.assign(paths.size(), PathBound{});
  out.energy_snr.assign(paths.size(), 0.0);
  if (m.num_measurements == 0 || paths.empty()) return out;
  std::vector<int> every(paths.size());
  for (std::size_t k = 0; k < paths.size(); ++k) every[k] = static_cast<int>(k);
  Eigen::MatrixXcd x, y;
  atoms(paths, every, m, all, &x, &y);
  // Energy of path l: |c_l|^2 sum_m ||r_{m,l}||^2 ||t_{m,l} Z_l||^2 / sigma^2.
  const int ns = m.num_streams, nq = m.num_pilots;
  std::vector<int> use;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const Eigen::Index ki = static_cast<Eigen::Index>(k);
    double e = 0.0;
    for (int pm = 0; pm < m.num_measurements; ++pm)
      e += x.block(3 * ki, static_cast<Eigen::Index>(pm) * ns, 1, ns).squaredNorm() *
           y.block(4 * ki, static_cast<Eigen::Index>(pm) * nq, 1, nq).squaredNorm();
    e *= std::norm(all.sqrt_tx_power * paths[k].gain) / all.noise_variance_w;
    out.energy_snr[k] = e;
    if (e >= options_.min_path_energy_snr && e > 0.0) use.push_back(static_cast<int>(k));
  }
  out.paths = use;
  if (use.empty()) return out;
  const int num_paths = static_cast<int>(use.size());
  Eigen::MatrixXcd xs(3 * num_paths, x.cols()), ys(4 * num_paths, y.cols());
  for (int k = 0; k < num_paths; ++k) {
    xs.middleRows(3 * k, 3) = x.middleRows(3 * use[static_cast<std::size_t>(k)], 3);
    ys.middleRows(4 * k, 4) = y.middleRows(4 * use[static_cast<std::size_t>(k)], 4);
  }
  const Eigen::MatrixXd full = information(paths, use, xs, ys, m, all);
  // Geometric parameters first, the gains after: then the gains are the trailing nuisance.
  const int geo = kNumPathParameters * num_paths;
  Eigen::VectorXi order(7 * num_paths);
  for (int k = 0; k < num_paths; ++k)
    for (int t = 0; t < 7; ++t)
      order[t < 5 ? kNumPathParameters * k + t : geo + 2 * k + (t - 5)] = 7 * k + t;
  Eigen::MatrixXd permuted(7 * num_paths, 7 * num_paths);
  for (int a = 0; a < 7 * num_paths; ++a)
    for (int b = 0; b < 7 * num_paths; ++b) permuted(a, b) = full(order[a], order[b]);
  if (!schurComplement(permuted, geo, &out.information)) return out;
  Eigen::MatrixXd covariance;
  if (!inverseInformation(out.information, &covariance)) return out;
  for (int k = 0; k < num_paths; ++k) {
    const auto sd = [&](int t) {
      return std::sqrt(covariance(kNumPathParameters * k + t, kNumPathParameters * k + t));
    };
    PathBound& b = out.bounds[static_cast<std::size_t>(use[static_cast<std::size_t>(k)])];
    b.valid = true;
    b.delay_s = sd(kDelay);
    b.aoa_az_rad = sd(kAoaAz);
    b.aoa_el_rad = sd(kAoaEl);
    b.aod_az_rad = sd(kAodAz);
    b.aod_el_rad = sd(kAodEl);
  }
  return out;
}

}  // namespace canyon::bounds
