#include "cosim/commands/TrainCommand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <boost/program_options.hpp>

#include "cosim/commands/NetsDataset.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/jobs/PythonScript.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/OutputCommit.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/Provenance.h"
#include "tracker/common/Stopwatch.h"

namespace canyon::cosim {
namespace fs = std::filesystem;
namespace po = boost::program_options;
using tracker::nets::ChatInputsOptions;
using tracker::nets::ChatTracker;
using tracker::nets::OrientationDataset;
using tracker::nets::OrientationNet;
using tracker::nets::PositionDataset;
using tracker::nets::PositionNet;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// The files `cosim train` writes: the model, its loss table and plot. Each is staged beside its
/// target and committed at the end without replacing anything but what was there at the start
/// (and that only with --overwrite; commitOutput).
struct TrainOutputs {
  fs::path model, loss_csv, loss_png;
  OutputSnapshot model_before, loss_csv_before, loss_png_before;

  explicit TrainOutputs(const std::string& out_model)
      : model(fs::absolute(out_model).lexically_normal()),
        loss_csv(model.string() + ".loss.csv"),
        loss_png(model.string() + ".loss.png"),
        model_before(OutputSnapshot::of(model)),
        loss_csv_before(OutputSnapshot::of(loss_csv)),
        loss_png_before(OutputSnapshot::of(loss_png)) {}
};

void prepareOutput(const std::string& out_model, bool overwrite) {
  if (out_model.empty()) throw std::invalid_argument("--out MODEL is required");
  if (fs::exists(out_model) && !overwrite)
    throw ConfigError("--out " + out_model +
                      ": exists; pass --overwrite to replace the model, or choose another file");
  if (fs::is_directory(out_model))
    throw ConfigError("--out " + out_model + ": is a directory, expected a model file");
  for (const char* suffix : {".loss.csv", ".loss.png"})
    if (fs::exists(out_model + suffix) && !overwrite)
      throw ConfigError("--out " + out_model + ": " + out_model + suffix +
                        " exists (of an earlier model); pass --overwrite to replace it, or "
                        "choose another file");
  const fs::path parent = fs::absolute(out_model).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (!fs::is_directory(parent))
    throw std::runtime_error("cannot create the directory of '" + out_model + "'");
  if (::access(parent.c_str(), W_OK) != 0)
    throw std::runtime_error("cannot write into '" + parent.string() + "'");
}

// One epoch of the loss file.
struct LossRow {
  int round = 1;
  tracker::nets::EpochStats stats;
  double seconds = 0.0;
};

std::string lossCsv(const std::vector<LossRow>& rows) {
  std::ostringstream os;
  os << "epoch,train_loss,val_loss,learning_rate,seconds,round\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const LossRow& e = rows[i];
    os << std::setprecision(8) << i + 1 << ',' << e.stats.train_loss << ',' << e.stats.val_loss
       << ',' << e.stats.learning_rate << ',' << std::setprecision(4) << e.seconds << ',' << e.round
       << '\n';
  }
  return os.str();
}

tracker::nets::TrainerOptions trainerOptions(const TrainRequest& r, int max_epochs, int round,
                                             std::vector<LossRow>* rows, std::ostream& progress) {
  tracker::nets::TrainerOptions o;
  o.max_epochs = max_epochs;
  o.batch_size = r.batch_size;
  o.patience = r.patience;
  o.validation_fraction = r.validation_fraction;
  o.seed = r.seed + static_cast<std::uint64_t>(round - 1);
  o.num_threads = r.threads;
  o.channel_augmentation = r.augmentation;
  const double noise = round > 1 && r.finetune_noise >= 0.0 ? r.finetune_noise : r.history_noise;
  if (noise >= 0.0) {
    o.heading_history_noise_rad = noise * kDeg;  // vo: deg
    o.position_history_noise_m = noise;          // vp: m
  }
  // Round 1 fits the normalisation; later rounds fine-tune the same net and keep it.
  o.fit_normalization = round == 1;
  auto t0 =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  o.on_epoch = [t0, rows, max_epochs, round, &progress](const tracker::nets::EpochStats& s) {
    const double dt = tracker::msSince(*t0) / 1000.0;
    *t0 = std::chrono::steady_clock::now();
    rows->push_back({round, s, dt});
    char line[160];
    std::snprintf(line, sizeof line,
                  "round %d epoch %4d/%d  train %.5g  val %.5g  lr %.3g  %.1f s\n", round, s.epoch,
                  max_epochs, s.train_loss, s.val_loss, s.learning_rate, dt);
    progress << line << std::flush;
  };
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  return o;
}

