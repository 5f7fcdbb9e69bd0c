// ChannelTracker on a synthetic trajectory: a car at 60 km/h past the BS, LOS plus a ground
// and a wall reflection built geometrically here, a 1 s LOS blockage; and determinism across
// thread counts.
#include "tracker/fmomp/ChannelTracker.h"

#include "tracker/fmomp/ChannelMetrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

#include "GeometricPaths.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;

/// Whether an estimate of `est` matches the true path `p` of array `a` (receiver-clock delay
/// within 1 ns, local angles within 2 deg).
bool matches(const ArrayChannelEstimate& est, const Path& p, double clock_error_s,
             const radio::BsArray& bs, const radio::EgoArrayLayout& layout, int a, double heading) {
  const Direction aod = radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad});
  const Direction aoa = radio::egoLocalFromGlobal(layout, a, heading, {p.aoa_az_rad, p.aoa_el_rad});
  for (const PathEstimate& e : est.paths) {
    if (!e.detected) continue;
    const bool ok = std::abs(e.delay_rx_s - (p.delay_s + clock_error_s)) < 1e-9 &&
                    std::abs(radio::wrapToPi(e.aod_local.az_rad - aod.az_rad)) < degToRad(2.0) &&
                    std::abs(e.aod_local.el_rad - aod.el_rad) < degToRad(2.0) &&
                    std::abs(radio::wrapToPi(e.aoa_local.az_rad - aoa.az_rad)) < degToRad(2.0) &&
                    std::abs(e.aoa_local.el_rad - aoa.el_rad) < degToRad(2.0);
    if (ok) return true;
  }
  return false;
}

struct TrajectoryRun {
  std::vector<std::array<bool, radio::kNumEgoArrays>> los_tracked;  ///< per step and array
  std::vector<std::array<bool, radio::kNumEgoArrays>> los_visible;
  std::vector<int> selected;
  std::vector<std::array<bool, radio::kNumEgoArrays>> probing;    ///< next step is a probe
  std::vector<std::array<bool, radio::kNumEgoArrays>> searching;  ///< next: probe or acquisition
  std::vector<std::array<bool, radio::kNumEgoArrays>> bs_behind;  ///< as decided at the step
  std::vector<ZMatrix> z_right;
  ArrayTrackerCounters counters;
  ChannelErrorAccumulator errors;  ///< detected paths of the selected array vs its true paths
  double max_step_ms = 0.0;
  double mean_step_ms = 0.0;
};

