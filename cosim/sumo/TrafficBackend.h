#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cosim/sumo/TrafficOptions.h"

// The traffic simulator as the step loop sees it. Two implementations share one code path
// (SumoBackend.h): libsumo embedded in this process, and libtraci talking TraCI to a `sumo` or
// `sumo-gui` it starts or joins. Every value crossing this interface is already in this
// product's frame (footprint centre, heading CCW from +x in radians): SumoFrame converts.
namespace canyon::cosim {

/// One vehicle as read from SUMO in this product's frame.
struct TrafficVehicle {
  std::string id;
  std::string type;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  int lane_index = -1;
  double length_m = 0.0, width_m = 0.0, height_m = 0.0;
};

struct LaneInfo {
  std::string id;
  int index = 0;
  double max_speed_mps = 0.0;
  double length_m = 0.0;
  double width_m = 0.0;
  std::vector<Eigen::Vector2d> shape_m;  ///< centreline polyline
};

struct VehicleTypeSpec {
  std::string id;
  double length_m = 5.0, width_m = 2.0, height_m = 1.6;
  double max_speed_mps = 50.0;
  double min_gap_m = 2.5;
  std::string shape = "passenger";  ///< SUMO guiShape
  bool lane_changes = true;         ///< false: lane-change mode 0 (stays on its lane)
  bool exact_speed = false;         ///< speed factor 1, no deviation (the ego)
};

/// What the loop learns after each step about the vehicles it controls.
struct StepEvents {
  std::vector<std::string> arrived;     ///< reached the end of their route
  std::vector<std::string> teleported;  ///< SUMO started teleporting them
  std::vector<std::string> colliding;   ///< in a collision this step
};

/// Where a car-following leader is, for the ego's longitudinal speed.
struct LeaderInfo {
  bool exists = false;
  double gap_m = 0.0;
  double speed_mps = 0.0;
  double max_decel_mps2 = 0.0;
  std::string id;
};

/// The next traffic signal on a vehicle's route (TraCI getNextTLS).
struct SignalAhead {
  bool exists = false;
  double distance_m = 0.0;  ///< to the stop line
  char state = 'G';         ///< SUMO's link state: 'G'/'g' green, 'y'/'Y' yellow, 'r'/'R' red, ...
};

class TrafficBackend {
 public:
  virtual ~TrafficBackend() = default;

  /// Starts SUMO on `files` (or joins one, libtraci with sumo.connect). Throws std::runtime_error
  /// with SUMO's message when SUMO cannot load the scenario.
  virtual void start(const ScenarioFiles& files, const RunOptions& run,
                     const SumoOptions& sumo) = 0;
  virtual void close() = 0;
  /// Advances SUMO by one step and collects StepEvents.
  virtual StepEvents step() = 0;
  virtual double time_s() = 0;

  virtual std::vector<LaneInfo> lanes(const std::string& edge_id) = 0;
  virtual void defineVehicleType(const VehicleTypeSpec& spec) = 0;
  virtual void defineRoute(const std::string& route_id, const std::vector<std::string>& edges) = 0;
  /// Inserts a vehicle now; its front bumper at `pos_m` along the lane, at `speed_mps` (negative:
  /// the fastest safe speed).
  virtual void addVehicle(const std::string& id, const std::string& route_id,
                          const std::string& type_id, int lane, double pos_m, double speed_mps) = 0;
  virtual bool hasVehicle(const std::string& id) = 0;
  /// How the vehicle is drawn in sumo-gui (no effect on the simulation).
  virtual void setVehicleColor(const std::string& id, const std::array<int, 4>& rgba) = 0;
  /// A point of interest drawn in sumo-gui at a world position (no effect on the simulation).
  virtual void addPoi(const std::string& id, const Eigen::Vector2d& position_m,
                      const std::array<int, 4>& rgba, const std::string& type) = 0;
  /// Takes the vehicle out of the simulation now.
  virtual void removeVehicle(const std::string& id) = 0;
  /// Every vehicle currently in the network, sorted by id.
  virtual void readVehicles(std::vector<TrafficVehicle>* out) = 0;

  virtual LeaderInfo leader(const std::string& id, double look_ahead_m) = 0;
  /// SUMO's car-following model: the safe speed behind a leader.
  virtual double followSpeed(const std::string& id, double speed_mps, const LeaderInfo& leader) = 0;
  virtual double allowedSpeed(const std::string& id) = 0;
  /// The vehicle's next traffic signal along its route within `look_ahead_m`.
  virtual SignalAhead nextSignal(const std::string& id, double look_ahead_m) = 0;
  /// SUMO's car-following model: the speed that stops the vehicle within `gap_m`.
  virtual double stopSpeed(const std::string& id, double speed_mps, double gap_m) = 0;
  /// Asks the vehicle to change to lane `lane` and keep it for `duration_s` (TraCI changeLane;
  /// SUMO performs it when the gaps allow).
  virtual void changeLane(const std::string& id, int lane, double duration_s) = 0;
  /// Places the vehicle at the footprint centre and heading (applied at the next step), off the
  /// lane centre if needed (keepRoute = 2), and sets its speed.
  virtual void moveVehicle(const std::string& id, const Eigen::Vector2d& center_m,
                           double heading_rad, double length_m, double speed_mps) = 0;
};

/// "libsumo" or "libtraci".
std::unique_ptr<TrafficBackend> makeTrafficBackend(const std::string& backend);
std::unique_ptr<TrafficBackend> makeLibsumoBackend();
std::unique_ptr<TrafficBackend> makeLibtraciBackend();

}  // namespace canyon::cosim
