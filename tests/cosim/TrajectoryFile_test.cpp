// TrajectoryFileWriter / readTrajectoryFile: exact round trips, the atomic write, and one clear
// error (naming the file and the object) for every kind of bad file.
#include "cosim/records/TrajectoryFile.h"
#include "cosim/records/OutputFile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path tempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "canyon_trajectory_file_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + ".partial");
  return p;
}

/// A record with every field set from `seed`, varied path counts (some arrays without paths),
/// NaN rows in z and NaN odometry, so that padding and counts are exercised.
TrajectoryRecord syntheticRecord(int index, int num_steps, int num_paths, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  TrajectoryRecord r;
  r.index = index;
  r.seed = 0xFEDCBA9876543210ull ^ seed;  // > 2^63: the full uint64 range survives
  r.start_x_m = 12.345 + index;
  r.lane = 3;
  r.end = index % 2 ? "ego_reached_road_end" : "completed";
  r.config_ini = "[run]\nseed = " + std::to_string(seed) + "\n# \xc3\xa9 unicode\n";
  r.num_paths = num_paths;
  r.dt_s = 0.01;
  r.split = index % 2 ? "test" : "train";
  r.fused = index % 2 == 0;  // records with and without the fused datasets
  r.mcrb = index % 3 != 2;   // and with and without the mcrb group
  for (int t = 0; t < num_steps; ++t) {
    TrajectoryStep s;
    s.step = t;
    s.time_s = t * r.dt_s;
    s.true_xy_m = {u(rng) * 50, u(rng)};
    s.true_heading_rad = u(rng) * 0.01;
    s.true_speed_mps = 16 + u(rng);
    s.true_clock_error_s = u(rng) * 1e-8;
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const int n_paths = (t + a) % 5 == 0 ? 0 : (t * 7 + a * 3) % 11;
      for (int p = 0; p < n_paths; ++p) {
        channel::Path path;
        path.gain = {u(rng) * 1e-5, u(rng) * 1e-5};
        path.delay_s = 1e-7 + u(rng) * 1e-8;
        path.aod_az_rad = u(rng);
        path.aod_el_rad = u(rng) * 0.3;
        path.aoa_az_rad = u(rng);
        path.aoa_el_rad = u(rng) * 0.3;
        path.order = p % 4;
        s.true_paths[a].push_back(path);
      }
      s.los[a] = n_paths > 0 && (t + a) % 3 != 0;
      s.z[a].resize(num_paths, tracker::kZColumns);
      s.z_detected[a].resize(num_paths);
      for (int k = 0; k < num_paths; ++k) {
        s.z_detected[a][k] = (k + t) % 3 == 0 ? 1 : 0;
        for (int c = 0; c < tracker::kZColumns; ++c)
          s.z[a](k, c) = (t + a + k) % 7 == 0 ? kNaN : u(rng);
      }
    }
    s.selected_array = t % 5 - 1;  // -1 .. 3
    s.compensation_heading_rad = t % 4 == 0 ? kNaN : u(rng);
    s.wls = {t % 3 != 0, Eigen::Vector2d(u(rng), u(rng))};
    s.wls_clock_error_s = u(rng) * 1e-8;
    s.ekf = {t > 0, Eigen::Vector2d(u(rng), u(rng))};
    s.ukf = {t > 1, Eigen::Vector2d(u(rng), u(rng))};
    s.vpchat = {t % 2 == 0, Eigen::Vector2d(u(rng), u(rng))};
    s.vochat_valid = t % 2 == 1;
    s.vochat_heading_rad = u(rng);
    if (r.fused) {
      s.fused = {t % 3 != 1, Eigen::Vector2d(u(rng), u(rng))};
      s.fused_heading_rad = s.fused.valid ? u(rng) : kNaN;
    }
    s.odometry_speed_mps = t == 0 ? kNaN : u(rng) + 16;
    s.odometry_yaw_rate_rps = t == 0 ? kNaN : u(rng) * 0.1;
    if (index % 2 == 1 && t % 4 != 3) {  // the crlb group (metrics.crlb), some steps without
      bounds::StepBound& b = s.crlb;
      b.computed = true;
      b.pose.valid = t % 5 != 0;
      b.pose.position_m = b.pose.valid ? u(rng) * 1e-4 : kNaN;
      b.pose.heading_rad = b.pose.valid ? u(rng) * 1e-6 : kNaN;
      b.pose.clock_s = b.pose.valid ? u(rng) * 1e-13 : kNaN;
      b.pose.position_known_heading_m = b.pose.valid ? u(rng) * 1e-4 : kNaN;
      b.pose.los_paths = t % 4;
      b.pose.reflection_paths = t % 7;
      for (int a = 0; a < radio::kNumEgoArrays; ++a) {
        if ((t + a) % 3 == 0) continue;  // no reference path
        bounds::PathBound& p = b.reference_path[static_cast<std::size_t>(a)];
        p.valid = true;
        p.delay_s = u(rng) * 1e-14;
        p.aoa_az_rad = u(rng) * 1e-6;
        p.aoa_el_rad = u(rng) * 1e-6;
        p.aod_az_rad = u(rng) * 1e-6;
        p.aod_el_rad = u(rng) * 1e-6;
        b.reference_path_index[static_cast<std::size_t>(a)] = static_cast<std::int8_t>(a + 1);
        b.reference_path_los[static_cast<std::size_t>(a)] = a % 2 == 0;
      }
    }
    if (r.mcrb && t % 3 == 0) {  // computed every 3rd step, some unbounded
      StepMisspecifiedBound& b = s.mcrb;
      b.computed = true;
      if (t % 2 == 0) {
        b.lb_position_m = u(rng) * 1e-2;
        b.mcrb_position_m = u(rng) * 1e-5;
      }
      for (std::size_t a = 0; a < b.lb_delay_s.size(); ++a) {
        if ((t + static_cast<int>(a)) % 2 == 1) continue;  // no reference path
        b.lb_delay_s[a] = u(rng) * 1e-11;
        b.mcrb_delay_s[a] = u(rng) * 1e-14;
      }
    }
    r.steps.push_back(std::move(s));
  }
  return r;
}

