// `ugvmav fuse-desks`: the paper's Section V per desk. A scripted MAV flight over each desk of a
// scene with its down camera, a UGV beside the desk tracking its marker, then the camera-based
// mapping (monocular segments, Eq. 15 scale, Eq. 13 placement, PCA and ICP fusion onto the LRF's
// grid) with every step's error against the truth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav fuse-desks`.
struct FuseDesksOptions {
  std::string scene_file;
  std::vector<int> desks;  ///< object indices (empty: every desk)
  std::uint64_t seed = 1;
  double height = 1.5;  ///< MAV body centre, m
  std::string json;     ///< per-desk results to this file (empty: none)
  std::vector<std::string> set_options;
};

/// Prints the per-desk table on stdout; returns the exit code. Throws InputError / SceneError.
int runFuseDesks(const FuseDesksOptions& options);

/// Adds `ugvmav fuse-desks` with its options to `app` and to `commands`.
void registerFuseDesks(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
