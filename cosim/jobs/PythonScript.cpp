#include "cosim/jobs/PythonScript.h"

#include <stdexcept>

#include "cosim/config/ResourcePaths.h"
#include "cosim/jobs/Subprocess.h"

namespace canyon::cosim {

int runPythonScript(const std::string& name, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {pythonInterpreter(), scriptPath(name).string()};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    return runProcess(ProcessSpec(argv));
  } catch (const std::runtime_error&) {
    return 127;
  }
}

}  // namespace canyon::cosim
