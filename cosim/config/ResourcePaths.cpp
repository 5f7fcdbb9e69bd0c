#include "cosim/config/ResourcePaths.h"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "cosim/jobs/Subprocess.h"

namespace canyon::cosim {
namespace fs = std::filesystem;

fs::path executablePath() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw std::runtime_error("/proc/self/exe: cannot find the cosim executable: " + ec.message());
  return p;
}

fs::path resourceRoot() {
  // The Python module runs inside python3: its package names the share directory.
  if (const char* share = std::getenv("CANYON_COSIM_SHARE"); share && *share) return share;
  try {
    const fs::path installed =
        executablePath().parent_path().parent_path() / "share" / "canyon-cosim";
    std::error_code ec;
    if (fs::is_directory(installed / "scenarios", ec)) return installed;
  } catch (const std::runtime_error&) {
    // No /proc: the source tree it was built from.
  }
  return CANYON_SOURCE_DIR;
}

fs::path scriptPath(const std::string& name) {
  return resourceRoot() / "scripts" / name;
}

fs::path defaultScenarioIni() {
  return resourceRoot() / "scenarios" / "urban_canyon" / "default.ini";
}

std::string pythonInterpreter() {
  if (const char* p = std::getenv("CANYON_PYTHON"); p && *p) return p;
  return CANYON_PYTHON;
}

std::string checkPython(const std::string& python) {
  int status = 1;
  try {
    status =
        runProcess(ProcessSpec::logged({python, "-c", "import matplotlib, h5py"}, "/dev/null"));
  } catch (const std::runtime_error&) {
  }
  if (status == 0) return "";
  return "the Python interpreter '" + python +
         "' cannot import matplotlib and h5py (Debian: apt-get install python3-matplotlib "
         "python3-h5py); set CANYON_PYTHON to one that can";
}

}  // namespace canyon::cosim
