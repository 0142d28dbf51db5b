#include "tools/cli/check_command.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>

#include "tools/cli/cli_common.hpp"
#include "tools/cli/scene_summary.hpp"
#include "tools/cli/topdown.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {

int runCheck(const std::string& scene_file, bool json, double resolution) {
  const LoadedScene loaded = loadScene(scene_file);
  const world::GroundTruth truth = groundTruth(loaded, resolution);
  if (json) {
    std::cout << sceneSummaryJson(loaded.scene, truth).dump(2) << "\n";
  } else {
    std::cout << sceneSummaryText(loaded.scene, truth) << "\n";
  }
  return kExitOk;
}

int runTopDown(const std::string& scene_file, const std::string& out_file, double resolution) {
  const std::filesystem::path out(out_file);
  if (out.extension() != ".png") {
    throw InputError("--out: the picture is a PNG file; name it *.png (" + out_file + ")");
  }
  const std::filesystem::path directory = out.has_parent_path() ? out.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw InputError("--out: directory " + directory.string() + " does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    throw InputError("--out: directory " + directory.string() + " is not writable");
  }
  if (std::filesystem::is_directory(out, error))
    throw InputError("--out: " + out_file + " is a directory");
  const LoadedScene loaded = loadScene(scene_file);
  // Validates --res (and its cell cap) the same way as check.
  const world::GroundTruthParams params = groundTruth(loaded, resolution).params();
  std::string png;
  try {
    png = topDownPng(loaded.scene, params);
  } catch (const std::invalid_argument& too_large) {
    throw InputError(std::string("--res: ") + too_large.what());
  }
  world::writeFileAtomically(out, png);
  return kExitOk;
}

void registerCheck(CLI::App& app, Commands& commands) {
  struct Options {
    std::string scene_file;
    bool json = false;
    double resolution = 0.05;  ///< m
  };
  auto options = std::make_shared<Options>();
  CLI::App* check = app.add_subcommand(
      "check", "Validate a scene file and summarise it (size, objects, robots, F and A areas)");
  check->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  check->add_flag("--json", options->json, "Print the summary as a JSON object");
  check->add_option("--res", options->resolution, "Ground-truth cell size in m")
      ->capture_default_str();
  commands.push_back({check, [options] {
                        return runCheck(options->scene_file, options->json, options->resolution);
                      }});
}

void registerTopDown(CLI::App& app, Commands& commands) {
  struct Options {
    std::string scene_file;
    std::string out_file;
    double resolution = 0.05;  ///< m per pixel
  };
  auto options = std::make_shared<Options>();
  CLI::App* topdown =
      app.add_subcommand("topdown", "Draw the scene's ground truth from above as a PNG");
  topdown->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  topdown->add_option("--out", options->out_file, "Output PNG file")->required();
  topdown->add_option("--res", options->resolution, "Metres per pixel")->capture_default_str();
  commands.push_back({topdown, [options] {
                        return runTopDown(options->scene_file, options->out_file,
                                          options->resolution);
                      }});
}

}  // namespace ugvmav::tools
