#include "cosim/config/CosimConfig.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "cosim/config/EgoRoute.h"
#include "cosim/config/PlausibleRegion.h"
#include "cosim/config/SeedSequence.h"
#include "cosim/sumo/CrossTraffic.h"
#include "cosim/sumo/NetFile.h"
#include "driver_model/LanePolyline.h"

namespace canyon::cosim {

namespace {
std::vector<std::pair<std::string, channel::MaterialId>> materialChoices() {
  std::vector<std::pair<std::string, channel::MaterialId>> out;
  for (int i = 0; i < channel::kNumMaterials; ++i) {
    const auto id = static_cast<channel::MaterialId>(i);
    out.emplace_back(std::string(channel::materialName(id)), id);
  }
  return out;
}

const std::vector<std::pair<std::string, channel::ElementPattern>> kPatternChoices = {
    {"isotropic", channel::ElementPattern::kIsotropic},
    {"3gpp38901", channel::ElementPattern::k3gpp38901},
    {"3gpp38901_on_body", channel::ElementPattern::k3gpp38901OnBody}};
const std::vector<std::pair<std::string, radio::AcquisitionTiming>> kAcquisitionTimingChoices = {
    {"detected", radio::AcquisitionTiming::kDetected},
    {"true_for_evaluation", radio::AcquisitionTiming::kTrueForEvaluation}};
/// The SUMO the libtraci backend starts can be found (else SUMO's client waits a minute for a
/// connection that never comes).
void checkSumoBinary(const CosimConfig& c) {
  if (c.sumo.backend != "libtraci" || !c.sumo.connect.empty()) return;
  const std::string& b = c.sumo.binary;
  auto executable = [](const std::string& p) { return ::access(p.c_str(), X_OK) == 0; };
  if (b.find('/') != std::string::npos) {
    if (executable(b)) return;
  } else if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t start = 0; start <= dirs.size();) {
      const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
      const std::string dir = dirs.substr(start, colon - start);
      if (executable((dir.empty() ? "." : dir) + "/" + b)) return;
      start = colon + 1;
    }
  }
  throw ConfigError("sumo.binary = '" + b +
                    "': no such executable (on PATH); allowed: a SUMO binary such as sumo or "
                    "sumo-gui (Debian package sumo)");
}

}  // namespace

bool BsSectorOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(az_max_deg > 0.0 && az_max_deg <= 90.0))
    return fail("bs.sector_az_max_deg = " + std::to_string(az_max_deg) + ": allowed (0, 90]");
  if (!(el_min_deg >= -90.0 && el_min_deg < el_max_deg))
    return fail("bs.sector_el_min_deg = " + std::to_string(el_min_deg) +
                ": allowed [-90, bs.sector_el_max_deg)");
  if (!(el_max_deg <= 90.0))
    return fail("bs.sector_el_max_deg = " + std::to_string(el_max_deg) + ": allowed (el_min, 90]");
  return true;
}

radio::InitialAccessBeamOptions BsSectorOptions::beamOptions() const {
  radio::InitialAccessBeamOptions o;
  o.bs_az_max_rad = canyon::degToRad(az_max_deg);
  o.bs_el_min_rad = canyon::degToRad(el_min_deg);
  o.bs_el_max_rad = canyon::degToRad(el_max_deg);
  return o;
}

