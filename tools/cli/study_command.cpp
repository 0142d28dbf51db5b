// `ugvmav study`: see study_command.hpp and docs/studies.md. The study itself (starts, runs,
// results, report, the process pool) lives in tools/study/.
#include "tools/cli/study_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <thread>

#include "tools/cli/cli_common.hpp"
#include "tools/cli/stop_signal.hpp"
#include "tools/study/pool.hpp"
#include "tools/study/report.hpp"
#include "tools/study/results.hpp"
#include "tools/study/starts.hpp"
#include "tools/study/study_runs.hpp"
#include "tools/study/text.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;
using study::Plan;
using study::RunSpec;
using study::Study;

// Loads each scene with each override combination the runs use, as `ugvmav run` will; a
// problem is reported at the plan line of the key it concerns.
void checkOverrides(const Study& study) {
  const Plan& plan = study.plan;
  std::vector<world::SceneDiagnostic> problems;
  std::set<std::string> checked;
  for (const RunSpec& run : study.runs) {
    const std::vector<std::string> sets = study::sceneSets(run);
    std::string key = std::to_string(run.scene_index);
    for (const std::string& set : sets) key += "\n" + set;
    if (!checked.insert(key).second) continue;
    try {
      const LoadedScene loaded = loadScene(plan.scenes[run.scene_index].string(), sets);
      if (!plan.fleet_sizes.empty() && loaded.scene.sensors.find("robots"))
        problems.push_back({plan.file.string(), plan.line_of_fleet_sizes,
                            "fleet_sizes: scene " +
                                plan.scenes[run.scene_index].filename().string() +
                                " has per-robot sensor sections (sensors.robots), which name "
                                "robots a fleet of another size may not have; remove them"});
    } catch (const world::SceneError& error) {
      for (const world::SceneDiagnostic& diagnostic : error.diagnostics())
        problems.push_back(study::planDiagnostic(plan, run, diagnostic));
    } catch (const InputError& error) {
      problems.push_back({plan.file.string(), 1, std::string("grid: ") + error.what()});
    }
  }
  if (!problems.empty()) throw world::SceneError(problems);
}

// Draws each (scene, fleet size, start) configuration the runs use until the scene accepts it.
void drawStarts(Study& study) {
  const Plan& plan = study.plan;
  if (plan.fleet_sizes.empty()) return;
  for (const RunSpec& run : study.runs) {
    const std::string key = study.robotsKey(run);
    if (study.robots.count(key)) continue;
    const fs::path& scene_file = plan.scenes[run.scene_index];
    const std::vector<std::string> scene_sets = study::sceneSets(run);
    const LoadedScene base = loadScene(scene_file.string(), scene_sets);
    world::Rng rng =
        study::startsStream(scene_file.filename().string(), plan.starts, run.fleet_size, run.start);
    const auto accepts = [&](const std::string& robots) {
      std::vector<std::string> sets = scene_sets;
      sets.push_back("robots=" + robots);
      try {
        loadScene(scene_file.string(), sets);
        return true;
      } catch (const world::SceneError&) {
        return false;
      }
    };
    const std::optional<std::string> robots =
        study::drawStartConfiguration(base.scene, plan.starts, run.fleet_size, rng, accepts);
    if (!robots)
      throw world::SceneError(
          {{plan.file.string(), plan.line_of_fleet_sizes,
            fmt::format("fleet_sizes: no valid start of {} pairs ({}) found in scene {} (pair by "
                        "pair, 500 tries each, 20 restarts)",
                        run.fleet_size, plan.starts, scene_file.filename().string())}});
    study.robots[key] = *robots;
  }
}

// results.csv and report.md of the study's runs as they are in its folder.
void writeResults(const Study& study) {
  const study::StudyResults results = study::gatherResults(study.plan, study.runs, study.out);
  world::writeFileAtomically(study.out / "results.csv",
                             study::resultsCsv(study.plan, study.runs, results));
  world::writeFileAtomically(study.out / "report.md",
                             study::reportMarkdown(study.plan, study.runs, results));
}

// --emit-jobs: the job list, and how to gather it.
int emitJobs(const StudyOptions& options, const Study& study) {
  world::writeFileAtomically(options.emit_jobs, study::jobList(study, study::currentProgram()));
  std::cerr << fmt::format(
      "study: {} jobs written to {}; gather them with ugvmav study {} "
      "--collect {}\n",
      study.runs.size(), options.emit_jobs, options.plan_file, study.out.string());
  return kExitOk;
}

