#pragma once

#include <algorithm>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/Ura.h"
#include "tracker/fmomp/FMompGrid.h"

// What F-MOMP returns for one ego array and one step: the N_est paths of eq. (chan_with_offsets)
//   Z = [|alpha|, t, theta^az, theta^el, phi^az, phi^el]  (N_est x 6),
// with t the pseudo time of arrival on the receiver's clock (window start + delay in the
// window, so t = true ToA + the receiver's clock error) and the AoA local to the ego array (the
// orientation is not compensated), the AoD local to the BS array. Radians and seconds.
namespace canyon::tracker {

/// Column indices of Z.
enum ZColumn : int {
  kZGainAbs = 0,
  kZDelay = 1,
  kZAoaAz = 2,
  kZAoaEl = 3,
  kZAodAz = 4,
  kZAodEl = 5
};
inline constexpr int kZColumns = 6;
using ZMatrix = Eigen::Matrix<double, Eigen::Dynamic, kZColumns>;

enum class FMompStatus {
  kOk,              ///< estimated; at least one path detected
  kNoPathDetected,  ///< estimated, but no path passed the detection threshold
  kNoMeasurements,  ///< the array was not measured this step (M = 0)
  kBadInput,        ///< measurements do not match the estimator's radio (sizes, N_s, Q)
};

/// Where a path's support came from.
enum class PathOrigin {
  kTracked,   ///< Alg. 1 on reduced dictionaries around the previous step's support
  kSearched,  ///< coarse-to-fine search of the full dictionaries (acquisition or birth)
};

struct PathEstimate {
  std::complex<double> gain{0.0, 0.0};  ///< alpha-hat (Alg. 1 line 28); 0 when left out
  double delay_in_window_s = 0.0;       ///< t_{j_1}, from the window start, s
  double delay_rx_s = 0.0;              ///< window_start_rx_s + delay_in_window_s, s
  radio::Direction aoa_local;           ///< at the ego array, local (az from its boresight)
  radio::Direction aod_local;           ///< at the BS array, local
  Support support{};                    ///< j-hat, the next step's initialisation
  /// Normalised correlation |xi^H gamma_res| / ||xi|| of the selected atom (Alg. 1 line 19).
  double score = 0.0;
  /// Energy the path's orthogonalised atom explains over sigma^2 (linear).
  double energy_snr = 0.0;
  /// energy_snr >= the detection threshold, within the dynamic range of the strongest path,
  /// and neither a duplicate nor a ghost.
  bool detected = false;
  bool duplicate = false;  ///< its atom lay (almost) in the span of the earlier atoms
  bool ghost = false;      ///< modelling residue of a stronger path (FMompOptions)
  /// It arrived through the array's back lobe (a planar array sees az and pi - az alike): the
  /// AoA above was mirrored behind the array plane (BackLobeResolver); the support is not.
  bool back_lobe = false;
  PathOrigin origin = PathOrigin::kTracked;
  /// The slot it was estimated in: the index of its prior (the previous step's row), so that a
  /// path can be followed across steps.
  int slot = -1;
};

struct ArrayChannelEstimate {
  FMompStatus status = FMompStatus::kNoMeasurements;
  bool acquisition = false;  ///< every path came from the full-dictionary search
  /// N_est paths, detected first, then by decreasing |alpha|.
  std::vector<PathEstimate> paths;
  ZMatrix z;               ///< N_est x 6, rows as `paths`
  Eigen::VectorXcd gains;  ///< N_est complex gains, rows as `paths`
  int num_detected = 0;
  double window_start_rx_s = 0.0;  ///< of the measurements used
  double measured_energy = 0.0;    ///< ||gamma||^2
  double residual_energy = 0.0;    ///< ||gamma_res||^2 after the N_est paths
  double noise_energy = 0.0;       ///< M Q N_s sigma^2, the residual's expectation for noise
  /// Largest detected |alpha|^2 (0 when none).
  double strongestPower() const;
  /// Sum of detected |alpha|^2.
  double detectedPower() const;
};

inline double ArrayChannelEstimate::strongestPower() const {
  double best = 0.0;
  for (const PathEstimate& p : paths) {
    if (p.detected) best = std::max(best, std::norm(p.gain));
  }
  return best;
}

inline double ArrayChannelEstimate::detectedPower() const {
  double sum = 0.0;
  for (const PathEstimate& p : paths) {
    if (p.detected) sum += std::norm(p.gain);
  }
  return sum;
}

}  // namespace canyon::tracker
