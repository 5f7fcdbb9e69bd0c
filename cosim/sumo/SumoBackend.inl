// One implementation of TrafficBackend for both SUMO client libraries. Included by
// LibsumoBackend.cpp (namespace libsumo, SUMO in this process) and LibtraciBackend.cpp
// (namespace libtraci, SUMO in another process over TraCI), each defining
//   CANYON_SUMO_NS     - the client library's namespace
//   CANYON_SUMO_CLASS  - the name of the backend class
// so both backends run the same code (and give the same trajectories for the same seed).

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cosim/sumo/SumoFrame.h"
#include "cosim/sumo/TrafficBackend.h"

namespace canyon::cosim {
namespace {

namespace sumo = CANYON_SUMO_NS;

std::vector<std::string> sumoArguments(const ScenarioFiles& files, const RunOptions& run,
                                       const SumoOptions& sumo_options) {
  std::vector<std::string> args = {"-n", files.net_file};
  if (!files.buildings_file.empty()) {
    args.push_back("-a");
    args.push_back(files.buildings_file);
  }
  const std::vector<std::string> rest = {
      "--step-length", std::to_string(run.dt_s), "--seed", std::to_string(run.seed % 2147483647ULL),
      "--begin", "0", "--no-step-log", "true", "--duration-log.disable", "true", "--xml-validation",
      "never",
      // Collisions are reported to the loop (which stops if the ego is involved), not resolved
      // by teleporting; jams never teleport.
      "--collision.action", "warn", "--time-to-teleport", "-1", "--no-warnings", "true",
      // A vehicle waiting for space does not hold back the others on its edge (the ego).
      "--eager-insert", "true"};
  args.insert(args.end(), rest.begin(), rest.end());
  if (sumo_options.lane_change_duration_s > 0.0) {
    args.push_back("--lanechange.duration");
    args.push_back(std::to_string(sumo_options.lane_change_duration_s));
  }
  // The live view plays by itself (no Play button to press) and closes when the run ends.
  if (sumo_options.binary.find("sumo-gui") != std::string::npos) {
    for (const char* a : {"--start", "true", "--quit-on-end", "true"}) args.push_back(a);
  }
  std::istringstream extra(sumo_options.extra_args);
  for (std::string a; extra >> a;) args.push_back(a);
  return args;
}

class CANYON_SUMO_CLASS final : public TrafficBackend {
 public:
  ~CANYON_SUMO_CLASS() override { close(); }

  void start(const ScenarioFiles& files, const RunOptions& run,
             const SumoOptions& options) override {
    // Without SUMO_HOME, SUMO warns that XML validation would go to the web.
    ::setenv("SUMO_HOME", "/usr/share/sumo", /*overwrite=*/0);
    const std::vector<std::string> args = sumoArguments(files, run, options);
    try {
#ifdef LIBTRACI
      if (!options.connect.empty()) {
        const auto colon = options.connect.rfind(':');
        const std::string host = options.connect.substr(0, colon);
        const int port = std::stoi(options.connect.substr(colon + 1));
        sumo::Simulation::init(port, /*numRetries=*/60, host);
        sumo::Simulation::setOrder(options.client_order);
        joined_ = true;
        const double sumo_dt_s = sumo::Simulation::getDeltaT();
        if (std::abs(sumo_dt_s - run.dt_s) > 1e-9)
          throw std::runtime_error("the SUMO at " + options.connect + " steps " +
                                   std::to_string(sumo_dt_s) +
                                   " s, but run.dt_s = " + std::to_string(run.dt_s) + " s");
      } else {
        std::vector<std::string> cmd = {options.binary};
        cmd.insert(cmd.end(), args.begin(), args.end());
        sumo::Simulation::start(cmd, options.port > 0 ? options.port : -1);
      }
#else
      (void)options;
      sumo::Simulation::load(args);
#endif
    } catch (const std::exception& e) {
      throw std::runtime_error(
          "SUMO could not load the scenario (net " + files.net_file +
          (files.buildings_file.empty() ? "" : ", additional " + files.buildings_file) +
          "): " + e.what());
    }
    running_ = true;
    // Vehicles already there (plug-in mode) are read like the ones that depart later.
    for (const std::string& id : sumo::Vehicle::getIDList()) subscribe(id);
  }

  void close() override {
    if (!running_) return;
    running_ = false;
    try {
      sumo::Simulation::close();
    } catch (const std::exception&) {
      // Closing a connection SUMO already dropped is not an error worth reporting.
    }
  }

