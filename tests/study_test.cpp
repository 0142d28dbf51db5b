// End-to-end tests of `ugvmav study`: a local pool, interruption and --resume, --emit-jobs run
// through GNU parallel and --collect, failed runs, bad plans.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "tests/test_support.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

const fs::path kSource = UGVMAV_SOURCE_DIR;

using test_support::csvRows;
using test_support::readFile;
using test_support::TemporaryDirectory;

// Runs `ugvmav study ARGS` from the source directory; returns the exit code, stderr in `err`.
int study(const std::string& arguments, std::string* err = nullptr) {
  const test_support::CommandResult result = test_support::ugvmav("study " + arguments);
  if (err) *err = result.err;
  return result.exit_code;
}

// A two-run plan: office_1, allocator ip vs greedy (or another grid), short runs.
fs::path writePlan(const fs::path& directory,
                   const std::string& grid = "  planner.allocator: [ip, greedy]\n",
                   const std::string& extra = "compare: planner.allocator\n") {
  const fs::path plan = directory / "plan.yaml";
  std::ofstream(plan) << "name: tiny\nscenes: ["
                      << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nmax_sim_time: 15\ngrid:\n"
                      << grid << "seeds: [3]\n"
                      << extra;
  return plan;
}

// The rows as column name -> value, wall-clock columns (timing.*) left out.
std::vector<std::map<std::string, std::string>> deterministicColumns(const std::string& text) {
  const auto rows = csvRows(text);
  std::vector<std::map<std::string, std::string>> out;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < rows[0].size() && c < rows[r].size(); ++c)
      if (rows[0][c].rfind("timing.", 0) != 0) row[rows[0][c]] = rows[r][c];
    out.push_back(row);
  }
  return out;
}

// The run ids of a job list, in order.
std::vector<std::string> jobIds(const fs::path& jobs) {
  std::vector<std::string> ids;
  std::istringstream lines(readFile(jobs));
  const std::regex id("runs/([0-9a-f]{16})");
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, id)) ids.push_back(match[1]);
  }
  return ids;
}

}  // namespace

TEST_CASE("a tiny study writes results.csv and report.md, and jobs through parallel collect alike") {
  TemporaryDirectory directory;
  const fs::path plan = writePlan(directory.path);
  const fs::path out = directory.path / "local";
  std::string err;
  REQUIRE(study("'" + plan.string() + "' --workers 2 --out '" + out.string() + "'", &err) == 0);
  CHECK_THAT(err, Catch::Contains("2/2 done, 0 failed"));
  const std::string csv = readFile(out / "results.csv");
  const auto rows = csvRows(csv);
  REQUIRE(rows.size() == 3u);
  const auto local = deterministicColumns(csv);
  CHECK(local[0].at("planner.allocator") == "ip");
  CHECK(local[1].at("planner.allocator") == "greedy");
  for (const auto& row : local) {
    CHECK(row.at("status") == "ok");
    CHECK(row.at("scene") == "office_1.yaml");
    CHECK(row.at("seed") == "3");
    CHECK(row.count("distance_m.total"));
    CHECK(row.count("coverage_F"));
    CHECK(!row.at("sim_time_s").empty());
  }
  const std::string report = readFile(out / "report.md");
  CHECK_THAT(report, Catch::Contains("# Study tiny"));
  CHECK_THAT(report, Catch::Contains("reference arm A = `ip`"));
  CHECK_THAT(report, Catch::Contains("| distance_m.total |"));
  CHECK_THAT(report, Catch::Contains("Wilcoxon p"));
  CHECK(nlohmann::json::parse(readFile(out / "runs" / local[0].at("run_id") / "status.json"))
            .at("exit_code") == 0);

  // The same study as a job list run by GNU parallel, then collected.
  const fs::path jobs = directory.path / "jobs.txt";
  const fs::path grid = directory.path / "grid";
  REQUIRE(study("'" + plan.string() + "' --out '" + grid.string() + "' --emit-jobs '" +
                jobs.string() + "'") == 0);
  CHECK(!fs::exists(grid));
  CHECK(jobIds(jobs).size() == 2u);
  CHECK(jobIds(jobs)[0] == local[0].at("run_id"));
  const std::string parallel = "parallel -j 2 < '" + jobs.string() + "' >/dev/null 2>&1";
  REQUIRE(std::system(parallel.c_str()) == 0);
  REQUIRE(study("'" + plan.string() + "' --collect '" + grid.string() + "'") == 0);
  CHECK(deterministicColumns(readFile(grid / "results.csv")) == local);
  CHECK(fs::exists(grid / "report.md"));
}

