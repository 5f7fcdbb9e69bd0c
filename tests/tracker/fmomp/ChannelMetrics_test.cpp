#include "tracker/fmomp/ChannelMetrics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"
#include "tracker/common/Statistics.h"

namespace canyon::tracker {
namespace {

TEST(ChannelMetricsTest, PercentilesInterpolateLinearly) {
  EXPECT_DOUBLE_EQ(percentile({3.0, 1.0, 2.0, 4.0, 5.0}, 50.0), 3.0);
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0, 3.0, 4.0}, 50.0), 2.5);
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 80.0), 4.2);  // numpy: 4.2
  EXPECT_DOUBLE_EQ(percentile({7.0}, 95.0), 7.0);
  EXPECT_TRUE(std::isnan(percentile({}, 50.0)));
}

TEST(ChannelMetricsTest, MatchesEachEstimateToTheClosestTruthAndSplitsByGain) {
  std::vector<TruePath> truth(2);
  truth[0].delay_rx_s = 50e-9;
  truth[0].aoa_local = {degToRad(10.0), degToRad(5.0)};
  truth[0].aod_local = {degToRad(-20.0), degToRad(-8.0)};
  truth[1].delay_rx_s = 58e-9;
  truth[1].aoa_local = {degToRad(40.0), degToRad(-5.0)};
  truth[1].aod_local = {degToRad(-20.0), degToRad(-15.0)};

  ZMatrix z(3, kZColumns);
  // Close to truth 0: 0.5 ns late, AoA az +1 deg.
  z.row(0) << 1e-5, 50.5e-9, degToRad(11.0), degToRad(5.0), degToRad(-20.0), degToRad(-8.0);
  // Close to truth 1: AoD el -2 deg; weak.
  z.row(1) << 1e-6, 58e-9, degToRad(40.0), degToRad(-5.0), degToRad(-20.0), degToRad(-17.0);
  // Between, nearer truth 1 in delay.
  z.row(2) << 5e-6, 57e-9, degToRad(38.0), degToRad(-4.0), degToRad(-19.0), degToRad(-14.0);
  const std::vector<PathError> e = matchToTruth(z, 3, truth);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].truth_index, 0);
  EXPECT_NEAR(e[0].delay_ns, 0.5, 1e-9);
  EXPECT_NEAR(e[0].aoa_az_deg, 1.0, 1e-9);
  EXPECT_NEAR(e[0].distance, std::sqrt(0.25 + 1.0), 1e-9);
  EXPECT_EQ(e[1].truth_index, 1);
  EXPECT_NEAR(e[1].aod_el_deg, 2.0, 1e-9);
  EXPECT_NEAR(e[1].gain_db, -120.0, 1e-9);
  EXPECT_EQ(e[2].truth_index, 1);

  ChannelErrorAccumulator acc;
  acc.add(e);
  const ChannelErrorSummary s = acc.summary();
  EXPECT_EQ(s.delay_ns.count, 3);
  EXPECT_NEAR(s.delay_ns.p50, 0.5, 1e-9);
  ASSERT_EQ(s.angles_by_gain.size(), 4u);  // < -120, [-120, -110), [-110, -100), >= -100
  EXPECT_EQ(s.angles_by_gain[0].aoa_az_deg.count, 0);
  EXPECT_EQ(s.angles_by_gain[1].aod_el_deg.count, 1);  // -120 dB
  EXPECT_NEAR(s.angles_by_gain[1].aod_el_deg.p50, 2.0, 1e-9);
  EXPECT_EQ(s.angles_by_gain[2].aoa_az_deg.count, 1);  // 5e-6: -106 dB
  EXPECT_EQ(s.angles_by_gain[3].aoa_az_deg.count, 1);  // 1e-5: -100 dB
}

TEST(ChannelMetricsTest, EstimateInputKeepsDetectedPathsOnly) {
  ArrayChannelEstimate est;
  est.paths.resize(2);
  est.z = ZMatrix::Zero(2, kZColumns);
  est.z(0, kZDelay) = 10e-9;
  est.z(1, kZDelay) = 30e-9;
  est.paths[0].detected = true;
  std::vector<TruePath> truth(1);
  truth[0].delay_rx_s = 10e-9;
  EXPECT_EQ(matchToTruth(est, truth).size(), 1u);
  ChannelMetricsOptions all;
  all.detected_only = false;
  EXPECT_EQ(matchToTruth(est, truth, all).size(), 2u);
  EXPECT_TRUE(matchToTruth(est, {}).empty());
}

TEST(ChannelMetricsTest, OptionsValidation) {
  ChannelMetricsOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.gain_bin_edges_db = {-100.0, -110.0};
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("gain_bin_edges_db"), std::string::npos);
}

}  // namespace
}  // namespace canyon::tracker
