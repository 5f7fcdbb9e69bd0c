#include "tracker/nets/ChatInputs.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "tracker/common/OptionCheck.h"

namespace canyon::tracker::nets {
namespace {

bool rowDetected(const ChatStep& s, int array, int row) {
  const ZMatrix& z = s.z[static_cast<std::size_t>(array)];
  const std::vector<std::uint8_t>& d = s.detected[static_cast<std::size_t>(array)];
  if (row >= z.rows() || row >= static_cast<int>(d.size()) || d[static_cast<std::size_t>(row)] == 0)
    return false;
  return z.row(row).allFinite();
}

}  // namespace

bool ChatInputsOptions::IsValid(std::string* why) const {
  if (history_length < 2 || history_length > 64)
    return detail::failOption(why, "ChatInputsOptions", "history_length", history_length,
                              "in [2, 64]");
  if (num_paths < 1 || num_paths > 64)
    return detail::failOption(why, "ChatInputsOptions", "num_paths", num_paths, "in [1, 64]");
  if (!(vp_fix_gate_m > 0.0))
    return detail::failOption(why, "ChatInputsOptions", "vp_fix_gate_m", vp_fix_gate_m,
                              "> 0 (m; infinity: off)");
  return true;
}

ChatInputs::ChatInputs(const ChatInputsOptions& options) : options_(options) {
  detail::requireValid(options, "ChatInputs");
}

void ChatInputs::push(ChatStep step) {
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    if (step.z[static_cast<std::size_t>(a)].rows() > options_.num_paths)
      throw std::invalid_argument(
          "ChatInputs: array " + std::to_string(a) + " has a Z of " +
          std::to_string(step.z[static_cast<std::size_t>(a)].rows()) +
          " paths, the nets take N_est = " + std::to_string(options_.num_paths));
  }
  if (step.selected_array < -1 || step.selected_array >= radio::kNumEgoArrays)
    throw std::invalid_argument("ChatInputs: selected array " +
                                std::to_string(step.selected_array) + ", allowed -1 .. " +
                                std::to_string(radio::kNumEgoArrays - 1));
  steps_.push_back(std::move(step));
  while (size() > options_.history_length) steps_.pop_front();
}

ChatStep& ChatInputs::latest() {
  assert(!steps_.empty());
  return steps_.back();
}

const ChatStep& ChatInputs::latest() const {
  assert(!steps_.empty());
  return steps_.back();
}

std::optional<ChannelWindow> ChatInputs::vehicleFrameWindow() const {
  if (!full()) return std::nullopt;
  const int array = latest().selected_array;
  if (array < 0) return std::nullopt;
  const int g = options_.history_length, n = options_.num_paths;
  const double yaw = options_.ego.arrays[static_cast<std::size_t>(array)].boresight_yaw_vehicle_rad;
  ChannelWindow w;
  w.z = Eigen::MatrixXd::Zero(g * n, kZColumns);
  w.valid = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>::Zero(g, n);
  for (int t = 0; t < g; ++t) {
    const ChatStep& s = at(t);
    const ZMatrix& z = s.z[static_cast<std::size_t>(array)];
    for (int l = 0; l < n; ++l) {
      if (!rowDetected(s, array, l)) continue;
      w.valid(t, l) = 1;
      w.z.row(t * n + l) = z.row(l);
      w.z(t * n + l, kZAoaAz) += yaw;  // local -> vehicle frame (known mounting yaw)
    }
  }
  // The net reads the newest step's representation (R'[-1]): it must hold a path.
  if (w.valid.row(g - 1).cast<int>().sum() == 0) return std::nullopt;
  return w;
}

std::optional<ChannelWindow> ChatInputs::orientationWindow() const {
  std::optional<ChannelWindow> w = vehicleFrameWindow();
  if (!w) return w;
  const int g = options_.history_length, n = options_.num_paths;
  for (int t = 0; t < g; ++t) {
    for (int l = 0; l < n; ++l) {
      if (w->valid(t, l) == 0) continue;
      const int r = t * n + l;
      // The heading the path implies if it were LOS: global AoD az + pi - vehicle-frame AoA az.
      const double aod_global = w->z(r, kZAodAz) + options_.bs.boresight_az_world_rad;
      const double implied = std::remainder(aod_global + kPi - w->z(r, kZAoaAz), 2.0 * kPi);
      w->z(r, kZAoaAz) = kImpliedHeadingScale_rad * std::tanh(implied / kImpliedHeadingScale_rad);
    }
  }
  return w;
}

std::optional<Eigen::VectorXd> ChatInputs::headingHistory() const {
  if (!full()) return std::nullopt;
  const int g = options_.history_length;
  Eigen::VectorXd h(g - 1);
  for (int t = 0; t < g - 1; ++t) {
    h[t] = at(t).heading_rad;
    if (!std::isfinite(h[t])) return std::nullopt;
  }
  return h;
}