TEST_CASE("an interrupted study stops its runs and --resume runs only the missing ones") {
  TemporaryDirectory directory;
  const fs::path plan = directory.path / "plan.yaml";
  std::ofstream(plan) << "scenes: [" << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nmax_sim_time: 20\nseeds: [3, 4]\n";
  const fs::path out = directory.path / "study";
  const std::string out_text = out.string(), plan_text = plan.string();
  std::vector<std::string> args = {UGVMAV_BINARY, "study", plan_text, "--workers",
                                   "1",           "--out", out_text};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, UGVMAV_BINARY, &actions, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&actions);
  // Wait for the first run to finish (its status.json), then stop the study during the second.
  fs::path first;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (first.empty() && std::chrono::steady_clock::now() < deadline) {
    std::error_code error;
    if (fs::is_directory(out / "runs", error))
      for (const auto& entry : fs::directory_iterator(out / "runs", error))
        if (fs::exists(entry.path() / "status.json")) first = entry.path();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(!first.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, SIGTERM);
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  // No run of the study is left behind (its children were waited for; "[r]" keeps the shell
  // running pgrep from matching itself).
  CHECK(std::system(("pgrep -f '" + out_text + "/[r]uns' >/dev/null").c_str()) != 0);
  const auto first_time = fs::last_write_time(first / "summary.json");
  std::string err;
  REQUIRE(study("'" + plan_text + "' --resume --out '" + out_text + "'", &err) == 0);
  CHECK_THAT(err, Catch::Contains("1 of 2 runs already complete, 1 to run"));
  CHECK_THAT(err, Catch::Contains("1/1 done, 0 failed"));
  CHECK(fs::last_write_time(first / "summary.json") == first_time);
  const auto rows = deterministicColumns(readFile(out / "results.csv"));
  REQUIRE(rows.size() == 2u);
  CHECK(rows[0].at("status") == "ok");
  CHECK(rows[1].at("status") == "ok");
}

TEST_CASE("a failed run is recorded and the others go on") {
  TemporaryDirectory directory;
  const fs::path plan = writePlan(directory.path);
  const fs::path jobs = directory.path / "jobs.txt", out = directory.path / "study";
  REQUIRE(study("'" + plan.string() + "' --out '" + out.string() + "' --emit-jobs '" +
                jobs.string() + "'") == 0);
  const std::vector<std::string> ids = jobIds(jobs);
  REQUIRE(ids.size() == 2u);
  // The first run cannot write its summary.json (a directory is in the way): only the run
  // finds out, at its end.
  fs::create_directories(out / "runs" / ids[0] / "summary.json");
  std::string err;
  CHECK(study("'" + plan.string() + "' --workers 1 --out '" + out.string() + "'", &err) == 1);
  CHECK_THAT(err, Catch::Contains("2/2 done, 1 failed"));
  const nlohmann::json record =
      nlohmann::json::parse(readFile(out / "runs" / ids[0] / "status.json"));
  CHECK(record.at("exit_code") == 1);
  CHECK(record.at("status") == "failed");
  CHECK(!record.at("stderr_tail").get<std::string>().empty());
  const auto rows = deterministicColumns(readFile(out / "results.csv"));
  REQUIRE(rows.size() == 2u);
  CHECK(rows[0].at("status") == "failed");
  CHECK(rows[0].at("exit_code") == "1");
  CHECK(rows[1].at("status") == "ok");
  CHECK_THAT(readFile(out / "report.md"),
             Catch::Contains("Failed and missing runs") && Catch::Contains(ids[0]));
}

