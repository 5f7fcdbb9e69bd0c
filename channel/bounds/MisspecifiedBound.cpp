#include "channel/bounds/MisspecifiedBound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Eigen/Dense>

#include "channel/bounds/OptimalAssignment.h"
#include "channel/radio/Ura.h"

namespace canyon::bounds {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vector5d geometricOf(const LocalPath& p) {
  Vector5d v;
  v << p.delay_in_window_s, p.aoa_local.az_rad, p.aoa_local.el_rad, p.aod_local.az_rad,
      p.aod_local.el_rad;
  return v;
}

PathBound boundFromCovariance(const Eigen::MatrixXd& cov, int k) {
  PathBound b;
  const auto sd = [&](int t) {
    const double v = cov(kNumPathParameters * k + t, kNumPathParameters * k + t);
    return v >= 0.0 ? std::sqrt(v) : kNaN;
  };
  b.delay_s = sd(kDelay);
  b.aoa_az_rad = sd(kAoaAz);
  b.aoa_el_rad = sd(kAoaEl);
  b.aod_az_rad = sd(kAodAz);
  b.aod_el_rad = sd(kAodEl);
  b.valid = std::isfinite(b.delay_s) && std::isfinite(b.aoa_az_rad) &&
            std::isfinite(b.aoa_el_rad) && std::isfinite(b.aod_az_rad) &&
            std::isfinite(b.aod_el_rad);
  return b;
}

}  // namespace

bool MisspecifiedBoundOptions::IsValid(std::string* why) const {
  if (num_paths < 1) {
    if (why) *why = "num_paths must be >= 1";
    return false;
  }
  std::string inner;
  if (!pseudo_true.IsValid(&inner)) {
    if (why) *why = "pseudo_true." + inner;
    return false;
  }
  if (!distance.IsValid(&inner)) {
    if (why) *why = "distance." + inner;
    return false;
  }
  return true;
}

PathPoint pathPointOf(const LocalPath& p) {
  return PathPoint{p.delay_in_window_s, p.aoa_local.az_rad, p.aoa_local.el_rad, p.aod_local.az_rad,
                   p.aod_local.el_rad};
}

MisspecifiedBoundCalculator::MisspecifiedBoundCalculator(const radio::RadioOptions& radio,
                                                         const MisspecifiedBoundOptions& options)
    : options_(options), solver_(radio, options.pseudo_true), model_(radio) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MisspecifiedBoundOptions: " + why);
}

Eigen::MatrixXcd MisspecifiedBoundCalculator::mean(const std::vector<LocalPath>& paths,
                                                   const radio::ArrayMeasurements& m,
                                                   const radio::Measurements& all) const {
  model_.evaluate(paths, m, all);
  return model_.mean();
}

ArrayMisspecifiedBound MisspecifiedBoundCalculator::compute(
    const std::vector<LocalPath>& truth, const std::vector<std::vector<LocalPath>>& starts,
    const radio::ArrayMeasurements& m, const radio::Measurements& all) const {
  ArrayMisspecifiedBound out;
  if (m.num_measurements == 0 || truth.empty()) return out;
  model_.evaluate(truth, m, all);
  const Eigen::MatrixXcd mu_bar = model_.mean();
  const double sigma2 = all.noise_variance_w;
  out.truth_energy_snr = mu_bar.squaredNorm() / sigma2;
  // Energy of each true path in the measurements: |c_l|^2 b_l^H b_l.
  const Eigen::VectorXd energy = model_.basisGram().diagonal().real().cwiseProduct(
      Eigen::VectorXd::NullaryExpr(static_cast<Eigen::Index>(truth.size()), [&](Eigen::Index k) {
        return std::norm(all.sqrt_tx_power * truth[static_cast<std::size_t>(k)].gain);
      }));
  const int n = std::min(options_.num_paths, static_cast<int>(truth.size()));
  std::vector<int> order(truth.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return energy[a] > energy[b]; });
  std::vector<std::vector<LocalPath>> all_starts;
  std::vector<LocalPath> strongest;
  for (int k = 0; k < n; ++k)
    strongest.push_back(truth[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])]);
  all_starts.push_back(std::move(strongest));
  for (const std::vector<LocalPath>& s : starts) {
    if (s.empty()) continue;
    std::vector<LocalPath> t = s;
    std::stable_sort(t.begin(), t.end(), [](const LocalPath& a, const LocalPath& b) {
      return std::abs(a.gain) > std::abs(b.gain);
    });
    if (static_cast<int>(t.size()) > n) t.resize(static_cast<std::size_t>(n));
    all_starts.push_back(std::move(t));
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < all_starts.size(); ++s) {
    PseudoTrueFit fit = solver_.fit(mu_bar, all_starts[s], m, all);
    out.start_costs.push_back(fit.cost / sigma2);
    if (fit.cost < best) {
      best = fit.cost;
      out.start = static_cast<int>(s);
      out.pseudo_true = std::move(fit.paths);
    }
  }
  // theta_bar: the one-to-one assignment of pseudo-true to true paths on the path distance.
  Eigen::MatrixXd cost(static_cast<Eigen::Index>(out.pseudo_true.size()),
                       static_cast<Eigen::Index>(truth.size()));
  for (std::size_t i = 0; i < out.pseudo_true.size(); ++i)
    for (std::size_t j = 0; j < truth.size(); ++j)
      cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          pathDistance(pathPointOf(out.pseudo_true[i]), pathPointOf(truth[j]), options_.distance);
  out.truth_index = optimalAssignment(cost);
  boundAt(mu_bar, truth, m, all, &out);
  return out;
}

