#pragma once

#include <functional>

#include <Eigen/Core>

// The map's road direction as the receiver may know it: a static fact like the BS position (a
// car has a map). The receiver queries it at its own estimate of its position (or at its
// route's start before its first estimate), never at the true one. The tracker sees the map
// only through this function; the loop builds it from the scenario's net
// (cosim/loop/RoadPriorOfConfig.h).
namespace canyon::tracker {

/// Heading of the lane tangent at `position_m` (world, m), rad counter-clockwise from +x,
/// wrapped to (-pi, pi].
using RoadHeadingAt = std::function<double(const Eigen::Vector2d& position_m)>;

}  // namespace canyon::tracker