std::optional<ChannelWindow> ChatInputs::positionWindow() const {
  std::optional<ChannelWindow> w = vehicleFrameWindow();
  if (!w) return std::nullopt;
  const int g = options_.history_length, n = options_.num_paths;
  // Clock estimate per step: its own, else the nearest later one (see the header).
  std::vector<double> clock(static_cast<std::size_t>(g), std::numeric_limits<double>::quiet_NaN());
  for (int t = g - 1; t >= 0; --t) {
    const double own = at(t).clock_error_s;
    clock[static_cast<std::size_t>(t)] =
        std::isfinite(own) ? own : (t + 1 < g ? clock[static_cast<std::size_t>(t) + 1] : own);
  }
  // Steps after the newest clock estimate borrow the last earlier one (forward fill).
  for (int t = 1; t < g; ++t) {
    if (!std::isfinite(clock[static_cast<std::size_t>(t)]))
      clock[static_cast<std::size_t>(t)] = clock[static_cast<std::size_t>(t) - 1];
  }
  for (int t = 0; t < g; ++t) {
    const double heading = at(t).heading_rad;
    const double e = clock[static_cast<std::size_t>(t)];
    if (!std::isfinite(heading) || !std::isfinite(e)) return std::nullopt;
    for (int l = 0; l < n; ++l) {
      if (w->valid(t, l) == 0) continue;
      w->z(t * n + l, kZAoaAz) += heading;  // vehicle frame -> global (Sec. III-C)
      w->z(t * n + l, kZDelay) -= e;        // t-hat = t-underbar + t_off, t_off = -e
    }
  }
  return w;
}

std::optional<Eigen::Vector2d> ChatInputs::extrapolatedPosition() const {
  const int n = size();
  const std::optional<Eigen::Vector2d> p1 = n >= 2 ? at(n - 2).position_m : std::nullopt;
  const std::optional<Eigen::Vector2d> p0 = n >= 3 ? at(n - 3).position_m : std::nullopt;
  if (p1 && p0) return Eigen::Vector2d(2.0 * *p1 - *p0);
  return p1;
}

bool ChatInputs::fixOutsideGate() const {
  if (steps_.empty() || !latest().fix_m) return false;
  const std::optional<Eigen::Vector2d> r = extrapolatedPosition();
  return r && (*latest().fix_m - *r).norm() > options_.vp_fix_gate_m;
}

void ChatInputs::clearPositionEntries() {
  for (std::size_t i = 0; i + 1 < steps_.size(); ++i) steps_[i].position_m.reset();
}

std::optional<Eigen::MatrixXd> ChatInputs::positionSequence() const {
  if (!full() || !latest().fix_m || fixOutsideGate()) return std::nullopt;
  const int g = options_.history_length;
  Eigen::MatrixXd r(g, 2);
  for (int t = 0; t < g - 1; ++t) {
    const std::optional<Eigen::Vector2d>& p = at(t).position_m;
    if (!p || !p->allFinite()) return std::nullopt;
    r.row(t) = p->transpose();
  }
  const Eigen::Vector2d& fix = *latest().fix_m;
  if (!fix.allFinite()) return std::nullopt;
  r.row(g - 1) = fix.transpose();
  // Relative to the current fix (see the header): the last row becomes 0.
  r.rowwise() -= fix.transpose();
  return r;
}

std::vector<LocalizationPath> localizationPathsFromZ(const ZMatrix& z,
                                                     const std::vector<std::uint8_t>& detected,
                                                     int array) {
  std::vector<LocalizationPath> out;
  for (Eigen::Index l = 0; l < z.rows(); ++l) {
    if (l >= static_cast<Eigen::Index>(detected.size()) ||
        detected[static_cast<std::size_t>(l)] == 0)
      continue;
    const double gain_abs = z(l, kZGainAbs);
    if (!(gain_abs > 0.0)) continue;
    LocalizationPath p;
    p.gain_abs = gain_abs;
    p.delay_rx_s = z(l, kZDelay);
    p.aoa_array_local = {z(l, kZAoaAz), z(l, kZAoaEl)};
    p.aod_bs_local = {z(l, kZAodAz), z(l, kZAodEl)};
    p.array = array;
    out.push_back(p);
  }
  return out;
}

std::vector<LocalizationPath> localizationPathsFromStep(const ChatStep& step) {
  std::vector<LocalizationPath> out;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const std::vector<LocalizationPath> one = localizationPathsFromZ(
        step.z[static_cast<std::size_t>(a)], step.detected[static_cast<std::size_t>(a)], a);
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

ChatStep chatStepFromEstimates(const std::vector<ArrayChannelEstimate>& estimates,
                               int selected_array) {
  assert(static_cast<int>(estimates.size()) <= radio::kNumEgoArrays);
  ChatStep s;
  s.selected_array = selected_array;
  for (std::size_t a = 0; a < estimates.size(); ++a) {
    const ArrayChannelEstimate& e = estimates[a];
    s.z[a] = e.z;
    // As localizationPathsFromEstimate(): no usable paths unless the array was estimated.
    const bool estimated = e.status == FMompStatus::kOk || e.status == FMompStatus::kNoPathDetected;
    s.detected[a].assign(static_cast<std::size_t>(e.z.rows()), 0);
    for (std::size_t l = 0; l < e.paths.size() && l < s.detected[a].size(); ++l)
      s.detected[a][l] = estimated && e.paths[l].detected ? 1 : 0;
  }
  return s;
}

void appendWindow(const ChannelWindow& window, std::vector<float>* channels,
                  std::vector<std::uint8_t>* path_valid) {
  for (Eigen::Index r = 0; r < window.z.rows(); ++r)
    for (Eigen::Index c = 0; c < window.z.cols(); ++c)
      channels->push_back(static_cast<float>(window.z(r, c)));
  const Eigen::Index g = window.valid.rows(), n = window.valid.cols();
  for (Eigen::Index t = 0; t < g; ++t)
    for (Eigen::Index l = 0; l < n; ++l) path_valid->push_back(window.valid(t, l));
}

}  // namespace canyon::tracker::nets