/// Equal, or both NaN: the file must carry doubles bit for bit.
bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

void expectSameRecord(const TrajectoryRecord& a, const TrajectoryRecord& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.start_x_m, b.start_x_m);
  EXPECT_EQ(a.lane, b.lane);
  EXPECT_EQ(a.end, b.end);
  EXPECT_EQ(a.config_ini, b.config_ini);
  EXPECT_EQ(a.num_paths, b.num_paths);
  EXPECT_EQ(a.dt_s, b.dt_s);
  EXPECT_EQ(a.split, b.split);
  EXPECT_EQ(a.fused, b.fused);
  EXPECT_EQ(a.mcrb, b.mcrb);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t t = 0; t < a.steps.size(); ++t) {
    SCOPED_TRACE("step " + std::to_string(t));
    const TrajectoryStep& x = a.steps[t];
    const TrajectoryStep& y = b.steps[t];
    EXPECT_EQ(x.step, y.step);
    EXPECT_EQ(x.time_s, y.time_s);
    EXPECT_EQ(x.true_xy_m, y.true_xy_m);
    EXPECT_EQ(x.true_heading_rad, y.true_heading_rad);
    EXPECT_EQ(x.true_speed_mps, y.true_speed_mps);
    EXPECT_EQ(x.true_clock_error_s, y.true_clock_error_s);
    EXPECT_EQ(x.los, y.los);
    for (int a_i = 0; a_i < radio::kNumEgoArrays; ++a_i) {
      ASSERT_EQ(x.true_paths[a_i].size(), y.true_paths[a_i].size()) << "array " << a_i;
      for (std::size_t p = 0; p < x.true_paths[a_i].size(); ++p) {
        const channel::Path& px = x.true_paths[a_i][p];
        const channel::Path& py = y.true_paths[a_i][p];
        EXPECT_EQ(px.gain, py.gain);
        EXPECT_EQ(px.delay_s, py.delay_s);
        EXPECT_EQ(px.aod_az_rad, py.aod_az_rad);
        EXPECT_EQ(px.aod_el_rad, py.aod_el_rad);
        EXPECT_EQ(px.aoa_az_rad, py.aoa_az_rad);
        EXPECT_EQ(px.aoa_el_rad, py.aoa_el_rad);
        EXPECT_EQ(px.order, py.order);
        for (int j = 0; j < px.order; ++j)
          EXPECT_EQ(px.interactions[static_cast<std::size_t>(j)].mechanism,
                    py.interactions[static_cast<std::size_t>(j)].mechanism);
      }
      ASSERT_EQ(x.z[a_i].rows(), y.z[a_i].rows());
      for (int k = 0; k < x.z[a_i].rows(); ++k)
        for (int c = 0; c < tracker::kZColumns; ++c)
          EXPECT_TRUE(same(x.z[a_i](k, c), y.z[a_i](k, c))) << "z " << a_i << " " << k << " " << c;
      EXPECT_EQ(x.z_detected[a_i], y.z_detected[a_i]);
    }
    EXPECT_EQ(x.selected_array, y.selected_array);
    EXPECT_TRUE(same(x.compensation_heading_rad, y.compensation_heading_rad));
    EXPECT_EQ(x.wls.valid, y.wls.valid);
    EXPECT_EQ(x.wls.xy_m, y.wls.xy_m);
    EXPECT_EQ(x.wls_clock_error_s, y.wls_clock_error_s);
    EXPECT_EQ(x.ekf.valid, y.ekf.valid);
    EXPECT_EQ(x.ekf.xy_m, y.ekf.xy_m);
    EXPECT_EQ(x.ukf.valid, y.ukf.valid);
    EXPECT_EQ(x.ukf.xy_m, y.ukf.xy_m);
    EXPECT_EQ(x.vpchat.valid, y.vpchat.valid);
    EXPECT_EQ(x.vpchat.xy_m, y.vpchat.xy_m);
    EXPECT_EQ(x.vochat_valid, y.vochat_valid);
    EXPECT_EQ(x.vochat_heading_rad, y.vochat_heading_rad);
    EXPECT_EQ(x.fused.valid, y.fused.valid);
    EXPECT_EQ(x.fused.xy_m, y.fused.xy_m);
    EXPECT_TRUE(same(x.fused_heading_rad, y.fused_heading_rad));
    EXPECT_TRUE(same(x.odometry_speed_mps, y.odometry_speed_mps));
    EXPECT_TRUE(same(x.odometry_yaw_rate_rps, y.odometry_yaw_rate_rps));
    EXPECT_EQ(x.crlb.computed, y.crlb.computed);
    EXPECT_EQ(x.mcrb.computed, y.mcrb.computed);
    EXPECT_TRUE(same(x.mcrb.lb_position_m, y.mcrb.lb_position_m));
    EXPECT_TRUE(same(x.mcrb.mcrb_position_m, y.mcrb.mcrb_position_m));
    for (std::size_t k = 0; k < x.mcrb.lb_delay_s.size(); ++k) {
      EXPECT_TRUE(same(x.mcrb.lb_delay_s[k], y.mcrb.lb_delay_s[k]));
      EXPECT_TRUE(same(x.mcrb.mcrb_delay_s[k], y.mcrb.mcrb_delay_s[k]));
    }
    EXPECT_EQ(x.crlb.pose.valid, y.crlb.pose.valid);
    EXPECT_TRUE(same(x.crlb.pose.position_m, y.crlb.pose.position_m));
    EXPECT_TRUE(same(x.crlb.pose.heading_rad, y.crlb.pose.heading_rad));
    EXPECT_TRUE(same(x.crlb.pose.clock_s, y.crlb.pose.clock_s));
    EXPECT_TRUE(same(x.crlb.pose.position_known_heading_m, y.crlb.pose.position_known_heading_m));
    EXPECT_EQ(x.crlb.pose.los_paths, y.crlb.pose.los_paths);
    EXPECT_EQ(x.crlb.pose.reflection_paths, y.crlb.pose.reflection_paths);
    EXPECT_EQ(x.crlb.reference_path_index, y.crlb.reference_path_index);
    EXPECT_EQ(x.crlb.reference_path_los, y.crlb.reference_path_los);
    for (int a_i = 0; a_i < radio::kNumEgoArrays; ++a_i) {
      const bounds::PathBound& px = x.crlb.reference_path[static_cast<std::size_t>(a_i)];
      const bounds::PathBound& py = y.crlb.reference_path[static_cast<std::size_t>(a_i)];
      EXPECT_EQ(px.valid, py.valid) << "array " << a_i;
      EXPECT_TRUE(same(px.delay_s, py.delay_s));
      EXPECT_TRUE(same(px.aoa_az_rad, py.aoa_az_rad));
      EXPECT_TRUE(same(px.aoa_el_rad, py.aoa_el_rad));
      EXPECT_TRUE(same(px.aod_az_rad, py.aod_az_rad));
      EXPECT_TRUE(same(px.aod_el_rad, py.aod_el_rad));
    }
  }
}

