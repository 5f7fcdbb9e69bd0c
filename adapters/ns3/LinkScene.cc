#include "adapters/ns3/LinkScene.h"

#include <cmath>
#include <stdexcept>

#include <ns3/constant-velocity-mobility-model.h>
#include <ns3/double.h>
#include <ns3/simulator.h>

#include "adapters/ns3/CanyonArrays.h"

namespace canyon::ns3adapter {

bool LinkSceneOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_resource_blocks < 1 || num_resource_blocks % 2 == 0)
    return fail("num_resource_blocks = " + std::to_string(num_resource_blocks) +
                ": allowed odd and >= 1 (the middle block is centred on f_c)");
  if (!(resource_block_hz > 0.0))
    return fail("resource_block_hz = " + std::to_string(resource_block_hz) + ": allowed > 0");
  if (!(probe_duration_s > 0.0))
    return fail("probe_duration_s = " + std::to_string(probe_duration_s) + ": allowed > 0");
  return true;
}

namespace {

ns3::Vector vec(const std::array<double, 3>& v) {
  return {v[0], v[1], v[2]};
}

ns3::Ptr<ns3::MobilityModel> makeNode(ns3::Ptr<ns3::Node>* node) {
  *node = ns3::CreateObject<ns3::Node>();
  auto m = ns3::CreateObject<ns3::ConstantVelocityMobilityModel>();
  (*node)->AggregateObject(m);
  return m;
}

}  // namespace

LinkScene::LinkScene(const LinkGeometry& geometry, const LinkSceneOptions& options, ResultSink sink)
    : geometry_(geometry), options_(options), sink_(std::move(sink)) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LinkSceneOptions: " + why);
  ns3::Bands bands;
  const int n = options.num_resource_blocks;
  for (int i = 0; i < n; ++i) {
    ns3::BandInfo b;
    b.fc = geometry.carrier_hz + (i - n / 2) * options.resource_block_hz;
    b.fl = b.fc - 0.5 * options.resource_block_hz;
    b.fh = b.fc + 0.5 * options.resource_block_hz;
    bands.push_back(b);
  }
  spectrum_ = ns3::Create<ns3::SpectrumModel>(bands);
  // P_t spread flat over the blocks, W/Hz.
  tx_psd_ = ns3::Create<ns3::SpectrumValue>(spectrum_);
  (*tx_psd_) =
      std::pow(10.0, 0.1 * (geometry.tx_power_dbm - 30.0)) / (n * options.resource_block_hz);

  model_ = ns3::CreateObject<CanyonPathChannelModel>();
  model_->SetAttribute("Frequency", ns3::DoubleValue(geometry.carrier_hz));
  bs_mobility_ = makeNode(&bs_node_);
  bs_mobility_->SetPosition(vec(geometry.bs_position_world_m));
  bs_array_ =
      MakeBsArray(geometry.bs_columns, geometry.bs_rows, geometry.bs_boresight_az_world_rad);
  for (int a = 0; a < kNumCarArrays; ++a) {
    car_mobility_[a] = makeNode(&car_nodes_[a]);
    car_arrays_[a] = MakeCarArray(geometry.car_columns, geometry.car_rows, 0.0);
    channels_[a] = ns3::CreateObject<ns3::MultiModelSpectrumChannel>();
    auto loss = ns3::CreateObject<ns3::ThreeGppSpectrumPropagationLossModel>();
    loss->SetChannelModel(model_);
    channels_[a]->AddPhasedArraySpectrumPropagationLossModel(loss);
    bs_phys_[a] = ns3::CreateObject<ArraySpectrumPhy>();
    car_phys_[a] = ns3::CreateObject<ArraySpectrumPhy>();
    const std::array<std::pair<ns3::Ptr<ArraySpectrumPhy>, int>, 2> ends{
        std::pair{bs_phys_[a], a}, std::pair{car_phys_[a], kNumCarArrays + a}};
    for (const auto& [phy, index] : ends) {
      phy->SetRxSpectrumModel(spectrum_);
      phy->SetChannel(channels_[a]);
      const int i = index;
      phy->SetRxCallback([this, i](ns3::Ptr<const ns3::SpectrumValue> psd) { onReceive(i, psd); });
      channels_[a]->AddRx(phy);
    }
    bs_phys_[a]->SetMobility(bs_mobility_);
    bs_phys_[a]->SetArray(bs_array_);
    car_phys_[a]->SetMobility(car_mobility_[a]);
    car_phys_[a]->SetArray(car_arrays_[a]);
  }
}

