// `ugvmav sense`: one measurement of one sensor of one robot, as JSON or CSV.
#pragma once

#include <optional>
#include <string>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav sense`.
struct SenseOptions {
  std::string scene_file;
  std::string robot;
  std::string sensor;                      ///< lrf, sonar, depth or marker
  std::string pose;                        ///< "x,y,yaw_deg[,z]" or empty (scene start)
  std::string noise = "on";                ///< on or off
  std::string format = "json";             ///< json or csv
  std::string raycaster;                   ///< bullet, embree or empty (default)
  std::string target;                      ///< marker: the MAV to look for (default: the partner)
  std::optional<unsigned long long> seed;  ///< overrides the scene's seed
};

/// Prints the measurement on stdout; returns the exit code. Throws InputError / SceneError.
int runSense(const SenseOptions& options);

/// Adds `ugvmav sense` with its options to `app` and to `commands`.
void registerSense(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