bool CosimConfig::IsValid(std::string* why) const {
  if (!scenario.IsValid(why) || !run.IsValid(why) || !sumo.IsValid(why) || !traffic.IsValid(why) ||
      !ego.IsValid(why) || !bs_sector.IsValid(why))
    return false;
  std::string sub_why;
  if (!raytrace.IsValid(&sub_why)) {
    if (why) *why = "raytrace: " + sub_why;
    return false;
  }
  if (bs.shape.columns < 1 || bs.shape.rows < 1 || ego_arrays.shape.columns < 1 ||
      ego_arrays.shape.rows < 1) {
    if (why) *why = "bs/ego_arrays columns and rows: allowed >= 1";
    return false;
  }
  if (!radio.IsValid(&sub_why)) {
    if (why) *why = "radio: " + sub_why;
    return false;
  }
  if (!odometry.IsValid(&sub_why)) {
    if (why) *why = sub_why;
    return false;
  }
  if (tracker.enabled && tracker.orientation == "estimated" && tracker.vochat_model.empty()) {
    if (why)
      *why =
          "tracker.orientation = estimated needs tracker.vochat_model (a VO-ChAT model from "
          "`cosim train vo`); or choose the evaluation modes true_for_evaluation / none";
    return false;
  }
  std::string driver_why;
  if (!driver.IsValid(&driver_why)) {
    if (why) *why = "driver: " + driver_why;
    return false;
  }
  return true;
}

