#include "adapters/ns3/CosimSide.h"

#include <cmath>
#include <complex>
#include <filesystem>
#include <limits>

#include <Eigen/Core>

#include "channel/radio/Ura.h"
#include "cosim/commands/RunCommand.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/TrajectoryFile.h"
#include "tracker/fmomp/ChannelEstimate.h"

namespace canyon::ns3adapter {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

radio::Direction toRadio(const WorldDirection& d) {
  return {d.az_rad, d.el_rad};
}
WorldDirection toWorld(const radio::Direction& d) {
  return {d.az_rad, d.el_rad};
}

radio::BsArray bsOf(const LinkGeometry& g) {
  radio::BsArray bs;
  bs.position_world_m = {g.bs_position_world_m[0], g.bs_position_world_m[1],
                         g.bs_position_world_m[2]};
  bs.boresight_az_world_rad = g.bs_boresight_az_world_rad;
  bs.shape = {g.bs_columns, g.bs_rows};
  return bs;
}

LinkGeometry geometryOf(const cosim::CosimConfig& c) {
  LinkGeometry g;
  g.bs_position_world_m = {c.bs.position_world_m.x(), c.bs.position_world_m.y(),
                           c.bs.position_world_m.z()};
  g.bs_boresight_az_world_rad = c.bs.boresight_az_world_rad;
  g.bs_columns = c.bs.shape.columns;
  g.bs_rows = c.bs.shape.rows;
  g.car_columns = c.ego_arrays.shape.columns;
  g.car_rows = c.ego_arrays.shape.rows;
  g.carrier_hz = c.radio.carrier_hz;
  g.tx_power_dbm = c.radio.tx_power_dbm;
  g.noise_temperature_k = c.radio.noise_temperature_k;
  g.noise_figure_db = c.radio.noise_figure_db;
  g.dt_s = c.run.dt_s;
  return g;
}

/// The tracker's beam pair of an array: its detected path of largest |alpha| (local directions
/// of Z, turned into the world with the array's physical orientation).
BeamPair trackerBeams(const cosim::CosimConfig& c, const cosim::TrajectoryStep& s, int a) {
  BeamPair b;
  const tracker::ZMatrix& z = s.z[a];
  int best = -1;
  for (int i = 0; i < z.rows() && i < static_cast<int>(s.z_detected[a].size()); ++i)
    if (s.z_detected[a][i] && (best < 0 || z(i, tracker::kZGainAbs) > z(best, tracker::kZGainAbs)))
      best = i;
  if (best < 0) return b;
  b.valid = true;
  b.car = toWorld(radio::globalFromEgoLocal(
      c.ego_arrays, a, s.true_heading_rad, {z(best, tracker::kZAoaAz), z(best, tracker::kZAoaEl)}));
  b.bs = toWorld(
      radio::globalFromBsLocal(c.bs, {z(best, tracker::kZAodAz), z(best, tracker::kZAodEl)}));
  return b;
}

LinkStep linkStepOf(const cosim::CosimConfig& c, const LinkGeometry& g,
                    const cosim::TrajectoryStep& s) {
  LinkStep out;
  out.step = s.step;
  out.time_s = s.time_s;
  out.speed_mps = s.true_speed_mps;
  out.heading_rad = s.true_heading_rad;
  out.ego_xy_m = {s.true_xy_m.x(), s.true_xy_m.y()};
  out.velocity_world_mps = {s.true_speed_mps * std::cos(s.true_heading_rad),
                            s.true_speed_mps * std::sin(s.true_heading_rad), 0.0};
  for (int a = 0; a < kNumCarArrays; ++a) {
    CarArrayStep& o = out.arrays[a];
    const Eigen::Vector3d p = c.ego_arrays.worldPosition(a, s.true_xy_m, s.true_heading_rad);
    o.position_world_m = {p.x(), p.y(), p.z()};
    o.boresight_az_world_rad = c.ego_arrays.worldBoresightAz(a, s.true_heading_rad);
    for (const channel::Path& tp : s.true_paths[a])
      o.paths.push_back(
          {tp.gain, tp.delay_s, {tp.aod_az_rad, tp.aod_el_rad}, {tp.aoa_az_rad, tp.aoa_el_rad}});
    o.tracker = trackerBeams(c, s, a);
    o.cosim_gain_tracker = cosimBeamformedGain(g, a, s.true_heading_rad, o.paths, o.tracker);
    // Genie: the best pair among the true paths' own directions.
    o.cosim_gain_genie = kNaN;
    for (const LinkPath& path : o.paths) {
      const BeamPair pair{true, path.aod, path.aoa};
      const double gain = cosimBeamformedGain(g, a, s.true_heading_rad, o.paths, pair);
      if (!o.genie.valid || gain > o.cosim_gain_genie) {
        o.genie = pair;
        o.cosim_gain_genie = gain;
      }
    }
  }
  return out;
}

}  // namespace

