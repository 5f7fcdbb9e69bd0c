// Over 600 lines, to be split once more: `cosim evaluate-nets` goes to its own file. The sample
// building is in tracker/nets/TrainingSamples, the replay in cosim/loop/RecordReplay.
#include "cosim/commands/TrainCommand.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <boost/program_options.hpp>

#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/ResourcePaths.h"
#include "cosim/jobs/PythonScript.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/SummaryFile.h"
#include "cosim/records/TrajectoryFile.h"
#include "tracker/Ekf.h"
#include "tracker/Statistics.h"
#include "tracker/Stopwatch.h"
#include "tracker/WlsLocalizer.h"

namespace canyon::cosim {
namespace fs = std::filesystem;
namespace po = boost::program_options;
using tracker::nets::ChannelWindow;
using tracker::nets::ChatInputs;
using tracker::nets::ChatInputsOptions;
using tracker::nets::ChatStep;
using tracker::nets::ChatTracker;
using tracker::nets::OrientationDataset;
using tracker::nets::OrientationNet;
using tracker::nets::PositionDataset;
using tracker::nets::PositionNet;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double wrapPi(double a) {
  return std::remainder(a, 2.0 * kPi);
}

std::vector<TrajectoryRecord> readDataset(const std::string& file) {
  if (file.empty()) throw std::invalid_argument("--data FILE.h5 is required");
  if (!fs::is_regular_file(file)) throw std::runtime_error("cannot open dataset '" + file + "'");
  std::vector<TrajectoryRecord> records = readTrajectoryFile(file);
  if (records.empty()) throw std::runtime_error("dataset '" + file + "' holds no trajectory");
  return records;
}

// The trajectories of one split ("all": every one).
std::vector<TrajectoryRecord> splitOf(std::vector<TrajectoryRecord> records,
                                      const std::string& split, const std::string& file) {
  if (split == "all") return records;
  std::vector<TrajectoryRecord> out;
  for (TrajectoryRecord& r : records)
    if (r.split == split) out.push_back(std::move(r));
  if (out.empty())
    throw std::runtime_error("dataset '" + file + "' has no trajectory with split = " + split +
                             " (a dataset of `cosim dataset` marks each trajectory train or test)");
  return out;
}

void checkRecords(const std::vector<TrajectoryRecord>& records, const std::string& file) {
  for (const TrajectoryRecord& r : records) {
    if (r.num_paths < 1)
      throw std::runtime_error("dataset '" + file + "', trajectory " + std::to_string(r.index) +
                               ": no channel estimates (the tracker did not run; num_paths = " +
                               std::to_string(r.num_paths) + ")");
    if (r.num_paths != records.front().num_paths)
      throw std::runtime_error("dataset '" + file + "': trajectories with N_est " +
                               std::to_string(records.front().num_paths) + " and " +
                               std::to_string(r.num_paths));
  }
}

tracker::LocalizationGeometry geometryOf(const ChatInputsOptions& o) {
  tracker::LocalizationGeometry g;
  g.ego = o.ego;
  g.bs = o.bs;
  return g;
}

ChatInputsOptions inputsFor(const TrajectoryRecord& r) {
  ChatInputsOptions o;
  o.num_paths = r.num_paths;
  const tracker::LocalizationGeometry g = geometryOfRecord(r);
  o.ego = g.ego;
  o.bs = g.bs;
  return o;
}

void prepareOutput(const std::string& out_model, bool overwrite) {
  if (out_model.empty()) throw std::invalid_argument("--out MODEL is required");
  if (fs::exists(out_model) && !overwrite)
    throw ConfigError("--out " + out_model +
                      ": exists; pass --overwrite to replace the model, or choose another file");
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

std::string percentileText(std::vector<double> v, const char* unit) {
  if (v.empty()) return "no output";
  std::sort(v.begin(), v.end());
  char buf[120];
  std::snprintf(buf, sizeof buf, "p50 %.3f, p80 %.3f, p95 %.3f %s (%zu steps)",
                tracker::percentileOfSorted(v, 50), tracker::percentileOfSorted(v, 80),
                tracker::percentileOfSorted(v, 95), unit, v.size());
  return buf;
}

// Closed-loop errors of replays (own histories) on the trajectories they came from.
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
        e.push_back(std::abs(wrapPi(p.vochat_heading_rad - s.true_heading_rad)) / kDeg);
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

// A copy of a net through a temporary file next to the output.
template <class Net>
Net copyOf(const Net& net, const std::string& out_model) {
  const std::string tmp = out_model + ".round.tmp";
  net.save(tmp);
  Net copy = Net::load(tmp);
  fs::remove(tmp);
  return copy;
}

void finishTraining(const TrainRequest& r, const std::vector<LossRow>& rows, double total_s,
                    std::ostream& progress) {
  writeFileAtomically(r.out_model + ".loss.csv", lossCsv(rows));
  char line[256];
  std::snprintf(line, sizeof line, "%zu epochs in %.1f min (%.1f s per epoch); wrote %s\n",
                rows.size(), total_s / 60.0,
                rows.empty() ? 0.0 : total_s / static_cast<double>(rows.size()),
                r.out_model.c_str());
  progress << line;
  if (r.plot) {
    const int rc =
        runPythonScript("plot_loss.py", {r.out_model + ".loss.csv", r.out_model + ".loss.png"});
    if (rc != 0)
      std::cerr << "cosim train: warning: plot_loss.py failed (exit " << rc << "); " << r.out_model
                << ".loss.png not written\n";
  }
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
  net->save(r.out_model);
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
  // Fail on a wrong VO model before reading the dataset.
  std::optional<OrientationNet> vo;
  if (vp) vo = OrientationNet::load(r.vo_model);

  const std::vector<TrajectoryRecord> train =
      splitOf(readDataset(r.data_file), "train", r.data_file);
  checkRecords(train, r.data_file);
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
        labelledTrajectories(train, &vo_replays), vo_only.inputs().options(),
        tracker::nets::HistorySource::kTruth);
    progress << "VP-ChAT: " << train.size() << " train trajectories, " << data.size()
             << " samples (fixes by WLS with VO-ChAT's own-history headings from " << r.vo_model
             << ")\n";
    tracker::nets::PositionNetOptions o;
    o.chansta.history_length = c.history_length;
    o.chansta.num_paths = c.num_paths;
    o.seed = r.seed;
    PositionNet net(o);
    trainRounds(
        r, epochs, train, prior, true, "position error", data, &net,
        [&](PositionNet n) {
          return ChatTracker(OrientationNet::load(r.vo_model), std::move(n), geometryOf(inputs));
        },
        [&](ChatTracker& chat, const std::vector<std::vector<ReplayStep>>& replays) {
          return tracker::nets::positionSamples(labelledTrajectories(train, &replays),
                                                chat.inputs().options(),
                                                tracker::nets::HistorySource::kOwn);
        },
        &rows, progress);
  }
  finishTraining(r, rows, tracker::msSince(t0) / 1000.0, progress);
}

