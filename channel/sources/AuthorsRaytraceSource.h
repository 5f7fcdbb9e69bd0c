#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/PathSource.h"
#include "channel/TrafficSnapshot.h"
#include "channel/radio/ArrayLayout.h"

// Replays the seed paper's authors' ray-traced trajectory (data/authors_raytrace/README.md):
// AP_pos.txt, UE_pos.txt, Info_selected.txt, orisPerShot.mat (`ori`), Num_inters.mat
// (`Num_inters`). Block k of the exports is array k % 4 (front, back, right, left: the
// EgoArrayLayout order) at snapshot k / 4.
//
// Conversion of each exported path into a Path:
//   gain    = sqrt(10^((P_dBm - 30) / 10) / P_t,export) exp(j phase_deg pi / 180), where
//             P_t,export (AuthorsRaytraceOptions::export_tx_power_dbm, default 0 dBm) is the
//             transmit power the export was made for: |gain|^2 = Pr / Pt with the vehicle
//             element patterns included (they are in the exported power), array factors not;
//   delay_s = the exported absolute time of arrival;
//   angles  = the exported global AoA / AoD az / el, degrees to radians, az wrapped to (-pi, pi];
//   order   = Num_inters of the path; interactions unknown (left default: kind kOther,
//             surface_id -1, point zero), whatever the order.
// Snapshot k's ego pose: centre = mean of its four array positions (x, y), heading = ori[k].
// Malformed or truncated files throw std::runtime_error naming the file and the line (byte for
// the .mat files).
namespace canyon::channel {

struct AuthorsRaytraceOptions {
  /// Transmit power the export's path powers refer to, dBm (finite).
  double export_tx_power_dbm = 0.0;
};

class AuthorsRaytraceSource : public PathSource {
 public:
  static constexpr int kPathsPerBlock = 12;

  /// Reads the five files of `directory` (e.g. CANYON_SHARED_DIR "/data/authors_raytrace/ds1").
  explicit AuthorsRaytraceSource(const std::string& directory,
                                 const AuthorsRaytraceOptions& options = {});

  int numSnapshots() const { return static_cast<int>(paths_.size()); }
  /// Vehicle centre (mean of the array positions) and heading (ori) of snapshot k.
  EgoPose egoPose(int k) const;
  /// World positions of the four arrays at snapshot k (EgoArrayLayout order).
  const std::array<Eigen::Vector3d, radio::kNumEgoArrays>& arrayPositions(int k) const {
    return array_positions_[k];
  }
  const Eigen::Vector3d& bsPosition() const { return bs_position_; }
  /// Paths of snapshot k, arrays in EgoArrayLayout order, 12 each sorted by decreasing power.
  const PathSet& pathsAt(int k) const { return paths_[k]; }

  /// The paths of snapshot `snapshot.step` (poses ignored); empty sets when the step is
  /// outside [0, numSnapshots()).
  void paths(const TrafficSnapshot& snapshot, PathSet* out) override;

 private:
  Eigen::Vector3d bs_position_ = Eigen::Vector3d::Zero();
  std::vector<std::array<Eigen::Vector3d, radio::kNumEgoArrays>> array_positions_;
  std::vector<double> headings_rad_;
  std::vector<PathSet> paths_;
};

}  // namespace canyon::channel
