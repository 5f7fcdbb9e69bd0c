// The plain C++ interface of VO-ChAT / VP-ChAT: options, shapes, deterministic initialisation,
// save -> load round trips and clear errors on bad files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include "tracker/nets/ChatNets.h"

namespace canyon::tracker::nets {
namespace {

constexpr int kG = 8, kN = 5;

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("canyon_nets_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

ChannelWindow window(unsigned seed) {
  std::srand(seed);
  ChannelWindow w;
  w.z = Eigen::MatrixXd::Random(kG * kN, 6);
  w.valid = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>::Ones(kG, kN);
  w.valid(3, 4) = 0;
  return w;
}

Normalization someNormalization(int history_dims) {
  Normalization n;
  n.z_mean << 1e-6, 50e-9, 0.1, 0.2, -0.1, 0.05;
  n.z_std << 1e-6, 20e-9, 0.5, 0.3, 0.4, 0.2;
  n.history_mean = Eigen::VectorXd::Constant(history_dims, 0.3);
  n.history_std = Eigen::VectorXd::Constant(history_dims, 2.0);
  if (history_dims == 2) {
    n.output_mean = Eigen::Vector2d(0.1, -0.2);
    n.output_std = Eigen::Vector2d(0.5, 0.7);
  }
  return n;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ChatNets, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(ChanStaOptions{}.IsValid(&why));
  EXPECT_TRUE(OrientationNetOptions{}.IsValid(&why));
  EXPECT_TRUE(PositionNetOptions{}.IsValid(&why));
  ChanStaOptions c;
  c.history_length = 1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("history_length"), std::string::npos) << why;
  PositionNetOptions p;
  p.cross_heads = 0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("cross_heads"), std::string::npos) << why;
  OrientationNetOptions o;
  o.chansta.key_dim = 0;
  EXPECT_NE(errorOf([&] { OrientationNet net(o); }).find("key_dim"), std::string::npos);
}

TEST(ChatNets, PredictChecksShapes) {
  OrientationNet vo;
  PositionNet vp;
  ChannelWindow w = window(1);
  EXPECT_TRUE(std::isfinite(vo.predict(w, Eigen::VectorXd::Zero(kG - 1))));
  EXPECT_TRUE(vp.predict(w, Eigen::MatrixXd::Zero(kG, 2)).allFinite());
  EXPECT_THROW(vo.predict(w, Eigen::VectorXd::Zero(kG)), std::invalid_argument);
  EXPECT_THROW(vp.predict(w, Eigen::MatrixXd::Zero(kG - 1, 2)), std::invalid_argument);
  w.z.conservativeResize(kG * kN - 1, 6);
  EXPECT_THROW(vo.predict(w, Eigen::VectorXd::Zero(kG - 1)), std::invalid_argument);
}

TEST(ChatNets, PredictAddsCorrectionToTheFix) {
  PositionNet vp;
  const ChannelWindow w = window(2);
  Eigen::MatrixXd pos = Eigen::MatrixXd::Random(kG, 2);
  EXPECT_TRUE(vp.predict(w, pos).isApprox(
      pos.row(kG - 1).transpose() + vp.predictCorrection(w, pos), 1e-12));
}

TEST(ChatNets, DeterministicInitialisationFromSeed) {
  const ChannelWindow w = window(3);
  const Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(kG - 1, 0.0, 0.1);
  OrientationNetOptions o;
  o.seed = 7;
  const double a = OrientationNet(o).predict(w, h);
  const double b = OrientationNet(o).predict(w, h);
  o.seed = 8;
  const double c = OrientationNet(o).predict(w, h);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(OrientationNet(o).numParameters(), OrientationNet().numParameters());
}

TEST(ChatNets, NormalizationRoundTripAndValidation) {
  OrientationNet vo;
  vo.setNormalization(someNormalization(1));
  EXPECT_TRUE(vo.normalization().z_std.isApprox(someNormalization(1).z_std, 1e-6));
  Normalization bad = someNormalization(1);
  bad.history_std[0] = 0.0;
  EXPECT_THROW(vo.setNormalization(bad), std::invalid_argument);
  EXPECT_THROW(vo.setNormalization(someNormalization(2)), std::invalid_argument);
}

TEST(ChatNets, SaveLoadGivesIdenticalOutputs) {
  const ChannelWindow w = window(4);
  const Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(kG - 1, -0.1, 0.1);
  const Eigen::MatrixXd pos = Eigen::MatrixXd::Random(kG, 2) * 30;
  OrientationNetOptions oo;
  oo.seed = 11;
  OrientationNet vo(oo);
  vo.setNormalization(someNormalization(1));
  PositionNetOptions po;
  po.seed = 12;
  po.cross_heads = 2;
  PositionNet vp(po);
  vp.setNormalization(someNormalization(2));
  const std::string fo = tempPath("vo.pt"), fp = tempPath("vp.pt");
  vo.save(fo);
  vp.save(fp);
  const OrientationNet vo2 = OrientationNet::load(fo);
  const PositionNet vp2 = PositionNet::load(fp);
  EXPECT_EQ(vo.predict(w, h), vo2.predict(w, h));
  EXPECT_EQ(vp.predict(w, pos), vp2.predict(w, pos));
  EXPECT_EQ(vo2.options().seed, 11u);
  EXPECT_EQ(vp2.options().cross_heads, 2);
  EXPECT_EQ(vp2.options().fix, VpChatFix::kWls);
  EXPECT_TRUE(vo2.normalization().z_mean.isApprox(vo.normalization().z_mean));
  EXPECT_FALSE(std::filesystem::exists(fo + ".tmp-" + std::to_string(::getpid())));
  std::filesystem::remove(fo);
  std::filesystem::remove(fp);
}

TEST(ChatNets, TheProvenanceIsSavedWithTheModelAndOptional) {
  const OrientationNet vo;
  const std::string with = tempPath("vo_provenance.pt"), without = tempPath("vo_plain.pt");
  vo.save(with, "version=0.1.0; git_describe=abc1234-dirty");
  vo.save(without);
  EXPECT_EQ(readModelProvenance(with), "version=0.1.0; git_describe=abc1234-dirty");
  EXPECT_EQ(readModelProvenance(without), "") << "models saved before it load as before";
  EXPECT_NO_THROW(OrientationNet::load(with));
  EXPECT_THROW(readModelProvenance(tempPath("no_such_model.pt")), std::runtime_error);
  std::filesystem::remove(with);
  std::filesystem::remove(without);
}

TEST(ChatNets, TheFixSourceIsSavedWithTheModel) {
  PositionNetOptions po;
  po.fix = VpChatFix::kFused;
  const PositionNet vp(po);
  const std::string f = tempPath("vp_fused.pt");
  vp.save(f);
  EXPECT_EQ(PositionNet::load(f).options().fix, VpChatFix::kFused);
  std::filesystem::remove(f);
  EXPECT_EQ(vpChatFixFromString("wls"), VpChatFix::kWls);
  EXPECT_EQ(vpChatFixFromString("fused"), VpChatFix::kFused);
  EXPECT_STREQ(toString(VpChatFix::kFused), "fused");
  const std::string e = errorOf([] { vpChatFixFromString("ekf"); });
  EXPECT_NE(e.find("'ekf'"), std::string::npos) << e;
  EXPECT_NE(e.find("wls, fused"), std::string::npos) << e;
  po.fix = static_cast<VpChatFix>(7);
  std::string why;
  EXPECT_FALSE(po.IsValid(&why));
  EXPECT_NE(why.find("PositionNetOptions::fix"), std::string::npos) << why;
}

TEST(ChatNets, BadFilesGiveErrorsNamingTheFile) {
  OrientationNet vo;
  const std::string good = tempPath("good.pt"), cut = tempPath("cut.pt"),
                    junk = tempPath("junk.pt");
  vo.save(good);
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ofstream(junk, std::ios::binary) << "not a model at all";
  }
  const std::string e_cut = errorOf([&] { OrientationNet::load(cut); });
  EXPECT_NE(e_cut.find(cut), std::string::npos) << e_cut;
  std::printf("[truncated] %s\n", e_cut.substr(0, 200).c_str());
  const std::string e_junk = errorOf([&] { OrientationNet::load(junk); });
  EXPECT_NE(e_junk.find(junk), std::string::npos) << e_junk;
  const std::string e_kind = errorOf([&] { PositionNet::load(good); });
  EXPECT_NE(e_kind.find("not a PositionNet model"), std::string::npos) << e_kind;
  const std::string missing = tempPath("missing.pt");
  const std::string e_missing = errorOf([&] { OrientationNet::load(missing); });
  EXPECT_NE(e_missing.find("cannot open '" + missing + "'"), std::string::npos) << e_missing;
  for (const std::string& f : {good, cut, junk}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace canyon::tracker::nets
