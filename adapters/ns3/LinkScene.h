#pragma once

#include <array>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <ns3/mobility-model.h>
#include <ns3/multi-model-spectrum-channel.h>
#include <ns3/node.h>
#include <ns3/nstime.h>
#include <ns3/spectrum-model.h>
#include <ns3/spectrum-value.h>
#include <ns3/three-gpp-spectrum-propagation-loss-model.h>
#include <ns3/uniform-planar-array.h>

#include "adapters/ns3/ArraySpectrumPhy.h"
#include "adapters/ns3/CanyonPathChannelModel.h"
#include "adapters/ns3/LinkTypes.h"

// One BS and one car in ns-3 (docs/ns3.md): the BS node with its UPA, one node per car roof
// array (a node per array because ns-3 keys a link's ChannelParams by the two mobility models),
// and per car array a MultiModelSpectrumChannel carrying ThreeGppSpectrumPropagationLossModel
// over the shared CanyonPathChannelModel, with an ArraySpectrumPhy at each end. A probe sends
// a flat PSD over the resource blocks from one end with a beam pair and reports the received PSD
// over the transmitted one: the beamformed channel gain per resource block.
namespace canyon::ns3adapter {

struct LinkSceneOptions {
  /// Resource blocks, odd so that the middle one is centred on f_c (the cross-check's band):
  /// 133 x 1.44 MHz (NR numerology 3, 12 x 120 kHz) ~ 191.5 MHz. >= 1, odd.
  int num_resource_blocks = 133;
  double resource_block_hz = 1.44e6;  ///< > 0
  /// false (default): zero velocities, the channel is constant over a step (block fading);
  /// true: the car's velocity in ns-3's mobility, paths pre-rotated (CanyonPathChannelModel).
  bool velocities = false;
  double probe_duration_s = 1e-6;  ///< > 0, within a step

  bool IsValid(std::string* why) const;
};

enum class Direction { kDownlink, kUplink };
enum class BeamChoice { kTracker, kGenie };

/// One probe's outcome.
struct ProbeResult {
  int step = 0;
  int array = 0;
  Direction direction = Direction::kDownlink;
  BeamChoice beams = BeamChoice::kTracker;
  double time_s = 0.0;              ///< ns-3 time of the reception
  std::vector<double> gain_per_rb;  ///< received / transmitted PSD per resource block
  double gain_at_carrier = 0.0;     ///< the middle block's (centred on f_c)
};

class LinkScene {
 public:
  using ResultSink = std::function<void(const ProbeResult&)>;

  LinkScene(const LinkGeometry& geometry, const LinkSceneOptions& options, ResultSink sink);
  ~LinkScene();
  LinkScene(const LinkScene&) = delete;
  LinkScene& operator=(const LinkScene&) = delete;

  /// Loads a step now (positions, array orientations, velocities, paths; H refreshes because
  /// m_generatedTime = now). Returns the paths dropped over ns-3's 255-cluster limit.
  int ApplyStep(const LinkStep& step);
  /// Sends one probe now on `array`'s link with the step's `beams` (nothing when invalid).
  void Probe(int array, Direction direction, BeamChoice beams);
  /// Schedules ApplyStep at `at` and, from each of `probe_offsets` on (1 us apart), both
  /// directions with the tracker's
  /// beams and the downlink with the genie's for every array.
  void ScheduleStep(const LinkStep& step, ns3::Time at,
                    const std::vector<ns3::Time>& probe_offsets);

  ns3::Ptr<const ns3::SpectrumModel> spectrumModel() const { return spectrum_; }
  /// Index of the resource block centred on f_c.
  int carrierBlock() const { return options_.num_resource_blocks / 2; }
  const CanyonPathChannelModel& channelModel() const { return *model_; }
  int droppedPaths() const { return dropped_paths_; }

 private:
  struct PendingProbe {
    int array;
    Direction direction;
    BeamChoice beams;
  };
  void onReceive(int phy_index, ns3::Ptr<const ns3::SpectrumValue> psd);

  LinkGeometry geometry_;
  LinkSceneOptions options_;
  ResultSink sink_;
  ns3::Ptr<const ns3::SpectrumModel> spectrum_;
  ns3::Ptr<ns3::SpectrumValue> tx_psd_;
  ns3::Ptr<CanyonPathChannelModel> model_;
  ns3::Ptr<ns3::Node> bs_node_;
  ns3::Ptr<ns3::MobilityModel> bs_mobility_;
  ns3::Ptr<ns3::UniformPlanarArray> bs_array_;
  std::array<ns3::Ptr<ns3::Node>, kNumCarArrays> car_nodes_;
  std::array<ns3::Ptr<ns3::MobilityModel>, kNumCarArrays> car_mobility_;
  std::array<ns3::Ptr<ns3::UniformPlanarArray>, kNumCarArrays> car_arrays_;
  std::array<ns3::Ptr<ns3::MultiModelSpectrumChannel>, kNumCarArrays> channels_;
  std::array<ns3::Ptr<ArraySpectrumPhy>, kNumCarArrays> bs_phys_, car_phys_;
  /// Probes sent and not yet received, per phy (0..3 BS phys, 4..7 car phys).
  std::array<std::deque<PendingProbe>, 2 * kNumCarArrays> pending_;
  LinkStep current_;
  bool has_step_ = false;
  int dropped_paths_ = 0;
};

}  // namespace canyon::ns3adapter
