// The channel statistics of the comparison with the authors' channels against hand-computed
// values: equal pairs, the dB windows, the 12-path truncation, the azimuth wrap and the medians.
#include "cosim/calibration/ChannelStatistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace canyon::cosim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

channel::Path path(double power, double delay_s, double az_deg) {
  channel::Path p;
  p.gain = std::polar(std::sqrt(power), 0.7);  // the phase must not matter
  p.delay_s = delay_s;
  p.aoa_az_rad = az_deg * kDeg;
  return p;
}

TEST(ChannelStatistics, TwoEqualPathsAcrossTheAzimuthWrap) {
  // Equal powers: tau = 100, 110 ns -> spread 5 ns; az 170 and -170 deg -> mean 180 deg,
  // deviations +-10 deg -> spread 10 deg (not 170).
  const ChannelStatistics st =
      channelStatistics({path(1e-9, 100e-9, 170.0), path(1e-9, 110e-9, -170.0)});
  EXPECT_EQ(st.num_paths, 2);
  EXPECT_EQ(st.within_10db, 2);
  EXPECT_EQ(st.within_20db, 2);
  EXPECT_NEAR(st.second_rel_db, 0.0, 1e-12);
  EXPECT_NEAR(st.rms_delay_spread_s, 5e-9, 1e-18);
  EXPECT_NEAR(st.aoa_az_spread_rad, 10.0 * kDeg, 1e-12);
}

TEST(ChannelStatistics, WindowsCountFromTheStrongestPath) {
  // Relative powers 0, -6.99, -13.01, -16.99, -23.01 dB, given out of order.
  const ChannelStatistics st =
      channelStatistics({path(0.05, 1e-7, 0), path(0.005, 1e-7, 0), path(1.0, 1e-7, 0),
                         path(0.02, 1e-7, 0), path(0.2, 1e-7, 0)});
  EXPECT_EQ(st.num_paths, 5);
  EXPECT_EQ(st.within_10db, 2);
  EXPECT_EQ(st.within_20db, 4);
  EXPECT_NEAR(st.second_rel_db, 10.0 * std::log10(0.2), 1e-12);
  EXPECT_NEAR(st.rms_delay_spread_s, 0.0, 1e-20);
  EXPECT_NEAR(st.aoa_az_spread_rad, 0.0, 1e-12);
}

TEST(ChannelStatistics, OnlyTheStrongestTwelveCount) {
  // 12 unit paths at 50 ns and two of power 0.5 at 500 ns: with K = 12 the weak ones are out
  // (spread 0); with K = 14 the weights are 12/13 and 1/13: spread 450 sqrt(12) / 13 ns.
  std::vector<channel::Path> paths = {path(0.5, 500e-9, 0.0), path(0.5, 500e-9, 0.0)};
  for (int i = 0; i < 12; ++i) paths.push_back(path(1.0, 50e-9, 0.0));
  EXPECT_NEAR(channelStatistics(paths).rms_delay_spread_s, 0.0, 1e-20);
  EXPECT_EQ(channelStatistics(paths).num_paths, 12);
  EXPECT_NEAR(channelStatistics(paths, 14).rms_delay_spread_s, 450e-9 * std::sqrt(12.0) / 13.0,
              1e-18);
  EXPECT_EQ(channelStatistics(paths, 14).within_10db, 14);
}

TEST(ChannelStatistics, AzimuthSpreadIsThePowerWeightedStandardDeviation) {
  // Powers 2 and 1 at 0 and 90 deg: weighted standard deviation 90 sqrt(2/3 * 1/3) deg.
  const ChannelStatistics st = channelStatistics({path(2.0, 0.0, 0.0), path(1.0, 0.0, 90.0)});
  EXPECT_NEAR(st.aoa_az_spread_rad, 90.0 * std::sqrt(2.0) / 3.0 * kDeg, 1e-12);
  EXPECT_NEAR(st.second_rel_db, 10.0 * std::log10(0.5), 1e-12);
}

TEST(ChannelStatistics, OnePathAndNone) {
  const ChannelStatistics one = channelStatistics({path(1.0, 1e-7, 30.0)});
  EXPECT_EQ(one.num_paths, 1);
  EXPECT_EQ(one.within_20db, 1);
  EXPECT_TRUE(std::isnan(one.second_rel_db));
  EXPECT_EQ(one.rms_delay_spread_s, 0.0);
  EXPECT_EQ(channelStatistics({path(0.0, 1e-7, 0.0)}).num_paths, 0);
  EXPECT_THROW(channelStatistics({}, 0), std::invalid_argument);
}

TEST(ChannelStatistics, MediansSkipEmptySamplesAndMissingSeconds) {
  ChannelStatistics a, b, c, empty, single;
  a.num_paths = b.num_paths = c.num_paths = 5;
  a.within_20db = 1, b.within_20db = 3, c.within_20db = 5;
  a.second_rel_db = -2.0, b.second_rel_db = -4.0, c.second_rel_db = -9.0;
  a.rms_delay_spread_s = 3e-9, b.rms_delay_spread_s = 1e-9, c.rms_delay_spread_s = 2e-9;
  single.num_paths = 1;
  single.within_20db = 1;
  single.second_rel_db = std::nan("");
  const ChannelStatisticsMedians m = medianStatistics({a, empty, b, c, single});
  EXPECT_EQ(m.samples, 4);
  EXPECT_DOUBLE_EQ(m.within_20db, 2.0);            // median of 1, 1, 3, 5
  EXPECT_DOUBLE_EQ(m.second_rel_db, -4.0);         // of -2, -4, -9 (the single path has none)
  EXPECT_DOUBLE_EQ(m.rms_delay_spread_s, 1.5e-9);  // of 0, 1, 2, 3 ns
  EXPECT_THROW(medianStatistics({empty}), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::cosim
