#pragma once

#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "tracker/common/RoadPrior.h"
#include "tracker/filters/Ekf.h"
#include "tracker/filters/Ukf.h"
#include "tracker/localization/FusedPose.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/WlsLocalizer.h"
#include "tracker/nets/ChatInputs.h"
#include "tracker/nets/ChatTracker.h"

// The receiver after F-MOMP, one step per call (paper Sec. III, Fig. 2 of the LaTeX):
//   1. orientation: VO-ChAT's heading (Sec. III-B, eq. (26)), or the mode's heading;
//   2. AoA compensation with that heading and the single-shot WLS fix (Sec. III-C,
//      eqs. (geo_formu)-(loc_WLS));
//   3. the EKF baseline of Sec. IV-C over the fixes, VO-ChAT's heading and the odometry (Ekf.h);
//   4. VP-ChAT's correction of the fix (Sec. III-D, eq. (34) and the r~ = r^ + dr^ after it);
//   5. the UKF baseline of Bader et al. on the paths and the odometry, started at the first fix
//      whose clock the WLS confirmed (SingleShotResult::clock_confirmed);
//   6. the fused model-based pose (FusedPose.h; not in the paper): position, heading and clock
//      from the paths of all four arrays by robust nonlinear least squares.
// Its input is F-MOMP's output per array (Z, detected rows, selected array), the time and the
// odometry; its only prior knowledge of the map is the road direction and the plausible region
// of the vehicle (both configuration, set by the scenario). The closed loop
// (cosim/loop/ReceiverLoop) feeds it live estimates, the training replay and the tests feed it
// the estimates stored in records.h5: one chain, so a replay reproduces the run.
namespace canyon::tracker {

struct ReceiverPipelineOptions {
  /// The road's direction at a position (the map's lane tangent, RoadPrior.h): a map fact,
  /// not a measurement. It is VO-ChAT's prior before its first output, the nominal heading of
  /// OrientationMode::kNone (both read at the receiver's last position estimate, or at
  /// road_start_m before its first), and the initial heading of the EKF, the UKF and the fused
  /// pose (read at the WLS fix that starts them). Empty: road_direction_rad everywhere.
  RoadHeadingAt road_heading_at;
  /// Where road_heading_at is read before the receiver's first position estimate (the start of
  /// its route), world m, finite.
  Eigen::Vector2d road_start_m = Eigen::Vector2d::Zero();
  /// The road's direction where road_heading_at is empty, rad counter-clockwise from +x,
  /// finite. Default: a road along +x.
  double road_direction_rad = 0.0;
  /// Where the vehicle can be, a map fact (the scenario's net and buildings with a margin,
  /// cosim/config/PlausibleRegion.h): the plausibility gate of the WLS fix and of the fused
  /// pose. The pipeline sets it into both estimators' options (it replaces
  /// fused_options.plausible_region). Default: no gate.
  PlausibleRegion plausible_region;
  /// The EKF's options (its gyroscope noise the data sheet's, set by the loop).
  EkfOptions ekf_options;
  bool ukf = true;  ///< run the UKF baseline
  /// The UKF's options (the receiver knows its sensors' data-sheet noise).
  UkfOptions ukf_options;
  /// Sigma of the UKF's initial speed when the odometer gives one, m/s, > 0.
  double ukf_prior_speed_sd_mps = 0.5;
  bool fused = true;  ///< run the fused pose estimate (FusedPose.h)
  FusedPoseOptions fused_options;
  /// The fused estimate uses only the paths the WLS selected (gain, height rule); false: every
  /// detected path, the robust loss and the outlier test sorting them.
  bool fused_wls_paths_only = false;
  /// The fused solve starts from the previous fused estimate when it is at most this old, s,
  /// >= 0; else (and when that solve fails) from the WLS fix, VO-ChAT's heading (else the road
  /// direction) and the WLS clock.
  double fused_restart_after_s = 0.1;

