#pragma once

#include <sys/types.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

// The commit of an output (a run directory, a dataset file, a model) that never replaces what it
// was not asked to replace. A command notes what was at its output path when it started
// (OutputSnapshot); at the end it moves its staged result there with a rename that refuses an
// existing target (renameat2 RENAME_NOREPLACE). It replaces only the very object it saw at the
// start, and only when asked (--overwrite): that object is first renamed aside (no-replace as
// well), the new result renamed in, then the old one removed. Another process's result that
// appeared meanwhile is never touched: this command's result is kept under
// `<target>.conflict-<pid>` instead and OutputConflict says where.
namespace canyon::cosim {

/// What was at an output path when the command started.
struct OutputSnapshot {
  bool existed = false;
  bool empty_directory = false;  ///< an empty directory may always become the result
  dev_t device = 0;
  ino_t inode = 0;

  /// lstat of `path` (a missing path is !existed).
  static OutputSnapshot of(const std::filesystem::path& path);
  bool sameObjectAs(const OutputSnapshot& other) const {
    return existed && other.existed && device == other.device && inode == other.inode;
  }
};

/// The commit found another result at the target; this command's result was kept elsewhere.
class OutputConflict : public std::runtime_error {
 public:
  OutputConflict(std::filesystem::path target, std::filesystem::path kept);
  const std::filesystem::path& target() const { return target_; }
  /// Where this command's result is (empty when it could not be moved: then still staged).
  const std::filesystem::path& kept() const { return kept_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path kept_;
};

/// Exit status of a command whose result is kept under another name (OutputConflict).
inline constexpr int kExitOutputConflict = 4;

/// Renames `from` to `to` unless `to` exists (then false with ec = EEXIST; also for a
/// non-empty directory at `to`). renameat2(RENAME_NOREPLACE); on a file system without it
/// (EINVAL: NFS, some FUSE), a file is hard-linked then unlinked and a directory renamed with
/// rename(2), which replaces at most an empty directory.
bool renameNoReplace(const std::filesystem::path& from, const std::filesystem::path& to,
                     std::error_code& ec);

/// Moves `staged` (a file or a directory in the target's parent) to `target`. Replaces
/// `before` only when `replace` and `target` is still that object; an empty directory at the
/// target is replaced. When anything else is at the target, `staged` goes to
/// `<target>.conflict-<pid>[-N]` and OutputConflict is thrown. Other failures throw
/// std::runtime_error naming the target; `staged` is then left where it is.
void commitOutput(const std::filesystem::path& staged, const std::filesystem::path& target,
                  const OutputSnapshot& before, bool replace);

/// A name for staged output of `target` in its parent: `.<name>.partial-<pid>`.
std::filesystem::path stagingPathOf(const std::filesystem::path& target);

}  // namespace canyon::cosim
