// ego.obey_signals: the ego stops at the crossroads' red light, at its stop line, and waits
// there while the light is red; without it the ego drives through the red.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cosim/config/CosimConfig.h"
#include "cosim/sumo/CoSimulation.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/crossroads/default.ini";
// The west arm's stop line (crossroads.net.xml: w_in's lanes end at x = -10.4 m).
constexpr double kStopLineX_m = -10.4;

struct Drive {
  double min_speed_mps = 1e9;
  double x_when_stopped_m = 0.0;  ///< the ego's centre when it first stood still
  double stopped_from_s = -1.0;   ///< SUMO time it first stood still
  double stopped_s = 0.0;         ///< time it stood still
  double last_x_m = 0.0, time_at_line_s = -1.0;
};

// The ego alone (no traffic) at 12 km/h from 180 m before the stop line: it reaches the line at
// about 55 s, when the west arm has red (crossroads.tll.xml: 45-87 s of the 90 s cycle).
Drive drive(bool obey) {
  const CosimConfig config =
      loadCosimConfig(kIni, {"run.duration_s=70", "ego.start_s_m=10", "ego.speed_kmh=12",
                             "traffic.density_veh_per_km_per_lane=0", "traffic.cross_routes=",
                             std::string("ego.obey_signals=") + (obey ? "true" : "false")});
  CoSimulation sim(config, makeTrafficBackend("libsumo"));
  sim.start();
  Drive d;
  do {
    const EgoStepState& e = sim.current();
    d.min_speed_mps = std::min(d.min_speed_mps, e.speed_mps);
    if (e.speed_mps < 0.05) {
      if (d.stopped_from_s < 0) {
        d.stopped_from_s = e.time_s;
        d.x_when_stopped_m = e.pose.position_m.x();
      }
      d.stopped_s += config.run.dt_s;
    }
    const double front_x = e.pose.position_m.x() + 0.5 * config.ego.length_m;
    if (d.time_at_line_s < 0 && front_x >= kStopLineX_m) d.time_at_line_s = e.time_s;
    d.last_x_m = e.pose.position_m.x();
  } while (sim.advance());
  EXPECT_EQ(sim.end(), RunEnd::kCompleted) << sim.endMessage();
  return d;
}

TEST(Signals, TheEgoWaitsAtTheRedLightAndRunsItWhenToldTo) {
  const Drive obeys = drive(true);
  // Stopped with its front bumper a metre or two before the stop line, from before 56 s to the
  // end of the drive (71 s), within the red phase.
  ASSERT_GE(obeys.stopped_from_s, 45.0);
  EXPECT_LE(obeys.stopped_from_s, 58.0);
  const double front_gap_m = kStopLineX_m - (obeys.x_when_stopped_m + 2.5);
  EXPECT_GE(front_gap_m, 0.0);
  EXPECT_LE(front_gap_m, 3.0);
  EXPECT_GE(obeys.stopped_s, 12.0);
  EXPECT_LT(obeys.time_at_line_s, 0.0) << "crossed the stop line on red";
  const Drive runs = drive(false);
  EXPECT_GT(runs.min_speed_mps, 3.0);
  EXPECT_GT(runs.time_at_line_s, 45.0);  // through the line during the red
  EXPECT_LT(runs.time_at_line_s, 87.0);
}

}  // namespace
}  // namespace canyon::cosim