// ---- evaluate ---------------------------------------------------------------------------

void runEvaluateNets(const EvaluateRequest& r, std::ostream& progress) {
  if (r.vo_model.empty()) throw std::invalid_argument("--vo VO_MODEL is required");
  if (r.out_dir.empty()) throw std::invalid_argument("--out DIR is required");
  if (r.split != "test" && r.split != "train" && r.split != "all")
    throw std::invalid_argument("--split is test, train or all, not '" + r.split + "'");
  if (r.threads < 1) throw std::invalid_argument("--threads must be >= 1");
  tracker::nets::setNetThreads(r.threads);
  std::optional<OrientationNet> vo = OrientationNet::load(r.vo_model);
  std::optional<PositionNet> vp;
  if (!r.vp_model.empty()) vp = PositionNet::load(r.vp_model);
  const std::vector<TrajectoryRecord> records =
      splitOf(readDataset(r.data_file), r.split, r.data_file);
  checkRecords(records, r.data_file);
  const ChatInputsOptions inputs = inputsFor(records.front());
  ChatTracker chat(std::move(vo), std::move(vp), geometryOf(inputs));
  if (chat.numPaths() != inputs.num_paths)
    throw std::runtime_error("the models take N_est = " + std::to_string(chat.numPaths()) +
                             ", the dataset has " + std::to_string(inputs.num_paths));
  const double prior = r.prior_heading_deg * kDeg;

  RunDirectory out(r.out_dir);
  std::ofstream csv(out.file("steps.csv"));
  csv << "trajectory,step,time_s,true_x_m,true_y_m,true_heading_deg,selected_array,"
         "vochat_valid,vochat_heading_deg,orientation_error_deg,prior_orientation_error_deg,"
         "ekf_orientation_error_deg,wls_vochat_err_m,"
         "wls_true_err_m,wls_none_err_m,ekf_err_m,vpchat_err_m,vpchat_or_ekf_err_m,ukf_err_m,nets_"
         "ms,wls_position_dop\n";
  csv << std::setprecision(9);
  std::vector<double> orient, orient_prior, orient_ekf, wls_vo, wls_true, wls_none, ekf, vpc,
      vpc_ekf, ukf, nets_ms;
  int steps = 0;
  const auto err = [](bool ok, const Eigen::Vector2d& est, const Eigen::Vector2d& truth) {
    return ok ? (est - truth).norm() : std::numeric_limits<double>::quiet_NaN();
  };
  const auto cell = [](double v) {
    std::ostringstream os;
    if (std::isfinite(v)) os << std::setprecision(9) << v;
    return os.str();
  };
  for (const TrajectoryRecord& rec : records) {
    const std::vector<ReplayStep> replay = replayTrajectory(rec, chat, prior);
    // Evaluation-only references (truth is read here, by the harness, never by the tracker).
    const tracker::LocalizationGeometry geometry = geometryOfRecord(rec);
    tracker::SingleShotLocalizer with_true(geometry), with_none(geometry);
    for (std::size_t i = 0; i < rec.steps.size(); ++i) {
      const TrajectoryStep& s = rec.steps[i];
      const ReplayStep& p = replay[i];
      const std::vector<tracker::LocalizationPath> paths =
          tracker::nets::localizationPathsFromStep(chatStepFromRecord(s));
      const tracker::WlsFix ft =
          with_true
              .step(s.time_s, paths,
                    tracker::OrientationInput::trueOrientationForEvaluation(s.true_heading_rad))
              .fix;
      const tracker::WlsFix fn =
          with_none.step(s.time_s, paths, tracker::OrientationInput::none(prior)).fix;
      const double e_or = p.vochat_valid
                              ? std::abs(wrapPi(p.vochat_heading_rad - s.true_heading_rad)) / kDeg
                              : std::numeric_limits<double>::quiet_NaN();
      // Baselines on the same steps as VO-ChAT: the road direction, the EKF's heading.
      const double e_prior = p.vochat_valid ? std::abs(wrapPi(prior - s.true_heading_rad)) / kDeg
                                            : std::numeric_limits<double>::quiet_NaN();
      const double e_ekf_heading =
          p.vochat_valid && p.ekf_valid
              ? std::abs(wrapPi(p.ekf_heading_rad - s.true_heading_rad)) / kDeg
              : std::numeric_limits<double>::quiet_NaN();
      const double e_wls = err(p.wls_ok, p.wls_m, s.true_xy_m);
      const double e_true = err(ft.ok(), ft.position_m, s.true_xy_m);
      const double e_none = err(fn.ok(), fn.position_m, s.true_xy_m);
      const double e_ekf = err(p.ekf_valid, p.ekf_m, s.true_xy_m);
      const double e_vp = err(p.vpchat_valid, p.vpchat_m, s.true_xy_m);
      // What the loop outputs: VP-ChAT where it ran, the EKF elsewhere.
      const double e_vp_ekf = p.vpchat_valid ? e_vp : e_ekf;
      const double e_ukf = err(s.ukf.valid, s.ukf.xy_m, s.true_xy_m);
      const auto keep = [](std::vector<double>* v, double x) {
        if (std::isfinite(x)) v->push_back(x);
      };
      keep(&orient, e_or);
      keep(&orient_prior, e_prior);
      keep(&orient_ekf, e_ekf_heading);
      keep(&wls_vo, e_wls);
      keep(&wls_true, e_true);
      keep(&wls_none, e_none);
      keep(&ekf, e_ekf);
      keep(&vpc, e_vp);
      keep(&vpc_ekf, e_vp_ekf);
      keep(&ukf, e_ukf);
      nets_ms.push_back(p.nets_ms);
      ++steps;
      csv << rec.index << ',' << s.step << ',' << s.time_s << ',' << s.true_xy_m.x() << ','
          << s.true_xy_m.y() << ',' << s.true_heading_rad / kDeg << ',' << s.selected_array << ','
          << (p.vochat_valid ? 1 : 0) << ','
          << cell(p.vochat_valid ? p.vochat_heading_rad / kDeg : NAN) << ',' << cell(e_or) << ','
          << cell(e_prior) << ',' << cell(e_ekf_heading) << ',' << cell(e_wls) << ','
          << cell(e_true) << ',' << cell(e_none) << ',' << cell(e_ekf) << ',' << cell(e_vp) << ','
          << cell(e_vp_ekf) << ',' << cell(e_ukf) << ',' << cell(p.nets_ms) << ','
          << cell(p.wls_ok ? p.wls_position_dop : NAN) << '\n';
    }
    progress << "trajectory " << rec.index << ": " << rec.steps.size() << " steps\n";
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + out.file("steps.csv").string());

  nlohmann::ordered_json summary;
  summary["data"] = r.data_file;
  summary["vochat_model"] = r.vo_model;
  summary["vpchat_model"] = r.vp_model;
  summary["split"] = r.split;
  summary["trajectories"] = static_cast<int>(records.size());
  summary["steps"] = steps;
  const auto stat = [&](const std::string& group, const std::string& name,
                        const std::vector<double>& v) {
    if (v.empty()) return;
    nlohmann::ordered_json& j = summary[group][name];
    j = percentileSummary(v);
    j["steps"] = static_cast<int>(v.size());
  };
  stat("orientation_error_deg", "vochat", orient);
  stat("orientation_error_deg", "road_direction_prior", orient_prior);
  stat("orientation_error_deg", "ekf", orient_ekf);
  stat("position_error_m", "wls_vochat", wls_vo);
  stat("position_error_m", "wls_true_orientation", wls_true);
  stat("position_error_m", "wls_no_orientation", wls_none);
  stat("position_error_m", "ekf", ekf);
  stat("position_error_m", "vpchat", vpc);
  stat("position_error_m", "vpchat_else_ekf", vpc_ekf);
  stat("position_error_m", "ukf_dataset_run", ukf);
  stat("timing_ms_per_step", "nets", nets_ms);
  writeFileAtomically(out.file("summary.json"), summaryFileText(summary) + "\n");
  out.commit();

  const auto line = [&](const char* name, const std::vector<double>& v) {
    if (v.empty()) return;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-24s %6.3f %6.3f %6.3f  (%zu steps)\n", name,
                  tracker::percentileOfSorted(s, 50), tracker::percentileOfSorted(s, 80),
                  tracker::percentileOfSorted(s, 95), s.size());
    progress << buf;
  };
  progress << "                          p50    p80    p95\n";
  line("orientation VO-ChAT [deg]", orient);
  line("orientation road dir. [deg]", orient_prior);
  line("orientation EKF [deg]", orient_ekf);
  line("WLS, VO-ChAT heading [m]", wls_vo);
  line("WLS, true heading [m]", wls_true);
  line("WLS, no compensation [m]", wls_none);
  line("EKF [m]", ekf);
  line("VP-ChAT [m]", vpc);
  line("VP-ChAT, else EKF [m]", vpc_ekf);
  line("UKF (dataset run) [m]", ukf);
  line("nets per step [ms]", nets_ms);
  progress << "wrote " << r.out_dir << "/steps.csv and summary.json\n";
}

