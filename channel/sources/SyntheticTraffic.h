#pragma once

#include <cstdint>
#include <vector>

#include "channel/TrafficSnapshot.h"

// Deterministic stand-in traffic for benchmarks, tests and `cosim trace` without SUMO: cars
// (5 x 2 x 1.6 m) and trucks (13 x 2.6 x 3 m, 3GPP TR 37.885 types) on the canyon's lanes,
// heading +x, not overlapping each other or the ego.
namespace canyon::channel {

struct SyntheticTrafficOptions {
  int num_vehicles = 50;        ///< vehicles to place (fewer if the lanes are full)
  std::uint32_t seed = 1;       ///< std::mt19937 seed
  double truck_fraction = 0.2;  ///< probability that a vehicle is a truck, [0, 1]
  std::vector<double> lane_centers_y_m{-12.25, -8.75, -5.25, -1.75};
  double x_min_m = -13.0;  ///< road extent along x (vehicle centres kept inside)
  double x_max_m = 231.0;
  double min_gap_m = 1.0;  ///< bumper-to-bumper gap in a lane
};

/// A snapshot with the given ego pose and synthetic `others`.
TrafficSnapshot makeSyntheticTraffic(const SyntheticTrafficOptions& options, const EgoPose& ego);

}  // namespace canyon::channel
