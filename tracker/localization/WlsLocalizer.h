#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tracker/localization/ClockPredictor.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"

// Single-shot localization by the weighted least squares of eq. (loc_WLS), Sec. III-C.
//
// For every selected path l (LOS or first-order), eqs. (geo_formu), (time_formu) give
// eq. (geo_formu2):
//     r_a + d_l (theta_l + phi_l) - v_c t_off phi_l = r_B + v_c t_l phi_l,
// r_a the ego array's position. The array height is known, r_a = [r_v + R(varpi) o_a; h_v] with
// r_v the 2-D vehicle centre and o_a the array's offset in the vehicle frame, so with the
// unknowns
//     o = [x, y, v_c t_off, d_1, ..., d_L]                                    (eq. loc_WLS)
// path l contributes the three rows
//     B_l = [ [I_2; 0_{1x2}], -phi_l, (column of d_l: theta_l + phi_l) ],
//     b_l = r_B - [R(varpi) o_a; h_v] + v_c t_l phi_l,
// each multiplied by its weight w_l = |alpha_l|_dB - min_l |alpha_l|_dB + eps (eps = 2 dB).
// t_l is delay_rx (offset carried); the solution's [o]_3 = v_c t_off = -v_c e, e the receiver
// clock error. With o_a = 0 for every path and one array this is the paper's single-array
// system; with all four arrays (kFused) the arrays share the centre and the clock.
//
// A LOS path has theta_l = -phi_l: its d_l column vanishes (the paper's "pseudo scattering
// point" may sit anywhere on the path) and would make B rank deficient, so when
// ||theta_l + phi_l|| < los_column_tolerance the path's d_l is left out of o and its three rows
// are the LOS equations r_a - v_c t_off phi_l = r_B + v_c t_l phi_l.
//
// Solved by the SVD of the weighted system (rank and condition number checked). Optional
// residual-based outlier rejection (not in the paper) removes, one at a time, the path whose
// rows fit worst (a higher-order path the height rule kept) while enough redundancy remains.
namespace canyon::tracker {

enum class WlsStatus {
  kOk,              ///< a fix
  kNoOrientation,   ///< orientation compensation had no heading
  kTooFewPaths,     ///< fewer paths than min_paths, or fewer equations than unknowns
  kIllConditioned,  ///< rank deficient or condition number above max_condition_number
  kInconsistent,    ///< RMS residual above max_residual_rms_m after outlier rejection
  kImplausible,     ///< fix outside the plausible region or |v_c t_off| too large
};

const char* toString(WlsStatus status);

enum class WlsArrayMode {
  kFused,        ///< the paths of all arrays together, each with its array's offset
  kSingleArray,  ///< only the paths of single_array_index
};

struct WlsOptions {
  WlsArrayMode array_mode = WlsArrayMode::kFused;
  int single_array_index = 0;  ///< kSingleArray: ego array index, [0, 4)
  /// Weight each path by w_l = |alpha_l|_dB - min |alpha|_dB + eps (Sec. IV-B); false: w_l = 1.
  bool use_gain_weights = true;
  double weight_epsilon_db = 2.0;  ///< eps_{|alpha|}, dB, > 0 (the paper's 2)
  /// ||theta_l + phi_l|| below which path l is taken as LOS and its d_l dropped, in [0, 1).
  double los_column_tolerance = 0.03;
  int min_paths = 1;  ///< fewer selected paths give kTooFewPaths, >= 1
  /// Largest accepted condition number sigma_max / sigma_min of the weighted B, > 1.
  double max_condition_number = 1e6;
  /// Largest accepted position dilution of precision (WlsFix::position_dop), > 0 (inf: off).
  /// Catches fixes from paths that barely constrain the position, e.g. only reflections off
  /// one wall seen by nearby arrays: their lines of position are almost parallel.
  double max_position_dop = std::numeric_limits<double>::infinity();
  /// Residual-based outlier rejection (not in the paper; see the header comment).
  bool reject_outliers = true;
  /// A path is an outlier when its rows' residual ||B_l o - b_l|| (or -d_l, a scatterer
  /// behind the array) exceeds this, m, > 0.
  double max_path_residual_m = 3.0;
  int max_outlier_removals = 3;  ///< paths removed at most per solve, >= 0
  /// RMS of the per-path residuals above which the fix is kInconsistent, m, > 0 (inf: off).
  double max_residual_rms_m = 10.0;
  /// Plausible region of the vehicle centre (a fix outside is kImplausible): the map's, set by
  /// the scenario (ReceiverPipelineOptions::plausible_region). Default: no gate.
  PlausibleRegion plausible_region;
  /// Largest plausible |v_c t_off|, m, > 0 (3 km = 10 us of receiver clock error).
  double max_abs_c_t_off_m = 3000.0;

