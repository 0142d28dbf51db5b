// A study ready to run: its plan, its runs, the drawn start configurations, its folder, and
// what each run is as a `ugvmav run` command line (for the local pool and the job list).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tools/study/plan.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools::study {

/// A loaded plan with its runs and the `robots` override of each drawn start configuration.
struct Study {
  Plan plan;
  std::vector<RunSpec> runs;
  /// robotsKey(run) -> the `robots` override value "[...]" (runs with a fleet size only).
  std::map<std::string, std::string> robots;
  std::filesystem::path out;  ///< study folder, absolute
  /// `--threads` of every run: the study's workers times this stays within the cores (the study
  /// command sets it to cores / workers, at least 1).
  int run_threads = 1;

  /// The key of a run's start configuration in `robots`: "scene|fleet size|start".
  std::string robotsKey(const RunSpec& run) const;
  /// The arguments after the program of the run's `ugvmav run` (its output in out/runs/ID/).
  std::vector<std::string> arguments(const RunSpec& run) const;
  /// The folder of a run's outputs: out/runs/ID.
  std::filesystem::path runDirectory(const RunSpec& run) const;
};

/// The scene `--set` options of a run's grid cell, as `ugvmav run` applies them to the scene
/// (the allocator left out).
std::vector<std::string> sceneSets(const RunSpec& run);

/// A problem `ugvmav run` would report for the run's scene and overrides, placed in the plan:
/// an override's problem at the line of the arm, grid or sweep key that sets it, a scene file's
/// own problem at the plan line of that scene.
world::SceneDiagnostic planDiagnostic(const Plan& plan, const RunSpec& run,
                                      const world::SceneDiagnostic& diagnostic);

/// The job list of --emit-jobs: one POSIX shell line per run that makes its folder, runs
/// `program` (the ugvmav binary) with stderr into stderr.txt and leaves its exit code in
/// exit_code.
std::string jobList(const Study& study, const std::string& program);

}  // namespace ugvmav::tools::study