/// Drives a ChannelTracker along x = x0 + v t, y = -1.75 m, heading 0, with the LOS of the
/// arrays in `blocked_arrays` removed on steps [block_begin, block_end). With `pose_known` the
/// tracker is told the pose before each step (the true one: a perfect receiver estimate).
TrajectoryRun drive(int num_steps, int block_begin, int block_end, bool parallel, int threads,
                    const ArrayTrackerOptions& array_options = {},
                    std::array<bool, radio::kNumEgoArrays> blocked_arrays = {true, true, true,
                                                                             true},
                    bool pose_known = false,
                    const std::vector<test::ReflectingPlane>& planes = test::groundAndWall(),
                    bool block_strongest = false) {
  const radio::RadioOptions radio;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  synth.setClock(radio::ClockOffset(4.2e-9, 0.05));
  ChannelTrackerOptions options;
  options.array = array_options;
  options.parallel = parallel;
  options.num_threads = threads;
  ChannelTracker tracker(options, radio, bs, layout);
  const double speed = 60.0 / 3.6;
  const double dt = 0.01;
  TrajectoryRun run;
  double total_ms = 0.0;
  for (int s = 0; s < num_steps; ++s) {
    const double t = s * dt;
    const Eigen::Vector2d centre(80.0 + speed * t, -1.75);
    const bool blocked_now = s >= block_begin && s < block_end;
    channel::PathSet paths;
    std::array<bool, radio::kNumEgoArrays> visible{};
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const bool blocked = blocked_now && blocked_arrays[a];
      paths[a] = test::posePaths(bs, layout, a, centre, 0.0, radio.wavelength_m(),
                                 !blocked || block_strongest, planes);
      if (blocked && block_strongest && !paths[a].empty()) {
        const auto strongest = std::max_element(
            paths[a].begin(), paths[a].end(),
            [](const Path& x, const Path& y) { return std::abs(x.gain) < std::abs(y.gain); });
        paths[a].erase(strongest);
      }
      const std::vector<Path> with_los =
          test::posePaths(bs, layout, a, centre, 0.0, radio.wavelength_m(), true, planes);
      visible[a] = !with_los.empty() && with_los.front().order == 0;
    }
    radio::Measurements meas;
    EXPECT_TRUE(synth.synthesize(paths, tracker.nextBeamPlans(), tracker.nextReceiveWindows(),
                                 {s, t, 0.0}, &meas));
    if (pose_known) tracker.setPose(VehiclePoseEstimate{centre, 0.0});
    run.selected.push_back(tracker.step(meas));
    std::array<bool, radio::kNumEgoArrays> probing{}, searching{}, behind{};
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const ArrayTracker& at = tracker.tracker(a);
      probing[a] = at.probing();
      searching[a] = !at.idle() && (at.probing() || at.acquiring());
      behind[a] = tracker.bsBehind(a);
    }
    run.probing.push_back(probing);
    run.searching.push_back(searching);
    run.bs_behind.push_back(behind);
    total_ms += tracker.lastStepTime_ms();
    run.max_step_ms = std::max(run.max_step_ms, tracker.lastStepTime_ms());
    std::array<bool, radio::kNumEgoArrays> tracked{};
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const std::vector<Path> truth =
          test::posePaths(bs, layout, a, centre, 0.0, radio.wavelength_m(), true, planes);
      tracked[a] =
          visible[a] && !(blocked_now && blocked_arrays[a]) &&
          matches(tracker.estimate(a), truth.front(), synth.clock().errorAt(t), bs, layout, a, 0.0);
    }
    const int sel = run.selected.back();
    if (sel >= 0) {
      std::vector<TruePath> truth;
      for (const Path& p : paths[sel]) {
        TruePath tp;
        tp.delay_rx_s = p.delay_s + synth.clock().errorAt(t);
        tp.aoa_local = radio::egoLocalFromGlobal(layout, sel, 0.0, {p.aoa_az_rad, p.aoa_el_rad});
        tp.aod_local = radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad});
        tp.gain_abs = std::abs(p.gain);
        truth.push_back(tp);
      }
      run.errors.add(matchToTruth(tracker.estimate(sel), truth));
    }
    run.los_tracked.push_back(tracked);
    run.los_visible.push_back(visible);
    run.z_right.push_back(tracker.estimate(2).z);
  }
  run.counters = tracker.counters();
  run.mean_step_ms = total_ms / num_steps;
  return run;
}

TEST(ChannelTrackerTest, RecoversTheLosPathAfterAOneSecondBlockage) {
  constexpr int kSteps = 200;
  constexpr int kBlockBegin = 50;
  constexpr int kBlockEnd = 150;  // 1 s at 10 ms
  const TrajectoryRun run = drive(kSteps, kBlockBegin, kBlockEnd, true, 2);
  for (int a : {0, 2}) {  // front and right arrays see the BS along this stretch
    int tracked_before = 0;
    int visible_before = 0;
    for (int s = 5; s < kBlockBegin; ++s) {
      visible_before += run.los_visible[s][a];
      tracked_before += run.los_tracked[s][a];
    }
    int recovered_at = -1;
    for (int s = kBlockEnd; s < kSteps && recovered_at < 0; ++s) {
      if (run.los_tracked[s][a]) recovered_at = s;
    }
    int tracked_after = 0;
    int visible_after = 0;
    for (int s = recovered_at < 0 ? kSteps : recovered_at; s < kSteps; ++s) {
      visible_after += run.los_visible[s][a];
      tracked_after += run.los_tracked[s][a];
    }
    std::printf(
        "array %d: LOS tracked %d / %d steps before the blockage, recovered %d steps "
        "after it ended, then tracked %d / %d\n",
        a, tracked_before, visible_before, recovered_at - kBlockEnd, tracked_after, visible_after);
    if (visible_before == 0 || !run.los_visible[kBlockEnd][a]) continue;
    EXPECT_GE(tracked_before, visible_before * 9 / 10) << "array " << a;
    ASSERT_GE(recovered_at, 0) << "array " << a << ": LOS never recovered";
    EXPECT_LE(recovered_at - kBlockEnd, 12) << "array " << a;
    EXPECT_GE(tracked_after, visible_after * 9 / 10) << "array " << a;
  }
  // The array chosen for localisation is one that sees the LOS whenever the LOS is tracked.
  for (int s = 5; s < kBlockBegin; ++s) {
    ASSERT_GE(run.selected[s], 0);
    EXPECT_TRUE(run.los_visible[s][run.selected[s]]) << "step " << s;
  }
  std::printf(
      "counters: %d acquisitions, %d losses, %d reacquisitions, %d births; step "
      "%.2f ms mean, %.1f ms max\n",
      run.counters.acquisitions, run.counters.losses, run.counters.reacquisitions,
      run.counters.births, run.mean_step_ms, run.max_step_ms);
  EXPECT_GE(run.counters.dominant_gone, 1);  // the blockage was noticed
  const ChannelErrorSummary e = run.errors.summary();
  std::printf(
      "channel errors (selected array, detected paths vs closest true path, %d): delay "
      "%.3f/%.3f/%.3f ns, AoA az %.2f/%.2f/%.2f el %.2f/%.2f/%.2f deg, AoD az "
      "%.2f/%.2f/%.2f el %.2f/%.2f/%.2f deg (p50/p80/p95)\n",
      e.delay_ns.count, e.delay_ns.p50, e.delay_ns.p80, e.delay_ns.p95, e.angles.aoa_az_deg.p50,
      e.angles.aoa_az_deg.p80, e.angles.aoa_az_deg.p95, e.angles.aoa_el_deg.p50,
      e.angles.aoa_el_deg.p80, e.angles.aoa_el_deg.p95, e.angles.aod_az_deg.p50,
      e.angles.aod_az_deg.p80, e.angles.aod_az_deg.p95, e.angles.aod_el_deg.p50,
      e.angles.aod_el_deg.p80, e.angles.aod_el_deg.p95);
  EXPECT_LT(e.delay_ns.p50, 0.5);
  EXPECT_LT(e.angles.aod_az_deg.p50, 1.0);
}

