#pragma once

#include <functional>
#include <random>
#include <string>

#include "cosim/sumo/TrafficBackend.h"
#include "cosim/sumo/TrafficOptions.h"

// Where the vehicles that a lane starts with stand, for the ego route's traffic and the crossing
// traffic alike.
namespace canyon::cosim {

/// The lane's initial vehicles: n = floor(density x length) at even spacing, each jittered by up
/// to a quarter of the spacing but never closer to the one behind than its minGap plus a metre.
/// `place(type, front_m)` is called for each whose front bumper falls on the lane ("car" or
/// "truck", drawn with traffic.truck_share) and returns whether it placed the vehicle (false:
/// the spot stays free, e.g. around the ego's start). Each vehicle's type and jitter are drawn
/// from `rng`, in that order, whether it fits or not.
void placeInitialVehicles(
    const LaneInfo& lane, const TrafficOptions& traffic, std::mt19937_64* rng,
    const std::function<bool(const std::string& type, double front_m)>& place);

/// "truck" with probability traffic.truck_share, else "car" (one draw from `rng`).
std::string drawVehicleType(const TrafficOptions& traffic, std::mt19937_64* rng);

}  // namespace canyon::cosim
