// Unit tests of a study's runs as command lines: `ugvmav run` arguments, the job list, the
// scene overrides, and problems placed at the plan line that causes them.
#include "tools/study/study_runs.hpp"

#include <catch2/catch.hpp>
#include <sstream>

namespace {

using namespace ugvmav;
using namespace ugvmav::tools::study;

const std::filesystem::path kScenes = UGVMAV_SOURCE_DIR "/assets/scenes";

Study studyOf(const std::string& text) {
  Study study;
  study.plan = parsePlan(text, "plan.yaml", kScenes);
  study.runs = expandPlan(study.plan);
  study.out = "/studies/my study";
  return study;
}

TEST_CASE("a run's arguments are a whole `ugvmav run` with its overrides") {
  const Study study = studyOf(
      "scenes: [office_1.yaml]\nmax_sim_time: 12.5\ngrid:\n  planner.allocator: [greedy]\n"
      "  planner.replan: [on_arrival]\nseeds: [4]\n");
  REQUIRE(study.runs.size() == 1u);
  const RunSpec& run = study.runs[0];
  CHECK(study.runDirectory(run) == std::filesystem::path("/studies/my study/runs") / run.id);
  CHECK(study.arguments(run) ==
        std::vector<std::string>{"run", (kScenes / "office_1.yaml").string(), "--out",
                                 "/studies/my study/runs/" + run.id, "--quiet", "--seed", "4",
                                 "--allocator", "greedy", "--max-sim-time", "12.5", "--threads",
                                 "1", "--set", "planner.replan=on_arrival"});
  CHECK(sceneSets(run) == std::vector<std::string>{"planner.replan=on_arrival"});
}

TEST_CASE("a run with a fleet size gets its start configuration as a robots override") {
  Study study =
      studyOf("scenes: [office_1.yaml]\nfleet_sizes: [2]\nstarts: far\nstart_configurations: 2\n");
  REQUIRE(study.runs.size() == 2u);
  CHECK(study.robotsKey(study.runs[0]) == "0|2|0");
  CHECK(study.robotsKey(study.runs[1]) == "0|2|1");
  CHECK_THROWS_AS(study.arguments(study.runs[0]), std::out_of_range);
  study.robots["0|2|0"] = "[{name: ugv1}]";
  study.robots["0|2|1"] = "[{name: ugv9}]";
  const std::vector<std::string> args = study.arguments(study.runs[1]);
  REQUIRE(args.size() >= 2u);
  CHECK(args[args.size() - 2] == "--set");
  CHECK(args.back() == "robots=[{name: ugv9}]");
  CHECK(sceneSets(study.runs[1]).empty());
}

TEST_CASE("the job list has one quoted shell line per run") {
  Study study = studyOf("scenes: [office_1.yaml]\nseeds: [1, 2]\n");
  const std::string jobs = jobList(study, "/opt/ugvmav bin/ugvmav");
  std::istringstream stream(jobs);
  std::vector<std::string> lines;
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  REQUIRE(lines.size() == 2u);
  const std::string folder = "'/studies/my study/runs/" + study.runs[1].id;
  CHECK(lines[1] == "mkdir -p " + folder + "' && '/opt/ugvmav bin/ugvmav' run " +
                        (kScenes / "office_1.yaml").string() + " --out " + folder +
                        "' --quiet --seed 2 --allocator ip --max-sim-time 1800 --threads 1 2> " +
                        folder + "/stderr.txt'; code=$?; echo $code > " + folder +
                        "/exit_code'; exit $code");
  CHECK(jobs.back() == '\n');
}

TEST_CASE("a run's problems are placed at the plan line of the key or scene") {
  const Study study = studyOf(
      "name: p\nscenes: [office_1.yaml, office_2.yaml]\n"
      "grid:\n  planner.replan: [on_arrival]\n"
      "arms:\n  a: {}\n  b: {planner.constraints: relaxed}\n");
  REQUIRE(study.runs.size() == 4u);
  const RunSpec* b_run = nullptr;
  for (const RunSpec& run : study.runs)
    if (run.arm == "b" && run.scene_index == 1) b_run = &run;
  REQUIRE(b_run != nullptr);
  SECTION("an arm's override: the arm's line") {
    const world::SceneDiagnostic placed = planDiagnostic(
        study.plan, *b_run, {"--set planner.constraints=relaxed", 0, "must be full or relaxed"});
    CHECK(placed.file == study.plan.file.string());
    CHECK(placed.line == 7);
    CHECK(placed.message ==
          "arms: b: planner.constraints=relaxed: must be full or relaxed (scene office_2.yaml)");
  }
  SECTION("a grid override: the grid key's line") {
    const world::SceneDiagnostic placed =
        planDiagnostic(study.plan, *b_run, {"--set planner.replan=on_arrival", 0, "bad"});
    CHECK(placed.line == 4);
    CHECK(placed.message == "grid: planner.replan=on_arrival: bad (scene office_2.yaml)");
  }
  SECTION("the scene file's own problem: the scene's line") {
    const world::SceneDiagnostic placed =
        planDiagnostic(study.plan, *b_run, {"office_2.yaml", 12, "walls: bad"});
    CHECK(placed.file == study.plan.file.string());
    CHECK(placed.line == 2);
    CHECK(placed.message == "scenes: office_2.yaml:12: walls: bad");
  }
}

}  // namespace
