#include "channel/sources/AuthorsRaytraceSource.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "channel/sources/MatFile.h"

namespace canyon::channel {
namespace {

constexpr int kColumns = 7;  // phase, delay, power, AoA az, AoA el, AoD az, AoD el
constexpr const char* kBlockSeparator = "<ue>";

[[noreturn]] void failAt(const std::string& file, int line, const std::string& what) {
  std::ostringstream os;
  os << file << ":" << line << ": " << what;
  throw std::runtime_error(os.str());
}

[[noreturn]] void failFile(const std::string& file, const std::string& what) {
  throw std::runtime_error(file + ": " + what);
}

std::string stripCarriageReturn(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

bool isBlank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

/// Whitespace-separated finite numbers of one line; exactly `expected` of them.
std::vector<double> parseNumbers(const std::string& file, int line_number, const std::string& line,
                                 int expected) {
  std::istringstream tokens(line);
  std::vector<double> values;
  std::string token;
  while (tokens >> token) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      failAt(file, line_number, "'" + token + "' is not a finite number");
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != expected) {
    failAt(file, line_number,
           "expected " + std::to_string(expected) + " columns, found " +
               std::to_string(values.size()));
  }
  return values;
}

/// `x y z` rows after one header line.
std::vector<Eigen::Vector3d> readPositions(const std::string& file) {
  std::ifstream in(file);
  if (!in) failFile(file, "cannot open file");
  std::vector<Eigen::Vector3d> positions;
  std::string line;
  int line_number = 0;
  bool header = true;
  while (std::getline(in, line)) {
    ++line_number;
    line = stripCarriageReturn(line);
    if (header) {  // "AP positions (x y z)" / "UE positions (x y z)"
      header = false;
      continue;
    }
    if (isBlank(line)) continue;
    const std::vector<double> v = parseNumbers(file, line_number, line, 3);
    positions.emplace_back(v[0], v[1], v[2]);
  }
  if (header) failFile(file, "empty file (expected a header line and x y z rows)");
  if (positions.empty()) failAt(file, line_number, "no position rows after the header");
  return positions;
}

struct ExportedPath {
  double phase_deg, delay_s, power_dbm, aoa_az_deg, aoa_el_deg, aod_az_deg, aod_el_deg;
};

/// Blocks of 12 paths separated by `<ue>` lines.
std::vector<std::vector<ExportedPath>> readBlocks(const std::string& file) {
  std::ifstream in(file);
  if (!in) failFile(file, "cannot open file");
  std::vector<std::vector<ExportedPath>> blocks(1);
  std::string line;
  int line_number = 0;
  auto closeBlock = [&](int at_line) {
    const std::size_t n = blocks.back().size();
    if (n != AuthorsRaytraceSource::kPathsPerBlock) {
      failAt(file, at_line,
             "block " + std::to_string(blocks.size() - 1) + " ends with " + std::to_string(n) +
                 " paths, expected " + std::to_string(AuthorsRaytraceSource::kPathsPerBlock));
    }
  };
  while (std::getline(in, line)) {
    ++line_number;
    line = stripCarriageReturn(line);
    if (isBlank(line)) continue;
    if (line.find_first_not_of(" \t") != std::string::npos &&
        line.substr(line.find_first_not_of(" \t"), 4) == kBlockSeparator) {
      closeBlock(line_number);
      blocks.emplace_back();
      continue;
    }
    const std::vector<double> v = parseNumbers(file, line_number, line, kColumns);
    if (blocks.back().size() == AuthorsRaytraceSource::kPathsPerBlock) {
      failAt(file, line_number,
             "block " + std::to_string(blocks.size() - 1) + " has more than " +
                 std::to_string(AuthorsRaytraceSource::kPathsPerBlock) + " paths");
    }
    if (!(v[1] > 0.0)) failAt(file, line_number, "delay must be > 0 s");
    blocks.back().push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6]});
  }
  closeBlock(line_number + 1);
  return blocks;
}

}  // namespace

