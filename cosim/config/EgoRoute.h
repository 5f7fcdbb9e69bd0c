#pragma once

#include "cosim/config/CosimConfig.h"
#include "cosim/sumo/NetFile.h"
#include "driver_model/LanePolyline.h"

// The ego's route as the configuration gives it: the lane polyline over scenario.route (or
// scenario.edge_id) read from scenario.net_file, and the start's arc length along it
// (ego.start_s_m, or its alias ego.start_x_m on a straight single-edge road along +x).
namespace canyon::cosim {

/// The ego's lane over its route (lane ego.lane of the first edge, then the connections).
RouteLane egoRouteLane(const CosimConfig& config);

/// True when `lane` is one edge's lane running straight along +x (every point at the first
/// point's y, x increasing): where ego.start_x_m means an arc length.
bool isStraightAlongX(const RouteLane& lane);

/// The start's arc length along `lane`, m: ego.start_s_m, or for the alias ego.start_x_m the
/// projection of (start_x_m, the lane's first y) onto it. Throws ConfigError naming
/// ego.start_x_m when the alias is given on a route that is not one straight edge along +x.
double egoStartS(const CosimConfig& config, const RouteLane& lane);

/// The ego's lane exists, its body fits on the route lane at the start (SUMO would otherwise
/// move it, silently, to the lane's end) and the start lies on a route edge, not inside a
/// junction. ConfigError naming the key, the value and the allowed range otherwise.
void checkEgoOnRoad(const CosimConfig& config);

}  // namespace canyon::cosim
