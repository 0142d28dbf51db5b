// `ugvmav markers`: the geometric and the vision (ArUco) marker trackers on the same random
// placements of a UGV and a MAV in a scene: detection rate by distance and by angle, the vision
// tracker's position and angle errors, and the geometric model's noise beside them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav markers`.
struct MarkersOptions {
  std::string scene_file;
  int placements = 1000;
  std::uint64_t seed = 1;
  double distance_max = 5.0;  ///< horizontal UGV-MAV distance, m
  std::string csv;            ///< per-placement rows to this file (empty: none)
  std::vector<std::string> set_options;
};

/// Prints the tables on stdout; returns the exit code. Throws InputError / SceneError.
int runMarkers(const MarkersOptions& options);

/// Adds `ugvmav markers` with its options to `app` and to `commands`.
void registerMarkers(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
