#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"

// Everything the tracker may see of one step: per ego array the M whitened measurements, the
// whitened combiners and the precoders that produced them, the receiver's window; and the
// pilots, sqrt(P_t) and sigma^2. Nothing here is derived from ground truth (the window start is
// the receiver's own decision, see ReceiveWindow.h).
//
// Whitened model (eq. receive_mat), m = 1..M:
//   breve Y_m = breve W_m^H [H_0, ..., H_{N_d-1}] (I_{N_d} (x) F_m) sqrt(P_t) S + breve N_m,
//   breve W_m = W_m L_m^{-H},  W_m^H W_m = L_m L_m^H (Cholesky),
// with breve N_m white: E[breve n breve n^H] = sigma^2 I_{N_s}.
namespace canyon::radio {

struct ArrayMeasurements {
  int num_measurements = 0;  ///< M (0: the array was not measured this step)
  int num_streams = 0;       ///< N_s
  int num_pilots = 0;        ///< Q
  /// [breve Y_1, ..., breve Y_M], N_s x (M Q); column q - 1 of breve Y_m is breve y_m[q].
  Eigen::MatrixXcd y_whitened;
  /// [breve W_1, ..., breve W_M], N_r x (M N_s).
  Eigen::MatrixXcd combiners_whitened;
  /// [F_1, ..., F_M], N_t x (M N_s).
  Eigen::MatrixXcd precoders;
  /// Kronecker factors of the analog beams (BeamPlan), for receivers that exploit them:
  /// column i of `precoders` is kron(precoders_horizontal(:, i), precoders_vertical(:, i))
  /// (element c rows + r, as a(v) (x) a(u)), column i of [W_1, ..., W_M] likewise of the
  /// combiner factors (not whitened). N^x x (M N_s) and N^y x (M N_s); all four empty when
  /// the beams are not separable.
  Eigen::MatrixXcd precoders_horizontal;
  Eigen::MatrixXcd precoders_vertical;
  Eigen::MatrixXcd combiners_horizontal;
  Eigen::MatrixXcd combiners_vertical;
  /// [L_1^{-1}, ..., L_M^{-1}], N_s x (M N_s), lower triangular blocks: breve W_m^H =
  /// L_m^{-1} W_m^H, so with the Kronecker factors of the receiver's own BeamPlan
  /// breve W_m^H a(az, el) = L_m^{-1} ((W_h^H a_h) .* (W_v^H a_v)) costs columns + rows.
  Eigen::MatrixXcd whitening;
  /// Start of tap 0 on the receiver's clock, s: a path estimated at delay tau in the window
  /// has pseudo time of arrival tau + window_start_rx_s = t + clock error.
  double window_start_rx_s = 0.0;
  bool window_acquired = false;  ///< true when the window came from the coarse synchronisation
  /// True when this step's acquisition search detected no arrival (AcquisitionDetector.h): no
  /// timing, so nothing was measured (M = 0); the receiver searches again next step.
  bool acquisition_missed = false;

  /// breve Y_m, N_s x Q (m = 0..M-1).
  Eigen::MatrixXcd::ConstColsBlockXpr y(int m) const {
    return y_whitened.middleCols(static_cast<Eigen::Index>(m) * num_pilots, num_pilots);
  }
  /// breve W_m, N_r x N_s.
  Eigen::MatrixXcd::ConstColsBlockXpr combinerWhitened(int m) const {
    return combiners_whitened.middleCols(static_cast<Eigen::Index>(m) * num_streams, num_streams);
  }
  /// F_m, N_t x N_s.
  Eigen::MatrixXcd::ConstColsBlockXpr precoder(int m) const {
    return precoders.middleCols(static_cast<Eigen::Index>(m) * num_streams, num_streams);
  }
  /// L_m^{-1}, N_s x N_s.
  Eigen::MatrixXcd::ConstColsBlockXpr whiteningInverse(int m) const {
    return whitening.middleCols(static_cast<Eigen::Index>(m) * num_streams, num_streams);
  }
};

struct Measurements {
  std::int64_t step = 0;
  double time_s = 0.0;
  std::array<ArrayMeasurements, kNumEgoArrays> arrays;  ///< EgoArrayLayout order
  /// s[q] as columns, N_s x Q (Pilots::symbols()).
  Eigen::MatrixXcd pilots;
  /// S of eq. (receive_mat), (N_d N_s) x Q: [S]_{:, q} = [s[q]; ...; s[q - N_d + 1]], zeros
  /// before q = 1.
  Eigen::MatrixXcd delayed_pilots;
  double sqrt_tx_power = 0.0;     ///< sqrt(P_t), sqrt(W)
  double noise_variance_w = 0.0;  ///< sigma^2, W: the whitened noise covariance is sigma^2 I
};

}  // namespace canyon::radio
