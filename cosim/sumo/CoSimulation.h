#pragma once

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cosim/config/CosimConfig.h"
#include "cosim/sumo/CrossTraffic.h"
#include "cosim/sumo/NetFile.h"
#include "cosim/sumo/TrafficBackend.h"
#include "driver_model/LanePolyline.h"
#include "driver_model/LookaheadDriver.h"

// The step loop's traffic half: SUMO with background traffic and the ego, steered by the
// look-ahead driver model. Each step: the driver's pose is written to SUMO, SUMO advances dt,
// the traffic is read back; the ego's speed comes from SUMO's car-following model.
namespace canyon::cosim {

/// Truth about the ego at one step (recorded; never given to the tracker).
struct EgoStepState {
  int step = 0;
  double time_s = 0.0;                 ///< SUMO time
  driver::VehiclePose2 pose;           ///< footprint centre, heading CCW from +x
  double speed_mps = 0.0;              ///< longitudinal speed used for this step's move
  int lane_index = -1;                 ///< SUMO's lane of the ego
  double lateral_offset_m = 0.0;       ///< from the ego lane's centreline, + left
  double heading_deviation_rad = 0.0;  ///< heading minus the centreline's
  double bearing_error_rad = 0.0;      ///< driver's eta
  double compensation = 0.0;           ///< driver's delta
  double steer_rate_radps = 0.0;       ///< driver's w
};

enum class RunEnd { kRunning, kCompleted, kEgoArrived, kEgoRemoved, kEgoTeleported, kEgoCollided };
const char* toString(RunEnd end);

class CoSimulation {
 public:
  CoSimulation(const CosimConfig& config, std::unique_ptr<TrafficBackend> backend);
  ~CoSimulation();

  /// Starts SUMO, defines types and routes, places the traffic, warms up and inserts the ego.
  /// Afterwards current() is step 0. Throws std::runtime_error (SUMO or scenario problems).
  void start();
  /// Advances one step. Returns false (and sets end()) when the run is over or must stop.
  bool advance();

  const EgoStepState& current() const { return ego_; }
  /// Every vehicle but the ego at the current step, sorted by id.
  const std::vector<TrafficVehicle>& others() const { return others_; }
  RunEnd end() const { return end_; }
  std::string endMessage() const { return end_message_; }
  int numSteps() const { return num_steps_; }
  const driver::LanePolyline& egoLane() const { return *ego_lane_; }
  /// Wall time of the last step's SUMO call and driver update [ms].
  double lastSumoMs() const { return last_sumo_ms_; }
  /// Background vehicles removed so that SUMO could insert the ego (clearEgoInsertionGap).
  int egoInsertionClearedVehicles() const { return ego_insertion_cleared_; }
  double lastDriverMs() const { return last_driver_ms_; }

  static constexpr const char* kEgoId = "ego";

 private:
  void placeInitialTraffic();
  int clearEgoInsertionGap(double s0_m);
  void insertInflow(bool ego_lane_too = true);
  std::string drawType();
  void requestRandomLaneChanges();
  void readTraffic();
  double nextEgoSpeed();
  void updateEgoState();

  CosimConfig config_;
  std::unique_ptr<TrafficBackend> backend_;
  std::vector<LaneInfo> lanes_;
  RouteLane route_lane_;    ///< the ego's lane over its route, from the net file
  double start_s_m_ = 0.0;  ///< the ego's start along it
  std::optional<driver::LanePolyline> ego_lane_;
  std::optional<driver::LookaheadDriver> driver_;
  std::mt19937_64 traffic_rng_;
  std::mt19937_64 lane_change_rng_;  ///< traffic.lane_change_rate_per_s draws (own stream)
  std::optional<CrossTraffic> cross_traffic_;  ///< traffic.cross_routes (own stream)
  std::vector<double> next_inflow_s_;          ///< per lane, SUMO time of the next entering vehicle
  std::vector<bool> own_lane_;  ///< per lane of the first edge: it drives the route (own traffic)
  int next_vehicle_ = 0;
  std::vector<TrafficVehicle> all_;
  std::vector<TrafficVehicle> others_;
  EgoStepState ego_;
  double ego_speed_mps_ = 0.0;
  int num_steps_ = 0;
  int ego_insertion_cleared_ = 0;
  RunEnd end_ = RunEnd::kRunning;
  std::string end_message_;
  double last_sumo_ms_ = 0.0, last_driver_ms_ = 0.0;
};

}  // namespace canyon::cosim
