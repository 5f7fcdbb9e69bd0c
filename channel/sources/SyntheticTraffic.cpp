#include "channel/sources/SyntheticTraffic.h"

#include <cassert>
#include <cmath>
#include <random>
#include <string>

namespace canyon::channel {

TrafficSnapshot makeSyntheticTraffic(const SyntheticTrafficOptions& options, const EgoPose& ego) {
  assert(!options.lane_centers_y_m.empty() && options.x_max_m > options.x_min_m);
  TrafficSnapshot snap;
  snap.ego = ego;
  std::mt19937 rng(options.seed);
  // Draws from raw 32-bit outputs so the sequence is the same with every standard library.
  auto uniform01 = [&rng]() { return static_cast<double>(rng()) / 4294967296.0; };
  constexpr double kEgoLength = 5.0, kEgoWidth = 2.0;
  const int lanes = static_cast<int>(options.lane_centers_y_m.size());
  int attempts = 0;
  while (static_cast<int>(snap.others.size()) < options.num_vehicles &&
         attempts < 100 * options.num_vehicles + 100) {
    ++attempts;
    VehicleBox v;
    const bool truck = uniform01() < options.truck_fraction;
    v.type = truck ? "truck" : "car";
    v.length_m = truck ? 13.0 : 5.0;
    v.width_m = truck ? 2.6 : 2.0;
    v.height_m = truck ? 3.0 : 1.6;
    const int lane = std::min(lanes - 1, static_cast<int>(uniform01() * lanes));
    const double lo = options.x_min_m + 0.5 * v.length_m, hi = options.x_max_m - 0.5 * v.length_m;
    const double x = lo + (hi - lo) * uniform01();
    v.center_world_m = Eigen::Vector2d(x, options.lane_centers_y_m[static_cast<std::size_t>(lane)]);
    v.heading_rad = 0.0;
    auto overlaps = [&](const Eigen::Vector2d& c, double length, double width) {
      return std::abs(c.x() - x) < 0.5 * (length + v.length_m) + options.min_gap_m &&
             std::abs(c.y() - v.center_world_m.y()) < 0.5 * (width + v.width_m);
    };
    bool free = !overlaps(ego.center_world_m, kEgoLength, kEgoWidth);
    for (const VehicleBox& o : snap.others) {
      if (!free) break;
      free = !overlaps(o.center_world_m, o.length_m, o.width_m);
    }
    if (!free) continue;
    v.id = "veh" + std::to_string(snap.others.size());
    snap.others.push_back(v);
  }
  return snap;
}

}  // namespace canyon::channel
