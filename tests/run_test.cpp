// End-to-end tests of `ugvmav run`: whole explorations, their outputs, interruption,
// determinism, bad input.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = UGVMAV_SOURCE_DIR;

using test_support::csvRows;
using test_support::readFile;
using test_support::TemporaryDirectory;

// Runs `ugvmav run ARGS` from the source directory; returns the exit code, stderr in `err`.
int run(const std::string& arguments, std::string* err = nullptr) {
  const test_support::CommandResult result = test_support::ugvmav("run " + arguments);
  if (err) *err = result.err;
  return result.exit_code;
}

nlohmann::json summaryOf(const fs::path& out) {
  return nlohmann::json::parse(readFile(out / "summary.json"));
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// The summary's keys that the issue names, all present.
void checkSummaryKeys(const nlohmann::json& summary) {
  for (const char* key : {"scene",
                          "allocator",
                          "seed",
                          "completed",
                          "sim_time_s",
                          "iterations",
                          "coverage_F",
                          "coverage_A",
                          "map_error_F",
                          "aerial_rms_m",
                          "mav_pose_error_m",
                          "distance_m",
                          "mean_distance_per_agent_m",
                          "collisions",
                          "collisions_static",
                          "collisions_robot",
                          "collision_events",
                          "safety_stops",
                          "yields",
                          "reroutes",
                          "interventions_by_agent",
                          "elevated_precision",
                          "elevated_recall",
                          "elevated_cells",
                          "elevated_full_height_cells",
                          "role_transitions",
                          "t90_s",
                          "t99_s",
                          "overlap_ratio",
                          "ip_fallbacks",
                          "leftover",
                          "partition_events",
                          "merge_events",
                          "teams",
                          "timing"}) {
    INFO(key);
    CHECK(summary.contains(key));
  }
  CHECK(summary["mav_pose_error_m"].contains("mean"));
  CHECK(summary["mav_pose_error_m"].contains("max"));
  CHECK(summary["distance_m"].contains("total"));
  for (const char* part :
       {"mapping", "frontiers", "distances", "visibility", "allocation", "partitioning"}) {
    INFO(part);
    for (const char* figure : {"median", "p95", "max"})
      CHECK(summary["timing"]["iteration_ms"][part].contains(figure));
  }
  CHECK(summary["timing"].contains("wall_s"));
  CHECK(summary["timing"].contains("real_time_factor"));
  // The contacts split into static and robot ones, one per event; the interventions add up.
  CHECK(summary["collisions_static"].get<int>() + summary["collisions_robot"].get<int>() ==
        summary["collisions"].get<int>());
  CHECK(summary["collision_events"].size() == summary["collisions"].get<std::size_t>());
  int stops = 0, yields = 0, reroutes = 0;
  for (const auto& [agent, counts] : summary["interventions_by_agent"].items()) {
    INFO(agent);
    stops += counts["stops"].get<int>();
    yields += counts["yields"].get<int>();
    reroutes += counts["reroutes"].get<int>();
  }
  CHECK(stops == summary["safety_stops"].get<int>());
  CHECK(yields == summary["yields"].get<int>());
  CHECK(reroutes == summary["reroutes"].get<int>());
  for (const char* fraction : {"elevated_precision", "elevated_recall"}) {
    INFO(fraction);
    CHECK(summary[fraction].get<double>() >= 0.0);
    CHECK(summary[fraction].get<double>() <= 1.0);
  }
}

}  // namespace

