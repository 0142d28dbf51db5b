#include "tools/study/results.hpp"

#include <fmt/format.h>

#include "tools/study/text.hpp"

namespace ugvmav::tools::study {
namespace {

namespace fs = std::filesystem;

// The summary keys every finished run writes.
const std::vector<std::string> kSummaryKeys = {"sim_time_s",  "coverage_F", "coverage_A",
                                               "map_error_F", "distance_m", "collisions",
                                               "stop_reason", "timing"};

}  // namespace

nlohmann::json completeSummary(const fs::path& run_directory) {
  std::error_code error;
  if (!fs::is_regular_file(run_directory / "summary.json", error)) return nullptr;
  try {
    nlohmann::json summary = nlohmann::json::parse(readText(run_directory / "summary.json"));
    if (!summary.is_object()) return nullptr;
    for (const std::string& key : kSummaryKeys)
      if (!summary.contains(key)) return nullptr;
    if (summary["stop_reason"] == "interrupted") return nullptr;
    return summary;
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

void flattenSummary(const nlohmann::json& node, const std::string& prefix,
                    std::map<std::string, std::string>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flattenSummary(*it, key, out);
    else if (it->is_boolean())
      out[key] = it->get<bool>() ? "true" : "false";
    else if (it->is_number())
      out[key] = it->dump();
  }
}

RunOutcome outcomeOf(const fs::path& run_directory) {
  RunOutcome outcome;
  outcome.summary = completeSummary(run_directory);
  if (!outcome.summary.is_null()) {
    outcome.status = "ok";
    outcome.exit_code = 0;
    return outcome;
  }
  std::error_code error;
  if (fs::is_regular_file(run_directory / "status.json", error)) {
    try {
      const nlohmann::json status = nlohmann::json::parse(readText(run_directory / "status.json"));
      outcome.status = "failed";
      outcome.exit_code = status.value("exit_code", -1);
      outcome.stderr_tail = status.value("stderr_tail", "");
      return outcome;
    } catch (const nlohmann::json::exception&) {
    }
  }
  if (fs::is_regular_file(run_directory / "exit_code", error)) {
    outcome.status = "failed";
    try {
      outcome.exit_code = std::stoi(readText(run_directory / "exit_code"));
    } catch (const std::exception&) {
    }
    outcome.stderr_tail = lastLines(readText(run_directory / "stderr.txt"), 10);
  }
  return outcome;
}

StudyResults gatherResults(const Plan& plan, const std::vector<RunSpec>& runs,
                           const fs::path& out) {
  StudyResults results;
  // Summary values already in a fixed column (the seed) are not repeated.
  std::set<std::string> fixed_columns = {"run_id",     "status", "exit_code", "scene",
                                         "fleet_size", "start",  "seed"};
  const std::vector<std::string> keys = overrideKeys(plan);
  fixed_columns.insert(keys.begin(), keys.end());
  if (!plan.arms.empty()) fixed_columns.insert("arm");
  for (const RunSpec& run : runs) {
    results.outcomes.push_back(outcomeOf(out / "runs" / run.id));
    RunOutcome& outcome = results.outcomes.back();
    const double limit = outcome.summary.is_object()
                             ? outcome.summary.value("max_sim_time_s", plan.max_sim_time)
                             : plan.max_sim_time;
    if (outcome.status == "ok" && limit != plan.max_sim_time) {  // another plan's run
      outcome.status = "missing";
      outcome.exit_code = -1;
      outcome.stderr_tail =
          fmt::format("summary.json was made with max_sim_time {} s; this plan says {} s", limit,
                      plan.max_sim_time);
      outcome.summary = nlohmann::json();
    }
    std::map<std::string, std::string> flat;
    if (outcome.status == "ok") flattenSummary(outcome.summary, "", flat);
    for (const auto& entry : flat)
      if (!fixed_columns.count(entry.first)) results.metric_names.insert(entry.first);
    results.metrics.push_back(std::move(flat));
  }
  return results;
}

std::string resultsCsv(const Plan& plan, const std::vector<RunSpec>& runs,
                       const StudyResults& results) {
  const std::vector<std::string> keys = overrideKeys(plan);
  std::string csv = "run_id,status,exit_code,scene,fleet_size,start,seed";
  if (!plan.arms.empty()) csv += ",arm";
  for (const std::string& key : keys) csv += "," + csvField(key);
  for (const std::string& name : results.metric_names) csv += "," + csvField(name);
  csv += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSpec& run = runs[i];
    const RunOutcome& outcome = results.outcomes[i];
    csv += fmt::format("{},{},{},{},{},{},{}", run.id, outcome.status, outcome.exit_code,
                       csvField(plan.scenes[run.scene_index].filename().string()), run.fleet_size,
                       run.start, run.seed);
    if (!plan.arms.empty()) csv += "," + csvField(run.arm);
    for (const std::string& key : keys) csv += "," + csvField(valueOf(run, key));
    for (const std::string& name : results.metric_names) {
      const auto found = results.metrics[i].find(name);
      csv += "," + (found == results.metrics[i].end() ? std::string() : found->second);
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace ugvmav::tools::study