void MisspecifiedBoundCalculator::boundAt(const Eigen::MatrixXcd& mu_bar,
                                          const std::vector<LocalPath>& truth,
                                          const radio::ArrayMeasurements& m,
                                          const radio::Measurements& all,
                                          ArrayMisspecifiedBound* out) const {
  const int n = static_cast<int>(out->pseudo_true.size());
  const int np = 7 * n, ng = kNumPathParameters * n;
  const double sigma2 = all.noise_variance_w;
  model_.evaluate(out->pseudo_true, m, all);
  const Eigen::MatrixXcd eps = mu_bar - model_.mean();
  out->model_error_snr = eps.squaredNorm() / sigma2;
  out->information = solver_.fisher().fullInformation(out->pseudo_true, m, all);
  const double s2 = 2.0 / sigma2;
  const Eigen::VectorXd g = s2 * model_.gradient(eps);
  out->a = s2 * model_.curvature(eps) - out->information;
  out->b = out->information + g * g.transpose();
  // Stationarity: the cosine between eps and each derivative direction.
  out->stationarity = 0.0;
  const double eps_norm = eps.norm();
  for (int i = 0; i < np; ++i) {
    const double d_norm = std::sqrt(out->information(i, i) / s2);
    if (d_norm > 0.0 && eps_norm > 0.0)
      out->stationarity = std::max(out->stationarity, std::abs(g[i] / s2) / (d_norm * eps_norm));
  }
  out->mcrb.setConstant(np, np, kNaN);
  out->lb.setConstant(ng, ng, kNaN);
  out->bias.assign(static_cast<std::size_t>(n), Vector5d::Constant(kNaN));
  out->mcrb_sd.assign(static_cast<std::size_t>(n), PathBound{});
  out->lb_sd.assign(static_cast<std::size_t>(n), PathBound{});
  out->valid = false;
  if (n == 0) return;
  // A^{-1} through the unit-diagonal scaling of the Fisher information; at a minimum of the
  // cost -A is positive definite.
  const Eigen::VectorXd d = out->information.diagonal();
  if (!d.allFinite() || (d.array() <= 0.0).any()) return;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd neg_a = -(s.asDiagonal() * out->a * s.asDiagonal());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (neg_a + neg_a.transpose()));
  if (eig.info() != Eigen::Success) return;
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  if (!(lambda[0] > 1e-12 * lambda[np - 1])) return;
  const Eigen::MatrixXd a_inv =
      -(s.asDiagonal() * eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() *
        eig.eigenvectors().transpose() * s.asDiagonal());
  Eigen::MatrixXd mcrb = a_inv * out->b * a_inv;
  out->mcrb = 0.5 * (mcrb + mcrb.transpose());
  Eigen::VectorXi geo(ng);
  for (int k = 0; k < n; ++k)
    for (int t = 0; t < kNumPathParameters; ++t) geo[kNumPathParameters * k + t] = 7 * k + t;
  Eigen::MatrixXd mcrb_geo(ng, ng);
  for (int i = 0; i < ng; ++i)
    for (int j = 0; j < ng; ++j) mcrb_geo(i, j) = out->mcrb(geo[i], geo[j]);
  Eigen::VectorXd bias(ng);
  for (int k = 0; k < n; ++k) {
    const int t = k < static_cast<int>(out->truth_index.size())
                      ? out->truth_index[static_cast<std::size_t>(k)]
                      : -1;
    Vector5d b = Vector5d::Constant(kNaN);
    if (t >= 0) {
      b = geometricOf(out->pseudo_true[static_cast<std::size_t>(k)]) -
          geometricOf(truth[static_cast<std::size_t>(t)]);
      for (int i = 1; i < kNumPathParameters; ++i) b[i] = radio::wrapToPi(b[i]);
    }
    out->bias[static_cast<std::size_t>(k)] = b;
    bias.segment<kNumPathParameters>(kNumPathParameters * k) = b;
  }
  out->lb = mcrb_geo + bias * bias.transpose();
  for (int k = 0; k < n; ++k) {
    out->mcrb_sd[static_cast<std::size_t>(k)] = boundFromCovariance(mcrb_geo, k);
    out->lb_sd[static_cast<std::size_t>(k)] = boundFromCovariance(out->lb, k);
  }
  out->valid = true;
}

}  // namespace canyon::bounds