LinkScene::~LinkScene() {
  for (int a = 0; a < kNumCarArrays; ++a) {
    bs_phys_[a]->Dispose();
    car_phys_[a]->Dispose();
    channels_[a]->Dispose();
  }
}

int LinkScene::ApplyStep(const LinkStep& step) {
  const ns3::Time now = ns3::Simulator::Now();
  int dropped = 0;
  const ns3::Vector v = options_.velocities ? vec(step.velocity_world_mps) : ns3::Vector(0, 0, 0);
  for (int a = 0; a < kNumCarArrays; ++a) {
    const CarArrayStep& s = step.arrays[a];
    auto* m = dynamic_cast<ns3::ConstantVelocityMobilityModel*>(ns3::PeekPointer(car_mobility_[a]));
    m->SetPosition(vec(s.position_world_m));
    m->SetVelocity(v);
    OrientCarArray(*car_arrays_[a], s.boresight_az_world_rad);
    dropped += model_->SetPaths(bs_node_->GetId(), car_nodes_[a]->GetId(), now, s.paths);
  }
  current_ = step;
  has_step_ = true;
  dropped_paths_ += dropped;
  return dropped;
}

void LinkScene::Probe(int array, Direction direction, BeamChoice beams) {
  if (!has_step_) throw std::logic_error("LinkScene::Probe before ApplyStep");
  if (array < 0 || array >= kNumCarArrays)
    throw std::invalid_argument("LinkScene::Probe: array " + std::to_string(array));
  const CarArrayStep& s = current_.arrays[array];
  const BeamPair& pair = beams == BeamChoice::kTracker ? s.tracker : s.genie;
  if (!pair.valid || s.paths.empty()) return;
  bs_array_->SetBeamformingVector(BeamWeights(*bs_array_, pair.bs));
  car_arrays_[array]->SetBeamformingVector(BeamWeights(*car_arrays_[array], pair.car));
  const bool down = direction == Direction::kDownlink;
  const int rx_index = down ? kNumCarArrays + array : array;
  pending_[rx_index].push_back({array, direction, beams});
  (down ? bs_phys_ : car_phys_)[array]->Transmit(tx_psd_, ns3::Seconds(options_.probe_duration_s));
}

void LinkScene::onReceive(int phy_index, ns3::Ptr<const ns3::SpectrumValue> psd) {
  if (pending_[phy_index].empty()) return;  // not a probe of ours
  const PendingProbe p = pending_[phy_index].front();
  pending_[phy_index].pop_front();
  ProbeResult r;
  r.step = current_.step;
  r.array = p.array;
  r.direction = p.direction;
  r.beams = p.beams;
  r.time_s = ns3::Simulator::Now().GetSeconds();
  r.gain_per_rb.resize(options_.num_resource_blocks);
  for (int i = 0; i < options_.num_resource_blocks; ++i)
    r.gain_per_rb[i] = (*psd)[i] / (*tx_psd_)[i];
  r.gain_at_carrier = r.gain_per_rb[carrierBlock()];
  if (sink_) sink_(r);
}

void LinkScene::ScheduleStep(const LinkStep& step, ns3::Time at,
                             const std::vector<ns3::Time>& probe_offsets) {
  const ns3::Time now = ns3::Simulator::Now();
  ns3::Simulator::Schedule(at - now, [this, step]() { ApplyStep(step); });
  // One event per probe, 1 us apart: the weights are the arrays' state, and the reception (and
  // with it the loss model) may run after the sending event, so no two probes share a time.
  for (const ns3::Time& offset : probe_offsets) {
    int j = 0;
    for (int a = 0; a < kNumCarArrays; ++a)
      for (const auto& [direction, beams] : {std::pair{Direction::kDownlink, BeamChoice::kTracker},
                                             std::pair{Direction::kUplink, BeamChoice::kTracker},
                                             std::pair{Direction::kDownlink, BeamChoice::kGenie}}) {
        const Direction d = direction;
        const BeamChoice b = beams;
        ns3::Simulator::Schedule(at + offset + ns3::MicroSeconds(j++) - now,
                                 [this, a, d, b]() { Probe(a, d, b); });
      }
  }
}

}  // namespace canyon::ns3adapter
