#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tracker/localization/LocalizationTypes.h"

// Orientation compensation of Sec. III-C: the estimated AoAs are local to each ego array, so
//     theta^az (global) = theta^az (local) + yaw(array) + varpi-hat,      (Sec. III-C, first eq.)
//     theta^el unchanged (arrays vertical, vehicle level),
//     phi^az (global)   = phi^az (local) + BS boresight,   phi^el unchanged,
// and each array's offset from the vehicle centre is rotated by the same heading.
//
// Where varpi-hat comes from is explicit (OrientationMode), and never defaults to the truth:
//   kEstimated                     the orientation tracker's estimate (VO-ChAT), the default;
//   kTrueOrientationForEvaluation  the true heading, supplied by the evaluation harness to
//                                  reproduce the paper's "perfect orientation" curve (Fig. 7b);
//   kNone                          no compensation: the heading is taken as the nominal road
//                                  heading (0 rad, the road runs along +x), the paper's
//                                  "without orientation compensation" curve.
namespace canyon::tracker {

enum class OrientationMode {
  kEstimated,                     ///< heading_rad is an estimate (VO-ChAT, a filter)
  kTrueOrientationForEvaluation,  ///< heading_rad is the truth, from the evaluation harness only
  kNone,                          ///< no compensation: nominal_heading_rad is used
};

const char* toString(OrientationMode mode);

/// The orientation the compensation uses. The default is kEstimated with no value, so a caller
/// that forgets to supply the estimate gets "no fix" rather than a silent zero.
struct OrientationInput {
  OrientationMode mode = OrientationMode::kEstimated;
  /// varpi-hat, rad, counter-clockwise from +x: the estimate (kEstimated) or the truth
  /// (kTrueOrientationForEvaluation); ignored by kNone. Must be finite when used.
  double heading_rad = std::numeric_limits<double>::quiet_NaN();
  /// kNone only: the heading assumed without compensation, rad (the road's direction).
  double nominal_heading_rad = 0.0;

  static OrientationInput estimated(double heading_rad) {
    return {OrientationMode::kEstimated, heading_rad, 0.0};
  }
  /// For evaluation harnesses only: compensates with the true orientation.
  static OrientationInput trueOrientationForEvaluation(double true_heading_rad) {
    return {OrientationMode::kTrueOrientationForEvaluation, true_heading_rad, 0.0};
  }
  static OrientationInput none(double nominal_heading_rad = 0.0) {
    return {OrientationMode::kNone, std::numeric_limits<double>::quiet_NaN(), nominal_heading_rad};
  }
};

/// The heading the compensation applies for `input`; false (and `reason`) when the mode's
/// value is missing or not finite.
bool compensationHeading(const OrientationInput& input, double* heading_rad, std::string* reason);

struct CompensationResult {
  bool ok = false;     ///< false: no usable heading (see reason); `paths` empty
  std::string reason;  ///< why not ok
  double heading_used_rad = 0.0;
  std::vector<GlobalPath> paths;     ///< one per valid input path, input order
  std::vector<int> invalid_indices;  ///< inputs skipped: non-finite values, |alpha| <= 0, bad array
};

/// Converts one path to the global frame with the given heading (no validity check).
GlobalPath toGlobalPath(const LocalizationPath& path, int source_index, double heading_rad,
                        const LocalizationGeometry& geometry);

/// Orientation compensation of every path (Sec. III-C).
CompensationResult compensateOrientation(const std::vector<LocalizationPath>& paths,
                                         const OrientationInput& orientation,
                                         const LocalizationGeometry& geometry);

}  // namespace canyon::tracker
