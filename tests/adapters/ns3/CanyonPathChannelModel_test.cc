// CanyonPathChannelModel inside ThreeGppSpectrumPropagationLossModel and a
// MultiModelSpectrumChannel: analytic answers (docs/ns3.md).
#include "adapters/ns3/CanyonPathChannelModel.h"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>
#include <ns3/constant-position-mobility-model.h>
#include <ns3/double.h>
#include <ns3/node.h>
#include <ns3/simulator.h>
#include <ns3/spectrum-signal-parameters.h>
#include <ns3/three-gpp-spectrum-propagation-loss-model.h>

#include "adapters/ns3/CanyonArrays.h"
#include "adapters/ns3/LinkScene.h"

namespace canyon::ns3adapter {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFc = 73e9;

double deg(double d) {
  return d * kPi / 180.0;
}

/// The ns-3 pieces without the channel: a BS and a car node, their arrays, the loss model.
struct Direct {
  ns3::Ptr<ns3::Node> bs_node = ns3::CreateObject<ns3::Node>();
  ns3::Ptr<ns3::Node> car_node = ns3::CreateObject<ns3::Node>();
  ns3::Ptr<ns3::MobilityModel> bs_mob = ns3::CreateObject<ns3::ConstantPositionMobilityModel>();
  ns3::Ptr<ns3::MobilityModel> car_mob = ns3::CreateObject<ns3::ConstantPositionMobilityModel>();
  ns3::Ptr<ns3::UniformPlanarArray> bs, car;
  ns3::Ptr<CanyonPathChannelModel> model = ns3::CreateObject<CanyonPathChannelModel>();
  ns3::Ptr<ns3::ThreeGppSpectrumPropagationLossModel> loss =
      ns3::CreateObject<ns3::ThreeGppSpectrumPropagationLossModel>();
  ns3::Ptr<const ns3::SpectrumModel> spectrum;

  Direct(int bs_cols, int bs_rows, int car_cols, int car_rows, double car_boresight_rad,
         std::vector<double> band_centres_hz, double fc = kFc) {
    bs_node->AggregateObject(bs_mob);
    car_node->AggregateObject(car_mob);
    bs_mob->SetPosition({120, -21, 5});
    car_mob->SetPosition({100, -1.75, 1.6});
    bs = MakeBsArray(bs_cols, bs_rows, kPi / 2);
    car = MakeCarArray(car_cols, car_rows, car_boresight_rad);
    model->SetAttribute("Frequency", ns3::DoubleValue(fc));
    loss->SetChannelModel(model);
    spectrum = ns3::Create<ns3::SpectrumModel>(band_centres_hz);
  }
  ~Direct() { ns3::Simulator::Destroy(); }

