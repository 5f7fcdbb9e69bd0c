#include "tracker/nets/ChatTracker.h"

#include <ATen/Parallel.h>

#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace canyon::tracker::nets {
namespace {

ChatInputsOptions inputsOptions(const std::optional<OrientationNet>& vo,
                                const std::optional<PositionNet>& vp,
                                const LocalizationGeometry& geometry) {
  ChatInputsOptions o;
  o.ego = geometry.ego;
  o.bs = geometry.bs;
  if (vo) {
    o.history_length = vo->options().chansta.history_length;
    o.num_paths = vo->options().chansta.num_paths;
  } else if (vp) {
    o.history_length = vp->options().chansta.history_length;
    o.num_paths = vp->options().chansta.num_paths;
  }
  if (vo && vp) {
    const ChanStaOptions& a = vo->options().chansta;
    const ChanStaOptions& b = vp->options().chansta;
    if (a.history_length != b.history_length || a.num_paths != b.num_paths)
      throw std::invalid_argument(
          "ChatTracker: VO-ChAT takes Gamma x N_est = " + std::to_string(a.history_length) + " x " +
          std::to_string(a.num_paths) + ", VP-ChAT " + std::to_string(b.history_length) + " x " +
          std::to_string(b.num_paths) + "; both must be equal");
  }
  return o;
}

}  // namespace

ChatTracker::ChatTracker(std::optional<OrientationNet> vochat, std::optional<PositionNet> vpchat,
                         const LocalizationGeometry& geometry)
    : vochat_(std::move(vochat)),
      vpchat_(std::move(vpchat)),
      inputs_(inputsOptions(vochat_, vpchat_, geometry)) {}

ChatTracker ChatTracker::fromFiles(const std::string& vochat_model, const std::string& vpchat_model,
                                   const LocalizationGeometry& geometry) {
  std::optional<OrientationNet> vo;
  std::optional<PositionNet> vp;
  if (!vochat_model.empty()) vo = OrientationNet::load(vochat_model);
  if (!vpchat_model.empty()) vp = PositionNet::load(vpchat_model);
  return ChatTracker(std::move(vo), std::move(vp), geometry);
}

void ChatTracker::beginStep(const std::vector<ArrayChannelEstimate>& estimates,
                            int selected_array) {
  beginStep(chatStepFromEstimates(estimates, selected_array));
}

void ChatTracker::beginStep(ChatStep step) {
  step.heading_rad = std::numeric_limits<double>::quiet_NaN();
  step.fix_m.reset();
  step.clock_error_s = std::numeric_limits<double>::quiet_NaN();
  step.position_m.reset();
  inputs_.push(std::move(step));
  heading_done_ = false;
  position_done_ = false;
}

std::optional<double> ChatTracker::predictHeading(double prior_heading_rad) {
  assert(inputs_.size() > 0 && !heading_done_ && "beginStep() once, then predictHeading() once");
  heading_done_ = true;
  std::optional<double> heading;
  if (vochat_ && inputs_.full()) {
    const std::optional<ChannelWindow> w = inputs_.orientationWindow();
    const std::optional<Eigen::VectorXd> history = inputs_.headingHistory();
    if (w && history) heading = vochat_->predict(*w, *history);
  }
  inputs_.latest().heading_rad = heading.value_or(prior_heading_rad);
  return heading;
}

double ChatTracker::currentHeading() const {
  if (inputs_.size() == 0 || !heading_done_) return std::numeric_limits<double>::quiet_NaN();
  return inputs_.latest().heading_rad;
}

std::optional<double> ChatTracker::lastHeading() const {
  for (int i = inputs_.size() - 1; i >= 0; --i) {
    if (i == inputs_.size() - 1 && !heading_done_) continue;
    if (std::isfinite(inputs_.at(i).heading_rad)) return inputs_.at(i).heading_rad;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> ChatTracker::correctPosition(
    const std::optional<Eigen::Vector2d>& fix_m, double clock_error_s) {
  assert(inputs_.size() > 0 && !position_done_ && "beginStep() once, then correctPosition() once");
  position_done_ = true;
  ChatStep& now = inputs_.latest();
  const bool has_fix = fix_m && fix_m->allFinite();
  if (has_fix) {
    now.fix_m = *fix_m;
    now.clock_error_s = clock_error_s;
  }
  // The fix gate (ChatInputsOptions::vp_fix_gate_m): an outlier fix is treated as missing; after
  // kGateLockoutSteps rejections in a row the track re-anchors on the fixes.
  bool use_fix = has_fix;
  if (has_fix && inputs_.fixOutsideGate()) {
    if (++gated_streak_ <= kGateLockoutSteps) {
      use_fix = false;
    } else {
      inputs_.clearPositionEntries();
      gated_streak_ = 0;
    }
  } else if (has_fix) {
    gated_streak_ = 0;
  }
  std::optional<Eigen::Vector2d> corrected;
  if (vpchat_ && use_fix && inputs_.full()) {
    const std::optional<ChannelWindow> w = inputs_.positionWindow();
    const std::optional<Eigen::MatrixXd> r = inputs_.positionSequence();
    if (w && r) corrected = Eigen::Vector2d(*fix_m + vpchat_->predictCorrection(*w, *r));
  }
  // Divergence monitor (kDivergedCorrection_m): the step's entry becomes the fix and the
  // earlier entries are dropped, so the sequence refills from the fixes.
  if (corrected) {
    if ((*corrected - *fix_m).norm() <= kDivergedCorrection_m) {
      diverged_streak_ = 0;
    } else if (++diverged_streak_ >= kGateLockoutSteps) {
      inputs_.clearPositionEntries();
      diverged_streak_ = 0;
      corrected.reset();
    }
  }
  if (corrected) {
    now.position_m = *corrected;
  } else if (use_fix) {
    now.position_m = *fix_m;
  } else {
    // No (usable) fix: constant-velocity extrapolation of the previous two entries.
    now.position_m = inputs_.extrapolatedPosition();
  }
  return corrected;
}

void setNetThreads(int threads) {
  assert(threads >= 1);
  at::set_num_threads(threads);
}

int netThreads() {
  return at::get_num_threads();
}

}  // namespace canyon::tracker::nets
