// Helpers shared by the end-to-end tests: reading a whole file, a temporary directory, running a
// shell command and the ugvmav binary.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace test_support {

/// The bytes of a file ("" when it cannot be read).
inline std::string readFile(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

/// The rows of a CSV text, each a list of its comma-separated fields (no quoting; a trailing
/// comma gives an empty last field).
inline std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

/// A fresh directory under /tmp (mkdtemp's six random characters), removed with everything in
/// it when this goes.
struct TemporaryDirectory {
  std::filesystem::path path;
  TemporaryDirectory() {
    char name[] = "/tmp/ugvmav_test_XXXXXX";  // mkdtemp replaces the Xs
    path = mkdtemp(name);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  ~TemporaryDirectory() { std::filesystem::remove_all(path); }
};

/// What a command did: its exit code (-1 when it did not exit normally), stdout and stderr.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs `command` (shell text) with no standard input; captures stdout and stderr.
inline CommandResult runCommand(const std::string& command) {
  TemporaryDirectory directory;
  const std::string full = "{ " + command + "; } >'" + (directory.path / "out").string() + "' 2>'" +
                           (directory.path / "err").string() + "' </dev/null";
  const int status = std::system(full.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = readFile(directory.path / "out");
  result.err = readFile(directory.path / "err");
  return result;
}

#if defined(UGVMAV_BINARY) && defined(UGVMAV_SOURCE_DIR)
/// Runs `[ENVIRONMENT] ugvmav ARGUMENTS` (shell text; ENVIRONMENT as NAME=value words) from the
/// source directory.
inline CommandResult ugvmav(const std::string& arguments, const std::string& environment = "") {
  return runCommand("cd '" UGVMAV_SOURCE_DIR "' && " + environment + " '" UGVMAV_BINARY "' " +
                    arguments);
}
#endif

}  // namespace test_support
