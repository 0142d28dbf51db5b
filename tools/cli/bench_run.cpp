// `ugvmav bench run`: real-time factor of whole explorations, on one core and on all cores, and
// the distributed mode (teams) against the centralized one in distance and compute time (the
// paper's Fig. 5).
#include <fmt/format.h>
#include <sched.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "planner/exploration.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {
namespace {

struct Figures {
  double sim_time = 0.0, wall = 0.0;
  bool completed = false;
  double distance = 0.0;    // m, all agents
  double compute_ms = 0.0;  // Σ of the planning iterations' compute time
  int iterations = 0, partition_events = 0, merge_events = 0;
  double integration_wait = 0.0;  // s the main thread waited for the maps (several threads)
  /// Wall-clock s by phase (names as printed), in the order printed; their rest is "other".
  std::vector<std::pair<std::string, double>> phases;
  double rtf() const { return wall > 0.0 ? sim_time / wall : 0.0; }
  double computePerIteration() const { return iterations ? compute_ms / iterations : 0.0; }
};

// One exploration with the IP allocator, centralized or distributed, its sensors measuring on
// `threads` threads.
Figures explore(const LoadedScene& loaded, double max_sim_time, bool distributed, int threads) {
  planner::PlannerConfig config = loaded.planner;
  config.exploration.max_sim_time = max_sim_time;
  config.teams.distributed = distributed;
  config.exploration.allocator = planner::AllocatorKind::Ip;
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<planner::Exploration> built;
  try {
    built = std::make_unique<planner::Exploration>(loaded.scene, loaded.sensors, config,
                                                   loaded.fleet, world::defaultRayCasterBackend());
  } catch (const std::invalid_argument& invalid) {
    throw InputError(loaded.scene.source_file.string() + ": " + invalid.what());
  }
  planner::Exploration& exploration = *built;
  exploration.setThreads(threads);
  Figures figures;
  figures.completed = exploration.run() == planner::StopReason::Completed;
  figures.sim_time = exploration.simTime();
  figures.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  figures.integration_wait = exploration.integrationWait();
  for (const auto& agent : exploration.fleet().agents())
    figures.distance += agent->state().distance.total();
  planner::IterationTimes planning;
  for (const planner::IterationRecord& record : exploration.iterations()) {
    figures.compute_ms += record.times.total();
    planning.frontiers += record.times.frontiers;
    planning.distances += record.times.distances;
    planning.visibility += record.times.visibility;
    planning.allocation += record.times.allocation;
    planning.partitioning += record.times.partitioning;
  }
  const robots::FleetTiming& fleet = exploration.fleet().timing();
  figures.phases = {{"physics", fleet.physics},
                    {"control and safety", fleet.control},
                    {"sensors (ray casting, noise)", fleet.sensing},
                    {"LRF into the grid", fleet.observers[0]},
                    {"marker fixes", fleet.observers[1]},
                    {"sonar into the elevated map", fleet.observers[2]},
                    {"depth into the aerial map", fleet.observers[3]},
                    {"frontiers", planning.frontiers / 1000.0},
                    {"distances", planning.distances / 1000.0},
                    {"visibility", planning.visibility / 1000.0},
                    {"allocation", planning.allocation / 1000.0},
                    {"partitioning", planning.partitioning / 1000.0}};
  double known = 0.0;
  for (const auto& phase : figures.phases) known += phase.second;
  figures.phases.emplace_back("other", std::max(0.0, figures.wall - known));
  figures.iterations = static_cast<int>(exploration.iterations().size());
  if (!exploration.iterations().empty()) {
    figures.partition_events = exploration.iterations().back().partition_events;
    figures.merge_events = exploration.iterations().back().merge_events;
  }
  return figures;
}

}  // namespace