void reportRound(const tracker::nets::TrainingHistory& h, int round, std::ostream& progress) {
  char line[200];
  std::snprintf(line, sizeof line, "round %d: best epoch %d (val loss %.5g) of %zu%s\n", round,
                h.best_epoch, h.best_val_loss, h.epochs.size(),
                h.stopped_early ? " (early stop)" : "");
  progress << line;
}

template <class Dataset>
void appendSamples(Dataset* into, const Dataset& from) {
  into->channels.insert(into->channels.end(), from.channels.begin(), from.channels.end());
  into->path_valid.insert(into->path_valid.end(), from.path_valid.begin(), from.path_valid.end());
  into->group.insert(into->group.end(), from.group.begin(), from.group.end());
  if constexpr (std::is_same_v<Dataset, OrientationDataset>) {
    into->heading_history_rad.insert(into->heading_history_rad.end(),
                                     from.heading_history_rad.begin(),
                                     from.heading_history_rad.end());
    into->heading_rad.insert(into->heading_rad.end(), from.heading_rad.begin(),
                             from.heading_rad.end());
  } else {
    into->positions_m.insert(into->positions_m.end(), from.positions_m.begin(),
                             from.positions_m.end());
    into->correction_m.insert(into->correction_m.end(), from.correction_m.begin(),
                              from.correction_m.end());
  }
}

void reportClosedLoop(const std::vector<TrajectoryRecord>& records,
                      const std::vector<std::vector<ReplayStep>>& replays, bool position,
                      const std::string& what, std::ostream& progress) {
  std::vector<double> e;
  for (std::size_t k = 0; k < records.size(); ++k) {
    for (std::size_t i = 0; i < records[k].steps.size(); ++i) {
      const TrajectoryStep& s = records[k].steps[i];
      const ReplayStep& p = replays[k][i];
      if (position && p.vpchat_valid) e.push_back((p.vpchat_m - s.true_xy_m).norm());
      if (!position && p.vochat_valid)
        e.push_back(std::abs(radio::wrapToPi(p.vochat_heading_rad - s.true_heading_rad)) / kDeg);
    }
  }
  progress << what << ": " << percentileText(e, position ? "m" : "deg") << "\n";
}

std::vector<std::vector<ReplayStep>> replayAll(const std::vector<TrajectoryRecord>& records,
                                               ChatTracker& chat, double prior_heading_rad) {
  std::vector<std::vector<ReplayStep>> out;
  for (const TrajectoryRecord& r : records)
    out.push_back(replayTrajectory(r, chat, prior_heading_rad));
  return out;
}

// A copy of a net through a temporary file of this process next to the output.
template <class Net>
Net copyOf(const Net& net, const std::string& out_model) {
  const std::string tmp = stagingPathOf(fs::absolute(out_model)).string() + ".round";
  net.save(tmp);
  Net copy = Net::load(tmp);
  fs::remove(tmp);
  return copy;
}

