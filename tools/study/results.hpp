// The results of a study's runs: what became of each run (read from its folder: summary.json,
// status.json from the local pool, exit_code from a job list), their summaries flattened into
// metrics, and results.csv (one row per run).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "tools/study/plan.hpp"

namespace ugvmav::tools::study {

/// The summary.json of a finished (not interrupted) run in `run_directory`: an object with every
/// key a finished run writes; null when missing, unreadable, incomplete or interrupted.
nlohmann::json completeSummary(const std::filesystem::path& run_directory);

/// The numeric and boolean values of a summary as text ("true"/"false" for booleans), nested
/// objects flattened with dots ("distance_m.total"), added to `out` under `prefix`.
void flattenSummary(const nlohmann::json& node, const std::string& prefix,
                    std::map<std::string, std::string>& out);

/// What became of one run.
struct RunOutcome {
  std::string status = "missing";  ///< ok, failed or missing
  int exit_code = -1;              ///< -1: unknown
  std::string stderr_tail;         ///< the end of its stderr (or why it does not count)
  nlohmann::json summary;          ///< its complete summary (ok runs), else null
};

/// The outcome of the run in `run_directory`: ok with a complete summary, failed with a
/// status.json (local pool) or an exit_code file (job list), else missing.
RunOutcome outcomeOf(const std::filesystem::path& run_directory);

/// The outcomes and metrics of every run of a study, in run order.
struct StudyResults {
  std::vector<RunOutcome> outcomes;
  /// Each run's flattened summary values (ok runs only; empty otherwise).
  std::vector<std::map<std::string, std::string>> metrics;
  /// The metric columns of results.csv: every flattened key of any run but the fixed columns.
  std::set<std::string> metric_names;
};

/// Reads the outcome of each of `runs` from study folder `out` (out/runs/ID/). A summary made
/// with another time limit than the plan's max_sim_time counts as missing.
StudyResults gatherResults(const Plan& plan, const std::vector<RunSpec>& runs,
                           const std::filesystem::path& out);

/// results.csv: run_id, status, exit_code, scene, fleet_size, start, seed, arm (with arms), one
/// column per override key, then the metric columns; one row per run, in run order.
std::string resultsCsv(const Plan& plan, const std::vector<RunSpec>& runs,
                       const StudyResults& results);

}  // namespace ugvmav::tools::study
