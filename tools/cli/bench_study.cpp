// `ugvmav bench study`: a fixed small study (office_1, the scene's robots, 60 s of simulation,
// two seeds per core) run on one worker and on all workers; prints the speed-up of the local pool
// and whether both gave the same results. With --protocol PLAN: one sample run per cell of the
// plan and the plan's projected wall time.
#include <fmt/format.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tools/cli/bench_command.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/stop_signal.hpp"
#include "tools/cli/study_command.hpp"
#include "tools/study/plan.hpp"
#include "tools/study/pool.hpp"
#include "tools/study/results.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;

// results.csv without its wall-clock (timing.*) columns: what must not depend on the pool.
std::string deterministicResults(const fs::path& file) {
  std::ifstream stream(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(stream, line);) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream cells(line);
    while (std::getline(cells, field, ',')) fields.push_back(field);
    rows.push_back(std::move(fields));
  }
  if (rows.empty()) return "";
  std::string text;
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size() && c < rows[0].size(); ++c)
      if (rows[0][c].rfind("timing.", 0) != 0) text += row[c] + ",";
    text += "\n";
  }
  return text;
}

// Runs the study on `workers` workers into `out`; wall-clock seconds.
double timedStudy(const fs::path& plan, const fs::path& out, int workers) {
  StudyOptions options;
  options.plan_file = plan.string();
  options.out = out.string();
  options.workers = workers;
  options.quiet = true;
  const auto start = std::chrono::steady_clock::now();
  const int code = runStudy(options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (code != kExitOk)
    throw std::runtime_error(
        fmt::format("bench study: the study on {} workers failed (run with --keep to see {})",
                    workers, (out / "report.md").string()));
  return seconds;
}

// The benchmark's temporary folder (mkdtemp's template): made at once, removed when it goes
// unless kept (--keep), and then named on stderr.
class ScratchFolder {
 public:
  explicit ScratchFolder(bool keep) : keep_(keep) {
    std::string name = (fs::temp_directory_path() / "ugvmav-bench-study-XXXXXX").string();
    if (!mkdtemp(name.data()))
      throw std::runtime_error("bench study: cannot make a temporary folder in " +
                               fs::temp_directory_path().string());
    path_ = name;
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() {
    if (keep_) {
      std::cerr << "bench study: runs kept in " << path_.string() << "\n";
    } else {
      std::error_code ignored;
      fs::remove_all(path_, ignored);
    }
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool keep_;
};

// The runs of a protocol that cost alike: one scene, one fleet size (and one arm with
// --all-arms); the first of them is run as the cell's sample.
struct ProtocolCell {
  std::size_t sample = 0;  // index into the study's runs
  int runs = 0;            // runs of the protocol in the cell
  std::string scene, arm;
  int fleet_size = 0;
  double sim_time = 0.0, wall = 0.0;  // the sample's simulated and wall-clock seconds
  bool completed = false;
};

// --protocol: runs one sample per cell of the plan on the local pool and projects the wall
// time of the whole plan from the samples' measured costs.
int projectProtocol(const BenchStudyOptions& options, int workers, int cores) {
  study::Study protocol = prepareStudy(options.protocol);
  std::vector<ProtocolCell> cells;
  std::map<std::string, std::size_t> cell_of;
  for (std::size_t i = 0; i < protocol.runs.size(); ++i) {
    const study::RunSpec& run = protocol.runs[i];
    const std::string arm = study::armOf(protocol.plan, run);
    const std::string key = fmt::format("{}|{}|{}", run.scene_index, run.fleet_size,
                                        options.all_arms ? arm : std::string());
    auto [entry, fresh] = cell_of.emplace(key, cells.size());
    if (fresh) {
      ProtocolCell cell;
      cell.sample = i;
      cell.scene = protocol.plan.scenes[run.scene_index].filename().string();
      cell.fleet_size = run.fleet_size;
      cell.arm = arm;  // the cell's first run's: its only arm with --all-arms
      cells.push_back(cell);
    }
    ++cells[entry->second].runs;
  }
  protocol.run_threads = std::max(1, cores / workers);
  std::vector<std::size_t> pending;
  for (const ProtocolCell& cell : cells) pending.push_back(cell.sample);
  double pool_wall = 0.0;
  {
    const ScratchFolder folder(options.keep);
    protocol.out = folder.path();
    fs::create_directories(folder.path() / "runs");
    int failures = 0;
    const auto start = std::chrono::steady_clock::now();
    bool finished = false;
    {
      const StopSignal stop;
      finished = study::runPool(protocol, pending, workers, options.json, study::currentProgram(),
                                StopSignal::requested, &failures);
    }
    pool_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!finished || failures > 0)
      throw std::runtime_error(
          fmt::format("bench study: {} of the {} sample runs failed or were stopped (run with "
                      "--keep to see {})",
                      failures, pending.size(), (folder.path() / "runs").string()));
    for (ProtocolCell& cell : cells) {
      const nlohmann::json summary =
          study::completeSummary(protocol.runDirectory(protocol.runs[cell.sample]));
      if (summary.is_null())
        throw std::runtime_error("bench study: a sample run left no complete summary.json");
      cell.sim_time = summary.value("sim_time_s", 0.0);
      cell.completed = summary.value("completed", false);
      cell.wall = summary.contains("timing") ? summary["timing"].value("wall_s", 0.0) : 0.0;
    }
  }

  // The samples' pool wall time, shared out over the cells by their runs' own wall times, and
  // each cell's share multiplied by its number of runs.
  double sample_walls = 0.0, weighted = 0.0;
  int protocol_runs = 0;
  for (const ProtocolCell& cell : cells) {
    sample_walls += cell.wall;
    weighted += cell.wall * cell.runs;
    protocol_runs += cell.runs;
  }
  const double projected = sample_walls > 0 ? pool_wall * weighted / sample_walls : 0.0;
  nlohmann::json json = {{"protocol", options.protocol},
                         {"runs", protocol_runs},
                         {"samples", cells.size()},
                         {"workers", workers},
                         {"cores", cores},
                         {"threads_per_run", protocol.run_threads},
                         {"samples_wall_s", pool_wall},
                         {"projected_wall_s", projected},
                         {"projected_core_s", weighted},
                         {"cells", nlohmann::json::array()}};
  for (const ProtocolCell& cell : cells) {
    json["cells"].push_back(
        {{"scene", cell.scene},
         {"fleet_size", cell.fleet_size},
         {"arm", cell.arm},
         {"runs", cell.runs},
         {"sample_sim_time_s", cell.sim_time},
         {"sample_wall_s", cell.wall},
         {"sample_completed", cell.completed},
         {"real_time_factor", cell.wall > 0 ? cell.sim_time / cell.wall : 0.0}});
  }
  if (options.json) {
    std::cout << json.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << fmt::format(
      "bench study --protocol {}: {} runs; one sample run per cell ({}{}), {} workers x {} "
      "threads\n",
      options.protocol, protocol_runs, "scene x fleet size", options.all_arms ? " x arm" : "",
      workers, protocol.run_threads);
  std::cout << fmt::format("{:<22} {:>5} {:<12} {:>5} {:>10} {:>9} {:>7} {:>9}\n", "scene", "pairs",
                           "arm", "runs", "sim s", "wall s", "RTF", "completed");
  for (const ProtocolCell& cell : cells) {
    std::cout << fmt::format("{:<22} {:>5} {:<12} {:>5} {:>10.1f} {:>9.1f} {:>7.1f} {:>9}\n",
                             cell.scene, cell.fleet_size, cell.arm, cell.runs, cell.sim_time,
                             cell.wall, cell.wall > 0 ? cell.sim_time / cell.wall : 0.0,
                             cell.completed ? "yes" : "no");
  }
  std::cout << fmt::format(
      "samples: {:.1f} s of wall time on {} workers; projected protocol: {:.0f} s = {:.2f} h of "
      "wall time ({:.2f} core-hours of runs){}\n",
      pool_wall, workers, projected, projected / 3600.0, weighted / 3600.0,
      options.all_arms ? "" : "; every arm assumed to cost as the cell's first");
  return kExitOk;
}

}  // namespace

int runBenchStudy(const BenchStudyOptions& options) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = options.workers > 0 ? options.workers : cores;
  if (options.workers < 0 || options.workers > 4096)
    throw InputError(
        fmt::format("--workers: must lie in [1, 4096], or 0 for all cores ({})", options.workers));
  checkMaxSimTime(options.max_sim_time);
  if (options.all_arms && options.protocol.empty())
    throw InputError("--all-arms: only with --protocol");
  if (!options.protocol.empty()) return projectProtocol(options, workers, cores);
  loadScene(options.scene_file);  // a bad scene is reported against its own file
  // The plan names the scene by its absolute path, single-quoted for YAML.
  std::string scene_text = "'";
  for (const char c : fs::absolute(options.scene_file).lexically_normal().string())
    scene_text += c == '\'' ? std::string("''") : std::string(1, c);
  scene_text += "'";
  const ScratchFolder scratch(options.keep);
  const fs::path& folder = scratch.path();
  const int runs = 2 * std::max(workers, 2);
  std::string seeds;
  for (int seed = 1; seed <= runs; ++seed) seeds += (seed > 1 ? ", " : "") + std::to_string(seed);
  const fs::path plan = folder / "bench.yaml";
  world::writeFileAtomically(
      plan, fmt::format("name: bench\nscenes: [{}]\nmax_sim_time: {}\nseeds: [{}]\n", scene_text,
                        options.max_sim_time, seeds));
  const double one = timedStudy(plan, folder / "one", 1);
  const double all = timedStudy(plan, folder / "all", workers);
  const bool same = deterministicResults(folder / "one" / "results.csv") ==
                    deterministicResults(folder / "all" / "results.csv");
  const nlohmann::json result = {{"runs", runs},
                                 {"cores", cores},
                                 {"workers", workers},
                                 {"max_sim_time_s", options.max_sim_time},
                                 {"scene", fs::path(options.scene_file).filename().string()},
                                 {"one_worker_s", one},
                                 {"all_workers_s", all},
                                 {"speedup", one / all},
                                 {"efficiency", one / all / workers},
                                 {"results_identical", same}};
  if (options.json) {
    std::cout << result.dump(2) << "\n";
  } else {
    std::cout << fmt::format(
        "bench study: {} runs of {} ({} s simulated each, the scene's robots, one seed each)\n"
        "  1 worker   {:8.2f} s\n"
        "  {:2} workers {:8.2f} s\n"
        "  speed-up {:.2f}x on {} workers ({:.2f} per worker; goal >= 0.9 per core), results "
        "{}\n",
        runs, result["scene"].get<std::string>(), options.max_sim_time,
        result["one_worker_s"].get<double>(), workers, result["all_workers_s"].get<double>(),
        result["speedup"].get<double>(), workers, result["efficiency"].get<double>(),
        result["results_identical"].get<bool>() ? "identical" : "DIFFER");
  }
  return result["results_identical"].get<bool>() ? kExitOk : kExitFailure;
}

}  // namespace ugvmav::tools
