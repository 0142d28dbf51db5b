// Unit tests of study results: complete summaries, flattening, each run's outcome from its
// folder, runs of another time limit, and results.csv.
#include "tools/study/results.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <fstream>

namespace {

using namespace ugvmav::tools::study;
namespace fs = std::filesystem;

const fs::path kScenes = UGVMAV_SOURCE_DIR "/assets/scenes";

// A temporary folder, removed with everything in it at the end of the test.
struct TemporaryFolder {
  fs::path path;
  TemporaryFolder() {
    static int count = 0;
    path = fs::temp_directory_path() /
           ("ugvmav_results_test_" + std::to_string(::getpid()) + "_" + std::to_string(++count));
    fs::create_directories(path);
  }
  ~TemporaryFolder() { fs::remove_all(path); }
};

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

nlohmann::json finished(double distance, double max_sim_time = 30.0) {
  return {{"sim_time_s", 20.5},
          {"coverage_F", 0.5},
          {"coverage_A", 0.25},
          {"map_error_F", 0.01},
          {"distance_m", {{"ugv1", distance}, {"total", distance}}},
          {"collisions", 0},
          {"stop_reason", "time_limit"},
          {"completed", false},
          {"seed", 1},
          {"scene", "office_1"},
          {"max_sim_time_s", max_sim_time},
          {"timing", {{"wall_s", 1.5}}}};
}

TEST_CASE("only a finished run's whole summary is complete") {
  const TemporaryFolder folder;
  const fs::path run = folder.path / "run";
  CHECK(completeSummary(run).is_null());
  write(run / "summary.json", finished(3.0).dump());
  CHECK(completeSummary(run) == finished(3.0));
  write(run / "summary.json", "{\"sim_time_s\": ");
  CHECK(completeSummary(run).is_null());
  write(run / "summary.json", "[1, 2]");
  CHECK(completeSummary(run).is_null());
  nlohmann::json partial = finished(3.0);
  partial.erase("timing");
  write(run / "summary.json", partial.dump());
  CHECK(completeSummary(run).is_null());
  nlohmann::json interrupted = finished(3.0);
  interrupted["stop_reason"] = "interrupted";
  write(run / "summary.json", interrupted.dump());
  CHECK(completeSummary(run).is_null());
}

TEST_CASE("a summary flattens to its numbers and booleans, nested keys joined by dots") {
  std::map<std::string, std::string> flat;
  flattenSummary({{"a", 1.5},
                  {"b", {{"c", 2}, {"d", {{"e", true}}}}},
                  {"name", "x"},
                  {"list", {1, 2}},
                  {"none", nullptr},
                  {"off", false}},
                 "", flat);
  CHECK(flat == std::map<std::string, std::string>{
                    {"a", "1.5"}, {"b.c", "2"}, {"b.d.e", "true"}, {"off", "false"}});
}

TEST_CASE("a run's outcome comes from its summary, status.json or exit_code") {
  const TemporaryFolder folder;
  CHECK(outcomeOf(folder.path / "none").status == "missing");
  CHECK(outcomeOf(folder.path / "none").exit_code == -1);

  write(folder.path / "ok" / "summary.json", finished(2.0).dump());
  write(folder.path / "ok" / "status.json", R"({"status": "failed", "exit_code": 3})");
  const RunOutcome ok = outcomeOf(folder.path / "ok");
  CHECK(ok.status == "ok");
  CHECK(ok.exit_code == 0);
  CHECK(ok.summary == finished(2.0));

  write(folder.path / "pool" / "status.json",
        R"({"status": "failed", "exit_code": 2, "stderr_tail": "bad scene"})");
  const RunOutcome pool = outcomeOf(folder.path / "pool");
  CHECK(pool.status == "failed");
  CHECK(pool.exit_code == 2);
  CHECK(pool.stderr_tail == "bad scene");
  CHECK(pool.summary.is_null());

  std::string log;
  for (int i = 1; i <= 15; ++i) log += "line " + std::to_string(i) + "\n";
  write(folder.path / "job" / "exit_code", "137\n");
  write(folder.path / "job" / "stderr.txt", log);
  const RunOutcome job = outcomeOf(folder.path / "job");
  CHECK(job.status == "failed");
  CHECK(job.exit_code == 137);
  CHECK(job.stderr_tail.rfind("line 6\n", 0) == 0);
  CHECK(job.stderr_tail.substr(job.stderr_tail.size() - 7) == "line 15");

  write(folder.path / "unreadable" / "exit_code", "?");
  CHECK(outcomeOf(folder.path / "unreadable").status == "failed");
  CHECK(outcomeOf(folder.path / "unreadable").exit_code == -1);
}

TEST_CASE("results gather every run, another plan's time limit counts as missing") {
  const TemporaryFolder folder;
  const Plan plan = parsePlan(
      "scenes: [office_1.yaml]\nmax_sim_time: 30\ngrid:\n  planner.replan: [all_arrived, "
      "on_arrival]\nseeds: [1]\n",
      "plan.yaml", kScenes);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 2u);
  write(folder.path / "runs" / runs[0].id / "summary.json", finished(4.0).dump());
  write(folder.path / "runs" / runs[1].id / "summary.json", finished(5.0, 60.0).dump());
  const StudyResults results = gatherResults(plan, runs, folder.path);
  REQUIRE(results.outcomes.size() == 2u);
  CHECK(results.outcomes[0].status == "ok");
  CHECK(results.metrics[0].at("distance_m.total") == "4.0");
  CHECK(results.outcomes[1].status == "missing");
  CHECK(results.outcomes[1].stderr_tail ==
        "summary.json was made with max_sim_time 60 s; this plan says 30 s");
  CHECK(results.metrics[1].empty());
  // The seed has a fixed column; text values are no metrics.
  CHECK(results.metric_names ==
        std::set<std::string>{"collisions", "completed", "coverage_A", "coverage_F",
                              "distance_m.total", "distance_m.ugv1", "map_error_F",
                              "max_sim_time_s", "sim_time_s", "timing.wall_s"});

