#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <vector>

#include "channel/PathSource.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/raytrace/Scene.h"
#include "channel/synthesis/MeasurementDiagnostics.h"
#include "channel/synthesis/MeasurementSynthesizer.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/records/OutputFile.h"

// The truth-to-measurement half of a step: the true paths of the step from a PathSource (the ray
// tracer, or a recorded trajectory) and the measurements of the beams and windows the receiver
// asked for. The receiver's side (the tracker) only ever gets `measurements()`.
namespace canyon::cosim {

struct ChannelStepStats {
  std::array<int, radio::kNumEgoArrays> num_paths{};
  std::array<bool, radio::kNumEgoArrays> los{};  ///< a LOS path reaches the array
  double raytrace_ms = 0.0;
  double radio_ms = 0.0;
};

class ChannelStage {
 public:
  /// `scene` (may be null) only labels interactions in the records.
  ChannelStage(const CosimConfig& config, std::unique_ptr<channel::PathSource> source,
               const radio::BsArray& bs, const channel::Scene* scene);

  /// The receiver's request for the next step (beams and windows per array). By value: the
  /// plans (about 1 MB per array) are moved in, not copied.
  void setReceiverRequest(std::array<radio::BeamPlan, radio::kNumEgoArrays> plans,
                          const std::array<radio::ReceiveWindow, radio::kNumEgoArrays>& windows);

  /// Traces (or reads) the step's paths and synthesises its measurements.
  const ChannelStepStats& step(const channel::TrafficSnapshot& snapshot);

  const radio::Measurements& measurements() const { return measurements_; }
  /// Truth, for records and metrics only.
  const channel::PathSet& truePaths() const { return paths_; }
  const radio::MeasurementDiagnostics& diagnostics() const { return diagnostics_; }
  const radio::MeasurementSynthesizer& synthesizer() const { return synthesizer_; }

 private:
  std::unique_ptr<channel::PathSource> source_;
  radio::MeasurementSynthesizer synthesizer_;
  int threads_ = 1;  ///< threads of the synthesis across the arrays
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans_;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows_;
  channel::PathSet paths_;
  radio::Measurements measurements_;
  radio::MeasurementDiagnostics diagnostics_;
  ChannelStepStats stats_;
};

/// paths.csv and radio.csv of a run, one block of rows per step.
class ChannelRecorder {
 public:
  ChannelRecorder(const std::filesystem::path& dir, const channel::Scene* scene,
                  double tx_power_dbm);
  /// Writes (and flushes) the step's rows; throws WriteError on a failure.
  void write(int step, const ChannelStage& stage);
  void close();

 private:
  const channel::Scene* scene_;
  double tx_power_dbm_;
  OutputFile paths_;
  OutputFile radio_;
};

}  // namespace canyon::cosim