  StepEvents step() override {
    sumo::Simulation::step();
    for (const std::string& id : sumo::Simulation::getDepartedIDList()) subscribe(id);
    StepEvents ev;
    ev.arrived = sumo::Simulation::getArrivedIDList();
    ev.teleported = sumo::Simulation::getStartingTeleportIDList();
    ev.colliding = sumo::Simulation::getCollidingVehiclesIDList();
    return ev;
  }

  double time_s() override {
    return sumo::Simulation::getTime();
  }

  std::vector<LaneInfo> lanes(const std::string& edge_id) override {
    std::vector<LaneInfo> out;
    const int n = sumo::Edge::getLaneNumber(edge_id);
    for (int i = 0; i < n; ++i) {
      LaneInfo lane;
      lane.id = edge_id + "_" + std::to_string(i);
      lane.index = i;
      lane.max_speed_mps = sumo::Lane::getMaxSpeed(lane.id);
      lane.length_m = sumo::Lane::getLength(lane.id);
      lane.width_m = sumo::Lane::getWidth(lane.id);
      for (const auto& p : sumo::Lane::getShape(lane.id).value) lane.shape_m.emplace_back(p.x, p.y);
      out.push_back(std::move(lane));
    }
    return out;
  }

  void defineVehicleType(const VehicleTypeSpec& spec) override {
    sumo::VehicleType::copy("DEFAULT_VEHTYPE", spec.id);
    sumo::VehicleType::setLength(spec.id, spec.length_m);
    sumo::VehicleType::setWidth(spec.id, spec.width_m);
    sumo::VehicleType::setHeight(spec.id, spec.height_m);
    sumo::VehicleType::setMaxSpeed(spec.id, spec.max_speed_mps);
    sumo::VehicleType::setMinGap(spec.id, spec.min_gap_m);
    sumo::VehicleType::setShapeClass(spec.id, spec.shape);
    if (spec.exact_speed) {
      sumo::VehicleType::setSpeedFactor(spec.id, 1.0);
      sumo::VehicleType::setSpeedDeviation(spec.id, 0.0);
    }
    lane_changes_[spec.id] = spec.lane_changes;
  }

  void defineRoute(const std::string& route_id, const std::vector<std::string>& edges) override {
    sumo::Route::add(route_id, edges);
  }

  void addVehicle(const std::string& id, const std::string& route_id, const std::string& type_id,
                  int lane, double pos_m, double speed_mps) override {
    // A negative speed inserts at the fastest safe speed ("max").
    sumo::Vehicle::add(id, route_id, type_id, "now", std::to_string(lane), std::to_string(pos_m),
                       speed_mps < 0.0 ? std::string("max") : std::to_string(speed_mps));
    const auto it = lane_changes_.find(type_id);
    // No lane changes of its own; TraCI requests (random lane changes) respect the gaps of
    // others (bits 8-9 = 2). Without requests this behaves as mode 0.
    if (it != lane_changes_.end() && !it->second) sumo::Vehicle::setLaneChangeMode(id, 512);
  }

  void setVehicleColor(const std::string& id, const std::array<int, 4>& rgba) override {
    sumo::Vehicle::setColor(id, libsumo::TraCIColor(rgba[0], rgba[1], rgba[2], rgba[3]));
  }

  void addPoi(const std::string& id, const Eigen::Vector2d& position_m,
              const std::array<int, 4>& rgba, const std::string& type) override {
    sumo::POI::add(id, position_m.x(), position_m.y(),
                   libsumo::TraCIColor(rgba[0], rgba[1], rgba[2], rgba[3]), type, /*layer=*/10, "",
                   /*width=*/3.0, /*height=*/3.0);
  }

  void removeVehicle(const std::string& id) override {
    // libsumo would otherwise fail the next step on the removed vehicle's subscription.
    sumo::Vehicle::unsubscribe(id);
    sumo::Vehicle::remove(id);
  }

  bool hasVehicle(const std::string& id) override {
    const std::vector<std::string> ids = sumo::Vehicle::getIDList();
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  }

