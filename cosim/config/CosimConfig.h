#pragma once

#include <string>
#include <vector>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/RadioOptions.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/DriverProfile.h"
#include "cosim/loop/OdometrySynthesizer.h"
#include "cosim/sumo/TrafficOptions.h"
#include "driver_model/LookaheadDriver.h"

// Everything a run is configured with. Each .ini section maps one to one onto an options struct:
//   [scenario] ScenarioFiles, [run] RunOptions, [sumo] SumoOptions, [traffic] TrafficOptions,
//   [ego] EgoOptions, [driver] driver::LookaheadDriverOptions, [bs] radio::BsArray,
//   [ego_arrays] radio::EgoArrayLayout, [raytrace] channel::ImageMethodTracerOptions,
//   [radio] radio::RadioOptions (its seed comes from run.seed; the ray tracer's carrier from
//   radio.carrier_hz), [tracker] TrackerLoopOptions, [odometry] OdometryOptions (its seed
//   from run.seed), [metrics] MetricsOptions.
namespace canyon::cosim {

/// [bs] sector_*: the BS's sector, a fact of the scenario (degrees, as configured). Its beams
/// at initial access and F-MOMP's dictionaries cover it; the dataset planner keeps runs in it.
struct BsSectorOptions {
  double az_max_deg = 70.0;   ///< |azimuth| from the boresight <= this, (0, 90]
  double el_min_deg = -30.0;  ///< lowest elevation, [-90, el_max_deg)
  double el_max_deg = -2.0;   ///< highest elevation, (el_min_deg, 90]
  bool IsValid(std::string* why) const;
  /// The initial-access beam options with this sector (the ego's field of view default).
  radio::InitialAccessBeamOptions beamOptions() const;
};

/// [tracker]: the receiver side of the loop.
struct TrackerLoopOptions {
  bool enabled = true;  ///< run F-MOMP and localisation every step
  /// Orientation used to compensate the AoAs: "estimated" (the orientation tracker's output),
  /// or the evaluation modes "true_for_evaluation" (the true heading, for evaluation only) and
  /// "none" (no compensation).
  std::string orientation = "estimated";
  bool ukf = true;  ///< run the UKF baseline (needs [odometry]) next to WLS and the EKF
  /// Run the fused 4-array pose estimate (tracker/localization/FusedPose.h): position, heading and
  /// clock from every detected path by robust nonlinear least squares.
  bool fused = true;
  /// Trained VO-ChAT / VP-ChAT models (`cosim train`); empty: not in the loop. orientation =
  /// estimated needs the VO-ChAT model.
  std::string vochat_model;
  std::string vpchat_model;
  /// Mirror paths received through an array's back lobe (tracker/fmomp/BackLobeResolver.h).
  bool back_lobe_resolution = true;
  /// While the receiver's own pose puts the BS behind an array (no LOS through the car's body)
  /// and another array holds the track, that array's searches (probes, births, re-acquisition)
  /// come at most every this many steps; its tracked paths are still measured every step.
  /// 1: every array searches as if it faced the BS (tracker/fmomp/ChannelTracker.h).
  int away_search_interval_steps = 20;
  /// Re-acquisition searches around the receiver's last tracked timing, starting this long
  /// before it (tracker/fmomp/ChannelTracker.h); false: from the frame's start, as at initial
  /// access, which the clock's drift leaves behind in a drive of more than a few seconds.
  bool reacquire_at_last_timing = true;
  double reacquisition_search_back_s = 256e-9;
  /// Where the vehicle centre can be (the WLS's and the fused pose's plausibility gate):
  /// "auto", the scenario's net and buildings plus a margin (cosim/config/PlausibleRegion.h), or
  /// "XMIN,YMIN,XMAX,YMAX" in m. loadCosimConfig() resolves "auto" to the numbers.
  std::string plausible_region_m = "auto";
};

/// [metrics]: truth-side evaluation the receiver never sees.
struct MetricsOptions {
  /// The per-step Cramer-Rao bound of the channel parameters and the pose (docs/crlb.md), in
  /// tracking.csv, records.h5 and summary.json (needs the tracker's measurements).
  bool crlb = true;
  /// The misspecified bound (channel and pose), the error budget (mcrb.csv, summary.json's
  /// mcrb and error_budget) every this many steps, and the per-step GOSPA channel metric
  /// (channel_gospa); 0: none (docs/crlb.md, "Misspecified bound"). Needs the tracker.
  int mcrb_every_steps = 10;
};

struct CosimConfig {
  ScenarioFiles scenario;
  RunOptions run;
  SumoOptions sumo;
  TrafficOptions traffic;
  EgoOptions ego;
  /// driver.profile: which DriverProfile gave the driver's defaults (the keys of [driver] set
  /// in the file win), and driver.preroll_s.
  std::string driver_profile = "paper";
  driver::LookaheadDriverOptions driver = withProfile({}, driverProfile("paper"));
  double driver_preroll_s = driverProfile("paper").preroll_s;
  radio::BsArray bs;
  BsSectorOptions bs_sector;
  radio::EgoArrayLayout ego_arrays;
  channel::ImageMethodTracerOptions raytrace;
  radio::RadioOptions radio;
  TrackerLoopOptions tracker;
  OdometryOptions odometry;
  MetricsOptions metrics;

  /// Checks every struct; the message names the key and the allowed range.
  bool IsValid(std::string* why) const;
};

/// The schema binding every key to its field of `config` (which must outlive the schema).
ConfigSchema makeConfigSchema(CosimConfig* config);

/// Loads `ini_file` with `overrides` onto the defaults of the driver.profile they name (the
/// default profile when none) and validates. Throws ConfigError.
CosimConfig loadCosimConfig(const std::string& ini_file, const std::vector<std::string>& overrides,
                            std::string* effective_ini = nullptr);

}  // namespace canyon::cosim
