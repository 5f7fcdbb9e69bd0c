#include "channel/sources/AuthorsRaytraceSource.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

namespace canyon::channel {
namespace {

const std::string kDataDir = CANYON_DATA_DIR "/authors_raytrace/ds1";
const char* kFiles[] = {"AP_pos.txt", "UE_pos.txt", "Info_selected.txt", "orisPerShot.mat",
                        "Num_inters.mat"};

class AuthorsRaytraceSourceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { source_ = new AuthorsRaytraceSource(kDataDir); }
  static void TearDownTestSuite() {
    delete source_;
    source_ = nullptr;
  }
  static AuthorsRaytraceSource* source_;
};
AuthorsRaytraceSource* AuthorsRaytraceSourceTest::source_ = nullptr;

TEST_F(AuthorsRaytraceSourceTest, ReadsTheTrajectory) {
  const AuthorsRaytraceSource& s = *source_;
  ASSERT_EQ(s.numSnapshots(), 190);
  EXPECT_NEAR((s.bsPosition() - Eigen::Vector3d(120.0, -21.0034, 5.0)).norm(), 0.0, 1e-12);
  const EgoPose first = s.egoPose(0);
  EXPECT_NEAR(first.center_world_m.x(), 121.87, 0.01);
  const EgoPose last = s.egoPose(189);
  EXPECT_NEAR(last.center_world_m.x(), 153.37, 0.01);
  for (int k = 0; k < s.numSnapshots(); ++k) {
    const EgoPose pose = s.egoPose(k);
    EXPECT_GE(pose.center_world_m.y(), -2.06);
    EXPECT_LE(pose.center_world_m.y(), -1.56);
    EXPECT_GE(radToDeg(pose.heading_rad), -1.3);
    EXPECT_LE(radToDeg(pose.heading_rad), 2.8);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      ASSERT_EQ(s.pathsAt(k)[a].size(), 12U);
      EXPECT_NEAR(s.arrayPositions(k)[a].z(), 1.6, 1e-9);
      double previous = 1.0;
      for (const Path& p : s.pathsAt(k)[a]) {
        EXPECT_LE(std::norm(p.gain), previous * (1.0 + 1e-9));  // sorted by decreasing power
        previous = std::norm(p.gain);
        EXPECT_GT(p.delay_s, 60e-9);
        EXPECT_LT(p.delay_s, 760e-9);
        EXPECT_GT(p.aoa_az_rad, -kPi);
        EXPECT_LE(p.aoa_az_rad, kPi);
      }
    }
  }
  // Step 1 of the centre: 0.1667 m at 60 km/h and 10 ms.
  EXPECT_NEAR((s.egoPose(1).center_world_m - first.center_world_m).norm(), 0.1667, 0.01);
}

TEST_F(AuthorsRaytraceSourceTest, ConvertsTheFirstPathOfTheFile) {
  // Info_selected.txt line 1: 46.9658 deg, 9.33329004e-08 s, -101.802 dBm, AoA (44.1254,
  // 12.0308), AoD (70.7191, -5.4555); export transmit power 0 dBm by default.
  const Path& p = source_->pathsAt(0)[0][0];
  EXPECT_NEAR(10.0 * std::log10(std::norm(p.gain)), -101.802, 1e-9);
  EXPECT_NEAR(radToDeg(std::arg(p.gain)), 46.9658, 1e-9);
  EXPECT_DOUBLE_EQ(p.delay_s, 9.33329004e-08);
  EXPECT_NEAR(radToDeg(p.aoa_az_rad), 44.1254, 1e-9);
  EXPECT_NEAR(radToDeg(p.aoa_el_rad), 12.0308, 1e-9);
  EXPECT_NEAR(radToDeg(p.aod_az_rad), 70.7191, 1e-9);
  EXPECT_NEAR(radToDeg(p.aod_el_rad), -5.4555, 1e-9);
  for (const Interaction& i : p.interactions) EXPECT_EQ(i.surface_id, -1);
  // Another export power scales every |gain|^2.
  AuthorsRaytraceOptions options;
  options.export_tx_power_dbm = 30.0;
  const AuthorsRaytraceSource scaled(kDataDir, options);
  EXPECT_NEAR(10.0 * std::log10(std::norm(scaled.pathsAt(0)[0][0].gain)), -131.802, 1e-9);
}

