#include "cosim/sumo/InitialPlacement.h"

#include <algorithm>
#include <cmath>

namespace canyon::cosim {

std::string drawVehicleType(const TrafficOptions& traffic, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return u(*rng) < traffic.truck_share ? "truck" : "car";
}

void placeInitialVehicles(
    const LaneInfo& lane, const TrafficOptions& traffic, std::mt19937_64* rng,
    const std::function<bool(const std::string& type, double front_m)>& place) {
  const int n =
      static_cast<int>(std::floor(traffic.density_veh_per_km_per_lane * lane.length_m / 1000.0));
  if (n <= 0) return;
  const double spacing = lane.length_m / n;
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  double previous_front = -1e9;
  for (int k = 0; k < n; ++k) {
    const std::string type = drawVehicleType(traffic, rng);
    const double length = type == "truck" ? traffic.truck_length_m : traffic.car_length_m;
    const double front = std::max((k + 0.5 + jitter(*rng)) * spacing,
                                  previous_front + length + traffic.min_gap_m + 1.0);
    if (front < length || front > lane.length_m) continue;
    if (place(type, front)) previous_front = front;
  }
}

}  // namespace canyon::cosim
