#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "channel/bounds/ChannelFisher.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/RaisedCosinePulse.h"

// The receiver's own model of one array's whitened measurements (docs/crlb.md, "Misspecified
// bound"): N paths with its pulse, the step's beams, window and whitening,
//   mu(theta) = sum_l c_l b_l,   b_l = [vec(r_{m,l} (t_{m,l} Z_l))]_m,   c_l = sqrt(P_t) alpha_l,
// and what the misspecified bound needs of it: the mean, the basis Gram b_k^H b_l and b_k^H e,
// the gradient Re{e^H d mu / d theta_i} and the curvature Re{e^H d^2 mu / d theta_i d theta_j}
// for any residual e, theta per path [tau, aoa_az, aoa_el, aod_az, aod_el, Re alpha, Im alpha]
// (s, rad), the order of ChannelFisher::fullInformation. The factors of b are separable:
// receive side r(aoa), transmit side t(aod), delay Z(tau); every first and second derivative
// is (r or its derivatives) (t or its derivatives) (Z, Z', Z''), so e^H of it is
// r^T conj(E_m) Z^T t^T summed over the pairs and no N_s M Q-long vector is formed.
namespace canyon::bounds {

class AssumedChannelModel {
 public:
  explicit AssumedChannelModel(const radio::RadioOptions& radio);

  /// Evaluates the factors of `paths` on the array's measurements `m` (beams with Kronecker
  /// factors, whitening) and the common part of `all` (pilots, sqrt(P_t)). Throws
  /// std::invalid_argument when `m` carries no Kronecker factors.
  void evaluate(const std::vector<LocalPath>& paths, const radio::ArrayMeasurements& m,
                const radio::Measurements& all);

  /// Replaces the gains of the evaluated paths (the factors do not depend on them).
  void setGains(const std::vector<std::complex<double>>& gains);

  int numPaths() const { return static_cast<int>(paths_.size()); }
  const std::vector<LocalPath>& paths() const { return paths_; }

  /// mu(theta), N_s x (M Q) as ArrayMeasurements::y_whitened.
  Eigen::MatrixXcd mean() const;
  /// b_k^H b_l (unit coefficients), N x N.
  Eigen::MatrixXcd basisGram() const;
  /// b_k^H e for a residual e (N_s x M Q).
  Eigen::VectorXcd basisProjection(const Eigen::MatrixXcd& e) const;
  /// Re{e^H d mu / d theta_i}, 7 N.
  Eigen::VectorXd gradient(const Eigen::MatrixXcd& e) const;
  /// Re{e^H d^2 mu / d theta_i d theta_j}, 7 N x 7 N (zero between paths and gain-gain).
  Eigen::MatrixXd curvature(const Eigen::MatrixXcd& e) const;
  /// d mu / d theta as explicit columns (vec of N_s x M Q), for tests: (N_s M Q) x 7 N.
  Eigen::MatrixXcd jacobian() const;

 private:
  /// Derivative orders of the receive and transmit factors: value, d/daz, d/del, d2/daz2,
  /// d2/dazdel, d2/del2; of the delay factor: Z, dZ/dtau, d2Z/dtau2.
  static constexpr int kAngleOrders = 6;
  static constexpr int kDelayOrders = 3;
  struct PathFactors {
    /// rx: (6 x M N_s), per pair the whitened L_m^{-1} W_m^H a_r and its derivatives (rows).
    /// tx: (6 x M N_s), per pair the rows a_t^H F_m and their derivatives.
    Eigen::MatrixXcd rx, tx;
    /// Z, dZ/dtau (1/s), d2Z/dtau2 (1/s^2), each N_s x Q.
    std::array<Eigen::MatrixXcd, kDelayOrders> z;
  };
  /// T[ra][tb][zc] = sum_m ra_m^T conj(E_m) zc^T tb_m^T = e^H vec of atom (ra, tb, zc).
  using Contraction =
      std::array<std::array<std::array<std::complex<double>, kDelayOrders>, kAngleOrders>,
                 kAngleOrders>;
  Contraction contract(int path, const Eigen::MatrixXcd& e) const;
  /// The atom of one path's derivative with respect to geometric parameters i and j
  /// (-1: none), as the derivative orders of its three factors.
  static void atomOf(int i, int j, int* ra, int* tb, int* zc);

  radio::RaisedCosinePulse pulse_;
  int num_taps_;
  std::vector<LocalPath> paths_;
  std::vector<PathFactors> factors_;
  int num_pairs_ = 0, ns_ = 0, nq_ = 0;
  double sqrt_tx_power_ = 0.0;
};

}  // namespace canyon::bounds