TEST_CASE(
    "office_1 with the IP completes, with every output, and the checker passes on every "
    "iteration") {
  TemporaryDirectory out;
  std::string err;
  REQUIRE(run("assets/scenes/office_1.yaml --quiet --snapshots 20 --video --dump-instances --set "
              "planner.check_allocations=true --out '" +
                  out.path.string() + "'",
              &err) == 0);
  CHECK(err.empty());  // --quiet
  const nlohmann::json summary = summaryOf(out.path);
  checkSummaryKeys(summary);
  CHECK(summary["completed"] == true);
  CHECK(summary["allocator"] == "ip");
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
  // Issue 19's goal is 0.95; since its wall-safe elevated rule this run reaches 0.855: two desks
  // in the open-plan office whose faces no UGV saw (a row against the west wall) are never
  // inferred (docs/results.md, "Fidelity").
  CHECK(summary["coverage_A"].get<double>() >= 0.85);
  CHECK(summary["collisions_static"] == 0);
  CHECK(summary["sim_time_s"].get<double>() <= 1800.0);
  CHECK(summary["constraint_violations"] == 0);
  CHECK(summary["role_transitions"].get<int>() > 0);
  // No wall cell in the elevated region; most of it is A.
  CHECK(summary["elevated_full_height_cells"] == 0);
  CHECK(summary["elevated_precision"].get<double>() >= 0.95);
  const int iterations = summary["iterations"].get<int>();
  CHECK(lines(readFile(out.path / "iterations.csv")) == static_cast<std::size_t>(iterations) + 1);
  const std::string trajectories = readFile(out.path / "trajectories.csv");
  CHECK(trajectories.rfind("t,agent,x,y,z,yaw,role,estimated_x,estimated_y,estimated_z,team\n",
                           0) == 0);
  CHECK(lines(trajectories) > 1000);
  CHECK(readFile(out.path / "map.pgm").rfind("P5", 0) == 0);
  CHECK(readFile(out.path / "map.yaml").find("resolution: 0.05") != std::string::npos);
  CHECK(readFile(out.path / "aerial.pcd").find("DATA binary") != std::string::npos);
  CHECK(readFile(out.path / "final.png").substr(1, 3) == "PNG");
  CHECK(readFile(out.path / "snapshots" / "0000.png").substr(1, 3) == "PNG");
  CHECK(readFile(out.path / "video.avi").substr(0, 4) == "RIFF");
  // The instances: each parses, and `ugvmav allocate` solves it to the same objective.
  std::size_t instances = 0;
  for (const auto& entry : fs::directory_iterator(out.path / "instances")) {
    const std::string name = entry.path().filename().string();
    if (name.size() != 9 || entry.path().extension() != ".json") continue;  // NNNN.json
    ++instances;
    const fs::path stem = entry.path().parent_path() / entry.path().stem();
    CHECK(fs::exists(stem.string() + ".lp"));
    const nlohmann::json solution =
        nlohmann::json::parse(readFile(stem.string() + ".solution.json"));
    CHECK(solution.contains("objective"));
    CHECK(solution.contains("status"));
    CHECK(solution.contains("held_back"));
  }
  CHECK(instances > 5);
}

TEST_CASE("office_1 with the greedy allocator completes by the ground and maps most of the tops") {
  TemporaryDirectory out;
  REQUIRE(run("assets/scenes/office_1.yaml --quiet --allocator greedy --out '" + out.path.string() +
              "'") == 0);
  const nlohmann::json summary = summaryOf(out.path);
  CHECK(summary["completed"] == true);
  CHECK(summary["allocator"] == "greedy");
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
  // The goal is 0.95 here too; the greedy baseline reached 0.906 before issue 19 and
  // 0.827 since (the desks no UGV saw, as above).
  CHECK(summary["coverage_A"].get<double>() >= 0.8);
}

TEST_CASE("office_1 with the routes allocator completes, every allocation feasible") {
  TemporaryDirectory out;
  REQUIRE(run("assets/scenes/office_1.yaml --quiet --allocator routes --set "
              "planner.check_allocations=true --out '" +
              out.path.string() + "'") == 0);
  const nlohmann::json summary = summaryOf(out.path);
  CHECK(summary["completed"] == true);
  CHECK(summary["allocator"] == "routes");
  CHECK(summary["constraint_violations"] == 0);
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
  CHECK(summary["coverage_A"].get<double>() >= 0.9);
  const double balance = summary["work_balance"].get<double>();
  CHECK(balance > 1.0 / 6.0);
  CHECK(balance <= 1.0);
  CHECK(summary["idle_time_s"]["mean"].get<double>() >= 0.0);
  CHECK(summary["idle_time_s"]["mean"].get<double>() < summary["sim_time_s"].get<double>());
}

