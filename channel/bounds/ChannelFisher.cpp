#include "channel/bounds/ChannelFisher.h"

#include <algorithm>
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

/// Beam responses of one array end over every beam b, for every direction k in `local`:
/// f_b^H a(v, u) = (h_b^H a_h)(v_b^H a_v) (column k of `value`) and, with `derivatives`, its
/// derivatives with respect to az and el (chain through v, u). One product per factor for all
/// directions.
struct Responses {
  Eigen::MatrixXcd value, d_az, d_el;
};
Responses responses(const Eigen::MatrixXcd& horizontal, const Eigen::MatrixXcd& vertical,
                    const std::vector<radio::Direction>& local, bool derivatives) {
  const Eigen::Index n = static_cast<Eigen::Index>(local.size());
  const Eigen::Index columns = derivatives ? 2 * n : n;  // a, then da
  Eigen::MatrixXcd a_h(horizontal.rows(), columns), a_v(vertical.rows(), columns);
  std::vector<SpatialChain> chain(local.size());
  for (Eigen::Index k = 0; k < n; ++k) {
    const SpatialChain& c = chain[static_cast<std::size_t>(k)] =
        spatialChain(local[static_cast<std::size_t>(k)]);
    a_h.col(k) = radio::steeringVector1d(c.v, static_cast<int>(horizontal.rows()));
    a_v.col(k) = radio::steeringVector1d(c.u, static_cast<int>(vertical.rows()));
    if (derivatives) {
      Eigen::VectorXcd d;
      steeringDerivative1d(a_h.col(k), &d);
      a_h.col(n + k) = d;
      steeringDerivative1d(a_v.col(k), &d);
      a_v.col(n + k) = d;
    }
  }
  const Eigen::MatrixXcd h = horizontal.adjoint() * a_h, v = vertical.adjoint() * a_v;
  Responses r;
  r.value = h.leftCols(n).cwiseProduct(v.leftCols(n));
  if (!derivatives) return r;
  r.d_az.resize(h.rows(), n);
  r.d_el.resize(h.rows(), n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const SpatialChain& c = chain[static_cast<std::size_t>(k)];
    const Eigen::VectorXcd d_v = h.col(n + k).cwiseProduct(v.col(k));
    r.d_az.col(k) = c.dv_daz * d_v;
    r.d_el.col(k) = c.dv_del * d_v + c.du_del * h.col(k).cwiseProduct(v.col(n + k));
  }
  return r;
}

}  // namespace