  bool IsValid(std::string* why) const;
  /// road_heading_at(position_m), or road_direction_rad without it.
  double roadHeadingAt(const Eigen::Vector2d& position_m) const {
    return road_heading_at ? road_heading_at(position_m) : road_direction_rad;
  }
};

struct ReceiverInput {
  double time_s = 0.0;
  /// F-MOMP's output: Z and the detected rows per array, the selected array (history fields
  /// unused).
  nets::ChatStep channels;
  /// tracker.orientation: kEstimated compensates with VO-ChAT's heading when a VO-ChAT is
  /// loaded (the input's value is then unused); the evaluation modes as documented there.
  OrientationInput orientation;
  Odometry odometry;  ///< UKF only
};

struct ReceiverOutput {
  int selected_array = -1;    ///< as in the input
  int detected_paths = 0;     ///< detected rows over all arrays
  bool vochat_valid = false;  ///< VO-ChAT ran (model loaded, Gamma steps of history)
  /// VO-ChAT's heading, else its prior (the previous heading, else the road direction), rad.
  double vochat_heading_rad = 0.0;
  /// Heading the AoA were compensated with, rad (NaN when not compensated).
  double compensation_heading_rad = 0.0;
  bool wls_ok = false;
  std::string wls_reason;
  Eigen::Vector2d wls_m = Eigen::Vector2d::Zero();
  double wls_position_dop = std::numeric_limits<double>::quiet_NaN();  ///< WlsFix::position_dop
  double clock_error_s = 0.0;  ///< WLS estimate of the receiver clock error
  bool ekf_valid = false;
  Eigen::Vector2d ekf_m = Eigen::Vector2d::Zero();
  double ekf_heading_rad = 0.0;
  bool ukf_valid = false;
  Eigen::Vector2d ukf_m = Eigen::Vector2d::Zero();
  bool vpchat_valid = false;
  Eigen::Vector2d vpchat_m = Eigen::Vector2d::Zero();
  bool fused_valid = false;  ///< the fused pose estimate (FusedPose.h)
  Eigen::Vector2d fused_m = Eigen::Vector2d::Zero();
  double fused_heading_rad = 0.0;
  double fused_clock_error_s = 0.0;  ///< -t_off of the fused estimate, s (as clock_error_s)
  double fused_position_sd_m = std::numeric_limits<double>::quiet_NaN();  ///< sqrt(trace)
  double fused_heading_sd_rad = std::numeric_limits<double>::quiet_NaN();
  std::string fused_reason;      ///< FusedSummary::reason
  double localization_ms = 0.0;  ///< WLS, EKF, UKF, fused
  double nets_ms = 0.0;          ///< VO-ChAT + VP-ChAT inference
};

/// The single-shot estimate a VP-ChAT model of `fix` corrects, and that estimate's receiver
/// clock error (ChatTracker::correctPosition's inputs).
struct VpChatInput {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double clock_error_s = 0.0;
};
/// The step's WLS fix or fused pose as `fix` names; nullopt when that estimator gave none.
std::optional<VpChatInput> vpChatInputOf(const ReceiverOutput& out, nets::VpChatFix fix);

class ReceiverPipeline {
 public:
  /// `chat` (may be null: no nets) is the caller's and must outlive the pipeline; the pipeline
  /// resets it. Throws std::invalid_argument naming a bad option.
  ReceiverPipeline(const LocalizationGeometry& geometry, const ReceiverPipelineOptions& options,
                   nets::ChatTracker* chat = nullptr);

  const ReceiverOutput& step(const ReceiverInput& input);
  /// Forgets every state (a new trajectory).
  void reset();

  const ReceiverPipelineOptions& options() const { return options_; }
  const PoseEkf& ekf() const { return ekf_; }
  /// The nets' history (tests, the training replay); null without nets.
  const nets::ChatTracker* chat() const { return chat_; }

 private:
  /// Step 1: VO-ChAT's heading and the compensation it implies.
  OrientationInput orientationStep(const ReceiverInput& input);
  void ekfStep(const ReceiverInput& input, const SingleShotResult& fix);
  void ukfStep(const ReceiverInput& input, const std::vector<LocalizationPath>& paths,
               const SingleShotResult& fix);
  void fusedStep(const ReceiverInput& input, const std::vector<LocalizationPath>& paths,
                 const SingleShotResult& fix);

  LocalizationGeometry geometry_;
  ReceiverPipelineOptions options_;
  nets::ChatTracker* chat_;
  SingleShotLocalizer wls_;
  PoseEkf ekf_;
  std::optional<BaderUkf> ukf_;
  FusedPoseEstimator fused_;
  std::optional<FusedPoseEstimate> last_fused_;
  double last_fused_time_s_ = 0.0;
  /// The receiver's own last position estimate (fused, else WLS, else EKF), where the road
  /// prior is read before this step's fix; road_start_m before the first.
  Eigen::Vector2d last_position_m_ = Eigen::Vector2d::Zero();
  std::optional<double> last_time_s_;
  ReceiverOutput out_;
};

}  // namespace canyon::tracker
