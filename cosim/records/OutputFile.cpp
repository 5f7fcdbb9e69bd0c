#include "cosim/records/OutputFile.h"

#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace canyon::cosim {

OutputFile::OutputFile(std::filesystem::path path) : path_(std::move(path)) {
  file_ = std::fopen(path_.c_str(), "w");
  if (!file_) fail("cannot open", errno);
}

OutputFile::~OutputFile() {
  if (file_) std::fclose(file_);
}

void OutputFile::fail(const char* what, int error_number) {
  // EIO when stdio failed without setting errno (glibc always sets it).
  const int e = error_number != 0 ? error_number : EIO;
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  throw WriteError(path_, std::string(what) + ": " + std::strerror(e));
}

void OutputFile::write(std::string_view text) {
  if (!file_) throw std::logic_error(path_.string() + ": write after close");
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) fail("write", errno);
}

void OutputFile::print(const char* format, ...) {
  if (!file_) throw std::logic_error(path_.string() + ": write after close");
  std::va_list args;
  va_start(args, format);
  errno = 0;
  const int n = std::vfprintf(file_, format, args);
  const int e = errno;
  va_end(args);
  if (n < 0 || std::ferror(file_)) fail("write", e);
}

void OutputFile::flush() {
  if (!file_) throw std::logic_error(path_.string() + ": flush after close");
  errno = 0;
  if (std::fflush(file_) != 0 || std::ferror(file_)) fail("write", errno);
}

void OutputFile::close() {
  if (!file_) return;
  flush();
  // A full disk can surface only at fsync on file systems with delayed allocation.
  errno = 0;
  if (::fsync(::fileno(file_)) != 0 && errno != EINVAL && errno != EROFS) fail("fsync", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  errno = 0;
  if (std::fclose(f) != 0)
    throw WriteError(path_,
                     std::string("close failed: ") + std::strerror(errno != 0 ? errno : EIO));
}

void writeFileAtomically(const std::filesystem::path& path, const std::string& text) {
  // This process's own temporary: two writers of one file never write into the same one.
  const std::filesystem::path tmp = temporaryPathOf(path);
  std::error_code ec;
  try {
    OutputFile out(tmp);
    out.write(text);
    out.close();
  } catch (const WriteError& e) {
    std::filesystem::remove(tmp, ec);
    throw WriteError(path, e.reason());
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw WriteError(path, "cannot rename " + tmp.filename().string() + ": " + ec.message());
  }
}

std::filesystem::path temporaryPathOf(const std::filesystem::path& path) {
  std::string name = path.string();
  name.append(".tmp-").append(std::to_string(::getpid()));
  return name;
}

WriteError::WriteError(const std::filesystem::path& path, std::string reason)
    : std::runtime_error(path.string() + ": cannot write: " + reason), reason_(std::move(reason)) {}

}  // namespace canyon::cosim