void writeFile(const fs::path& path, const std::vector<TrajectoryRecord>& records) {
  TrajectoryFileWriter w(path, "[run]\nseed = 7\n");
  for (const TrajectoryRecord& r : records) w.write(r);
  w.close();
}

using canyon::cosim::testing::slurp;

/// Replaces every occurrence of `from` by `to` (same length) in the file's bytes.
int patchBytes(const fs::path& p, const std::string& from, const std::string& to) {
  EXPECT_EQ(from.size(), to.size());
  std::string bytes = slurp(p);
  int n = 0;
  for (std::size_t at = bytes.find(from); at != std::string::npos; at = bytes.find(from, at + 1)) {
    bytes.replace(at, from.size(), to);
    ++n;
  }
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return n;
}

/// The message readTrajectoryFile throws for `p` ("" when it does not throw).
std::string readError(const fs::path& p) {
  try {
    readTrajectoryFile(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

/// `v` as C99 hex float text, which Python's float.fromhex reads back exactly.
std::string hex(double v) {
  std::ostringstream o;
  o << std::hexfloat << v;
  return o.str();
}

bool havePythonH5py() {
  return std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0;
}

TEST(TrajectoryFile, RoundTripIsExactForEveryField) {
  const fs::path p = tempFile("roundtrip.h5");
  // Written out of index order: the reader returns index order.
  const std::vector<TrajectoryRecord> in = {syntheticRecord(3, 23, 5, 11),
                                            syntheticRecord(1, 40, 5, 12)};
  writeFile(p, in);
  EXPECT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p.string() + ".partial"));
  const std::vector<TrajectoryRecord> out = readTrajectoryFile(p);
  ASSERT_EQ(out.size(), 2u);
  expectSameRecord(in[1], out[0]);
  expectSameRecord(in[0], out[1]);
}

bool fileContains(const fs::path& p, const std::string& text) {
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes.find(text) != std::string::npos;
}

TEST(TrajectoryFile, InteractionKindsRoundTripAndAreOnlyWrittenWhenUsed) {
  // Specular only (every interaction a reflection): no interaction_kinds dataset, as before.
  const fs::path plain = tempFile("kinds_plain.h5");
  writeFile(plain, {syntheticRecord(0, 6, 3, 21)});
  EXPECT_FALSE(fileContains(plain, "interaction_kinds"));
  // Diffuse and diffracting interactions: written, and read back per interaction.
  TrajectoryRecord r = syntheticRecord(0, 6, 3, 22);
  int tagged = 0;
  for (TrajectoryStep& s : r.steps)
    for (auto& paths : s.true_paths)
      for (channel::Path& p : paths)
        for (int j = 0; j < p.order; ++j) {
          const int m = (j + tagged++) % 3;
          p.interactions[static_cast<std::size_t>(j)].mechanism =
              static_cast<channel::InteractionKind>(m);
        }
  ASSERT_GT(tagged, 10);
  const fs::path kinds = tempFile("kinds.h5");
  writeFile(kinds, {r});
  EXPECT_TRUE(fileContains(kinds, "interaction_kinds"));
  const std::vector<TrajectoryRecord> out = readTrajectoryFile(kinds);
  ASSERT_EQ(out.size(), 1u);
  expectSameRecord(r, out[0]);
}

TEST(TrajectoryFile, RoundTripWithoutEstimatesOrPaths) {
  // A run without the tracker (num_paths = 0) and a step with no path on any array.
  const fs::path p = tempFile("empty_parts.h5");
  TrajectoryRecord r = syntheticRecord(0, 3, 0, 5);
  for (auto& paths : r.steps[1].true_paths) paths.clear();
  TrajectoryRecord none = syntheticRecord(2, 0, 0, 6);  // no steps at all
  writeFile(p, {r, none});
  const std::vector<TrajectoryRecord> out = readTrajectoryFile(p);
  ASSERT_EQ(out.size(), 2u);
  expectSameRecord(r, out[0]);
  expectSameRecord(none, out[1]);
}

TEST(TrajectoryFile, WriterWithoutCloseLeavesNothing) {
  const fs::path p = tempFile("unclosed.h5");
  {
    TrajectoryFileWriter w(p, "");
    w.write(syntheticRecord(0, 5, 5, 1));
    EXPECT_FALSE(fs::exists(p)) << "the file appears only at close()";
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(temporaryPathOf(p)));
}

TEST(TrajectoryFile, WriterRejectsDuplicateIndexAndWrongZRows) {
  const fs::path p = tempFile("bad_writes.h5");
  TrajectoryFileWriter w(p, "");
  w.write(syntheticRecord(4, 3, 5, 1));
  EXPECT_THROW(w.write(syntheticRecord(4, 3, 5, 2)), std::invalid_argument);
  TrajectoryRecord r = syntheticRecord(5, 3, 5, 3);
  r.steps[2].z[1].resize(4, tracker::kZColumns);
  try {
    w.write(r);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step 2 array 1"), std::string::npos) << e.what();
  }
}

TEST(TrajectoryFile, WriterNamesTheFileItCannotCreate) {
  const fs::path p = fs::temp_directory_path() / "canyon_no_such_dir" / "x" / "out.h5";
  fs::remove_all(fs::temp_directory_path() / "canyon_no_such_dir");
  try {
    TrajectoryFileWriter w(p, "");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(TrajectoryFile, TruncatedFileIsAClearError) {
  const fs::path p = tempFile("truncated.h5");
  writeFile(p, {syntheticRecord(0, 60, 5, 1)});
  fs::resize_file(p, fs::file_size(p) / 2);
  const std::string e = readError(p);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
}

TEST(TrajectoryFile, NonHdf5FileIsAClearError) {
  const fs::path p = tempFile("not_hdf5.h5");
  std::ofstream(p) << "step,time_s\n0,0.0\n";
  const std::string e = readError(p);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open as an HDF5 file"), std::string::npos) << e;
  EXPECT_NE(readError(tempFile("does_not_exist.h5")).find("no such file"), std::string::npos);
}

TEST(TrajectoryFile, WrongFormatAttributeIsAClearError) {
  const fs::path p = tempFile("wrong_format.h5");
  writeFile(p, {syntheticRecord(0, 5, 5, 1)});
  ASSERT_GE(patchBytes(p, "canyon-cosim trajectories", "canyon-cosim trajectorieZ"), 1);
  const std::string e = readError(p);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("'format'"), std::string::npos) << e;
  EXPECT_NE(e.find("trajectorieZ"), std::string::npos) << e;
}

TEST(TrajectoryFile, MissingDatasetIsNamed) {
  const fs::path p = tempFile("missing_dataset.h5");
  writeFile(p, {syntheticRecord(0, 5, 5, 1)});
  // Renaming the link (same length, same sort position) makes the dataset disappear.
  ASSERT_GE(patchBytes(p, "odometry_yaw_rate_rps", "odometry_yaw_rate_rpX"), 1);
  const std::string e = readError(p);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("/trajectories/0000/odometry_yaw_rate_rps: missing dataset"), std::string::npos)
      << e;
}

TEST(TrajectoryFile, H5pyReadsTheLayoutOfDocsDatasetMd) {
  if (!havePythonH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path p = tempFile("for_h5py.h5");
  const TrajectoryRecord r = syntheticRecord(7, 9, 5, 3);
  writeFile(p, {r});
  // Checks shapes, dtypes, padding and a few values against what was written.
  std::ostringstream py;
  const TrajectoryStep& s = r.steps[4];
  ASSERT_GE(s.true_paths[0].size(), 2u);
  ASSERT_FALSE(std::isnan(s.z[2](2, 3)));
  int pmax = 0;
  for (const TrajectoryStep& st : r.steps)
    for (const auto& paths : st.true_paths) pmax = std::max<int>(pmax, paths.size());
  py << "import h5py, numpy as np, sys\n"
     << "f = h5py.File('" << p.string() << "', 'r')\n"
     << "assert f.attrs['format'] == 'canyon-cosim trajectories', f.attrs['format']\n"
     << "assert f.attrs['format_version'] == 1 and f.attrs['num_trajectories'] == 1\n"
     << "g = f['trajectories/0007']\n"
     << "assert g.attrs['split'] == 'test' and g.attrs['seed'] == " << r.seed << "\n"
     << "assert g.attrs['num_steps'] == 9 and g.attrs['num_paths'] == 5\n"
     << "T, P = 9, " << pmax << "\n"
     << "assert g['z'].shape == (T, 4, 5, 6) and g['z'].dtype == np.float64\n"
     << "assert g['z_detected'].shape == (T, 4, 5) and g['z_detected'].dtype == np.uint8\n"
     << "assert g['true_paths/gain_re'].shape == (T, 4, P)\n"
     << "assert g['true_paths/order'].dtype == np.int8 and g['los'].dtype == np.uint8\n"
     << "assert g['selected_array'].dtype == np.int8 and g['true_xy_m'].shape == (T, 2)\n"
     << "c = g['true_paths/count'][4]\n"
     << "assert list(c) == [" << s.true_paths[0].size() << "," << s.true_paths[1].size() << ","
     << s.true_paths[2].size() << "," << s.true_paths[3].size() << "], c\n"
     << "o = g['true_paths/order'][4]\n"
     << "for a in range(4):\n"
     << "  assert (o[a, c[a]:] == -1).all() and np.isnan(g['true_paths/delay_s'][4, a, "
        "c[a]:]).all()\n"
     << "x = lambda h: float.fromhex(h)\n"
     << "assert g['true_xy_m'][4, 0] == x('" << hex(s.true_xy_m.x()) << "')\n"
     << "assert g['z'][4, 2, 2, 3] == x('" << hex(s.z[2](2, 3)) << "')\n"
     << "assert np.isnan(g['z'][4, 2, 1, 3])\n"  // (t + a + k) % 7 == 0: a NaN row entry
     << "m = g['mcrb']\n"                        // computed on steps 0, 3, 6; bounded on 0, 6
     << "assert list(m['computed'][:]) == [1, 0, 0, 1, 0, 0, 1, 0, 0] and "
        "m['computed'].dtype == np.uint8\n"
     << "assert m['lb_position_m'].shape == (T,) and m['lb_position_m'].dtype == np.float64\n"
     << "assert list(np.isfinite(m['lb_position_m'][:])) == [t in (0, 6) for t in range(T)]\n"
     << "assert m['mcrb_position_m'][6] == x('" << hex(r.steps[6].mcrb.mcrb_position_m) << "')\n"
     << "assert m['path_lb_delay_s'].shape == (T, 4) and m['path_mcrb_delay_s'].shape == (T, 4)\n"
     << "assert m['path_lb_delay_s'][6, 2] == x('" << hex(r.steps[6].mcrb.lb_delay_s[2]) << "')\n"
     << "assert np.isnan(m['path_lb_delay_s'][6, 1]) and np.isnan(m['path_lb_delay_s'][1, 0])\n"
     << "assert g['true_paths/gain_im'][4, 0, 1] == x('" << hex(s.true_paths[0][1].gain.imag())
     << "')\n";
  const fs::path script = tempFile("check.py");
  std::ofstream(script) << py.str();
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script.string()).c_str()), 0) << py.str();
}

TEST(TrajectoryFile, WrongShapeIsNamed) {
  if (!havePythonH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path p = tempFile("wrong_shape.h5");
  writeFile(p, {syntheticRecord(0, 6, 5, 1)});
  const std::string cmd =
      "/usr/bin/python3 -c \"import h5py, numpy as np\n"
      "f = h5py.File('" +
      p.string() +
      "', 'r+')\n"
      "g = f['trajectories/0000']\n"
      "del g['wls_xy_m']\n"
      "g['wls_xy_m'] = np.zeros((5, 2))\n\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string e = readError(p);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("/trajectories/0000/wls_xy_m: shape [5 x 2], expected [6 x 2]"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace canyon::cosim
