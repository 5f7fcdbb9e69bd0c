#pragma once

#include <array>
#include <vector>

// Declarations only: the full <nlohmann/json.hpp> (large) is for the files that use the values.
#include <nlohmann/json_fwd.hpp>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "tracker/fmomp/ChannelEstimate.h"

// Channel-tracking errors of one run: each detected estimated path matched to its closest true
// path of the same array by tracker::matchToTruth; the truth is converted here, in cosim/.
namespace canyon::cosim {

class ChannelErrors {
 public:
  ChannelErrors(const radio::BsArray& bs, const radio::EgoArrayLayout& layout)
      : bs_(bs), layout_(layout) {}

  /// `clock_error_s` is the receiver's true clock error (pseudo ToA = ToA + error).
  void add(const tracker::ArrayChannelEstimate& estimate, int array,
           const std::vector<channel::Path>& truth, double heading_rad, double clock_error_s);

  /// summary.json's channel_error: p50/p80/p95 of delay (ns) and the four angles (deg), plus
  /// the same split at the median path power ("strong" / "weak").
  nlohmann::ordered_json summary() const;
  int matched() const { return static_cast<int>(errors_.size()); }

 private:
  struct Error {
    double delay_ns, aoa_az_deg, aoa_el_deg, aod_az_deg, aod_el_deg, power;
  };
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
  std::vector<Error> errors_;
};

}  // namespace canyon::cosim
