#pragma once

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "adapters/ns3/LinkScene.h"
#include "adapters/ns3/LinkTypes.h"

// What canyon-ns3 writes (docs/ns3.md): per probe ns-3's beamformed gain at f_c beside cosim's
// own, the SNR per resource block and the Shannon bound of the rate; and the cross-check's
// worst difference.
namespace canyon::ns3adapter {

class LinkOutput {
 public:
  LinkOutput(const LinkGeometry& geometry, const LinkSceneOptions& options);

  void addStep(const LinkStep& step);
  void addProbe(const ProbeResult& probe);

  /// ns3_link.csv and ns3_snr_rb.csv into `dir`; throws std::runtime_error naming the file.
  void write(const std::string& dir) const;

  int probes() const { return static_cast<int>(rows_.size()); }
  /// Largest |ns-3 - cosim| of the gain at f_c over the probes, dB (0 without probes).
  double maxAbsDifferenceDb() const { return max_abs_diff_db_; }
  /// Probes whose step was not loaded or whose reference is missing.
  int unmatched() const { return unmatched_; }
  /// Mean Shannon bound of the best array per step, tracker's and genie's beams, bit/s.
  std::pair<double, double> meanShannonBoundBps() const;

 private:
  struct Row {
    ProbeResult probe;
    double time_s = 0.0;
    double cosim_gain = 0.0;
    double snr_wideband_db = 0.0;
    double shannon_bps = 0.0;
  };
  LinkGeometry geometry_;
  LinkSceneOptions options_;
  double noise_psd_w_per_hz_ = 0.0;
  double tx_psd_w_per_hz_ = 0.0;
  std::map<int, LinkStep> steps_;
  std::vector<Row> rows_;
  double max_abs_diff_db_ = 0.0;
  int unmatched_ = 0;
};

}  // namespace canyon::ns3adapter
