#pragma once

#include <Eigen/Core>

#include "cosim/config/CosimConfig.h"
#include "tracker/common/RoadPrior.h"

// The receiver's road prior from the scenario's map: the tangent of the ego's route lane
// (scenario.route or scenario.edge_id, lane ego.lane, from scenario.net_file) at a position.
namespace canyon::cosim {

struct RoadPriorOfConfig {
  /// The lane tangent at the closest point of the route; empty without a net (below).
  tracker::RoadHeadingAt heading_at;
  Eigen::Vector2d route_start_m = Eigen::Vector2d::Zero();  ///< the route lane's first point
  /// heading_at(position_m), or the pipeline's default road direction without a net.
  double headingAt(const Eigen::Vector2d& position_m) const;
};

/// Reads the route lane of `config` (ConfigError as egoRouteLane). A configuration without a
/// readable scenario.net_file (a record's configuration replayed where its net is gone, or a
/// record without one) gives no function: the pipeline's default road direction
/// (ReceiverPipelineOptions::road_direction_rad, +x), as before routes.
RoadPriorOfConfig roadPriorOf(const CosimConfig& config);

}  // namespace canyon::cosim
