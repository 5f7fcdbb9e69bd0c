// ArrayTracker's receiver decisions: back-off of failed acquisitions (empty plans while
// waiting), the receive window following the paths, supports carried across window moves.
#include "tracker/fmomp/ArrayTracker.h"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "channel/Path.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;

Path localPath(const radio::BsArray& bs, const radio::EgoArrayLayout& layout, double delay_s,
               const Direction& aod_local, const Direction& aoa_local, double gain) {
  const Direction aod = radio::globalFromBsLocal(bs, aod_local);
  const Direction aoa = radio::globalFromEgoLocal(layout, 0, 0.0, aoa_local);
  Path p;
  p.gain = gain;
  p.delay_s = delay_s;
  p.aod_az_rad = aod.az_rad;
  p.aod_el_rad = aod.el_rad;
  p.aoa_az_rad = aoa.az_rad;
  p.aoa_el_rad = aoa.el_rad;
  return p;
}

TEST(ArrayTrackerTest, FailedAcquisitionsBackOffWithEmptyPlans) {
  // The evaluation-mode window: the subject is the tracker's back-off when F-MOMP finds nothing
  // (with the detector an array without signal is a miss, M = 0, and never reaches F-MOMP).
  radio::RadioOptions radio;
  radio.acquisition_timing = radio::AcquisitionTiming::kTrueForEvaluation;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  ArrayTrackerOptions options;
  options.acquisition_retry_interval_steps = 3;
  options.acquisition_retry_max_steps = 6;
  ArrayTracker tracker(options, radio, bs, layout);
  std::vector<int> acquisition_steps;
  for (int s = 0; s < 20; ++s) {
    radio::ArrayMeasurements meas;
    ASSERT_TRUE(synth.synthesizeArray(0, {}, tracker.nextBeamPlan(), tracker.nextReceiveWindow(),
                                      {s, 0.01 * s, 0.0}, &meas));
    if (meas.num_measurements > 0) acquisition_steps.push_back(s);
    tracker.step(meas, std::sqrt(radio.txPowerW()), radio.noiseVarianceW());
    EXPECT_EQ(tracker.estimate().num_detected, 0) << "noise only, step " << s;
  }
  // Acquire at 0, wait 3 (1..3), acquire at 4, wait 6, acquire at 11, wait 6, acquire at 18.
  EXPECT_EQ(acquisition_steps, (std::vector<int>{0, 4, 11, 18}));
  EXPECT_EQ(tracker.counters().acquisitions, 4);
}

TEST(ArrayTrackerTest, WindowFollowsThePathsAndSupportsFollowTheWindow) {
  // The evaluation-mode window at acquisition (the guard before the true first arrival), which
  // this test's expectations start from; the detector's own placement is tested in
  // MeasurementSynthesizer_test.
  radio::RadioOptions radio;
  radio.acquisition_timing = radio::AcquisitionTiming::kTrueForEvaluation;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  synth.setClock(radio::ClockOffset(2.5e-9, 0.0));
  ArrayTracker tracker(ArrayTrackerOptions{}, radio, bs, layout);
  const Direction aod{degToRad(-20.0), degToRad(-9.0)};
  const Direction aoa{degToRad(25.0), degToRad(9.0)};
  double first_start = 0.0;
  for (int s = 0; s < 40; ++s) {
    // The path moves away by 0.3 ns per step (12 ns over the run: the window must move).
    const double delay = 100e-9 + 0.3e-9 * s;
    const std::vector<Path> paths{localPath(bs, layout, delay, aod, aoa, 1.5e-5),
                                  localPath(bs, layout, delay + 4e-9, {aod.az_rad, degToRad(-16.0)},
                                            {aoa.az_rad, degToRad(-16.0)}, 6e-6)};
    radio::ArrayMeasurements meas;
    ASSERT_TRUE(synth.synthesizeArray(0, paths, tracker.nextBeamPlan(), tracker.nextReceiveWindow(),
                                      {s, 0.01 * s, 0.0}, &meas));
    const ArrayChannelEstimate& est =
        tracker.step(meas, std::sqrt(radio.txPowerW()), radio.noiseVarianceW());
    if (s == 0) first_start = est.window_start_rx_s;
    ASSERT_GE(est.num_detected, 1) << "step " << s;
    const PathEstimate& p = est.paths[0];
    EXPECT_NEAR(p.delay_rx_s, delay + 2.5e-9, 0.3e-9) << "step " << s;
    EXPECT_NEAR(p.aod_local.az_rad, aod.az_rad, degToRad(0.5)) << "step " << s;
    EXPECT_NEAR(p.aoa_local.el_rad, aoa.el_rad, degToRad(0.5)) << "step " << s;
    // The strongest path stays near the guard in the window.
    EXPECT_LT(p.delay_in_window_s, radio.timing_guard_s + 2.5e-9) << "step " << s;
    EXPECT_EQ(tracker.counters().acquisitions, 1) << "step " << s;  // no re-acquisition
  }
  EXPECT_GT(tracker.estimate().window_start_rx_s - first_start, 9e-9);
}

}  // namespace
}  // namespace canyon::tracker
