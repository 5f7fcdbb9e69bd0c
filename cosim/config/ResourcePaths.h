#pragma once

#include <filesystem>
#include <string>

// Where the `cosim` executable finds what ships beside it: the scenarios, the plotting scripts,
// the trained models and the authors' data. In an installed tree (PREFIX/bin/cosim) that is
// PREFIX/share/canyon-cosim; in a build tree, the source tree it was built from. Both have the
// same layout: scenarios/, scripts/, results/models/, data/.
namespace canyon::cosim {

/// This process's executable (/proc/self/exe); throws std::runtime_error when it cannot be read.
std::filesystem::path executablePath();
/// The root described above ($CANYON_COSIM_SHARE when set: the Python module's).
std::filesystem::path resourceRoot();
/// resourceRoot()/scripts/`name`.
std::filesystem::path scriptPath(const std::string& name);
/// The default scenario: resourceRoot()/scenarios/urban_canyon/default.ini.
std::filesystem::path defaultScenarioIni();

/// The Python interpreter for plots: $CANYON_PYTHON when set, else the one CMake found at
/// configure time with matplotlib and h5py (CANYON_PYTHON), else /usr/bin/python3.
std::string pythonInterpreter();
/// Empty when `python` can import matplotlib and h5py; else a message saying what is missing
/// and how to choose another interpreter.
std::string checkPython(const std::string& python);

}  // namespace canyon::cosim
