#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/bounds/AssumedChannelModel.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/CrlbTypes.h"
#include "channel/bounds/PathDistance.h"
#include "channel/bounds/PseudoTrueParameters.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"

// The misspecified Cramer-Rao bound (MCRB) of one array's channel parameters (Richmond and
// Horowitz, IEEE TSP 2015; Fortunati et al., IEEE SP Magazine 2017; docs/crlb.md): the truth is
// the noise-free measurement mu_bar of all the true paths, the assumed model mu(theta) the
// receiver's N_est paths (AssumedChannelModel). At the pseudo-true theta0 (PseudoTrueSolver),
// eps = mu_bar - mu(theta0),
//   A = (2 / sigma^2) Re{eps^H d2mu / dtheta_i dtheta_j - dmu_i^H dmu_j},
//   B = (2 / sigma^2) Re{dmu_i^H dmu_j} + (4 / sigma^4) Re{eps^H dmu_i} Re{eps^H dmu_j},
//   MCRB = A^{-1} B A^{-1}  (covariance of a mismatched ML estimator about theta0),
//   LB = MCRB + (theta0 - theta_bar)(theta0 - theta_bar)^T  (its MSE about the truth),
// theta_bar the true paths the pseudo-true paths stand for (a one-to-one assignment on
// PathDistance). theta per path [tau, aoa_az, aoa_el, aod_az, aod_el, Re alpha, Im alpha];
// the bounds below are of the five geometric parameters (the gains' rows marginalised out of
// the sandwich, which for a covariance is taking its block).
namespace canyon::bounds {

using Vector5d = Eigen::Matrix<double, 5, 1>;

struct MisspecifiedBoundOptions {
  int num_paths = 5;  ///< N_est, the receiver's paths per array, >= 1
  PseudoTrueOptions pseudo_true;
  PathDistanceOptions distance;
  bool IsValid(std::string* why) const;
};

struct ArrayMisspecifiedBound {
  bool valid = false;                  ///< theta0 found and A invertible
  std::vector<LocalPath> pseudo_true;  ///< theta0, N_est paths
  /// Per pseudo-true path: the index of the true path it stands for (theta_bar), -1 none.
  std::vector<int> truth_index;
  int start = -1;  ///< the start that won: 0 the strongest true paths, k > 0 starts[k-1]
  std::vector<double> start_costs;  ///< ||eps||^2 / sigma^2 reached from each start
  double model_error_snr = 0.0;     ///< ||mu_bar - mu(theta0)||^2 / sigma^2
  double truth_energy_snr = 0.0;    ///< ||mu_bar||^2 / sigma^2
  /// max_i |Re{dmu_i^H eps}| / (||dmu_i|| ||eps||): 0 at an exact stationary point.
  double stationarity = 0.0;
  /// 7 N x 7 N: the assumed model's Fisher information at theta0, A, B and the MCRB.
  Eigen::MatrixXd information, a, b, mcrb;
  /// 5 N x 5 N: the LB of the geometric parameters (NaN rows for unassigned paths).
  Eigen::MatrixXd lb;
  std::vector<Vector5d> bias;      ///< per pseudo-true path theta0 - theta_bar (NaN: unassigned)
  std::vector<PathBound> mcrb_sd;  ///< per pseudo-true path
  std::vector<PathBound> lb_sd;    ///< per pseudo-true path (invalid when unassigned)
};

/// The pose-free channel parameters of a LocalPath as a PathPoint.
PathPoint pathPointOf(const LocalPath& p);

class MisspecifiedBoundCalculator {
 public:
  /// Throws std::invalid_argument naming the field for invalid options.
  MisspecifiedBoundCalculator(const radio::RadioOptions& radio,
                              const MisspecifiedBoundOptions& options = {});

  /// The bound for the array measured by `m` whose true paths are `truth` (all of them build
  /// mu_bar). theta0 is sought from the N_est strongest true paths and from every set in
  /// `starts` (e.g. F-MOMP run on mu_bar), the lower cost kept. An unmeasured array, no true
  /// path, or a singular A gives valid = false.
  ArrayMisspecifiedBound compute(const std::vector<LocalPath>& truth,
                                 const std::vector<std::vector<LocalPath>>& starts,
                                 const radio::ArrayMeasurements& m,
                                 const radio::Measurements& all) const;

  /// The noise-free measurement of `paths` (mu_bar for the true paths).
  Eigen::MatrixXcd mean(const std::vector<LocalPath>& paths, const radio::ArrayMeasurements& m,
                        const radio::Measurements& all) const;

  /// A, B, MCRB and the LB at given pseudo-true paths `theta0` for the truth `truth` (bias
  /// taken against truth[truth_index[k]]): the second half of compute(), for tests.
  void boundAt(const Eigen::MatrixXcd& mu_bar, const std::vector<LocalPath>& truth,
               const radio::ArrayMeasurements& m, const radio::Measurements& all,
               ArrayMisspecifiedBound* out) const;

  const PseudoTrueSolver& solver() const { return solver_; }
  const MisspecifiedBoundOptions& options() const { return options_; }

 private:
  MisspecifiedBoundOptions options_;
  PseudoTrueSolver solver_;
  mutable AssumedChannelModel model_;
};

}  // namespace canyon::bounds
