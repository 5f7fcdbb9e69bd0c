#pragma once

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

// A text file whose every write is checked. stdio reports a full disk, a short write or an I/O
// error only through return values and errno; this class throws the first failure at once as a
// WriteError naming the file and the system's reason, so a record that lost lines is never
// reported as written.
namespace canyon::cosim {

/// A failed write: what() is "<file>: cannot write: <reason>", reason() the part after it.
class WriteError : public std::runtime_error {
 public:
  WriteError(const std::filesystem::path& path, std::string reason);
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

class OutputFile {
 public:
  /// Opens `path` for writing (truncated). Throws std::runtime_error naming it on failure.
  explicit OutputFile(std::filesystem::path path);
  /// Closes without reporting: an unfinished file belongs to an output that is not committed.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view text);
  /// printf-style; throws on a failure (including one of an earlier write).
  void print(const char* format, ...) __attribute__((format(printf, 2, 3)));
  /// Pushes buffered text to the system; throws on a failure so far.
  void flush();
  /// Flushes, syncs to the disk and closes; throws on a failure. A second call does nothing.
  void close();

  const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(const char* what, int error_number);

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
};

/// Writes `text` to `path` through a temporary file (temporaryPathOf), fsync and a rename
/// (which replaces `path`: for files of the command's own staging or its own bookkeeping);
/// throws naming `path` and the system's reason on any failure, leaving neither the file nor
/// the temporary.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

/// `<path>.tmp-<pid>`: this process's temporary for `path`.
std::filesystem::path temporaryPathOf(const std::filesystem::path& path);

}  // namespace canyon::cosim
