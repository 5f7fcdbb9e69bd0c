#include "cosim/loop/TrackingRun.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/SummaryFile.h"
#include "cosim/records/TrackingCsv.h"
#include "cosim/records/TrajectoryFile.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {

TrackingRun::TrackingRun(const CosimConfig& config, std::unique_ptr<channel::PathSource> source,
                         const radio::BsArray& bs, const channel::Scene* scene,
                         const std::filesystem::path& record_dir)
    : config_(config),
      bs_(bs),
      channel_(config, std::move(source), bs, scene),
      channel_recorder_(record_dir, scene, config.radio.tx_power_dbm),
      record_dir_(record_dir),
      odometry_(config.odometry),
      channel_errors_(bs, config.ego_arrays) {
  if (config.tracker.enabled) {
    receiver_ = std::make_unique<ReceiverLoop>(config, bs);
    channel_.setReceiverRequest(receiver_->nextBeamPlans(), receiver_->nextReceiveWindows());
    tracking_.emplace(record_dir / "tracking.csv");
    tracking_->write(trackingCsvHeader(config.metrics.crlb, config.tracker.fused));
    if (config.metrics.crlb) crlb_.emplace(config.radio, bs, config.ego_arrays);
  }
  CosimConfig copy = config;
  record_.config_ini = makeConfigSchema(&copy).effectiveIni();
  record_.seed = config.run.seed;
  record_.start_x_m = config.ego.start_x_m;
  record_.lane = config.ego.lane;
  record_.dt_s = config.run.dt_s;
  record_.num_paths = 0;  // N_est, from the first step's estimates
  record_.fused = config.tracker.enabled && config.tracker.fused;
}

TrajectoryStep TrackingRun::truthStep(const channel::TrafficSnapshot& snapshot) const {
  TrajectoryStep t;
  t.step = snapshot.step;
  t.time_s = snapshot.time_s;
  t.true_xy_m = snapshot.ego.center_world_m;
  t.true_heading_rad = snapshot.ego.heading_rad;
  t.true_speed_mps = snapshot.ego.speed_mps;
  t.true_clock_error_s = channel_.diagnostics().clock_error_s;
  t.true_paths = channel_.truePaths();
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    t.los[a] = std::any_of(t.true_paths[a].begin(), t.true_paths[a].end(),
                           [](const channel::Path& p) { return p.order == 0; });
    // No estimate yet (filled by addEstimates when the tracker runs).
    t.z[a] = tracker::ZMatrix::Constant(record_.num_paths, tracker::kZColumns,
                                        std::numeric_limits<double>::quiet_NaN());
    t.z_detected[a].assign(record_.num_paths, 0);
  }
  return t;
}

void TrackingRun::addEstimates(const tracker::ReceiverOutput& r, const tracker::Odometry& odometry,
                               TrajectoryStep* out) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const tracker::ChannelTracker& tracker = receiver_->channelTracker();
  if (record_.steps.size() == 1)
    for (int a = 0; a < radio::kNumEgoArrays; ++a)
      record_.num_paths =
          std::max(record_.num_paths, static_cast<int>(tracker.estimate(a).z.rows()));
  const int n = record_.num_paths;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const tracker::ArrayChannelEstimate& e = tracker.estimate(a);
    assert(e.z.rows() <= n && "N_est changed during the run");
    out->z[a] = tracker::ZMatrix::Constant(n, tracker::kZColumns, kNaN);
    out->z_detected[a].assign(n, 0);
    const int rows = std::min<int>(n, static_cast<int>(e.z.rows()));
    out->z[a].topRows(rows) = e.z.topRows(rows);
    for (int i = 0; i < rows && i < static_cast<int>(e.paths.size()); ++i)
      out->z_detected[a][i] = e.paths[i].detected ? 1 : 0;
  }
  out->selected_array = r.selected_array;
  out->compensation_heading_rad = r.compensation_heading_rad;  // NaN for "none"
  out->wls = {r.wls_ok, r.wls_m};
  out->wls_clock_error_s = r.clock_error_s;
  out->ekf = {r.ekf_valid, r.ekf_m};
  out->ukf = {r.ukf_valid, r.ukf_m};
  out->vpchat = {r.vpchat_valid, r.vpchat_m};
  out->vochat_valid = r.vochat_valid;
  out->vochat_heading_rad = r.vochat_heading_rad;
  out->fused = {r.fused_valid, r.fused_m};
  out->fused_heading_rad = r.fused_valid ? r.fused_heading_rad : kNaN;
  out->odometry_speed_mps = odometry.speed_mps.value_or(kNaN);
  out->odometry_yaw_rate_rps = odometry.yaw_rate_radps.value_or(kNaN);
}