// ---- command line -----------------------------------------------------------------------

int trainMain(int argc, char** argv) {
  TrainRequest r;
  po::options_description desc("cosim train vo|vp");
  desc.add_options()("help,h", "show this help")("data", po::value<std::string>(&r.data_file),
                                                 "dataset of `cosim dataset` (HDF5)")(
      "overwrite", po::bool_switch(&r.overwrite), "replace an existing MODEL")(
      "out", po::value<std::string>(&r.out_model),
      "model file to write (and MODEL.loss.csv, MODEL.loss.png)")(
      "vo", po::value<std::string>(&r.vo_model),
      "vp only: the trained VO-ChAT (its headings compensate the fixes VP-ChAT corrects)")(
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
      "max epochs of each fine-tuning round")("no-plot", "do not write MODEL.loss.png");
  po::options_description hidden;
  hidden.add_options()("kind", po::value<std::string>(&r.kind));
  po::options_description all;
  all.add(desc).add(hidden);
  po::positional_options_description pos;
  pos.add("kind", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim train vo|vp --data FILE.h5 --out MODEL [--vo VO_MODEL] [options]\n\n"
              << desc
              << "\nTrains on the trajectories with split = train; validation by whole "
                 "trajectories inside them.\nSee docs/networks.md.\n";
    return 0;
  }
  po::notify(vm);
  r.plot = vm.count("no-plot") == 0;
  if (r.kind.empty()) throw po::error("the network to train is missing: cosim train vo|vp");
  runTrain(r, std::cout);
  return 0;
}

