#include "cosim/loop/MisspecifiedMetrics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/OptimalAssignment.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

namespace canyon::cosim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kEstimators = kBudgetEstimators;
constexpr const char* kArrayNames[radio::kNumEgoArrays] = {"front", "back", "right", "left"};

bounds::LocalPath localOf(const tracker::PathEstimate& p) {
  bounds::LocalPath l;
  l.gain = p.gain;
  l.delay_in_window_s = p.delay_in_window_s;
  l.aoa_local = p.aoa_local;
  l.aod_local = p.aod_local;
  return l;
}

/// A planar array sees az and pi - az alike: the front half-plane representative.
double frontAz(double az) {
  const double a = radio::wrapToPi(az);
  if (a > kPi / 2) return kPi - a;
  if (a < -kPi / 2) return -kPi - a;
  return a;
}

bounds::PathPoint pointOf(const bounds::LocalPath& p) {
  bounds::PathPoint q = bounds::pathPointOf(p);
  q.aoa_az_rad = frontAz(q.aoa_az_rad);
  return q;
}

/// The detected estimates assigned one-to-one to the pseudo-true paths (distance below the
/// GOSPA cut-off); none where no estimate stands for a pseudo-true path.
std::vector<std::optional<bounds::LocalPath>> assignTo(
    const std::vector<bounds::LocalPath>& pseudo_true, const tracker::ArrayChannelEstimate& e,
    const GospaOptions& o, double gate) {
  std::vector<bounds::LocalPath> est;
  for (const tracker::PathEstimate& p : e.paths)
    if (p.detected) est.push_back(localOf(p));
  std::vector<std::optional<bounds::LocalPath>> out(pseudo_true.size());
  if (est.empty() || pseudo_true.empty()) return out;
  Eigen::MatrixXd d(static_cast<Eigen::Index>(pseudo_true.size()),
                    static_cast<Eigen::Index>(est.size()));
  for (std::size_t i = 0; i < pseudo_true.size(); ++i)
    for (std::size_t j = 0; j < est.size(); ++j)
      d(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          bounds::pathDistance(pointOf(pseudo_true[i]), pointOf(est[j]), o.distance);
  const std::vector<int> a = bounds::optimalAssignment(d.cwiseMin(gate));
  for (std::size_t i = 0; i < pseudo_true.size(); ++i) {
    const int j = a[i];
    if (j >= 0 && d(static_cast<Eigen::Index>(i), j) < gate) {
      // F-MOMP's AoA lies in the front half-plane; put it on the pseudo-true path's side.
      bounds::LocalPath p = est[static_cast<std::size_t>(j)];
      if (std::abs(radio::wrapToPi(pseudo_true[i].aoa_local.az_rad)) > kPi / 2 &&
          std::abs(radio::wrapToPi(p.aoa_local.az_rad)) <= kPi / 2)
        p.aoa_local.az_rad = radio::wrapToPi(kPi - p.aoa_local.az_rad);
      out[i] = p;
    }
  }
  return out;
}

std::string number(double x) {
  if (!std::isfinite(x)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace

MisspecifiedMetrics::MisspecifiedMetrics(const radio::RadioOptions& radio, const radio::BsArray& bs,
                                         const radio::EgoArrayLayout& layout,
                                         const tracker::FMompOptions& fmomp,
                                         const MisspecifiedMetricsOptions& options,
                                         const std::filesystem::path& csv_path)
    : options_(options),
      bs_(bs),
      layout_(layout),
      calc_(radio,
            [&] {
              bounds::MisspecifiedBoundOptions o;
              o.num_paths = fmomp.num_paths;
              o.distance = options.gospa.distance;
              return o;
            }()),
      summary_(options),
      fmomp_(std::make_unique<tracker::FMomp>(fmomp, radio, bs.shape, layout.shape)),
      csv_(csv_path) {
  std::string header =
      "step,computed,crlb_position_m,lb_position_m,mcrb_position_m,model_position_m,"
      "grid_position_m,noise_position_m";
  for (const char* e : kBudgetEstimatorNames)
    header += std::string(",") + e + "_error_m," + e + "_localisation_m";
  for (const char* a : kArrayNames)
    for (const char* f : {"gospa", "gospa_missed", "gospa_false", "lb_delay_ns", "mcrb_delay_ns",
                          "model_delay_ns", "grid_delay_ns", "noise_delay_ns", "measured_delay_ns"})
      header += std::string(",") + f + "_" + a;
  csv_.write(header + "\n");
}

StepMisspecifiedBound MisspecifiedMetrics::add(
    std::int64_t step, const radio::Measurements& measurements, const channel::PathSet& paths,
    const Eigen::Vector2d& center_m, double heading_rad, double clock_error_s,
    const tracker::ChannelTracker& channel, const tracker::ReceiverOutput& r,
    double crlb_position_m) {
  const auto t0 = std::chrono::steady_clock::now();
  ++steps_;
  StepMisspecifiedBound bound;
  std::vector<std::string> row;
  row.push_back(std::to_string(step));
  const bool compute = step % options_.every_steps == 0;
  row.push_back(compute ? "1" : "0");
  // Per array: GOSPA every step; the channel budget on computed steps.
  std::array<std::array<double, 9>, radio::kNumEgoArrays> per_array;
  for (auto& a : per_array) a.fill(kNaN);
  std::array<std::vector<bounds::LocalPath>, radio::kNumEgoArrays> truth;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const std::size_t ai = static_cast<std::size_t>(a);
    const radio::ArrayMeasurements& m = measurements.arrays[ai];
    if (m.num_measurements == 0) continue;
    truth[ai] = bounds::ChannelFisher::localPaths(
        paths[ai], a, heading_rad, m.window_start_rx_s - clock_error_s, bs_, layout_);
    double strongest = 0.0;
    for (const channel::Path& p : paths[ai]) strongest = std::max(strongest, std::norm(p.gain));
    std::vector<bounds::PathPoint> strong, est;
    std::vector<int> strong_index;
    for (std::size_t k = 0; k < paths[ai].size(); ++k)
      if (std::norm(paths[ai][k].gain) >=
          strongest * std::pow(10.0, -options_.strong_path_range_db / 10.0)) {
        strong.push_back(pointOf(truth[ai][k]));
        strong_index.push_back(static_cast<int>(k));
      }
    for (const tracker::PathEstimate& p : channel.estimate(a).paths)
      if (p.detected) est.push_back(pointOf(localOf(p)));
    const GospaResult g = gospa(est, strong, options_.gospa);
    summary_.addGospa(g);
    for (std::size_t i = 0; i < est.size(); ++i) {
      const int j = g.truth_of_estimate[i];
      if (j < 0) continue;
      const bounds::PathPoint& t = strong[static_cast<std::size_t>(j)];
      summary_.addAssignedPair(
          std::abs(est[i].delay_s - t.delay_s) * 1e9,
          std::abs(radToDeg(radio::wrapToPi(est[i].aoa_az_rad - t.aoa_az_rad))),
          std::abs(radToDeg(radio::wrapToPi(est[i].aod_az_rad - t.aod_az_rad))));
    }
    per_array[ai][0] = g.distance;
    per_array[ai][1] = g.num_missed;
    per_array[ai][2] = g.num_false;
  }
  double lb = kNaN, mcrb = kNaN, model = kNaN, grid = kNaN, noise = kNaN;
  std::array<double, kEstimators> est_err, est_loc;
  est_err.fill(kNaN);
  est_loc.fill(kNaN);
  if (compute) {
    const auto c0 = std::chrono::steady_clock::now();
    bound.computed = true;
    bool bounded = false;
    std::array<bounds::ArrayMisspecifiedBound, radio::kNumEgoArrays> ch;
    bounds::AlternativePaths clean_alt, noisy_alt;
    std::array<double, radio::kNumEgoArrays> window{};
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const std::size_t ai = static_cast<std::size_t>(a);
      const radio::ArrayMeasurements& m = measurements.arrays[ai];
      window[ai] = m.window_start_rx_s;
      if (m.num_measurements == 0 || truth[ai].empty()) continue;
      // F-MOMP on the noise-free measurement, from the supports the receiver found this step.
      radio::ArrayMeasurements clean_m = m;
      clean_m.y_whitened = calc_.mean(truth[ai], m, measurements);
      const tracker::ArrayChannelEstimate& raw = channel.tracker(a).estimate();
      std::vector<tracker::PathPrior> priors;
      for (const tracker::PathEstimate& p : raw.paths) priors.push_back({p.support, true});
      tracker::ArrayChannelEstimate clean;
      const tracker::FMompStatus st = fmomp_->estimate(
          clean_m, measurements.sqrt_tx_power, measurements.noise_variance_w, priors, &clean);
      std::vector<std::vector<bounds::LocalPath>> starts;
      if (st == tracker::FMompStatus::kOk) {
        std::vector<bounds::LocalPath> s;
        for (const tracker::PathEstimate& p : clean.paths) s.push_back(localOf(p));
        starts.push_back(std::move(s));
      }
      ch[ai] = calc_.compute(truth[ai], starts, m, measurements);
      if (!ch[ai].valid) continue;
      clean_alt[ai] = assignTo(ch[ai].pseudo_true, clean, options_.gospa, options_.budget_gate);
      noisy_alt[ai] = assignTo(ch[ai].pseudo_true, raw, options_.gospa, options_.budget_gate);
      // The reference path: the LOS, else the strongest true path.
      int ref = -1;
      for (std::size_t k = 0; k < paths[ai].size(); ++k) {
        const bool los = paths[ai][k].order == 0;
        const bool ref_los = ref >= 0 && paths[ai][static_cast<std::size_t>(ref)].order == 0;
        if (ref < 0 || (los && !ref_los) ||
            (los == ref_los &&
             std::abs(paths[ai][k].gain) > std::abs(paths[ai][static_cast<std::size_t>(ref)].gain)))
          ref = static_cast<int>(k);
      }
      int k0 = -1;
      for (std::size_t k = 0; k < ch[ai].truth_index.size(); ++k)
        if (ch[ai].truth_index[k] == ref) k0 = static_cast<int>(k);
      if (k0 < 0) continue;
      const std::size_t k = static_cast<std::size_t>(k0);
      const double theta0 = ch[ai].pseudo_true[k].delay_in_window_s;
      const double theta_bar = truth[ai][static_cast<std::size_t>(ref)].delay_in_window_s;
      bound.lb_delay_s[ai] = ch[ai].lb_sd[k].delay_s;
      bound.mcrb_delay_s[ai] = ch[ai].mcrb_sd[k].delay_s;
      per_array[ai][3] = bound.lb_delay_s[ai] * 1e9;
      per_array[ai][4] = bound.mcrb_delay_s[ai] * 1e9;
      per_array[ai][5] = (theta0 - theta_bar) * 1e9;
      if (clean_alt[ai][k] && noisy_alt[ai][k]) {
        const double c = clean_alt[ai][k]->delay_in_window_s;
        const double y = noisy_alt[ai][k]->delay_in_window_s;
        per_array[ai][6] = (c - theta0) * 1e9;
        per_array[ai][7] = (y - c) * 1e9;
        per_array[ai][8] = (y - theta_bar) * 1e9;
        const double az0 = frontAz(ch[ai].pseudo_true[k].aoa_local.az_rad);
        const double az_bar = frontAz(truth[ai][static_cast<std::size_t>(ref)].aoa_local.az_rad);
        const double az_c = frontAz(clean_alt[ai][k]->aoa_local.az_rad);
        const double az_y = frontAz(noisy_alt[ai][k]->aoa_local.az_rad);
        summary_.addChannelBudget(MisspecifiedChannelBudget{
            per_array[ai][3], per_array[ai][4], per_array[ai][5], per_array[ai][6],
            per_array[ai][7], per_array[ai][8], radToDeg(ch[ai].lb_sd[k].aoa_az_rad),
            radToDeg(az0 - az_bar), radToDeg(az_c - az0), radToDeg(az_y - az_c),
            radToDeg(az_y - az_bar)});
      }
    }
    const bounds::PoseMisspecifiedBound pose = bounds::poseMisspecifiedBound(
        ch, window, paths, center_m, heading_rad, clock_error_s, bs_, layout_);
    // The budget's stages through the same fit on the same paths: those that both F-MOMP runs
    // observed (a stage on other paths would differ by the path set, not by the stage).
    bounds::AlternativePaths model_alt;
    for (std::size_t a = 0; a < radio::kNumEgoArrays; ++a) {
      model_alt[a].resize(ch[a].pseudo_true.size());
      for (std::size_t k = 0; k < ch[a].pseudo_true.size(); ++k) {
        if (k < clean_alt[a].size() && k < noisy_alt[a].size() && clean_alt[a][k] &&
            noisy_alt[a][k]) {
          model_alt[a][k] = ch[a].pseudo_true[k];
        } else {
          if (k < clean_alt[a].size()) clean_alt[a][k].reset();
          if (k < noisy_alt[a].size()) noisy_alt[a][k].reset();
        }
      }
    }
    const auto mapped = [&](const bounds::AlternativePaths& alt) {
      return bounds::mappedPose(ch, alt, window, paths, center_m, heading_rad, clock_error_s, bs_,
                                layout_);
    };
    const std::optional<Eigen::Vector4d> p_model = mapped(model_alt);
    const std::optional<Eigen::Vector4d> p_clean = mapped(clean_alt);
    const std::optional<Eigen::Vector4d> p_noisy = mapped(noisy_alt);
    if (pose.valid && p_model && p_clean && p_noisy) {
      lb = pose.lb_position_m;
      mcrb = pose.mcrb_position_m;
      model = (p_model->head<2>() - center_m).norm();
      grid = (p_clean->head<2>() - p_model->head<2>()).norm();
      noise = (p_noisy->head<2>() - p_clean->head<2>()).norm();
      const std::array<std::pair<bool, Eigen::Vector2d>, kEstimators> e{
          {{r.wls_ok, r.wls_m},
           {r.ekf_valid, r.ekf_m},
           {r.ukf_valid, r.ukf_m},
           {r.vpchat_valid, r.vpchat_m},
           {r.fused_valid, r.fused_m}}};
      for (int i = 0; i < kEstimators; ++i) {
        if (!e[static_cast<std::size_t>(i)].first) continue;
        est_err[static_cast<std::size_t>(i)] =
            (e[static_cast<std::size_t>(i)].second - center_m).norm();
        est_loc[static_cast<std::size_t>(i)] =
            (e[static_cast<std::size_t>(i)].second - p_noisy->head<2>()).norm();
      }
      summary_.addBudget(MisspecifiedStepBudget{lb, mcrb, crlb_position_m, pose.bias_position_m,
                                                model, grid, noise, est_err, est_loc});
      bound.lb_position_m = lb;
      bound.mcrb_position_m = mcrb;
      bounded = true;
    }
    summary_.addComputedStep(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count(),
        bounded);
  }
  for (double x : {crlb_position_m, lb, mcrb, model, grid, noise}) row.push_back(number(x));
  for (int i = 0; i < kEstimators; ++i) {
    row.push_back(number(est_err[static_cast<std::size_t>(i)]));
    row.push_back(number(est_loc[static_cast<std::size_t>(i)]));
  }
  for (const auto& a : per_array)
    for (double x : a) row.push_back(number(x));
  std::string line;
  for (std::size_t i = 0; i < row.size(); ++i) line += (i ? "," : "") + row[i];
  csv_.write(line + "\n");
  ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return bound;
}

}  // namespace canyon::cosim
