#include "tracker/fmomp/FMompGrid.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/Ura.h"
#include "tracker/fmomp/ArrayTracker.h"
#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/fmomp/FMompOptions.h"

namespace canyon::tracker {
namespace {

TEST(FMompGridTest, DefaultGridsCoverTheSectorsPlusTheMargin) {
  const FMompGrid grid(FMompOptions{}, radio::RadioOptions{});
  EXPECT_EQ(grid.delayStepsPerSample(), 4);  // 0.25 ns in T_s = 1 ns
  EXPECT_EQ(grid.lo(kDelay), 0);
  EXPECT_EQ(grid.hi(kDelay), 124);   // (N_d - 1) T_s = 31 ns
  EXPECT_EQ(grid.lo(kAodAz), -300);  // -(70 + 5) deg / 0.25 deg
  EXPECT_EQ(grid.hi(kAodAz), 300);
  EXPECT_EQ(grid.lo(kAodEl), -140);  // -30 - 5 deg
  EXPECT_EQ(grid.hi(kAodEl), 12);    // -2 + 5 deg
  EXPECT_EQ(grid.lo(kAoaAz), -360);  // clamped at -90 deg
  EXPECT_EQ(grid.hi(kAoaAz), 360);
  EXPECT_EQ(grid.lo(kAoaEl), -260);  // -30 - 35 deg (aoa_el_dictionary_margin_rad)
  EXPECT_EQ(grid.hi(kAoaEl), 260);
}

TEST(FMompGridTest, AtomsAreSeparableSpatialFrequencies) {
  const FMompGrid grid(FMompOptions{}, radio::RadioOptions{});
  const double step = degToRad(0.25);
  const Support j{17, 120, -40, -200, 60};
  EXPECT_DOUBLE_EQ(grid.delay_s(j[kDelay]), 17 * 0.25e-9);
  const radio::Direction aod = grid.aodDirection(j);
  EXPECT_NEAR(aod.el_rad, -40 * step, 1e-12);  // elevation j da exactly
  EXPECT_NEAR(radio::horizontalSpatialFrequency(aod), std::sin(120 * step), 1e-12);
  const radio::Direction aoa = grid.aoaDirection(j);
  EXPECT_NEAR(aoa.el_rad, 60 * step, 1e-12);
  EXPECT_NEAR(radio::horizontalSpatialFrequency(aoa), std::sin(-200 * step), 1e-12);
  // The azimuth of a horizontal atom is j da at elevation 0, and wider off the horizon.
  EXPECT_GT(std::abs(aoa.az_rad), 200 * step);
}

TEST(FMompGridTest, NearestSupportInvertsTheAtoms) {
  const FMompGrid grid(FMompOptions{}, radio::RadioOptions{});
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    Support j;
    for (int k = 0; k < kNumDims; ++k) {
      std::uniform_int_distribution<int> pick(grid.lo(k), grid.hi(k));
      j[k] = pick(rng);
    }
    // Visible atoms only: |v| = |sin(j_h da)| <= cos(el) (atoms beyond have no direction; their
    // azimuth is reported clamped at +-90 deg).
    // |sin(50 deg)| <= cos(35 deg): elevations within +-35 deg.
    j[kAodAz] = std::clamp(j[kAodAz], -200, 200);
    j[kAoaAz] = std::clamp(j[kAoaAz], -200, 200);
    j[kAoaEl] = std::clamp(j[kAoaEl], -140, 140);
    const Support back =
        grid.nearestSupport(grid.delay_s(j[kDelay]), grid.aodDirection(j), grid.aoaDirection(j));
    EXPECT_EQ(back, j) << "trial " << trial;
  }
  EXPECT_EQ(grid.clampIndex(kDelay, -5), 0);
  EXPECT_FALSE(grid.contains({200, 0, 0, 0, 0}));
}

TEST(FMompGridTest, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(FMompOptions{}.IsValid(&why)) << why;
  FMompOptions o;
  o.num_paths = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_paths"), std::string::npos);
  o = FMompOptions{};
  o.acquisition_delay_step_s = 0.3e-9;  // not a multiple of the 0.25 ns grid
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("acquisition_delay_step_s"), std::string::npos);
  o = FMompOptions{};
  o.max_atom_coherence = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_atom_coherence"), std::string::npos);
  o = FMompOptions{};
  o.sector.bs_az_max_rad = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("sector"), std::string::npos);

  EXPECT_TRUE(ArrayTrackerOptions{}.IsValid(&why)) << why;
  ArrayTrackerOptions a;
  a.loss_residual_fraction = 0.0;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("loss_residual_fraction"), std::string::npos);
  a = ArrayTrackerOptions{};
  a.fmomp.angle_neighbours = 100;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("fmomp"), std::string::npos);
  ChannelTrackerOptions c;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.num_threads = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("num_threads"), std::string::npos);
}

}  // namespace
}  // namespace canyon::tracker
