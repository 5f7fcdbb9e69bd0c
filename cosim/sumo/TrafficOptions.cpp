#include "cosim/sumo/TrafficOptions.h"

#include <cmath>
#include <filesystem>

namespace canyon::cosim {
namespace {
bool failWith(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}
}  // namespace

bool ScenarioFiles::IsValid(std::string* why) const {
  if (net_file.empty()) return failWith(why, "scenario.net_file: required (a SUMO .net.xml)");
  if (!std::filesystem::is_regular_file(net_file))
    return failWith(why, "scenario.net_file: no such file: " + net_file);
  if (!buildings_file.empty() && !std::filesystem::is_regular_file(buildings_file))
    return failWith(why, "scenario.buildings_file: no such file: " + buildings_file);
  if (edge_id.empty()) return failWith(why, "scenario.edge_id: required");
  if (std::string tags_why; !building_tags.IsValid(&tags_why))
    return failWith(why, "scenario: " + tags_why);
  return true;
}

bool TrafficOptions::IsValid(std::string* why) const {
  if (!(density_veh_per_km_per_lane >= 0.0 && density_veh_per_km_per_lane <= 150.0))
    return failWith(why, "traffic.density_veh_per_km_per_lane: allowed [0, 150]");
  if (!(truck_share >= 0.0 && truck_share <= 1.0))
    return failWith(why, "traffic.truck_share: allowed [0, 1]");
  for (double v :
       {car_length_m, car_width_m, car_height_m, truck_length_m, truck_width_m, truck_height_m})
    if (!(v > 0.0 && v < 30.0)) return failWith(why, "traffic vehicle sizes: allowed (0, 30) m");
  if (!(min_gap_m >= 0.0)) return failWith(why, "traffic.min_gap_m: allowed >= 0");
  if (!(lane_change_rate_per_s >= 0.0 && lane_change_rate_per_s <= 1.0))
    return failWith(why, "traffic.lane_change_rate_per_s: allowed [0, 1] per second");
  if (!(lane_change_duration_s >= 0.0 && lane_change_duration_s <= 10.0))
    return failWith(why, "traffic.lane_change_duration_s: allowed [0, 10] s");
  return true;
}

bool EgoOptions::IsValid(std::string* why) const {
  if (lane < 0 || lane > 15) return failWith(why, "ego.lane: allowed 0..(lanes-1)");
  if (!(speed_kmh > 0.0 && speed_kmh <= 200.0))
    return failWith(why, "ego.speed_kmh: allowed (0, 200]");
  if (!(length_m > 0 && width_m > 0 && height_m > 0))
    return failWith(why, "ego.length_m/width_m/height_m: allowed > 0");
  if (!(accel_mps2 > 0 && decel_mps2 > 0))
    return failWith(why, "ego.accel_mps2/decel_mps2: allowed > 0");
  if (start_s_m.has_value() == start_x_m.has_value())
    return failWith(
        why, start_s_m ? "ego.start_s_m and ego.start_x_m: both given; allowed one (start_x_m "
                         "is start_s_m's alias on a straight road along +x)"
                       : "ego.start_s_m: required (the start's arc length along the "
                         "route), or its alias ego.start_x_m on a straight road along +x");
  return true;
}

bool SumoOptions::IsValid(std::string* why) const {
  if (backend != "libsumo" && backend != "libtraci")
    return failWith(why, "sumo.backend: allowed libsumo, libtraci");
  if (!connect.empty() && backend != "libtraci")
    return failWith(why, "sumo.connect: needs sumo.backend = libtraci");
  if (!connect.empty() && connect.find(':') == std::string::npos)
    return failWith(why, "sumo.connect: expected host:port, got '" + connect + "'");
  return true;
}

bool RunOptions::IsValid(std::string* why) const {
  if (!(dt_s >= 1e-3 && dt_s <= 1.0)) return failWith(why, "run.dt_s: allowed [0.001, 1] s");
  if (!(duration_s > 0.0 && duration_s <= 3600.0))
    return failWith(why, "run.duration_s: allowed (0, 3600] s");
  if (!(warmup_s >= 0.0 && warmup_s <= 600.0))
    return failWith(why, "run.warmup_s: allowed [0, 600] s");
  if (threads < 0 || threads > 256) return failWith(why, "run.threads: allowed [0, 256]");
  const double ratio = duration_s / dt_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6)
    return failWith(why, "run.duration_s: must be a whole number of steps run.dt_s");
  return true;
}

}  // namespace canyon::cosim
