#include "cosim/records/OutputCommit.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace canyon::cosim {
namespace fs = std::filesystem;

namespace {

std::string withPid(const fs::path& target, const char* tag) {
  // Appending piecewise sidesteps a GCC 12 -Wrestrict false positive on operator+.
  std::string name = target.string();
  name.append(tag).append(std::to_string(::getpid()));
  return name;
}

bool isEmptyDirectory(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(dir, ec)) &&
         fs::directory_iterator(dir, ec) == fs::directory_iterator() && !ec;
}

/// Moves `staged` to a new `<target>.conflict-<pid>[-N]`; empty when that fails.
fs::path keepAside(const fs::path& staged, const fs::path& target) {
  const std::string base = withPid(target, ".conflict-");
  for (int n = 1; n <= 100; ++n) {
    const fs::path kept = n == 1 ? fs::path(base) : fs::path(base + "-" + std::to_string(n));
    std::error_code ec;
    if (renameNoReplace(staged, kept, ec)) return kept;
    if (ec != std::errc::file_exists) return {};
  }
  return {};
}

std::string conflictMessage(const fs::path& target, const fs::path& kept) {
  std::string m = target.string() +
                  ": another process committed its result there while this one ran; nothing "
                  "was replaced";
  if (!kept.empty()) return m + "; this result is kept in " + kept.string();
  return m + "; this result could not be moved and stays in its staging place";
}

}  // namespace

OutputSnapshot OutputSnapshot::of(const fs::path& path) {
  OutputSnapshot s;
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return s;
  s.existed = true;
  s.device = st.st_dev;
  s.inode = st.st_ino;
  s.empty_directory = S_ISDIR(st.st_mode) && isEmptyDirectory(path);
  return s;
}

OutputConflict::OutputConflict(fs::path target, fs::path kept)
    : std::runtime_error(conflictMessage(target, kept)),
      target_(std::move(target)),
      kept_(std::move(kept)) {}

bool renameNoReplace(const fs::path& from, const fs::path& to, std::error_code& ec) {
  ec.clear();
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  int e = errno;
  if (e == EINVAL || e == ENOSYS || e == EOPNOTSUPP) {
    struct stat st {};
    if (::lstat(from.c_str(), &st) != 0) {
      e = errno;
    } else if (S_ISDIR(st.st_mode)) {
      // rename(2) onto a directory succeeds only when that one is empty, and never onto a file.
      struct stat existing {};
      if (::lstat(to.c_str(), &existing) == 0) {
        e = EEXIST;
      } else if (::rename(from.c_str(), to.c_str()) == 0) {
        return true;
      } else {
        e = errno;
      }
    } else if (::link(from.c_str(), to.c_str()) == 0) {
      // link() refuses an existing name; the staged name goes once the result is in place.
      ::unlink(from.c_str());
      return true;
    } else {
      e = errno;
    }
  }
  if (e == ENOTEMPTY) e = EEXIST;  // a non-empty directory is there
  ec = std::error_code(e, std::generic_category());
  return false;
}

fs::path stagingPathOf(const fs::path& target) {
  std::string name(1, '.');
  name.append(target.filename().string()).append(".partial-").append(std::to_string(::getpid()));
  return target.parent_path() / name;
}

void commitOutput(const fs::path& staged, const fs::path& target, const OutputSnapshot& before,
                  bool replace) {
  std::error_code ec;
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(target.string() + ": " + what + ": " + ec.message());
  };
  if (replace && before.existed && !before.empty_directory) {
    const OutputSnapshot now = OutputSnapshot::of(target);
    if (now.existed && !now.sameObjectAs(before))
      throw OutputConflict(target, keepAside(staged, target));
    if (now.existed) {
      // The old result goes aside first and is removed only once the new one is in place.
      const fs::path old =
          withPid(target.parent_path() / ("." + target.filename().string()), ".partial-") + ".old";
      if (fs::exists(fs::symlink_status(old, ec))) fs::remove_all(old, ec);
      if (!renameNoReplace(target, old, ec) && ec != std::errc::no_such_file_or_directory)
        fail("cannot move the earlier result aside");
      if (!ec) {
        if (!OutputSnapshot::of(old).sameObjectAs(before)) {
          // Another process swapped its result in between: give it back.
          std::error_code ignored;
          renameNoReplace(old, target, ignored);
          throw OutputConflict(target, keepAside(staged, target));
        }
        if (!renameNoReplace(staged, target, ec)) {
          const bool conflict = ec == std::errc::file_exists;
          std::error_code ignored;
          if (!conflict) {
            renameNoReplace(old, target, ignored);  // put the earlier result back
            fail("cannot write");
          }
          fs::remove_all(old, ignored);  // replaced on request, by another process meanwhile
          throw OutputConflict(target, keepAside(staged, target));
        }
        fs::remove_all(old, ec);
        return;
      }
    }
  }
  // A new target, or an empty directory (its removal fails once something is inside).
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (renameNoReplace(staged, target, ec)) return;
    if (ec != std::errc::file_exists) fail("cannot write");
    if (!isEmptyDirectory(target) || ::rmdir(target.c_str()) != 0) break;
  }
  throw OutputConflict(target, keepAside(staged, target));
}

}  // namespace canyon::cosim
