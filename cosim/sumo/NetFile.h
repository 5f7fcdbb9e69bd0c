#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

// The lanes of one edge of a SUMO network (.net.xml), read without starting SUMO: what the
// configuration check and the dataset planner need to know of the road before a run.
namespace canyon::cosim {

/// One lane: its centreline (SUMO's shape, world metres) and speed limit.
struct NetLane {
  int index = -1;
  std::vector<Eigen::Vector2d> shape_m;
  double speed_mps = 0.0;
};

/// Every lane of edge `edge` of `net_file`, by index. Throws ConfigError naming the file (and
/// the edge) when it cannot be read, the edge is missing or a lane's shape is malformed.
std::vector<NetLane> readNetLanes(const std::string& net_file, const std::string& edge);

/// Bounding box of every lane shape of every edge of `net_file` (internal junction lanes
/// included), world metres: the extent of the road network. Throws ConfigError naming the file
/// when it cannot be read or has no lane.
void readNetBounds(const std::string& net_file, Eigen::Vector2d* min_m, Eigen::Vector2d* max_m);

/// Lane `lane` of that edge; ConfigError naming ego.lane and the allowed range if absent.
NetLane readNetLane(const std::string& net_file, const std::string& edge, int lane);

}  // namespace canyon::cosim
