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

/// A lane of the network as drawn: centreline and width (SUMO's default 3.2 m when the net
/// gives none), internal junction lanes flagged.
struct NetLaneShape {
  std::string id;
  std::vector<Eigen::Vector2d> shape_m;
  double width_m = 3.2;
  bool internal = false;
};

/// Every lane of every edge of `net_file`, internal junction lanes included. ConfigError naming
/// the file and the lane when it cannot be read or a shape is malformed.
std::vector<NetLaneShape> readNetLaneShapes(const std::string& net_file);

/// Lane `lane` of that edge; ConfigError naming ego.lane and the allowed range if absent.
NetLane readNetLane(const std::string& net_file, const std::string& edge, int lane);

/// One piece of a route's lane: the lane of a route edge, or a junction's internal lane
/// (`:junction_...`) joining two of them. [s_begin_m, s_end_m] is its arc length along the
/// joined polyline.
struct RouteLanePiece {
  std::string lane_id;
  std::string edge_id;  ///< the route edge, or the internal edge (":J_0") for a junction piece
  int lane_index = -1;
  bool internal = false;
  double speed_mps = 0.0;  ///< the lane's speed limit
  double s_begin_m = 0.0, s_end_m = 0.0;
};

/// The ego's lane over a route of several edges: lane `first_lane` of route[0], then, at each
/// junction, the connection from the current lane to the next edge (the first one the net
/// lists) through its internal lanes (`via`), onto the connection's lane of the next edge.
struct RouteLane {
  std::vector<Eigen::Vector2d> shape_m;  ///< joined centreline (coincident joints merged)
  std::vector<RouteLanePiece> pieces;    ///< in the order driven
  /// The piece holding arc length `s_m` (the first for s < 0, the last past the end).
  const RouteLanePiece& pieceAt(double s_m) const;
};

/// The route's lane read from `net_file`. Throws ConfigError naming scenario.route (or
/// ego.lane), the edge and the file when an edge is missing or internal, the lane does not
/// exist or no connection leads from the current lane to the next edge.
RouteLane readRouteLane(const std::string& net_file, const std::vector<std::string>& route,
                        int first_lane);

}  // namespace canyon::cosim
