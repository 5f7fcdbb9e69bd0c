#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

// The traffic as the channel sees it at one step: the ego's true pose and every other vehicle
// as a box. Built by cosim/ from SUMO (already in this product's frame: centre of the box,
// heading counter-clockwise from +x, radians); ground truth, never given to the tracker.
namespace canyon::channel {

struct EgoPose {
  Eigen::Vector2d center_world_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double speed_mps = 0.0;  ///< longitudinal speed (SUMO's, as in ego.csv); for records only
};

struct VehicleBox {
  std::string id;
  std::string type;  ///< SUMO vType id (e.g. "car", "truck")
  Eigen::Vector2d center_world_m = Eigen::Vector2d::Zero();  ///< centre of the footprint
  double heading_rad = 0.0;
  double length_m = 5.0;
  double width_m = 2.0;
  double height_m = 1.6;
};

struct TrafficSnapshot {
  int step = 0;
  double time_s = 0.0;
  EgoPose ego;
  std::vector<VehicleBox> others;  ///< every vehicle but the ego
};

}  // namespace canyon::channel
