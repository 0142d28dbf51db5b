// `ugvmav ros`: see ros_command.hpp.
#include "tools/cli/ros_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tools/cli/cli_common.hpp"
#include "tools/study/pool.hpp"

namespace ugvmav::tools {

namespace {

// Replaces this process by `program` with `arguments` (argv[0] included); returns only when it
// cannot (an InputError naming `what`).
[[noreturn]] void execute(const std::string& program, std::vector<std::string> arguments,
                          const std::string& what) {
  std::vector<char*> pointers;
  for (std::string& argument : arguments) pointers.push_back(argument.data());
  pointers.push_back(nullptr);
  ::execv(program.c_str(), pointers.data());
  throw InputError(what + ": cannot start " + program + " (" + std::strerror(errno) + ")");
}

// The bridge's executable; an InputError for `what` in a build without one.
std::string rosBridge(const std::string& what) {
  const std::string bridge = UGVMAV_ROS_BRIDGE;
  if (bridge.empty())
    throw InputError(
        what +
        ": this build has no ROS bridge (ROS 1 was not found when it was configured: install "
        "it with tools/install-deps and configure again)");
  return bridge;
}

// Starts the bridge in this process's place with the arguments after `ros`; returns only when it
// cannot (an InputError saying why).
int runRos(const std::vector<std::string>& remaining) {
  const std::string bridge = rosBridge("ros");
  std::vector<std::string> arguments{bridge};
  arguments.insert(arguments.end(), remaining.begin(), remaining.end());
  execute(bridge, std::move(arguments), "ros");
}

// Options of `ugvmav bench ros`.
struct BenchRosOptions {
  std::string scene_file = UGVMAV_SCENE_DIR "/office_1.yaml";
  double max_sim_time = 120.0;  ///< s
  bool json = false;
};

int runBenchRos(const BenchRosOptions& options) {
  const std::string bridge = rosBridge("bench ros");
  if (!std::filesystem::is_regular_file(options.scene_file))
    throw InputError("bench ros: no scene file " + options.scene_file);
  checkMaxSimTime(options.max_sim_time);
  std::vector<std::string> arguments{
      "/usr/bin/python3",      UGVMAV_ROS_BENCH_SCRIPT, bridge,
      study::currentProgram(), options.scene_file,      fmt::format("{}", options.max_sim_time)};
  if (options.json) arguments.push_back("--json");
  execute("/usr/bin/python3", std::move(arguments), "bench ros");
}

}  // namespace

void registerBenchRos(CLI::App* bench, Commands& commands) {
  auto options = std::make_shared<BenchRosOptions>();
  CLI::App* command = bench->add_subcommand(
      "ros",
      "Throughput of the ROS bridge at --max-rate (its own roscore, a listener on every topic) "
      "against ugvmav run");
  command->add_option("scene", options->scene_file, "Scene file (YAML)")->capture_default_str();
  command->add_option("--max-sim-time", options->max_sim_time, "Simulated seconds of each run")
      ->capture_default_str();
  command->add_flag("--json", options->json, "Print the figures as JSON");
  commands.push_back({command, [options] { return runBenchRos(*options); }});
}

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
