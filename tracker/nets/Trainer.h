#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tracker/nets/ChatNets.h"

// Training of VO-ChAT / VP-ChAT from in-memory samples (paper Sec. IV-B/C): Adam, MSE on the
// normalised target, lr 1e-3 x 0.95 every 80 epochs, early stopping on a validation split.
// docs/networks.md describes the history-input strategy (noise injection).
namespace canyon::tracker::nets {

/// Samples of VO-ChAT. Arrays are row-major, sample-major.
struct OrientationDataset {
  int history_length = 8;  ///< Gamma
  int num_paths = 5;       ///< N_est
  /// n x Gamma x N_est x 6: Z-underbar windows (AoA local to the array, delays with offset).
  std::vector<float> channels;
  /// n x Gamma x N_est, nonzero = detected path; empty = all valid.
  std::vector<std::uint8_t> path_valid;
  /// n x (Gamma - 1): previous headings, oldest first, rad (ground truth at generation time;
  /// the trainer perturbs them, TrainerOptions::heading_history_noise_rad).
  std::vector<float> heading_history_rad;
  std::vector<float> heading_rad;  ///< n targets: heading at the window's last step, rad
  /// Optional, n entries: trajectory of each sample. When given the validation split holds
  /// whole trajectories (samples of one trajectory are strongly correlated).
  std::vector<int> group;

  int size() const { return static_cast<int>(heading_rad.size()); }
  /// Shapes agree and values are finite; otherwise false and a message in `why`.
  bool IsValid(std::string* why) const;
};

/// Samples of VP-ChAT.
struct PositionDataset {
  int history_length = 8;                ///< Gamma
  int num_paths = 5;                     ///< N_est
  std::vector<float> channels;           ///< n x Gamma x N_est x 6, compensated Z windows
  std::vector<std::uint8_t> path_valid;  ///< n x Gamma x N_est, empty = all valid
  /// n x Gamma x 2, m: Gamma - 1 previous (true or corrected) positions, then the current
  /// single-shot fix. The trainer perturbs the first Gamma - 1 rows
  /// (TrainerOptions::position_history_noise_m).
  std::vector<float> positions_m;
  std::vector<float> correction_m;  ///< n x 2 targets: true position - single-shot fix, m
  std::vector<int> group;           ///< optional trajectory ids, as OrientationDataset::group

  int size() const { return static_cast<int>(correction_m.size() / 2); }
  bool IsValid(std::string* why) const;
};

struct EpochStats {
  int epoch = 0;               ///< 1-based
  double train_loss = 0.0;     ///< mean MSE over the epoch's batches (normalised target)
  double val_loss = 0.0;       ///< MSE on the validation split (normalised target, no noise)
  double learning_rate = 0.0;  ///< during this epoch
};

struct TrainingHistory {
  std::vector<EpochStats> epochs;
  int best_epoch = 0;          ///< epoch whose weights the net holds at the end
  double best_val_loss = 0.0;  ///< its validation loss
  bool stopped_early = false;  ///< patience ran out before max_epochs
  int num_train_samples = 0;
  int num_val_samples = 0;
};

/// Perturbations of the training windows' channels, drawn afresh for every batch: the nets meet
/// channels of other ray tracers (the authors' Wireless InSite, ours with diffuse scattering) and
/// F-MOMP's estimation errors, so they should not rely on this dataset's exact paths. All 0 (the
/// default): the windows as built.
struct ChannelAugmentation {
  double miss_probability = 0.0;  ///< a detected path is dropped (set invalid), [0, 1)
  /// An undetected slot gets a spurious path, [0, 1): a copy of another detected path of the same
  /// step, 10-30 % of its |alpha|, 0-30 ns later, angles moved by up to +-20 deg.
  double extra_probability = 0.0;
  double delay_sd_s = 0.0;    ///< Gaussian delay error added to every detected path, s, >= 0
  double angle_sd_rad = 0.0;  ///< Gaussian error added to its four angles, rad, >= 0

  bool enabled() const {
    return miss_probability > 0 || extra_probability > 0 || delay_sd_s > 0 || angle_sd_rad > 0;
  }
  bool IsValid(std::string* why) const;
};

struct TrainerOptions {
  int max_epochs = 500;         ///< 500 for VO-ChAT, 1000 for VP-ChAT (Sec. IV-B/C), >= 1
  int batch_size = 32;          ///< samples per Adam step, >= 1
  double learning_rate = 1e-3;  ///< initial Adam learning rate, > 0
  double lr_decay = 0.95;       ///< multiplies the learning rate every lr_decay_epochs, (0, 1]
  int lr_decay_epochs = 80;     ///< >= 1
  /// Stop after this many epochs without a validation improvement, >= 1. The best epoch's
  /// weights are restored at the end.
  int patience = 50;
  /// Share of the samples (or of the groups, when given) held out for validation, [0, 0.9].
  /// 0: no validation split, no early stopping; the last epoch's weights are kept.
  double validation_fraction = 0.2;
  /// Std of the Gaussian noise added to the heading history inputs of VO-ChAT during training,
  /// rad, >= 0: at inference the history is the net's own estimates (Sec. IV-B: 80 % of errors
  /// below 0.46 deg), so the net must not rely on an exact history.
  double heading_history_noise_rad = 0.5 * 3.14159265358979323846 / 180.0;
  /// Same for VP-ChAT's Gamma - 1 previous positions, m, >= 0 (Sec. IV-C: 80 % below 0.27 m).
  double position_history_noise_m = 0.25;
  /// Channel perturbations of the training batches (not of validation).
  ChannelAugmentation channel_augmentation;
  std::uint64_t seed = 1;  ///< split, shuffling and noise (torch::manual_seed), any value
  /// torch::set_num_threads during training (restored afterwards), >= 1. 1 gives bitwise
  /// reproducible runs; more threads may change results in the last bits.
  int num_threads = 1;
  /// Compute the normalisation on the training split and set it in the net (a fresh net);
  /// false keeps the net's normalisation (fine-tuning a trained net on more data).
  bool fit_normalization = true;
  /// Called after every epoch; may be empty.
  std::function<void(const EpochStats&)> on_epoch;

  bool IsValid(std::string* why) const;
};

class Trainer {
 public:
  /// Throws std::invalid_argument when the options are not valid.
  explicit Trainer(const TrainerOptions& options = {});

  /// Computes the normalisation on the training split, sets it in `net`, trains, restores the
  /// best epoch's weights. Throws std::invalid_argument when the dataset is invalid or its
  /// Gamma / N_est do not match the net.
  TrainingHistory train(OrientationNet& net, const OrientationDataset& data) const;
  TrainingHistory train(PositionNet& net, const PositionDataset& data) const;

  /// Mean squared error of the net on `data` in the net's normalised target space (no noise).
  static double evaluate(const OrientationNet& net, const OrientationDataset& data);
  static double evaluate(const PositionNet& net, const PositionDataset& data);

  const TrainerOptions& options() const { return options_; }

 private:
  TrainerOptions options_;
};

}  // namespace canyon::tracker::nets
