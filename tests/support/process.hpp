// Runs the real damprig executable for CLI tests and captures what it prints.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace damprig::testing {

struct ProcessResult {
  int exit_code = -1;
  std::string out;  // standard output
  std::string err;  // standard error
};

// Runs DAMPRIG_EXECUTABLE with the arguments (no shell involved).
ProcessResult run_damprig(const std::vector<std::string>& arguments);

// Runs a program found on PATH (command[0]) with its arguments; a program that cannot be started
// throws std::runtime_error.
ProcessResult run_program(const std::vector<std::string>& command);

// A file name in a per-test-suite folder under the system's temporary directory (created).
std::filesystem::path scratch_path(const std::string& folder, const std::string& name);

// Folder of the bundled sample data.
std::string data_path(const std::string& relative);

}  // namespace damprig::testing