  bool IsValid(std::string* why) const;
};

/// One path of a fix.
struct WlsPathUse {
  int source_index = -1;
  int array = 0;
  double weight = 1.0;      ///< w_l
  bool los = false;         ///< d_l dropped (LOS column)
  double d_theta_m = 0.0;   ///< [o]_{3+l}, the array-to-scatterer distance (0 for LOS)
  double residual_m = 0.0;  ///< ||B_l o - b_l||, unweighted, m
};

struct WlsFix {
  WlsStatus status = WlsStatus::kTooFewPaths;
  std::string reason;  ///< empty when kOk
  /// [o]_{1:2}: the vehicle centre (with o_a = 0 the array position), m. Zero unless kOk.
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double c_t_off_m = 0.0;         ///< [o]_3 = v_c t_off, m (true ToA = delay_rx + t_off)
  double t_off_s = 0.0;           ///< t_off = [o]_3 / v_c, s
  double clock_error_s = 0.0;     ///< -t_off: the receiver clock error of ClockOffset.h, s
  double residual_rms_m = 0.0;    ///< RMS over paths of ||B_l o - b_l||, m
  double condition_number = 0.0;  ///< of the weighted system
  /// Metres of position error per metre of independent error on each unweighted row of B o = b
  /// (sqrt of the trace of the position block of the estimator's covariance for unit row
  /// noise), the WLS's geometry; NaN when not solved.
  double position_dop = std::numeric_limits<double>::quiet_NaN();
  /// The position block of that covariance (its trace is position_dop^2), m^2 per m^2 of row
  /// noise: the fix's error shape. Along the BS direction it is long, where the position and
  /// v_c t_off trade off (four roof arrays see the BS in almost one direction). NaN when not
  /// solved.
  Eigen::Matrix2d position_covariance_unit =
      Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
  int num_paths = 0;  ///< paths in the final system
  int num_unknowns = 0;
  std::vector<WlsPathUse> used;        ///< the final system's paths
  std::vector<int> rejected_outliers;  ///< source indices removed by outlier rejection
  bool ok() const { return status == WlsStatus::kOk; }
};

/// The system of eq. (loc_WLS) before weighting: rows 3l..3l+2 belong to paths[l].
struct WlsSystem {
  Eigen::MatrixXd B;             ///< 3L x (3 + #non-LOS)
  Eigen::VectorXd b;             ///< 3L
  Eigen::VectorXd path_weights;  ///< w_l, L
  std::vector<int> d_column;     ///< column of d_l, -1 for a LOS path
};

class WlsLocalizer {
 public:
  explicit WlsLocalizer(LocalizationGeometry geometry = {}, WlsOptions options = {});

  const WlsOptions& options() const { return options_; }
  const LocalizationGeometry& geometry() const { return geometry_; }

  /// Builds eq. (loc_WLS) for `paths` (all of them; the array mode is not applied).
  WlsSystem buildSystem(const std::vector<GlobalPath>& paths) const;

  /// Solves eq. (loc_WLS) for the selected paths (the array mode filters them first).
  WlsFix solve(const std::vector<GlobalPath>& selected) const;