// The local pool: every run (with --resume those not complete with this plan's time limit).
int runLocally(const StudyOptions& options, Study study) {
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < study.runs.size(); ++i)
    if (!options.resume) {
      pending.push_back(i);
    } else {
      // Complete, and made with this plan's time limit (the id does not hash it).
      const nlohmann::json summary = study::completeSummary(study.runDirectory(study.runs[i]));
      if (summary.is_null() || summary.value("max_sim_time_s", -1.0) != study.plan.max_sim_time)
        pending.push_back(i);
    }
  fs::create_directories(study.out / "runs");
  world::writeFileAtomically(study.out / "plan.yaml", study::readText(study.plan.file));
  if (options.resume && !options.quiet)
    std::cerr << fmt::format("study: {} of {} runs already complete, {} to run\n",
                             study.runs.size() - pending.size(), study.runs.size(), pending.size());
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int workers = options.workers > 0 ? options.workers : static_cast<int>(cores);
  // Workers x threads per run within the cores: all cores busy, none oversubscribed.
  study.run_threads = std::max(1, static_cast<int>(cores) / workers);
  int failures = 0;
  bool finished = false;
  {
    const StopSignal stop;
    finished = study::runPool(study, pending, workers, options.quiet, study::currentProgram(),
                              StopSignal::requested, &failures);
  }
  writeResults(study);
  if (!finished) return kExitFailure;
  if (!options.quiet)
    std::cerr << fmt::format("study: {} runs, {} failed; results in {}\n", study.runs.size(),
                             failures, study.out.string());
  return failures == 0 ? kExitOk : kExitFailure;
}

}  // namespace

void StudyOptions::validate() const {
  if (workers < 0 || workers > 4096)
    throw InputError(
        fmt::format("--workers: must lie in [1, 4096], or 0 for all cores ({})", workers));
  if (!collect.empty() && (!emit_jobs.empty() || resume || !out.empty()))
    throw InputError(
        "--collect: gathers an existing study folder; it takes no --out, --resume "
        "or --emit-jobs");
  if (!emit_jobs.empty() && resume)
    throw InputError("--emit-jobs: writes the job list only; --resume does not apply");
}

Study prepareStudy(const std::string& plan_file) {
  Study study;
  study.plan = study::loadPlan(plan_file);
  study.plan.validate();
  study.runs = study::expandPlan(study.plan);
  checkOverrides(study);
  drawStarts(study);
  return study;
}

int runStudy(const StudyOptions& options) {
  options.validate();
  Study study = prepareStudy(options.plan_file);
  const std::string folder = !options.collect.empty() ? options.collect
                             : !options.out.empty()
                                 ? options.out
                                 : (fs::path("out") / ("study-" + study.plan.name)).string();
  study.out = fs::absolute(folder).lexically_normal();
  std::error_code error;

  if (!options.collect.empty()) {
    if (!fs::is_directory(study.out / "runs", error))
      throw InputError("--collect: " + options.collect + " has no runs/ folder");
    // The plan beside the results, as the local pool leaves it (the plot script reads it).
    world::writeFileAtomically(study.out / "plan.yaml", study::readText(study.plan.file));
    writeResults(study);
    return kExitOk;
  }
  if (!options.emit_jobs.empty()) {
    const fs::path jobs_folder = fs::absolute(options.emit_jobs).parent_path();
    if (!fs::is_directory(jobs_folder, error))
      throw InputError("--emit-jobs: folder " + jobs_folder.string() + " does not exist");
    if (fs::is_directory(options.emit_jobs, error))
      throw InputError("--emit-jobs: " + options.emit_jobs + " is a folder");
  }
  if (fs::exists(study.out, error) && !fs::is_directory(study.out, error))
    throw InputError("--out: " + study.out.string() + " exists and is not a folder");
  if (!options.emit_jobs.empty()) return emitJobs(options, study);
  return runLocally(options, study);
}

void registerStudy(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* study = app.add_subcommand(
      "study", "Run a study plan: many `ugvmav run`s over a grid, results.csv and report.md");
  study->add_option("plan", options->plan_file, "Study plan (YAML, docs/studies.md)")->required();
  study->add_option("--workers", options->workers, "Runs at a time (default: all cores)");
  study->add_option("--out", options->out, "Study folder (default: out/study-<name>/)");
  study->add_flag("--resume", options->resume, "Skip runs whose summary.json is complete");
  study->add_flag("--quiet", options->quiet, "No progress lines on stderr");
  study->add_option("--emit-jobs", options->emit_jobs,
                    "Write one shell command per run into this file (for GNU parallel or "
                    "Slurm) and run nothing");
  study->add_option("--collect", options->collect,
                    "Gather an existing study folder into results.csv and report.md");
  commands.push_back({study, [options] { return runStudy(*options); }});
}

}  // namespace ugvmav::tools
