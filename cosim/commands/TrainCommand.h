#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cosim/loop/RecordReplay.h"
#include "cosim/records/TrajectoryRecord.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/nets/ChatInputs.h"
#include "tracker/nets/ChatTracker.h"
#include "tracker/nets/Trainer.h"

// `cosim train vo|vp` (VO-ChAT / VP-ChAT from a dataset of `cosim dataset`) and
// `cosim evaluate-nets` (the trained nets on the test trajectories, against WLS / EKF / UKF).
// Training samples and inference inputs are built by the same tracker::nets::ChatInputs, and the
// VP-ChAT samples come from a replay of the loop's receiver half after F-MOMP on the stored Z
// (ChatTracker with the trained VO-ChAT -> WLS with its heading), so VP-ChAT learns to correct
// the fixes it will see. docs/networks.md "Training from datasets" describes the choices.
namespace canyon::cosim {

struct TrainRequest {
  std::string kind;  ///< "vo" (VO-ChAT) or "vp" (VP-ChAT)
  /// HDF5 datasets of `cosim dataset` (split = train / test): their train trajectories are
  /// pooled (e.g. the paper's lane-3 dataset and one over lanes and speeds).
  std::vector<std::string> data_files;
  std::string out_model;  ///< model file to write; also MODEL.loss.csv and MODEL.loss.png
  std::string vo_model;   ///< vp only (required): the trained VO-ChAT
  /// vp only: the single-shot estimate VP-ChAT learns to correct, saved with the model (the
  /// paper's WLS fix, or the fused 4-array pose of tracker/localization/FusedPose.h).
  tracker::nets::VpChatFix fix = tracker::nets::VpChatFix::kWls;
  int epochs = 0;          ///< max epochs, >= 0; 0: the paper's 500 (vo) / 1000 (vp)
  std::uint64_t seed = 1;  ///< net initialisation, split, shuffling and noise
  int threads = 1;         ///< torch threads, >= 1 (1: bitwise reproducible)
  int patience = 50;       ///< early stopping, epochs without a validation improvement, >= 1
  int batch_size = 32;     ///< >= 1
  double validation_fraction = 0.2;  ///< of the train trajectories, [0, 0.9]
  /// Heading prior before VO-ChAT's first output in the vp replay, deg: the road direction
  /// (a known map fact; the default road runs along +x).
  double prior_heading_deg = 0.0;
  /// Training rounds, >= 1. Round 1 trains on truth histories (perturbed); each further round
  /// replays the train trajectories with the net so far (its own outputs as histories, as in
  /// the loop) and fine-tunes it on the round-1 samples plus these own-history samples. Not in
  /// the paper; 2 is what makes VO-ChAT work in closed loop (docs/networks.md).
  /// Std of the noise the Trainer adds to the history inputs: deg for vo (heading), m for vp
  /// (positions); < 0: TrainerOptions' default (0.5 deg, 0.25 m).
  double history_noise = -1.0;
  int rounds = 2;
  int finetune_epochs = 30;  ///< max epochs of each round after the first, >= 1
  /// history_noise of the rounds after the first; < 0: as history_noise.
  double finetune_noise = -1.0;
  /// Channel perturbations of every training batch (tracker::nets::ChannelAugmentation); none
  /// by default.
  tracker::nets::ChannelAugmentation augmentation;
  bool plot = true;        ///< MODEL.loss.png through scripts/plot_loss.py
  bool overwrite = false;  ///< an existing MODEL may be replaced
};

/// Trains and writes the model and its loss files; one progress line per epoch on `progress`.
/// Throws std::runtime_error (file, cause) on a missing / corrupt dataset, a dataset without
/// train trajectories, a wrong-kind model or an unwritable output; std::invalid_argument on bad
/// request values.
void runTrain(const TrainRequest& request, std::ostream& progress);

/// The command-line entry for main.cpp (parse, --help, run); returns the exit code.
int trainMain(int argc, char** argv);

}  // namespace canyon::cosim