 private:
  LocalizationGeometry geometry_;
  WlsOptions options_;
};

// ------------------------------------------------------------------------------------------
// The per-step single-shot localization: compensation -> selection -> WLS, with the clock
// offset the height rule needs.
//
// Initial access (first step, or after `reacquire_after_no_fix` failures): the paper takes
// t_off^(tau_0) from its initial-access stage; here it is estimated from the measurements
// themselves: a WLS over the gain-selected paths without the height rule (v_c t_off is one of its
// unknowns; outlier rejection on), then the height rule with that offset and the WLS again.
// Tracking: the height rule uses the offset predicted from the previous fixes (last value plus
// an estimated drift rate; the radio's clock drifts up to 0.05 ppm = 15 m/s in v_c t_off, so
// the paper's fixed t_off^(tau_0) would be tens of metres off within seconds), and the WLS
// re-estimates v_c t_off every step.

struct SingleShotOptions {
  PathSelectionOptions selection;
  WlsOptions wls;
  /// The clock predictor of the height rule and the gate (ClockPredictor.h).
  ClockPredictorOptions clock;
  /// Clock gate: a tracking fix whose v_c t_off differs from the prediction by more than
  /// clock_gate_m + clock_gate_growth_mps (t - t_last_fix) is rejected (kInconsistent). The
  /// receiver clock cannot jump; a fix whose clock does is built on a path mistaken for LOS,
  /// typically a reflection off a wall parallel to an array seen through its back lobe (the
  /// same angles as LOS, a longer delay). m, > 0 (inf: off); m/s, >= 0.
  double clock_gate_m = 3.0;
  double clock_gate_growth_mps = 5.0;
  /// The gate holds once this many consecutive fixes after the (re-)acquisition agreed with the
  /// prediction, >= 1; before that a jump is followed (the acquisition itself may have been
  /// wrong, and rejecting the right fixes would lock it in).
  int clock_confirm_fixes = 5;
  /// After this many consecutive gated fixes that agree with one another (each within the gate
  /// of the previous one), the prediction is taken to be wrong and the clock follows them,
  /// >= 1. 10 steps (100 ms) of one consistent clock from changing geometry is not a path
  /// mistaken for LOS; it is the predictor that drifted off.
  int clock_follow_after_rejections = 10;
  /// Consecutive steps without an accepted fix after which the clock offset is re-acquired,
  /// >= 1. Long enough to outlast a blockage (a truck passing takes about 1 s), or the
  /// re-acquisition would take the blockage's reflection-only fixes.
  int reacquire_after_no_fix = 100;

  bool IsValid(std::string* why) const;
};

struct SingleShotResult {
  WlsFix fix;
  bool initial_access = false;  ///< this step (re-)acquired the clock offset
  /// v_c t_off the height rule used, m (NaN at the first pass of an initial access).
  double height_rule_c_t_off_m = std::numeric_limits<double>::quiet_NaN();
  double heading_used_rad = 0.0;
  PathSelection selection;  ///< of the final pass
  /// The fix is kOk and its clock is confirmed: at least clock_confirm_fixes fixes since the
  /// (re-)acquisition agreed with the predicted clock. An initial-access fix is not: its clock
  /// may come from a reflection taken for the LOS, the fix then tens of metres off (a filter
  /// started there with a 1 m prior gates out every later measurement).
  bool clock_confirmed = false;
};

class SingleShotLocalizer {
 public:
  explicit SingleShotLocalizer(LocalizationGeometry geometry = {}, SingleShotOptions options = {});

  SingleShotResult step(double time_s, const std::vector<LocalizationPath>& paths,
                        const OrientationInput& orientation);

  bool clockAcquired() const { return clock_.initialised(); }
  /// Predicted v_c t_off at `time_s` (NaN before acquisition), m.
  double predictedCTOff_m(double time_s) const;
  double clockDrift_mps() const { return clock_.drift_mps(); }  ///< d(v_c t_off)/dt, m/s
  void reset();

 private:
  LocalizationGeometry geometry_;
  SingleShotOptions options_;
  WlsLocalizer wls_;
  ClockPredictor clock_;
  int no_fix_streak_ = 0;
  int rejected_streak_ = 0;  ///< consecutive gated fixes agreeing with one another
  double rejected_time_s_ = 0.0;
  double rejected_c_t_off_m_ = 0.0;
  int consistent_fixes_ = 0;  ///< consecutive fixes whose clock agreed with the prediction
};

}  // namespace canyon::tracker
