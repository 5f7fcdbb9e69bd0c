#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "channel/raytrace/BuildingTags.h"

// Options of the SUMO side of a run: scenario files, traffic generation, the ego and the backend.
namespace canyon::cosim {

/// The SUMO network and the buildings of a scenario.
struct ScenarioFiles {
  std::string net_file;          ///< SUMO .net.xml (made by netconvert from .nod/.edg.xml)
  std::string buildings_file;    ///< SUMO additional polygon file: footprints + height + material
  std::string edge_id = "main";  ///< the edge of the route when `route` is empty
  /// The edges the ego (and the traffic) drive, in order; empty: {edge_id}. The ego's lane
  /// joins them through the junctions' internal lanes (NetFile.h, readRouteLane).
  std::vector<std::string> route;
  /// How the buildings' heights are read from OpenStreetMap tags (channel/raytrace/BuildingTags.h):
  /// the storey height for building:levels, and the height of a footprint that no tag gives one
  /// (default 0: none, such a footprint is an error).
  channel::BuildingTagOptions building_tags;
  /// `route`, or {edge_id} when it is empty.
  std::vector<std::string> routeEdges() const {
    return route.empty() ? std::vector<std::string>{edge_id} : route;
  }
  bool IsValid(std::string* why) const;
};

/// Background traffic written into the run's route file (3GPP TR 37.885 vehicle types).
struct TrafficOptions {
  double density_veh_per_km_per_lane = 50.0;  ///< initial and inflow density, per lane
  double truck_share = 0.2;                   ///< fraction of trucks among new vehicles [0, 1]
  double car_length_m = 5.0, car_width_m = 2.0, car_height_m = 1.6;         ///< TR 37.885 car
  double truck_length_m = 13.0, truck_width_m = 2.6, truck_height_m = 3.0;  ///< TR 37.885 truck
  double min_gap_m = 2.5;     ///< SUMO minGap between vehicles
  bool lane_changes = false;  ///< let SUMO's lane-change model move background vehicles
  /// Random lane changes: each background vehicle is asked (TraCI changeLane) to move to a
  /// random neighbouring lane at this Poisson rate [1/s], [0, 1]; 0 = none. SUMO performs the
  /// change when the gaps allow it (with lane_changes = false: lane-change mode 512, no
  /// changes of their own, requests respecting the others' gaps). Never the ego.
  double lane_change_rate_per_s = 0.0;
  /// Duration of a lane-change manoeuvre (SUMO --lanechange.duration) when background vehicles
  /// change lanes (lane_changes or lane_change_rate_per_s > 0) [s], [0, 10]; 0 = in one step.
  double lane_change_duration_s = 3.0;
  double ego_clearance_m = 25.0;  ///< no background vehicle starts this close to the ego start
  /// Traffic on routes other than the ego's (CrossTraffic.h): routes separated by commas, a
  /// route's edges by spaces, e.g. "n_in s_out, e_in w_out". Empty (default): none.
  std::string cross_routes;
  bool IsValid(std::string* why) const;
};

/// The ego vehicle (the car under tracking).
struct EgoOptions {
  int lane = 3;  ///< SUMO lane index on the edge (3 = leftmost, the 60 km/h lane)
  /// Arc length of the ego's centre along its route lane at the first step, m (from the start
  /// of the route's first lane). Exactly one of start_s_m and start_x_m is given.
  std::optional<double> start_s_m;
  /// Alias of start_s_m on a straight single-edge road along +x only: the x of the ego's
  /// centre at the first step, m (EgoRoute.h, egoStartS).
  std::optional<double> start_x_m;
  double speed_kmh = 60.0;  ///< the ego's desired speed (SUMO car following may slow it)
  double length_m = 5.0, width_m = 2.0, height_m = 1.6;  ///< ego body (a TR 37.885 car)
  double accel_mps2 = 2.6, decel_mps2 = 4.5;  ///< longitudinal limits for the ego's speed
  /// Stop at the net's red lights, and at yellow ones while the stop line is still farther
  /// than the braking distance at decel_mps2 (SUMO's stop speed); false: drive through them.
  bool obey_signals = true;
  bool IsValid(std::string* why) const;
};

/// How SUMO is run or joined.
struct SumoOptions {
  std::string backend = "libsumo";  ///< libsumo (embedded) or libtraci (remote TraCI)
  std::string binary = "sumo";      ///< binary started by the libtraci backend (or sumo-gui)
  /// libtraci only: join a running SUMO at host:port instead of starting one (plug-in mode).
  std::string connect;
  int client_order = 1;  ///< TraCI client order when several clients share SUMO
  int port = 0;          ///< libtraci: port for the SUMO it starts (0 = a free loopback port)
  /// More SUMO command-line arguments, split at white space and appended to cosim's own (e.g.
  /// "--gui-settings-file canyon.view.xml"). A sumo-gui binary also gets --start and
  /// --quit-on-end: the live view runs by itself and closes with the run.
  std::string extra_args;
  /// SUMO --lanechange.duration [s] (0 = SUMO's default, changes in one step). Not a config
  /// key: CoSimulation sets it from traffic.lane_change_duration_s.
  double lane_change_duration_s = 0.0;
  bool IsValid(std::string* why) const;
};

/// Length, step and seed of a run.
struct RunOptions {
  double duration_s = 2.5;  ///< simulated time after the ego appears
  double dt_s = 0.01;       ///< step (SUMO's step length); the paper's 10 ms
  double warmup_s = 1.0;    ///< SUMO time before the ego is inserted
  std::uint64_t seed = 1;   ///< seeds SUMO, the route file and every random draw of the run
  /// Threads of the per-array stages (measurement synthesis, F-MOMP), >= 0; 0: OMP_NUM_THREADS
  /// when set, else the cores (resolveThreadCount). Results do not depend on it.
  int threads = 0;
  bool IsValid(std::string* why) const;
};

}  // namespace canyon::cosim
