#pragma once

#include <array>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "channel/Path.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

// Shared set-up of the misspecified-bound tests: a noise-free radio, one array (front) at a
// fixed heading, tracking beams at given paths, the window at 100 ns.
namespace canyon::bounds::testing {

inline constexpr double kHeading = 0.05;
inline constexpr double kWindowStart = 100e-9;

inline radio::RadioOptions quietRadio() {
  radio::RadioOptions o;
  o.add_noise = false;
  o.clock_offset_initial_sd_s = 0.0;
  o.clock_drift_ppm = 0.0;
  return o;
}

inline channel::Path path(double gain_abs, double phase, double delay_s, double aoa_az,
                          double aoa_el, double aod_az_from_boresight, double aod_el,
                          int order = 0) {
  channel::Path p;
  p.gain = std::polar(gain_abs, phase);
  p.delay_s = delay_s;
  p.aoa_az_rad = aoa_az;
  p.aoa_el_rad = aoa_el;
  p.aod_az_rad = radio::wrapToPi(kPi / 2 + aod_az_from_boresight);
  p.aod_el_rad = aod_el;
  p.order = order;
  return p;
}

/// Two well separated paths of array 0.
inline std::vector<channel::Path> twoPaths() {
  return {path(2e-6, 0.3, 103.3e-9, 0.35, 0.08, 0.4, -0.12),
          path(1.2e-6, -2.0, 108.45e-9, -0.5, -0.05, -0.2, -0.2, 1)};
}

/// Beams pointed at `paths` (as a tracker would), `num_pairs` pairs.
inline radio::BeamPlan beamsAt(const std::vector<channel::Path>& paths, const radio::BsArray& bs,
                               const radio::EgoArrayLayout& layout, int num_pairs) {
  std::vector<radio::PathDirections> estimates;
  for (const channel::Path& p : paths)
    estimates.push_back(
        {radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
         radio::egoLocalFromGlobal(layout, 0, kHeading, {p.aoa_az_rad, p.aoa_el_rad})});
  return radio::BeamPlan::tracking(estimates, num_pairs, 4, bs.shape, layout.shape);
}

inline radio::Measurements synthesize(radio::MeasurementSynthesizer& synth,
                                      const std::vector<channel::Path>& paths,
                                      const radio::BeamPlan& beams) {
  channel::PathSet set;
  set[0] = paths;
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  plans[0] = beams;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  windows.fill(radio::ReceiveWindow::at(kWindowStart));
  radio::Measurements out;
  EXPECT_TRUE(synth.synthesize(set, plans, windows, {0, 0.0, kHeading}, &out));
  return out;
}

inline std::vector<LocalPath> local(const std::vector<channel::Path>& paths,
                                    const radio::MeasurementSynthesizer& synth) {
  return ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout());
}

}  // namespace canyon::bounds::testing
