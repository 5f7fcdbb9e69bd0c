#include "tracker/pipeline/ReceiverPipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "tracker/common/OptionCheck.h"
#include "tracker/common/Stopwatch.h"

namespace canyon::tracker {

bool ReceiverPipelineOptions::IsValid(std::string* why) const {
  if (!std::isfinite(road_direction_rad))
    return detail::failOption(why, "ReceiverPipelineOptions", "road_direction_rad",
                              road_direction_rad, "finite (rad)");
  if (!road_start_m.allFinite())
    return detail::failOption(why, "ReceiverPipelineOptions", "road_start_m", road_start_m.x(),
                              "finite (m)");
  if (!detail::positiveFinite(ukf_prior_speed_sd_mps))
    return detail::failOption(why, "ReceiverPipelineOptions", "ukf_prior_speed_sd_mps",
                              ukf_prior_speed_sd_mps, "finite and > 0 (m/s)");
  if (!(fused_restart_after_s >= 0.0))
    return detail::failOption(why, "ReceiverPipelineOptions", "fused_restart_after_s",
                              fused_restart_after_s, ">= 0 (s)");
  return plausible_region.IsValid(why, "ReceiverPipelineOptions") && ekf_options.IsValid(why) &&
         ukf_options.IsValid(why) && fused_options.IsValid(why);
}

namespace {
const ReceiverPipelineOptions& checked(const ReceiverPipelineOptions& options) {
  detail::requireValid(options, "ReceiverPipeline");
  return options;
}

SingleShotOptions singleShotOptions(const ReceiverPipelineOptions& options) {
  SingleShotOptions o;
  o.wls.plausible_region = options.plausible_region;
  return o;
}

FusedPoseOptions fusedOptions(const ReceiverPipelineOptions& options) {
  FusedPoseOptions o = options.fused_options;
  o.plausible_region = options.plausible_region;
  return o;
}
}  // namespace

ReceiverPipeline::ReceiverPipeline(const LocalizationGeometry& geometry,
                                   const ReceiverPipelineOptions& options, nets::ChatTracker* chat)
    : geometry_(geometry),
      options_(checked(options)),
      chat_(chat),
      wls_(geometry, singleShotOptions(options_)),
      fused_(geometry, fusedOptions(options_)) {
  if (chat_ && chat_->positionFix() == nets::VpChatFix::kFused && !options_.fused)
    throw std::invalid_argument(
        "ReceiverPipelineOptions::fused is false, but the VP-ChAT model corrects the fused pose "
        "(PositionNetOptions::fix = fused)");
  reset();
}

void ReceiverPipeline::reset() {
  if (chat_) chat_->reset();
  wls_.reset();
  ekf_ = PoseEkf(options_.ekf_options);
  ukf_.reset();
  if (options_.ukf) ukf_.emplace(geometry_, options_.ukf_options);
  last_time_s_.reset();
  last_fused_.reset();
  last_fused_time_s_ = 0.0;
  last_position_m_ = options_.road_start_m;
  out_ = ReceiverOutput{};
}

OrientationInput ReceiverPipeline::orientationStep(const ReceiverInput& input) {
  OrientationInput compensation = input.orientation;
  if (compensation.mode == OrientationMode::kNone)
    compensation.nominal_heading_rad = options_.roadHeadingAt(last_position_m_);
  if (chat_) {
    // VO-ChAT's prior before its first output (and at steps it cannot run) is its own last
    // heading, else the road's direction.
    const auto t0 = std::chrono::steady_clock::now();
    chat_->beginStep(input.channels);
    const double prior = chat_->lastHeading().value_or(options_.roadHeadingAt(last_position_m_));
    const std::optional<double> heading = chat_->predictHeading(prior);
    out_.vochat_valid = heading.has_value();
    out_.vochat_heading_rad = heading.value_or(prior);
    if (input.orientation.mode == OrientationMode::kEstimated)
      compensation = OrientationInput::estimated(chat_->currentHeading());
    out_.nets_ms += msSince(t0);
  }
  double h = std::numeric_limits<double>::quiet_NaN();
  std::string unused;
  out_.compensation_heading_rad =
      compensation.mode != OrientationMode::kNone && compensationHeading(compensation, &h, &unused)
          ? h
          : std::numeric_limits<double>::quiet_NaN();
  return compensation;
}

void ReceiverPipeline::ekfStep(const ReceiverInput& input, const SingleShotResult& fix) {
  const EkfOptions& o = options_.ekf_options;
  const Odometry& odo = input.odometry;
  const double yaw_rate = o.use_odometry && odo.yaw_rate_radps
                              ? *odo.yaw_rate_radps
                              : std::numeric_limits<double>::quiet_NaN();
  if (last_time_s_ && ekf_.initialized()) ekf_.predict(input.time_s - *last_time_s_, yaw_rate);
  const bool heading = o.use_heading && chat_ && out_.vochat_valid;
  if (out_.wls_ok) {
    // The fix's own covariance (its error shape), else the isotropic fix_sd.
    const Eigen::Matrix2d unit = fix.fix.position_covariance_unit;
    const Eigen::Matrix2d r =
        unit.allFinite() ? Eigen::Matrix2d(o.fix_row_sd_m * o.fix_row_sd_m * unit)
                         : Eigen::Matrix2d(o.fix_sd_m * o.fix_sd_m * Eigen::Matrix2d::Identity());
    if (!ekf_.initialized()) {
      // Started, as the UKF, at the first fix whose clock is confirmed (an initial-access fix may
      // be tens of metres off). Heading: VO-ChAT's when it ran, else the road's; speed: the
      // odometer's when there is one.
      if (!fix.clock_confirmed) return;
      EkfPrior prior;
      prior.position_sd_m = std::sqrt(std::max(r.trace(), 1e-6));
      prior.heading_rad = heading ? out_.vochat_heading_rad : options_.roadHeadingAt(out_.wls_m);
      if (o.use_odometry && odo.speed_mps) {
        prior.speed_mps = *odo.speed_mps;
        prior.speed_sd_mps = odo.speed_sd_mps.value_or(options_.ukf_options.odometer_speed_sd_mps);
      }
      ekf_.initialize(out_.wls_m, prior);
    } else {
      ekf_.update(out_.wls_m, r);
    }
  }
  if (ekf_.initialized()) {
    if (heading) ekf_.updateHeading(out_.vochat_heading_rad, o.heading_sd_rad);
    if (o.use_odometry && odo.speed_mps)
      ekf_.updateSpeed(*odo.speed_mps,
                       odo.speed_sd_mps.value_or(options_.ukf_options.odometer_speed_sd_mps));
  }
  out_.ekf_valid = ekf_.initialized();
  if (out_.ekf_valid) {
    out_.ekf_m = ekf_.position();
    out_.ekf_heading_rad = ekf_.heading();
  }
}

void ReceiverPipeline::ukfStep(const ReceiverInput& input,
                               const std::vector<LocalizationPath>& paths,
                               const SingleShotResult& fix) {
  // Paths (not fixes) and odometry; started at the first WLS fix whose clock is confirmed, with
  // the road's direction as the heading prior and the fix's clock offset. An initial-access fix
  // can be tens of metres off (its clock from a reflection taken for the LOS); started there
  // with a 1 m prior, the UKF gates out every path after it and stays off.
  if (ukf_->initialized()) {
    ukf_->predict(last_time_s_ ? input.time_s - *last_time_s_ : 0.0, input.odometry);
    ukf_->updateOdometry(input.odometry);
    ukf_->updatePaths(paths);
  } else if (out_.wls_ok && fix.clock_confirmed) {
    UkfPrior prior;
    prior.position_m = out_.wls_m;
    prior.heading_rad = options_.roadHeadingAt(out_.wls_m);
    prior.c_t_off_m = fix.fix.c_t_off_m;
    if (input.odometry.speed_mps) {
      prior.speed_mps = *input.odometry.speed_mps;
      prior.speed_sd_mps = options_.ukf_prior_speed_sd_mps;
    }
    ukf_->initialize(prior);
  }
  out_.ukf_valid = ukf_->initialized();
  if (out_.ukf_valid) out_.ukf_m = ukf_->position();
}

void ReceiverPipeline::fusedStep(const ReceiverInput& input,
                                 const std::vector<LocalizationPath>& paths,
                                 const SingleShotResult& fix) {
  std::vector<LocalizationPath> wls_paths;
  const bool wls_only = options_.fused_wls_paths_only;
  if (wls_only)
    for (const GlobalPath& g : fix.selection.selected)
      wls_paths.push_back(paths[static_cast<std::size_t>(g.source_index)]);
  const std::vector<LocalizationPath>& used = wls_only ? wls_paths : paths;
  const bool recent =
      last_fused_ && input.time_s - last_fused_time_s_ <= options_.fused_restart_after_s;
  FusedPoseEstimate e;
  e.summary.reason = "no start (no previous estimate, no WLS fix)";
  if (recent) {
    FusedStart start;
    start.position_m = last_fused_->position_m;
    start.heading_rad = last_fused_->heading_rad;
    start.c_t_off_m = last_fused_->c_t_off_m;
    e = fused_.solve(used, start);
  }
  if (!e.valid && out_.wls_ok) {
    // The WLS fix, VO-ChAT's heading (its prior when it did not run) and the WLS clock.
    FusedStart start;
    start.position_m = out_.wls_m;
    start.heading_rad = chat_ ? out_.vochat_heading_rad : options_.roadHeadingAt(out_.wls_m);
    start.c_t_off_m = fix.fix.c_t_off_m;
    e = fused_.solve(used, start);
  }
  out_.fused_valid = e.valid;
  out_.fused_reason = e.summary.reason;
  if (e.valid) {
    out_.fused_m = e.position_m;
    out_.fused_heading_rad = e.heading_rad;
    out_.fused_clock_error_s = clockErrorFromCTOff(e.c_t_off_m);
    out_.fused_position_sd_m = e.position_sd_m();
    out_.fused_heading_sd_rad = std::sqrt(e.covariance(2, 2));
    last_fused_ = std::move(e);
    last_fused_time_s_ = input.time_s;
  }
}

std::optional<VpChatInput> vpChatInputOf(const ReceiverOutput& out, nets::VpChatFix fix) {
  if (fix == nets::VpChatFix::kFused)
    return out.fused_valid ? std::optional<VpChatInput>({out.fused_m, out.fused_clock_error_s})
                           : std::nullopt;
  return out.wls_ok ? std::optional<VpChatInput>({out.wls_m, out.clock_error_s}) : std::nullopt;
}

const ReceiverOutput& ReceiverPipeline::step(const ReceiverInput& input) {
  out_ = ReceiverOutput{};
  out_.selected_array = input.channels.selected_array;
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<LocalizationPath> paths = nets::localizationPathsFromStep(input.channels);
  for (const std::vector<std::uint8_t>& detected : input.channels.detected)
    for (const std::uint8_t d : detected) out_.detected_paths += d != 0 ? 1 : 0;
  out_.localization_ms = msSince(t0);

  const OrientationInput compensation = orientationStep(input);

  t0 = std::chrono::steady_clock::now();
  const SingleShotResult fix = wls_.step(input.time_s, paths, compensation);
  out_.wls_ok = fix.fix.ok();
  out_.wls_reason = fix.fix.reason;
  out_.wls_m = fix.fix.position_m;
  out_.wls_position_dop = fix.fix.position_dop;
  out_.clock_error_s = fix.fix.clock_error_s;
  ekfStep(input, fix);
  if (ukf_) ukfStep(input, paths, fix);
  if (options_.fused) fusedStep(input, paths, fix);
  last_time_s_ = input.time_s;
  if (out_.fused_valid)
    last_position_m_ = out_.fused_m;
  else if (out_.wls_ok)
    last_position_m_ = out_.wls_m;
  else if (out_.ekf_valid)
    last_position_m_ = out_.ekf_m;
  out_.localization_ms += msSince(t0);

  if (chat_) {
    t0 = std::chrono::steady_clock::now();
    // The estimate the VP-ChAT model was trained to correct (the paper's: the WLS fix).
    const std::optional<VpChatInput> vp_input = vpChatInputOf(out_, chat_->positionFix());
    const std::optional<Eigen::Vector2d> corrected = chat_->correctPosition(
        vp_input ? std::optional<Eigen::Vector2d>(vp_input->position_m) : std::nullopt,
        vp_input ? vp_input->clock_error_s : 0.0);
    out_.vpchat_valid = corrected.has_value();
    if (corrected) out_.vpchat_m = *corrected;
    out_.nets_ms += msSince(t0);
  }
  return out_;
}

}  // namespace canyon::tracker
