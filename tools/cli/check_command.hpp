// `ugvmav check`: validates a scene file and summarises it; `ugvmav topdown`: draws its ground
// truth from above as a PNG.
#pragma once

#include <string>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Prints the scene's summary (text, or JSON with `json`) with the ground truth at `resolution`
/// m; returns the exit code. Throws InputError / SceneError.
int runCheck(const std::string& scene_file, bool json, double resolution);

/// Writes the top-down picture of the scene at `resolution` m per pixel into `out_file` (*.png);
/// returns the exit code. Throws InputError / SceneError.
int runTopDown(const std::string& scene_file, const std::string& out_file, double resolution);

/// Adds `ugvmav check` with its options to `app` and to `commands`.
void registerCheck(CLI::App& app, Commands& commands);

/// Adds `ugvmav topdown` with its options to `app` and to `commands`.
void registerTopDown(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