/// Commits the staged model and loss table (and plot); when another process's model appeared
/// at the target meanwhile, this one's files are kept under the conflict name, and
/// OutputConflict says where.
void finishTraining(const TrainRequest& r, const TrainOutputs& out,
                    const std::vector<LossRow>& rows, double total_s, std::ostream& progress) {
  const fs::path staged_model = stagingPathOf(out.model);
  const fs::path staged_csv = stagingPathOf(out.loss_csv);
  const fs::path staged_png = stagingPathOf(out.loss_png);
  std::error_code ec;
  try {
    writeFileAtomically(staged_csv, lossCsv(rows));
    if (r.plot) {
      const int rc = runPythonScript("plot_loss.py", {staged_csv.string(), staged_png.string()});
      if (rc != 0) {
        fs::remove(staged_png, ec);
        std::cerr << "cosim train: warning: plot_loss.py failed (exit " << rc << "); "
                  << out.loss_png.string() << " not written\n";
      }
    }
    try {
      commitOutput(staged_model, out.model, out.model_before, r.overwrite);
    } catch (const OutputConflict& conflict) {
      // The loss table and plot follow the model to its kept name.
      if (!conflict.kept().empty()) {
        renameNoReplace(staged_csv, conflict.kept().string() + ".loss.csv", ec);
        if (fs::exists(staged_png))
          renameNoReplace(staged_png, conflict.kept().string() + ".loss.png", ec);
      }
      throw;
    }
    commitOutput(staged_csv, out.loss_csv, out.loss_csv_before, r.overwrite);
    if (fs::exists(staged_png))
      commitOutput(staged_png, out.loss_png, out.loss_png_before, r.overwrite);
  } catch (...) {
    for (const fs::path& p : {staged_model, staged_csv, staged_png}) fs::remove(p, ec);
    throw;
  }
  char line[256];
  std::snprintf(line, sizeof line, "%zu epochs in %.1f min (%.1f s per epoch); wrote %s\n",
                rows.size(), total_s / 60.0,
                rows.empty() ? 0.0 : total_s / static_cast<double>(rows.size()),
                r.out_model.c_str());
  progress << line;
}

}  // namespace

// ---- train ------------------------------------------------------------------------------

/// Round 1 on `data`; then each further round replays the train trajectories with the net so
/// far (its own histories, as in the loop), reports that closed-loop error, and fine-tunes on
/// `data` plus the own-history samples; saves the net.
template <typename Net, typename Dataset, typename MakeChat, typename OwnSamples>
void trainRounds(const TrainRequest& r, int epochs, const std::vector<TrajectoryRecord>& train,
                 double prior, bool position, const char* error_name, const Dataset& data, Net* net,
                 const MakeChat& make_chat, const OwnSamples& own_samples,
                 std::vector<LossRow>* rows, std::ostream& progress) {
  reportRound(
      tracker::nets::Trainer(trainerOptions(r, epochs, 1, rows, progress)).train(*net, data), 1,
      progress);
  for (int round = 2; round <= r.rounds + 1; ++round) {
    ChatTracker chat = make_chat(copyOf(*net, r.out_model));
    const std::vector<std::vector<ReplayStep>> replays = replayAll(train, chat, prior);
    reportClosedLoop(train, replays, position,
                     "round " + std::to_string(round - 1) + " net, own-history " + error_name +
                         " on the train trajectories",
                     progress);
    if (round > r.rounds) break;
    Dataset more = data;
    appendSamples(&more, own_samples(chat, replays));
    progress << "round " << round << ": fine-tuning on " << more.size()
             << " samples (truth and own-history inputs)\n";
    reportRound(tracker::nets::Trainer(trainerOptions(r, r.finetune_epochs, round, rows, progress))
                    .train(*net, more),
                round, progress);
  }
  // Staged beside the target; finishTraining commits it.
  net->save(stagingPathOf(fs::absolute(r.out_model).lexically_normal()).string(), provenanceLine());
}