AuthorsRaytraceSource::AuthorsRaytraceSource(const std::string& directory,
                                             const AuthorsRaytraceOptions& options) {
  const std::string ap_file = directory + "/AP_pos.txt";
  const std::string ue_file = directory + "/UE_pos.txt";
  const std::string info_file = directory + "/Info_selected.txt";
  const std::string ori_file = directory + "/orisPerShot.mat";
  const std::string inters_file = directory + "/Num_inters.mat";
  if (!std::isfinite(options.export_tx_power_dbm))
    throw std::runtime_error("AuthorsRaytraceOptions::export_tx_power_dbm must be finite");

  const std::vector<Eigen::Vector3d> ap = readPositions(ap_file);
  if (ap.size() != 1)
    failFile(ap_file, "expected one BS position, found " + std::to_string(ap.size()));
  bs_position_ = ap.front();

  const std::vector<Eigen::Vector3d> ue = readPositions(ue_file);
  if (ue.size() % radio::kNumEgoArrays != 0) {
    failFile(ue_file, std::to_string(ue.size()) + " position rows is not a multiple of " +
                          std::to_string(radio::kNumEgoArrays) + " arrays");
  }
  const int num_blocks = static_cast<int>(ue.size());
  const int num_snapshots = num_blocks / radio::kNumEgoArrays;

  const std::vector<std::vector<ExportedPath>> blocks = readBlocks(info_file);
  if (static_cast<int>(blocks.size()) != num_blocks) {
    failFile(info_file, std::to_string(blocks.size()) + " blocks, but " + ue_file + " has " +
                            std::to_string(num_blocks) + " positions (4 per snapshot)");
  }

  const MatFile ori_mat = MatFile::read(ori_file);
  const MatVariable& ori = ori_mat.get("ori");
  if (ori.numel() != num_snapshots) {
    failFile(ori_file, "variable 'ori' has " + std::to_string(ori.numel()) + " values, but " +
                           ue_file + " has " + std::to_string(num_snapshots) + " snapshots");
  }
  const MatFile inters_mat = MatFile::read(inters_file);
  const MatVariable& inters = inters_mat.get("Num_inters");
  if (inters.dims.size() != 2 || inters.rows() != num_blocks || inters.cols() != kPathsPerBlock) {
    failFile(inters_file, "variable 'Num_inters' is " + std::to_string(inters.rows()) + " x " +
                              std::to_string(inters.cols()) + ", expected " +
                              std::to_string(num_blocks) + " x " + std::to_string(kPathsPerBlock) +
                              " (blocks of " + ue_file + ")");
  }

  const double export_tx_power_w = std::pow(10.0, (options.export_tx_power_dbm - 30.0) / 10.0);
  headings_rad_.assign(ori.real.begin(), ori.real.end());
  array_positions_.resize(num_snapshots);
  paths_.resize(num_snapshots);
  for (int b = 0; b < num_blocks; ++b) {
    const int k = b / radio::kNumEgoArrays;
    const int a = b % radio::kNumEgoArrays;
    array_positions_[k][a] = ue[b];
    std::vector<Path>& out = paths_[k][a];
    out.resize(kPathsPerBlock);
    for (int i = 0; i < kPathsPerBlock; ++i) {
      const ExportedPath& e = blocks[b][i];
      Path& p = out[i];
      const double power_w = std::pow(10.0, (e.power_dbm - 30.0) / 10.0);
      p.gain = std::polar(std::sqrt(power_w / export_tx_power_w), degToRad(e.phase_deg));
      p.delay_s = e.delay_s;
      p.aoa_az_rad = radio::wrapToPi(degToRad(e.aoa_az_deg));
      p.aoa_el_rad = degToRad(e.aoa_el_deg);
      p.aod_az_rad = radio::wrapToPi(degToRad(e.aod_az_deg));
      p.aod_el_rad = degToRad(e.aod_el_deg);
      const double order = inters.at(b, i);
      if (!(order >= 0.0 && order == std::floor(order)))
        failFile(inters_file, "Num_inters(" + std::to_string(b + 1) + ", " + std::to_string(i + 1) +
                                  ") is not a non-negative integer");
      p.order = static_cast<int>(order);
    }
  }
}

EgoPose AuthorsRaytraceSource::egoPose(int k) const {
  EgoPose pose;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& p : array_positions_[k]) sum += p.head<2>();
  pose.center_world_m = sum / static_cast<double>(radio::kNumEgoArrays);
  pose.heading_rad = headings_rad_[k];
  return pose;
}

void AuthorsRaytraceSource::paths(const TrafficSnapshot& snapshot, PathSet* out) {
  if (snapshot.step < 0 || snapshot.step >= numSnapshots()) {
    for (std::vector<Path>& v : *out) v.clear();
    return;
  }
  *out = paths_[snapshot.step];
}

}  // namespace canyon::channel
