#include "channel/sources/MatFile.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::channel {
namespace {

const std::string kDataDir = CANYON_DATA_DIR "/authors_raytrace/ds1";

std::vector<char> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string tempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("canyon_matfile_test_" + name + "_" +
       std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string errorOf(const std::string& path) {
  try {
    MatFile::read(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MatFileTest, ReadsTheAuthorsHeadings) {
  const MatFile file = MatFile::read(kDataDir + "/orisPerShot.mat");
  const MatVariable& ori = file.get("ori");
  EXPECT_EQ(ori.mx_class, 6);  // double
  ASSERT_EQ(ori.dims.size(), 2U);
  EXPECT_EQ(ori.rows(), 1);
  EXPECT_EQ(ori.cols(), 190);
  for (double heading : ori.real) {
    EXPECT_GT(heading, -1.3 * 3.14159265358979 / 180.0);
    EXPECT_LT(heading, 2.8 * 3.14159265358979 / 180.0);
  }
}

TEST(MatFileTest, ReadsTheAuthorsInteractionCounts) {
  const MatFile file = MatFile::read(kDataDir + "/Num_inters.mat");
  const MatVariable& n = file.get("Num_inters");
  EXPECT_TRUE(n.mx_class == 6 || n.mx_class == 9) << n.mx_class;  // stored as double here
  EXPECT_EQ(n.rows(), 760);
  EXPECT_EQ(n.cols(), 12);
  int los = 0;
  for (double v : n.real) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 10.0);
    EXPECT_EQ(v, static_cast<int>(v));
    los += v == 0.0;
  }
  EXPECT_GT(los, 100);  // LOS in about half of the 760 blocks
  std::printf("Num_inters: %d LOS paths, largest order %.0f\n", los,
              *std::max_element(n.real.begin(), n.real.end()));
  EXPECT_EQ(file.find("nope"), nullptr);
  EXPECT_THROW(file.get("nope"), std::runtime_error);
}

/// A hand-made uncompressed level-5 file with one double matrix (exercises the plain miMATRIX
/// path and the small-element name format).
std::vector<char> uncompressedMat(const std::string& name, int rows, int cols,
                                  const std::vector<double>& values) {
  std::vector<char> out(128, ' ');
  const char* text = "MATLAB 5.0 MAT-file, written by canyon tests";
  std::memcpy(out.data(), text, std::strlen(text));
  out[124] = 0x00;
  out[125] = 0x01;
  out[126] = 'I';
  out[127] = 'M';
  auto u32 = [](std::vector<char>* v, std::uint32_t x) {
    const char* p = reinterpret_cast<const char*>(&x);
    v->insert(v->end(), p, p + 4);
  };
  std::vector<char> body;
  u32(&body, 6);  // miUINT32 array flags
  u32(&body, 8);
  u32(&body, 6);  // mxDOUBLE_CLASS
  u32(&body, 0);
  u32(&body, 5);  // miINT32 dimensions
  u32(&body, 8);
  u32(&body, static_cast<std::uint32_t>(rows));
  u32(&body, static_cast<std::uint32_t>(cols));
  // Small element name (<= 4 chars): size << 16 | miINT8.
  u32(&body, (static_cast<std::uint32_t>(name.size()) << 16) | 1U);
  std::vector<char> name_bytes(4, 0);
  std::memcpy(name_bytes.data(), name.data(), name.size());
  body.insert(body.end(), name_bytes.begin(), name_bytes.end());
  u32(&body, 9);  // miDOUBLE
  u32(&body, static_cast<std::uint32_t>(8 * values.size()));
  const char* p = reinterpret_cast<const char*>(values.data());
  body.insert(body.end(), p, p + 8 * values.size());
  u32(&out, 14);  // miMATRIX
  u32(&out, static_cast<std::uint32_t>(body.size()));
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

TEST(MatFileTest, ReadsAnUncompressedMatrix) {
  const std::string dir = tempDir("plain");
  const std::string path = dir + "/plain.mat";
  writeBytes(path, uncompressedMat("ori", 2, 3, {1, 2, 3, 4, 5, 6}));
  const MatFile file = MatFile::read(path);
  const MatVariable& v = file.get("ori");
  EXPECT_EQ(v.rows(), 2);
  EXPECT_EQ(v.cols(), 3);
  EXPECT_EQ(v.at(1, 0), 2.0);  // column-major
  EXPECT_EQ(v.at(0, 2), 5.0);
  std::filesystem::remove_all(dir);
}

TEST(MatFileTest, TruncatedOrCorruptFilesNameTheFile) {
  const std::string dir = tempDir("bad");
  const std::vector<char> good = readBytes(kDataDir + "/orisPerShot.mat");
  ASSERT_GT(good.size(), 400U);

  const std::string header_only = dir + "/header_only.mat";
  writeBytes(header_only, std::vector<char>(good.begin(), good.begin() + 100));
  std::string e = errorOf(header_only);
  EXPECT_NE(e.find(header_only), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;

  const std::string cut = dir + "/cut.mat";
  writeBytes(cut, std::vector<char>(good.begin(), good.begin() + 300));
  e = errorOf(cut);
  EXPECT_NE(e.find(cut), std::string::npos) << e;
  EXPECT_NE(e.find("byte"), std::string::npos) << e;

  std::vector<char> garbled = good;
  for (std::size_t i = 140; i < 200; ++i) garbled[i] = static_cast<char>(i * 37);
  const std::string corrupt = dir + "/corrupt.mat";
  writeBytes(corrupt, garbled);
  e = errorOf(corrupt);
  EXPECT_NE(e.find(corrupt), std::string::npos) << e;

  std::vector<char> not_mat = good;
  std::memcpy(not_mat.data(), "HELLO", 5);
  const std::string wrong = dir + "/wrong.mat";
  writeBytes(wrong, not_mat);
  e = errorOf(wrong);
  EXPECT_NE(e.find("not a MATLAB"), std::string::npos) << e;

  e = errorOf(dir + "/missing.mat");
  EXPECT_NE(e.find("missing.mat"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

// The reason MatFile.h gives for not using libmatio: this one-byte change of the compressed data
// still inflates, to a Num_inters whose (754, 12) and (760, 12) are 2 and 3 instead of 1 and 2
// (what matio 1.5.23 returns, silently); only zlib's Adler-32 at the end of the stream sees it.
TEST(MatFileTest, ACorruptCompressedElementIsAnErrorNotOtherNumbers) {
  const std::string dir = tempDir("adler");
  std::vector<char> bytes = readBytes(kDataDir + "/Num_inters.mat");
  ASSERT_EQ(bytes.size(), 1688U);
  ASSERT_EQ(static_cast<unsigned char>(bytes[1679]), 0x1aU);
  bytes[1679] = 0x32;
  const std::string path = dir + "/Num_inters.mat";
  writeBytes(path, bytes);
  const std::string e = errorOf(path);
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("incorrect data check"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace canyon::channel
