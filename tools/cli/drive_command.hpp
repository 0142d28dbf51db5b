// `ugvmav drive`: drives one robot to a goal with its controller and reports how it went.
#pragma once

#include <string>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav drive`.
struct DriveOptions {
  std::string scene_file;
  std::string robot;
  std::string to;           ///< "x,y[,z]"
  std::string via;          ///< optional waypoints "x,y;x,y;..." before the goal
  std::string out;          ///< optional trajectory CSV
  double max_time = 300.0;  ///< s of simulation
};

/// Prints the JSON result; returns the exit code. Throws InputError / SceneError.
int runDrive(const DriveOptions& options);

/// Adds `ugvmav drive` with its options to `app` and to `commands`.
void registerDrive(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