TEST_CASE("a bad plan is refused before any run, naming PLAN:LINE") {
  TemporaryDirectory directory;
  const fs::path out = directory.path / "study";
  std::string err;
  fs::path plan = writePlan(directory.path, "  planner.allocator: [ip]\n", "seed: [1]\n");
  CHECK(study("'" + plan.string() + "' --out '" + out.string() + "'", &err) == 2);
  CHECK_THAT(err, Catch::Contains(plan.string() + ":7:") && Catch::Contains("seeds"));
  CHECK(!fs::exists(out));
  plan =
      writePlan(directory.path, "  planner.allocator: [ip]\n  sensors.lrf.noise.stdev: [0]\n", "");
  CHECK(study("'" + plan.string() + "' --out '" + out.string() + "'", &err) == 2);
  CHECK_THAT(err, Catch::Contains(plan.string() + ":6:") && Catch::Contains("stddev"));
  CHECK(!fs::exists(out));
  plan = writePlan(directory.path, "  planner.allocator: [ip]\n", "");
  CHECK(study("'" + plan.string() + "' --out '" + out.string() +
                  "' --emit-jobs /nonexistent/jobs.txt",
              &err) == 2);
  CHECK_THAT(err, Catch::Contains("--emit-jobs: folder /nonexistent does not exist"));
  CHECK(!fs::exists(out));
  plan = writePlan(directory.path, "  sensors.lrf.noise.stddev: [0, -1]\n", "");
  CHECK(study("'" + plan.string() + "' --out '" + out.string() + "'", &err) == 2);
  CHECK_THAT(err, Catch::Contains(plan.string() + ":5:"));
  CHECK(!fs::exists(out));
}

TEST_CASE("fleet sizes with close starts become robots overrides the scene accepts") {
  TemporaryDirectory directory;
  const fs::path plan = directory.path / "plan.yaml";
  std::ofstream(plan) << "scenes: [" << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nmax_sim_time: 10\nfleet_sizes: [2]\nstarts: close\n"
                         "start_configurations: 2\nseeds: [1]\n";
  const fs::path jobs = directory.path / "jobs.txt", again = directory.path / "again.txt";
  const fs::path out = directory.path / "study";
  REQUIRE(study("'" + plan.string() + "' --out '" + out.string() + "' --emit-jobs '" +
                jobs.string() + "'") == 0);
  REQUIRE(study("'" + plan.string() + "' --out '" + out.string() + "' --emit-jobs '" +
                again.string() + "'") == 0);
  CHECK(readFile(jobs) == readFile(again));
  std::istringstream lines(readFile(jobs));
  std::vector<std::string> robots;
  const std::regex override_text("'robots=(\\[[^']*\\])'");
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    REQUIRE(std::regex_search(line, match, override_text));
    robots.push_back(match[1]);
  }
  REQUIRE(robots.size() == 2u);
  CHECK(robots[0] != robots[1]);
  CHECK_THAT(robots[0], Catch::Contains("name: mav2, type: mav") &&
                            Catch::Contains("partner: ugv2") && !Catch::Contains("ugv3"));
  CHECK(!fs::exists(out));
}

