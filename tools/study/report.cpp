#include "tools/study/report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "tools/study/statistics.hpp"

namespace ugvmav::tools::study {
namespace {

// The ok runs of one cell of the report: arm -> "start|seed" -> run index.
struct Cell {
  std::string title;
  std::map<std::string, std::map<std::string, std::size_t>> by_arm;
};

// The cells in order of first appearance, and each by its title.
struct Cells {
  std::vector<std::string> order;
  std::map<std::string, Cell> by_title;
};

Cells cellsOf(const Plan& plan, const std::vector<RunSpec>& runs, const StudyResults& results) {
  Cells cells;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSpec& run = runs[i];
    std::string title = plan.scenes[run.scene_index].filename().string();
    if (run.fleet_size > 0) title += fmt::format(", {} pairs", run.fleet_size);
    const std::string arm = armOf(plan, run);
    for (const auto& [key, value] : run.values)
      if (key != plan.compare) title += ", " + key + "=" + value;
    if (!cells.by_title.count(title)) cells.order.push_back(title);
    Cell& cell = cells.by_title[title];
    cell.title = title;
    if (results.outcomes[i].status == "ok")
      cell.by_arm[arm][fmt::format("{}|{}", run.start, run.seed)] = i;
  }
  return cells;
}

// A run's metric as a number (booleans 1 / 0), NaN when it has none.
double metricOf(const StudyResults& results, std::size_t run, const std::string& name) {
  const auto found = results.metrics[run].find(name);
  if (found == results.metrics[run].end()) return std::nan("");
  if (found->second == "true") return 1.0;
  if (found->second == "false") return 0.0;
  return std::stod(found->second);
}

// The title, the plan line with the run counts, what is compared, and the arms.
std::string reportHeader(const Plan& plan, const std::vector<RunSpec>& runs,
                         const StudyResults& results, const std::vector<std::string>& arms) {
  std::string report = "# Study " + plan.name + "\n\n";
  int ok = 0, failed = 0, missing = 0;
  for (const RunOutcome& outcome : results.outcomes)
    (outcome.status == "ok" ? ok : outcome.status == "failed" ? failed : missing)++;
  report += fmt::format(
      "Plan: `{}`. Runs: {} ({} ok, {} failed, {} missing). Simulated time at "
      "most {} s per run.\n\n",
      plan.file.string(), runs.size(), ok, failed, missing, plan.max_sim_time);
  if (arms.size() > 1)
    report += fmt::format(
        "Compared: `{}`; reference arm A = `{}` (the plan's first arm or value). Pairs share the "
        "scene, the other overrides, the fleet size, the start configuration and the seed. "
        "Ratios are B / A per pair; a pair's win goes to the better value (the higher for "
        "coverage and the elevated map's precision and recall, the lower for everything else: "
        "distance, time, map error, collisions, safety stops). "
        "p: two-sided "
        "Wilcoxon signed-rank. Pairs needed: for a paired test at alpha 0.05 with power 0.8 "
        "to detect a difference of the observed mean size.\n\n",
        plan.arms.empty() ? plan.compare : std::string("arms"), arms.front());
  for (const Arm& arm : plan.arms) {
    std::string text;
    for (const auto& [key, value] : arm.values)
      text += (text.empty() ? "" : ", ") + key + "=" + value;
    report += fmt::format("- arm `{}`: {}\n", arm.name, text.empty() ? "the scene as it is" : text);
  }
  if (!plan.arms.empty()) report += "\n";
  return report;
}

// The table of each arm's n, mean ± std per metric of one cell.
std::string armTable(const Cell& cell, const StudyResults& results,
                     const std::vector<std::string>& arms) {
  std::string report = "| metric |";
  for (const std::string& arm : arms)
    report += " " + (arm.empty() ? "all" : arm) + " (n, mean ± std) |";
  report += "\n|---|";
  for (std::size_t a = 0; a < arms.size(); ++a) report += "---|";
  report += "\n";
  for (const std::string& name : reportMetrics()) {
    report += "| " + name + " |";
    for (const std::string& arm : arms) {
      std::vector<double> values;
      if (cell.by_arm.count(arm))
        for (const auto& entry : cell.by_arm.at(arm)) {
          const double value = metricOf(results, entry.second, name);
          if (std::isfinite(value)) values.push_back(value);
        }
      if (values.empty()) {
        report += " 0 |";
        continue;
      }
      const Summary summary = summarize(values);
      report += fmt::format(" {}, {} ± {} |", summary.count, reportNumber(summary.mean),
                            reportNumber(summary.standard_deviation));
    }
    report += "\n";
  }
  return report + "\n";
}

// The paired comparison of arm B's runs with the reference arm A's runs of the same pairs.
std::string pairedTable(const std::map<std::string, std::size_t>& reference,
                        const std::map<std::string, std::size_t>& other,
                        const std::string& reference_arm, const std::string& other_arm,
                        const StudyResults& results) {
  std::string report = fmt::format("Paired, B = `{}` vs A = `{}`:\n\n", other_arm, reference_arm);
  report +=
      "| metric | pairs | mean ratio B/A [95% CI] | median ratio | wins A | wins B | "
      "ties | Wilcoxon p | pairs needed |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : reportMetrics()) {
    std::vector<double> first, second, differences;
    for (const auto& [pair, run] : reference) {
      const auto match = other.find(pair);
      if (match == other.end()) continue;
      const double a = metricOf(results, run, name), b = metricOf(results, match->second, name);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      first.push_back(b);
      second.push_back(a);
      differences.push_back(b - a);
    }
    if (first.empty()) continue;
    try {
      const PairedComparison comparison = comparePaired(first, second);
      const bool higher_is_better = higherIsBetter(name);
      const Summary spread = summarize(differences);
      const int needed = pairsNeeded(spread.mean, spread.standard_deviation);
      report += fmt::format(
          "| {} | {} | {} [{}, {}] | {} | {} | {} | {} | {} | {} |\n", name, comparison.pairs,
          reportNumber(comparison.mean_ratio.mean), reportNumber(comparison.mean_ratio.lower),
          reportNumber(comparison.mean_ratio.upper), reportNumber(comparison.median_ratio),
          higher_is_better ? comparison.first_wins : comparison.second_wins,
          higher_is_better ? comparison.second_wins : comparison.first_wins, comparison.ties,
          reportNumber(comparison.wilcoxon.p_value),
          needed == std::numeric_limits<int>::max() ? std::string("∞") : std::to_string(needed));
    } catch (const std::invalid_argument& error) {
      report += fmt::format("| {} | {} | ({}) | | | | | | |\n", name, first.size(), error.what());
    }
  }
  return report + "\n";
}