  void readVehicles(std::vector<TrafficVehicle>* out) override {
    out->clear();
    const libsumo::SubscriptionResults all = sumo::Vehicle::getAllSubscriptionResults();
    for (const auto& [id, vars] : all) {  // std::map: sorted by id
      TrafficVehicle v;
      v.id = id;
      const auto* pos =
          dynamic_cast<const libsumo::TraCIPosition*>(vars.at(libsumo::VAR_POSITION).get());
      const auto* angle =
          dynamic_cast<const libsumo::TraCIDouble*>(vars.at(libsumo::VAR_ANGLE).get());
      const auto* speed =
          dynamic_cast<const libsumo::TraCIDouble*>(vars.at(libsumo::VAR_SPEED).get());
      const auto* lane =
          dynamic_cast<const libsumo::TraCIInt*>(vars.at(libsumo::VAR_LANE_INDEX).get());
      const auto* type =
          dynamic_cast<const libsumo::TraCIString*>(vars.at(libsumo::VAR_TYPE).get());
      if (!pos || !angle || !speed || !lane || !type)
        throw std::runtime_error("SUMO returned an unexpected subscription result for " + id);
      v.type = type->value;
      const TypeSize& size = typeSize(v.type);
      v.length_m = size.length_m;
      v.width_m = size.width_m;
      v.height_m = size.height_m;
      v.heading_rad = SumoFrame::headingFromSumoAngle(angle->value);
      v.center_m = SumoFrame::centerFromFrontBumper(Eigen::Vector2d(pos->x, pos->y), v.heading_rad,
                                                    v.length_m);
      v.speed_mps = speed->value;
      v.lane_index = lane->value;
      out->push_back(std::move(v));
    }
  }

  LeaderInfo leader(const std::string& id, double look_ahead_m) override {
    LeaderInfo info;
    const std::pair<std::string, double> l = sumo::Vehicle::getLeader(id, look_ahead_m);
    if (l.first.empty()) return info;
    info.exists = true;
    info.id = l.first;
    info.gap_m = l.second;
    info.speed_mps = sumo::Vehicle::getSpeed(l.first);
    info.max_decel_mps2 = sumo::Vehicle::getDecel(l.first);
    return info;
  }

  double followSpeed(const std::string& id, double speed_mps, const LeaderInfo& l) override {
    return sumo::Vehicle::getFollowSpeed(id, speed_mps, l.gap_m, l.speed_mps, l.max_decel_mps2,
                                         l.id);
  }

  double allowedSpeed(const std::string& id) override {
    return sumo::Vehicle::getAllowedSpeed(id);
  }
  SignalAhead nextSignal(const std::string& id, double look_ahead_m) override {
    SignalAhead s;
    for (const auto& tls : sumo::Vehicle::getNextTLS(id)) {
      if (tls.dist > look_ahead_m) break;  // in driving order
      s.exists = true;
      s.distance_m = tls.dist;
      s.state = tls.state;
      break;
    }
    return s;
  }
  double stopSpeed(const std::string& id, double speed_mps, double gap_m) override {
    return sumo::Vehicle::getStopSpeed(id, speed_mps, gap_m);
  }
  void changeLane(const std::string& id, int lane, double duration_s) override {
    sumo::Vehicle::changeLane(id, lane, duration_s);
  }

  void moveVehicle(const std::string& id, const Eigen::Vector2d& center_m, double heading_rad,
                   double length_m, double speed_mps) override {
    const Eigen::Vector2d front = SumoFrame::frontBumperFromCenter(center_m, heading_rad, length_m);
    sumo::Vehicle::setSpeed(id, speed_mps);
    // keepRoute = 2: free placement off the lane centre; SUMO still maps the vehicle onto its
    // lane, so the others keep reacting to it.
    sumo::Vehicle::moveToXY(id, "", -1, front.x(), front.y(),
                            SumoFrame::sumoAngleFromHeading(heading_rad), /*keepRoute=*/2);
  }

 private:
  struct TypeSize {
    double length_m, width_m, height_m;
  };

  void subscribe(const std::string& id) {
    sumo::Vehicle::subscribe(id, {libsumo::VAR_POSITION, libsumo::VAR_ANGLE, libsumo::VAR_SPEED,
                                  libsumo::VAR_LANE_INDEX, libsumo::VAR_TYPE});
  }

  const TypeSize& typeSize(const std::string& type) {
    auto it = sizes_.find(type);
    if (it == sizes_.end()) {
      it = sizes_
               .emplace(type, TypeSize{sumo::VehicleType::getLength(type),
                                       sumo::VehicleType::getWidth(type),
                                       sumo::VehicleType::getHeight(type)})
               .first;
    }
    return it->second;
  }

  bool running_ = false;
  bool joined_ = false;
  std::map<std::string, TypeSize> sizes_;
  std::map<std::string, bool> lane_changes_;
};

}  // namespace
}  // namespace canyon::cosim
