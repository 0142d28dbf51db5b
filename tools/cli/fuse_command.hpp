// `ugvmav fuse RUN_DIR`: camera-based aerial mapping of a run recorded with
// `--record-camera MAV:down` (the paper's Section V): the MAV's frames mapped segment by segment
// (monocular mapping), scaled by Eq. 15 against the MAV's estimated positions, placed (Eq. 13)
// and fused onto the run's grid by PCA and ICP; per segment the scale, placement and cloud
// errors against the truth.
#pragma once

#include <string>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav fuse`.
struct FuseOptions {
  std::string run_dir;
  std::string scene_file;  ///< the run's scene (default: summary.json's scene_file)
  std::string json;        ///< write the per-segment results here (empty: none)
};

/// Prints the per-segment table on stdout; returns the exit code. Throws InputError / SceneError.
int runFuse(const FuseOptions& options);

/// Adds `ugvmav fuse` with its options to `app` and to `commands`.
void registerFuse(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
