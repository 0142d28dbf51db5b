// `ugvmav study`: see study_command.hpp and docs/studies.md.
#include "tools/cli/study_command.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "tools/cli/cli_common.hpp"
#include "tools/study/plan.hpp"
#include "tools/study/statistics.hpp"
#include "world/atomic_file.hpp"
#include "world/random.hpp"

extern char** environ;

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;
using study::Plan;
using study::RunSpec;

volatile sig_atomic_t g_study_stop = 0;

void onStopSignal(int) { g_study_stop = 1; }

// SIGINT / SIGTERM set g_study_stop while it lives (no SA_RESTART: waits wake up).
struct StopSignals {
  struct sigaction old_int {
  }, old_term{};
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int);
    sigaction(SIGTERM, &action, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

std::string readText(const fs::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

// The last `count` lines of text.
std::string lastLines(const std::string& text, int count) {
  std::size_t end = text.size();
  while (end > 0 && text[end - 1] == '\n') --end;
  std::size_t start = end;
  for (int seen = 0; start > 0; --start)
    if (text[start - 1] == '\n' && ++seen == count) break;
  return text.substr(start, end - start);
}

// A POSIX shell word: single-quoted unless it is plainly safe.
std::string shellQuote(const std::string& word) {
  const bool safe = !word.empty() && word.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789_-./=:,+@%") == std::string::npos;
  if (safe) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// The summary keys every finished run writes.
const std::vector<std::string> kSummaryKeys = {"sim_time_s",  "coverage_F", "coverage_A",
                                               "map_error_F", "distance_m", "collisions",
                                               "stop_reason", "timing"};

// The summary of a finished (not interrupted) run, or null.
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

// Numeric and boolean values of a summary, nested objects flattened with dots.
void flatten(const nlohmann::json& node, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten(*it, key, out);
    else if (it->is_boolean())
      out[key] = it->get<bool>() ? "true" : "false";
    else if (it->is_number())
      out[key] = it->dump();
  }
}

// --- starts: close / far --------------------------------------------------------------------

// The centre of close starts: the scene's first UGV (else the middle of the world).
Eigen::Vector2d startCentre(const world::Scene& scene) {
  for (const world::RobotSpec& robot : scene.robots)
    if (robot.type == world::RobotType::Ugv) return robot.position;
  return 0.5 * (scene.bounds_min + scene.bounds_max);
}

// One drawn UGV+MAV pair as `robots` list entries (ugvN, mavN 0.6 m to the UGV's left): the
// UGV within 3 m of `centre` (close) or anywhere in the world's rectangle (far).
std::string drawPair(const world::Scene& scene, const std::string& starts,
                     const Eigen::Vector2d& centre, int pair, world::Rng& rng) {
  Eigen::Vector2d position;
  if (starts == "close") {
    const double radius = 3.0 * std::sqrt(rng.uniform()), angle = 2.0 * M_PI * rng.uniform();
    position = centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  } else {
    position = scene.bounds_min + Eigen::Vector2d(rng.uniform(), rng.uniform())
                                      .cwiseProduct(scene.bounds_max - scene.bounds_min);
  }
  const double yaw = 2.0 * M_PI * rng.uniform() - M_PI;
  const Eigen::Vector2d mav = position + 0.6 * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  const double yaw_deg = std::round(yaw * 180.0 / M_PI);
  return fmt::format(
      "{{name: ugv{}, type: ugv, pose: [{:.2f}, {:.2f}, {}]}}, "
      "{{name: mav{}, type: mav, pose: [{:.2f}, {:.2f}, {}], partner: ugv{}}}",
      pair, position.x(), position.y(), yaw_deg, pair, mav.x(), mav.y(), yaw_deg, pair);
}

// --- the study -------------------------------------------------------------------------------

struct Study {
  Plan plan;
  std::vector<RunSpec> runs;
  std::map<std::string, std::string> robots;  ///< "scene|fleet|start" -> robots override value
  fs::path out;                               ///< study folder, absolute

  std::string robotsKey(const RunSpec& run) const {
    return fmt::format("{}|{}|{}", run.scene_index, run.fleet_size, run.start);
  }
  // The arguments after `ugvmav` of a run.
  std::vector<std::string> arguments(const RunSpec& run) const {
    std::vector<std::string> args = {"run",
                                     plan.scenes[run.scene_index].string(),
                                     "--out",
                                     (out / "runs" / run.id).string(),
                                     "--quiet",
                                     "--seed",
                                     std::to_string(run.seed),
                                     "--allocator",
                                     study::allocatorOf(run),
                                     "--max-sim-time",
                                     fmt::format("{}", plan.max_sim_time)};
    for (const std::string& set : study::setOptions(run)) {
      args.push_back("--set");
      args.push_back(set);
    }
    if (run.fleet_size > 0) {
      args.push_back("--set");
      args.push_back("robots=" + robots.at(robotsKey(run)));
    }
    return args;
  }
};

// The scene --set options of one grid cell (the allocator left out).
std::vector<std::string> sceneSets(const RunSpec& run) { return study::setOptions(run); }

// Loads each scene with each override combination the runs use, as `ugvmav run` will; a
// problem is reported at the plan line of the key it concerns.
void checkOverrides(Study& study) {
  const Plan& plan = study.plan;
  std::vector<world::SceneDiagnostic> problems;
  std::set<std::string> checked;
  auto mapped = [&](const world::SceneDiagnostic& diagnostic, const RunSpec& run) {
    world::SceneDiagnostic out = diagnostic;
    const std::string scene = plan.scenes[run.scene_index].filename().string();
    if (diagnostic.line == 0 && diagnostic.file.rfind("--set ", 0) == 0) {
      const std::string option = diagnostic.file.substr(6);
      const std::string key = option.substr(0, option.find('='));
      out.file = plan.file.string();
      // The arm that set the key, else the grid or sweep that varies it.
      std::string section = "grid";
      out.line = 0;
      for (const study::Arm& arm : plan.arms)
        if (arm.name == run.arm)
          for (const auto& entry : arm.values)
            if (entry.first == key) {
              out.line = arm.line;
              section = "arms: " + arm.name;
            }
      if (out.line == 0) {
        out.line = study::lineOfKey(plan, key);
        for (const auto& sweep : plan.sweeps)
          for (const study::GridAxis& axis : sweep)
            if (axis.key == key) section = "sweeps";
      }
      if (out.line == 0) out.line = plan.line_of_starts ? plan.line_of_starts : 1;
      out.message = section + ": " + option + ": " + diagnostic.message + " (scene " + scene + ")";
    } else {
      out.file = plan.file.string();
      out.line = plan.scene_lines[run.scene_index];
      out.message = "scenes: " + diagnostic.str();
    }
    return out;
  };
  for (const RunSpec& run : study.runs) {
    const std::vector<std::string> sets = sceneSets(run);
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
        problems.push_back(mapped(diagnostic, run));
    } catch (const InputError& error) {
      problems.push_back({plan.file.string(), 1, std::string("grid: ") + error.what()});
    }
  }
  if (!problems.empty()) throw world::SceneError(problems);
  if (plan.fleet_sizes.empty()) return;
  // Draws each (scene, fleet size, start) configuration until the scene accepts it.
  for (const RunSpec& run : study.runs) {
    const std::string key = study.robotsKey(run);
    if (study.robots.count(key)) continue;
    const fs::path& scene_file = plan.scenes[run.scene_index];
    const LoadedScene base = loadScene(scene_file.string(), sceneSets(run));
    world::Rng rng = world::Rng::stream(
        std::stoull(study::fnv1aHex(scene_file.filename().string()), nullptr, 16),
        "study_starts_" + plan.starts, fmt::format("{}_{}", run.fleet_size, run.start));
    // Pair by pair: each drawn until the scene accepts it beside the pairs before it (up to
    // 500 tries); a configuration that gets stuck is drawn again from its first pair.
    const Eigen::Vector2d centre = startCentre(base.scene);
    bool found = false;
    for (int restart = 0; restart < 20 && !found; ++restart) {
      std::string placed;
      int pair = 1;
      for (; pair <= run.fleet_size; ++pair) {
        bool accepted = false;
        for (int attempt = 0; attempt < 500 && !accepted; ++attempt) {
          const std::string candidate = (placed.empty() ? "" : placed + ", ") +
                                        drawPair(base.scene, plan.starts, centre, pair, rng);
          std::vector<std::string> sets = sceneSets(run);
          sets.push_back("robots=[" + candidate + "]");
          try {
            loadScene(scene_file.string(), sets);
            placed = candidate;
            accepted = true;
          } catch (const world::SceneError&) {
          }
        }
        if (!accepted) break;
      }
      if (pair > run.fleet_size) {
        study.robots[key] = "[" + placed + "]";
        found = true;
      }
    }
    if (!found)
      throw world::SceneError(
          {{plan.file.string(), plan.line_of_fleet_sizes,
            fmt::format("fleet_sizes: no valid start of {} pairs ({}) found in scene {} (pair by "
                        "pair, 500 tries each, 20 restarts)",
                        run.fleet_size, plan.starts, scene_file.filename().string())}});
  }
}

// What became of one run.
struct Outcome {
  std::string status = "missing";  ///< ok, failed or missing
  int exit_code = -1;              ///< -1: unknown
  std::string stderr_tail;
  nlohmann::json summary;
};

Outcome outcomeOf(const fs::path& run_directory) {
  Outcome outcome;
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

// Metrics summarised in report.md (lower is better for the win counts).
const std::vector<std::string> kReportMetrics = {"distance_per_agent_at_99_m",
                                                 "t99_s",
                                                 "distance_per_agent_at_90_m",
                                                 "t90_s",
                                                 "distance_m.total",
                                                 "mean_distance_per_agent_m",
                                                 "sim_time_s",
                                                 "coverage_F",
                                                 "coverage_A",
                                                 "map_error_F",
                                                 "collisions"};

std::string number(double value) {
  if (std::isnan(value)) return "n/a";
  return fmt::format("{:.4g}", value);
}

void writeResults(const Study& study, const fs::path& out) {
  const Plan& plan = study.plan;
  std::vector<Outcome> outcomes;
  std::vector<std::map<std::string, std::string>> metrics;
  std::set<std::string> metric_names;
  // Summary values already in a fixed column (the seed) are not repeated.
  std::set<std::string> fixed_columns = {"run_id",     "status", "exit_code", "scene",
                                         "fleet_size", "start",  "seed"};
  const std::vector<std::string> keys = study::overrideKeys(plan);
  fixed_columns.insert(keys.begin(), keys.end());
  if (!plan.arms.empty()) fixed_columns.insert("arm");
  for (const RunSpec& run : study.runs) {
    outcomes.push_back(outcomeOf(out / "runs" / run.id));
    Outcome& outcome = outcomes.back();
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
    if (outcomes.back().status == "ok") flatten(outcomes.back().summary, "", flat);
    for (const auto& entry : flat)
      if (!fixed_columns.count(entry.first)) metric_names.insert(entry.first);
    metrics.push_back(std::move(flat));
  }
  // results.csv
  std::string csv = "run_id,status,exit_code,scene,fleet_size,start,seed";
  if (!plan.arms.empty()) csv += ",arm";
  for (const std::string& key : keys) csv += "," + csvField(key);
  for (const std::string& name : metric_names) csv += "," + csvField(name);
  csv += "\n";
  for (std::size_t i = 0; i < study.runs.size(); ++i) {
    const RunSpec& run = study.runs[i];
    csv += fmt::format("{},{},{},{},{},{},{}", run.id, outcomes[i].status, outcomes[i].exit_code,
                       csvField(plan.scenes[run.scene_index].filename().string()), run.fleet_size,
                       run.start, run.seed);
    if (!plan.arms.empty()) csv += "," + csvField(run.arm);
    for (const std::string& key : keys) csv += "," + csvField(study::valueOf(run, key));
    for (const std::string& name : metric_names) {
      const auto found = metrics[i].find(name);
      csv += "," + (found == metrics[i].end() ? std::string() : found->second);
    }
    csv += "\n";
  }
  world::writeFileAtomically(out / "results.csv", csv);

  // report.md: cells are everything but the compared key and start / seed.
  const std::vector<std::string> arms = study::armNames(plan);
  const bool compared = arms.size() > 1;
  struct Cell {
    std::string title;
    std::map<std::string, std::map<std::string, std::size_t>> by_arm;  ///< arm -> pair -> run
  };
  std::vector<std::string> cell_order;
  std::map<std::string, Cell> cells;
  for (std::size_t i = 0; i < study.runs.size(); ++i) {
    const RunSpec& run = study.runs[i];
    std::string title = plan.scenes[run.scene_index].filename().string();
    if (run.fleet_size > 0) title += fmt::format(", {} pairs", run.fleet_size);
    const std::string arm = study::armOf(plan, run);
    for (const auto& [key, value] : run.values)
      if (key != plan.compare) title += ", " + key + "=" + value;
    if (!cells.count(title)) cell_order.push_back(title);
    Cell& cell = cells[title];
    cell.title = title;
    if (outcomes[i].status == "ok") cell.by_arm[arm][fmt::format("{}|{}", run.start, run.seed)] = i;
  }
  auto metricOf = [&](std::size_t run, const std::string& name) {
    const auto found = metrics[run].find(name);
    if (found == metrics[run].end()) return std::nan("");
    if (found->second == "true") return 1.0;
    if (found->second == "false") return 0.0;
    return std::stod(found->second);
  };
  std::string report = "# Study " + plan.name + "\n\n";
  int ok = 0, failed = 0, missing = 0;
  for (const Outcome& outcome : outcomes)
    (outcome.status == "ok" ? ok : outcome.status == "failed" ? failed : missing)++;
  report += fmt::format(
      "Plan: `{}`. Runs: {} ({} ok, {} failed, {} missing). Simulated time at "
      "most {} s per run.\n\n",
      plan.file.string(), study.runs.size(), ok, failed, missing, plan.max_sim_time);
  if (compared)
    report += fmt::format(
        "Compared: `{}`; reference arm A = `{}` (the plan's first arm or value). Pairs share the "
        "scene, the other overrides, the fleet size, the start configuration and the seed. "
        "Ratios are B / A per pair; a pair's win goes to the better value (the higher for "
        "coverage, the lower for everything else: distance, time, map error, collisions). "
        "p: two-sided "
        "Wilcoxon signed-rank. Pairs needed: for a paired test at alpha 0.05 with power 0.8 "
        "to detect a difference of the observed mean size.\n\n",
        plan.arms.empty() ? plan.compare : std::string("arms"), arms.front());
  for (const study::Arm& arm : plan.arms) {
    std::string text;
    for (const auto& [key, value] : arm.values)
      text += (text.empty() ? "" : ", ") + key + "=" + value;
    report += fmt::format("- arm `{}`: {}\n", arm.name, text.empty() ? "the scene as it is" : text);
  }
  if (!plan.arms.empty()) report += "\n";
  for (const std::string& title : cell_order) {
    const Cell& cell = cells.at(title);
    report += "## " + title + "\n\n";
    report += "| metric |";
    for (const std::string& arm : arms)
      report += " " + (arm.empty() ? "all" : arm) + " (n, mean ± std) |";
    report += "\n|---|";
    for (std::size_t a = 0; a < arms.size(); ++a) report += "---|";
    report += "\n";
    for (const std::string& name : kReportMetrics) {
      report += "| " + name + " |";
      for (const std::string& arm : arms) {
        std::vector<double> values;
        if (cell.by_arm.count(arm))
          for (const auto& entry : cell.by_arm.at(arm)) {
            const double value = metricOf(entry.second, name);
            if (std::isfinite(value)) values.push_back(value);
          }
        if (values.empty()) {
          report += " 0 |";
          continue;
        }
        const study::Summary summary = study::summarize(values);
        report += fmt::format(" {}, {} ± {} |", summary.count, number(summary.mean),
                              number(summary.standard_deviation));
      }
      report += "\n";
    }
    report += "\n";
    if (!compared || !cell.by_arm.count(arms.front())) continue;
    const auto& reference = cell.by_arm.at(arms.front());
    for (std::size_t b = 1; b < arms.size(); ++b) {
      if (!cell.by_arm.count(arms[b])) continue;
      const auto& other = cell.by_arm.at(arms[b]);
      report += fmt::format("Paired, B = `{}` vs A = `{}`:\n\n", arms[b], arms.front());
      report +=
          "| metric | pairs | mean ratio B/A [95% CI] | median ratio | wins A | wins B | "
          "ties | Wilcoxon p | pairs needed |\n|---|---|---|---|---|---|---|---|---|\n";
      for (const std::string& name : kReportMetrics) {
        std::vector<double> first, second, differences;
        for (const auto& [pair, run] : reference) {
          const auto match = other.find(pair);
          if (match == other.end()) continue;
          const double a = metricOf(run, name), bb = metricOf(match->second, name);
          if (!std::isfinite(a) || !std::isfinite(bb)) continue;
          first.push_back(bb);
          second.push_back(a);
          differences.push_back(bb - a);
        }
        if (first.empty()) continue;
        try {
          const study::PairedComparison comparison = study::comparePaired(first, second);
          // Coverage: the higher value wins; everything else: the lower.
          const bool higher_is_better = name.rfind("coverage", 0) == 0;
          const study::Summary spread = study::summarize(differences);
          const int needed = study::pairsNeeded(spread.mean, spread.standard_deviation);
          report += fmt::format(
              "| {} | {} | {} [{}, {}] | {} | {} | {} | {} | {} | {} |\n", name, comparison.pairs,
              number(comparison.mean_ratio.mean), number(comparison.mean_ratio.lower),
              number(comparison.mean_ratio.upper), number(comparison.median_ratio),
              higher_is_better ? comparison.first_wins : comparison.second_wins,
              higher_is_better ? comparison.second_wins : comparison.first_wins, comparison.ties,
              number(comparison.wilcoxon.p_value),
              needed == std::numeric_limits<int>::max() ? std::string("∞")
                                                        : std::to_string(needed));
        } catch (const std::invalid_argument& error) {
          report +=
              fmt::format("| {} | {} | ({}) | | | | | | |\n", name, first.size(), error.what());
        }
      }
      report += "\n";
    }
  }
  if (failed + missing > 0) {
    report += "## Failed and missing runs\n\n";
    for (std::size_t i = 0; i < study.runs.size(); ++i) {
      if (outcomes[i].status == "ok") continue;
      report += fmt::format("- `{}` ({}, exit code {}): {}\n", study.runs[i].id, outcomes[i].status,
                            outcomes[i].exit_code, [&] {
                              std::string text =
                                  study.runs[i].arm.empty() ? "" : "arm " + study.runs[i].arm;
                              for (const auto& [key, value] : study::overridesOf(study.runs[i]))
                                text += (text.empty() ? "" : ", ") + key + "=" + value;
                              return text.empty() ? std::string("the scene as it is") : text;
                            }());
      if (!outcomes[i].stderr_tail.empty()) {
        report += "\n  ```\n";
        std::istringstream lines(outcomes[i].stderr_tail);
        for (std::string line; std::getline(lines, line);) report += "  " + line + "\n";
        report += "  ```\n";
      }
    }
    report += "\n";
  }
  world::writeFileAtomically(out / "report.md", report);
}

// Runs the pending runs on `workers` child processes; false when interrupted.
bool runPool(const Study& study, const std::vector<std::size_t>& pending, int workers, bool quiet,
             int* failures) {
  const StopSignals signals;
  g_study_stop = 0;
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  const auto started = std::chrono::steady_clock::now();
  auto progress = [&] {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta =
        done ? elapsed / static_cast<double>(done) * static_cast<double>(pending.size() - done)
             : 0.0;
    if (quiet) return;
    std::cerr << fmt::format("study: {}/{} done, {} failed, ETA {}:{:02}\n", done, pending.size(),
                             *failures, static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  };
  // Stops and reaps every running child (a signal during the wait does not leave one behind).
  const auto stopChildren = [&] {
    for (const auto& child : running) kill(child.first, SIGTERM);
    for (const auto& child : running)
      while (waitpid(child.first, nullptr, 0) < 0 && errno == EINTR) {
      }
  };
  // Any error (a folder, a spawn, a record that cannot be written) leaves no child running.
  try {
    while (next < pending.size() || !running.empty()) {
      if (g_study_stop) {
        stopChildren();
        std::cerr << "study: interrupted; " << running.size()
                  << " runs stopped (--resume runs them again)\n";
        return false;
      }
      while (next < pending.size() && static_cast<int>(running.size()) < workers) {
        const RunSpec& run = study.runs[pending[next]];
        const fs::path directory = study.out / "runs" / run.id;
        fs::create_directories(directory);
        fs::remove(directory / "status.json");
        // A rerun's outcome is its own, never an old summary's (only a file is removed).
        if (std::error_code ignored; fs::is_regular_file(directory / "summary.json", ignored))
          fs::remove(directory / "summary.json");
        const std::vector<std::string> args = study.arguments(run);
        std::vector<char*> argv;
        std::string program = self;
        argv.push_back(program.data());
        std::vector<std::string> copies = args;
        for (std::string& arg : copies) argv.push_back(arg.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
        posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
        const std::string stderr_file = (directory / "stderr.txt").string();
        posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawnattr_t attributes;
        posix_spawnattr_init(&attributes);
        sigset_t defaults;
        sigemptyset(&defaults);
        sigaddset(&defaults, SIGINT);
        sigaddset(&defaults, SIGTERM);
        posix_spawnattr_setsigdefault(&attributes, &defaults);
        posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
        pid_t pid = 0;
        const int error =
            posix_spawn(&pid, self.c_str(), &actions, &attributes, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        posix_spawnattr_destroy(&attributes);
        if (error != 0)
          throw std::runtime_error("cannot start " + self + ": " + std::strerror(error));
        running[pid] = pending[next];
        ++next;
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      const auto found = running.find(pid);
      if (found == running.end()) continue;
      const RunSpec& run = study.runs[found->second];
      running.erase(found);
      const fs::path directory = study.out / "runs" / run.id;
      const int exit_code = WIFEXITED(status) ? WEXITSTATUS(status)
                                              : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
      if (g_study_stop) continue;  // a run ended by the stop itself is not recorded
      const bool ok = exit_code == 0 && !completeSummary(directory).is_null();
      if (!ok) ++*failures;
      const nlohmann::json record = {
          {"run_id", run.id},
          {"status", ok ? "ok" : "failed"},
          {"exit_code", exit_code},
          {"stderr_tail", lastLines(readText(directory / "stderr.txt"), 20)}};
      world::writeFileAtomically(directory / "status.json", record.dump(2) + "\n");
      ++done;
      progress();
    }
  } catch (...) {
    stopChildren();
    throw;
  }
  return true;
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

int runStudy(const StudyOptions& options) {
  options.validate();
  Study study;
  study.plan = study::loadPlan(options.plan_file);
  study.plan.validate();
  study.runs = study::expandPlan(study.plan);
  checkOverrides(study);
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
    world::writeFileAtomically(study.out / "plan.yaml", readText(study.plan.file));
    writeResults(study, study.out);
    return kExitOk;
  }
  if (!options.emit_jobs.empty()) {
    const fs::path jobs_folder = fs::absolute(options.emit_jobs).parent_path();
    if (!fs::is_directory(jobs_folder, error))
      throw InputError("--emit-jobs: folder " + jobs_folder.string() + " does not exist");
    if (fs::is_directory(options.emit_jobs, error))
      throw InputError("--emit-jobs: " + options.emit_jobs + " is a folder");
  }
  if (options.collect.empty() && fs::exists(study.out, error) &&
      !fs::is_directory(study.out, error))
    throw InputError("--out: " + study.out.string() + " exists and is not a folder");

  if (!options.emit_jobs.empty()) {
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    std::string jobs;
    for (const RunSpec& run : study.runs) {
      const fs::path directory = study.out / "runs" / run.id;
      std::string command =
          "mkdir -p " + shellQuote(directory.string()) + " && " + shellQuote(self);
      for (const std::string& arg : study.arguments(run)) command += " " + shellQuote(arg);
      command += " 2> " + shellQuote((directory / "stderr.txt").string()) +
                 "; code=$?; echo $code > " + shellQuote((directory / "exit_code").string()) +
                 "; exit $code";
      jobs += command + "\n";
    }
    world::writeFileAtomically(options.emit_jobs, jobs);
    std::cerr << fmt::format(
        "study: {} jobs written to {}; gather them with ugvmav study {} "
        "--collect {}\n",
        study.runs.size(), options.emit_jobs, options.plan_file, study.out.string());
    return kExitOk;
  }

  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < study.runs.size(); ++i)
    if (!options.resume) {
      pending.push_back(i);
    } else {
      // Complete, and made with this plan's time limit (the id does not hash it).
      const nlohmann::json summary = completeSummary(study.out / "runs" / study.runs[i].id);
      if (summary.is_null() || summary.value("max_sim_time_s", -1.0) != study.plan.max_sim_time)
        pending.push_back(i);
    }
  fs::create_directories(study.out / "runs");
  world::writeFileAtomically(study.out / "plan.yaml", readText(study.plan.file));
  if (options.resume && !options.quiet)
    std::cerr << fmt::format("study: {} of {} runs already complete, {} to run\n",
                             study.runs.size() - pending.size(), study.runs.size(), pending.size());
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int workers = options.workers > 0 ? options.workers : static_cast<int>(cores);
  int failures = 0;
  const bool finished = runPool(study, pending, workers, options.quiet, &failures);
  writeResults(study, study.out);
  if (!finished) return kExitFailure;
  if (!options.quiet)
    std::cerr << fmt::format("study: {} runs, {} failed; results in {}\n", study.runs.size(),
                             failures, study.out.string());
  return failures == 0 ? kExitOk : kExitFailure;
}

}  // namespace ugvmav::tools
