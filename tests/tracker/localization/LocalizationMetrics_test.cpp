// Position-error statistics and the chi-square helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "tracker/common/Statistics.h"
#include "tracker/localization/LocalizationMetrics.h"

namespace canyon::tracker {
namespace {

TEST(LocalizationMetrics, PercentilesInterpolateLikeNumpy) {
  // numpy.percentile([1..10], q) for q = 50, 80, 95: 5.5, 8.2, 9.55.
  std::vector<double> v{10, 3, 1, 4, 2, 6, 5, 8, 7, 9};
  EXPECT_NEAR(percentile(v, 50.0), 5.5, 1e-12);
  EXPECT_NEAR(percentile(v, 80.0), 8.2, 1e-12);
  EXPECT_NEAR(percentile(v, 95.0), 9.55, 1e-12);
  EXPECT_NEAR(percentile(v, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(percentile(v, 100.0), 10.0, 1e-12);
  EXPECT_TRUE(std::isnan(percentile({}, 50.0)));  // tracker/common/Statistics.h: NaN for no value
  const ErrorStatistics s = errorStatistics(v);
  EXPECT_EQ(s.count, 10);
  EXPECT_NEAR(s.p80, 8.2, 1e-12);
  EXPECT_NEAR(s.mean, 5.5, 1e-12);
  EXPECT_EQ(errorStatistics({}).count, 0);
}

TEST(LocalizationMetrics, RecorderPerEstimatorAndCsv) {
  PositionErrorRecorder rec;
  rec.add("wls", Eigen::Vector2d(3, 4), Eigen::Vector2d(0, 0));
  rec.add("wls", Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 0));
  rec.add("ekf", Eigen::Vector2d(0.5, 0), Eigen::Vector2d(0, 0));
  rec.add("ekf", Eigen::Vector2d(std::nan(""), 0), Eigen::Vector2d(0, 0));
  rec.addNoFix("wls");
  EXPECT_EQ(rec.estimators(), (std::vector<std::string>{"ekf", "wls"}));
  EXPECT_EQ(rec.errors("wls"), (std::vector<double>{5.0, 1.0}));
  EXPECT_EQ(rec.noFixCount("wls"), 1);
  EXPECT_EQ(rec.noFixCount("ekf"), 1);
  EXPECT_EQ(rec.statistics("ekf").count, 1);
  EXPECT_NEAR(rec.statistics("wls").mean, 3.0, 1e-12);
  EXPECT_EQ(rec.statistics("ukf").count, 0);
  std::ostringstream os;
  rec.writeCsv(os);
  EXPECT_EQ(os.str(), "estimator,error_m\nekf,0.5\nwls,5\nwls,1\n");

  const std::string path = ::testing::TempDir() + "/canyon_position_errors.csv";
  std::string error;
  ASSERT_TRUE(rec.writeCsvFile(path, &error)) << error;
  std::ifstream f(path);
  std::stringstream back;
  back << f.rdbuf();
  EXPECT_EQ(back.str(), os.str());
  std::remove(path.c_str());
  EXPECT_FALSE(rec.writeCsvFile("/nonexistent_dir/x.csv", &error));
  EXPECT_FALSE(error.empty());
}

TEST(LocalizationMetrics, ChiSquareMatchesTables) {
  EXPECT_NEAR(chiSquareQuantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chiSquareQuantile(0.95, 2), 5.991465, 1e-5);
  EXPECT_NEAR(chiSquareQuantile(0.999, 2), 13.815511, 1e-5);
  EXPECT_NEAR(chiSquareQuantile(0.999, 5), 20.515006, 1e-5);
  EXPECT_NEAR(chiSquareQuantile(0.025, 4), 0.484419, 1e-5);
  EXPECT_NEAR(chiSquareQuantile(0.975, 200), 241.057896, 1e-5);  // mpmath
  EXPECT_NEAR(chiSquareQuantile(0.025, 200), 162.727983, 1e-5);
  EXPECT_NEAR(chiSquareCdf(2.0, 2), 1.0 - std::exp(-1.0), 1e-12);
  EXPECT_TRUE(std::isnan(chiSquareQuantile(1.5, 2)));
}

TEST(LocalizationMetrics, Nees) {
  Eigen::MatrixXd p(2, 2);
  p << 4.0, 0.0, 0.0, 1.0;
  Eigen::VectorXd e(2);
  e << 2.0, 1.0;
  EXPECT_NEAR(normalizedEstimationErrorSquared(e, p), 2.0, 1e-12);
}

}  // namespace
}  // namespace canyon::tracker