// A two-step fade of the LOS (20 ms, shorter than any blockage by a vehicle) is coasted: the
// LOS keeps its slot and beams and is tracked again right after, with no loss and no
// acquisition. Without coasting (fade_confirm_steps = 1) the same fade is a loss or a swap.
TEST(ChannelTrackerTest, ShortFadeIsCoastedNotLost) {
  constexpr int kSteps = 80, kFadeBegin = 40, kFadeEnd = 42;
  const TrajectoryRun coasted = drive(kSteps, kFadeBegin, kFadeEnd, true, 2);
  EXPECT_EQ(coasted.counters.losses, 0);
  EXPECT_EQ(coasted.counters.dominant_gone, 0);
  for (int a : {0, 2}) {
    int back_at = -1;
    for (int s = kFadeEnd; s < kSteps && back_at < 0; ++s)
      if (coasted.los_tracked[s][a]) back_at = s;
    ASSERT_GE(back_at, 0) << "array " << a;
    std::printf("array %d: LOS tracked again %d steps after the fade\n", a, back_at - kFadeEnd);
    EXPECT_LE(back_at - kFadeEnd, 2) << "array " << a;
    for (int s = kFadeBegin; s < kSteps; ++s) EXPECT_FALSE(coasted.probing[s][a]) << s;
  }
  ArrayTrackerOptions at_once;
  at_once.fade_confirm_steps = 1;
  const TrajectoryRun lost = drive(kSteps, kFadeBegin, kFadeEnd, true, 2, at_once);
  EXPECT_GE(lost.counters.dominant_gone, 1);
  ArrayTrackerOptions bad;
  bad.fade_confirm_steps = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("fade_confirm_steps"), std::string::npos) << why;
}

TEST(ChannelTrackerTest, ProbeBackoffProbesLessAndStillRecovers) {
  constexpr int kSteps = 200, kBlockBegin = 50, kBlockEnd = 150;
  ArrayTrackerOptions backoff;
  backoff.degraded_reacquire_max_interval_steps = 20;  // 5, 10, 20, 20, ...
  const TrajectoryRun fixed = drive(kSteps, kBlockBegin, kBlockEnd, true, 2);
  const TrajectoryRun slow = drive(kSteps, kBlockBegin, kBlockEnd, true, 2, backoff);
  for (int a : {0, 2}) {
    int probes_fixed = 0, probes_slow = 0;
    for (int s = kBlockBegin; s < kBlockEnd; ++s) {
      probes_fixed += fixed.probing[s][a];
      probes_slow += slow.probing[s][a];
    }
    EXPECT_GE(probes_fixed, 15) << "array " << a;  // every 5 steps over the 1 s blockage
    EXPECT_LE(probes_slow, 7) << "array " << a;    // 5, 15, 35, 55, 75, 95 steps in
    int recovered_at = -1;
    for (int s = kBlockEnd; s < kSteps && recovered_at < 0; ++s)
      if (slow.los_tracked[s][a]) recovered_at = s;
    ASSERT_GE(recovered_at, 0) << "array " << a;
    EXPECT_LE(recovered_at - kBlockEnd, 25) << "array " << a;  // the next probe finds it
  }
  ArrayTrackerOptions bad;
  bad.degraded_reacquire_max_interval_steps = bad.degraded_reacquire_interval_steps - 1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("degraded_reacquire_max_interval_steps"), std::string::npos) << why;
}