  const std::string csv = resultsCsv(plan, runs, results);
  CHECK(csv ==
        "run_id,status,exit_code,scene,fleet_size,start,seed,planner.replan,collisions,completed,"
        "coverage_A,coverage_F,distance_m.total,distance_m.ugv1,map_error_F,max_sim_time_s,"
        "sim_time_s,timing.wall_s\n" +
            runs[0].id +
            ",ok,0,office_1.yaml,0,0,1,all_arrived,0,false,0.25,0.5,4.0,4.0,0.01,30.0,20.5,1.5\n" +
            runs[1].id + ",missing,-1,office_1.yaml,0,0,1,on_arrival,,,,,,,,,,\n");
}

TEST_CASE("results.csv quotes fields and has an arm column with arms") {
  const Plan plan = parsePlan(
      "scenes: [office_1.yaml]\narms:\n  a: {}\n  \"b\": {planner.constraints: relaxed}\n",
      "plan.yaml", kScenes);
  const std::vector<RunSpec> runs = expandPlan(plan);
  REQUIRE(runs.size() == 2u);
  StudyResults results;
  results.outcomes.resize(2);
  results.metrics.resize(2);
  results.metrics[1]["x,y"] = "1";
  results.metric_names = {"x,y"};
  results.outcomes[1].status = "ok";
  results.outcomes[1].exit_code = 0;
  const std::string csv = resultsCsv(plan, runs, results);
  CHECK(csv ==
        "run_id,status,exit_code,scene,fleet_size,start,seed,arm,planner.constraints,"
        "\"x,y\"\n" +
            runs[0].id + ",missing,-1,office_1.yaml,0,0,1,a,,\n" + runs[1].id +
            ",ok,0,office_1.yaml,0,0,1,b,relaxed,1\n");
}

}  // namespace
