// Initial acquisition without prior: the LOS path of random poses, found from measurements
// taken with the initial-access beam plan the tracker asks for, at the radio's default noise.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

#include "GeometricPaths.h"
#include "tracker/fmomp/ArrayTracker.h"
#include "tracker/fmomp/FMomp.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;
using test::directionOf;
using test::posePaths;

struct LosError {
  double delay_ns = 0.0;
  double aod_az_deg = 0.0, aod_el_deg = 0.0, aoa_az_deg = 0.0, aoa_el_deg = 0.0;
  bool found = false;
};

TEST(AcquisitionTest, FindsTheLosPathOfRandomPosesWithoutPrior) {
  const radio::RadioOptions radio;  // default noise, P_t = 45 dBm
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  const ArrayTrackerOptions options;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> x_dist(75.0, 165.0);
  std::uniform_real_distribution<double> lateral(-1.0, 1.0);
  std::uniform_real_distribution<double> heading_dist(degToRad(-8.0), degToRad(8.0));
  int trials = 0;
  int found = 0;
  double worst_delay_ns = 0.0, worst_aod_deg = 0.0, worst_aoa_deg = 0.0, total_ms = 0.0;
  for (int pose = 0; pose < 8; ++pose) {
    const Eigen::Vector2d centre(x_dist(rng), -1.75 + lateral(rng));
    const double heading = heading_dist(rng);
    synth.setClock(radio::ClockOffset(1e-8 * lateral(rng), 0.0));
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const std::vector<Path> paths =
          posePaths(bs, layout, a, centre, heading, radio.wavelength_m());
      if (paths.empty() || paths.front().order != 0) continue;  // LOS not visible here
      const Path& los = paths.front();
      const double d = los.delay_s * kSpeedOfLight_mps;
      ASSERT_GT(d, 17.0);
      ASSERT_LT(d, 65.0);
      // The tracker asks for the initial-access plan and an acquisition window.
      ArrayTracker tracker(options, radio, bs, layout);
      ASSERT_TRUE(tracker.acquiring());

      radio::ArrayMeasurements meas;
      ASSERT_TRUE(synth.synthesizeArray(a, paths, tracker.nextBeamPlan(),
                                        tracker.nextReceiveWindow(), {pose, 0.0, heading}, &meas));
      const auto start = std::chrono::steady_clock::now();
      const ArrayChannelEstimate& est =
          tracker.step(meas, std::sqrt(radio.txPowerW()), radio.noiseVarianceW());
      total_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      ++trials;
      // Truth, as the tracker would report it: receiver-clock delay, local angles.
      const double delay_rx = los.delay_s + synth.clock().errorAt(0.0);
      const Direction aod = radio::bsLocalFromGlobal(bs, {los.aod_az_rad, los.aod_el_rad});
      const Direction aoa =
          radio::egoLocalFromGlobal(layout, a, heading, {los.aoa_az_rad, los.aoa_el_rad});
      LosError e;
      for (const PathEstimate& p : est.paths) {
        if (!p.detected) continue;
        LosError c;
        c.delay_ns = std::abs(p.delay_rx_s - delay_rx) * 1e9;
        c.aod_az_deg = radToDeg(std::abs(radio::wrapToPi(p.aod_local.az_rad - aod.az_rad)));
        c.aod_el_deg = radToDeg(std::abs(p.aod_local.el_rad - aod.el_rad));
        c.aoa_az_deg = radToDeg(std::abs(radio::wrapToPi(p.aoa_local.az_rad - aoa.az_rad)));
        c.aoa_el_deg = radToDeg(std::abs(p.aoa_local.el_rad - aoa.el_rad));
        c.found = c.delay_ns < 0.5 && c.aod_az_deg < 1.0 && c.aod_el_deg < 1.0 &&
                  c.aoa_az_deg < 1.5 && c.aoa_el_deg < 1.5;
        if (c.found) {
          e = c;
          break;
        }
      }
      std::printf(
          "pose %d array %d d=%.1f m aoa az %.1f deg: %s delay %.3f ns aod %.2f/%.2f "
          "aoa %.2f/%.2f deg\n",
          pose, a, d, radToDeg(aoa.az_rad), e.found ? "found" : "MISSED", e.delay_ns, e.aod_az_deg,
          e.aod_el_deg, e.aoa_az_deg, e.aoa_el_deg);
      if (!e.found) {
        for (const PathEstimate& p : est.paths)
          std::printf(
              "   est det=%d ghost=%d dup=%d snr=%.3g |a|=%.3g d=%.2f ns aod %.2f/%.2f aoa "
              "%.2f/%.2f\n",
              p.detected, p.ghost, p.duplicate, p.energy_snr, std::abs(p.gain),
              (p.delay_rx_s - delay_rx) * 1e9, radToDeg(p.aod_local.az_rad),
              radToDeg(p.aod_local.el_rad), radToDeg(p.aoa_local.az_rad),
              radToDeg(p.aoa_local.el_rad));
        for (const Path& q : paths) {
          const Direction qd = radio::bsLocalFromGlobal(bs, {q.aod_az_rad, q.aod_el_rad});
          const Direction qa =
              radio::egoLocalFromGlobal(layout, a, heading, {q.aoa_az_rad, q.aoa_el_rad});
          std::printf("   true |a|=%.3g d=%.2f ns aod %.2f/%.2f aoa %.2f/%.2f\n", std::abs(q.gain),
                      (q.delay_s + synth.clock().errorAt(0.0) - delay_rx) * 1e9,
                      radToDeg(qd.az_rad), radToDeg(qd.el_rad), radToDeg(qa.az_rad),
                      radToDeg(qa.el_rad));
        }
      }
      EXPECT_TRUE(e.found) << "pose " << pose << " array " << a;
      if (!e.found) continue;
      ++found;
      worst_delay_ns = std::max(worst_delay_ns, e.delay_ns);
      worst_aod_deg = std::max({worst_aod_deg, e.aod_az_deg, e.aod_el_deg});
      worst_aoa_deg = std::max({worst_aoa_deg, e.aoa_az_deg, e.aoa_el_deg});
      // After acquisition the tracker tracks: the next plan points at its estimates.
      EXPECT_FALSE(tracker.acquiring());
      EXPECT_EQ(tracker.nextBeamPlan().numMeasurements(), radio.num_measurements);
    }
  }
  std::printf(
      "LOS found in %d / %d acquisitions; worst errors: delay %.3f ns, AoD %.2f deg, "
      "AoA %.2f deg; %.1f ms per acquisition\n",
      found, trials, worst_delay_ns, worst_aod_deg, worst_aoa_deg,
      trials > 0 ? total_ms / trials : 0.0);
  EXPECT_GE(trials, 10);
}

}  // namespace
}  // namespace canyon::tracker
