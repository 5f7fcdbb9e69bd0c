#include "cosim/loop/RoadPriorOfConfig.h"

#include <filesystem>
#include <memory>

#include "cosim/config/EgoRoute.h"
#include "driver_model/LanePolyline.h"
#include "tracker/pipeline/ReceiverPipeline.h"

namespace canyon::cosim {

double RoadPriorOfConfig::headingAt(const Eigen::Vector2d& position_m) const {
  return heading_at ? heading_at(position_m)
                    : tracker::ReceiverPipelineOptions{}.road_direction_rad;
}

RoadPriorOfConfig roadPriorOf(const CosimConfig& config) {
  if (config.scenario.net_file.empty() ||
      !std::filesystem::is_regular_file(config.scenario.net_file))
    return {};
  const auto line = std::make_shared<const driver::LanePolyline>(egoRouteLane(config).shape_m);
  RoadPriorOfConfig out;
  out.route_start_m = line->points().front();
  out.heading_at = [line](const Eigen::Vector2d& position_m) {
    return driver::wrapAngle(line->project(position_m).tangent_heading_rad);
  };
  return out;
}

}  // namespace canyon::cosim