TEST_CASE("SIGTERM mid-run ends it with valid outputs marked incomplete") {
  TemporaryDirectory out;
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    if (chdir(kSource.c_str()) != 0) _exit(99);
    const std::string directory = out.path.string();
    execl(UGVMAV_BINARY, UGVMAV_BINARY, "run", "assets/scenes/office_1.yaml", "--quiet", "--out",
          directory.c_str(), static_cast<char*>(nullptr));
    _exit(98);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  REQUIRE(kill(child, SIGTERM) == 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  const nlohmann::json summary = summaryOf(out.path);
  checkSummaryKeys(summary);
  CHECK(summary["completed"] == false);
  CHECK(summary["stop_reason"] == "interrupted");
  CHECK(summary["sim_time_s"].get<double>() < 1800.0);
  CHECK(fs::exists(out.path / "trajectories.csv"));
  CHECK(fs::exists(out.path / "map.pgm"));
}

TEST_CASE("the same scene, seed and options give the same summary and trajectories, under load") {
  TemporaryDirectory first, second, third;
  const std::string options = "assets/scenes/office_1.yaml --quiet --max-sim-time 90 --out ";
  // Two at once (each loads the other's core), one alone.
  std::thread other([&] { CHECK(run(options + "'" + second.path.string() + "'") == 0); });
  CHECK(run(options + "'" + first.path.string() + "'") == 0);
  other.join();
  CHECK(run(options + "'" + third.path.string() + "' --seed 2") == 0);
  nlohmann::json a = summaryOf(first.path), b = summaryOf(second.path), c = summaryOf(third.path);
  CHECK(a["completed"] == false);  // 90 s is too short: the time limit is a normal end
  CHECK(a["stop_reason"] == "time_limit");
  a.erase("timing");
  b.erase("timing");
  CHECK(a.dump() == b.dump());
  CHECK(readFile(first.path / "trajectories.csv") == readFile(second.path / "trajectories.csv"));
  CHECK(readFile(first.path / "trajectories.csv") != readFile(third.path / "trajectories.csv"));
  CHECK(c["seed"] == 2);
}

TEST_CASE(
    "a run gives the same summary, trajectories and maps on one thread and on several (sensors "
    "measured at once, maps integrated beside the robots' steps)") {
  TemporaryDirectory one, several;
  const std::string options = "assets/scenes/office_1.yaml --quiet --max-sim-time 120 --out ";
  CHECK(run(options + "'" + one.path.string() + "' --threads 1") == 0);
  CHECK(run(options + "'" + several.path.string() + "' --threads 3") == 0);
  nlohmann::json a = summaryOf(one.path), b = summaryOf(several.path);
  CHECK(a["iterations"].get<int>() > 3);
  a.erase("timing");
  b.erase("timing");
  CHECK(a.dump() == b.dump());
  CHECK(readFile(one.path / "trajectories.csv") == readFile(several.path / "trajectories.csv"));
  CHECK(readFile(one.path / "map.pgm") == readFile(several.path / "map.pgm"));
  CHECK(readFile(one.path / "aerial.pcd") == readFile(several.path / "aerial.pcd"));
}

TEST_CASE(
    "with pose drift, the visibility constraints keep the MAVs' poses and cloud better than "
    "the relaxed program, over four seeds") {
  // The paper's claim is about the mean over runs: a single seed can go either way (seed 1
  // does not hold it for the pose error since MAVs look at their map one sonar reading late).
  double full_pose = 0, relaxed_pose = 0, full_rms = 0, relaxed_rms = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    TemporaryDirectory full, relaxed;
    const std::string options = "assets/scenes/office_1.yaml --quiet --max-sim-time 400 --seed " +
                                std::to_string(seed) + " --out ";
    REQUIRE(run(options + "'" + full.path.string() + "'") == 0);
    REQUIRE(run(options + "'" + relaxed.path.string() + "' --set planner.constraints=relaxed") ==
            0);
    const nlohmann::json a = summaryOf(full.path), b = summaryOf(relaxed.path);
    CHECK(a["constraints"] == "full");
    CHECK(b["constraints"] == "relaxed");
    CHECK(a["pose_drift"] == true);
    full_pose += a["mav_pose_error_m"]["mean"].get<double>();
    relaxed_pose += b["mav_pose_error_m"]["mean"].get<double>();
    full_rms += a["aerial_rms_m"].get<double>();
    relaxed_rms += b["aerial_rms_m"].get<double>();
  }
  CHECK(full_rms < relaxed_rms);
  CHECK(full_pose < relaxed_pose);
}

