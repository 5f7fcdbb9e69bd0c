#pragma once

#include <filesystem>
#include <string>

#include "cosim/records/OutputCommit.h"
#include "cosim/records/OutputFile.h"

// An output directory written atomically: files go into a staging directory beside the target,
// which becomes the target in one no-replace rename on commit() (commitOutput). A run that
// fails, is interrupted or is killed leaves no half-written result under the target name; an
// interrupted one removes its staging directory, and the staging directories of killed writers
// are removed by the next writer of the same target.
//
// Nothing a user made is replaced: every committed directory carries the marker file
// `.cosim-run` (the list of its files and their sizes, written last), and an existing target is
// only replaced when it carries the marker and the caller asked to overwrite it; at commit the
// target must still be that directory with its marker (or empty, or absent). A result another
// process committed meanwhile stays: this one is kept as `<target>.conflict-<pid>` and commit()
// throws OutputConflict. An empty directory may be the target.
namespace canyon::cosim {

/// The marker file of a directory cosim committed.
inline constexpr const char* kRunMarkerFile = ".cosim-run";

class RunDirectory {
 public:
  /// Checks the target (throws ConfigError naming it when it exists and may not be replaced),
  /// removes stale staging directories of dead writers of the same target and creates this
  /// writer's. `overwrite`: a previous cosim result at the target may be replaced.
  explicit RunDirectory(std::filesystem::path target, bool overwrite = false);
  /// Removes the staging directory unless committed.
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// Path of `name` inside the staging directory.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  const std::filesystem::path& target() const { return target_; }
  /// Writes the marker and moves the staging directory to the target (replacing the previous
  /// result seen at construction, which is kept until the new one is in place). Throws
  /// OutputConflict when another result is there (this one is kept under the name it gives),
  /// std::runtime_error naming the target on other failures.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  OutputSnapshot before_;  ///< what was at the target when this writer started
  bool overwrite_ = false;
  bool committed_ = false;
};

/// Whether `dir` is a directory cosim committed and every file its marker lists is there with
/// its size (a result folder a user or a crash left incomplete is not).
bool isCompleteRunDirectory(const std::filesystem::path& dir);

/// Removes `<parent>/.<name>.partial-<pid>` (and `<that>.old`) staging directories of `result`
/// whose process has exited; returns how many were removed.
int removeStaleStaging(const std::filesystem::path& result);

}  // namespace canyon::cosim
