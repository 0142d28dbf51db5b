// `ugvmav ros`: see ros_command.hpp.
#include "tools/cli/ros_command.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {

namespace {

// Starts the bridge in this process's place with the arguments after `ros`; returns only when it
// cannot (an InputError saying why).
int runRos(const std::vector<std::string>& remaining) {
  const std::string bridge = UGVMAV_ROS_BRIDGE;
  if (bridge.empty())
    throw InputError(
        "ros: this build has no ROS bridge (ROS 1 was not found when it was configured: install "
        "it with tools/install-deps and configure again)");
  std::vector<std::string> arguments{bridge};
  arguments.insert(arguments.end(), remaining.begin(), remaining.end());
  std::vector<char*> pointers;
  for (std::string& argument : arguments) pointers.push_back(argument.data());
  pointers.push_back(nullptr);
  ::execv(bridge.c_str(), pointers.data());
  throw InputError("ros: cannot start the ROS bridge " + bridge + " (" + std::strerror(errno) +
                   ")");
}

}  // namespace

void registerRos(CLI::App& app, Commands& commands) {
  CLI::App* ros = app.add_subcommand(
      "ros",
      "Run a scene on ROS 1 topics: the ROS bridge ugvmav_ros with these arguments (ugvmav ros "
      "--help lists its options)");
  ros->prefix_command();  // everything after `ros` goes to the bridge as it is, --help too
  ros->set_help_flag();
  commands.push_back({ros, [ros] { return runRos(ros->remaining()); }});
}

}  // namespace ugvmav::tools
