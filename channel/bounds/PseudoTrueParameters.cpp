#include "channel/bounds/PseudoTrueParameters.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace canyon::bounds {
namespace {

/// Every path kept: the Fisher information of the fit must cover all of them.
ChannelFisherOptions keepEveryPath() {
  ChannelFisherOptions o;
  o.min_path_energy_snr = 0.0;
  o.max_below_strongest_db = std::numeric_limits<double>::infinity();
  o.max_paths = 0;
  return o;
}

/// Adds the step `delta` (7 per path, fullInformation's order; gains ignored: they are solved
/// again) to the delays and angles of `paths`.
std::vector<LocalPath> moved(const std::vector<LocalPath>& paths, const Eigen::VectorXd& delta) {
  std::vector<LocalPath> out = paths;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const Eigen::Index b = 7 * static_cast<Eigen::Index>(k);
    out[k].delay_in_window_s += delta[b + kDelay];
    out[k].aoa_local.az_rad += delta[b + kAoaAz];
    out[k].aoa_local.el_rad += delta[b + kAoaEl];
    out[k].aod_local.az_rad += delta[b + kAodAz];
    out[k].aod_local.el_rad += delta[b + kAodEl];
  }
  return out;
}

}  // namespace

bool PseudoTrueOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) {
    if (why) *why = "max_iterations must be >= 1";
    return false;
  }
  if (!(relative_tolerance >= 0.0 && relative_tolerance < 1.0)) {
    if (why) *why = "relative_tolerance must be in [0, 1)";
    return false;
  }
  if (!(initial_damping > 0.0) || !std::isfinite(initial_damping)) {
    if (why) *why = "initial_damping must be a finite number > 0";
    return false;
  }
  return true;
}

PseudoTrueSolver::PseudoTrueSolver(const radio::RadioOptions& radio,
                                   const PseudoTrueOptions& options)
    : options_(options), fisher_(radio, keepEveryPath()), model_(radio) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("PseudoTrueOptions: " + why);
}

double PseudoTrueSolver::solveGains(const Eigen::MatrixXcd& target, std::vector<LocalPath>* paths,
                                    const radio::ArrayMeasurements& m,
                                    const radio::Measurements& all) const {
  model_.evaluate(*paths, m, all);
  const Eigen::MatrixXcd g = model_.basisGram();
  const Eigen::VectorXcd proj = model_.basisProjection(target);
  // Complete orthogonal decomposition: paths that coincide make B^H B singular.
  const Eigen::VectorXcd c = g.completeOrthogonalDecomposition().solve(proj);
  std::vector<std::complex<double>> gains(paths->size());
  for (std::size_t k = 0; k < paths->size(); ++k)
    gains[k] = (*paths)[k].gain = c[static_cast<Eigen::Index>(k)] / all.sqrt_tx_power;
  model_.setGains(gains);  // the factors stay: they do not depend on the gains
  return (target - model_.mean()).squaredNorm();
}

PseudoTrueFit PseudoTrueSolver::fit(const Eigen::MatrixXcd& target, std::vector<LocalPath> start,
                                    const radio::ArrayMeasurements& m,
                                    const radio::Measurements& all) const {
  PseudoTrueFit out;
  out.paths = std::move(start);
  if (out.paths.empty() || m.num_measurements == 0) {
    out.cost = target.squaredNorm();
    out.converged = true;
    return out;
  }
  out.cost = solveGains(target, &out.paths, m, all);
  const double scale = 2.0 / all.noise_variance_w;
  double lambda = options_.initial_damping;
  // solveGains leaves the model evaluated at its paths; a rejected trial leaves it elsewhere.
  bool evaluated = true;
  for (out.iterations = 0; out.iterations < options_.max_iterations; ++out.iterations) {
    if (!evaluated) model_.evaluate(out.paths, m, all);
    const Eigen::VectorXd g = scale * model_.gradient(target - model_.mean());
    const Eigen::MatrixXd j = fisher_.fullInformation(out.paths, m, all);
    // Unit-diagonal scaling (seconds, radians and gains mix).
    const Eigen::VectorXd s = j.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd js = s.asDiagonal() * j * s.asDiagonal();
    const Eigen::VectorXd gs = s.asDiagonal() * g;
    bool kept = false;
    double new_cost = out.cost;
    evaluated = false;
    while (lambda < 1e12) {
      Eigen::MatrixXd damped = js;
      damped.diagonal().array() += lambda;
      const Eigen::VectorXd delta = s.asDiagonal() * damped.ldlt().solve(gs);
      std::vector<LocalPath> trial = moved(out.paths, delta);
      const double cost = solveGains(target, &trial, m, all);
      if (std::isfinite(cost) && cost < out.cost) {
        new_cost = cost;
        out.paths = std::move(trial);
        lambda = std::max(lambda / 4.0, 1e-12);
        kept = true;
        evaluated = true;
        break;
      }
      lambda *= 8.0;
    }
    if (!kept) {  // no step lowers the cost: at a minimum to working precision
      out.converged = true;
      break;
    }
    const double decrease = (out.cost - new_cost) / std::max(out.cost, 1e-300);
    out.cost = new_cost;
    if (decrease < options_.relative_tolerance) {
      out.converged = true;
      ++out.iterations;
      break;
    }
  }
  return out;
}

}  // namespace canyon::bounds
