#include "adapters/ns3/LinkOutput.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace canyon::ns3adapter {

namespace {

constexpr double kBoltzmann_J_per_K = 1.380649e-23;

double db(double x) {
  return 10.0 * std::log10(x);
}
const char* name(Direction d) {
  return d == Direction::kDownlink ? "downlink" : "uplink";
}
const char* name(BeamChoice b) {
  return b == BeamChoice::kTracker ? "tracker" : "genie";
}

void writeChecked(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (f) f.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (f) f.close();
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
}

}  // namespace

LinkOutput::LinkOutput(const LinkGeometry& geometry, const LinkSceneOptions& options)
    : geometry_(geometry), options_(options) {
  noise_psd_w_per_hz_ = kBoltzmann_J_per_K * geometry.noise_temperature_k *
                        std::pow(10.0, 0.1 * geometry.noise_figure_db);
  tx_psd_w_per_hz_ = std::pow(10.0, 0.1 * (geometry.tx_power_dbm - 30.0)) /
                     (options.num_resource_blocks * options.resource_block_hz);
}

void LinkOutput::addStep(const LinkStep& step) {
  steps_[step.step] = step;
}

void LinkOutput::addProbe(const ProbeResult& p) {
  Row r;
  r.probe = p;
  const auto it = steps_.find(p.step);
  if (it == steps_.end()) {
    ++unmatched_;
    return;
  }
  const CarArrayStep& a = it->second.arrays[p.array];
  r.time_s = it->second.time_s;
  r.cosim_gain = p.beams == BeamChoice::kTracker ? a.cosim_gain_tracker : a.cosim_gain_genie;
  if (!(r.cosim_gain > 0.0) || !(p.gain_at_carrier > 0.0)) {
    ++unmatched_;
  } else {
    max_abs_diff_db_ =
        std::max(max_abs_diff_db_, std::abs(db(p.gain_at_carrier) - db(r.cosim_gain)));
  }
  double mean_snr = 0.0;
  for (double g : p.gain_per_rb) {
    const double snr = tx_psd_w_per_hz_ * g / noise_psd_w_per_hz_;
    mean_snr += snr / p.gain_per_rb.size();
    r.shannon_bps += options_.resource_block_hz * std::log2(1.0 + snr);
  }
  r.snr_wideband_db = db(mean_snr);
  rows_.push_back(std::move(r));
}

std::pair<double, double> LinkOutput::meanShannonBoundBps() const {
  std::map<int, std::pair<double, double>> best;  // step -> (tracker, genie)
  for (const Row& r : rows_) {
    if (r.probe.direction != Direction::kDownlink) continue;
    auto& b = best[r.probe.step];
    double& v = r.probe.beams == BeamChoice::kTracker ? b.first : b.second;
    v = std::max(v, r.shannon_bps);
  }
  double t = 0.0, g = 0.0;
  for (const auto& [step, b] : best) {
    t += b.first / best.size();
    g += b.second / best.size();
  }
  return {t, g};
}

void LinkOutput::write(const std::string& dir) const {
  std::ostringstream link, rb;
  link.precision(10);
  rb.precision(6);
  link << "step,time_s,ns3_time_s,array,direction,beams,ns3_gain_fc_db,cosim_gain_fc_db,"
          "difference_db,snr_wideband_db,shannon_bound_bps\n";
  rb << "step,time_s,array,beams";
  for (int i = 0; i < options_.num_resource_blocks; ++i) rb << ",snr_rb" << i << "_db";
  rb << "\n";
  for (const Row& r : rows_) {
    const ProbeResult& p = r.probe;
    link << p.step << ',' << r.time_s << ',' << p.time_s << ',' << p.array << ','
         << name(p.direction) << ',' << name(p.beams) << ',' << db(p.gain_at_carrier) << ','
         << db(r.cosim_gain) << ',' << db(p.gain_at_carrier) - db(r.cosim_gain) << ','
         << r.snr_wideband_db << ',' << r.shannon_bps << '\n';
    if (p.direction != Direction::kDownlink) continue;
    rb << p.step << ',' << r.time_s << ',' << p.array << ',' << name(p.beams);
    for (double g : p.gain_per_rb) rb << ',' << db(tx_psd_w_per_hz_ * g / noise_psd_w_per_hz_);
    rb << '\n';
  }
  writeChecked(dir + "/ns3_link.csv", link.str());
  writeChecked(dir + "/ns3_snr_rb.csv", rb.str());
}

}  // namespace canyon::ns3adapter