void runTrain(const TrainRequest& r, std::ostream& progress) {
  if (r.kind != "vo" && r.kind != "vp")
    throw std::invalid_argument("cosim train: the network is 'vo' or 'vp', not '" + r.kind + "'");
  const bool vp = r.kind == "vp";
  if (vp && r.vo_model.empty())
    throw std::invalid_argument(
        "cosim train vp: --vo VO_MODEL is required (the headings the fixes are computed with)");
  if (r.epochs < 0) throw std::invalid_argument("--epochs must be >= 0");
  if (r.rounds < 1) throw std::invalid_argument("--rounds must be >= 1");
  if (r.finetune_epochs < 1) throw std::invalid_argument("--finetune-epochs must be >= 1");
  if (r.threads < 1) throw std::invalid_argument("--threads must be >= 1");
  prepareOutput(r.out_model, r.overwrite);
  const TrainOutputs outputs(r.out_model);
  // Fail on a wrong VO model before reading the dataset.
  std::optional<OrientationNet> vo;
  if (vp) vo = OrientationNet::load(r.vo_model);

  const std::vector<TrajectoryRecord> train = trainSplitOf(r.data_files);
  const ChatInputsOptions inputs = inputsFor(train.front());
  const int epochs = r.epochs > 0 ? r.epochs : (vp ? 1000 : 500);
  const double prior = r.prior_heading_deg * kDeg;
  tracker::nets::setNetThreads(r.threads);
  std::vector<LossRow> rows;
  // Validate the options before the (long) sample building.
  (void)trainerOptions(r, epochs, 1, &rows, progress);
  const auto t0 = std::chrono::steady_clock::now();
  if (!vp) {
    const OrientationDataset data = tracker::nets::orientationSamples(
        labelledTrajectories(train), inputs, tracker::nets::HistorySource::kTruth);
    progress << "VO-ChAT: " << train.size() << " train trajectories, " << data.size()
             << " samples (Gamma " << inputs.history_length << ", N_est " << inputs.num_paths
             << "), validation " << r.validation_fraction << " of the trajectories\n";
    tracker::nets::OrientationNetOptions o;
    o.chansta.history_length = inputs.history_length;
    o.chansta.num_paths = inputs.num_paths;
    o.seed = r.seed;
    OrientationNet net(o);
    trainRounds(
        r, epochs, train, prior, false, "heading error", data, &net,
        [&](OrientationNet n) {
          return ChatTracker(std::move(n), std::nullopt, geometryOf(inputs));
        },
        [&](ChatTracker&, const std::vector<std::vector<ReplayStep>>& replays) {
          return tracker::nets::orientationSamples(labelledTrajectories(train, &replays), inputs,
                                                   tracker::nets::HistorySource::kOwn);
        },
        &rows, progress);
  } else {
    const tracker::nets::ChanStaOptions c = vo->options().chansta;
    if (c.num_paths != inputs.num_paths)
      throw std::runtime_error("VO-ChAT model '" + r.vo_model +
                               "' takes N_est = " + std::to_string(c.num_paths) +
                               ", the dataset has " + std::to_string(inputs.num_paths));
    ChatTracker vo_only(std::move(vo), std::nullopt, geometryOf(inputs));
    const std::vector<std::vector<ReplayStep>> vo_replays = replayAll(train, vo_only, prior);
    const PositionDataset data = tracker::nets::positionSamples(
        labelledTrajectories(train, &vo_replays, r.fix), vo_only.inputs().options(),
        tracker::nets::HistorySource::kTruth);
    progress << "VP-ChAT: " << train.size() << " train trajectories, " << data.size()
             << " samples (fixes: " << tracker::nets::toString(r.fix)
             << ", with VO-ChAT's own-history headings from " << r.vo_model << ")\n";
    tracker::nets::PositionNetOptions o;
    o.chansta.history_length = c.history_length;
    o.chansta.num_paths = c.num_paths;
    o.fix = r.fix;
    o.seed = r.seed;
    PositionNet net(o);
    trainRounds(
        r, epochs, train, prior, true, "position error", data, &net,
        [&](PositionNet n) {
          return ChatTracker(OrientationNet::load(r.vo_model), std::move(n), geometryOf(inputs));
        },
        [&](ChatTracker& chat, const std::vector<std::vector<ReplayStep>>& replays) {
          return tracker::nets::positionSamples(labelledTrajectories(train, &replays, r.fix),
                                                chat.inputs().options(),
                                                tracker::nets::HistorySource::kOwn);
        },
        &rows, progress);
  }
  finishTraining(r, outputs, rows, tracker::msSince(t0) / 1000.0, progress);
}

// ---- command line -----------------------------------------------------------------------