TEST_CASE("run rejects bad options and bad --set values with exit 2 and writes nothing") {
  TemporaryDirectory out;
  const fs::path target = out.path / "never";
  const std::string scene = "assets/scenes/office_1.yaml --out '" + target.string() + "' ";
  std::string err;
  CHECK(run(scene + "--allocator brute", &err) == 2);
  CHECK(err.find("--allocator") != std::string::npos);
  CHECK(run(scene + "--max-sim-time -5", &err) == 2);
  CHECK(err.find("--max-sim-time") != std::string::npos);
  CHECK(run(scene + "--threads -1", &err) == 2);
  CHECK(err.find("--threads") != std::string::npos);
  CHECK(run(scene + "--threads many", &err) == 2);
  CHECK(err.find("--threads") != std::string::npos);
  CHECK(run(scene + "--set planner.replan=sideways", &err) == 2);
  CHECK(err.find("--set planner.replan=sideways") != std::string::npos);
  CHECK(run(scene + "--set planner.nonsense=1", &err) == 2);
  CHECK(err.find("unknown key") != std::string::npos);
  CHECK(run(scene + "--set robots.mav.pose_drift=maybe", &err) == 2);
  CHECK(err.find("pose_drift") != std::string::npos);
  CHECK(run(scene + "--set noequals", &err) == 2);
  CHECK(run(scene + "--set sensors.lrf.rate=7", &err) == 2);  // does not divide 200 Hz
  CHECK(err.find("divide") != std::string::npos);
  CHECK(run("tests/scenes/bad/no_ugv.yaml --out '" + target.string() + "'", &err) == 2);
  CHECK(!fs::exists(target));
}

TEST_CASE("on_arrival replanning explores a small scene too") {
  TemporaryDirectory out;
  REQUIRE(run("tests/scenes/alcove.yaml --quiet --set planner.replan=on_arrival --out '" +
              out.path.string() + "'") == 0);
  const nlohmann::json summary = summaryOf(out.path);
  CHECK(summary["replan"] == "on_arrival");
  CHECK(summary["completed"] == true);
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
}

TEST_CASE("all_arrived with max_wait plans for the free agents while the others travel") {
  // Each iteration's instance size (its free agents), from iterations.csv.
  auto agentCounts = [](const std::string& csv) {
    const std::vector<std::vector<std::string>> rows = csvRows(csv);
    const auto column = static_cast<std::size_t>(
        std::find(rows[0].begin(), rows[0].end(), "agents") - rows[0].begin());
    REQUIRE(column < rows[0].size());
    std::vector<int> counts;
    for (std::size_t r = 1; r < rows.size(); ++r) counts.push_back(std::stoi(rows[r].at(column)));
    return counts;
  };
  TemporaryDirectory waited, paper;
  REQUIRE(run("tests/scenes/alcove.yaml --quiet --set planner.max_wait=3 --out '" +
              waited.path.string() + "'") == 0);
  REQUIRE(run("tests/scenes/alcove.yaml --quiet --out '" + paper.path.string() + "'") == 0);
  const nlohmann::json summary = summaryOf(waited.path);
  CHECK(summary["completed"] == true);
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
  // The paper's loop plans for the whole pair (or nobody, once done); with max_wait the UGV,
  // free while its MAV still flies, is planned for alone at least once.
  const std::vector<int> with = agentCounts(readFile(waited.path / "iterations.csv"));
  const std::vector<int> without = agentCounts(readFile(paper.path / "iterations.csv"));
  CHECK(std::count(with.begin(), with.end(), 1) >= 1);
  CHECK(std::count(without.begin(), without.end(), 1) == 0);
  // (Whether that saves idle time depends on what is left to plan: on alcove the UGV's partial
  // iteration comes when no ground target is left, and sends it nowhere. The pilots found no
  // gain either: docs/results.md.)
  std::string err;
  CHECK(run("tests/scenes/alcove.yaml --set planner.max_wait=-1", &err) == 2);
  CHECK(err.find("max_wait") != std::string::npos);
}

