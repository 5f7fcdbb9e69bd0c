#pragma once

#include <string>
#include <vector>

// The project's plotting scripts (scripts/*.py) run with the interpreter ResourcePaths finds.
namespace canyon::cosim {

/// Runs `python scripts/<name> args...` and returns its exit status (127: it could not start).
int runPythonScript(const std::string& name, const std::vector<std::string>& args);

}  // namespace canyon::cosim
