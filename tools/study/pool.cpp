#include "tools/study/pool.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "tools/study/results.hpp"
#include "tools/study/text.hpp"
#include "world/atomic_file.hpp"

extern char** environ;

namespace ugvmav::tools::study {
namespace {

namespace fs = std::filesystem;

// Readies a run's folder: made when missing, without the status.json and summary.json of an
// earlier attempt (a rerun's outcome is its own; only a file is removed).
void prepareRunDirectory(const fs::path& directory) {
  fs::create_directories(directory);
  fs::remove(directory / "status.json");
  if (std::error_code ignored; fs::is_regular_file(directory / "summary.json", ignored))
    fs::remove(directory / "summary.json");
}

// Starts `program` with `args` (stdin, stdout /dev/null; stderr into `stderr_file`; SIGINT and
// SIGTERM at their defaults); its process id. Throws std::runtime_error when it cannot start.
pid_t spawnChild(const std::string& program, const std::vector<std::string>& args,
                 const fs::path& stderr_file) {
  std::vector<char*> argv;
  std::string name = program;
  argv.push_back(name.data());
  std::vector<std::string> copies = args;
  for (std::string& arg : copies) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  const std::string stderr_path = stderr_file.string();
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, program.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (error != 0) throw std::runtime_error("cannot start " + program + ": " + std::strerror(error));
  return pid;
}

// The exit code of a child from its wait status: its own, or 128 + the signal that ended it.
int exitCodeOf(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status)
                           : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Writes the status.json of a run that ended with `exit_code`; true when it is ok (exit code 0
// and a complete summary).
bool recordOutcome(const RunSpec& run, const fs::path& directory, int exit_code) {
  const bool ok = exit_code == 0 && !completeSummary(directory).is_null();
  const nlohmann::json record = {
      {"run_id", run.id},
      {"status", ok ? "ok" : "failed"},
      {"exit_code", exit_code},
      {"stderr_tail", lastLines(readText(directory / "stderr.txt"), 20)}};
  world::writeFileAtomically(directory / "status.json", record.dump(2) + "\n");
  return ok;
}

// Stops (SIGTERM) and reaps every running child; a signal during the wait leaves none behind.
void stopChildren(const std::map<pid_t, std::size_t>& running) {
  for (const auto& child : running) kill(child.first, SIGTERM);
  for (const auto& child : running)
    while (waitpid(child.first, nullptr, 0) < 0 && errno == EINTR) {
    }
}

}  // namespace

std::string currentProgram() { return fs::read_symlink("/proc/self/exe").string(); }

bool runPool(const Study& study, const std::vector<std::size_t>& pending, int workers, bool quiet,
             const std::string& program, const std::function<bool()>& stop_requested,
             int* failures) {
  std::map<pid_t, std::size_t> running;  // child -> index into study.runs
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
  try {
    while (next < pending.size() || !running.empty()) {
      if (stop_requested()) {
        stopChildren(running);
        std::cerr << "study: interrupted; " << running.size()
                  << " runs stopped (--resume runs them again)\n";
        return false;
      }
      while (next < pending.size() && static_cast<int>(running.size()) < workers) {
        const RunSpec& run = study.runs[pending[next]];
        const fs::path directory = study.runDirectory(run);
        prepareRunDirectory(directory);
        running[spawnChild(program, study.arguments(run), directory / "stderr.txt")] =
            pending[next];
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
      if (stop_requested()) continue;  // a run ended by the stop itself is not recorded
      if (!recordOutcome(run, study.runDirectory(run), exitCodeOf(status))) ++*failures;
      ++done;
      progress();
    }
  } catch (...) {
    stopChildren(running);
    throw;
  }
  return true;
}

}  // namespace ugvmav::tools::study
