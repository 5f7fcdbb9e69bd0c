#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

// VO-ChAT (orientation, paper Sec. III-B, Fig. 6a) and VP-ChAT (position correction,
// Sec. III-D, Fig. 6b) behind a plain C++/Eigen interface: LibTorch stays inside the .cpp files
// of tracker/nets/ (docs/networks.md). Sizes default to the paper's Sec. IV-B/C and Table II.
namespace canyon::tracker::nets {

/// Sizes of the ChanSTA module (Fig. 6e) shared by both networks.
struct ChanStaOptions {
  int history_length = 8;  ///< Gamma, channel estimates per input window, [2, 64]
  /// N_est, paths per channel estimate (rows of Z), [1, 64]. Several arrays' paths may be
  /// stacked into one estimate by the caller (N_est = 4 x 5).
  int num_paths = 5;
  int key_dim = 32;        ///< K_dim = Q_dim of both MHA blocks, [1, 1024]
  int value_dim = 128;     ///< V_dim of each head of both MHA blocks, [1, 1024]
  int spatial_heads = 1;   ///< N_h of the spatial (over paths) MHA, [1, 16]
  int temporal_heads = 2;  ///< N_h of the temporal (over Gamma) MHA, [1, 16]

  /// True when every field is in range; otherwise false and, when `why` is not null, a message
  /// naming the first bad field, its value and its allowed range.
  bool IsValid(std::string* why) const;
};

/// VO-ChAT options (Sec. IV-B).
struct OrientationNetOptions {
  ChanStaOptions chansta;
  std::uint64_t seed = 1;  ///< weight initialisation seed (torch::manual_seed), any value
  bool IsValid(std::string* why) const;
};

/// The single-shot geometric estimate VP-ChAT corrects (its position sequence's last entry and
/// the clock its delays are compensated with). Part of a model's input contract, saved with it.
enum class VpChatFix {
  kWls,    ///< the WLS fix of eq. (loc_WLS), as in the paper
  kFused,  ///< the fused 4-array pose (tracker/localization/FusedPose.h; not in the paper)
};
const char* toString(VpChatFix fix);
/// "wls" or "fused"; throws std::invalid_argument naming the value otherwise.
VpChatFix vpChatFixFromString(const std::string& name);

/// VP-ChAT options (Sec. IV-C).
struct PositionNetOptions {
  ChanStaOptions chansta;
  VpChatFix fix = VpChatFix::kWls;  ///< the estimate it was trained to correct
  int decoder_heads = 1;            ///< N_h of the decoder's self MHA over the positions, [1, 16]
  int cross_heads = 1;              ///< N_h of the decoder-encoder cross MHA, [1, 16]
  std::uint64_t seed = 1;           ///< weight initialisation seed (torch::manual_seed), any value
  bool IsValid(std::string* why) const;
};

/// One input window of channel estimates, oldest step first.
struct ChannelWindow {
  /// (Gamma * N_est) x 6, row t * N_est + l is path l of step t, columns as tracker::ZColumn
  /// ([|alpha|, t, theta_az, theta_el, phi_az, phi_el], SI units, radians).
  Eigen::MatrixXd z;
  /// Gamma x N_est, nonzero where the path was detected. Undetected paths are masked: their
  /// values never influence the output. Empty: every path is valid.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> valid;
};

/// Statistics the inputs and outputs are normalised with ((x - mean) / std); computed on the
/// training split by the Trainer and saved with the model.
struct Normalization {
  Eigen::Matrix<double, 6, 1> z_mean = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> z_std = Eigen::Matrix<double, 6, 1>::Ones();
  /// VO-ChAT: heading (history inputs and output share them), 1 entry. VP-ChAT: positions
  /// (x, y), 2 entries.
  Eigen::VectorXd history_mean;
  Eigen::VectorXd history_std;
  /// VO-ChAT: unused (the heading stats above). VP-ChAT: the correction (x, y), 2 entries.
  Eigen::VectorXd output_mean;
  Eigen::VectorXd output_std;
};

/// VO-ChAT, eq. (VO-ChAT): current heading from Gamma channel estimates (AoA local to the
/// array, delays with the clock offset, i.e. Z-underbar) and the Gamma - 1 previous headings.
class OrientationNet {
 public:
  /// Throws std::invalid_argument when the options are not valid.
  explicit OrientationNet(const OrientationNetOptions& options = {});
  ~OrientationNet();
  OrientationNet(OrientationNet&&) noexcept;
  OrientationNet& operator=(OrientationNet&&) noexcept;

  /// Heading at the current (last) step, rad. `heading_history_rad` holds the Gamma - 1
  /// previous estimates, oldest first. Throws std::invalid_argument on wrong shapes.
  double predict(const ChannelWindow& channels, const Eigen::VectorXd& heading_history_rad) const;

  /// Writes the weights, options and normalisation (temp file, then rename) and, when not
  /// empty, `provenance` (the build that trained it; readModelProvenance). Throws
  /// std::runtime_error naming the file on failure.
  void save(const std::string& path, const std::string& provenance = "") const;
  /// Reads a file written by save(). Throws std::runtime_error naming the file when it is
  /// missing, truncated, corrupted or not a VO-ChAT model.
  static OrientationNet load(const std::string& path);

  const OrientationNetOptions& options() const;
  Normalization normalization() const;
  void setNormalization(const Normalization& n);
  std::int64_t numParameters() const;

  struct Impl;  // holds the torch module (ChatModules.h, internal)
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// VP-ChAT, eq. (VP-ChAT): correction of the current single-shot position from Gamma
/// compensated channel estimates (Z, absolute ToA and global AoA) and the position sequence
/// (Gamma - 1 corrected positions and the current single-shot fix).
class PositionNet {
 public:
  explicit PositionNet(const PositionNetOptions& options = {});
  ~PositionNet();
  PositionNet(PositionNet&&) noexcept;
  PositionNet& operator=(PositionNet&&) noexcept;

  /// Correction Delta r (x, y), m, to add to the single-shot fix (the last row of
  /// `positions_m`, Gamma x 2, oldest first).
  Eigen::Vector2d predictCorrection(const ChannelWindow& channels,
                                    const Eigen::MatrixXd& positions_m) const;
  /// The corrected position: last row of `positions_m` + predictCorrection().
  Eigen::Vector2d predict(const ChannelWindow& channels, const Eigen::MatrixXd& positions_m) const;

  /// As OrientationNet::save.
  void save(const std::string& path, const std::string& provenance = "") const;
  static PositionNet load(const std::string& path);

  const PositionNetOptions& options() const;
  Normalization normalization() const;
  void setNormalization(const Normalization& n);
  std::int64_t numParameters() const;

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// The provenance text a model file carries (save()'s `provenance`), "" for a model saved
/// without one. Throws std::runtime_error naming the file when it is not a readable model.
std::string readModelProvenance(const std::string& path);

}  // namespace canyon::tracker::nets
