#include "cosim/sumo/CoSimulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "cosim/config/EgoRoute.h"
#include "cosim/config/SeedSequence.h"
#include "cosim/sumo/InitialPlacement.h"
#include "cosim/sumo/SumoFrame.h"
#include "tracker/common/Stopwatch.h"

namespace canyon::cosim {
namespace {

constexpr const char* kRouteId = "canyon_route";
constexpr const char* kEgoRouteId = "canyon_ego_route";
constexpr const char* kEgoType = "ego";
constexpr double kLeaderLookAhead_m = 150.0;
// How long a random lane-change request stays active (SUMO waits for a gap meanwhile) and the
// vehicle then keeps the new lane [s].
constexpr double kLaneChangeHold_s = 5.0;

// Stop lines are approached to this gap, m.
constexpr double kStopLineGap_m = 1.0;

// A driver's rule at a signal: stop at red (and red-yellow); at yellow only when the stop line is
// farther than the braking distance at `decel_mps2`; go on at green and at unsignalled links.
bool mustStopAt(const SignalAhead& signal, double speed_mps, double decel_mps2) {
  switch (signal.state) {
    case 'r':
    case 'R':
    case 'u':
      return true;
    case 'y':
    case 'Y':
      return signal.distance_m > speed_mps * speed_mps / (2.0 * decel_mps2);
    default:
      return false;
  }
}

bool contains(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

}  // namespace

const char* toString(RunEnd end) {
  switch (end) {
    case RunEnd::kRunning:
      return "running";
    case RunEnd::kCompleted:
      return "completed";
    case RunEnd::kEgoArrived:
      return "ego_reached_road_end";
    case RunEnd::kEgoRemoved:
      return "ego_removed";
    case RunEnd::kEgoTeleported:
      return "ego_teleported";
    case RunEnd::kEgoCollided:
      return "ego_collided";
  }
  return "unknown";
}

CoSimulation::CoSimulation(const CosimConfig& config, std::unique_ptr<TrafficBackend> backend)
    : config_(config),
      backend_(std::move(backend)),
      traffic_rng_(streamSeed(config.run.seed, kTrafficStream)),
      lane_change_rng_(streamSeed(config.run.seed, kTrafficStream, /*index=*/1)) {
  num_steps_ = static_cast<int>(std::lround(config_.run.duration_s / config_.run.dt_s));
}

CoSimulation::~CoSimulation() {
  backend_->close();
}

void CoSimulation::start() {
  SumoOptions sumo = config_.sumo;
  const TrafficOptions& traffic = config_.traffic;
  if (config_.sumo.connect.empty() &&
      (traffic.lane_changes || traffic.lane_change_rate_per_s > 0.0))
    sumo.lane_change_duration_s = traffic.lane_change_duration_s;
  backend_->start(config_.scenario, config_.run, sumo);
  const std::vector<std::string> route = config_.scenario.routeEdges();
  // The traffic enters on the route's first edge and follows the route.
  lanes_ = backend_->lanes(route.front());
  if (config_.ego.lane >= static_cast<int>(lanes_.size()))
    throw std::runtime_error("ego.lane = " + std::to_string(config_.ego.lane) + ": edge '" +
                             route.front() + "' has lanes 0.." + std::to_string(lanes_.size() - 1));
  // The ego's lane over the whole route (the net's connections and internal lanes) and its
  // start's arc length along it.
  route_lane_ = egoRouteLane(config_);
  ego_lane_.emplace(route_lane_.shape_m);
  start_s_m_ = std::clamp(egoStartS(config_, route_lane_), 0.0, ego_lane_->length());
  const bool own_traffic = config_.sumo.connect.empty();
  const TrafficOptions& t = config_.traffic;
  if (own_traffic) {
    // The route's own traffic fills the lanes of its first edge that drive it: a vehicle on
    // another lane (w_in's right-turn and straight lane, say) could never reach the route's end.
    own_lane_.assign(lanes_.size(), false);
    for (int index : lanesDrivingRoute(config_.scenario.net_file, route, "scenario.route"))
      if (index < static_cast<int>(own_lane_.size())) own_lane_[index] = true;
    backend_->defineRoute(kRouteId, route);
    backend_->defineVehicleType({"car", t.car_length_m, t.car_width_m, t.car_height_m, 50.0,
                                 t.min_gap_m, "passenger", t.lane_changes});
    backend_->defineVehicleType({"truck", t.truck_length_m, t.truck_width_m, t.truck_height_m, 50.0,
                                 t.min_gap_m, "truck", t.lane_changes});
    placeInitialTraffic();
    if (!t.cross_routes.empty()) {
      cross_traffic_.emplace(parseCrossRoutes(t.cross_routes), t,
                             streamSeed(config_.run.seed, kTrafficStream, /*index=*/2));
      cross_traffic_->start(backend_.get(), config_.scenario.net_file, route);
    }
  }
  // SUMO inserts the ego on the route edge holding its start (checkEgoOnRoad: not in a
  // junction), with the rest of the route.
  const RouteLanePiece& start_piece = route_lane_.pieceAt(start_s_m_);
  const auto start_edge = std::find(route.begin(), route.end(), start_piece.edge_id);
  backend_->defineRoute(kEgoRouteId, std::vector<std::string>(start_edge, route.end()));
  const EgoOptions& e = config_.ego;
  backend_->defineVehicleType({kEgoType, e.length_m, e.width_m, e.height_m, e.speed_kmh / 3.6,
                               t.min_gap_m, "passenger", false, true});

  const int warmup_steps = static_cast<int>(std::lround(config_.run.warmup_s / config_.run.dt_s));
  for (int i = 0; i < warmup_steps; ++i) {
    // The ego's lane gets no inflow before the ego is in: an entering vehicle could take the
    // ego's start when it lies near the upstream end.
    if (own_traffic) insertInflow(/*ego_lane_too=*/false);
    if (cross_traffic_) cross_traffic_->insertInflow(backend_.get());
    backend_->step();
  }

  // The ego starts on its lane's centreline at arc length start_s_m_ along the route.
  const double s0 = start_s_m_;
  backend_->addVehicle(kEgoId, kEgoRouteId, kEgoType, start_piece.lane_index,
                       SumoFrame::frontBumperLanePosition(s0 - start_piece.s_begin_m, e.length_m),
                       -1.0);
  if (own_traffic) insertInflow(/*ego_lane_too=*/false);
  if (cross_traffic_) cross_traffic_->insertInflow(backend_.get());
  backend_->step();
  if (!backend_->hasVehicle(kEgoId) && own_traffic) {
    // SUMO keeps the refused ego waiting and tries again at the next step.
    ego_insertion_cleared_ = clearEgoInsertionGap(s0);
    backend_->step();
  }
  if (!backend_->hasVehicle(kEgoId))
    throw std::runtime_error("SUMO could not insert the ego on lane '" + start_piece.lane_id +
                             "' at s = " + std::to_string(s0) +
                             " m along the route (occupied or outside the lane; try another "
                             "ego.start_s_m)");

  // Seen in sumo-gui: the ego in red among the default yellow, the BS as a blue point.
  backend_->setVehicleColor(kEgoId, {230, 20, 20, 255});
  if (own_traffic)
    backend_->addPoi("bs", config_.bs.position_world_m.head<2>(), {0, 90, 255, 255},
                     "base station");
  readTraffic();
  for (const TrafficVehicle& v : all_)
    if (v.id == kEgoId) ego_speed_mps_ = v.speed_mps;

  // With a pre-roll the driver has been driving for driver.preroll_s at the desired speed: it
  // starts that far upstream (the lane extends straight before its start) and arrives near s0
  // in its stationary wander, a few centimetres short of s0 along the lane.
  const double dt_s = config_.run.dt_s, preroll_speed_mps = e.speed_kmh / 3.6;
  const int preroll_steps = static_cast<int>(std::lround(config_.driver_preroll_s / dt_s));
  const double s_driver = s0 - preroll_speed_mps * dt_s * preroll_steps;
  driver::VehiclePose2 pose;
  pose.position_m = ego_lane_->pointAt(s_driver);
  pose.heading_rad = ego_lane_->headingAt(s_driver);
  driver_.emplace(config_.driver, *ego_lane_, streamSeed(config_.run.seed, kDriverStream), pose);
  for (int i = 0; i < preroll_steps; ++i) driver_->step(preroll_speed_mps, dt_s);
  pose = driver_->pose();
  // Put SUMO's ego exactly on the driver's pose before step 0 is read.
  backend_->moveVehicle(kEgoId, pose.position_m, pose.heading_rad, e.length_m, ego_speed_mps_);
  backend_->step();
  readTraffic();
  ego_.step = 0;
  updateEgoState();
}

int CoSimulation::clearEgoInsertionGap(double s0_m) {
  // SUMO refuses a start with a vehicle too close ahead, or a follower faster than the ego that
  // could not brake behind it. The rule (docs/sweeps.md, traffic.ego_clearance_m): remove the
  // background vehicles of the ego's lane whose gap to the ego is under the clearance ahead, or
  // under the clearance plus the follower's braking distance to the ego's desired speed behind.
  constexpr double kFollowerDecel_mps2 = 4.0;  // SUMO's default truck decel (cars: 4.5)
  std::vector<TrafficVehicle> vehicles;
  backend_->readVehicles(&vehicles);
  const double half_m = 0.5 * config_.ego.length_m;
  const double v_ego_mps = config_.ego.speed_kmh / 3.6;
  const double clearance_m = config_.traffic.ego_clearance_m;
  int removed = 0;
  for (const TrafficVehicle& v : vehicles) {
    // The ego route's own traffic only: a crossing vehicle is on another edge.
    if (v.id == kEgoId || v.lane_index != config_.ego.lane || CrossTraffic::owns(v.id)) continue;
    const double s_m = ego_lane_->project(v.center_m).s_m;
    const double brake_m = std::max(
        0.0, (v.speed_mps * v.speed_mps - v_ego_mps * v_ego_mps) / (2.0 * kFollowerDecel_mps2));
    const bool ahead = s_m >= s0_m;
    const double gap_m = ahead ? (s_m - 0.5 * v.length_m) - (s0_m + half_m)
                               : (s0_m - half_m) - (s_m + 0.5 * v.length_m);
    if (gap_m < (ahead ? clearance_m : clearance_m + brake_m)) {
      backend_->removeVehicle(v.id);
      ++removed;
    }
  }
  return removed;
}

void CoSimulation::placeInitialTraffic() {
  // Each lane starts filled at the configured density, vehicles at jittered even spacing with a
  // free stretch around the ego's start on its lane, all at their lane's speed.
  const TrafficOptions& t = config_.traffic;
  for (const LaneInfo& lane : lanes_) {
    if (!own_lane_[lane.index]) continue;
    placeInitialVehicles(lane, t, &traffic_rng_, [&](const std::string& type, double front) {
      const double length = type == "truck" ? t.truck_length_m : t.car_length_m;
      if (lane.index == config_.ego.lane) {
        // Keep the stretch the ego will be inserted into free at insertion time (the traffic
        // moves on at the lane speed during the warm-up).
        const double shift_m = lane.max_speed_mps * config_.run.warmup_s;
        const double ego_front =
            SumoFrame::frontBumperLanePosition(start_s_m_, config_.ego.length_m) - shift_m;
        if (front > ego_front - config_.ego.length_m - t.ego_clearance_m &&
            front - length < ego_front + t.ego_clearance_m)
          return false;
      }
      backend_->addVehicle("bg" + std::to_string(next_vehicle_++), kRouteId, type, lane.index,
                           front, -1.0);
      return true;
    });
  }
  std::exponential_distribution<double> unit_exp(1.0);
  next_inflow_s_.clear();
  for (const LaneInfo& lane : lanes_) {
    const double rate_per_s = t.density_veh_per_km_per_lane / 1000.0 * lane.max_speed_mps;
    next_inflow_s_.push_back(
        rate_per_s > 0 && own_lane_[lane.index] ? unit_exp(traffic_rng_) / rate_per_s : 1e300);
  }
}

void CoSimulation::insertInflow(bool ego_lane_too) {
  // Poisson arrivals at the upstream end keep each lane's density (flow = density * speed).
  const double now = backend_->time_s();
  std::exponential_distribution<double> unit_exp(1.0);
  for (const LaneInfo& lane : lanes_) {
    const double rate_per_s =
        config_.traffic.density_veh_per_km_per_lane / 1000.0 * lane.max_speed_mps;
    double& next = next_inflow_s_[lane.index];
    const bool skip = !ego_lane_too && lane.index == config_.ego.lane;
    while (next <= now) {
      const std::string type = drawType();  // drawn either way: the stream does not shift
      if (skip) {
        next += unit_exp(traffic_rng_) / rate_per_s;
        continue;
      }
      backend_->addVehicle("bg" + std::to_string(next_vehicle_++), kRouteId, type, lane.index, 0.0,
                           -1.0);
      next += unit_exp(traffic_rng_) / rate_per_s;
    }
  }
}

void CoSimulation::requestRandomLaneChanges() {
  // A Poisson process per background vehicle: P(request in one step) = 1 - exp(-rate * dt);
  // the target is a neighbouring lane, left or right with equal odds (the other one at the
  // road's edge). Two draws per vehicle and step whatever happens, in id order: reproducible.
  const double rate = config_.traffic.lane_change_rate_per_s;
  if (rate <= 0.0) return;
  const double p = 1.0 - std::exp(-rate * config_.run.dt_s);
  const int num_lanes = static_cast<int>(lanes_.size());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const TrafficVehicle& v : others_) {
    const bool request = u(lane_change_rng_) < p;
    const int side = u(lane_change_rng_) < 0.5 ? 1 : -1;
    // Crossing vehicles drive other edges, whose lanes these indices do not count.
    if (!request || v.lane_index < 0 || CrossTraffic::owns(v.id)) continue;
    int target = v.lane_index + side;
    if (target < 0 || target >= num_lanes) target = v.lane_index - side;
    if (target < 0 || target >= num_lanes) continue;
    backend_->changeLane(v.id, target, kLaneChangeHold_s);
  }
}

std::string CoSimulation::drawType() {
  return drawVehicleType(config_.traffic, &traffic_rng_);
}

void CoSimulation::readTraffic() {
  backend_->readVehicles(&all_);
  others_.clear();
  for (const TrafficVehicle& v : all_) {
    if (v.id == kEgoId) {
      ego_.lane_index = v.lane_index;
    } else {
      others_.push_back(v);
    }
  }
}

double CoSimulation::nextEgoSpeed() {
  // SUMO's car-following model decides the speed (safe speed behind the leader, lane limit);
  // the ego's acceleration and braking limits smooth it.
  double target = std::min(config_.ego.speed_kmh / 3.6, backend_->allowedSpeed(kEgoId));
  const LeaderInfo leader = backend_->leader(kEgoId, kLeaderLookAhead_m);
  if (leader.exists)
    target = std::min(target, backend_->followSpeed(kEgoId, ego_speed_mps_, leader));
  if (config_.ego.obey_signals) {
    const SignalAhead signal = backend_->nextSignal(kEgoId, kLeaderLookAhead_m);
    if (signal.exists && mustStopAt(signal, ego_speed_mps_, config_.ego.decel_mps2))
      target =
          std::min(target, backend_->stopSpeed(kEgoId, ego_speed_mps_,
                                               std::max(0.0, signal.distance_m - kStopLineGap_m)));
  }
  const double dt = config_.run.dt_s;
  return std::clamp(target, std::max(0.0, ego_speed_mps_ - config_.ego.decel_mps2 * dt),
                    ego_speed_mps_ + config_.ego.accel_mps2 * dt);
}

void CoSimulation::updateEgoState() {
  ego_.time_s = backend_->time_s();
  ego_.pose = driver_->pose();
  ego_.speed_mps = ego_speed_mps_;
  const driver::LaneProjection p = ego_lane_->project(ego_.pose.position_m);
  ego_.lateral_offset_m = p.lateral_m;
  ego_.heading_deviation_rad = driver::wrapAngle(ego_.pose.heading_rad - p.tangent_heading_rad);
  ego_.bearing_error_rad = driver_->bearingError();
  ego_.compensation = driver_->compensation();
  ego_.steer_rate_radps = driver_->steerRate();
}

bool CoSimulation::advance() {
  if (end_ != RunEnd::kRunning) return false;
  if (ego_.step + 1 >= num_steps_) {
    end_ = RunEnd::kCompleted;
    return false;
  }
  auto t0 = std::chrono::steady_clock::now();
  const driver::VehiclePose2 next = driver_->step(ego_speed_mps_, config_.run.dt_s);
  last_driver_ms_ = tracker::msSince(t0);
  // moveToXY (keepRoute = 2) would carry the ego off the end of the network without SUMO
  // noticing: the run ends when its front bumper passes the end of its lane.
  if (SumoFrame::frontBumperLanePosition(ego_lane_->project(next.position_m).s_m,
                                         config_.ego.length_m) > ego_lane_->length()) {
    end_ = RunEnd::kEgoArrived;
    end_message_ =
        "the ego reached the end of its lane at t = " + std::to_string(backend_->time_s()) + " s";
    return false;
  }

  t0 = std::chrono::steady_clock::now();
  const double next_speed = nextEgoSpeed();
  backend_->moveVehicle(kEgoId, next.position_m, next.heading_rad, config_.ego.length_m,
                        next_speed);
  if (config_.sumo.connect.empty()) {
    insertInflow();
    if (cross_traffic_) cross_traffic_->insertInflow(backend_.get());
    requestRandomLaneChanges();
  }
  const StepEvents ev = backend_->step();
  ego_speed_mps_ = next_speed;
  // The loop ends the run itself before the ego reaches the end of its lane, so an arrival
  // reported by SUMO is a removal (by SUMO or by another TraCI client).
  if (contains(ev.arrived, kEgoId)) {
    end_ = RunEnd::kEgoRemoved;
    end_message_ = "SUMO removed the ego at t = " + std::to_string(backend_->time_s()) + " s";
  } else if (contains(ev.teleported, kEgoId)) {
    end_ = RunEnd::kEgoTeleported;
    end_message_ = "SUMO teleported the ego at t = " + std::to_string(backend_->time_s()) + " s";
  } else if (contains(ev.colliding, kEgoId)) {
    end_ = RunEnd::kEgoCollided;
    end_message_ = "the ego collided at t = " + std::to_string(backend_->time_s()) + " s";
  }
  readTraffic();
  const bool present =
      std::any_of(all_.begin(), all_.end(), [](const TrafficVehicle& v) { return v.id == kEgoId; });
  if (end_ == RunEnd::kRunning && !present) {
    end_ = RunEnd::kEgoRemoved;
    end_message_ = "SUMO removed the ego at t = " + std::to_string(backend_->time_s()) + " s";
  }
  last_sumo_ms_ = tracker::msSince(t0);
  if (end_ != RunEnd::kRunning) return false;
  ++ego_.step;
  updateEgoState();
  return true;
}

}  // namespace canyon::cosim