// Each failed or missing run with its overrides and the end of its stderr.
std::string failedRuns(const std::vector<RunSpec>& runs, const StudyResults& results) {
  std::string report = "## Failed and missing runs\n\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunOutcome& outcome = results.outcomes[i];
    if (outcome.status == "ok") continue;
    std::string overrides = runs[i].arm.empty() ? "" : "arm " + runs[i].arm;
    for (const auto& [key, value] : overridesOf(runs[i]))
      overrides += (overrides.empty() ? "" : ", ") + key + "=" + value;
    report += fmt::format("- `{}` ({}, exit code {}): {}\n", runs[i].id, outcome.status,
                          outcome.exit_code,
                          overrides.empty() ? std::string("the scene as it is") : overrides);
    if (!outcome.stderr_tail.empty()) {
      report += "\n  ```\n";
      std::istringstream lines(outcome.stderr_tail);
      for (std::string line; std::getline(lines, line);) report += "  " + line + "\n";
      report += "  ```\n";
    }
  }
  return report + "\n";
}

}  // namespace

const std::vector<std::string>& reportMetrics() {
  static const std::vector<std::string> metrics = {"distance_per_agent_at_99_m",
                                                   "t99_s",
                                                   "distance_per_agent_at_90_m",
                                                   "t90_s",
                                                   "distance_m.total",
                                                   "mean_distance_per_agent_m",
                                                   "sim_time_s",
                                                   "work_balance",
                                                   "idle_time_s.mean",
                                                   "coverage_F",
                                                   "coverage_A",
                                                   "map_error_F",
                                                   "elevated_precision",
                                                   "elevated_recall",
                                                   "collisions",
                                                   "collisions_static",
                                                   "collisions_robot",
                                                   "safety_stops"};
  return metrics;
}

bool higherIsBetter(const std::string& metric) {
  return metric.rfind("coverage", 0) == 0 || metric == "work_balance" ||
         metric == "elevated_precision" || metric == "elevated_recall";
}

std::string reportNumber(double value) {
  if (std::isnan(value)) return "n/a";
  return fmt::format("{:.4g}", value);
}

std::string reportMarkdown(const Plan& plan, const std::vector<RunSpec>& runs,
                           const StudyResults& results) {
  const std::vector<std::string> arms = armNames(plan);
  const bool compared = arms.size() > 1;
  const Cells cells = cellsOf(plan, runs, results);
  std::string report = reportHeader(plan, runs, results, arms);
  for (const std::string& title : cells.order) {
    const Cell& cell = cells.by_title.at(title);
    report += "## " + title + "\n\n";
    report += armTable(cell, results, arms);
    if (!compared || !cell.by_arm.count(arms.front())) continue;
    const auto& reference = cell.by_arm.at(arms.front());
    for (std::size_t b = 1; b < arms.size(); ++b) {
      if (!cell.by_arm.count(arms[b])) continue;
      report += pairedTable(reference, cell.by_arm.at(arms[b]), arms.front(), arms[b], results);
    }
  }
  bool all_ok = true;
  for (const RunOutcome& outcome : results.outcomes) all_ok = all_ok && outcome.status == "ok";
  if (!all_ok) report += failedRuns(runs, results);
  return report;
}

}  // namespace ugvmav::tools::study
