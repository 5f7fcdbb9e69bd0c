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
                         const std::filesystem::path& record_dir, RunReceivers receivers)
    : config_(config),
      bs_(bs),
      channel_(config, std::move(source), bs, scene),
      channel_recorder_(record_dir, scene, config.radio.tx_power_dbm),
      record_dir_(record_dir),
      odometry_(config.odometry) {
  receiver_ = std::move(receivers.primary);
  if (!receiver_ && config.tracker.enabled) receiver_ = std::make_unique<ReceiverLoop>(config, bs);
  if (receiver_) {
    metrics_.emplace(config, bs);
    ReceiverRequest request = receiver_->nextRequest();
    channel_.setReceiverRequest(std::move(request.beam_plans[0]), request.windows[0]);
    if (config.metrics.crlb) crlb_.emplace(config.radio, bs, config.ego_arrays);
    // The misspecified bound's grid-and-greedy part reruns our F-MOMP: defined for our receiver.
    if (config.metrics.mcrb_every_steps > 0)
      if (const auto* loop = dynamic_cast<const ReceiverLoop*>(receiver_.get())) {
        MisspecifiedMetricsOptions o;
        o.every_steps = config.metrics.mcrb_every_steps;
        mcrb_.emplace(config.radio, bs, config.ego_arrays,
                      loop->channelTracker().tracker(0).fmomp().options(), o,
                      record_dir / "mcrb.csv");
      }
    tracking_.emplace(record_dir / "tracking.csv");
    tracking_->write(
        trackingCsvHeader(config.metrics.crlb, config.tracker.fused, mcrb_.has_value()));
    for (std::unique_ptr<Receiver>& r : receivers.beside) {
      beside_.push_back(std::move(r));
      beside_metrics_.emplace_back(config, bs);
    }
  }
  CosimConfig copy = config;
  record_.config_ini = makeConfigSchema(&copy).effectiveIni();
  record_.seed = config.run.seed;
  record_.start_x_m = config.ego.start_x_m.value_or(std::numeric_limits<double>::quiet_NaN());
  record_.lane = config.ego.lane;
  record_.dt_s = config.run.dt_s;
  record_.num_paths = 0;  // N_est, from the first step's estimates
  record_.fused = config.tracker.enabled && config.tracker.fused;
  record_.mcrb = mcrb_.has_value();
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

void TrackingRun::addEstimates(const ReceiverEstimates& est, const tracker::Odometry& odometry,
                               TrajectoryStep* out) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (record_.steps.size() == 1)
    for (int a = 0; a < radio::kNumEgoArrays; ++a)
      if (est.channels[a])
        record_.num_paths =
            std::max(record_.num_paths, static_cast<int>(est.channels[a]->z.rows()));
  const int n = record_.num_paths;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    out->z[a] = tracker::ZMatrix::Constant(n, tracker::kZColumns, kNaN);
    out->z_detected[a].assign(n, 0);
    if (!est.channels[a]) continue;
    const tracker::ArrayChannelEstimate& e = *est.channels[a];
    assert(e.z.rows() <= n && "N_est changed during the run");
    const int rows = std::min<int>(n, static_cast<int>(e.z.rows()));
    out->z[a].topRows(rows) = e.z.topRows(rows);
    for (int i = 0; i < rows && i < static_cast<int>(e.paths.size()); ++i)
      out->z_detected[a][i] = e.paths[i].detected ? 1 : 0;
  }
  static const tracker::ReceiverOutput kNoPose;
  const tracker::ReceiverOutput& r = est.pose ? *est.pose : kNoPose;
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
    // Truth side: the bound of this step's measurements (their beams and windows), before the
    // receiver's step (one thread; F-MOMP uses both cores).
    const auto t0 = std::chrono::steady_clock::now();
    bounds::StepBound& b = record_.steps.back().crlb;
    b = crlb_->compute(channel_.measurements(), channel_.truePaths(), snapshot.ego.center_world_m,
                       snapshot.ego.heading_rad, channel_.diagnostics().clock_error_s);
    crlb_metrics_.add(
        b,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const tracker::Odometry odometry = odometry_.step(snapshot);
  ReceiverStepInput input;
  input.step = snapshot.step;
  input.time_s = snapshot.time_s;
  input.measurements[0] = &channel_.measurements();
  input.odometry = odometry;
  input.orientation = orientationInputFor(config_.tracker.orientation, snapshot.ego.heading_rad);
  const ReceiverEstimates est = stepReceiver(*receiver_, input, &*metrics_);
  ReceiverRequest request = receiver_->nextRequest();
  channel_.setReceiverRequest(std::move(request.beam_plans[0]), request.windows[0]);
  addEstimates(est, odometry, &record_.steps.back());

  const double clock_error_s = channel_.diagnostics().clock_error_s;
  const Eigen::Vector2d truth = snapshot.ego.center_world_m;
  metrics_->add(est, channel_.truePaths(), truth, snapshot.ego.heading_rad, clock_error_s);
  static const tracker::ReceiverOutput kNoPose;
  if (mcrb_)
    record_.steps.back().mcrb =
        mcrb_->add(snapshot.step, channel_.measurements(), channel_.truePaths(),
                   snapshot.ego.center_world_m, snapshot.ego.heading_rad, clock_error_s,
                   static_cast<const ReceiverLoop&>(*receiver_).channelTracker(),
                   est.pose ? *est.pose : kNoPose,
                   crlb_ ? record_.steps.back().crlb.pose.position_m
                         : std::numeric_limits<double>::quiet_NaN());
  tracking_->write(trackingCsvRow(snapshot.step, est.pose ? *est.pose : kNoPose, truth,
                                  clock_error_s, crlb_ ? &record_.steps.back().crlb : nullptr,
                                  config_.tracker.fused,
                                  mcrb_ ? &record_.steps.back().mcrb : nullptr));
  tracking_->flush();
  for (std::size_t i = 0; i < beside_.size(); ++i)
    beside_metrics_[i].add(stepReceiver(*beside_[i], input, &beside_metrics_[i]),
                           channel_.truePaths(), truth, snapshot.ego.heading_rad, clock_error_s);
}

