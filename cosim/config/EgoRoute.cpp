#include "cosim/config/EgoRoute.h"

#include <cmath>
#include <cstdio>

namespace canyon::cosim {

RouteLane egoRouteLane(const CosimConfig& config) {
  return readRouteLane(config.scenario.net_file, config.scenario.routeEdges(), config.ego.lane);
}

bool isStraightAlongX(const RouteLane& lane) {
  if (lane.pieces.size() != 1) return false;
  const std::vector<Eigen::Vector2d>& p = lane.shape_m;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].y() != p.front().y() || !(p[i].x() > p[i - 1].x())) return false;
  return true;
}

double egoStartS(const CosimConfig& config, const RouteLane& lane) {
  if (config.ego.start_s_m) return *config.ego.start_s_m;
  if (!isStraightAlongX(lane))
    throw ConfigError("ego.start_x_m = " + std::to_string(*config.ego.start_x_m) +
                      ": an alias valid only on a straight single-edge road along +x (the "
                      "route's lane is not); give ego.start_s_m, the start's arc length along "
                      "the route");
  // As before routes: the start projected onto the lane at its own y.
  const driver::LanePolyline line(lane.shape_m);
  return line.project(Eigen::Vector2d(*config.ego.start_x_m, lane.shape_m.front().y())).s_m;
}

void checkEgoOnRoad(const CosimConfig& c) {
  const RouteLane lane = egoRouteLane(c);
  const driver::LanePolyline line(lane.shape_m);
  const double half_m = 0.5 * c.ego.length_m;
  if (line.length() < c.ego.length_m)
    throw ConfigError("ego.length_m = " + std::to_string(c.ego.length_m) + ": longer than lane " +
                      std::to_string(c.ego.lane) + " (" + std::to_string(line.length()) + " m)");
  const std::string route_text = c.scenario.route.empty()
                                     ? "edge '" + c.scenario.edge_id + "'"
                                     : "scenario.route (" + std::to_string(line.length()) + " m)";
  if (c.ego.start_x_m && !c.ego.start_s_m) {
    // The alias's range in x, as before routes (the lane is straight along +x).
    const double x0 = line.pointAt(half_m).x(), x1 = line.pointAt(line.length() - half_m).x();
    const double lo = std::min(x0, x1), hi = std::max(x0, x1);
    const double x = *c.ego.start_x_m;
    if (isStraightAlongX(lane) && !(std::isfinite(x) && x >= lo - 1e-9 && x <= hi + 1e-9)) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "ego.start_x_m = %g: allowed [%.3f, %.3f] m (the ego's %.2f m body on lane %d "
                    "of %s)",
                    x, lo, hi, c.ego.length_m, c.ego.lane, route_text.c_str());
      throw ConfigError(buf);
    }
  }
  const double s = egoStartS(c, lane);
  const double lo = half_m, hi = line.length() - half_m;
  if (!(std::isfinite(s) && s >= lo - 1e-9 && s <= hi + 1e-9)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "ego.start_s_m = %g: allowed [%.3f, %.3f] m (the ego's %.2f m body on lane %d "
                  "of %s)",
                  s, lo, hi, c.ego.length_m, c.ego.lane, route_text.c_str());
    throw ConfigError(buf);
  }
  const RouteLanePiece& piece = lane.pieceAt(s);
  if (piece.internal)
    throw ConfigError("ego.start_s_m = " + std::to_string(s) + ": inside the junction (lane '" +
                      piece.lane_id + "', [" + std::to_string(piece.s_begin_m) + ", " +
                      std::to_string(piece.s_end_m) +
                      "] m); SUMO inserts the ego on an edge: start before or after it");
}

}  // namespace canyon::cosim