double cosimBeamformedGain(const LinkGeometry& geometry, int array, double heading_rad,
                           const std::vector<LinkPath>& paths, const BeamPair& beams,
                           double frequency_offset_hz) {
  if (!beams.valid) return kNaN;
  const radio::BsArray bs = bsOf(geometry);
  radio::EgoArrayLayout layout;
  layout.shape = {geometry.car_columns, geometry.car_rows};
  const radio::UraShape& rx = layout.shape;
  const Eigen::VectorXcd w =
      radio::steeringVector(
          rx, radio::egoLocalFromGlobal(layout, array, heading_rad, toRadio(beams.car))) /
      std::sqrt(static_cast<double>(rx.size()));
  const Eigen::VectorXcd f =
      radio::steeringVector(bs.shape, radio::bsLocalFromGlobal(bs, toRadio(beams.bs))) /
      std::sqrt(static_cast<double>(bs.shape.size()));
  std::complex<double> y = 0.0;
  for (const LinkPath& p : paths) {
    const Eigen::VectorXcd a_r = radio::steeringVector(
        rx, radio::egoLocalFromGlobal(layout, array, heading_rad, toRadio(p.aoa)));
    const Eigen::VectorXcd a_t =
        radio::steeringVector(bs.shape, radio::bsLocalFromGlobal(bs, toRadio(p.aod)));
    // w^H (g a_r a_t^H) f.
    y += p.gain * std::polar(1.0, -2.0 * kPi * frequency_offset_hz * p.delay_s) * w.dot(a_r) *
         a_t.dot(f);
  }
  return std::norm(y);
}

RunSteps readRunRecords(const std::string& run_dir_or_file) {
  std::filesystem::path file = run_dir_or_file;
  if (std::filesystem::is_directory(file)) file /= "records.h5";
  if (!std::filesystem::exists(file))
    throw BadInput(file.string() +
                   ": no such file (a run directory of cosim run / import, "
                   "or its records.h5)");
  std::vector<cosim::TrajectoryRecord> records;
  try {
    records = cosim::readTrajectoryFile(file);
  } catch (const std::exception& e) {
    throw BadInput(e.what());
  }
  if (records.size() != 1)
    throw BadInput(file.string() + ": " + std::to_string(records.size()) +
                   " trajectories; a run's records.h5 holds one (pick a run directory, not a "
                   "dataset)");
  const cosim::TrajectoryRecord& r = records.front();
  if (r.num_paths == 0)
    throw BadInput(file.string() +
                   ": the tracker did not run (num_paths = 0): no beams to "
                   "replay");
  const cosim::CosimConfig c = cosim::configOfRecord(r);
  RunSteps out;
  out.geometry = geometryOf(c);
  for (const cosim::TrajectoryStep& s : r.steps)
    out.steps.push_back(linkStepOf(c, out.geometry, s));
  return out;
}

bool runLockstep(const LockstepRequest& request,
                 const std::function<void(const LinkGeometry&)>& on_geometry,
                 const std::function<void(const LinkStep&)>& on_step) {
  std::string effective;
  cosim::CosimConfig config;
  try {
    config = cosim::loadCosimConfig(request.config_file, request.sets, &effective);
  } catch (const cosim::ConfigError& e) {
    throw BadInput(e.what());
  }
  if (!config.tracker.enabled)
    throw BadInput(request.config_file +
                   ": tracker.enabled = false: lockstep needs the "
                   "tracker's beams (allowed: true)");
  const LinkGeometry g = geometryOf(config);
  on_geometry(g);
  cosim::InterruptScope interrupts;
  cosim::RunOutput out;
  out.dir = request.run_dir;
  try {
    return cosim::runScenario(
               config, effective, out,
               [&](const cosim::TrajectoryStep& s) { on_step(linkStepOf(config, g, s)); })
        .ok;
  } catch (const cosim::ConfigError& e) {
    throw BadInput(e.what());
  } catch (const cosim::Interrupted& e) {
    throw Interrupted(e.what(), e.signalNumber());
  }
}

}  // namespace canyon::ns3adapter
