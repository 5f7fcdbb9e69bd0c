#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "tracker/common/RoadPrior.h"
#include "tracker/filters/Ukf.h"
#include "tracker/fmomp/ArrayTracker.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/pipeline/ReceiverPipeline.h"

// The receiver as the closed loop sees it: each step it gets the step's measurements, the
// odometry and the static facts it was built with, and returns its estimates and the beams and
// windows it wants next. Our F-MOMP + pipeline (cosim/loop/ReceiverLoop) is one implementation,
// a Python class another (python/). This header includes channel/radio/ and tracker/ headers
// only, so no truth type (paths, scene, traffic, the ego's pose) is reachable from it
// (tests/check_receiver_includes.cmake).
namespace canyon::cosim {

/// Base stations a receiver hears. One until several BSs exist (issue 28): the per-BS
/// containers below then grow, the interface does not change shape.
inline constexpr int kMaxBaseStations = 1;

/// What a receiver may know before the run: the map's and the hardware's facts.
struct ReceiverFacts {
  std::array<radio::BsArray, kMaxBaseStations> base_stations;  ///< position, facing, URA
  int num_base_stations = 1;
  radio::EgoArrayLayout ego_arrays;  ///< the four roof arrays in the vehicle frame
  /// The front end's parameters (M, N_s, Q, N_d, T_s, sigma^2, ...); the noise seed is not
  /// part of it (zero).
  radio::RadioOptions radio;
  double dt_s = 0.01;  ///< step length, s
  /// The map's road direction at a position (the route lane's tangent, tracker/common/
  /// RoadPrior.h): query it at the receiver's own estimates, never at the true position.
  tracker::RoadHeadingAt road_heading_at;
  Eigen::Vector2d road_start_m = Eigen::Vector2d::Zero();  ///< the route's start, world m
  double road_direction_rad = 0.0;  ///< road_heading_at(road_start_m), CCW from +x
  std::string orientation_mode;     ///< tracker.orientation
};

/// One step's input.
struct ReceiverStepInput {
  std::int64_t step = 0;
  double time_s = 0.0;
  /// Per BS: the measurements of the beams and windows requested at the previous step.
  std::array<const radio::Measurements*, kMaxBaseStations> measurements{};
  int serving_bs = 0;          ///< the BS the receiver is served by (always 0 for now)
  tracker::Odometry odometry;  ///< onboard sensors (empty at the first step or when off)
  /// tracker.orientation: estimated (no value), none, or the evaluation mode
  /// true_for_evaluation, whose heading is the truth (an evaluation aid, labelled as such).
  tracker::OrientationInput orientation;
};

/// What a receiver returns per step; any subset may be absent.
struct ReceiverEstimates {
  /// Per array: the channel paths (Z and detected rows), null for none. Owned by the receiver,
  /// valid until its next step().
  std::array<const tracker::ArrayChannelEstimate*, radio::kNumEgoArrays> channels{};
  /// The pose estimates by estimator (WLS, EKF, UKF, VP-ChAT, fused, VO-ChAT heading), each
  /// with its valid flag; null: no pose at all. Owned by the receiver like `channels`.
  const tracker::ReceiverOutput* pose = nullptr;
};

/// The beams and receive windows for the next step, per BS.
struct ReceiverRequest {
  std::array<std::array<radio::BeamPlan, radio::kNumEgoArrays>, kMaxBaseStations> beam_plans;
  std::array<std::array<radio::ReceiveWindow, radio::kNumEgoArrays>, kMaxBaseStations> windows;
};

/// A named stage of a receiver's step and its wall time, ms (summary.json timing_ms_per_step).
struct ReceiverStageTime {
  const char* name;
  double ms;
};

class Receiver {
 public:
  virtual ~Receiver() = default;

  /// A name for messages and the side-by-side summary.
  virtual std::string name() const = 0;
  /// One step. May throw: the loop stops with an error naming the receiver and the step.
  virtual ReceiverEstimates step(const ReceiverStepInput& input) = 0;
  /// The request for the next step; called once before the first step and after each step.
  virtual ReceiverRequest nextRequest() = 0;
  /// Track losses and reacquisitions so far (summary.json track); zeros when it has none.
  virtual tracker::ArrayTrackerCounters counters() const { return {}; }
  /// The stages of the last step; empty: the loop times step() as one stage, "receiver".
  virtual std::span<const ReceiverStageTime> lastStageTimes() const { return {}; }
};

}  // namespace canyon::cosim