TEST_F(AuthorsRaytraceSourceTest, LosPathsMatchTheGeometry) {
  const AuthorsRaytraceSource& s = *source_;
  int los_blocks = 0;
  int right_los = 0;
  double worst_delay_ns = 0.0, worst_angle_deg = 0.0;
  for (int k = 0; k < s.numSnapshots(); k += 7) {
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      for (const Path& p : s.pathsAt(k)[a]) {
        if (p.order != 0) continue;
        ++los_blocks;
        right_los += a == 2;
        const Eigen::Vector3d d = s.arrayPositions(k)[a] - s.bsPosition();  // BS -> array
        const double delay_s = d.norm() / kSpeedOfLight_mps;
        const double aod_az = std::atan2(d.y(), d.x());
        const double aod_el = std::asin(d.z() / d.norm());
        const double aoa_az = std::atan2(-d.y(), -d.x());
        const double aoa_el = -aod_el;
        const double delay_err_ns = std::abs(p.delay_s - delay_s) * 1e9;
        const double angle_err_deg = radToDeg(std::max(
            {std::abs(radio::wrapToPi(p.aod_az_rad - aod_az)), std::abs(p.aod_el_rad - aod_el),
             std::abs(radio::wrapToPi(p.aoa_az_rad - aoa_az)), std::abs(p.aoa_el_rad - aoa_el)}));
        EXPECT_LT(delay_err_ns, 0.001) << "snapshot " << k << " array " << a;
        EXPECT_LT(angle_err_deg, 0.005) << "snapshot " << k << " array " << a;
        worst_delay_ns = std::max(worst_delay_ns, delay_err_ns);
        worst_angle_deg = std::max(worst_angle_deg, angle_err_deg);
      }
    }
  }
  EXPECT_GE(los_blocks, 20);
  EXPECT_GE(right_los, 20);  // the right array always sees the BS
  std::printf("LOS paths checked: %d, worst delay error %.2g ns, worst angle error %.2g deg\n",
              los_blocks, worst_delay_ns, worst_angle_deg);
}

TEST_F(AuthorsRaytraceSourceTest, ArrayPositionsFollowTheEgoLayout) {
  const radio::EgoArrayLayout layout;
  for (int k = 0; k < source_->numSnapshots(); k += 10) {
    const EgoPose pose = source_->egoPose(k);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const Eigen::Vector3d expected =
          layout.worldPosition(a, pose.center_world_m, pose.heading_rad);
      EXPECT_LT((expected - source_->arrayPositions(k)[a]).norm(), 0.01) << k << " " << a;
    }
  }
}

TEST_F(AuthorsRaytraceSourceTest, PathsForAStepAndOutOfRange) {
  TrafficSnapshot snapshot;
  snapshot.step = 42;
  PathSet out;
  source_->paths(snapshot, &out);
  EXPECT_EQ(out[2].size(), 12U);
  EXPECT_EQ(out[2][0].delay_s, source_->pathsAt(42)[2][0].delay_s);
  snapshot.step = 190;
  source_->paths(snapshot, &out);
  for (const std::vector<Path>& v : out) EXPECT_TRUE(v.empty());
}

// --- malformed copies --------------------------------------------------------------------

std::vector<std::string> readLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

void writeLines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << "\n";
}