// The BS at (120, -21) m, the car at (80 + v t, -1.75) m heading +x: the BS is ahead-right
// (azimuth -26 deg at the start, -36 deg after 150 steps), in front of the front (boresight 0)
// and right (-90 deg) arrays and behind the back (180 deg: 154 deg off) and left (90 deg: 116
// deg off) ones. The left array sees two reflections only (the facade at y = 12 m and, 13 dB
// weaker, a recessed storey at y = 13 m); from step 20 on it loses the stronger one. Without
// the pose that is a lost track: an acquisition, then a probe every 5 steps. With the pose it
// keeps tracking the weaker path and searches at most every away_search_interval_steps, while
// the front and right arrays track their LOS throughout.
TEST(ChannelTrackerTest, ArraysWithTheBsBehindThemSearchRarely) {
  constexpr int kSteps = 150, kBlockBegin = 20;
  ArrayTrackerOptions options;
  options.away_search_interval_steps = 40;
  std::vector<test::ReflectingPlane> planes = test::groundAndWall();
  planes.push_back({Eigen::Vector3d(0, 13, 0), Eigen::Vector3d(0, -1, 0), 0.11});
  const std::array<bool, radio::kNumEgoArrays> left = {false, false, false, true};
  const TrajectoryRun blind =
      drive(kSteps, kBlockBegin, kSteps, true, 2, options, left, false, planes, true);
  const TrajectoryRun aware =
      drive(kSteps, kBlockBegin, kSteps, true, 2, options, left, true, planes, true);
  for (int s = 1; s < kSteps; ++s) {
    EXPECT_EQ(blind.bs_behind[s], (std::array<bool, radio::kNumEgoArrays>{})) << s;
    // Behind by the geometry, once an array facing the BS holds the track.
    EXPECT_EQ(aware.bs_behind[s],
              (std::array<bool, radio::kNumEgoArrays>{false, true, false, true}))
        << s;
  }
  int blind_searches = 0, aware_searches = 0, last = -1000, min_gap = 1000;
  for (int s = kBlockBegin; s < kSteps; ++s) {
    blind_searches += blind.searching[s][3];
    if (aware.searching[s][3]) {
      ++aware_searches;
      min_gap = std::min(min_gap, s - last);
      last = s;
    }
  }
  std::printf("left array: %d searches without the pose, %d with it (min gap %d)\n", blind_searches,
              aware_searches, min_gap);
  EXPECT_GE(blind_searches, 20);  // an acquisition, then a probe every 5 steps
  EXPECT_LE(aware_searches, 4);   // at most every 40 steps
  EXPECT_GE(aware_searches, 1);   // but it still looks
  if (aware_searches > 1) {
    EXPECT_GE(min_gap, 40);
  }
  EXPECT_LT(aware.counters.reacquisitions, blind.counters.reacquisitions);
  for (int a : {0, 2}) {
    for (int s = 5; s < kSteps; ++s) {
      EXPECT_TRUE(aware.los_tracked[s][a]) << "array " << a << " step " << s;
      EXPECT_FALSE(aware.searching[s][a] && aware.probing[s][a]) << "array " << a << " step " << s;
    }
  }
  // away_search_interval_steps = 1 turns the rule off: the pose changes nothing.
  ArrayTrackerOptions off = options;
  off.away_search_interval_steps = 1;
  const TrajectoryRun off_run =
      drive(kSteps, kBlockBegin, kSteps, true, 2, off, left, true, planes, true);
  EXPECT_EQ(off_run.searching,
            drive(kSteps, kBlockBegin, kSteps, true, 2, off, left, false, planes, true).searching);
  for (int s = 0; s < kSteps; ++s)
    EXPECT_EQ(off_run.bs_behind[s], (std::array<bool, radio::kNumEgoArrays>{})) << s;
  ArrayTrackerOptions bad;
  bad.away_search_interval_steps = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("away_search_interval_steps"), std::string::npos) << why;
  ChannelTrackerOptions bad_margin;
  bad_margin.away_margin_rad = -0.1;
  EXPECT_FALSE(bad_margin.IsValid(&why));
  EXPECT_NE(why.find("away_margin_rad"), std::string::npos) << why;
}