int evaluateNetsMain(int argc, char** argv) {
  EvaluateRequest r;
  po::options_description desc("cosim evaluate-nets");
  desc.add_options()("help,h", "show this help")("data", po::value<std::string>(&r.data_file),
                                                 "dataset of `cosim dataset` (HDF5)")(
      "vo", po::value<std::string>(&r.vo_model), "VO-ChAT model")(
      "vp", po::value<std::string>(&r.vp_model), "VP-ChAT model (optional)")(
      "out", po::value<std::string>(&r.out_dir), "output directory (steps.csv, summary.json)")(
      "split", po::value<std::string>(&r.split)->default_value("test"),
      "trajectories: test, train or all")(
      "prior-heading-deg", po::value<double>(&r.prior_heading_deg)->default_value(0.0),
      "heading before VO-ChAT's first output (the road direction)")(
      "threads", po::value<int>(&r.threads)->default_value(1), "torch threads");
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim evaluate-nets --data FILE.h5 --vo VO_MODEL [--vp VP_MODEL] --out "
                 "DIR\n\n"
              << desc
              << "\nReplays the trajectories' stored F-MOMP estimates through VO-ChAT -> WLS -> "
                 "VP-ChAT as the loop runs them;\nscripts/plot_nets_eval.py DIR plots the CDFs.\n";
    return 0;
  }
  po::notify(vm);
  runEvaluateNets(r, std::cout);
  return 0;
}

}  // namespace canyon::cosim
