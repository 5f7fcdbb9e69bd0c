#include "cosim/records/RunDirectory.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <fstream>
#include <system_error>
#include <vector>

#include "cosim/config/ConfigSchema.h"
#include "cosim/records/OutputCommit.h"

namespace canyon::cosim {
namespace fs = std::filesystem;

namespace {

constexpr const char* kMarkerHeader = "canyon-cosim output directory: file size_bytes";

fs::path normalTarget(const fs::path& target) {
  fs::path t = fs::absolute(target).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  return t;
}

/// A process that exists and is not a zombie (a killed writer whose parent died stays a zombie
/// until init reaps it).
bool processAlive(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;  // no /proc: trust kill()
  const std::size_t paren = text.rfind(')');
  return !(paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] == 'Z');
}

bool isEmptyDirectory(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::directory_iterator(dir, ec) == fs::directory_iterator();
}

/// The files and sizes of `dir` (recursively, relative paths), the marker excluded.
std::string markerText(const fs::path& dir) {
  std::vector<std::pair<std::string, std::uintmax_t>> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel == kRunMarkerFile) continue;
    files.emplace_back(rel, e.file_size());
  }
  std::sort(files.begin(), files.end());
  std::string text = std::string(kMarkerHeader) + "\n";
  for (const auto& [name, size] : files) text += name + " " + std::to_string(size) + "\n";
  return text;
}

}  // namespace

RunDirectory::RunDirectory(fs::path target, bool overwrite) {
  if (target.empty()) throw ConfigError("--out: an output directory is required");
  target_ = normalTarget(target);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(target_, ec))) {
    if (!fs::is_directory(target_, ec))
      throw ConfigError("--out " + target_.string() +
                        ": exists and is not a directory; nothing was written");
    if (fs::exists(target_ / kRunMarkerFile, ec)) {
      if (!overwrite)
        throw ConfigError("--out " + target_.string() +
                          ": holds an earlier cosim result; pass --overwrite to replace it, or "
                          "choose another directory");
    } else if (!isEmptyDirectory(target_)) {
      throw ConfigError("--out " + target_.string() + ": exists and was not written by cosim (no " +
                        kRunMarkerFile + "); nothing was touched: choose a new or empty directory");
    }
  }
  overwrite_ = overwrite;
  before_ = OutputSnapshot::of(target_);
  removeStaleStaging(target_);
  staging_ = stagingPathOf(target_);
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec)
    throw std::runtime_error(staging_.string() + ": cannot create directory: " + ec.message());
}

RunDirectory::~RunDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void RunDirectory::commit() {
  writeFileAtomically(staging_ / kRunMarkerFile, markerText(staging_));
  // Replace only the cosim result seen at the start, and only while it still carries the
  // marker; anything else at the target now belongs to someone else.
  std::error_code ec;
  const bool replace = overwrite_ && fs::exists(target_ / kRunMarkerFile, ec);
  try {
    commitOutput(staging_, target_, before_, replace);
  } catch (const OutputConflict&) {
    committed_ = true;  // kept under the conflict name (or left staged): not ours to remove
    throw;
  }
  committed_ = true;
}

bool isCompleteRunDirectory(const fs::path& dir) {
  std::ifstream in(dir / kRunMarkerFile);
  std::string line;
  if (!std::getline(in, line) || line != kMarkerHeader) return false;
  while (std::getline(in, line)) {
    const std::size_t space = line.rfind(' ');
    if (space == std::string::npos) return false;
    std::error_code ec;
    const fs::path file = dir / line.substr(0, space);
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec || std::to_string(size) != line.substr(space + 1)) return false;
  }
  return !in.bad();
}

int removeStaleStaging(const fs::path& result) {
  // `<parent>/.<name>.partial-<pid>` and, during commit(), `<staging>.old`; a live pid is a
  // writer still at work.
  const fs::path target = normalTarget(result);
  const std::string prefix = "." + target.filename().string() + ".partial-";
  std::error_code ec;
  if (!fs::is_directory(target.parent_path(), ec)) return 0;
  int removed = 0;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    std::size_t digits = 0;
    while (digits < rest.size() && std::isdigit(static_cast<unsigned char>(rest[digits]))) ++digits;
    if (digits == 0 || !(digits == rest.size() || rest.substr(digits) == ".old")) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, digits)));
    if (pid != ::getpid() && processAlive(pid)) continue;  // a writer at work: not ours
    if (pid != ::getpid() || rest.substr(digits) == ".old") stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) {
    fs::remove_all(p, ec);
    if (!ec) ++removed;
  }
  return removed;
}

}  // namespace canyon::cosim
