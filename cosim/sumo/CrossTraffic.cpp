#include "cosim/sumo/CrossTraffic.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "cosim/config/ConfigSchema.h"
#include "cosim/sumo/InitialPlacement.h"
#include "cosim/sumo/NetFile.h"

namespace canyon::cosim {
namespace {

constexpr const char* kKey = "traffic.cross_routes";

std::string routeText(const std::vector<std::string>& route) {
  std::string text;
  for (const std::string& edge : route) text += (text.empty() ? "" : " ") + edge;
  return text;
}

std::string routeId(std::size_t index) {
  return "canyon_cross_" + std::to_string(index);
}

}  // namespace

std::vector<std::vector<std::string>> parseCrossRoutes(const std::string& text) {
  std::vector<std::vector<std::string>> routes;
  if (text.find_first_not_of(" \t") == std::string::npos) return routes;
  std::stringstream all(text);
  std::string piece;
  while (std::getline(all, piece, ',')) {
    std::stringstream edges(piece);
    std::vector<std::string> route;
    for (std::string edge; edges >> edge;) route.push_back(edge);
    if (route.empty())
      throw ConfigError(std::string(kKey) + " = '" + text +
                        "': an empty route (routes are separated by commas, a route's edges by "
                        "spaces, e.g. 'n_in s_out, e_in w_out')");
    routes.push_back(std::move(route));
  }
  if (!text.empty() && text.back() == ',')
    throw ConfigError(std::string(kKey) + " = '" + text + "': an empty route after the last comma");
  return routes;
}

std::vector<int> lanesDrivingRoute(const std::string& net_file,
                                   const std::vector<std::string>& route, const std::string& key) {
  const std::string where = key + ": route '" + routeText(route) + "'";
  std::vector<NetLane> first;
  try {
    first = readNetLanes(net_file, route.front());
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": " + e.what());
  }
  std::vector<int> drivable;
  std::string last_why;
  for (const NetLane& lane : first) {
    try {
      readRouteLane(net_file, route, lane.index);
      drivable.push_back(lane.index);
    } catch (const ConfigError& e) {
      last_why = e.what();
    }
  }
  if (drivable.empty())
    throw ConfigError(where + ": no lane of edge '" + route.front() + "' drives it (" + last_why +
                      ")");
  std::sort(drivable.begin(), drivable.end());
  return drivable;
}

std::vector<std::vector<int>> crossRouteLanes(const std::string& net_file,
                                              const std::vector<std::vector<std::string>>& routes,
                                              const std::vector<std::string>& ego_route) {
  std::vector<std::vector<int>> lanes_of_route;
  std::vector<int> ego_lanes;  // read only when a cross route shares the ego's first edge
  for (const std::vector<std::string>& route : routes) {
    std::vector<int> lanes = lanesDrivingRoute(net_file, route, kKey);
    if (route.front() == ego_route.front()) {
      if (ego_lanes.empty()) ego_lanes = lanesDrivingRoute(net_file, ego_route, "scenario.route");
      std::vector<int> free;
      std::set_difference(lanes.begin(), lanes.end(), ego_lanes.begin(), ego_lanes.end(),
                          std::back_inserter(free));
      if (free.empty())
        throw ConfigError(std::string(kKey) + ": route '" + routeText(route) +
                          "': every lane of edge '" + route.front() +
                          "' that drives it drives the ego's route too, whose own traffic fills "
                          "it; no lane is left for this route");
      lanes = std::move(free);
    }
    lanes_of_route.push_back(std::move(lanes));
  }
  return lanes_of_route;
}

CrossTraffic::CrossTraffic(std::vector<std::vector<std::string>> routes,
                           const TrafficOptions& options, std::uint64_t seed)
    : routes_(std::move(routes)), options_(options), rng_(seed) {}

bool CrossTraffic::owns(const std::string& vehicle_id) {
  return vehicle_id.size() > 1 && vehicle_id[0] == 'x' &&
         std::all_of(vehicle_id.begin() + 1, vehicle_id.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

std::string CrossTraffic::drawType() {
  return drawVehicleType(options_, &rng_);
}

void CrossTraffic::addVehicle(TrafficBackend* backend, const Entry& entry, const std::string& type,
                              double front_m) {
  std::uniform_int_distribution<std::size_t> pick(0, entry.routes.size() - 1);
  const int route = entry.routes[pick(rng_)];
  backend->addVehicle("x" + std::to_string(next_vehicle_++), routeId(route), type, entry.lane.index,
                      front_m, -1.0);
}

void CrossTraffic::start(TrafficBackend* backend, const std::string& net_file,
                         const std::vector<std::string>& ego_route) {
  const std::vector<std::vector<int>> lanes_of_route =
      crossRouteLanes(net_file, routes_, ego_route);
  entries_.clear();
  for (std::size_t r = 0; r < routes_.size(); ++r) {
    backend->defineRoute(routeId(r), routes_[r]);
    const std::vector<LaneInfo> lanes = backend->lanes(routes_[r].front());
    for (int index : lanes_of_route[r]) {
      auto entry = std::find_if(entries_.begin(), entries_.end(),
                                [&](const Entry& e) { return e.lane.id == lanes[index].id; });
      if (entry == entries_.end()) {
        entries_.push_back({lanes[index], {}, 0.0});
        entry = entries_.end() - 1;
      }
      entry->routes.push_back(static_cast<int>(r));
    }
  }
  // Each entry lane starts filled at the density, at jittered even spacing (InitialPlacement.h,
  // as the ego route's traffic), and its first arrival is drawn.
  const double density_per_m = options_.density_veh_per_km_per_lane / 1000.0;
  std::exponential_distribution<double> unit_exp(1.0);
  for (Entry& entry : entries_) {
    const LaneInfo& lane = entry.lane;
    placeInitialVehicles(lane, options_, &rng_, [&](const std::string& type, double front) {
      addVehicle(backend, entry, type, front);
      return true;
    });
    const double rate_per_s = density_per_m * lane.max_speed_mps;
    entry.next_inflow_s =
        backend->time_s() + (rate_per_s > 0 ? unit_exp(rng_) / rate_per_s : 1e300);
  }
}

void CrossTraffic::insertInflow(TrafficBackend* backend) {
  // Poisson arrivals at the upstream end keep each lane's density (flow = density * speed).
  const double now = backend->time_s();
  const double density_per_m = options_.density_veh_per_km_per_lane / 1000.0;
  std::exponential_distribution<double> unit_exp(1.0);
  for (Entry& entry : entries_) {
    const double rate_per_s = density_per_m * entry.lane.max_speed_mps;
    while (entry.next_inflow_s <= now) {
      addVehicle(backend, entry, drawType(), 0.0);
      entry.next_inflow_s += unit_exp(rng_) / rate_per_s;
    }
  }
}

}  // namespace canyon::cosim