int runBenchRun(const BenchRunOptions& options) {
  checkMaxSimTime(options.max_sim_time);
  if (options.scene_files.empty()) throw InputError("scenes: give at least one scene file");
  std::vector<LoadedScene> scenes;
  for (const std::string& file : options.scene_files) scenes.push_back(loadScene(file));
  cpu_set_t all;
  CPU_ZERO(&all);
  if (sched_getaffinity(0, sizeof(all), &all) != 0)
    throw std::runtime_error("cannot read the process's CPU affinity");
  int first = 0;
  while (first < CPU_SETSIZE && !CPU_ISSET(first, &all)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  nlohmann::json json = nlohmann::json::object();
  for (const LoadedScene& loaded : scenes) {
    // All cores first (with as many sensor threads), then pinned to one core with one thread.
    const int cores = CPU_COUNT(&all);
    const Figures many = explore(loaded, options.max_sim_time, false, cores);
    const Figures teams = explore(loaded, options.max_sim_time, true, cores);
    if (sched_setaffinity(0, sizeof(one), &one) != 0)
      throw std::runtime_error("cannot pin the process to one core");
    const Figures single = explore(loaded, options.max_sim_time, false, 1);
    sched_setaffinity(0, sizeof(all), &all);
    // The same run on any number of threads: the two must agree exactly.
    const bool identical = single.sim_time == many.sim_time && single.distance == many.distance &&
                           single.iterations == many.iterations;
    auto ratio = [](double a, double b) { return b > 0.0 ? a / b : 0.0; };
    auto phases = [](const Figures& f) {
      nlohmann::json object = nlohmann::json::object();
      for (const auto& phase : f.phases) object[phase.first] = phase.second;
      return object;
    };
    auto mode = [](const Figures& f) {
      return nlohmann::json{{"completed", f.completed},
                            {"sim_time_s", f.sim_time},
                            {"distance_m", f.distance},
                            {"compute_ms", f.compute_ms},
                            {"iterations", f.iterations},
                            {"compute_ms_per_iteration", f.computePerIteration()},
                            {"partition_events", f.partition_events},
                            {"merge_events", f.merge_events}};
    };
    json[loaded.scene.name] = {{"rtf_1core", single.rtf()},
                               {"rtf_all", many.rtf()},
                               {"completed", single.completed && many.completed},
                               {"sim_time_s", single.sim_time},
                               {"wall_1core_s", single.wall},
                               {"wall_all_s", many.wall},
                               {"cores", cores},
                               {"speedup_all", ratio(single.wall, many.wall)},
                               {"integration_wait_all_s", many.integration_wait},
                               {"identical_on_all_cores", identical},
                               {"centralized", mode(many)},
                               {"distributed", mode(teams)},
                               {"distance_ratio", ratio(teams.distance, many.distance)},
                               {"compute_ratio", ratio(teams.compute_ms, many.compute_ms)},
                               {"phases_1core_s", phases(single)},
                               {"compute_per_iteration_ratio",
                                ratio(teams.computePerIteration(), many.computePerIteration())}};
    if (!options.json) {
      std::cout << fmt::format(
          "{}: {:.0f} s simulated, {}: {:.1f}x real time on one core ({:.1f} s), {:.1f}x on {} "
          "cores ({:.1f} s, {:.2f}x faster, {:.1f} s of it waiting for the maps' integration; "
          "results {})\n",
          loaded.scene.name, single.sim_time, single.completed ? "completed" : "not completed",
          single.rtf(), single.wall, many.rtf(), cores, many.wall, ratio(single.wall, many.wall),
          many.integration_wait, identical ? "identical" : "DIFFERENT");
      std::string shares;
      for (const auto& phase : single.phases)
        shares += fmt::format("{}{} {:.0f} %", shares.empty() ? "" : ", ", phase.first,
                              100.0 * ratio(phase.second, single.wall));
      std::cout << fmt::format("{}: one core's time by phase: {}\n", loaded.scene.name, shares);
      std::cout << fmt::format(
          "{}: distributed vs centralized: distance {:.1f} / {:.1f} m = {:.2f}x, compute {:.0f} / "
          "{:.0f} ms = {:.2f}x ({:.1f} / {:.1f} ms per iteration), {} splits, {} merges, {}\n",
          loaded.scene.name, teams.distance, many.distance, ratio(teams.distance, many.distance),
          teams.compute_ms, many.compute_ms, ratio(teams.compute_ms, many.compute_ms),
          teams.computePerIteration(), many.computePerIteration(), teams.partition_events,
          teams.merge_events, teams.completed ? "completed" : "not completed");
    }
  }
  if (options.json) std::cout << json.dump(2) << "\n";
  return kExitOk;
}

}  // namespace ugvmav::tools