ReceiverEstimates TrackingRun::stepReceiver(Receiver& receiver, const ReceiverStepInput& input,
                                            ReceiverMetrics* metrics) {
  const auto t0 = std::chrono::steady_clock::now();
  ReceiverEstimates e;
  try {
    e = receiver.step(input);
  } catch (const std::exception& ex) {
    throw ReceiverFailure(receiver.name(), input.step, ex.what());
  }
  metrics->addTimes(
      receiver.lastStageTimes(),
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return e;
}

void TrackingRun::finish(nlohmann::ordered_json* summary, const std::string& end) {
  channel_recorder_.close();
  if (tracking_) tracking_->close();
  if (mcrb_) mcrb_->close();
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
    metrics_->addTo(summary, steps_, receiver_->counters());
    if (crlb_) crlb_metrics_.addTo(summary);
    if (mcrb_) mcrb_->addTo(summary);
    for (std::size_t i = 0; i < beside_.size(); ++i) {
      nlohmann::ordered_json& b = (*summary)["beside"][beside_[i]->name()];
      beside_metrics_[i].addTo(&b, steps_, beside_[i]->counters());
      beside_metrics_[i].addTimesTo(&b["timing_ms_per_step"], steps_);
    }
  }
  nlohmann::ordered_json& t = (*summary)["timing_ms_per_step"];
  t["raytrace"] = raytrace_ms_ / n;
  t["radio"] = radio_ms_ / n;
  if (receiver_) {
    metrics_->addTimesTo(&t, steps_);
    if (crlb_) t["crlb"] = crlb_metrics_.msPerStep();
    if (mcrb_) t["mcrb"] = mcrb_->msPerStep();
  }
}

}  // namespace canyon::cosim