TEST_CASE("named arms and one-at-a-time sweeps give paired cells and their columns") {
  TemporaryDirectory directory;
  const fs::path plan = directory.path / "plan.yaml";
  std::ofstream(plan) << "name: arms\nscenes: ["
                      << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nmax_sim_time: 15\nsweeps:\n"
                         "  - sensors.lrf.noise.stddev: [0.02]\n"
                         "  - sensors.sonar.noise.stddev: [0.03]\n"
                         "seeds: [3]\narms:\n  ip: {}\n  greedy: {planner.allocator: greedy}\n";
  const fs::path out = directory.path / "out";
  std::string err;
  REQUIRE(study("'" + plan.string() + "' --workers 2 --quiet --out '" + out.string() + "'", &err) ==
          0);
  CHECK(err.empty());  // --quiet
  const auto rows = deterministicColumns(readFile(out / "results.csv"));
  REQUIRE(rows.size() == 4u);
  CHECK(rows[0].at("arm") == "ip");
  CHECK(rows[1].at("arm") == "greedy");
  CHECK(rows[0].at("planner.allocator").empty());  // the reference arm keeps the scene's
  CHECK(rows[1].at("planner.allocator") == "greedy");
  CHECK(rows[0].at("sensors.lrf.noise.stddev") == "0.02");
  CHECK(rows[0].at("sensors.sonar.noise.stddev").empty());
  CHECK(rows[3].at("sensors.sonar.noise.stddev") == "0.03");
  const auto allocatorOf = [&](const std::map<std::string, std::string>& row) {
    return nlohmann::json::parse(readFile(out / "runs" / row.at("run_id") / "summary.json"))
        .at("allocator")
        .get<std::string>();
  };
  CHECK(allocatorOf(rows[1]) == "greedy");  // the run itself used the arm's allocator
  CHECK(allocatorOf(rows[0]) == "ip");
  for (const auto& row : rows) CHECK(row.at("status") == "ok");
  const std::string report = readFile(out / "report.md");
  CHECK_THAT(report, Catch::Contains("- arm `greedy`: planner.allocator=greedy"));
  CHECK_THAT(report, Catch::Contains("- arm `ip`: the scene as it is"));
  CHECK_THAT(report, Catch::Contains("## office_1.yaml, sensors.lrf.noise.stddev=0.02"));
  CHECK_THAT(report, Catch::Contains("## office_1.yaml, sensors.sonar.noise.stddev=0.03"));
  std::size_t paired = 0;
  for (std::size_t at = report.find("Paired, B = `greedy` vs A = `ip`"); at != std::string::npos;
       at = report.find("Paired, B = `greedy` vs A = `ip`", at + 1))
    ++paired;
  CHECK(paired == 2u);
  CHECK_THAT(report, Catch::Contains("| distance_per_agent_at_99_m |"));
  // Wins: the higher coverage wins, the lower distance wins (first cell: rows 0 and 1).
  const auto winsOf = [&](const std::string& metric) {
    const std::size_t table = report.find("Paired, B = `greedy` vs A = `ip`");
    const std::size_t at = report.find("| " + metric + " | 1 |", table);
    REQUIRE(at != std::string::npos);
    std::vector<std::string> cells;
    std::istringstream line(report.substr(at, report.find('\n', at) - at));
    for (std::string cell; std::getline(line, cell, '|');) cells.push_back(cell);
    REQUIRE(cells.size() >= 8u);  // "", metric, pairs, ratio, median, wins A, wins B, ties
    return std::make_pair(std::stoi(cells[5]), std::stoi(cells[6]));
  };
  const double coverage_ip = std::stod(rows[0].at("coverage_F"));
  const double coverage_greedy = std::stod(rows[1].at("coverage_F"));
  if (coverage_ip != coverage_greedy)
    CHECK(winsOf("coverage_F") ==
          (coverage_ip > coverage_greedy ? std::make_pair(1, 0) : std::make_pair(0, 1)));
  const double distance_ip = std::stod(rows[0].at("distance_m.total"));
  const double distance_greedy = std::stod(rows[1].at("distance_m.total"));
  if (distance_ip != distance_greedy)
    CHECK(winsOf("distance_m.total") ==
          (distance_ip < distance_greedy ? std::make_pair(1, 0) : std::make_pair(0, 1)));
}

TEST_CASE("six close pairs fit in office_1, drawn pair by pair") {
  TemporaryDirectory directory;
  const fs::path plan = directory.path / "plan.yaml";
  std::ofstream(plan) << "scenes: [" << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nfleet_sizes: [6]\nstarts: close\nstart_configurations: 3\n";
  const fs::path jobs = directory.path / "jobs.txt";
  std::string err;
  REQUIRE(study("'" + plan.string() + "' --out '" + (directory.path / "s").string() +
                    "' --emit-jobs '" + jobs.string() + "'",
                &err) == 0);
  std::istringstream lines(readFile(jobs));
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count)
    CHECK_THAT(line, Catch::Contains("name: ugv6, type: ugv") && Catch::Contains("partner: ugv6"));
  CHECK(count == 3);
}

