#pragma once

#include <array>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/CrlbTypes.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"

// The bounds of one step (truth side, records only): ChannelFisher on each measured array with
// the step's true paths, then the pose bound over the four arrays (PoseFisher.h).
namespace canyon::bounds {

class StepBoundCalculator {
 public:
  StepBoundCalculator(const radio::RadioOptions& radio, const radio::BsArray& bs,
                      const radio::EgoArrayLayout& layout,
                      const ChannelFisherOptions& options = {});

  /// `measurements` of the step (beams, whitening, windows), its true paths, the true pose and
  /// the receiver's true clock error (it places the paths in each window). The arrays run on
  /// `num_threads` (>= 1) OpenMP threads; the result does not depend on it. Not re-entrant.
  StepBound compute(const radio::Measurements& measurements, const channel::PathSet& paths,
                    const Eigen::Vector2d& center_m, double heading_rad, double clock_error_s,
                    int num_threads = 1) const;

  /// The per-array information of the last compute() (for inspection and tests).
  const std::array<ArrayChannelFisher, radio::kNumEgoArrays>& lastChannels() const {
    return channels_;
  }

 private:
  ChannelFisher fisher_;
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
  mutable std::array<ArrayChannelFisher, radio::kNumEgoArrays> channels_;
  mutable std::array<ChannelFisher::Workspace, radio::kNumEgoArrays> workspaces_;
};

}  // namespace canyon::bounds
