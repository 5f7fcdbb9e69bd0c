#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cosim/sumo/TrafficBackend.h"
#include "cosim/sumo/TrafficOptions.h"

// Background traffic on routes of the map other than the ego's (traffic.cross_routes): the
// other arms of a junction, say, whose vehicles cross the ego's path under the net's traffic
// lights and block its rays. Each lane of a route's first edge starts filled at
// traffic.density_veh_per_km_per_lane and is fed by Poisson arrivals at that density times the
// lane speed, like the ego's route; each vehicle takes, at random, one of the routes that can be
// driven from its lane (routes sharing a first edge share its density). On the ego route's
// first edge it takes the lanes that do not drive the ego's route (whose own traffic fills
// those). Its own random stream and vehicle ids ("x<n>"), so that a run without cross routes is
// unchanged.
namespace canyon::cosim {

/// traffic.cross_routes' text: routes separated by commas, each route's edges by spaces (as in
/// a SUMO route file), e.g. "n_in s_out, e_in w_out". Empty text: no route. Throws ConfigError
/// naming the key for an empty route ("a,,b").
std::vector<std::vector<std::string>> parseCrossRoutes(const std::string& text);

/// The lanes of `route`'s first edge from which the net's connections drive it to its end
/// (NetFile.h, readRouteLane), ascending. Throws ConfigError naming `key`, the route and the
/// file for an unknown first edge, and for a route that no lane drives.
std::vector<int> lanesDrivingRoute(const std::string& net_file,
                                   const std::vector<std::string>& route, const std::string& key);

/// For each cross route, the lanes of its first edge where its vehicles enter: those that drive
/// it, less, on the ego route's first edge, the lanes that drive the ego route (its own traffic
/// fills them). Throws ConfigError naming traffic.cross_routes, the route and the file for a
/// route that is missing an edge or that no such lane drives.
std::vector<std::vector<int>> crossRouteLanes(const std::string& net_file,
                                              const std::vector<std::vector<std::string>>& routes,
                                              const std::vector<std::string>& ego_route);

class CrossTraffic {
 public:
  /// `routes`: each the edges of one route, in driving order (validated by start()). `seed`: the
  /// stream of this traffic's draws (vehicle types, spacing jitter, arrivals, routes).
  CrossTraffic(std::vector<std::vector<std::string>> routes, const TrafficOptions& options,
               std::uint64_t seed);

  /// Defines the routes in SUMO and places each first edge's initial vehicles. The vehicle types
  /// "car" and "truck" must be defined. Throws as crossRouteLanes.
  void start(TrafficBackend* backend, const std::string& net_file,
             const std::vector<std::string>& ego_route);
  /// Inserts the vehicles that arrived at the first edges' upstream ends by SUMO's time now.
  void insertInflow(TrafficBackend* backend);

  /// Whether `vehicle_id` names a vehicle of this traffic.
  static bool owns(const std::string& vehicle_id);

 private:
  /// One lane of a first edge: where vehicles enter, and the routes they may take from it.
  struct Entry {
    LaneInfo lane;
    std::vector<int> routes;   ///< indices into routes_
    double next_inflow_s = 0;  ///< SUMO time of the next arrival
  };
  void addVehicle(TrafficBackend* backend, const Entry& entry, const std::string& type,
                  double front_m);
  std::string drawType();

  std::vector<std::vector<std::string>> routes_;
  std::vector<Entry> entries_;
  TrafficOptions options_;
  std::mt19937_64 rng_;
  int next_vehicle_ = 0;
};

}  // namespace canyon::cosim