void TrackingRun::step(const channel::TrafficSnapshot& snapshot) {
  const ChannelStepStats& s = channel_.step(snapshot);
  channel_recorder_.write(snapshot.step, channel_);
  stats_.push_back(s);
  raytrace_ms_ += s.raytrace_ms;
  radio_ms_ += s.radio_ms;
  double best = -1e300;
  for (const radio::ArrayDiagnostics& a : channel_.diagnostics().arrays)
    best = std::max(best, a.strongest_path_snr_db);
  if (best > -1e300) best_snr_db_.push_back(best);
  for (const radio::ArrayDiagnostics& a : channel_.diagnostics().arrays) {
    if (!a.acquisition_searched) continue;
    ++acq_searches_;
    if (!a.acquisition_detected) {
      ++acq_misses_;
      continue;
    }
    acq_late_locks_ += a.acquisition_late_lock ? 1 : 0;
    if (std::isfinite(a.acquisition_timing_error_s)) {
      acq_timing_error_ns_.push_back(a.acquisition_timing_error_s * 1e9);
      // Early: the window starts more than its own length before the first significant path
      // (a false alarm on noise); the path then lies outside it.
      acq_early_locks_ +=
          a.acquisition_timing_error_s < -config_.radio.num_taps * config_.radio.sample_period_s
              ? 1
              : 0;
    }
  }
  ++steps_;
  record_.steps.push_back(truthStep(snapshot));
  if (!receiver_) return;

  if (crlb_) {
    // Truth side: the bound of this step's measurements (their beams and windows). One thread:
    // over the arrays on 2 threads it took 7.6 instead of 2.5 ms per step (default run, on the
    // loaded 2-core machine).
    const auto t0 = std::chrono::steady_clock::now();
    bounds::StepBound& b = record_.steps.back().crlb;
    b = crlb_->compute(channel_.measurements(), channel_.truePaths(), snapshot.ego.center_world_m,
                       snapshot.ego.heading_rad, channel_.diagnostics().clock_error_s);
    crlb_metrics_.add(
        b,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const tracker::Odometry odometry = odometry_.step(snapshot);
  const tracker::ReceiverOutput& r = receiver_->step(
      channel_.measurements(), snapshot.time_s,
      orientationInputFor(config_.tracker.orientation, snapshot.ego.heading_rad), odometry);
  channel_.setReceiverRequest(receiver_->nextBeamPlans(), receiver_->nextReceiveWindows());
  addEstimates(r, odometry, &record_.steps.back());
  fmomp_ms_ += receiver_->fmompMs();
  localization_ms_ += r.localization_ms;
  nets_ms_ += r.nets_ms;

  const double clock_error_s = channel_.diagnostics().clock_error_s;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const tracker::ArrayChannelEstimate& e = receiver_->channelTracker().estimate(a);
    channel_errors_.add(e, a, channel_.truePaths()[a], snapshot.ego.heading_rad, clock_error_s);
    fmomp_detected_steps_[static_cast<std::size_t>(a)] += e.num_detected > 0 ? 1 : 0;
  }
  const Eigen::Vector2d truth = snapshot.ego.center_world_m;
  const EstimateErrors e = estimateErrors(r, truth);
  if (r.wls_ok)
    wls_error_m_.push_back(e.wls_m);
  else
    ++no_fix_steps_;
  if (r.ekf_valid) ekf_error_m_.push_back(e.ekf_m);
  if (r.ukf_valid) ukf_error_m_.push_back(e.ukf_m);
  if (r.vpchat_valid) vpchat_error_m_.push_back(e.vpchat_m);
  if (r.fused_valid) fused_error_m_.push_back(e.fused_m);
  const auto heading_error_deg = [&](double heading_rad) {
    return std::abs(radio::wrapToPi(heading_rad - snapshot.ego.heading_rad)) * 180.0 / kPi;
  };
  if (r.vochat_valid) vochat_error_deg_.push_back(heading_error_deg(r.vochat_heading_rad));
  // The orientation baselines: a map's road direction, the EKF's heading state.
  road_heading_error_deg_.push_back(heading_error_deg(kRoadDirectionRad));
  if (r.ekf_valid) ekf_heading_error_deg_.push_back(heading_error_deg(r.ekf_heading_rad));
  if (r.fused_valid) fused_heading_error_deg_.push_back(heading_error_deg(r.fused_heading_rad));
  tracking_->write(trackingCsvRow(snapshot.step, r, truth, clock_error_s,
                                  crlb_ ? &record_.steps.back().crlb : nullptr,
                                  config_.tracker.fused));
  tracking_->flush();
}

void TrackingRun::finish(nlohmann::ordered_json* summary, const std::string& end) {
  channel_recorder_.close();
  if (tracking_) tracking_->close();
  record_.end = end;
  TrajectoryFileWriter records(record_dir_ / "records.h5", record_.config_ini);
  records.write(record_);
  records.close();
  const double n = std::max(1, steps_);
  nlohmann::ordered_json& ch = (*summary)["channel"];
  static const char* kNames[radio::kNumEgoArrays] = {"front", "back", "right", "left"};
  int all_blocked = 0;
  for (const ChannelStepStats& s : stats_)
    all_blocked += std::none_of(s.los.begin(), s.los.end(), [](bool l) { return l; }) ? 1 : 0;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    int blocked = 0;
    std::vector<double> paths;
    for (const ChannelStepStats& s : stats_) {
      blocked += s.los[a] ? 0 : 1;
      paths.push_back(s.num_paths[a]);
    }
    ch["los_blocked_fraction"][kNames[a]] = blocked / n;
    std::sort(paths.begin(), paths.end());
    ch["paths_per_step_median"][kNames[a]] = tracker::percentileOfSorted(paths, 50);
  }
  ch["los_blocked_fraction"]["all_arrays"] = all_blocked / n;
  {
    nlohmann::ordered_json& acq = ch["acquisition"];
    acq["timing"] = config_.radio.acquisition_timing == radio::AcquisitionTiming::kDetected
                        ? "detected"
                        : "true_for_evaluation";
    acq["false_alarm_probability"] = config_.radio.acquisition_false_alarm_probability;
    acq["searches"] = acq_searches_;
    acq["misses"] = acq_misses_;
    acq["late_locks"] = acq_late_locks_;
    acq["early_locks"] = acq_early_locks_;
    if (!acq_timing_error_ns_.empty()) {
      std::vector<double> e = acq_timing_error_ns_, abs_e;
      for (double v : e) abs_e.push_back(std::abs(v));
      std::sort(e.begin(), e.end());
      std::sort(abs_e.begin(), abs_e.end());
      acq["timing_error_ns"]["median"] = tracker::percentileOfSorted(e, 50);
      acq["timing_error_ns"]["abs_p95"] = tracker::percentileOfSorted(abs_e, 95);
      acq["timing_error_ns"]["min"] = e.front();
      acq["timing_error_ns"]["max"] = e.back();
    }
  }
  std::sort(best_snr_db_.begin(), best_snr_db_.end());
  if (!best_snr_db_.empty()) {
    ch["strongest_path_snr_db"]["min"] = best_snr_db_.front();
    ch["strongest_path_snr_db"]["median"] = tracker::percentileOfSorted(best_snr_db_, 50);
    ch["strongest_path_snr_db"]["max"] = best_snr_db_.back();
  }
  if (receiver_) {
    (*summary)["orientation_mode"] = config_.tracker.orientation;
    if (!wls_error_m_.empty())
      (*summary)["position_error_m"]["wls"] = percentileSummary(wls_error_m_);
    if (!ekf_error_m_.empty())
      (*summary)["position_error_m"]["ekf"] = percentileSummary(ekf_error_m_);
    if (!ukf_error_m_.empty())
      (*summary)["position_error_m"]["ukf"] = percentileSummary(ukf_error_m_);
    if (!vpchat_error_m_.empty())
      (*summary)["position_error_m"]["vpchat"] = percentileSummary(vpchat_error_m_);
    if (!fused_error_m_.empty())
      (*summary)["position_error_m"]["fused"] = percentileSummary(fused_error_m_);
    if (!vochat_error_deg_.empty())
      (*summary)["orientation_error_deg"]["vochat"] = percentileSummary(vochat_error_deg_);
    if (!road_heading_error_deg_.empty())
      (*summary)["orientation_error_deg"]["road_direction"] =
          percentileSummary(road_heading_error_deg_);
    if (!ekf_heading_error_deg_.empty())
      (*summary)["orientation_error_deg"]["ekf"] = percentileSummary(ekf_heading_error_deg_);
    if (!fused_heading_error_deg_.empty())
      (*summary)["orientation_error_deg"]["fused"] = percentileSummary(fused_heading_error_deg_);
    (*summary)["channel_error"] = channel_errors_.summary();
    const tracker::ArrayTrackerCounters c = receiver_->channelTracker().counters();
    nlohmann::ordered_json& track = (*summary)["track"];
    track["no_fix_steps"] = no_fix_steps_;
    track["losses"] = c.losses;
    track["reacquisitions"] = c.reacquisitions;
    track["losses_per_100_steps"] = 100.0 * c.losses / n;
    // The share of steps each estimator gave an output, beside its percentiles.
    nlohmann::ordered_json& av = (*summary)["availability"];
    av["wls"] = static_cast<double>(wls_error_m_.size()) / n;
    av["ekf"] = static_cast<double>(ekf_error_m_.size()) / n;
    if (config_.tracker.ukf) av["ukf"] = static_cast<double>(ukf_error_m_.size()) / n;
    if (!config_.tracker.vpchat_model.empty())
      av["vpchat"] = static_cast<double>(vpchat_error_m_.size()) / n;
    if (!config_.tracker.vochat_model.empty())
      av["vochat"] = static_cast<double>(vochat_error_deg_.size()) / n;
    if (config_.tracker.fused) av["fused"] = static_cast<double>(fused_error_m_.size()) / n;
    for (int a = 0; a < radio::kNumEgoArrays; ++a)
      av["fmomp"][kNames[a]] = fmomp_detected_steps_[static_cast<std::size_t>(a)] / n;
    if (crlb_) crlb_metrics_.addTo(summary);
  }
  nlohmann::ordered_json& t = (*summary)["timing_ms_per_step"];
  t["raytrace"] = raytrace_ms_ / n;
  t["radio"] = radio_ms_ / n;
  if (receiver_) {
    t["fmomp"] = fmomp_ms_ / n;
    t["localization"] = localization_ms_ / n;
    if (config_.tracker.vochat_model.size() + config_.tracker.vpchat_model.size() > 0)
      t["nets"] = nets_ms_ / n;
    if (crlb_) t["crlb"] = crlb_metrics_.msPerStep();
  }
}

}  // namespace canyon::cosim