ConfigSchema makeConfigSchema(CosimConfig* c) {
  using R = ConfigSchema::Range;
  ConfigSchema s;
  s.addPath("scenario.net_file", &c->scenario.net_file, "SUMO network (.net.xml)");
  s.addPath("scenario.buildings_file", &c->scenario.buildings_file,
            "building polygons with height and material (SUMO additional file)");
  s.addString("scenario.edge_id", &c->scenario.edge_id,
              "edge the traffic and the ego drive on when scenario.route is empty");
  s.addStringList("scenario.route", &c->scenario.route,
                  "the ego's (and the traffic's) route edges in order, joined through the "
                  "junctions' internal lanes (empty: scenario.edge_id alone)");
  s.addDouble("scenario.building_level_height_m", &c->scenario.building_tags.level_height_m,
              "height of one storey of a building tagged building:levels (OpenStreetMap) [m]",
              R{1e-3, 10});
  s.addDouble("scenario.building_default_height_m", &c->scenario.building_tags.default_height_m,
              "height of a building that no height, building:height or building:levels tag "
              "gives one [m] (0: none, such a building is an error)",
              R{0, 1000});

  s.addDouble("run.duration_s", &c->run.duration_s, "simulated time after the ego appears [s]",
              R{1e-3, 3600});
  s.addDouble("run.dt_s", &c->run.dt_s, "step length [s]", R{1e-3, 1.0});
  s.addDouble("run.warmup_s", &c->run.warmup_s, "SUMO time before the ego is inserted [s]",
              R{0, 600});
  s.addUint64("run.seed", &c->run.seed, "seed of SUMO, traffic and every random draw");
  s.addInt("run.threads", &c->run.threads,
           "threads of the per-array stages, radio and F-MOMP (0: OMP_NUM_THREADS, else the "
           "cores); results do not depend on it",
           R{0, 256});

  s.addChoice("sumo.backend", &c->sumo.backend, "traffic backend", {"libsumo", "libtraci"});
  s.addString("sumo.binary", &c->sumo.binary, "SUMO binary the libtraci backend starts");
  s.addString("sumo.connect", &c->sumo.connect,
              "libtraci: join a running SUMO at host:port (empty: start one)");
  s.addInt("sumo.client_order", &c->sumo.client_order, "TraCI client order", R{1, 64});
  s.addInt("sumo.port", &c->sumo.port, "port for the started SUMO (0: any free port)", R{0, 65535});
  s.addString("sumo.extra_args", &c->sumo.extra_args,
              "more SUMO arguments, space-separated (e.g. --gui-settings-file FILE --delay 20)");

  s.addDouble("traffic.density_veh_per_km_per_lane", &c->traffic.density_veh_per_km_per_lane,
              "background traffic density per lane [veh/km]", R{0, 150});
  s.addDouble("traffic.truck_share", &c->traffic.truck_share, "fraction of trucks", R{0, 1});
  s.addDouble("traffic.car_length_m", &c->traffic.car_length_m, "car length [m]", R{1, 30});
  s.addDouble("traffic.car_width_m", &c->traffic.car_width_m, "car width [m]", R{0.5, 5});
  s.addDouble("traffic.car_height_m", &c->traffic.car_height_m, "car height [m]", R{0.5, 5});
  s.addDouble("traffic.truck_length_m", &c->traffic.truck_length_m, "truck length [m]", R{1, 30});
  s.addDouble("traffic.truck_width_m", &c->traffic.truck_width_m, "truck width [m]", R{0.5, 5});
  s.addDouble("traffic.truck_height_m", &c->traffic.truck_height_m, "truck height [m]", R{0.5, 6});
  s.addDouble("traffic.min_gap_m", &c->traffic.min_gap_m, "SUMO minGap [m]", R{0, 50});
  s.addBool("traffic.lane_changes", &c->traffic.lane_changes,
            "background vehicles may change lanes");
  s.addDouble("traffic.lane_change_rate_per_s", &c->traffic.lane_change_rate_per_s,
              "random lane changes: rate per background vehicle [1/s] (0 = none)", R{0, 1});
  s.addDouble("traffic.lane_change_duration_s", &c->traffic.lane_change_duration_s,
              "duration of a background lane change when any are on [s] (0 = one step)", R{0, 10});
  s.addDouble("traffic.ego_clearance_m", &c->traffic.ego_clearance_m,
              "free distance around the ego's start on its lane [m]", R{0, 200});
  s.addString("traffic.cross_routes", &c->traffic.cross_routes,
              "traffic on other routes of the map, at the same density: routes separated by "
              "commas, a route's edges by spaces, e.g. 'n_in s_out, e_in w_out' (empty: none)");

  s.addInt("ego.lane", &c->ego.lane, "ego lane index (0 = rightmost)", R{0, 15});
  s.addOptionalDouble("ego.start_s_m", &c->ego.start_s_m,
                      "arc length of the ego's centre along its route lane at the first step [m] "
                      "(give this or ego.start_x_m)");
  s.addOptionalDouble("ego.start_x_m", &c->ego.start_x_m,
                      "x of the ego's centre at the first step [m]: ego.start_s_m's alias on a "
                      "straight single-edge road along +x");
  s.addDouble("ego.speed_kmh", &c->ego.speed_kmh, "ego desired speed [km/h]", R{1, 200});
  s.addBool("ego.obey_signals", &c->ego.obey_signals,
            "the ego stops at the net's red lights (and yellow ones it can stop before); false: "
            "drives through them");
  s.addDouble("ego.length_m", &c->ego.length_m, "ego length [m]", R{1, 30});
  s.addDouble("ego.width_m", &c->ego.width_m, "ego width [m]", R{0.5, 5});
  s.addDouble("ego.height_m", &c->ego.height_m, "ego height [m]", R{0.5, 5});
  s.addDouble("ego.accel_mps2", &c->ego.accel_mps2, "ego max acceleration [m/s^2]", R{0.1, 10});
  s.addDouble("ego.decel_mps2", &c->ego.decel_mps2, "ego max braking [m/s^2]", R{0.1, 15});

  {
    std::vector<std::string> names;
    for (const DriverProfile& p : driverProfiles()) names.push_back(p.name);
    s.addChoice("driver.profile", &c->driver_profile,
                "the driver's defaults: paper (fitted to the authors' trajectories) or smooth "
                "(docs/driver_model.md); the keys below set in a file win",
                names);
  }
  s.addDouble("driver.preroll_s", &c->driver_preroll_s,
              "time the ego has driven before step 0, so it starts in its stationary wander [s]",
              R{0, 60});
  s.addDouble("driver.lookahead_s", &c->driver.lookahead_s, "T_la look-ahead time [s]", R{1e-3, 5});
  s.addDouble("driver.gain_Ke", &c->driver.gain_Ke, "K_e driver gain", R{1e-6, 10});
  s.addDouble("driver.lead_Te_s", &c->driver.lead_Te_s, "T_e lead time [s]", R{0, 2});
  s.addDouble("driver.steer_rate_mean_radps", &c->driver.steer_rate_mean_radps,
              "mean steering rate w [rad/s]", R{1e-6, 10});
  s.addDouble("driver.steer_rate_sd_radps", &c->driver.steer_rate_sd_radps,
              "steering rate standard deviation [rad/s]", R{0, 10});
  s.addDouble("driver.control_noise_sd", &c->driver.control_noise_sd,
              "control noise n_delta standard deviation", R{0, 1});
  s.addDouble("driver.control_noise_corr_time_s", &c->driver.control_noise_corr_time_s,
              "control noise correlation time [s]", R{0, 60});
  s.addDouble("driver.neuromuscular_lag_s", &c->driver.neuromuscular_lag_s,
              "T_n first-order lag of the compensation delta [s]", R{0, 1});
  s.addDouble("driver.min_lookahead_m", &c->driver.min_lookahead_m, "floor on v*T_la [m]",
              R{1e-6, 50});
  s.addDouble("driver.full_steer_speed_mps", &c->driver.full_steer_speed_mps,
              "speed below which yaw fades out [m/s]", R{0, 10});

  s.addDouble("bs.x_m", &c->bs.position_world_m.x(), "BS array centre x [m]");
  s.addDouble("bs.y_m", &c->bs.position_world_m.y(), "BS array centre y [m]");
  s.addDouble("bs.z_m", &c->bs.position_world_m.z(), "BS array centre height [m]", R{0.1, 500});
  s.addDegrees("bs.boresight_az_deg", &c->bs.boresight_az_world_rad,
               "BS array facing, CCW from +x [deg]", R{-180, 180});
  s.addInt("bs.columns", &c->bs.shape.columns, "BS URA horizontal elements", R{1, 256});
  s.addInt("bs.rows", &c->bs.shape.rows, "BS URA vertical elements", R{1, 256});
  s.addDouble("bs.sector_az_max_deg", &c->bs_sector.az_max_deg,
              "BS sector: |azimuth| from the boresight at most [deg]", R{1e-6, 90});
  s.addDouble("bs.sector_el_min_deg", &c->bs_sector.el_min_deg,
              "BS sector: lowest elevation [deg] (< sector_el_max_deg)", R{-90, 90});
  s.addDouble("bs.sector_el_max_deg", &c->bs_sector.el_max_deg,
              "BS sector: highest elevation [deg]", R{-90, 90});

  s.addDouble("ego_arrays.height_m", &c->ego_arrays.height_m, "roof array height [m]", R{0.1, 10});
  s.addInt("ego_arrays.columns", &c->ego_arrays.shape.columns, "ego URA horizontal elements",
           R{1, 256});
  s.addInt("ego_arrays.rows", &c->ego_arrays.shape.rows, "ego URA vertical elements", R{1, 256});

  channel::ImageMethodTracerOptions& rt = c->raytrace;
  s.addInt("raytrace.max_order", &rt.max_order, "highest reflection order K", R{0, 3});
  s.addBool("raytrace.reflect_off_buildings", &rt.reflect_off_buildings,
            "building walls and roofs reflect");
  s.addBool("raytrace.reflect_off_ground", &rt.reflect_off_ground, "the ground reflects");
  s.addBool("raytrace.reflect_off_vehicles", &rt.reflect_off_vehicles,
            "other vehicles' bodies reflect");
  s.addEnum("raytrace.bs_pattern", &rt.bs_pattern, "BS element pattern", kPatternChoices);
  s.addEnum("raytrace.ego_pattern", &rt.ego_pattern, "ego element pattern", kPatternChoices);
  s.addEnum("raytrace.ground_material", &rt.ground_material, "ITU-R P.2040 ground material",
            materialChoices());
  s.addEnum("raytrace.vehicle_material", &rt.vehicle_material, "vehicle body material",
            materialChoices());
  s.addBool("raytrace.extrapolate_materials", &rt.extrapolate_materials,
            "use P.2040 power laws outside their frequency range");
  s.addDouble("raytrace.min_path_gain_db", &rt.min_path_gain_db,
              "drop paths weaker than this [dB] (-inf: keep all)",
              R{-std::numeric_limits<double>::infinity(), 0});
  s.addInt("raytrace.num_threads", &rt.num_threads, "OpenMP threads (0: default)", R{0, 256});
  s.addBool("raytrace.ego_body", &rt.ego_body,
            "the ego's body (ego.length_m x width_m x height_m, metal) blocks paths through it");
  s.addBool("raytrace.diffuse", &rt.diffuse,
            "diffuse scattering (effective roughness) off tiles of walls, roofs, ground, vehicles");
  s.addDouble("raytrace.tile_size_m", &rt.tile_size_m, "diffuse tile edge [m]", R{0.05, 20});
  s.addBool("raytrace.diffuse_two_hop", &rt.diffuse_two_hop,
            "also diffuse paths after one specular bounce on a static face");
  s.addDouble("raytrace.diffuse_min_gain_db", &rt.diffuse_min_gain_db,
              "drop diffuse paths weaker than this [dB]", R{-400, -1e-9});
  s.addInt("raytrace.diffuse_max_paths", &rt.diffuse_max_paths,
           "strongest diffuse paths kept per array", R{1, 4096});
  s.addDouble("raytrace.ground_scattering_s", &rt.ground_scattering.s,
              "ground's ER scattering coefficient S", R{0, 1});
  s.addInt("raytrace.ground_scattering_alpha_r", &rt.ground_scattering.alpha_r,
           "ground's ER lobe exponent alpha_R", R{0, channel::kMaxLobeExponent});
  s.addDouble("raytrace.vehicle_scattering_s", &rt.vehicle_scattering.s,
              "vehicles' ER scattering coefficient S", R{0, 1});
  s.addInt("raytrace.vehicle_scattering_alpha_r", &rt.vehicle_scattering.alpha_r,
           "vehicles' ER lobe exponent alpha_R", R{0, channel::kMaxLobeExponent});
  s.addDouble("raytrace.concrete_scattering_s", &rt.concrete_scattering.s,
              "concrete and brick buildings' ER scattering coefficient S", R{0, 1});
  s.addInt("raytrace.concrete_scattering_alpha_r", &rt.concrete_scattering.alpha_r,
           "concrete and brick buildings' ER lobe exponent alpha_R",
           R{0, channel::kMaxLobeExponent});
  s.addDouble("raytrace.glass_scattering_s", &rt.glass_scattering.s,
              "glass buildings' ER scattering coefficient S", R{0, 1});
  s.addInt("raytrace.glass_scattering_alpha_r", &rt.glass_scattering.alpha_r,
           "glass buildings' ER lobe exponent alpha_R", R{0, channel::kMaxLobeExponent});
  s.addBool("raytrace.diffraction", &rt.diffraction,
            "UTD edge diffraction at building and vehicle edges");
  s.addDouble("raytrace.diffraction_min_gain_db", &rt.diffraction_min_gain_db,
              "drop diffracted paths weaker than this [dB]", R{-400, -1e-9});
  s.addInt("raytrace.diffraction_max_paths", &rt.diffraction_max_paths,
           "strongest diffracted paths kept per array", R{1, 4096});

  radio::RadioOptions& ro = c->radio;
  s.addDouble("radio.carrier_hz", &ro.carrier_hz, "carrier f_c [Hz] (also the ray tracer's)",
              R{1e9, 1e12});
  s.addDouble("radio.bandwidth_hz", &ro.bandwidth_hz, "noise bandwidth B [Hz]", R{1e6, 1e11});
  s.addDouble("radio.sample_period_s", &ro.sample_period_s, "T_s tap spacing [s]", R{1e-12, 1e-6});
  s.addInt("radio.num_streams", &ro.num_streams, "N_s streams", R{1, 64});
  s.addInt("radio.num_pilots", &ro.num_pilots, "Q pilots per stream", R{1, 4096});
  s.addInt("radio.hadamard_order", &ro.hadamard_order, "order of the Hadamard matrix (power of 2)",
           R{1, 4096});
  s.addIntList("radio.pilot_hadamard_rows", &ro.pilot_hadamard_rows,
               "Hadamard rows used as the N_s pilot streams", R{0, 4095});
  s.addInt("radio.num_taps", &ro.num_taps, "N_d channel taps", R{1, 1024});
  s.addDouble("radio.rolloff", &ro.rolloff, "raised-cosine roll-off", R{0, 1});
  s.addDouble("radio.tx_power_dbm", &ro.tx_power_dbm, "P_t [dBm]", R{-50, 80});
  s.addDouble("radio.noise_temperature_k", &ro.noise_temperature_k, "noise temperature [K]",
              R{1, 5000});
  s.addDouble("radio.noise_figure_db", &ro.noise_figure_db, "receiver noise figure [dB]", R{0, 30});
  s.addBool("radio.add_noise", &ro.add_noise, "add thermal noise to the measurements");
  s.addInt("radio.num_measurements", &ro.num_measurements, "M pairs per tracking step", R{1, 4096});
  s.addInt("radio.num_measurements_acquisition", &ro.num_measurements_acquisition,
           "M pairs at initial access", R{1, 4096});
  s.addDouble("radio.clock_offset_initial_sd_s", &ro.clock_offset_initial_sd_s,
              "initial clock error spread [s]", R{0, 1e-3});
  s.addDouble("radio.clock_drift_ppm", &ro.clock_drift_ppm, "clock drift bound [ppm]", R{0, 100});
  s.addDouble("radio.timing_guard_s", &ro.timing_guard_s,
              "window start before the first arrival at acquisition [s]", R{0, 1e-6});
  s.addEnum("radio.acquisition_timing", &ro.acquisition_timing,
            "acquisition window: detected (threshold detector on the acquisition search) or the "
            "evaluation mode true_for_evaluation (the true first arrival)",
            kAcquisitionTimingChoices);
  s.addDouble("radio.acquisition_search_start_s", &ro.acquisition_search_start_s,
              "acquisition search: lag 0 on the receiver's clock [s]", R{-1e-3, 1e-3});
  s.addInt("radio.acquisition_search_lags", &ro.acquisition_search_lags,
           "acquisition search: lags of T_s searched", R{1, 65536});
  s.addDouble("radio.acquisition_false_alarm_probability", &ro.acquisition_false_alarm_probability,
              "acquisition search: false-alarm probability per signal-free search window",
              R{1e-12, 0.5});
  s.addDouble("radio.acquisition_search_back_s", &ro.acquisition_search_back_s,
              "acquisition detector: search-back window before the strongest lag [s]", R{0, 1e-6});

  s.addBool("tracker.enabled", &c->tracker.enabled, "run the tracker in the loop");
  s.addChoice("tracker.orientation", &c->tracker.orientation,
              "AoA compensation: estimated (orientation tracker), or the evaluation modes "
              "true_for_evaluation / none",
              {"estimated", "true_for_evaluation", "none"});
  s.addBool("tracker.ukf", &c->tracker.ukf, "run the UKF baseline (Bader et al.) with odometry");
  s.addBool("tracker.fused", &c->tracker.fused,
            "fused pose estimate: position, heading and clock from the paths of all four arrays "
            "by robust nonlinear least squares (tracker/localization/FusedPose.h)");
  s.addPath("tracker.vochat_model", &c->tracker.vochat_model,
            "VO-ChAT model file (cosim train vo); empty: no orientation net");
  s.addPath("tracker.vpchat_model", &c->tracker.vpchat_model,
            "VP-ChAT model file (cosim train vp); empty: no position correction net");
  s.addBool("tracker.back_lobe_resolution", &c->tracker.back_lobe_resolution,
            "mirror paths an array receives through its back lobe (seen by the opposite array)");
  s.addInt("tracker.away_search_interval_steps", &c->tracker.away_search_interval_steps,
           "an array with the BS behind it (by the receiver's pose; no LOS through the body) "
           "searches at most every this many steps while another array holds the track (1: as "
           "when facing the BS)",
           R{1, 100000});
  s.addBool("tracker.reacquire_at_last_timing", &c->tracker.reacquire_at_last_timing,
            "re-acquisition searches around the receiver's last tracked timing (false: from the "
            "frame's start, as initial access, which the clock's drift leaves behind)");
  s.addDouble("tracker.reacquisition_search_back_s", &c->tracker.reacquisition_search_back_s,
              "how long before the last tracked timing a re-acquisition search starts [s]",
              R{0, 1e-3});
  s.addString("tracker.plausible_region_m", &c->tracker.plausible_region_m,
              "where the vehicle centre can be, the gate of the WLS fix and the fused pose: auto "
              "(the box of the net's lanes and the buildings, plus 10 m; the written config "
              "gives the numbers), none (no gate) or XMIN,YMIN,XMAX,YMAX [m]");

  OdometryOptions& od = c->odometry;
  s.addBool("odometry.enabled", &od.enabled, "give the receiver odometer (and gyroscope) data");
  s.addDouble("odometry.speed_sd_mps", &od.speed_sd_mps, "odometer speed noise sigma [m/s]",
              R{0, 10});
  s.addBool("odometry.gyroscope", &od.gyroscope, "also give a gyroscope yaw rate");
  s.addDouble("odometry.gyro_sd_radps", &od.gyro_sd_radps, "gyroscope noise sigma [rad/s]",
              R{0, 1});

  s.addBool("metrics.crlb", &c->metrics.crlb,
            "per-step Cramer-Rao bound of the channel parameters and the pose (docs/crlb.md)");
  s.addInt("metrics.mcrb_every_steps", &c->metrics.mcrb_every_steps,
           "misspecified bound and error budget every N steps, GOSPA every step (0: none)",
           R{0, 1000000});
  return s;
}

