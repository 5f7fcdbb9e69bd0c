#include "cosim/commands/EvaluateNetsCommand.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "cosim/commands/NetsDataset.h"
#include "cosim/config/PlausibleRegion.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/Provenance.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/SummaryFile.h"
#include "tracker/common/Statistics.h"
#include "tracker/localization/WlsLocalizer.h"
#include "tracker/nets/ChatTracker.h"

namespace canyon::cosim {
namespace po = boost::program_options;
using tracker::nets::ChatInputsOptions;
using tracker::nets::ChatTracker;
using tracker::nets::OrientationNet;
using tracker::nets::PositionNet;

namespace {
constexpr double kDeg = kPi / 180.0;
}  // namespace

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

  RunDirectory out(r.out_dir, r.overwrite);
  std::ofstream csv(out.file("steps.csv"));
  csv << "trajectory,step,time_s,true_x_m,true_y_m,true_heading_deg,selected_array,"
         "vochat_valid,vochat_heading_deg,orientation_error_deg,prior_orientation_error_deg,"
         "ekf_orientation_error_deg,wls_vochat_err_m,"
         "wls_true_err_m,wls_none_err_m,ekf_err_m,vpchat_err_m,vpchat_or_ekf_err_m,ukf_err_m,nets_"
         "ms,wls_position_dop,fused_err_m,fused_orientation_error_deg,crlb_position_m,crlb_heading_"
         "deg\n";
  csv << std::setprecision(9);
  std::vector<double> orient, orient_prior, orient_ekf, orient_fused, wls_vo, wls_true, wls_none,
      ekf, vpc, vpc_ekf, ukf, fused, crlb_position, crlb_heading, nets_ms;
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
    tracker::SingleShotOptions reference;
    reference.wls.plausible_region = plausibleRegionOf(configOfRecord(rec));
    tracker::SingleShotLocalizer with_true(geometry, reference), with_none(geometry, reference);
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
      const double e_or =
          p.vochat_valid
              ? std::abs(radio::wrapToPi(p.vochat_heading_rad - s.true_heading_rad)) / kDeg
              : std::numeric_limits<double>::quiet_NaN();
      // Baselines on the same steps as VO-ChAT: the road direction, the EKF's heading.
      const double e_prior = p.vochat_valid
                                 ? std::abs(radio::wrapToPi(prior - s.true_heading_rad)) / kDeg
                                 : std::numeric_limits<double>::quiet_NaN();
      const double e_ekf_heading =
          p.vochat_valid && p.ekf_valid
              ? std::abs(radio::wrapToPi(p.ekf_heading_rad - s.true_heading_rad)) / kDeg
              : std::numeric_limits<double>::quiet_NaN();
      const double e_wls = err(p.wls_ok, p.wls_m, s.true_xy_m);
      const double e_true = err(ft.ok(), ft.position_m, s.true_xy_m);
      const double e_none = err(fn.ok(), fn.position_m, s.true_xy_m);
      const double e_ekf = err(p.ekf_valid, p.ekf_m, s.true_xy_m);
      const double e_vp = err(p.vpchat_valid, p.vpchat_m, s.true_xy_m);
      // What the loop outputs: VP-ChAT where it ran, the EKF elsewhere.
      const double e_vp_ekf = p.vpchat_valid ? e_vp : e_ekf;
      const double e_ukf = err(s.ukf.valid, s.ukf.xy_m, s.true_xy_m);
      const double e_fused = err(p.fused_valid, p.fused_m, s.true_xy_m);
      // The fused pose's heading on every step it gave one (it needs no history).
      const double e_fused_heading =
          p.fused_valid ? std::abs(radio::wrapToPi(p.fused_heading_rad - s.true_heading_rad)) / kDeg
                        : std::numeric_limits<double>::quiet_NaN();
      // The step's Cramer-Rao bound the dataset run recorded (metrics.crlb), truth side.
      const bool bounded = s.crlb.computed && s.crlb.pose.valid;
      const double b_position =
          bounded ? s.crlb.pose.position_m : std::numeric_limits<double>::quiet_NaN();
      const double b_heading =
          bounded ? s.crlb.pose.heading_rad / kDeg : std::numeric_limits<double>::quiet_NaN();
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
      keep(&fused, e_fused);
      keep(&orient_fused, e_fused_heading);
      keep(&crlb_position, b_position);
      keep(&crlb_heading, b_heading);
      nets_ms.push_back(p.nets_ms);
      ++steps;
      csv << rec.index << ',' << s.step << ',' << s.time_s << ',' << s.true_xy_m.x() << ','
          << s.true_xy_m.y() << ',' << s.true_heading_rad / kDeg << ',' << s.selected_array << ','
          << (p.vochat_valid ? 1 : 0) << ','
          << cell(p.vochat_valid ? p.vochat_heading_rad / kDeg : NAN) << ',' << cell(e_or) << ','
          << cell(e_prior) << ',' << cell(e_ekf_heading) << ',' << cell(e_wls) << ','
          << cell(e_true) << ',' << cell(e_none) << ',' << cell(e_ekf) << ',' << cell(e_vp) << ','
          << cell(e_vp_ekf) << ',' << cell(e_ukf) << ',' << cell(p.nets_ms) << ','
          << cell(p.wls_ok ? p.wls_position_dop : NAN) << ',' << cell(e_fused) << ','
          << cell(e_fused_heading) << ',' << cell(b_position) << ',' << cell(b_heading) << '\n';
    }
    progress << "trajectory " << rec.index << ": " << rec.steps.size() << " steps\n";
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + out.file("steps.csv").string());

  nlohmann::ordered_json summary;
  summary["provenance"] = provenanceJson();
  summary["data"] = r.data_file;
  summary["vochat_model"] = r.vo_model;
  summary["vpchat_model"] = r.vp_model;
  // The builds that trained the models ("" for a model saved before models carried it).
  summary["vochat_model_provenance"] = tracker::nets::readModelProvenance(r.vo_model);
  if (!r.vp_model.empty())
    summary["vpchat_model_provenance"] = tracker::nets::readModelProvenance(r.vp_model);
  if (chat.hasPositionNet()) summary["vpchat_fix"] = tracker::nets::toString(chat.positionFix());
  summary["split"] = r.split;
  summary["trajectories"] = static_cast<int>(records.size());
  summary["steps"] = steps;
  const auto stat = [&](const std::string& group, const std::string& name,
                        const std::vector<double>& v) {
    if (v.empty()) return;
    nlohmann::ordered_json& j = summary[group][name];
    j = percentileSummary(v);
    j["steps"] = static_cast<int>(v.size());
    j["availability"] = steps > 0 ? static_cast<double>(v.size()) / steps : 0.0;
  };
  stat("orientation_error_deg", "vochat", orient);
  stat("orientation_error_deg", "road_direction_prior", orient_prior);
  stat("orientation_error_deg", "ekf", orient_ekf);
  stat("orientation_error_deg", "fused", orient_fused);
  stat("position_error_m", "wls_vochat", wls_vo);
  stat("position_error_m", "wls_true_orientation", wls_true);
  stat("position_error_m", "wls_no_orientation", wls_none);
  stat("position_error_m", "ekf", ekf);
  stat("position_error_m", "vpchat", vpc);
  stat("position_error_m", "vpchat_else_ekf", vpc_ekf);
  stat("position_error_m", "ukf_dataset_run", ukf);
  stat("position_error_m", "fused", fused);
  stat("crlb", "position_m", crlb_position);
  stat("crlb", "heading_deg", crlb_heading);
  stat("timing_ms_per_step", "nets", nets_ms);
  writeFileAtomically(out.file("summary.json"), summaryFileText(summary) + "\n");
  out.commit();

  const auto line = [&](const char* name, const std::vector<double>& v) {
    if (v.empty()) return;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-24s %6.3f %6.3f %6.3f  (%zu steps, %.1f %%)\n", name,
                  tracker::percentileOfSorted(s, 50), tracker::percentileOfSorted(s, 80),
                  tracker::percentileOfSorted(s, 95), s.size(),
                  steps > 0 ? 100.0 * static_cast<double>(s.size()) / steps : 0.0);
    progress << buf;
  };
  progress << "                          p50    p80    p95\n";
  line("orientation VO-ChAT [deg]", orient);
  line("orientation road dir. [deg]", orient_prior);
  line("orientation EKF [deg]", orient_ekf);
  line("orientation fused [deg]", orient_fused);
  line("WLS, VO-ChAT heading [m]", wls_vo);
  line("WLS, true heading [m]", wls_true);
  line("WLS, no compensation [m]", wls_none);
  line("EKF [m]", ekf);
  line("VP-ChAT [m]", vpc);
  line("VP-ChAT, else EKF [m]", vpc_ekf);
  line("UKF (dataset run) [m]", ukf);
  line("fused pose [m]", fused);
  line("CRLB position [m]", crlb_position);
  line("CRLB heading [deg]", crlb_heading);
  line("nets per step [ms]", nets_ms);
  progress << "wrote " << r.out_dir << "/steps.csv and summary.json\n";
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
      "threads", po::value<int>(&r.threads)->default_value(1), "torch threads")(
      "overwrite", po::bool_switch(&r.overwrite), "replace an earlier result in DIR");
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim evaluate-nets --data FILE.h5 --vo VO_MODEL [--vp VP_MODEL] --out "
                 "DIR [--overwrite]\n\n"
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
