// `ugvmav bench startup`: the wall-clock and CPU time of starting `ugvmav` for `--help`, `check`
// and a run's set-up (a run of one planning iteration and its outputs), each as a fresh process,
// against the floor of starting a process at all (/bin/true) measured in the same run.
#include <fcntl.h>
#include <fmt/format.h>
#include <link.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "planner/exploration.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/cli_common.hpp"

extern char** environ;

namespace ugvmav::tools {
namespace {

namespace fs = std::filesystem;

// The goal of issue 20 for each start, s.
constexpr double kGoalSeconds = 0.050;

struct Timing {
  double wall = 0.0;  // s
  double cpu = 0.0;   // s, user + system of the child
};

// Starts `arguments` (the program's path first) with its output discarded and waits for it;
// throws when it cannot be started or exits with an error.
Timing timedProcess(const std::vector<std::string>& arguments) {
  std::vector<char*> argv;
  for (const std::string& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t child = 0;
  const int spawned = posix_spawn(&child, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw std::runtime_error("bench startup: cannot start " + arguments[0]);
  int status = 0;
  rusage usage{};
  while (wait4(child, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw std::runtime_error("bench startup: lost the child process");
  }
  Timing timing;
  timing.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  timing.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
               1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string command;
    for (const std::string& argument : arguments)
      command += (command.empty() ? "" : " ") + argument;
    throw std::runtime_error("bench startup: '" + command + "' failed");
  }
  return timing;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

int countLibrary(dl_phdr_info* info, std::size_t, void* count) {
  // The executable and the vDSO have no file name or a pseudo one; count shared objects.
  if (info->dlpi_name != nullptr && info->dlpi_name[0] == '/') ++*static_cast<int*>(count);
  return 0;
}

// A run's set-up inside this process, as `ugvmav run` does it before its first step: the scene
// loaded and the world, robots, sensors and maps built; s.
double runSetupSeconds(const std::string& scene_file) {
  const auto start = std::chrono::steady_clock::now();
  const LoadedScene loaded = loadScene(scene_file);
  const planner::Exploration exploration(loaded.scene, loaded.sensors, loaded.planner, loaded.fleet,
                                         rayCasterBackend(""));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int runBenchStartup(const BenchStartupOptions& options) {
  if (options.repeats < 1 || options.repeats > 1000)
    throw InputError(fmt::format("--repeats: must lie in [1, 1000] ({})", options.repeats));
  loadScene(options.scene_file);  // a bad scene is reported against its own file
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("bench startup: cannot find the ugvmav executable");
  const fs::path out = fs::temp_directory_path() /
                       fmt::format("ugvmav_bench_startup_{}", static_cast<long>(getpid()));
  struct Case {
    std::string name;
    std::vector<std::string> arguments;
    std::vector<double> wall, cpu;
  };
  std::vector<Case> cases = {{"process floor (/bin/true)", {"/bin/true"}, {}, {}},
                             {"ugvmav --help", {self.string(), "--help"}, {}, {}},
                             {"ugvmav check", {self.string(), "check", options.scene_file}, {}, {}},
                             {"ugvmav run set-up (one iteration, outputs)",
                              {self.string(), "run", options.scene_file, "--max-sim-time", "0.005",
                               "--quiet", "--threads", "1", "--out", out.string()},
                              {},
                              {}}};
  // Rounds in a shuffled order (fixed seed), so that a slow moment of the machine is spread.
  std::mt19937 shuffle(20);
  std::vector<std::size_t> order(cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = 0; i < cases.size(); ++i) timedProcess(cases[i].arguments);  // warm-up
  for (int round = 0; round < options.repeats; ++round) {
    std::shuffle(order.begin(), order.end(), shuffle);
    for (const std::size_t i : order) {
      const Timing timing = timedProcess(cases[i].arguments);
      cases[i].wall.push_back(timing.wall);
      cases[i].cpu.push_back(timing.cpu);
    }
  }
  fs::remove_all(out, error);
  std::vector<double> setup;
  for (int round = 0; round < options.repeats; ++round)
    setup.push_back(runSetupSeconds(options.scene_file));
  int libraries = 0;
  dl_iterate_phdr(countLibrary, &libraries);

  const double floor_wall = median(cases[0].wall);
  nlohmann::json json = {{"scene", options.scene_file},
                         {"repeats", options.repeats},
                         {"shared_libraries", libraries},
                         {"goal_s", kGoalSeconds},
                         {"cases", nlohmann::json::array()}};
  if (!options.json) {
    std::cout << fmt::format(
        "ugvmav bench startup: {} ({} repeats, median; {} shared libraries loaded by ugvmav)\n",
        options.scene_file, options.repeats, libraries);
    std::cout << fmt::format("{:<44} {:>9} {:>9} {:>8} {:>8}\n", "start", "wall ms", "cpu ms",
                             "x floor", "x goal");
  }
  bool all_met = true;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double wall = median(cases[i].wall), cpu = median(cases[i].cpu);
    const bool met = i == 0 || wall < kGoalSeconds;
    if (i > 0 && i < 3) all_met = all_met && met;
    json["cases"].push_back({{"name", cases[i].name},
                             {"wall_s", wall},
                             {"cpu_s", cpu},
                             {"ratio_to_floor", floor_wall > 0 ? wall / floor_wall : 0.0},
                             {"ratio_to_goal", wall / kGoalSeconds}});
    if (!options.json) {
      std::cout << fmt::format("{:<44} {:>9.1f} {:>9.1f} {:>8.1f} {:>8.2f}\n", cases[i].name,
                               1e3 * wall, 1e3 * cpu, floor_wall > 0 ? wall / floor_wall : 0.0,
                               wall / kGoalSeconds);
    }
  }
  // A run's start: the process's start (as for --help) and the set-up before the first step.
  const double setup_wall = median(setup);
  const double run_start = median(cases[1].wall) + setup_wall;
  const bool run_met = run_start < kGoalSeconds;
  all_met = all_met && run_met;
  json["run_setup_in_process_s"] = setup_wall;
  json["run_start_s"] = run_start;
  if (!options.json) {
    std::cout << fmt::format("{:<44} {:>9.1f} {:>9} {:>8} {:>8}\n", "run set-up in process",
                             1e3 * setup_wall, "", "", "");
    std::cout << fmt::format("{:<44} {:>9.1f} {:>9} {:>8.1f} {:>8.2f}\n",
                             "run start (--help start + set-up)", 1e3 * run_start, "",
                             floor_wall > 0 ? run_start / floor_wall : 0.0,
                             run_start / kGoalSeconds);
  }
  json["under_goal"] = all_met;
  if (options.json) {
    std::cout << json.dump(2) << "\n";
  } else {
    std::cout << fmt::format("--help, check and a run's start under {:.0f} ms: {}\n",
                             1e3 * kGoalSeconds, all_met ? "yes" : "no");
  }
  return kExitOk;
}

}  // namespace ugvmav::tools
