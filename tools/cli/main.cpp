// `ugvmav`: the command-line front end. Exit codes: 0 ok, 1 the run failed, 2 bad input.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <opencv2/core/utility.hpp>

#include "tools/cli/allocate_command.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/check_command.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/drive_command.hpp"
#include "tools/cli/fuse_command.hpp"
#include "tools/cli/fuse_desks_command.hpp"
#include "tools/cli/keys_command.hpp"
#include "tools/cli/map_command.hpp"
#include "tools/cli/markers_command.hpp"
#include "tools/cli/render_command.hpp"
#include "tools/cli/ros_command.hpp"
#include "tools/cli/run_command.hpp"
#include "tools/cli/sense_command.hpp"
#include "tools/cli/study_command.hpp"
#include "world/scene.hpp"

namespace {

using namespace ugvmav;

// Every command, in the order `ugvmav --help` lists them.
tools::Commands registerCommands(CLI::App& app) {
  tools::Commands commands;
  for (void (*add)(CLI::App&, tools::Commands&) :
       {tools::registerCheck, tools::registerTopDown, tools::registerRun, tools::registerStudy,
        tools::registerSense, tools::registerMarkers, tools::registerFuse, tools::registerFuseDesks,
        tools::registerRender, tools::registerBench, tools::registerDrive, tools::registerMap,
        tools::registerAllocate, tools::registerKeys, tools::registerRos})
    add(app, commands);
  return commands;
}

// The parsed command's exit code; bad input (InputError, SceneError) gives 2 with its message.
int runParsed(const tools::Commands& commands) {
  for (const tools::Command& command : commands)
    if (command.subcommand->parsed()) return tools::exitCodeOf("ugvmav", command.run);
  return tools::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  // One computing thread per process (results never depend on it; studies run processes in
  // parallel): OpenCV's own thread pool would only add contention.
  cv::setNumThreads(0);
  // Keep large buffers (the per-iteration planning grids) in the heap instead of fresh mmaps:
  // on this kind of VM each page fault of a fresh mapping costs more than the work on it.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  CLI::App app{
      "ugvmav: heterogeneous UGV-MAV exploration testbed (Bullet physics, IP frontier allocation)"};
  app.require_subcommand(1);
  const tools::Commands commands = registerCommands(app);

  if (argc == 1) {
    std::cerr << app.help();
    return tools::kExitBadInput;
  }
  if (argv[1][0] != '-' &&
      app.get_subcommands([&](const CLI::App* sub) { return sub->get_name() == argv[1]; })
          .empty()) {
    std::cerr << "ugvmav: unknown command '" << argv[1]
              << "' (commands: check, topdown, run, study, sense, markers, fuse, map, allocate, "
                 "bench, drive, "
                 "keys, ros)\n"
              << "Run 'ugvmav --help' for usage.\n";
    return tools::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& parse_error) {
    std::cerr << "ugvmav: " << parse_error.what() << "\n"
              << "Run 'ugvmav --help' or 'ugvmav COMMAND --help' for usage.\n";
    return tools::kExitBadInput;
  }
  return runParsed(commands);
}
