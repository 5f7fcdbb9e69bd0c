#pragma once

#include <array>
#include <optional>

#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/ReceiveWindow.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/receiver/Receiver.h"
#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/pipeline/ReceiverPipeline.h"

// The receiver's half of a step, fed with measurements only: F-MOMP on the four arrays
// (tracker::ChannelTracker), then the receiver pipeline after it (tracker::ReceiverPipeline:
// orientation -> WLS -> EKF -> VP-ChAT -> UKF). It returns the beams and windows it wants for
// the next step. With tracker.orientation = estimated the AoAs are compensated with VO-ChAT's
// heading (the orientation argument then carries no value); the evaluation modes pass no
// compensation or, clearly labelled, the true heading. VO-ChAT and VP-ChAT run whenever their
// models are configured, so their errors are measured in every mode. One implementation of the
// loop's Receiver interface (cosim/receiver/Receiver.h).
namespace canyon::cosim {

/// The channel tracker's options for `config` (back-lobe resolution only where the ego elements
/// have a back lobe: not for raytrace.ego_pattern = 3gpp38901_on_body).
tracker::ChannelTrackerOptions channelTrackerOptions(const CosimConfig& config);

/// The receiver pipeline's options for `config` (the odometry's data-sheet noise for the UKF).
tracker::ReceiverPipelineOptions receiverPipelineOptions(const CosimConfig& config);

/// The configured nets (tracker.vochat_model, tracker.vpchat_model), or none when neither is
/// set. Throws ConfigError naming the keys on a missing, damaged or mismatched model file.
std::optional<tracker::nets::ChatTracker> loadChatTracker(const CosimConfig& config,
                                                          const radio::BsArray& bs);

/// The static facts of `config` a receiver may know (the noise seed left out).
ReceiverFacts receiverFacts(const CosimConfig& config, const radio::BsArray& bs);

class ReceiverLoop final : public Receiver {
 public:
  ReceiverLoop(const CosimConfig& config, const radio::BsArray& bs);
  ReceiverLoop(const ReceiverLoop&) = delete;  // the pipeline points into chat_
  ReceiverLoop& operator=(const ReceiverLoop&) = delete;

  /// One step on `measurements`; `orientation` as chosen by tracker.orientation; `odometry`
  /// the onboard sensors (UKF baseline only).
  const tracker::ReceiverOutput& step(const radio::Measurements& measurements, double time_s,
                                      const tracker::OrientationInput& orientation,
                                      const tracker::Odometry& odometry = {});
  /// step() in its two halves: F-MOMP on the arrays (after it the next beams and windows are
  /// known), then the pipeline on its estimates.
  void trackChannels(const radio::Measurements& measurements);
  const tracker::ReceiverOutput& locate(double time_s, const tracker::OrientationInput& orientation,
                                        const tracker::Odometry& odometry = {});
  /// F-MOMP's time of the last step, ms.
  double fmompMs() const { return fmomp_ms_; }

  // Receiver: the step on input.measurements[0]; stages fmomp, localization (and nets).
  std::string name() const override { return "canyon"; }
  ReceiverEstimates step(const ReceiverStepInput& input) override;
  ReceiverRequest nextRequest() override;
  tracker::ArrayTrackerCounters counters() const override { return channel_.counters(); }
  std::span<const ReceiverStageTime> lastStageTimes() const override {
    return {stage_times_.data(), chat_ ? 3u : 2u};
  }

  std::array<radio::BeamPlan, radio::kNumEgoArrays> nextBeamPlans() const {
    return channel_.nextBeamPlans();
  }
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> nextReceiveWindows() const {
    return channel_.nextReceiveWindows();
  }
  const tracker::ChannelTracker& channelTracker() const { return channel_; }

 private:
  tracker::ChannelTracker channel_;
  std::optional<tracker::nets::ChatTracker> chat_;  ///< absent without any model
  tracker::ReceiverPipeline pipeline_;              ///< runs chat_
  /// The pipeline's last fused pose, for the channel tracker's next step.
  std::optional<tracker::VehiclePoseEstimate> last_pose_;
  double fmomp_ms_ = 0.0;
  std::array<ReceiverStageTime, 3> stage_times_{
      {{"fmomp", 0.0}, {"localization", 0.0}, {"nets", 0.0}}};
};

}  // namespace canyon::cosim