bool ChannelFisherOptions::IsValid(std::string* why) const {
  if (!(min_path_energy_snr >= 0.0) || !std::isfinite(min_path_energy_snr)) {
    if (why) *why = "min_path_energy_snr must be a finite number >= 0";
    return false;
  }
  if (max_paths < 0) {
    if (why) *why = "max_paths must be >= 0 (0: no limit)";
    return false;
  }
  if (!(max_below_strongest_db > 0.0)) {
    if (why) *why = "max_below_strongest_db must be > 0 (inf: keep every path)";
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

ChannelFisher::Atoms ChannelFisher::atoms(const std::vector<LocalPath>& paths,
                                          const std::vector<int>& use,
                                          const radio::ArrayMeasurements& m,
                                          const radio::Measurements& all, bool derivatives) const {
  const int num_pairs = m.num_measurements, ns = m.num_streams, nq = m.num_pilots;
  const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs) * ns;
  if (m.combiners_horizontal.cols() != pair_cols || m.precoders_horizontal.cols() != pair_cols)
    throw std::invalid_argument("ChannelFisher: the measurements carry no Kronecker factors");
  const int num_paths = static_cast<int>(use.size());
  const int num_rx = derivatives ? 3 : 1;  // r (dr/daz, dr/del)
  Atoms out;
  out.rx.setZero(3 * num_paths, pair_cols);
  out.tx.setZero(3 * num_paths, pair_cols);
  out.z.setZero(2 * static_cast<Eigen::Index>(num_paths) * ns, nq);
  const double ts = pulse_.samplePeriod_s();
  std::vector<radio::Direction> aoa(use.size()), aod(use.size());
  for (std::size_t k = 0; k < use.size(); ++k) {
    aoa[k] = paths[static_cast<std::size_t>(use[k])].aoa_local;
    aod[k] = paths[static_cast<std::size_t>(use[k])].aod_local;
  }
  // Receive side: whitened L_m^{-1} W_m^H a_r and its angle derivatives; transmit side
  // a_t^H F_m = conj(F_m^H a_t).
  const Responses r = responses(m.combiners_horizontal, m.combiners_vertical, aoa, derivatives);
  const Responses t = responses(m.precoders_horizontal, m.precoders_vertical, aod, derivatives);
  Eigen::Matrix<cd, Eigen::Dynamic, 3> rx(pair_cols, 3);
  Eigen::Matrix<cd, Eigen::Dynamic, 3> whitened(ns, 3);
  for (int k = 0; k < num_paths; ++k) {
    const LocalPath& p = paths[static_cast<std::size_t>(use[static_cast<std::size_t>(k)])];
    rx.col(0) = r.value.col(k);
    if (derivatives) {
      rx.col(1) = r.d_az.col(k);
      rx.col(2) = r.d_el.col(k);
    }
    for (int pm = 0; pm < num_pairs; ++pm) {
      const Eigen::Index c = static_cast<Eigen::Index>(pm) * ns;
      whitened.leftCols(num_rx).noalias() = m.whiteningInverse(pm) * rx.block(c, 0, ns, num_rx);
      out.rx.block(3 * k, c, num_rx, ns) = whitened.leftCols(num_rx).transpose();
    }
    out.tx.row(3 * k) = t.value.col(k).conjugate().transpose();
    if (derivatives) {
      out.tx.row(3 * k + 1) = t.d_az.col(k).conjugate().transpose();
      out.tx.row(3 * k + 2) = t.d_el.col(k).conjugate().transpose();
    }
    // Pulse-delayed pilots Z and dZ / d(tau / T_s) = -T_s sum_d f_p'(d T_s - tau) S_d.
    auto z = out.z.middleRows(2 * static_cast<Eigen::Index>(k) * ns, ns);
    auto dz = out.z.middleRows((2 * static_cast<Eigen::Index>(k) + 1) * ns, ns);
    for (int d = 0; d < num_taps_; ++d) {
      const double td = d * ts - p.delay_in_window_s;
      const auto s_d = all.delayed_pilots.middleRows(static_cast<Eigen::Index>(d) * ns, ns);
      z += pulse_.value(td) * s_d;
      if (derivatives) dz -= (ts * pulse_.derivative(td)) * s_d;
    }
  }
  return out;
}

Eigen::MatrixXd ChannelFisher::information(const std::vector<LocalPath>& paths,
                                           const std::vector<int>& use, const Atoms& at,
                                           const radio::ArrayMeasurements& m,
                                           const radio::Measurements& all,
                                           Workspace* workspace) const {
  const int num_paths = static_cast<int>(use.size());
  const int ns = m.num_streams;
  const Eigen::Index num_pairs = m.num_measurements;
  Workspace local;
  Workspace& w = workspace ? *workspace : local;
  const auto view = [](Eigen::VectorXcd& storage, Eigen::Index rows, Eigen::Index cols) {
    if (storage.size() < rows * cols) storage.resize(rows * cols);
    return Eigen::Map<Eigen::MatrixXcd>(storage.data(), rows, cols);
  };
  // Six distinct derivative atoms per path (Im alpha is j times the Re alpha atom): tau,
  // aoa_az, aoa_el, aod_az, aod_el, gain; each the outer product of a receive vector (kRx: r,
  // dr/daz, dr/del) and a row (kTx: t, dt/daz, dt/del) times kZ (Z or dZ).
  constexpr int kAtoms = 6;
  constexpr int kRx[kAtoms] = {0, 1, 2, 0, 0, 0};
  constexpr int kTx[kAtoms] = {0, 0, 0, 1, 2, 0};
  constexpr int kZ[kAtoms] = {1, 0, 0, 0, 0, 0};
  const int n = kAtoms * num_paths;
  // Transmit-time atoms (t, Z), (t, dZ), (dt/daz, Z), (dt/del, Z): their Gram needs only
  // K = conj(Z_all) Z_all^T (pilots and pulse, the same for every pair):
  //   (t Z)^H-inner (t' Z') = conj(t) K t'^T.
  constexpr int kYAtoms = 4;
  constexpr int kYTx[kYAtoms] = {0, 0, 1, 2};
  constexpr int kYZ[kYAtoms] = {0, 1, 0, 0};
  int y_of_atom[kAtoms];
  for (int a = 0; a < kAtoms; ++a)
    for (int b = 0; b < kYAtoms; ++b)
      if (kYTx[b] == kTx[a] && kYZ[b] == kZ[a]) y_of_atom[a] = b;
  const int nx = 3 * num_paths, ny = kYAtoms * num_paths;
  // K = conj(Z) conj(Z)^H: its lower triangle as a rank update (half the product), then mirrored.
  auto k_all = view(w.k_all, at.z.rows(), at.z.rows());
  k_all.setZero();
  k_all.selfadjointView<Eigen::Lower>().rankUpdate(at.z.conjugate());
  k_all.triangularView<Eigen::StrictlyUpper>() = k_all.adjoint();
  // H(i, j) = sum_m (x_i^H x_j)_m (y_i^H y_j)_m = <D_i, D_j> of the unit-coefficient
  // derivatives. Both inner products are formed for every pair m at once, as columns over m
  // (rx_m(m, s nx + a) = element s of r_a in pair m; tx_m likewise), only for a <= b (they are
  // Hermitian in the atoms), and H is a sum over m of their products.
  auto rx_m = view(w.rx, num_pairs, static_cast<Eigen::Index>(ns) * nx);
  auto tx_m = view(w.tx, num_pairs, static_cast<Eigen::Index>(ns) * ny);
  for (Eigen::Index pm = 0; pm < num_pairs; ++pm)
    for (int s = 0; s < ns; ++s) {
      const Eigen::Index c = pm * ns + s;
      for (int a = 0; a < nx; ++a) rx_m(pm, s * nx + a) = at.rx(a, c);
      for (int k = 0; k < num_paths; ++k)
        for (int b = 0; b < kYAtoms; ++b)
          tx_m(pm, s * ny + kYAtoms * k + b) = at.tx(3 * k + kYTx[b], c);
    }
  const auto xcol = [&](int s, int a) { return rx_m.col(static_cast<Eigen::Index>(s) * nx + a); };
  const auto tcol = [&](int s, int j) { return tx_m.col(static_cast<Eigen::Index>(s) * ny + j); };
  // xg(:, a nx + b) = (x_a^H x_b)_m.
  auto xg = view(w.x_gram, num_pairs, static_cast<Eigen::Index>(nx) * nx);
  for (int b = 0; b < nx; ++b)
    for (int a = 0; a <= b; ++a) {
      auto g = xg.col(static_cast<Eigen::Index>(a) * nx + b);
      g = xcol(0, a).conjugate().cwiseProduct(xcol(0, b));
      for (int s = 1; s < ns; ++s) g += xcol(s, a).conjugate().cwiseProduct(xcol(s, b));
      if (a != b) xg.col(static_cast<Eigen::Index>(b) * nx + a) = g.conjugate();
    }
  // yg(:, i ny + j) = (conj(t_i) K_{z_i, z_j} t_j^T)_m: per atom j the products
  // ku(m, r) = sum_s K(r, z_j s) t_j(m, s) for the rows r of the atoms i <= j, then per i the
  // sum over its rows.
  const auto z_row = [&](int j) {  // first row of atom j's Z block in K
    return static_cast<Eigen::Index>(2 * (j / kYAtoms) + kYZ[j % kYAtoms]) * ns;
  };
  auto yg = view(w.y_gram, num_pairs, static_cast<Eigen::Index>(ny) * ny);
  auto tj = view(w.t_atom, num_pairs, ns);
  view(w.ku, num_pairs, k_all.rows());  // the largest ku below: no reallocation in the loop
  for (int j = 0; j < ny; ++j) {
    for (int s = 0; s < ns; ++s) tj.col(s) = tcol(s, j);
    const Eigen::Index rows = static_cast<Eigen::Index>(2 * (j / kYAtoms) + 2) * ns;
    auto ku = view(w.ku, num_pairs, rows);
    ku.noalias() = tj * k_all.block(0, z_row(j), rows, ns).transpose();
    for (int i = 0; i <= j; ++i) {
      auto g = yg.col(static_cast<Eigen::Index>(i) * ny + j);
      const Eigen::Index r = z_row(i);
      g = tcol(0, i).conjugate().cwiseProduct(ku.col(r));
      for (int s = 1; s < ns; ++s) g += tcol(s, i).conjugate().cwiseProduct(ku.col(r + s));
      if (i != j) yg.col(static_cast<Eigen::Index>(j) * ny + i) = g.conjugate();
    }
  }
  Eigen::MatrixXcd h(n, n);
  for (int k = 0; k < num_paths; ++k)
    for (int a = 0; a < kAtoms; ++a) {
      const int j = kAtoms * k + a;
      const Eigen::Index xj = 3 * k + kRx[a], yj = kYAtoms * k + y_of_atom[a];
      for (int k2 = 0; k2 <= k; ++k2)
        for (int a2 = 0; a2 < kAtoms && kAtoms * k2 + a2 <= j; ++a2) {
          const Eigen::Index xi = 3 * k2 + kRx[a2], yi = kYAtoms * k2 + y_of_atom[a2];
          h(kAtoms * k2 + a2, j) = xg.col(xi * nx + xj).cwiseProduct(yg.col(yi * ny + yj)).sum();
        }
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

namespace {

std::vector<int> allPaths(std::size_t n) {
  std::vector<int> use(n);
  for (std::size_t k = 0; k < n; ++k) use[k] = static_cast<int>(k);
  return use;
}

}  // namespace

Eigen::MatrixXd ChannelFisher::fullInformation(const std::vector<LocalPath>& paths,
                                               const radio::ArrayMeasurements& m,
                                               const radio::Measurements& all) const {
  if (m.num_measurements == 0 || paths.empty())
    return Eigen::MatrixXd::Zero(7 * static_cast<Eigen::Index>(paths.size()),
                                 7 * static_cast<Eigen::Index>(paths.size()));
  const std::vector<int> use = allPaths(paths.size());
  return information(paths, use, atoms(paths, use, m, all, true), m, all, nullptr);
}

Eigen::MatrixXcd ChannelFisher::mean(const std::vector<LocalPath>& paths,
                                     const radio::ArrayMeasurements& m,
                                     const radio::Measurements& all) const {
  const int ns = m.num_streams, nq = m.num_pilots;
  Eigen::MatrixXcd out =
      Eigen::MatrixXcd::Zero(ns, static_cast<Eigen::Index>(m.num_measurements) * nq);
  if (m.num_measurements == 0 || paths.empty()) return out;
  const Atoms at = atoms(paths, allPaths(paths.size()), m, all, false);
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const cd c = all.sqrt_tx_power * paths[k].gain;
    const Eigen::Index ki = static_cast<Eigen::Index>(k);
    const auto z = at.z.middleRows(2 * ki * ns, ns);
    for (int pm = 0; pm < m.num_measurements; ++pm) {
      const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns;
      out.middleCols(static_cast<Eigen::Index>(pm) * nq, nq).noalias() +=
          c * at.rx.block(3 * ki, col, 1, ns).transpose() * (at.tx.block(3 * ki, col, 1, ns) * z);
    }
  }
  return out;
}

ArrayChannelFisher ChannelFisher::compute(const std::vector<LocalPath>& paths,
                                          const radio::ArrayMeasurements& m,
                                          const radio::Measurements& all,
                                          Workspace* workspace) const {
  ArrayChannelFisher out;
  out.bounds.assign(paths.size(), PathBound{});
  out.energy_snr.assign(paths.size(), 0.0);
  if (m.num_measurements == 0 || paths.empty()) return out;
  const std::vector<int> every = allPaths(paths.size());
  // Values only for the energies of every path; the derivatives for the paths kept.
  const Atoms at = atoms(paths, every, m, all, false);
  // Energy of path l: |c_l|^2 sum_m ||r_{m,l}||^2 ||t_{m,l} Z_l||^2 / sigma^2, with
  // ||t Z||^2 = t (Z Z^H) t^H.
  const int ns = m.num_streams;
  double strongest = 0.0;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const Eigen::Index ki = static_cast<Eigen::Index>(k);
    const auto z = at.z.middleRows(2 * ki * ns, ns);
    const Eigen::MatrixXcd zz = z * z.adjoint();
    double e = 0.0;
    for (int pm = 0; pm < m.num_measurements; ++pm) {
      const Eigen::Index col = static_cast<Eigen::Index>(pm) * ns;
      const auto t = at.tx.block(3 * ki, col, 1, ns);
      e += at.rx.block(3 * ki, col, 1, ns).squaredNorm() * std::real((t * zz * t.adjoint())(0, 0));
    }
    e *= std::norm(all.sqrt_tx_power * paths[k].gain) / all.noise_variance_w;
    out.energy_snr[k] = e;
    strongest = std::max(strongest, e);
  }
  const double floor =
      std::max(options_.min_path_energy_snr,
               strongest * std::pow(10.0, -options_.max_below_strongest_db / 10.0));
  std::vector<int> use;
  for (std::size_t k = 0; k < paths.size(); ++k)
    if (out.energy_snr[k] >= floor && out.energy_snr[k] > 0.0) use.push_back(static_cast<int>(k));
  if (options_.max_paths > 0 && static_cast<int>(use.size()) > options_.max_paths) {
    // The most energetic max_paths, kept in path order.
    std::vector<int> by_energy = use;
    std::stable_sort(by_energy.begin(), by_energy.end(),
                     [&](int a, int b) { return out.energy_snr[a] > out.energy_snr[b]; });
    by_energy.resize(static_cast<std::size_t>(options_.max_paths));
    std::sort(by_energy.begin(), by_energy.end());
    use = by_energy;
  }
  out.paths = use;
  if (use.empty()) return out;
  const int num_paths = static_cast<int>(use.size());
  const Eigen::MatrixXd full =
      information(paths, use, atoms(paths, use, m, all, true), m, all, workspace);
  // Geometric parameters first, the gains after: then the gains are the trailing nuisance.
  const int geo = kNumPathParameters * num_paths;
  Eigen::VectorXi order(7 * num_paths);
  for (int k = 0; k < num_paths; ++k)
    for (int t = 0; t < 7; ++t)
      order[t < 5 ? kNumPathParameters * k + t : geo + 2 * k + (t - 5)] = 7 * k + t;
  Eigen::MatrixXd permuted(7 * num_paths, 7 * num_paths);
  for (int a = 0; a < 7 * num_paths; ++a)
    for (int b = 0; b < 7 * num_paths; ++b) permuted(a, b) = full(order[a], order[b]);
  if (!schurComplement(permuted, geo, &out.information, options_.inverse)) return out;
  Eigen::MatrixXd covariance;
  if (!inverseInformation(out.information, &covariance, 1e-12, options_.inverse)) return out;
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