TEST_CASE("bench study times one worker against two on the same plan") {
  TemporaryDirectory logs;
  const std::string command =
      "'" UGVMAV_BINARY "' bench study --max-sim-time 5 --workers 2 --json > '" +
      (logs.path / "out").string() + "' 2>'" + (logs.path / "err").string() + "'";
  REQUIRE(std::system(command.c_str()) == 0);
  const nlohmann::json result = nlohmann::json::parse(readFile(logs.path / "out"));
  CHECK(result.at("runs") == 4);
  CHECK(result.at("workers") == 2);
  CHECK(result.at("results_identical") == true);
  CHECK(result.at("one_worker_s").get<double>() > 0.0);
  CHECK(result.at("speedup").get<double>() ==
        Approx(result.at("one_worker_s").get<double>() / result.at("all_workers_s").get<double>()));
  const std::string bad = "'" UGVMAV_BINARY "' bench study --workers -3 >/dev/null 2>&1";
  const int status = std::system(bad.c_str());
  CHECK((WIFEXITED(status) ? WEXITSTATUS(status) : -1) == 2);
}

TEST_CASE("bench study --protocol projects a plan's wall time from one sample run per cell") {
  TemporaryDirectory folder;
  const fs::path plan = folder.path / "protocol.yaml";
  // 2 fleet sizes x 3 starts x 2 arms = 12 runs; 2 cells (4 with --all-arms).
  std::ofstream(plan) << "name: projected\nscenes: ["
                      << (kSource / "assets/scenes/office_1.yaml").string()
                      << "]\nmax_sim_time: 4\nfleet_sizes: [2, 3]\nstarts: close\n"
                         "start_configurations: 3\nseeds: [1]\narms:\n"
                         "  ip: {planner.allocator: ip}\n  greedy: {planner.allocator: greedy}\n";
  const auto project = [&](const std::string& extra, nlohmann::json& result) {
    const std::string command = "'" UGVMAV_BINARY "' bench study --protocol '" + plan.string() +
                                "' --workers 2 --json" + extra + " > '" +
                                (folder.path / "out").string() + "' 2>'" +
                                (folder.path / "err").string() + "'";
    const int status = std::system(command.c_str());
    INFO(readFile(folder.path / "err"));
    REQUIRE(status == 0);
    result = nlohmann::json::parse(readFile(folder.path / "out"));
  };
  nlohmann::json result;
  project("", result);
  CHECK(result.at("runs") == 12);
  REQUIRE(result.at("cells").size() == 2);
  double weighted = 0.0;
  for (const nlohmann::json& cell : result.at("cells")) {
    CHECK(cell.at("runs") == 6);
    CHECK(cell.at("arm") == "ip");
    CHECK(cell.at("sample_sim_time_s").get<double>() == Approx(4.0).margin(0.01));
    CHECK(cell.at("sample_wall_s").get<double>() > 0.0);
    weighted += 6 * cell.at("sample_wall_s").get<double>();
  }
  CHECK(result.at("projected_core_s").get<double>() == Approx(weighted));
  // Six times the samples' own cost, shared out by the pool's wall time.
  CHECK(result.at("projected_wall_s").get<double>() ==
        Approx(6.0 * result.at("samples_wall_s").get<double>()));
  project(" --all-arms", result);
  CHECK(result.at("cells").size() == 4);
  const std::string bad =
      "'" UGVMAV_BINARY "' bench study --all-arms >/dev/null 2>&1; test $? -eq 2 && '" UGVMAV_BINARY
      "' bench study --protocol '" +
      (folder.path / "missing.yaml").string() +
      "' >/dev/null 2>&1; test $? -eq 2 && '" UGVMAV_BINARY "' bench study --protocol '" +
      plan.string() + "' --max-sim-time 5 >/dev/null 2>&1";
  const int status = std::system(bad.c_str());
  CHECK((WIFEXITED(status) ? WEXITSTATUS(status) : -1) == 2);
}
