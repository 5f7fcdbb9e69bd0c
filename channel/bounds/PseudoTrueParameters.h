#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/bounds/AssumedChannelModel.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"

// The pseudo-true parameters of the receiver's model (docs/crlb.md, "Misspecified bound"):
//   theta0 = argmin_theta ||mu_bar - mu(theta)||^2,
// mu_bar the noise-free measurement of all the true paths, mu(theta) the receiver's N-path
// model (AssumedChannelModel). Variable projection: for given delays and angles the gains are
// the least-squares solution c = (B^H B)^{-1} B^H mu_bar in closed form; the delays and angles
// move by Levenberg-Marquardt steps on the Gauss-Newton normal equations
//   (J + lambda diag J) delta = g,   J = (2 / sigma^2) Re{D^H D},  g = (2 / sigma^2) Re{D^H eps},
// (J from ChannelFisher::fullInformation, the assumed model's Fisher information) after which
// the gains are solved again; a step is kept only when it lowers the cost.
namespace canyon::bounds {

struct PseudoTrueOptions {
  int max_iterations = 40;  ///< LM iterations, >= 1
  /// Stop when a kept step lowers the cost by less than this fraction of it, [0, 1).
  double relative_tolerance = 1e-10;
  double initial_damping = 1e-3;  ///< lambda of the first step, > 0
  bool IsValid(std::string* why) const;
};

struct PseudoTrueFit {
  std::vector<LocalPath> paths;  ///< theta0 (gains solved in closed form)
  double cost = 0.0;             ///< ||target - mu(theta0)||^2 (W, as the whitened samples)
  int iterations = 0;
  bool converged = false;  ///< the relative decrease fell below the tolerance
};

class PseudoTrueSolver {
 public:
  /// Throws std::invalid_argument naming the field for invalid options.
  PseudoTrueSolver(const radio::RadioOptions& radio, const PseudoTrueOptions& options = {});

  /// theta0 for `target` (N_s x M Q) from `start` (its size is the model's N; its gains are
  /// replaced by the closed-form ones first).
  PseudoTrueFit fit(const Eigen::MatrixXcd& target, std::vector<LocalPath> start,
                    const radio::ArrayMeasurements& m, const radio::Measurements& all) const;

  /// The closed-form gains of `paths` for `target`; returns ||target - mu||^2.
  double solveGains(const Eigen::MatrixXcd& target, std::vector<LocalPath>* paths,
                    const radio::ArrayMeasurements& m, const radio::Measurements& all) const;

  const ChannelFisher& fisher() const { return fisher_; }

 private:
  PseudoTrueOptions options_;
  ChannelFisher fisher_;
  mutable AssumedChannelModel model_;
};

}  // namespace canyon::bounds
