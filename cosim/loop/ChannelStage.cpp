#include "cosim/loop/ChannelStage.h"

#include <chrono>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "channel/sources/PathCsv.h"
#include "cosim/loop/ThreadCount.h"
#include "tracker/common/Stopwatch.h"

namespace canyon::cosim {
ChannelStage::ChannelStage(const CosimConfig& config, std::unique_ptr<channel::PathSource> source,
                           const radio::BsArray& bs, const channel::Scene*)
    : source_(std::move(source)),
      synthesizer_(config.radio, bs, config.ego_arrays),
      threads_(resolveThreadCount(config.run.threads)) {
  // Until the receiver says otherwise: initial access (no prior), coarse synchronisation.
  const radio::RadioOptions& r = config.radio;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    plans_[a] =
        radio::BeamPlan::initialAccess(r.num_measurements_acquisition, r.num_streams, bs.shape,
                                       config.ego_arrays.shape, config.bs_sector.beamOptions());
    windows_[a] = radio::ReceiveWindow::acquisition();
  }
}

void ChannelStage::setReceiverRequest(
    std::array<radio::BeamPlan, radio::kNumEgoArrays> plans,
    const std::array<radio::ReceiveWindow, radio::kNumEgoArrays>& windows) {
  plans_ = std::move(plans);
  windows_ = windows;
}

const ChannelStepStats& ChannelStage::step(const channel::TrafficSnapshot& snapshot) {
  auto t0 = std::chrono::steady_clock::now();
  source_->paths(snapshot, &paths_);
  stats_.raytrace_ms = tracker::msSince(t0);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    stats_.num_paths[a] = static_cast<int>(paths_[a].size());
    stats_.los[a] = false;
    for (const channel::Path& p : paths_[a]) stats_.los[a] = stats_.los[a] || p.order == 0;
  }
  t0 = std::chrono::steady_clock::now();
  radio::SynthesisStep s;
  s.step = snapshot.step;
  s.time_s = snapshot.time_s;
  s.heading_rad = snapshot.ego.heading_rad;
  if (!synthesizer_.synthesize(paths_, plans_, windows_, s, &measurements_, &diagnostics_,
                               threads_))
    throw std::logic_error("measurement synthesis rejected the receiver's beam plans");
  stats_.radio_ms = tracker::msSince(t0);
  return stats_;
}

ChannelRecorder::ChannelRecorder(const std::filesystem::path& dir, const channel::Scene* scene,
                                 double tx_power_dbm)
    : scene_(scene),
      tx_power_dbm_(tx_power_dbm),
      paths_(dir / "paths.csv"),
      radio_(dir / "radio.csv") {
  paths_.print("step,%s\n", channel::pathsCsvHeader());
  radio_.write(
      "step,array,num_paths,los,window_offset_s,first_arrival_in_window_s,paths_outside_window,"
      "strongest_path_snr_db,strongest_path_beamformed_snr_db,measured_snr_db,acq_search,"
      "acq_detected,acq_timing_error_s,acq_late_lock\n");
}

void ChannelRecorder::close() {
  paths_.close();
  radio_.close();
}

void ChannelRecorder::write(int step, const ChannelStage& stage) {
  // The step's rows as the trace command prints them, with the step in front.
  std::ostringstream csv;
  channel::writePathsCsv(csv, stage.truePaths(), scene_, tx_power_dbm_);
  std::istringstream lines(csv.str());
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) paths_.print("%d,%s\n", step, line.c_str());
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const radio::ArrayDiagnostics& d = stage.diagnostics().arrays[a];
    bool los = false;
    for (const channel::Path& p : stage.truePaths()[a]) los = los || p.order == 0;
    radio_.print("%d,%d,%d,%d,%.12e,%.12e,%d,%.4f,%.4f,%.4f,%d,%d,%.6e,%d\n", step, a, d.num_paths,
                 los ? 1 : 0, d.window_offset_s, d.first_arrival_in_window_s,
                 d.paths_outside_window, d.strongest_path_snr_db,
                 d.strongest_path_beamformed_snr_db, d.measured_snr_db,
                 d.acquisition_searched ? 1 : 0, d.acquisition_detected ? 1 : 0,
                 d.acquisition_timing_error_s, d.acquisition_late_lock ? 1 : 0);
  }
  paths_.flush();
  radio_.flush();
}

}  // namespace canyon::cosim
