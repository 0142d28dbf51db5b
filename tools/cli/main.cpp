// `ugvmav`: the command-line front end. Exit codes: 0 ok, 1 the run failed, 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "tools/cli/scene_summary.hpp"
#include "tools/cli/topdown.hpp"
#include "world/atomic_file.hpp"
#include "world/ground_truth.hpp"
#include "world/scene.hpp"
#include "world/world.hpp"

namespace {

using namespace ugvmav;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// Bad input found after option parsing: the message names the option.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Ground-truth resolution from --res: finite, 0.005..1 m.
world::GroundTruthParams groundTruthParams(double resolution) {
  if (!std::isfinite(resolution) || resolution < 0.005 || resolution > 1.0) {
    throw InputError("--res: must be a cell size from 0.005 to 1 m (" +
                     CLI::detail::to_string(resolution) + ")");
  }
  world::GroundTruthParams params;
  params.resolution = resolution;
  return params;
}

// The ground truth at the --res cell size; too many cells is an --res error.
world::GroundTruth groundTruth(const world::Scene& scene, const world::GroundTruthParams& params) {
  try {
    return world::GroundTruth(scene, params);
  } catch (const std::invalid_argument& too_many) {
    throw InputError(std::string("--res: ") + too_many.what());
  }
}

int runCheck(const std::string& scene_file, bool json, double resolution) {
  const world::GroundTruthParams params = groundTruthParams(resolution);
  const world::Scene scene = world::loadScene(scene_file);
  const world::GroundTruth truth = groundTruth(scene, params);
  if (json) {
    std::cout << tools::sceneSummaryJson(scene, truth).dump(2) << "\n";
  } else {
    std::cout << tools::sceneSummaryText(scene, truth) << "\n";
  }
  return kExitOk;
}

int runTopDown(const std::string& scene_file, const std::string& out_file, double resolution) {
  const world::GroundTruthParams params = groundTruthParams(resolution);
  const std::filesystem::path out(out_file);
  if (out.extension() != ".png")
    throw InputError("--out: the picture is a PNG file; name it *.png (" + out_file + ")");
  const std::filesystem::path directory = out.has_parent_path() ? out.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw InputError("--out: directory " + directory.string() + " does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0)
    throw InputError("--out: directory " + directory.string() + " is not writable");
  if (std::filesystem::is_directory(out, error))
    throw InputError("--out: " + out_file + " is a directory");
  const world::Scene scene = world::loadScene(scene_file);
  std::string png;
  try {
    png = tools::topDownPng(scene, params);
  } catch (const std::invalid_argument& too_large) {
    throw InputError(std::string("--res: ") + too_large.what());
  }
  world::writeFileAtomically(out, png);
  return kExitOk;
}

int runRun(const std::string& scene_file) {
  const world::Scene scene = world::loadScene(scene_file);
  const world::GroundTruth truth(scene, world::GroundTruthParams{});
  const world::World world(scene);
  std::cout << tools::sceneSummaryText(scene, truth) << "\n";
  std::cout << "Physics world built: " << world.staticObjectCount()
            << " static collision objects.\n";
  std::cout << "ugvmav run: the exploration loop does not exist yet, so this run only loaded and "
               "checked the "
               "scene and built its physics world; no robot moved and no output was written.\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ugvmav: heterogeneous UGV-MAV exploration testbed (Bullet physics, IP frontier allocation)"};
  app.require_subcommand(1);
  app.fallthrough(false);

  std::string scene_file;
  bool json = false;
  double resolution = 0.05;
  std::string out_file;

  CLI::App* check = app.add_subcommand(
      "check", "Validate a scene file and summarise it (size, objects, robots, F and A areas)");
  check->add_option("scene", scene_file, "Scene file (YAML)")->required();
  check->add_flag("--json", json, "Print the summary as a JSON object");
  check->add_option("--res", resolution, "Ground-truth cell size in m")->capture_default_str();

  CLI::App* topdown =
      app.add_subcommand("topdown", "Draw the scene's ground truth from above as a PNG");
  topdown->add_option("scene", scene_file, "Scene file (YAML)")->required();
  topdown->add_option("--out", out_file, "Output PNG file")->required();
  topdown->add_option("--res", resolution, "Metres per pixel")->capture_default_str();

  CLI::App* run =
      app.add_subcommand("run", "Run a scene (for now: load, check and build its physics world)");
  run->add_option("scene", scene_file, "Scene file (YAML)")->required();

  if (argc == 1) {
    std::cerr << app.help();
    return kExitBadInput;
  }
  if (argc >= 2 && argv[1][0] != '-' &&
      app.get_subcommands([&](const CLI::App* sub) { return sub->get_name() == argv[1]; })
          .empty()) {
    std::cerr << "ugvmav: unknown command '" << argv[1] << "' (commands: check, topdown, run)\n"
              << "Run 'ugvmav --help' for usage.\n";
    return kExitBadInput;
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
    return kExitBadInput;
  }

  try {
    if (check->parsed()) return runCheck(scene_file, json, resolution);
    if (topdown->parsed()) return runTopDown(scene_file, out_file, resolution);
    if (run->parsed()) return runRun(scene_file);
  } catch (const world::SceneError& scene_error) {
    std::cerr << scene_error.what() << "\n";
    return kExitBadInput;
  } catch (const InputError& input_error) {
    std::cerr << "ugvmav: " << input_error.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& failure) {
    std::cerr << "ugvmav: " << failure.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