CosimConfig loadCosimConfig(const std::string& ini_file, const std::vector<std::string>& overrides,
                            std::string* effective_ini) {
  CosimConfig config;
  ConfigSchema schema = makeConfigSchema(&config);
  schema.load(ini_file, overrides);
  // The profile gives the driver's defaults; what the file and --set give wins: load again
  // onto the profile's values.
  const DriverProfile& profile = driverProfile(config.driver_profile);
  config = CosimConfig{};
  config.driver_profile = profile.name;
  config.driver = withProfile(config.driver, profile);
  config.driver_preroll_s = profile.preroll_s;
  schema.load(ini_file, overrides);
  // One carrier and one seed for the whole run.
  config.raytrace.carrier_hz = config.radio.carrier_hz;
  // One ego body: the tracer's blocker is the car SUMO drives.
  config.raytrace.ego_length_m = config.ego.length_m;
  config.raytrace.ego_width_m = config.ego.width_m;
  config.raytrace.ego_height_m = config.ego.height_m;
  config.radio.seed = streamSeed(config.run.seed, kRadioStream);
  config.odometry.seed = streamSeed(config.run.seed, kOdometryStream);
  std::string why;
  const std::string where = ini_file.empty() ? std::string("configuration") : ini_file;
  if (!config.IsValid(&why)) throw ConfigError(where + ": " + why);
  try {
    checkEgoOnRoad(config);
    crossRouteLanes(config.scenario.net_file, parseCrossRoutes(config.traffic.cross_routes),
                    config.scenario.routeEdges());
    checkSumoBinary(config);
    // The map's plausible region, resolved once: config.ini and the records carry the numbers.
    const tracker::PlausibleRegion region = plausibleRegionOf(config);  // checks the value
    if (config.tracker.plausible_region_m == "auto")
      config.tracker.plausible_region_m = plausibleRegionText(region);
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": " + e.what());
  }
  if (effective_ini) *effective_ini = schema.effectiveIni();
  return config;
}

}  // namespace canyon::cosim