int trainMain(int argc, char** argv) {
  TrainRequest r;
  double augment_delay_ns = 0.0, augment_angle_deg = 0.0;
  std::string fix = "wls";
  po::options_description desc("cosim train vo|vp");
  desc.add_options()("help,h", "show this help")(
      "data", po::value<std::vector<std::string>>(&r.data_files),
      "dataset of `cosim dataset` (HDF5); repeat to pool the train trajectories of several")(
      "overwrite", po::bool_switch(&r.overwrite), "replace an existing MODEL")(
      "out", po::value<std::string>(&r.out_model),
      "model file to write (and MODEL.loss.csv, MODEL.loss.png)")(
      "vo", po::value<std::string>(&r.vo_model),
      "vp only: the trained VO-ChAT (its headings compensate the fixes VP-ChAT corrects)")(
      "fix", po::value<std::string>(&fix)->default_value("wls"),
      "vp only: the single-shot estimate VP-ChAT corrects: wls (the paper's) or fused (the "
      "fused 4-array pose); saved with the model")(
      "epochs", po::value<int>(&r.epochs)->default_value(0),
      "max epochs (0: the paper's 500 for vo, 1000 for vp)")(
      "seed", po::value<std::uint64_t>(&r.seed)->default_value(1),
      "initialisation, split, shuffling and noise seed")(
      "threads", po::value<int>(&r.threads)->default_value(1),
      "torch threads (1: bitwise reproducible)")(
      "patience", po::value<int>(&r.patience)->default_value(50),
      "early stopping: epochs without a validation improvement")(
      "batch", po::value<int>(&r.batch_size)->default_value(32), "samples per Adam step")(
      "validation", po::value<double>(&r.validation_fraction)->default_value(0.2, "0.2"),
      "share of the train trajectories held out for validation / early stopping")(
      "prior-heading-deg", po::value<double>(&r.prior_heading_deg)->default_value(0.0),
      "vp: heading before VO-ChAT's first output (the road direction, deg CCW from +x)")(
      "history-noise", po::value<double>(&r.history_noise)->default_value(-1.0, "default"),
      "std of the noise added to the history inputs in training: deg (vo) or m (vp); "
      "default 0.5 deg / 0.25 m")(
      "rounds", po::value<int>(&r.rounds)->default_value(2),
      "training rounds; each one after the first replays the train trajectories with the net "
      "so far (own-output histories, as in the loop) and fine-tunes on truth-history plus "
      "own-history samples")(
      "finetune-noise",
      po::value<double>(&r.finetune_noise)->default_value(-1.0, "as --history-noise"),
      "history noise of the rounds after the first (deg for vo, m for vp)")(
      "finetune-epochs", po::value<int>(&r.finetune_epochs)->default_value(30),
      "max epochs of each fine-tuning round")(
      "augment-miss", po::value<double>(&r.augmentation.miss_probability)->default_value(0.0),
      "channel augmentation: probability a detected path is dropped, [0, 1)")(
      "augment-extra", po::value<double>(&r.augmentation.extra_probability)->default_value(0.0),
      "channel augmentation: probability an empty slot gets a weak spurious path, [0, 1)")(
      "augment-delay-ns", po::value<double>(&augment_delay_ns)->default_value(0.0),
      "channel augmentation: delay noise sd [ns]")(
      "augment-angle-deg", po::value<double>(&augment_angle_deg)->default_value(0.0),
      "channel augmentation: angle noise sd [deg]")("no-plot", "do not write MODEL.loss.png");
  po::options_description hidden;
  hidden.add_options()("kind", po::value<std::string>(&r.kind));
  po::options_description all;
  all.add(desc).add(hidden);
  po::positional_options_description pos;
  pos.add("kind", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim train vo|vp --data FILE.h5 [--data FILE.h5 ...] --out MODEL "
                 "[--vo VO_MODEL] [options]\n\n"
              << desc
              << "\nTrains on the trajectories with split = train; validation by whole "
                 "trajectories inside them.\nSee docs/networks.md.\n";
    return 0;
  }
  po::notify(vm);
  r.augmentation.delay_sd_s = augment_delay_ns * 1e-9;
  r.augmentation.angle_sd_rad = augment_angle_deg * kDeg;
  r.plot = vm.count("no-plot") == 0;
  try {
    r.fix = tracker::nets::vpChatFixFromString(fix);
  } catch (const std::invalid_argument& e) {
    throw po::error(std::string("--fix: ") + e.what());
  }
  if (r.kind.empty()) throw po::error("the network to train is missing: cosim train vo|vp");
  if (r.kind != "vp" && !vm["fix"].defaulted()) throw po::error("--fix is for cosim train vp only");
  runTrain(r, std::cout);
  return 0;
}

}  // namespace canyon::cosim