/// A fresh copy of ds1 in a temp directory, removed at destruction.
class DataCopy {
 public:
  explicit DataCopy(const std::string& name)
      : dir_((std::filesystem::temp_directory_path() /
              ("canyon_ds1_" + name + "_" + std::to_string(::getpid())))
                 .string()) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    for (const char* f : kFiles) {
      std::filesystem::copy_file(kDataDir + "/" + f, dir_ + "/" + f);
      std::filesystem::permissions(dir_ + "/" + f, std::filesystem::perms::owner_write,
                                   std::filesystem::perm_options::add);
    }
  }
  ~DataCopy() { std::filesystem::remove_all(dir_); }
  std::string file(const char* name) const { return dir_ + "/" + name; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

std::string errorOf(const std::string& dir) {
  try {
    AuthorsRaytraceSource source(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(AuthorsRaytraceSourceErrorsTest, WrongColumnCountNamesFileAndLine) {
  DataCopy copy("columns");
  std::vector<std::string> lines = readLines(copy.file("Info_selected.txt"));
  lines[4] += " 1.0";  // line 5 gets 8 columns
  writeLines(copy.file("Info_selected.txt"), lines);
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("Info_selected.txt:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 7 columns, found 8"), std::string::npos) << e;
}

TEST(AuthorsRaytraceSourceErrorsTest, NonNumberNamesFileAndLine) {
  DataCopy copy("number");
  std::vector<std::string> lines = readLines(copy.file("Info_selected.txt"));
  lines[20] = "12.5 abc -100 1 2 3 4";
  writeLines(copy.file("Info_selected.txt"), lines);
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("Info_selected.txt:21:"), std::string::npos) << e;
  EXPECT_NE(e.find("'abc' is not a finite number"), std::string::npos) << e;
  // In a position file too.
  DataCopy copy2("number_ue");
  std::vector<std::string> ue = readLines(copy2.file("UE_pos.txt"));
  ue[3] = "121.9 nan 1.6";
  writeLines(copy2.file("UE_pos.txt"), ue);
  const std::string e2 = errorOf(copy2.dir());
  EXPECT_NE(e2.find("UE_pos.txt:4:"), std::string::npos) << e2;
}

TEST(AuthorsRaytraceSourceErrorsTest, BlockWithoutTwelvePathsNamesFileAndLine) {
  DataCopy copy("block");
  std::vector<std::string> lines = readLines(copy.file("Info_selected.txt"));
  ASSERT_EQ(lines[12], "<ue>");
  lines.erase(lines.begin() + 3);  // block 0 now has 11 paths; its <ue> is on line 12
  writeLines(copy.file("Info_selected.txt"), lines);
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("Info_selected.txt:12:"), std::string::npos) << e;
  EXPECT_NE(e.find("block 0 ends with 11 paths, expected 12"), std::string::npos) << e;

  DataCopy truncated("truncated");
  std::vector<std::string> t = readLines(truncated.file("Info_selected.txt"));
  t.resize(t.size() - 5);  // the last block loses 5 paths
  writeLines(truncated.file("Info_selected.txt"), t);
  const std::string e2 = errorOf(truncated.dir());
  EXPECT_NE(e2.find("Info_selected.txt:" + std::to_string(t.size() + 1) + ":"), std::string::npos)
      << e2;
  EXPECT_NE(e2.find("ends with 7 paths"), std::string::npos) << e2;
}

TEST(AuthorsRaytraceSourceErrorsTest, SnapshotCountMismatchNamesBothFiles) {
  DataCopy copy("count");
  std::vector<std::string> ue = readLines(copy.file("UE_pos.txt"));
  ue.resize(ue.size() - 4);  // one snapshot fewer than the other files
  writeLines(copy.file("UE_pos.txt"), ue);
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("Info_selected.txt"), std::string::npos) << e;
  EXPECT_NE(e.find("UE_pos.txt"), std::string::npos) << e;
  EXPECT_NE(e.find("760 blocks"), std::string::npos) << e;

  DataCopy odd("odd");
  std::vector<std::string> ue2 = readLines(odd.file("UE_pos.txt"));
  ue2.pop_back();
  writeLines(odd.file("UE_pos.txt"), ue2);
  const std::string e2 = errorOf(odd.dir());
  EXPECT_NE(e2.find("not a multiple of 4"), std::string::npos) << e2;
}

TEST(AuthorsRaytraceSourceErrorsTest, TruncatedMatFileAndMissingFileAreNamed) {
  DataCopy copy("mat");
  {
    std::ifstream in(copy.file("Num_inters.mat"), std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    bytes.resize(bytes.size() / 2);
    std::ofstream out(copy.file("Num_inters.mat"), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("Num_inters.mat"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;

  DataCopy missing("missing");
  std::filesystem::remove(missing.file("AP_pos.txt"));
  const std::string e2 = errorOf(missing.dir());
  EXPECT_NE(e2.find("AP_pos.txt: cannot open file"), std::string::npos) << e2;
}

TEST(AuthorsRaytraceSourceErrorsTest, HeadingCountMismatchNamesTheMatFile) {
  DataCopy copy("ori");
  // Swap the headings for the interaction counts file: 'ori' is then absent.
  std::filesystem::copy_file(copy.file("Num_inters.mat"), copy.file("orisPerShot.mat"),
                             std::filesystem::copy_options::overwrite_existing);
  const std::string e = errorOf(copy.dir());
  EXPECT_NE(e.find("orisPerShot.mat"), std::string::npos) << e;
  EXPECT_NE(e.find("'ori'"), std::string::npos) << e;
}

}  // namespace
}  // namespace canyon::channel