  /// Received / transmitted PSD per band, downlink (BS -> car) or uplink.
  std::vector<double> gain(const ns3::PhasedArrayModel::ComplexVector& w_bs,
                           const ns3::PhasedArrayModel::ComplexVector& w_car, bool uplink = false) {
    bs->SetBeamformingVector(w_bs);
    car->SetBeamformingVector(w_car);
    auto params = ns3::Create<ns3::SpectrumSignalParameters>();
    params->psd = ns3::Create<ns3::SpectrumValue>(spectrum);
    *params->psd = 1.0;
    ns3::Ptr<ns3::SpectrumValue> rx =
        uplink ? loss->CalcRxPowerSpectralDensity(params, car_mob, bs_mob, car, bs)
               : loss->CalcRxPowerSpectralDensity(params, bs_mob, car_mob, bs, car);
    std::vector<double> out;
    for (std::size_t i = 0; i < spectrum->GetNumBands(); ++i) out.push_back((*rx)[i]);
    return out;
  }
  void setPaths(const std::vector<LinkPath>& paths, double t_s = 0.0) {
    model->SetPaths(bs_node->GetId(), car_node->GetId(), ns3::Seconds(t_s), paths);
  }
};

ns3::PhasedArrayModel::ComplexVector conj(ns3::PhasedArrayModel::ComplexVector w) {
  for (auto& x : w) x = std::conj(x);
  return w;
}

// A path leaving the BS (boresight +y) 20 deg right of and 12 deg below its boresight, reaching
// a car array facing +x from 35 deg left, 9 deg up; its gain carries the carrier phase.
LinkPath onePath(double delay_s = 71.3e-9) {
  LinkPath p;
  p.delay_s = delay_s;
  p.gain = std::polar(2.5e-5, -2 * kPi * kFc * delay_s + 0.7);
  p.aod = {kPi / 2 - deg(20), deg(-12)};
  p.aoa = {deg(35), deg(9)};
  return p;
}

TEST(CanyonPathChannelModel, OnePathWithAlignedBeamsGivesFullArrayGain) {
  // Non-square arrays: columns and rows may not be swapped.
  Direct d(5, 3, 4, 2, 0.0, {kFc});
  const LinkPath p = onePath();
  d.setPaths({p});
  const auto w_bs = BeamWeights(*d.bs, p.aod), w_car = BeamWeights(*d.car, p.aoa);
  const double expected = std::norm(p.gain) * 15 * 8;
  EXPECT_NEAR(d.gain(w_bs, w_car)[0], expected, 1e-9 * expected);
  EXPECT_NEAR(d.gain(w_bs, w_car, true)[0], expected, 1e-9 * expected);  // reciprocity
  // Conjugated weights (ns-3.37's GetBeamformingVector(Angles)) do not combine.
  EXPECT_LT(d.gain(conj(w_bs), conj(w_car))[0], 0.2 * expected);
  EXPECT_LT(d.gain(conj(w_bs), w_car)[0], 0.2 * expected);
  EXPECT_LT(d.gain(w_bs, conj(w_car))[0], 0.2 * expected);
}

TEST(CanyonPathChannelModel, BeamThirtyDegreesOffEqualsTheArrayFactor) {
  const int columns = 12, rows = 12;
  const double boresight = deg(40);
  Direct d(4, 4, columns, rows, boresight, {kFc});
  LinkPath p = onePath();
  p.aoa = {boresight, 0.0};  // broadside of the car array, horizontal
  d.setPaths({p});
  const WorldDirection off{boresight + deg(30), 0.0};
  const double g = d.gain(BeamWeights(*d.bs, p.aod), BeamWeights(*d.car, off))[0];
  // |AF|^2 of a half-wavelength line of N elements steered by dv = sin 30 deg:
  // |sin(N pi dv / 2) / sin(pi dv / 2)|^2 / N per dimension; the rows stay coherent (N).
  const double dv = std::sin(deg(30));
  const double line =
      std::pow(std::sin(columns * kPi * dv / 2) / std::sin(kPi * dv / 2), 2) / columns;
  const double expected = std::norm(p.gain) * 16 * rows * line;
  EXPECT_NEAR(g, expected, 1e-9 * std::norm(p.gain) * 16 * columns * rows);
  EXPECT_LT(expected, 0.05 * std::norm(p.gain) * 16 * columns * rows);  // really off the beam
}

TEST(CanyonPathChannelModel, TwoEqualPathsTenNanosecondsApart) {
  // f_c * 10 ns = 730.25 cycles here: a carrier phase applied twice (not stripped) would turn
  // 4 |g|^2 at f_c into 2 |g|^2, and delays in ns instead of s would scramble all three.
  for (const double fc : {73e9, 73.025e9}) {
    Direct d(1, 1, 1, 1, 0.0, {fc, fc + 25e6, fc + 50e6}, fc);
    LinkPath a = onePath(81.7e-9), b = onePath(91.7e-9);
    a.gain = b.gain = std::complex<double>(3e-5, -1e-5);  // equal at f_c
    d.setPaths({a, b});
    const auto g = d.gain(BeamWeights(*d.bs, a.aod), BeamWeights(*d.car, a.aoa));
    const double g2 = std::norm(a.gain);
    EXPECT_NEAR(g[0], 4 * g2, 1e-6 * g2) << fc;
    EXPECT_NEAR(g[1], 2 * g2, 1e-6 * g2) << fc;
    EXPECT_NEAR(g[2], 0.0, 1e-6 * g2) << fc;
  }
}

TEST(CanyonPathChannelModel, ParamsInNs3Frame) {
  Direct d(2, 2, 2, 2, 0.0, {kFc});
  LinkPath a = onePath(80e-9), b = onePath(95e-9);
  b.aoa = {deg(-120), deg(-5)};
  d.setPaths({b, a}, 0.25);
  const auto params = d.model->GetParams(d.car_mob, d.bs_mob);
  ASSERT_EQ(params->m_delay.size(), 2u);
  EXPECT_NEAR(params->m_delay[0], 15e-9, 1e-18);  // seconds, from the first arrival
  EXPECT_NEAR(params->m_delay[1], 0.0, 1e-18);
  using M = ns3::MatrixBasedChannelModel;
  EXPECT_NEAR(params->m_angle[M::AOA_INDEX][0], -120.0, 1e-9);
  EXPECT_NEAR(params->m_angle[M::ZOA_INDEX][0], 95.0, 1e-9);
  EXPECT_NEAR(params->m_angle[M::AOD_INDEX][1], 70.0, 1e-9);
  EXPECT_NEAR(params->m_angle[M::ZOD_INDEX][1], 102.0, 1e-9);
  EXPECT_EQ(params->m_generatedTime, ns3::Seconds(0.25));
  EXPECT_EQ(params->m_nodeIds.first, d.bs_node->GetId());
}

LinkGeometry smallGeometry() {
  LinkGeometry g;
  g.bs_columns = 4;
  g.bs_rows = 3;
  g.car_columns = 3;
  g.car_rows = 2;
  return g;
}

LinkStep stepWith(int step, double path_scale) {
  LinkStep s;
  s.step = step;
  for (int a = 0; a < kNumCarArrays; ++a) {
    CarArrayStep& c = s.arrays[a];
    c.position_world_m = {100.0 + a, -1.75, 1.6};
    c.boresight_az_world_rad = a * kPi / 2;
    LinkPath p = onePath(70e-9 + a * 1e-9), q = onePath(85e-9);
    p.gain *= path_scale;
    p.aoa.az_rad = c.boresight_az_world_rad + deg(10);
    q.aoa.az_rad = c.boresight_az_world_rad - deg(25);
    c.paths = {p, q};
    c.tracker = {true, p.aod, p.aoa};
    c.genie = {true, q.aod, q.aoa};
  }
  return s;
}

TEST(LinkScene, PowerChangesOnlyAtStepBoundaries) {
  std::vector<ProbeResult> got;
  LinkSceneOptions o;
  o.num_resource_blocks = 5;
  LinkScene scene(smallGeometry(), o, [&](const ProbeResult& r) { got.push_back(r); });
  const double dt = 0.01;
  const std::vector<ns3::Time> offsets{ns3::Seconds(0.0), ns3::Seconds(0.003),
                                       ns3::Seconds(0.0099)};
  for (int k = 0; k < 3; ++k)
    scene.ScheduleStep(stepWith(k, 1.0 + 0.5 * k), ns3::Seconds(k * dt), offsets);
  ns3::Simulator::Run();
  // 3 steps x 3 probe times x 4 arrays x (downlink, uplink tracker, downlink genie).
  ASSERT_EQ(got.size(), 3u * 3u * 4u * 3u);
  // One matrix per step and array pair, however many probes.
  EXPECT_EQ(scene.channelModel().matricesBuilt(), 3 * 4);
  for (const ProbeResult& r : got) {
    EXPECT_GE(r.time_s, r.step * dt - 1e-12);
    EXPECT_LT(r.time_s, (r.step + 1) * dt);
    for (const ProbeResult& q : got) {
      if (q.array != r.array || q.direction != r.direction || q.beams != r.beams) continue;
      if (q.step == r.step) {
        EXPECT_EQ(q.gain_per_rb, r.gain_per_rb);  // exactly constant within the step
      } else if (r.beams == BeamChoice::kTracker) {
        // The tracked path's gain changes from step to step.
        EXPECT_GT(std::abs(q.gain_at_carrier / r.gain_at_carrier - 1.0), 0.1);
      }
    }
  }
  ns3::Simulator::Destroy();
}

TEST(LinkScene, DownlinkEqualsUplinkAndSinglePathGain) {
  std::vector<ProbeResult> got;
  LinkSceneOptions o;
  o.num_resource_blocks = 3;
  const LinkGeometry g = smallGeometry();
  LinkScene scene(g, o, [&](const ProbeResult& r) { got.push_back(r); });
  LinkStep s = stepWith(0, 1.0);
  for (CarArrayStep& c : s.arrays) c.paths.resize(1);
  scene.ScheduleStep(s, ns3::Seconds(0), {ns3::Seconds(0.001)});
  ns3::Simulator::Run();
  ASSERT_EQ(got.size(), 12u);
  for (const ProbeResult& r : got) {
    const CarArrayStep& c = s.arrays[r.array];
    const double full =
        std::norm(c.paths[0].gain) * g.bs_columns * g.bs_rows * g.car_columns * g.car_rows;
    if (r.beams == BeamChoice::kTracker)
      EXPECT_NEAR(r.gain_at_carrier, full, 1e-9 * full) << r.array;
    else
      EXPECT_LT(r.gain_at_carrier, 0.5 * full);  // the genie here points at a removed path
    // One path: flat over the blocks.
    for (double x : r.gain_per_rb) EXPECT_NEAR(x, r.gain_at_carrier, 1e-9 * full);
  }
  ns3::Simulator::Destroy();
}

TEST(LinkScene, VelocitiesLeaveTheStepStartUnchangedAndAddDopplerWithin) {
  // The first probe of a step runs at the step time exactly: the pre-rotation cancels ns-3's
  // Doppler phase there; 3 ms later two paths of different Doppler have moved apart.
  auto run = [](bool velocities) {
    std::vector<ProbeResult> got;
    LinkSceneOptions o;
    o.num_resource_blocks = 1;
    o.velocities = velocities;
    LinkScene scene(smallGeometry(), o, [&](const ProbeResult& r) { got.push_back(r); });
    LinkStep s = stepWith(0, 1.0);
    s.velocity_world_mps = {15.0, 0.5, 0.0};
    for (CarArrayStep& c : s.arrays) c.tracker = {true, c.paths[0].aod, c.paths[0].aoa};
    scene.ScheduleStep(s, ns3::Seconds(0.02), {ns3::Seconds(0.0), ns3::Seconds(0.003)});
    ns3::Simulator::Run();
    ns3::Simulator::Destroy();
    return got;
  };
  const std::vector<ProbeResult> still = run(false), moving = run(true);
  ASSERT_EQ(still.size(), moving.size());
  ASSERT_EQ(still.size(), 2u * 12u);
  // Probe 0: array 0, downlink, tracker's beams, at t = 0.02 s exactly.
  EXPECT_NEAR(moving[0].time_s, 0.02, 1e-15);
  EXPECT_NEAR(moving[0].gain_at_carrier, still[0].gain_at_carrier, 1e-9 * still[0].gain_at_carrier);
  // Probe 12: the same 3 ms later.
  EXPECT_EQ(still[12].gain_at_carrier, still[0].gain_at_carrier);
  EXPECT_GT(std::abs(moving[12].gain_at_carrier / still[12].gain_at_carrier - 1.0), 1e-3);
}

TEST(LinkSceneOptions, RejectsAnEvenNumberOfBlocks) {
  LinkSceneOptions o;
  o.num_resource_blocks = 132;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_resource_blocks = 132"), std::string::npos);
  EXPECT_THROW(LinkScene(smallGeometry(), o, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::ns3adapter