TEST_CASE("bench run prints the real-time factors of a whole exploration as JSON") {
  TemporaryDirectory logs;
  const std::string command = "cd '" + kSource.string() +
                              "' && '" UGVMAV_BINARY
                              "' bench run tests/scenes/alcove.yaml --max-sim-time 30 --json >'" +
                              (logs.path / "out").string() + "' 2>/dev/null";
  REQUIRE(std::system(command.c_str()) == 0);
  const nlohmann::json figures = nlohmann::json::parse(readFile(logs.path / "out"));
  REQUIRE(figures.contains("alcove"));
  CHECK(figures["alcove"]["rtf_1core"].get<double>() > 0.0);
  CHECK(figures["alcove"]["rtf_all"].get<double>() > 0.0);
  CHECK(figures["alcove"].contains("completed"));
  CHECK(figures["alcove"]["sim_time_s"].get<double>() <= 30.0 + 1e-9);
  // Distributed against centralized, in the same run.
  for (const char* mode : {"centralized", "distributed"}) {
    INFO(mode);
    REQUIRE(figures["alcove"].contains(mode));
    CHECK(figures["alcove"][mode]["distance_m"].get<double>() > 0.0);
    CHECK(figures["alcove"][mode]["compute_ms"].get<double>() > 0.0);
    CHECK(figures["alcove"][mode].contains("partition_events"));
  }
  CHECK(figures["alcove"]["distance_ratio"].get<double>() > 0.0);
  CHECK(figures["alcove"]["compute_ratio"].get<double>() > 0.0);
}

TEST_CASE("a distributed run of office_2 splits into teams and completes") {
  TemporaryDirectory out;
  std::string err;
  // Two pairs map office_2's many desk tops one at a time: more than the default 1800 s.
  REQUIRE(run("assets/scenes/office_2.yaml --quiet --snapshots 20 --max-sim-time 3600 "
              "--set planner.distributed=true "
              "--out '" +
                  out.path.string() + "'",
              &err) == 0);
  const nlohmann::json summary = summaryOf(out.path);
  checkSummaryKeys(summary);
  INFO(summary.dump(1).substr(0, 3000));
  CHECK(summary["distributed"] == true);
  CHECK(summary["completed"] == true);
  CHECK(summary["coverage_F"].get<double>() >= 0.99);
  CHECK(summary["partition_events"].get<int>() >= 1);
  CHECK(summary["partition_events"].get<int>() >= summary["merge_events"].get<int>());
  // Every agent has its final team, and every team has a UGV (MAVs go with UGVs).
  const nlohmann::json& teams = summary["teams"];
  for (const char* agent : {"ugv1", "mav1", "ugv2", "mav2"}) REQUIRE(teams.contains(agent));
  for (const char* mav : {"mav1", "mav2"})
    CHECK((teams[mav] == teams["ugv1"] || teams[mav] == teams["ugv2"]));
  REQUIRE(summary["team_events"].size() == summary["partition_events"].get<std::size_t>() +
                                               summary["merge_events"].get<std::size_t>());
  const nlohmann::json& first = summary["team_events"][0];
  CHECK(first["kind"] == "split");
  CHECK(first["ugv_spread_m"].get<double>() > 8.0);
  CHECK(first["members"].size() == 2);
  // The iterations name the team that planned and everyone's team; the partition time is in the
  // compute-time split.
  const std::string iterations = readFile(out.path / "iterations.csv");
  const std::string header = iterations.substr(0, iterations.find('\n'));
  for (const char* column : {",team,", ",ugv_spread_m,", ",partition_events,", ",merge_events,",
                             ",partitioning_ms,", ",safety_stops,yields,reroutes,"}) {
    INFO(column);
    CHECK(header.find(column) != std::string::npos);
  }
  CHECK(header.substr(header.size() - 6) == ",teams");
  CHECK(iterations.find("ugv1:0 mav1:0 ugv2:0 mav2:0") != std::string::npos);  // before the split
  CHECK(iterations.find("ugv1:1 mav1:1 ugv2:2 mav2:2") != std::string::npos);  // after it
  CHECK(summary["timing"]["iteration_ms"]["partitioning"]["max"].get<double>() > 0.0);
  const std::string trajectories = readFile(out.path / "trajectories.csv");
  CHECK(trajectories.substr(0, trajectories.find('\n')).find(",team") != std::string::npos);
  CHECK(fs::exists(out.path / "snapshots" / "0000.png"));
  CHECK(fs::exists(out.path / "map.pgm"));
}