// The clock drifts at -0.05 ppm and an outage of every path (all four arrays lose their
// tracks) lasts 4 s on the clock: the error falls by 200 ns, and the paths (about 130 ns),
// which arrived 0.1 us after the frame's start before it, arrive about 70 ns before it after.
// Re-acquiring around the timing the receiver last tracked finds them again; a search from the
// frame's start (0) never does.
TEST(ChannelTrackerTest, ReacquiresAroundTheLastTrackedTimingOfADriftingClock) {
  constexpr int kSteps = 130, kOutBegin = 50, kOutEnd = 70;
  constexpr double kOutage_s = 4.0;
  struct Run {
    std::vector<int> tracked;  // arrays whose LOS is tracked, per step
    double last_timing_rx_s = std::numeric_limits<double>::infinity();  // before the outage
    double search_start_rx_s = 0.0;  // of array 0's first acquisition after it
  };
  auto run = [&](bool at_last_timing) {
    const radio::RadioOptions radio;
    const radio::BsArray bs;
    const radio::EgoArrayLayout layout;
    radio::MeasurementSynthesizer synth(radio, bs, layout);
    synth.setClock(radio::ClockOffset(4.2e-9, -0.05));
    ChannelTrackerOptions options;
    options.reacquire_at_last_timing = at_last_timing;
    ChannelTracker tracker(options, radio, bs, layout);
    Run r;
    r.tracked.assign(kSteps, 0);
    for (int s = 0; s < kSteps; ++s) {
      const double t = s * 0.01 + (s >= kOutEnd ? kOutage_s : 0.0);  // the receiver's time
      const Eigen::Vector2d centre(80.0 + 60.0 / 3.6 * s * 0.01, -1.75);
      const bool out = s >= kOutBegin && s < kOutEnd;
      channel::PathSet paths;
      for (int a = 0; a < radio::kNumEgoArrays; ++a)
        if (!out)
          paths[a] = test::posePaths(bs, layout, a, centre, 0.0, radio.wavelength_m(), true,
                                     test::groundAndWall());
      const auto windows = tracker.nextReceiveWindows();
      if (s == kOutEnd) r.search_start_rx_s = windows[0].search_start_rx_s;
      radio::Measurements meas;
      EXPECT_TRUE(synth.synthesize(paths, tracker.nextBeamPlans(), windows, {s, t, 0.0}, &meas));
      tracker.step(meas);
      for (int a = 0; a < radio::kNumEgoArrays; ++a) {
        if (s == kOutBegin - 1 && tracker.tracker(a).holdsTrack())
          r.last_timing_rx_s =
              std::min(r.last_timing_rx_s, tracker.tracker(a).estimate().window_start_rx_s);
        if (!out && !paths[a].empty() && paths[a].front().order == 0)
          r.tracked[s] += matches(tracker.estimate(a), paths[a].front(), synth.clock().errorAt(t),
                                  bs, layout, a, 0.0);
      }
    }
    return r;
  };
  const Run on = run(true);
  const Run off = run(false);
  int before = 0, on_after = 0, off_after = 0;
  for (int s = 10; s < kOutBegin; ++s) before += on.tracked[s] > 0;
  for (int s = kSteps - 20; s < kSteps; ++s) {
    on_after += on.tracked[s] > 0;
    off_after += off.tracked[s] > 0;
  }
  EXPECT_EQ(before, kOutBegin - 10);
  EXPECT_EQ(on_after, 20);
  EXPECT_EQ(off_after, 0);
  // The first search after the outage starts 256 ns before the earliest window of the arrays
  // that held the track at the outage's onset.
  EXPECT_DOUBLE_EQ(on.search_start_rx_s, on.last_timing_rx_s - 256e-9);
  EXPECT_TRUE(std::isnan(off.search_start_rx_s));
  ChannelTrackerOptions bad;
  bad.reacquisition_search_back_s = -1e-9;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("reacquisition_search_back_s"), std::string::npos) << why;
}

TEST(ChannelTrackerTest, ResultsDoNotDependOnTheThreadCount) {
  const TrajectoryRun one = drive(12, 6, 9, false, 1);
  const TrajectoryRun two = drive(12, 6, 9, true, 2);
  ASSERT_EQ(one.z_right.size(), two.z_right.size());
  for (std::size_t s = 0; s < one.z_right.size(); ++s) {
    EXPECT_EQ(one.z_right[s], two.z_right[s]) << "step " << s;
    EXPECT_EQ(one.selected[s], two.selected[s]);
  }
}

}  // namespace
}  // namespace canyon::tracker
