// `ugvmav bench study`: a fixed small study (office_1, the scene's robots, 60 s of simulation,
// two seeds per core) run on one worker and on all workers; prints the speed-up of the local pool
// and whether both gave the same results.
#include <fmt/format.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tools/cli/bench_command.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/study_command.hpp"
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

}  // namespace

int runBenchStudy(const BenchStudyOptions& options) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = options.workers > 0 ? options.workers : cores;
  if (options.workers < 0 || options.workers > 4096)
    throw InputError(
        fmt::format("--workers: must lie in [1, 4096], or 0 for all cores ({})", options.workers));
  if (!(options.max_sim_time > 0.0 && options.max_sim_time <= 1e6))
    throw InputError(
        fmt::format("--max-sim-time: must lie in (0, 1e6] s ({})", options.max_sim_time));
  loadScene(options.scene_file);  // a bad scene is reported against its own file
  // The plan names the scene by its absolute path, single-quoted for YAML.
  std::string scene_text = "'";
  for (const char c : fs::absolute(options.scene_file).lexically_normal().string())
    scene_text += c == '\'' ? std::string("''") : std::string(1, c);
  scene_text += "'";
  std::string folder_template = (fs::temp_directory_path() / "ugvmav-bench-study-XXXXXX").string();
  if (!mkdtemp(folder_template.data()))
    throw std::runtime_error("bench study: cannot make a temporary folder in " +
                             fs::temp_directory_path().string());
  const fs::path folder = folder_template;
  const int runs = 2 * std::max(workers, 2);
  std::string seeds;
  for (int seed = 1; seed <= runs; ++seed) seeds += (seed > 1 ? ", " : "") + std::to_string(seed);
  const fs::path plan = folder / "bench.yaml";
  world::writeFileAtomically(
      plan, fmt::format("name: bench\nscenes: [{}]\nmax_sim_time: {}\nseeds: [{}]\n", scene_text,
                        options.max_sim_time, seeds));
  nlohmann::json result;
  try {
    const double one = timedStudy(plan, folder / "one", 1);
    const double all = timedStudy(plan, folder / "all", workers);
    const bool same = deterministicResults(folder / "one" / "results.csv") ==
                      deterministicResults(folder / "all" / "results.csv");
    result = {{"runs", runs},
              {"cores", cores},
              {"workers", workers},
              {"max_sim_time_s", options.max_sim_time},
              {"scene", fs::path(options.scene_file).filename().string()},
              {"one_worker_s", one},
              {"all_workers_s", all},
              {"speedup", one / all},
              {"efficiency", one / all / workers},
              {"results_identical", same}};
  } catch (...) {
    std::error_code ignored;
    if (!options.keep) fs::remove_all(folder, ignored);
    throw;
  }
  std::error_code ignored;
  if (!options.keep) fs::remove_all(folder, ignored);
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
  if (options.keep) std::cerr << "bench study: runs kept in " << folder.string() << "\n";
  return result["results_identical"].get<bool>() ? kExitOk : kExitFailure;
}

}  // namespace ugvmav::tools
