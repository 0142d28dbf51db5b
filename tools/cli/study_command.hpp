// `ugvmav study PLAN.yaml`: many independent `ugvmav run` child processes over a plan's grid of
// scenes, overrides, fleet sizes, start configurations and seeds, on a local pool, as a job list
// for GNU parallel or Slurm (--emit-jobs), or collected afterwards (--collect); results.csv and
// report.md (paired comparisons). See docs/studies.md.
#pragma once

#include <string>

#include "tools/cli/command.hpp"
#include "tools/study/study_runs.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav study`.
struct StudyOptions {
  std::string plan_file;
  int workers = 0;        ///< parallel runs (0: std::thread::hardware_concurrency)
  std::string out;        ///< study folder ("" = out/study-<plan name>/)
  bool resume = false;    ///< skip runs whose summary.json is complete
  std::string emit_jobs;  ///< write one shell command per run into this file, run nothing
  std::string collect;    ///< gather the results of this existing study folder, run nothing
  bool quiet = false;     ///< no progress lines on stderr
  /// Throws InputError for options that contradict each other or are out of range.
  void validate() const;
};

/// The study of a plan file as `ugvmav study` prepares it: loaded, validated and expanded into
/// its runs, each run's overrides checked against its scene and each start configuration drawn
/// (its `out` left empty). Throws world::SceneError / InputError for bad input.
study::Study prepareStudy(const std::string& plan_file);

/// Runs (or emits, or collects) a study; exit code 0 when every run finished, 1 when some
/// failed or the study was interrupted; InputError / SceneError for bad input.
int runStudy(const StudyOptions& options);

/// Adds `ugvmav study` with its options to `app` and to `commands`.
void registerStudy(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
